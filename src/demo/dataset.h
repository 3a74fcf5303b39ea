/* dataset.h: the built-in demo scene as an ordinary dataset folder.
 *
 * The sheep (sheep.h) is rendered by our own ray tracer (render/render.h) from cameras spread on
 * a hemisphere around it, into RGBA PNGs with a transparent background (alpha = the share of a
 * pixel's samples that hit the sheep) and transforms_train.json / transforms_test.json in the
 * NeRF-synthetic layout (camera_angle_x, camera-to-world in OpenGL axes), with points on the
 * surface in points3D.ply as a capture's SfM points would be. So the demo's input is
 * also test data and an example of the input format.
 */
#ifndef VW_DEMO_DATASET_H
#define VW_DEMO_DATASET_H

#include <stdio.h>

#include "core/pool.h"
#include "core/status.h"

typedef struct vw_demo_dataset_options {
    int n_train;    /* 0: 48 */
    int n_test;     /* 0: 8 */
    int size;       /* square image side in pixels; 0: 160 */
    int spp;        /* ray-tracer samples per pixel; 0: 16 */
    int detail;     /* sheep mesh rings per part; 0: 16 */
    float fov_deg;  /* 0: 40 */
    int n_points;   /* points on the surface written as points3D.ply (ply_file_path); 0: 8000,
                       negative: none (training then starts from random points) */
    int backdrop;   /* 1: a textured room around the sheep (demo/backdrop.h), opaque RGB photos lit
                       without shadows, so structure from motion finds features (veggie process's
                       tests); 0: the sheep on a transparent background */
    FILE *progress; /* NULL: silent */
} vw_demo_dataset_options;

/* Writes dir/transforms_train.json, dir/transforms_test.json, dir/train/r_*.png, dir/test/r_*.png.
 * Cameras: train views on a Fibonacci spiral over the upper hemisphere (plus a band slightly below
 * the horizon), test views on a ring in between them, all looking at the sheep's centre. */
vw_status vw_demo_make_dataset(const char *dir, const vw_demo_dataset_options *opt, vw_pool *pool, vw_error *err);

#endif
