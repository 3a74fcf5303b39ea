/* image.h: photos in memory, and PNG/JPEG reading and writing.
 *
 * An image is float RGB in [0, 1] as stored in the file (sRGB values, no linearisation),
 * row-major [height][width][3], plus an optional alpha [height][width] (the photo's own alpha, or
 * its mask). Loading composites RGBA over a chosen background, keeps alpha, applies a per-frame
 * mask, undistorts onto the camera's pinhole, and downscales with an area filter.
 */
#ifndef VW_IMAGE_H
#define VW_IMAGE_H

#include <stdint.h>
#include <stddef.h>
#include <stdio.h>

#include "core/pool.h"
#include "core/status.h"
#include "data/scene.h"

typedef struct vw_image {
    int width, height;
    float *rgb;   /* [height][width][3] */
    float *alpha; /* [height][width], or NULL when the photo has none */
} vw_image;

void vw_image_free(vw_image *img);
vw_status vw_image_alloc(vw_image *img, int width, int height, int with_alpha, vw_error *err);

/* Reads a PNG (8 or 16 bit; gray, gray+alpha, RGB, RGBA) or JPEG. */
vw_status vw_image_read(vw_image *img, const char *path, vw_error *err);
/* Width and height from the header only. */
vw_status vw_image_read_size(int *width, int *height, const char *path, vw_error *err);
/* Writes an 8-bit PNG (RGB, or RGBA when img has alpha), atomically. */
vw_status vw_image_write_png(const char *path, const vw_image *img, vw_error *err);
/* Writes raw 8-bit pixels (channels 1, 3 or 4) as PNG, atomically. */
vw_status vw_png_write_u8(const char *path, const uint8_t *pixels, int width, int height, int channels, vw_error *err);

/* Area-filter downscale by an integer factor (out size = floor(in / factor)). */
vw_status vw_image_downscale(vw_image *out, const vw_image *in, int factor, vw_error *err);

/* Undistorts img (taken through cam with cam->dist active) onto the same pinhole, bilinear. */
vw_status vw_image_undistort(vw_image *out, const vw_image *in, const vw_camera *cam, vw_error *err);
/* Both at once, the same result as vw_image_undistort then vw_image_downscale, without the
 * full-size intermediate. A plain downscale when cam->dist is not active. */
vw_status vw_image_undistort_downscale(vw_image *out, const vw_image *in, const vw_camera *cam, int factor,
                                       vw_error *err);

typedef struct vw_image_load_options {
    int downscale;       /* 1 (default when 0), 2, 4, ... */
    float background[3]; /* RGBA is composited over this */
    FILE *progress;      /* where the memory estimate and progress go; NULL: silent */
} vw_image_load_options;

/* Bytes the scene's images will take once loaded with these options. */
size_t vw_images_bytes(const vw_scene *scene, const vw_image_load_options *opt);

/* Loads every view's image (in parallel over pool), checks its size against the camera, and leaves
 * the scene's cameras downscaled and undistorted to match. images has room for scene->n_views. */
vw_status vw_images_load(vw_image *images, vw_scene *scene, const vw_image_load_options *opt, vw_pool *pool,
                         vw_error *err);

#endif
