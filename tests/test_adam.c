/* Tests of src/train/adam.c: one update against a double-precision scalar Adam, per-group rates
 * (a zero rate freezes its group), the SH-rest prefix update against the full one,
 * the consuming update (zeroes the gradient it read) against the plain one, convergence on a quadratic, and the means'
 * rate schedule. */
#include <stdlib.h>
#include <string.h>

#include "train/adam.h"
#include "vw_test.h"

static float value_of(int k, size_t j) {
    return 0.1f * (float)(k + 1) + 0.01f * (float)(j % 17);
}
static float grad_of(int k, size_t j, int step) {
    return 0.3f * sinf((float)(j + 7 * k + 13 * step));
}

static void test_matches_scalar_adam(void) {
    vw_error err;
    int n = 5000; /* more than one pool task */
    vw_gaussians p, g;
    vw_adam a;
    VW_REQUIRE_OK(vw_gaussians_init(&p, n, n, &err), &err);
    VW_REQUIRE_OK(vw_gaussians_init(&g, n, n, &err), &err);
    VW_REQUIRE_OK(vw_adam_init(&a, n, n, 0, 0, 0, &err), &err);
    for (int k = 0; k < VW_G_COUNT; k++)
        for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j++)
            p.group[k][j] = value_of(k, j);
    float lr[VW_G_COUNT] = {1e-3f, 5e-3f, 1e-3f, 0.05f, 2.5e-3f, 0.0f};
    vw_pool *pool = vw_pool_new(2);
    int steps = 4;
    for (int s = 0; s < steps; s++) {
        for (int k = 0; k < VW_G_COUNT; k++)
            for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j++)
                g.group[k][j] = grad_of(k, j, s);
        vw_adam_step(&p, &a, &g, lr, VW_SH_REST_COEFFS, pool);
    }
    VW_CHECK_INT(a.t, steps);
    double max_err = 0;
    for (int k = 0; k < VW_G_COUNT; k++)
        for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j += 97) {
            double x = value_of(k, j), m = 0, v = 0;
            for (int s = 1; s <= steps; s++) {
                double gj = grad_of(k, j, s - 1);
                m = 0.9 * m + 0.1 * gj;
                v = 0.999 * v + 0.001 * gj * gj;
                double mh = m / (1 - pow(0.9, s)), vh = v / (1 - pow(0.999, s));
                x -= lr[k] * mh / (sqrt(vh) + 1e-15);
            }
            double e = fabs(x - p.group[k][j]);
            if (e > max_err) max_err = e;
        }
    VW_CHECK(max_err < 1e-6);
    /* A zero rate leaves the group as it was. */
    VW_CHECK(p.group[VW_G_SH_REST][123] == value_of(VW_G_SH_REST, 123));
    vw_pool_free(pool);
    vw_adam_free(&a);
    vw_gaussians_free(&p);
    vw_gaussians_free(&g);
}

/* 1 when two runs hold the same bits: parameters and both moments of all n Gaussians. */
static int same_state(const vw_gaussians p[2], const vw_adam a[2], int n) {
    int same = 1;
    for (int k = 0; k < VW_G_COUNT; k++) {
        size_t bytes = (size_t)n * vw_group_width[k] * sizeof(float);
        same &= memcmp(p[0].group[k], p[1].group[k], bytes) == 0;
        same &= memcmp(a[0].m.group[k], a[1].m.group[k], bytes) == 0;
        same &= memcmp(a[0].v.group[k], a[1].v.group[k], bytes) == 0;
    }
    return same;
}

/* Updating only a prefix of the SH-rest coefficients gives the same bits as updating all of them
 * when the others have zero gradients and zero moments (the trainer's inactive SH bands), and
 * leaves those others untouched. */
static void test_sh_rest_prefix_is_exact(void) {
    vw_error err;
    int n = 4500, live = 3; /* degree 1 */
    vw_gaussians p[2], g;
    vw_adam a[2];
    VW_REQUIRE_OK(vw_gaussians_init(&g, n, n, &err), &err);
    for (int r = 0; r < 2; r++) {
        VW_REQUIRE_OK(vw_gaussians_init(&p[r], n, n, &err), &err);
        VW_REQUIRE_OK(vw_adam_init(&a[r], n, n, 0, 0, 0, &err), &err);
        for (int k = 0; k < VW_G_COUNT; k++)
            for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j++)
                p[r].group[k][j] = value_of(k, j) - 0.2f;
    }
    float lr[VW_G_COUNT] = {1e-3f, 5e-3f, 1e-3f, 0.05f, 2.5e-3f, 1.25e-4f};
    vw_pool *pool = vw_pool_new(2);
    size_t w = (size_t)vw_group_width[VW_G_SH_REST];
    for (int s = 0; s < 3; s++) {
        for (int k = 0; k < VW_G_COUNT; k++)
            for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j++)
                g.group[k][j] = k == VW_G_SH_REST && j % w >= 3 * (size_t)live ? 0.0f : grad_of(k, j, s);
        vw_adam_step(&p[0], &a[0], &g, lr, VW_SH_REST_COEFFS, pool);
        vw_adam_step(&p[1], &a[1], &g, lr, live, s == 1 ? NULL : pool);
    }
    VW_CHECK(same_state(p, a, n));
    VW_CHECK(p[1].group[VW_G_SH_REST][w + 3 * live] == value_of(VW_G_SH_REST, w + 3 * live) - 0.2f);
    VW_CHECK(p[1].group[VW_G_SH_REST][w + 3 * live - 1] != value_of(VW_G_SH_REST, w + 3 * live - 1) - 0.2f);
    vw_pool_free(pool);
    for (int r = 0; r < 2; r++) {
        vw_adam_free(&a[r]);
        vw_gaussians_free(&p[r]);
    }
    vw_gaussians_free(&g);
}

