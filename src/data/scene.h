/* scene.h: a posed photo collection in one internal camera model, whatever the input format.
 *
 * Readers: transforms.json in its three dialects (transforms_json.h) and COLMAP sparse models,
 * binary and text (colmap.h); vw_scene_load (scene_load.h) finds which one a path holds.
 *
 * The camera model: pinhole fx, fy, cx, cy in pixels of the full-size image, and a world-to-camera
 * pose in OpenCV axes (x right, y down, z forward): x_cam = R * x_world + t. transforms.json's
 * camera-to-world OpenGL poses are converted once, at load. Lens distortion (OpenCV k1 k2 p1 p2 k3,
 * which also covers COLMAP's SIMPLE_RADIAL and RADIAL) is kept in `dist` until the images are
 * loaded: image.c undistorts each photo onto the same pinhole and then clears `dist`.
 * Image coordinates: pixel (i, j) covers [i, i+1) x [j, j+1), so its centre is (i + 0.5, j + 0.5)
 * (COLMAP's, nerfstudio's and 3DGS's convention); downscaling by f then divides fx, fy, cx, cy by f.
 * The scene owns every string and array in it.
 */
#ifndef VW_SCENE_H
#define VW_SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "core/status.h"

typedef enum vw_split { VW_SPLIT_TRAIN, VW_SPLIT_VAL, VW_SPLIT_TEST, VW_SPLIT_COUNT } vw_split;

typedef struct vw_distortion {
    int active; /* 0: a plain pinhole */
    double k1, k2, k3, p1, p2;
} vw_distortion;

/* The OpenCV model applied to normalised coordinates (x, y) = (X/Z, Y/Z):
 * r2 = x^2 + y^2, radial = 1 + k1 r2 + k2 r2^2 + k3 r2^3,
 * xd = x radial + 2 p1 x y + p2 (r2 + 2 x^2), yd = y radial + p1 (r2 + 2 y^2) + 2 p2 x y. */
void vw_distortion_apply(double *xd, double *yd, const vw_distortion *d, double x, double y);

typedef struct vw_camera {
    int width, height;     /* pixels */
    double fx, fy, cx, cy; /* pixels */
    double R[9];           /* world-to-camera rotation, row-major, OpenCV axes */
    double t[3];           /* world-to-camera translation */
    vw_distortion dist;
} vw_camera;

typedef struct vw_view {
    vw_camera cam;
    char *name;       /* the file name as listed (for messages and outputs) */
    char *image_path; /* resolved path to the photo */
    char *mask_path;  /* resolved mask path, or NULL */
    vw_split split;
} vw_view;

typedef enum vw_scene_format {
    VW_SCENE_NERFSTUDIO,
    VW_SCENE_INSTANT_NGP,
    VW_SCENE_NERF_SYNTHETIC,
    VW_SCENE_COLMAP_BINARY,
    VW_SCENE_COLMAP_TEXT,
    VW_SCENE_FORMAT_COUNT
} vw_scene_format;

extern const char *const vw_scene_format_name[VW_SCENE_FORMAT_COUNT];

typedef struct vw_scene {
    char *path; /* what was loaded */
    vw_scene_format format;
    vw_view *views; /* [n_views], only frames whose image exists */
    int n_views;
    int n_listed;           /* frames the file listed, found or not */
    int n_missing;          /* listed frames whose image file is missing (skipped) */
    int has_explicit_split; /* 1 when the input named its splits (transforms_*.json) */
    float *points;          /* [n_points][3] initial points, or NULL */
    uint8_t *point_rgb;     /* [n_points][3], or NULL */
    int n_points;
} vw_scene;

#define VW_DEFAULT_HOLDOUT_EVERY 8 /* the held-out share of a dataset that names no split */

typedef struct vw_scene_options {
    /* Every 8th image (the 0th, 8th, ...) is held out as the test split when the input names no
     * splits; 0 means the default of 8, negative means hold out none. */
    int holdout_every;
} vw_scene_options;

void vw_scene_free(vw_scene *scene);

/* Scales a camera's intrinsics and size for an image downscaled by `factor` (>= 1). */
void vw_camera_downscale(vw_camera *cam, int factor);

/* Camera centre in world coordinates: -R^T t. */
void vw_camera_center(double c[3], const vw_camera *cam);

/* The scene's extent as 3DGS defines it: 1.1 times the largest distance of a camera centre from
 * the mean of the centres (used to scale the means' learning rate). Like 3DGS it uses the training
 * views (all views when there are none); 0 for an empty scene. */
double vw_scene_extent(const vw_scene *scene);

/* Sets every view's split for a scene whose input named none: views in name order, every
 * opt->holdout_every-th (the 0th, 8th, ... by default) goes to VW_SPLIT_TEST, the rest to TRAIN.
 * Readers call it; it does nothing when scene->has_explicit_split. */
void vw_scene_apply_holdout(vw_scene *scene, const vw_scene_options *opt);

/* Views of one split. */
int vw_scene_count_split(const vw_scene *scene, vw_split split);

/* The file stem for view i's PNGs among n views: its image's name without folder and extension
 * ("./test/r_0.png" -> "r_0"), or, when another of the n names has the same stem (NeRF-synthetic's
 * train/r_0 and test/r_0), its relative path with '/' as '_' ("test_r_0"), so that no view's file
 * overwrites another's. name_at(ctx, k) is view k's name. */
void vw_view_stem(char *out, size_t size, const char *(*name_at)(const void *ctx, int k), const void *ctx, int n,
                  int i);

extern const char *const vw_split_name[VW_SPLIT_COUNT];

#endif
