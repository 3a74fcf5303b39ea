/* Tests of src/train/init.c: grid k-nearest-neighbour distances against brute force (uniform,
 * clustered with far outliers, flat, duplicates), and the initial Gaussians' values. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "train/init.h"
#include "vw_test.h"

static void brute_knn(float *out, const float *xyz, int n, int k) {
    for (int i = 0; i < n; i++) {
        float best[8];
        for (int j = 0; j < k; j++)
            best[j] = 1e30f;
        for (int o = 0; o < n; o++) {
            if (o == i) continue;
            float d = 0;
            for (int a = 0; a < 3; a++)
                d += (xyz[3 * i + a] - xyz[3 * o + a]) * (xyz[3 * i + a] - xyz[3 * o + a]);
            for (int j = 0; j < k; j++)
                if (d < best[j]) {
                    for (int m = k - 1; m > j; m--)
                        best[m] = best[m - 1];
                    best[j] = d;
                    break;
                }
        }
        double s = 0;
        for (int j = 0; j < k; j++)
            s += sqrt(best[j]);
        out[i] = (float)(s / k);
    }
}

static void check_cloud(const float *xyz, int n) {
    float *a = malloc(sizeof(float) * n), *b = malloc(sizeof(float) * n);
    vw_error err;
    VW_REQUIRE_OK(vw_knn_mean_distance(a, xyz, n, 3, &err), &err);
    brute_knn(b, xyz, n, 3);
    int bad = 0;
    for (int i = 0; i < n; i++)
        if (fabsf(a[i] - fmaxf(b[i], VW_INIT_MIN_DIST)) > 1e-5f * (1 + b[i])) bad++;
    VW_CHECK_INT(bad, 0);
    free(a);
    free(b);
}

static void test_knn_matches_brute_force(void) {
    vw_rng rng;
    vw_rng_seed(&rng, 7, 1);
    int n = 1500;
    float *xyz = malloc(sizeof(float) * 3 * n);
    for (int i = 0; i < 3 * n; i++)
        xyz[i] = vw_rng_uniform(&rng) * 4 - 2;
    check_cloud(xyz, n);
    /* clustered, with far outliers (as COLMAP clouds have) */
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++)
            xyz[3 * i + a] = 0.05f * vw_rng_normal(&rng) + (i % 3 == 0 ? 1.0f : 0.0f);
    for (int a = 0; a < 3; a++)
        xyz[a] = 300.0f, xyz[3 + a] = -250.0f;
    check_cloud(xyz, n);
    /* flat: every z equal */
    for (int i = 0; i < n; i++)
        xyz[3 * i + 2] = 0.5f;
    check_cloud(xyz, n);
    /* duplicates */
    for (int i = 0; i < 30; i++)
        for (int a = 0; a < 3; a++)
            xyz[3 * i + a] = 0.25f;
    check_cloud(xyz, 100);
    free(xyz);
}

static void test_tiny_clouds(void) {
    float xyz[6] = {0, 0, 0, 1, 0, 0}, d[2];
    vw_error err;
    VW_REQUIRE_OK(vw_knn_mean_distance(d, xyz, 2, 3, &err), &err);
    VW_CHECK_NEAR(d[0], 1.0, 1e-6);
    VW_REQUIRE_OK(vw_knn_mean_distance(d, xyz, 1, 3, &err), &err);
    VW_CHECK(d[0] > 0 && isfinite(d[0]));
}

static void test_init_values(void) {
    float xyz[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    uint8_t rgb[12] = {255, 0, 128, 0, 0, 0, 10, 20, 30, 40, 50, 60};
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_init_from_points(&g, xyz, rgb, 4, 10, &err), &err);
    VW_CHECK_INT(g.n, 4);
    VW_CHECK(g.capacity >= 10);
    VW_CHECK_NEAR(vw_sigmoidf(vw_opacity(&g)[2]), 0.1, 1e-6);
    VW_CHECK(vw_quats(&g)[4] == 1 && vw_quats(&g)[5] == 0);
    VW_CHECK_NEAR(0.5f + VW_SH_C0 * vw_sh_dc(&g)[0], 1.0, 1e-6);
    VW_CHECK_NEAR(0.5f + VW_SH_C0 * vw_sh_dc(&g)[2], 128 / 255.0, 1e-6);
    /* point 0: its 3 neighbours are all at distance 1 */
    VW_CHECK_NEAR(vw_log_scales(&g)[0], 0.0, 1e-6);
    VW_CHECK_NEAR(vw_log_scales(&g)[3], logf((1 + sqrtf(2) + sqrtf(2)) / 3), 1e-5);
    vw_gaussians_free(&g);
    float bad[3] = {0, NAN, 0};
    VW_CHECK_FAILS(vw_init_from_points(&g, bad, NULL, 1, 1, &err), &err, VW_ERR_VALUE, "not finite");
    vw_rng rng;
    vw_rng_seed(&rng, 1, 1);
    float lo[3] = {-1, 2, 3}, hi[3] = {1, 3, 5};
    VW_REQUIRE_OK(vw_init_random(&g, 500, lo, hi, 500, &rng, &err), &err);
    int inside = 1;
    for (int i = 0; i < 500; i++)
        for (int a = 0; a < 3; a++)
            inside &= vw_means(&g)[3 * i + a] >= lo[a] && vw_means(&g)[3 * i + a] <= hi[a];
    VW_CHECK(inside);
    vw_gaussians_free(&g);
}

