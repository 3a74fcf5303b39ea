/* The per-Gaussian batch kernels (gauss_simd.h): a Gaussian's result must not depend on the other
 * lanes of its batch nor on the batch's size, bit for bit, or the gradients would change with the
 * thread count. Each kernel runs on batches of scattered ids of every size 1..8 and is compared
 * with the same kernel one Gaussian at a time (the single-Gaussian API, which the
 * finite-difference tests check), on a scene that has culled, near-plane and clamped Gaussians. */
#include <stdlib.h>
#include <string.h>

#include "raster_scenes.h"
#include "splat/raster_internal.h"
#include "vw_test.h"

#define N 203

static vw__gparams params_of(const vw_gaussians *g) {
    return (vw__gparams){vw_means(g), vw_log_scales(g), vw_quats(g), vw_sh_dc(g), vw_sh_rest(g)};
}

/* Batches of sizes 1, 2, ..., 8, 1, 2, ... over a permutation of 0..N-1; calls fn on each. */
static int next_batch(vw__gbatch *b, int *pos, const int *perm) {
    if (*pos >= N) return 0;
    int size = 1 + (b->n % VW__GB);
    b->n = 0;
    while (b->n < size && *pos < N)
        b->ids[b->n++] = perm[(*pos)++];
    return 1;
}

static void make_perm(int *perm, scene_rng *r) {
    for (int i = 0; i < N; i++)
        perm[i] = i;
    for (int i = N - 1; i > 0; i--) {
        int j = (int)(rng_uniform(r) * (i + 1)) % (i + 1), x = perm[i];
        perm[i] = perm[j], perm[j] = x;
    }
}

/* A mixed random scene of N Gaussians before a 90x70 camera, and two zeroed gradient blocks;
 * 0 (a failed check) when out of memory. */
static int setup(scene_rng *r, vw__cam *c, vw_gaussians *g, vw_gaussians *d1, vw_gaussians *d2) {
    vw_camera cam;
    scene_camera(&cam, r, 90, 70);
    vw__cam_from_camera(c, &cam);
    vw_error err;
    if (vw_gaussians_init(g, N, N, &err) != VW_OK || vw_gaussians_init(d1, N, N, &err) != VW_OK ||
        vw_gaussians_init(d2, N, N, &err) != VW_OK) {
        vw_test_fail(__FILE__, __LINE__, "%s", err.msg);
        return 0;
    }
    scene_fill(g, r, &cam, SCENE_MIXED, 3.0);
    return 1;
}

static void test_projection_lanes(void) {
    scene_rng r = {5};
    vw__cam c;
    vw_gaussians g, d1, d2;
    VW_REQUIRE(setup(&r, &c, &g, &d1, &d2));
    int perm[N], kept = 0;
    make_perm(perm, &r);
    vw__gparams gp = params_of(&g);
    vw__proj one[N];
    float d_2d[N][5];
    for (int i = 0; i < N; i++) {
        vw__project(one + i, vw_means(&g) + 3 * i, vw_log_scales(&g) + 3 * i, vw_quats(&g) + 4 * i, &c);
        kept += one[i].radius > 0;
        for (int k = 0; k < 5; k++)
            d_2d[i][k] = (float)rng_range(&r, -1, 1);
    }
    VW_CHECK(kept > N / 3 && kept < N);
    vw__gbatch b = {0, {0}};
    int pos = 0, same = 1;
    while (next_batch(&b, &pos, perm)) {
        vw__proj p[VW__GB];
        vw__project_batch(p, &b, &gp, &c);
        for (int l = 0; l < b.n; l++) {
            const vw__proj *o = one + b.ids[l];
            same &= p[l].radius == o->radius;
            if (o->radius > 0) same &= memcmp(p + l, o, sizeof *o) == 0;
        }
    }
    VW_CHECK(same);
    /* backward, for the kept ones */
    vw__ggrads dp = {vw_means(&d2), vw_log_scales(&d2), vw_quats(&d2), NULL, NULL};
    b.n = 0, pos = 0;
    while (next_batch(&b, &pos, perm)) {
        vw__gbatch k = {0, {0}};
        float rows[VW__GB][5];
        for (int l = 0; l < b.n; l++)
            if (one[b.ids[l]].radius > 0) memcpy(rows[k.n], d_2d[b.ids[l]], sizeof rows[0]), k.ids[k.n++] = b.ids[l];
        if (k.n) vw__project_backward_batch(&dp, &k, rows[0], 5, &gp, &c);
    }
    for (int i = 0; i < N; i++)
        if (one[i].radius > 0)
            vw__project_backward(vw_means(&d1) + 3 * i, vw_log_scales(&d1) + 3 * i, vw_quats(&d1) + 4 * i, d_2d[i],
                                 d_2d[i] + 2, vw_means(&g) + 3 * i, vw_log_scales(&g) + 3 * i, vw_quats(&g) + 4 * i,
                                 &c);
    size_t bytes = (size_t)N * vw_gaussians_stride() * sizeof(float);
    VW_CHECK(memcmp(d1.block, d2.block, bytes) == 0);
    double norm = 0;
    for (int i = 0; i < 3 * N; i++)
        norm += fabs(vw_means(&d1)[i]);
    VW_CHECK(norm > 0);
    vw_gaussians_free(&g), vw_gaussians_free(&d1), vw_gaussians_free(&d2);
}

