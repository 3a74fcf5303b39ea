/* colmap_model.h: a COLMAP sparse model as its files hold it (internal to src/data).
 *
 * colmap_bin.c and colmap_text.c read cameras, images and points3D into this raw form, checking
 * every count, byte and value on the way; colmap.c turns it into a vw_scene (intrinsics, poses,
 * image paths, split, points). The model owns every array and string in it.
 *
 * File formats (COLMAP's src/colmap/scene/reconstruction_io.cc, little endian):
 *   cameras.bin   u64 n; n x { i32 camera_id, i32 model_id, u64 width, u64 height, f64 params[] }
 *   images.bin    u64 n; n x { u32 image_id, f64 qw qx qy qz tx ty tz, u32 camera_id, name '\0',
 *                              u64 n2d, n2d x { f64 x, f64 y, i64 point3D_id } }
 *   points3D.bin  u64 n; n x { u64 id, f64 x y z, u8 r g b, f64 error, u64 len, len x { i32, i32 } }
 *   *.txt         the same fields as text, '#' comments; images.txt has two lines per image.
 */
#ifndef VW_COLMAP_MODEL_H
#define VW_COLMAP_MODEL_H

#include <stdint.h>

#include "core/status.h"

/* The most parameters any COLMAP camera model has (FULL_OPENCV, THIN_PRISM_FISHEYE). */
#define VW__COLMAP_MAX_PARAMS 12
/* Largest image side we accept: far beyond any camera, small enough that w * h fits everywhere. */
#define VW__COLMAP_MAX_SIDE 65536

typedef struct vw__colmap_model_info {
    int id;           /* COLMAP's model_id */
    const char *name; /* COLMAP's model name */
    int n_params;
    int supported; /* 1: we map it to pinhole + OpenCV distortion */
} vw__colmap_model_info;

/* NULL when COLMAP has no model of that id / name. */
const vw__colmap_model_info *vw__colmap_model_by_id(int id);
const vw__colmap_model_info *vw__colmap_model_by_name(const char *name);

typedef struct vw__colmap_camera {
    long long id;
    const vw__colmap_model_info *model;
    int width, height;
    double params[VW__COLMAP_MAX_PARAMS];
} vw__colmap_camera;

typedef struct vw__colmap_image {
    long long id;
    double q[4]; /* qw qx qy qz, world-to-camera */
    double t[3];
    long long camera_id;
    char *name;
} vw__colmap_image;

typedef struct vw__colmap_model {
    vw__colmap_camera *cameras;
    int n_cameras;
    vw__colmap_image *images;
    int n_images;
    float *xyz;   /* [n_points][3] */
    uint8_t *rgb; /* [n_points][3] */
    int n_points;
} vw__colmap_model;

void vw__colmap_model_free(vw__colmap_model *m);

/* Readers: path is the file itself; each fills its part of m. */
vw_status vw__colmap_read_cameras_bin(vw__colmap_model *m, const char *path, vw_error *err);
vw_status vw__colmap_read_images_bin(vw__colmap_model *m, const char *path, vw_error *err);
vw_status vw__colmap_read_points_bin(vw__colmap_model *m, const char *path, vw_error *err);
vw_status vw__colmap_read_cameras_txt(vw__colmap_model *m, const char *path, vw_error *err);
vw_status vw__colmap_read_images_txt(vw__colmap_model *m, const char *path, vw_error *err);
vw_status vw__colmap_read_points_txt(vw__colmap_model *m, const char *path, vw_error *err);

/* Shared value checks; `where` is "<file>: camera 3" or "<file>:12". */
vw_status vw__colmap_check_camera(const vw__colmap_camera *c, long long width, long long height, const char *where,
                                  vw_error *err);
vw_status vw__colmap_check_pose(const vw__colmap_image *im, const char *where, vw_error *err);

#endif