/* A camera at distance 5 on the axis, looking at the origin through 8x6 pixels of focal 20. */
static vw_camera axis_camera(int looking_away) {
    vw_camera c;
    memset(&c, 0, sizeof c);
    c.width = 8, c.height = 6, c.fx = c.fy = 20, c.cx = 4, c.cy = 3;
    const double toward[9] = {1, 0, 0, 0, -1, 0, 0, 0, -1}, away[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(c.R, looking_away ? away : toward, sizeof c.R);
    c.t[2] = looking_away ? -5 : 5; /* -R C, C = (0, 0, 5) */
    return c;
}

/* vw_init_rays: every point lies on the ray of the pixel whose colour it took, from the cube's
 * front face (depth 4) to 4 chords past it (depth 12), most of them past the cube; rays that miss
 * the cube leave their points in it. */
static void test_init_rays(void) {
    vw_camera cams[2] = {axis_camera(0), axis_camera(1)};
    float px[8 * 6 * 3];
    for (int y = 0; y < 6; y++)
        for (int x = 0; x < 8; x++) {
            float *p = px + 3 * (y * 8 + x);
            p[0] = (x + 0.5f) / 8, p[1] = (y + 0.5f) / 6, p[2] = 0.25f;
        }
    vw_image photos[2] = {{8, 6, px, NULL}, {8, 6, px, NULL}};
    const float lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
    vw_rng rng;
    vw_rng_seed(&rng, 3, 1);
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_init_rays(&g, 400, cams, photos, 1, lo, hi, 4, 1, 400, &rng, &err), &err);
    int on_ray = 1, in_depth = 1, past = 0;
    for (int i = 0; i < g.n; i++) {
        const float *m = vw_means(&g) + 3 * i, *dc = vw_sh_dc(&g) + 3 * i;
        double z = 5 - m[2], u = 20 * m[0] / z + 4, v = -20 * m[1] / z + 3; /* the camera's frame */
        int x = (int)floor(u), y = (int)floor(v);
        in_depth &= z > 4 - 1e-4 && z < 12 + 1e-4;
        past += z > 6;
        on_ray &= x >= 0 && x < 8 && y >= 0 && y < 6 && fabs(u - (x + 0.5)) < 1e-3 && fabs(v - (y + 0.5)) < 1e-3 &&
                  fabs(0.5 + VW_SH_C0 * dc[0] - (x + 0.5) / 8) < 1.0 / 255 &&
                  fabs(0.5 + VW_SH_C0 * dc[1] - (y + 0.5) / 6) < 1.0 / 255;
    }
    VW_CHECK(on_ray);
    VW_CHECK(in_depth);
    printf("rays: %d of %d points past the cube (3/4 expected)\n", past, g.n);
    VW_CHECK(past > g.n / 2 && past < g.n * 9 / 10);
    vw_gaussians_free(&g);
    /* a camera looking away: no ray meets the cube, its points fall back into it */
    VW_REQUIRE_OK(vw_init_rays(&g, 50, cams + 1, photos + 1, 1, lo, hi, 4, 1, 50, &rng, &err), &err);
    int inside = 1;
    for (int i = 0; i < 50 * 3; i++)
        inside &= vw_means(&g)[i] >= -1 && vw_means(&g)[i] <= 1;
    VW_CHECK(inside);
    vw_gaussians_free(&g);
    photos[0].width = 7; /* a photo that does not fit its camera */
    VW_CHECK_FAILS(vw_init_rays(&g, 10, cams, photos, 1, lo, hi, 4, 1, 10, &rng, &err), &err, VW_ERR_VALUE, "view 0");
}

int main(void) {
    VW_RUN(test_knn_matches_brute_force);
    VW_RUN(test_tiny_clouds);
    VW_RUN(test_init_values);
    VW_RUN(test_init_rays);
    return vw_test_finish();
}
