/* Tests of src/train/adam.c: one update against a double-precision scalar Adam, per-group rates
 * (a zero rate freezes its group), convergence on a quadratic, and the means' rate schedule. */
#include <stdlib.h>

#include "train/adam.h"
#include "vw_test.h"

static float value_of(int k, size_t j) { return 0.1f * (float)(k + 1) + 0.01f * (float)(j % 17); }
static float grad_of(int k, size_t j, int step) { return 0.3f * sinf((float)(j + 7 * k + 13 * step)); }

static void test_matches_scalar_adam(void) {
    vw_error err;
    int n = 5000; /* more than one pool task */
    vw_gaussians p, g;
    vw_adam a;
    VW_REQUIRE_OK(vw_gaussians_init(&p, n, n, &err), &err);
    VW_REQUIRE_OK(vw_gaussians_init(&g, n, n, &err), &err);
    VW_REQUIRE_OK(vw_adam_init(&a, n, n, 0, 0, 0, &err), &err);
    for (int k = 0; k < VW_G_COUNT; k++)
        for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j++) p.group[k][j] = value_of(k, j);
    float lr[VW_G_COUNT] = {1e-3f, 5e-3f, 1e-3f, 0.05f, 2.5e-3f, 0.0f};
    vw_pool *pool = vw_pool_new(2);
    int steps = 4;
    for (int s = 0; s < steps; s++) {
        for (int k = 0; k < VW_G_COUNT; k++)
            for (size_t j = 0; j < (size_t)n * vw_group_width[k]; j++) g.group[k][j] = grad_of(k, j, s);
        vw_adam_step(&p, &a, &g, lr, pool);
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
        for (int j = 0; j < 9; j++) g.group[VW_G_MEANS][j] = 2 * (p.group[VW_G_MEANS][j] - target[j]);
        vw_adam_step(&p, &a, &g, lr, NULL);
    }
    for (int j = 0; j < 9; j++) VW_CHECK_NEAR(p.group[VW_G_MEANS][j], target[j], 1e-2);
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
    VW_RUN(test_converges_on_quadratic);
    VW_RUN(test_means_schedule);
    return vw_test_finish();
}
