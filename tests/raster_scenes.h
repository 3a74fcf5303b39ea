/* raster_scenes.h: random small scenes for the rasterizer tests (test_raster.c, test_raster_grad.c).
 * Header-only and static: each test executable includes it once. */
#ifndef VW_RASTER_SCENES_H
#define VW_RASTER_SCENES_H

#include <math.h>
#include <stdint.h>

#include "core/gaussians.h"
#include "core/math3.h"
#include "data/scene.h"
#include "splat/raster.h"

/* A rasterizer of the given backend on pool (NULL: the caller's thread); NULL when it cannot be made. */
static inline vw_raster *scene_raster(vw_raster_backend backend, vw_pool *pool) {
    vw_raster_desc d = vw_raster_desc_defaults();
    d.backend = backend, d.pool = pool;
    vw_raster *r = NULL;
    vw_error err;
    return vw_raster_new(&r, &d, &err) == VW_OK ? r : NULL;
}

typedef struct scene_rng {
    uint64_t s;
} scene_rng;

static double rng_uniform(scene_rng *r) {
    r->s = r->s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(r->s >> 11) * (1.0 / 9007199254740992.0);
}
static double rng_range(scene_rng *r, double a, double b) {
    return a + (b - a) * rng_uniform(r);
}
static double rng_normal(scene_rng *r) {
    double u = rng_uniform(r) + 1e-300, v = rng_uniform(r);
    return sqrt(-2.0 * log(u)) * cos(6.283185307179586 * v);
}

/* A camera looking at the world origin from 4 units, random orientation, off-centre principal point. */
static void scene_camera(vw_camera *cam, scene_rng *r, int width, int height) {
    memset(cam, 0, sizeof *cam);
    cam->width = width, cam->height = height;
    cam->fx = 0.9 * width + rng_range(r, -2, 2);
    cam->fy = 0.9 * width + rng_range(r, -2, 2);
    cam->cx = 0.5 * width + rng_range(r, -3, 3);
    cam->cy = 0.5 * height + rng_range(r, -3, 3);
    float q[4] = {(float)rng_normal(r), (float)rng_normal(r), (float)rng_normal(r), (float)rng_normal(r)};
    float R[9];
    vw_quat_to_mat3(R, q);
    for (int i = 0; i < 9; i++)
        cam->R[i] = R[i];
    cam->t[0] = 0, cam->t[1] = 0, cam->t[2] = 4;
}

/* World position of the camera-space point p: R^T (p - t). */
static void scene_cam_to_world(float w[3], const vw_camera *cam, const double p[3]) {
    double d[3] = {p[0] - cam->t[0], p[1] - cam->t[1], p[2] - cam->t[2]};
    for (int i = 0; i < 3; i++)
        w[i] = (float)(cam->R[i] * d[0] + cam->R[3 + i] * d[1] + cam->R[6 + i] * d[2]);
}

typedef enum scene_kind {
    SCENE_PLAIN, /* in view, moderate sizes */
    SCENE_MIXED, /* also behind the camera, at the near plane, off screen, huge and tiny */
} scene_kind;

/* Fills g (already holding n Gaussians) with a random scene in view of cam. */
static void scene_fill(vw_gaussians *g, scene_rng *r, const vw_camera *cam, scene_kind kind, double max_logit) {
    for (int i = 0; i < g->n; i++) {
        double z = rng_range(r, 1.5, 7.0);
        double u = rng_range(r, -0.6, 0.6) * cam->width / cam->fx, v = rng_range(r, -0.6, 0.6) * cam->height / cam->fy;
        double ls = rng_range(r, log(0.02), log(0.25));
        double ls_spread = 0.7;
        if (kind == SCENE_MIXED) {
            switch (i % 8) {
            case 1:
                z = rng_range(r, -3.0, -0.1);
                break; /* behind */
            case 2:
                z = rng_range(r, 0.005, 0.05);
                ls = log(0.004);
                break; /* at the near plane */
            case 3:
                u = rng_range(r, 0.8, 3.0) * (rng_uniform(r) < 0.5 ? -1 : 1);
                break; /* off screen */
            case 4:
                ls = rng_range(r, log(1.0), log(4.0));
                break; /* huge */
            case 5:
                ls = rng_range(r, log(1e-4), log(3e-3));
                break; /* tiny */
            default:
                break;
            }
        }
        double p[3] = {u * z, v * z, z};
        scene_cam_to_world(vw_means(g) + 3 * i, cam, p);
        for (int k = 0; k < 3; k++)
            vw_log_scales(g)[3 * i + k] = (float)(ls + rng_range(r, -ls_spread, ls_spread));
        float *q = vw_quats(g) + 4 * i;
        for (int k = 0; k < 4; k++)
            q[k] = (float)rng_normal(r);
        q[0] += 0.3f;
        vw_opacity(g)[i] = (float)rng_range(r, -3.0, max_logit);
        if (kind == SCENE_MIXED && i % 8 == 2)
            vw_opacity(g)[i] = (float)rng_range(r, -4.0, -1.0); /* do not cover all */
        for (int k = 0; k < 3; k++)
            vw_sh_dc(g)[3 * i + k] = (float)rng_range(r, -1.8, 1.8);
        for (int k = 0; k < 3 * VW_SH_REST_COEFFS; k++)
            vw_sh_rest(g)[(size_t)3 * VW_SH_REST_COEFFS * i + k] = (float)(0.3 * rng_normal(r));
    }
}

#endif
