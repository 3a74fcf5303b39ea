/* Tests of src/train/loss.c: the separable SSIM against the direct double-precision window, the
 * backward against finite differences of the oracle (L1 and SSIM parts on their own), identical
 * images, and thread-count independence. */
#include <stdlib.h>

#include "train/loss.h"
#include "vw_test.h"

#define W 29
#define H 19 /* not a multiple of the 8-row task block */

static unsigned rng_state = 12345u;
static float frand(void) {
    rng_state = rng_state * 1664525u + 1013904223u;
    return (float)((rng_state >> 8) & 0xffffff) / (float)0x1000000;
}

/* A smooth-ish random image: low-frequency pattern plus noise, in [0, 1]. */
static void make_image(float *img, float phase) {
    for (int r = 0; r < H; r++)
        for (int c = 0; c < W; c++)
            for (int ch = 0; ch < 3; ch++) {
                float v = 0.5f + 0.3f * sinf(0.3f * (float)c + phase * (float)(ch + 1)) * cosf(0.2f * (float)r) +
                          0.15f * (frand() - 0.5f);
                img[((size_t)r * W + c) * 3 + ch] = v;
            }
}

static double l1_double(const float *x, const float *y) {
    double s = 0;
    for (int i = 0; i < W * H * 3; i++)
        s += fabs((double)x[i] - y[i]);
    return s / (W * H * 3);
}

static void test_window_sums_to_one(void) {
    float g[VW_SSIM_WINDOW];
    vw_ssim_window(g);
    double s = 0;
    for (int i = 0; i < VW_SSIM_WINDOW; i++)
        s += g[i];
    VW_CHECK_NEAR(s, 1.0, 1e-6);
    VW_CHECK(g[5] > g[4] && g[4] == g[6]);
}

static void test_identical_images(void) {
    float *x = malloc(sizeof(float) * W * H * 3);
    make_image(x, 0.3f);
    vw_loss_tape tape;
    vw_loss_tape_init(&tape);
    vw_loss_value v;
    vw_error err;
    VW_REQUIRE_OK(vw_loss_forward(&v, &tape, x, x, W, H, VW_LOSS_SSIM_LAMBDA, NULL, &err), &err);
    VW_CHECK_NEAR(v.ssim, 1.0, 1e-6);
    VW_CHECK_NEAR(v.l1, 0.0, 0.0);
    VW_CHECK_NEAR(v.loss, 0.0, 1e-6);
    VW_CHECK_NEAR(vw_ssim_reference(x, x, W, H), 1.0, 1e-12);
    VW_CHECK_NEAR(vw_psnr(v.mse), 99.0, 0.0);
    vw_loss_tape_free(&tape);
    free(x);
}

static void test_fast_matches_reference(void) {
    float *x = malloc(sizeof(float) * W * H * 3), *y = malloc(sizeof(float) * W * H * 3);
    make_image(x, 0.1f);
    make_image(y, 0.7f);
    vw_loss_tape tape;
    vw_loss_tape_init(&tape);
    vw_loss_value v;
    vw_error err;
    VW_REQUIRE_OK(vw_loss_forward(&v, &tape, x, y, W, H, VW_LOSS_SSIM_LAMBDA, NULL, &err), &err);
    double ref = vw_ssim_reference(x, y, W, H);
    VW_CHECK_NEAR(v.ssim, ref, 1e-5);
    VW_CHECK(ref < 0.9); /* the images differ: the test means something */
    VW_CHECK_NEAR(v.l1, l1_double(x, y), 1e-6);
    VW_CHECK_NEAR(v.loss, 0.8 * l1_double(x, y) + 0.2 * (1 - ref), 1e-5);
    vw_loss_tape_free(&tape);
    free(x);
    free(y);
}