static void test_sh_lanes(void) {
    scene_rng r = {6};
    vw__cam c;
    vw_gaussians g, d1, d2;
    VW_REQUIRE(setup(&r, &c, &g, &d1, &d2));
    vw__gparams gp = params_of(&g);
    int perm[N];
    make_perm(perm, &r);
    for (int degree = 0; degree <= VW_SH_MAX_DEGREE; degree++) {
        vw_gaussians_zero(&d1), vw_gaussians_zero(&d2);
        float one[N][3], d_rgb[N][3];
        uint8_t cl1[N], cl2[N];
        int clamped = 0;
        for (int i = 0; i < N; i++) {
            const float *m = vw_means(&g) + 3 * i;
            float dir[3] = {m[0] - c.center[0], m[1] - c.center[1], m[2] - c.center[2]};
            size_t ro = (size_t)3 * VW_SH_REST_COEFFS * i;
            vw__sh_color(one[i], cl1 + i, degree, dir, vw_sh_dc(&g) + 3 * i, vw_sh_rest(&g) + ro);
            clamped += cl1[i] != 0;
            for (int k = 0; k < 3; k++)
                d_rgb[i][k] = (float)rng_range(&r, -1, 1);
            vw__sh_color_backward(vw_sh_dc(&d1) + 3 * i, vw_sh_rest(&d1) + ro, vw_means(&d1) + 3 * i, d_rgb[i], cl1[i],
                                  degree, dir, vw_sh_rest(&g) + ro);
        }
        VW_CHECK(clamped > 0 && clamped < N);
        vw__ggrads dp = {vw_means(&d2), NULL, NULL, vw_sh_dc(&d2), vw_sh_rest(&d2)};
        vw__gbatch b = {0, {0}};
        int pos = 0, same = 1;
        while (next_batch(&b, &pos, perm)) {
            float rgb[VW__GB][3], rows[VW__GB][3];
            vw__sh_color_batch(rgb, cl2, &b, degree, c.center, &gp);
            for (int l = 0; l < b.n; l++) {
                same &= memcmp(rgb[l], one[b.ids[l]], sizeof rgb[l]) == 0 && cl2[b.ids[l]] == cl1[b.ids[l]];
                memcpy(rows[l], d_rgb[b.ids[l]], sizeof rows[l]);
            }
            vw__sh_color_backward_batch(&dp, &b, rows[0], 3, cl2, degree, c.center, &gp);
        }
        VW_CHECK(same);
        size_t bytes = (size_t)N * vw_gaussians_stride() * sizeof(float);
        VW_CHECK(memcmp(d1.block, d2.block, bytes) == 0);
    }
    vw_gaussians_free(&g), vw_gaussians_free(&d1), vw_gaussians_free(&d2);
}

int main(void) {
    VW_RUN(test_projection_lanes);
    VW_RUN(test_sh_lanes);
    return vw_test_finish();
}