/* vw_adam_step_consume gives the bits of vw_adam_step and leaves the gradient it read +0: every
 * float of the live prefix (a frozen group's too), none past it. */
static void test_consume_zeroes_what_it_read(void) {
    vw_error err;
    int n = 4500, live = 8;
    vw_gaussians p[2], g[2];
    vw_adam a[2];
    for (int r = 0; r < 2; r++) {
        VW_REQUIRE_OK(vw_gaussians_init(&p[r], n, n, &err), &err);
        VW_REQUIRE_OK(vw_gaussians_init(&g[r], n, n, &err), &err);
        VW_REQUIRE_OK(vw_adam_init(&a[r], n, n, 0, 0, 0, &err), &err);
        for (int k = 0; k < VW_G_COUNT; k++)
            for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j++)
                p[r].group[k][j] = value_of(k, j);
    }
    float lr[VW_G_COUNT] = {1e-3f, 5e-3f, 0.0f, 0.05f, 2.5e-3f, 1.25e-4f}; /* quaternions frozen */
    vw_pool *pool = vw_pool_new(2);
    size_t w = (size_t)vw_group_width[VW_G_SH_REST];
    int zeroed = 1, rest_kept = 1;
    for (int s = 0; s < 3; s++) {
        for (int r = 0; r < 2; r++)
            for (int k = 0; k < VW_G_COUNT; k++)
                for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j++)
                    g[r].group[k][j] = grad_of(k, j, s);
        vw_adam_step(&p[0], &a[0], &g[0], lr, live, pool);
        vw_adam_step_consume(&p[1], &a[1], &g[1], lr, live, s == 1 ? NULL : pool);
        for (int k = 0; k < VW_G_COUNT; k++)
            for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j++) {
                int read = k != VW_G_SH_REST || j % w < 3 * (size_t)live;
                if (read)
                    zeroed &= g[1].group[k][j] == 0 && !signbit(g[1].group[k][j]);
                else
                    rest_kept &= g[1].group[k][j] == grad_of(k, j, s);
            }
    }
    VW_CHECK(zeroed);
    VW_CHECK(rest_kept);
    VW_CHECK(same_state(p, a, n));
    vw_pool_free(pool);
    for (int r = 0; r < 2; r++) {
        vw_adam_free(&a[r]);
        vw_gaussians_free(&p[r]);
        vw_gaussians_free(&g[r]);
    }
}

static void test_converges_on_quadratic(void) {
    vw_error err;
    vw_gaussians p, g;
    vw_adam a;
    VW_REQUIRE_OK(vw_gaussians_init(&p, 3, 3, &err), &err);
    VW_REQUIRE_OK(vw_gaussians_init(&g, 3, 3, &err), &err);
    VW_REQUIRE_OK(vw_adam_init(&a, 3, 3, 0, 0, 0, &err), &err);
    float lr[VW_G_COUNT] = {0.01f, 0, 0, 0, 0, 0};
    float target[9] = {1, -2, 0.5f, 3, 0, -1, 0.25f, 0.75f, -0.5f};
    for (int s = 0; s < 3000; s++) {
        for (int j = 0; j < 9; j++)
            g.group[VW_G_MEANS][j] = 2 * (p.group[VW_G_MEANS][j] - target[j]);
        vw_adam_step(&p, &a, &g, lr, VW_SH_REST_COEFFS, NULL);
    }
    for (int j = 0; j < 9; j++)
        VW_CHECK_NEAR(p.group[VW_G_MEANS][j], target[j], 1e-2);
    vw_adam_free(&a);
    vw_gaussians_free(&p);
    vw_gaussians_free(&g);
}

static void test_means_schedule(void) {
    VW_CHECK_NEAR(vw_means_lr(1.6e-4f, 1.6e-6f, 2.0f, 0, 30000), 3.2e-4, 1e-9);
    VW_CHECK_NEAR(vw_means_lr(1.6e-4f, 1.6e-6f, 2.0f, 30000, 30000), 3.2e-6, 1e-11);
    VW_CHECK_NEAR(vw_means_lr(1.6e-4f, 1.6e-6f, 1.0f, 15000, 30000), 1.6e-5, 1e-10); /* geometric midpoint */
    VW_CHECK_NEAR(vw_means_lr(1.6e-4f, 1.6e-6f, 1.0f, 40000, 30000), 1.6e-6, 1e-12);
}

int main(void) {
    VW_RUN(test_matches_scalar_adam);
    VW_RUN(test_sh_rest_prefix_is_exact);
    VW_RUN(test_consume_zeroes_what_it_read);
    VW_RUN(test_converges_on_quadratic);
    VW_RUN(test_means_schedule);
    return vw_test_finish();
}