/* Central differences of the double-precision oracle at sample pixels (border and interior). */
static void check_fd(float lambda) {
    float *x = malloc(sizeof(float) * W * H * 3), *y = malloc(sizeof(float) * W * H * 3);
    float *d_x = malloc(sizeof(float) * W * H * 3);
    make_image(x, 0.2f);
    make_image(y, 0.9f);
    /* Keep |x - y| away from the L1 kink. */
    for (int i = 0; i < W * H * 3; i++)
        if (fabsf(x[i] - y[i]) < 0.01f) x[i] = y[i] + 0.02f;
    vw_loss_tape tape;
    vw_loss_tape_init(&tape);
    vw_loss_value v;
    vw_error err;
    VW_REQUIRE_OK(vw_loss_forward(&v, &tape, x, y, W, H, lambda, NULL, &err), &err);
    vw_loss_backward(d_x, &tape, NULL);
    const int samples[][2] = {{0, 0},  {0, W - 1}, {H - 1, 0}, {H - 1, W - 1}, {3, 4},
                              {9, 14}, {H / 2, 1}, {2, W - 3}, {12, 20}};
    double max_rel = 0;
    for (size_t s = 0; s < sizeof samples / sizeof samples[0]; s++)
        for (int ch = 0; ch < 3; ch++) {
            size_t i = ((size_t)samples[s][0] * W + samples[s][1]) * 3 + ch;
            float x0 = x[i], eps = 1e-3f;
            x[i] = x0 + eps;
            float up = x[i];
            double lp = (1 - lambda) * l1_double(x, y) + lambda * (1 - vw_ssim_reference(x, y, W, H));
            x[i] = x0 - eps;
            float dn = x[i];
            double lm = (1 - lambda) * l1_double(x, y) + lambda * (1 - vw_ssim_reference(x, y, W, H));
            x[i] = x0;
            double fd = (lp - lm) / ((double)up - dn);
            double rel = fabs(fd - d_x[i]) / (fabs(fd) + 1e-3 / (W * H * 3));
            if (rel > max_rel) max_rel = rel;
            VW_CHECK_NEAR(d_x[i], fd, 2e-3 * fabs(fd) + 1e-8);
        }
    printf("  lambda %.1f: max relative FD error %.2e\n", lambda, max_rel);
    vw_loss_tape_free(&tape);
    free(x);
    free(y);
    free(d_x);
}

static void test_fd_l1_part(void) {
    check_fd(0.0f);
}
static void test_fd_ssim_part(void) {
    check_fd(1.0f);
}
static void test_fd_combined(void) {
    check_fd(VW_LOSS_SSIM_LAMBDA);
}

static void test_threads_give_identical_bits(void) {
    float *x = malloc(sizeof(float) * W * H * 3), *y = malloc(sizeof(float) * W * H * 3);
    float *d1 = malloc(sizeof(float) * W * H * 3), *d2 = malloc(sizeof(float) * W * H * 3);
    make_image(x, 0.4f);
    make_image(y, 1.1f);
    vw_pool *pool = vw_pool_new(2);
    VW_REQUIRE(pool);
    vw_loss_tape tape;
    vw_loss_tape_init(&tape);
    vw_loss_value v1, v2;
    vw_error err;
    VW_REQUIRE_OK(vw_loss_forward(&v1, &tape, x, y, W, H, VW_LOSS_SSIM_LAMBDA, NULL, &err), &err);
    vw_loss_backward(d1, &tape, NULL);
    VW_REQUIRE_OK(vw_loss_forward(&v2, &tape, x, y, W, H, VW_LOSS_SSIM_LAMBDA, pool, &err), &err);
    vw_loss_backward(d2, &tape, pool);
    VW_CHECK(v1.loss == v2.loss && v1.ssim == v2.ssim);
    VW_CHECK(memcmp(d1, d2, sizeof(float) * W * H * 3) == 0);
    vw_pool_free(pool);
    vw_loss_tape_free(&tape);
    free(x);
    free(y);
    free(d1);
    free(d2);
}

int main(void) {
    VW_RUN(test_window_sums_to_one);
    VW_RUN(test_identical_images);
    VW_RUN(test_fast_matches_reference);
    VW_RUN(test_fd_l1_part);
    VW_RUN(test_fd_ssim_part);
    VW_RUN(test_fd_combined);
    VW_RUN(test_threads_give_identical_bits);
    return vw_test_finish();
}
