/* train_fixtures.h: a synthetic scene for the trainer's tests, made here and now: random coloured
 * Gaussians seen by cameras on a ring, the photos rendered by the rasterizer itself. */
#ifndef VW_TRAIN_FIXTURES_H
#define VW_TRAIN_FIXTURES_H

#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "train/init.h"
#include "splat/raster.h"
#include "train/rng.h"
#include "train/train.h"

typedef struct fixture {
    int n_views;
    vw_camera *cams;
    vw_image *images;
    vw_split *split;
    vw_gaussians truth;
    vw_train_data data;
} fixture;

/* Camera at centre c looking at the origin, world up +z, OpenCV axes. */
static inline void fixture_look_at(vw_camera *cam, const double c[3], int size, double focal) {
    double z[3] = {-c[0], -c[1], -c[2]}, up[3] = {0, 0, 1}, x[3], y[3];
    double n = sqrt(z[0] * z[0] + z[1] * z[1] + z[2] * z[2]);
    for (int a = 0; a < 3; a++)
        z[a] /= n;
    x[0] = z[1] * up[2] - z[2] * up[1];
    x[1] = z[2] * up[0] - z[0] * up[2];
    x[2] = z[0] * up[1] - z[1] * up[0];
    n = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (int a = 0; a < 3; a++)
        x[a] /= n;
    y[0] = z[1] * x[2] - z[2] * x[1];
    y[1] = z[2] * x[0] - z[0] * x[2];
    y[2] = z[0] * x[1] - z[1] * x[0];
    memset(cam, 0, sizeof *cam);
    cam->width = cam->height = size;
    cam->fx = cam->fy = focal;
    cam->cx = cam->cy = size / 2.0;
    for (int a = 0; a < 3; a++) {
        cam->R[a] = x[a];
        cam->R[3 + a] = y[a];
        cam->R[6 + a] = z[a];
    }
    for (int r = 0; r < 3; r++)
        cam->t[r] = -(cam->R[3 * r] * c[0] + cam->R[3 * r + 1] * c[1] + cam->R[3 * r + 2] * c[2]);
}

/* n_gauss random Gaussians in a ball of radius 0.6, n_views cameras on a tilted ring of radius 3,
 * every 8th view held out. Returns 0 on success. */
static inline int fixture_make(fixture *f, int n_gauss, int n_views, int size, uint64_t seed) {
    memset(f, 0, sizeof *f);
    vw_error err;
    vw_rng rng;
    vw_rng_seed(&rng, seed, 99);
    if (vw_gaussians_init(&f->truth, n_gauss, n_gauss, &err) != VW_OK) return -1;
    for (int i = 0; i < n_gauss; i++) {
        float p[3], r2;
        do {
            for (int a = 0; a < 3; a++)
                p[a] = 1.2f * vw_rng_uniform(&rng) - 0.6f;
            r2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
        } while (r2 > 0.36f);
        memcpy(vw_means(&f->truth) + 3 * i, p, sizeof p);
        for (int a = 0; a < 3; a++)
            vw_log_scales(&f->truth)[3 * i + a] = logf(0.05f) + 0.4f * vw_rng_normal(&rng);
        for (int a = 0; a < 4; a++)
            vw_quats(&f->truth)[4 * i + a] = vw_rng_normal(&rng);
        vw_opacity(&f->truth)[i] = vw_logitf(0.5f + 0.45f * vw_rng_uniform(&rng));
        for (int a = 0; a < 3; a++)
            vw_sh_dc(&f->truth)[3 * i + a] = (vw_rng_uniform(&rng) - 0.5f) / VW_SH_C0;
    }
    f->n_views = n_views;
    f->cams = calloc((size_t)n_views, sizeof *f->cams);
    f->images = calloc((size_t)n_views, sizeof *f->images);
    f->split = calloc((size_t)n_views, sizeof *f->split);
    if (!f->cams || !f->images || !f->split) return -1;
    vw_raster *raster = NULL;
    vw_raster_desc rd = vw_raster_desc_defaults();
    if (vw_raster_new(&raster, &rd, &err) != VW_OK) return -1;
    vw_raster_tape *tape = vw_raster_tape_new(raster);
    if (!tape) return -1;
    vw_raster_settings rs = {0};
    for (int v = 0; v < n_views; v++) {
        double a = 2 * 3.14159265358979 * v / n_views, elev = 0.5 * sin(3 * a) + 0.3;
        double c[3] = {3 * cos(a) * cos(elev), 3 * sin(a) * cos(elev), 3 * sin(elev)};
        fixture_look_at(&f->cams[v], c, size, 1.1 * size);
        f->split[v] = v % 8 == 0 ? VW_SPLIT_TEST : VW_SPLIT_TRAIN;
        vw_raster_out out;
        if (vw_raster_forward(raster, &out, tape, &f->truth, &f->cams[v], &rs, &err) != VW_OK) return -1;
        f->images[v].width = f->images[v].height = size;
        f->images[v].rgb = malloc(sizeof(float) * 3 * size * size);
        if (!f->images[v].rgb) return -1;
        memcpy(f->images[v].rgb, out.rgb, sizeof(float) * 3 * size * size);
    }
    vw_raster_tape_free(tape);
    vw_raster_free(raster);
    f->data = (vw_train_data){n_views, f->cams, f->images, f->split, NULL, 3.3f};
    return 0;
}

/* Initial Gaussians as a point cloud would give them: the true means jittered, grey. */
static inline int fixture_init(vw_gaussians *g, const fixture *f, int n, float jitter, uint64_t seed) {
    vw_rng rng;
    vw_rng_seed(&rng, seed, 7);
    float *xyz = malloc(sizeof(float) * 3 * n);
    if (!xyz) return -1;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++)
            xyz[3 * i + a] = vw_means(&f->truth)[3 * (i % f->truth.n) + a] + jitter * vw_rng_normal(&rng);
    vw_error err;
    int rc = vw_init_from_points(g, xyz, NULL, n, n, &err) == VW_OK ? 0 : -1;
    free(xyz);
    return rc;
}

static inline void fixture_free(fixture *f) {
    for (int v = 0; v < f->n_views; v++)
        free(f->images[v].rgb);
    free(f->images);
    free(f->cams);
    free(f->split);
    vw_gaussians_free(&f->truth);
}

#endif
