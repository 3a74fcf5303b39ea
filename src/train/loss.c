/* loss.c: 0.8 * L1 + 0.2 * (1 - SSIM) with a separable 11x11 Gaussian window, forward and backward.
 *
 * Per channel and pixel p, with mu_x = G*x, mu_y = G*y, e_xx = G*x^2, e_yy = G*y^2, e_xy = G*(xy):
 *   s_xx = e_xx - mu_x^2, s_yy = e_yy - mu_y^2, s_xy = e_xy - mu_x mu_y
 *   A1 = 2 mu_x mu_y + C1, A2 = 2 s_xy + C2, B1 = mu_x^2 + mu_y^2 + C1, B2 = s_xx + s_yy + C2
 *   S = A1 A2 / (B1 B2)
 * Taking S as a function of (mu_x, e_xx, e_xy) with y fixed:
 *   dS/de_xy = 2 A1 / (B1 B2)
 *   dS/de_xx = -S / B2
 *   dS/dmu_x = 2 mu_y (A2 - A1) / (B1 B2) - 2 mu_x S / B1 + 2 mu_x S / B2
 * and dSSIM/dx_q = G*(dS/dmu_x)_q + 2 x_q G*(dS/de_xx)_q + y_q G*(dS/de_xy)_q, all divided by N.
 * e_xx and e_yy enter only through their sum (B2 = e_xx + e_yy - mu_x^2 - mu_y^2 + C2), so the
 * forward blurs x^2 + y^2 as one statistic.
 */
#include "train/loss.h"

#include "core/simd.h" /* VW_HAVE_SIMD_CLONES: the condition under which clones are built */

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define ROWS_PER_TASK 8 /* rows of one pool task: small enough to balance two threads at 64 px */
#define HALF (VW_SSIM_WINDOW / 2)
#define N_Q 4      /* statistics per channel: x, y, x^2 + y^2, xy */
#define N_STATS 12 /* N_Q x 3 channels */
#define N_DMAP 9   /* 3 derivative maps x 3 channels */
#define PSNR_EXACT 99.0f

/* The row passes get an x86-64-v3 clone (AVX2 with FMA) and an AVX2 clone beside the default
 * SSE4.2 build, chosen at run time. CMakeLists.txt builds this file with -ffp-contract=fast, so
 * the x86-64-v3 clone fuses each blur tap's multiply and add (one rounding instead of two); the
 * AVX2 and default clones have no FMA, so their bits stay equal to each other. Every clone sums
 * the taps in the same order, so one machine always gives one result. Measured on the Zen 4 here
 * (bench_loss, 1 thread, back to back): the FMA clone 5-12% under the AVX2 one; an x86-64-v4
 * (AVX-512) clone was no faster than AVX2 (512-bit operations run as two halves on Zen 4). */
#if VW_HAVE_SIMD_CLONES
#define LOSS_CLONES __attribute__((target_clones("arch=x86-64-v3", "avx2", "default")))
#else
#define LOSS_CLONES
#endif

void vw_ssim_window(float w[VW_SSIM_WINDOW]) {
    double g[VW_SSIM_WINDOW], sum = 0;
    for (int i = 0; i < VW_SSIM_WINDOW; i++) {
        double d = i - HALF;
        g[i] = exp(-d * d / (2.0 * (double)VW_SSIM_SIGMA * (double)VW_SSIM_SIGMA));
        sum += g[i];
    }
    for (int i = 0; i < VW_SSIM_WINDOW; i++)
        w[i] = (float)(g[i] / sum);
}

void vw_loss_tape_init(vw_loss_tape *tape) {
    memset(tape, 0, sizeof *tape);
}

void vw_loss_tape_free(vw_loss_tape *tape) {
    free(tape->scratch);
    free(tape->stats);
    free(tape->dmap_h);
    free(tape->partial);
    memset(tape, 0, sizeof *tape);
}

static int n_row_tasks(int height) {
    return (height + ROWS_PER_TASK - 1) / ROWS_PER_TASK;
}

/* Floats of one task's scratch: N_STATS padded rows and N_STATS row accumulators. */
static size_t scratch_floats(int width) {
    return (size_t)N_STATS * ((size_t)width + 2 * HALF) + (size_t)N_STATS * width;
}

static vw_status tape_reserve(vw_loss_tape *tape, int width, int height, vw_error *err) {
    size_t px = (size_t)width * (size_t)height;
    int tasks = n_row_tasks(height);
    size_t scratch = (size_t)tasks * scratch_floats(width);
    if (px > tape->capacity_px || scratch > tape->capacity_scratch) {
        free(tape->stats);
        free(tape->dmap_h);
        free(tape->scratch);
        tape->stats = malloc(px * N_STATS * sizeof(float));
        tape->dmap_h = malloc(px * N_DMAP * sizeof(float));
        tape->scratch = malloc(scratch * sizeof(float));
        tape->capacity_px = px;
        tape->capacity_scratch = scratch;
        if (!tape->stats || !tape->dmap_h || !tape->scratch) {
            tape->capacity_px = tape->capacity_scratch = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the loss buffers for %dx%d", width, height);
        }
    }
    if (tasks > tape->capacity_tasks) {
        free(tape->partial);
        tape->partial = malloc((size_t)tasks * 4 * sizeof(double));
        tape->capacity_tasks = tasks;
        if (!tape->partial) {
            tape->capacity_tasks = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the loss buffers");
        }
    }
    return VW_OK;
}

typedef struct pass_ctx {
    const vw_loss_tape *tape;
    float g[VW_SSIM_WINDOW];
    float *d_x; /* backward output */
} pass_ctx;

static void row_range(int *r0, int *r1, int task, int height) {
    *r0 = task * ROWS_PER_TASK;
    *r1 = *r0 + ROWS_PER_TASK < height ? *r0 + ROWS_PER_TASK : height;
}

/* out[c] = sum_k g[k] src[c + k] over a row padded with HALF zeros on each side, the taps added
 * in order k = 0..10 to a register (the loop over c vectorises, each out[c] the same sum in the
 * same order whatever the vector width). */
static inline void blur_row_h(float *restrict out, const float *restrict padded, const float *restrict g, int w) {
    for (int c = 0; c < w; c++) {
        float a = 0;
        for (int k = 0; k < VW_SSIM_WINDOW; k++)
            a += g[k] * padded[c + k];
        out[c] = a;
    }
}

/* out[c] = sum_k g[k] plane[r + k - HALF][c], rows outside the image being zero (left out of
 * the sum), again in order of k. */
static inline void blur_row_v(float *restrict out, const float *restrict plane, const float *restrict g, int r, int w,
                              int h) {
    int k0 = r - HALF < 0 ? HALF - r : 0, k1 = r + HALF >= h ? HALF + (h - 1 - r) : 2 * HALF;
    if (k0 == 0 && k1 == 2 * HALF) { /* all 11 rows inside: a fixed trip count that unrolls */
        const float *src = plane + (size_t)(r - HALF) * w;
        for (int c = 0; c < w; c++) {
            float a = 0;
            for (int k = 0; k < VW_SSIM_WINDOW; k++)
                a += g[k] * src[(size_t)k * w + c];
            out[c] = a;
        }
        return;
    }
    for (int c = 0; c < w; c++) {
        float a = 0;
        for (int k = k0; k <= k1; k++)
            a += g[k] * plane[(size_t)(r + k - HALF) * w + c];
        out[c] = a;
    }
}

#define SUM_LANES 8 /* partial sums of a row, one per lane, added in lane order at the end */

/* Sum of x[0..n): SUM_LANES running sums (lane j takes x[j], x[j + 8], ...), then the lanes in
 * order: the same bits in every clone (the lane loop is one vector add), unlike a running sum in
 * column order, which GCC may not vectorise (it keeps the order of the additions). */
static inline float sum_lanes(const float *restrict x, int n) {
    float acc[SUM_LANES] = {0};
    int c = 0;
    for (; c + SUM_LANES <= n; c += SUM_LANES)
        for (int j = 0; j < SUM_LANES; j++)
            acc[j] += x[c + j];
    for (int j = 0; c < n; c++, j++)
        acc[j] += x[c];
    float s = 0;
    for (int j = 0; j < SUM_LANES; j++)
        s += acc[j];
    return s;
}

/* The same for |x - y| and (x - y)^2 over n floats, in GCC vector extensions (the loop over
 * lanes with two sums did not vectorise). */
typedef float lanes_f __attribute__((vector_size(4 * SUM_LANES)));
typedef int32_t lanes_i __attribute__((vector_size(4 * SUM_LANES)));

static inline void abs_sq_lanes(float *l1, float *se, const float *restrict x, const float *restrict y, int n) {
    lanes_f a = {0}, q = {0};
    int c = 0;
    for (; c + SUM_LANES <= n; c += SUM_LANES) {
        lanes_f xv, yv;
        memcpy(&xv, x + c, sizeof xv);
        memcpy(&yv, y + c, sizeof yv);
        lanes_f d = xv - yv;
        a += (lanes_f)((lanes_i)d & 0x7fffffff); /* |d| */
        q += d * d;
    }
    for (int j = 0; c < n; c++, j++) {
        float d = x[c] - y[c];
        a[j] += fabsf(d);
        q[j] += d * d;
    }
    float sa = 0, sq = 0;
    for (int j = 0; j < SUM_LANES; j++) {
        sa += a[j];
        sq += q[j];
    }
    *l1 = sa;
    *se = sq;
}

static float *task_scratch(const vw_loss_tape *t, int task) {
    return t->scratch + (size_t)task * scratch_floats(t->width);
}

/* Horizontal pass of x, y, x^2 + y^2, xy per channel into the planes stats[ch * N_Q + q]. SSIM
 * needs E[x^2] and E[y^2] only in their sum (B2 = s_xx + s_yy + C2), and the blur is linear, so
 * one plane of x^2 + y^2 replaces two: 12 blurred planes, not 15. */
LOSS_CLONES static void stats_h_task(void *p, int task, int thread) {
    const pass_ctx *ctx = p;
    const vw_loss_tape *t = ctx->tape;
    int w = t->width, h = t->height, pw = w + 2 * HALF, r0, r1;
    row_range(&r0, &r1, task, h);
    float *pad = task_scratch(t, task);
    for (int q = 0; q < N_STATS; q++)
        for (int k = 0; k < HALF; k++)
            pad[(size_t)q * pw + k] = pad[(size_t)q * pw + HALF + w + k] = 0;
    for (int r = r0; r < r1; r++) {
        const float *xr = t->x + (size_t)r * w * 3, *yr = t->y + (size_t)r * w * 3;
        /* the rows lie apart and apart from the images: without ivdep the alias checks kept this
         * loop scalar; the three channels of a pixel in one iteration load whole groups of 3 */
#pragma GCC ivdep
        for (int c = 0; c < w; c++)
            for (int ch = 0; ch < 3; ch++) {
                float *px = pad + (size_t)(ch * N_Q) * pw + HALF;
                float a = xr[3 * c + ch], b = yr[3 * c + ch];
                px[c] = a;
                px[pw + c] = b;
                px[2 * pw + c] = a * a + b * b;
                px[3 * pw + c] = a * b;
            }
        for (int q = 0; q < N_STATS; q++)
            blur_row_h(t->stats + (size_t)q * w * h + (size_t)r * w, pad + (size_t)q * pw, ctx->g, w);
    }
}

/* Vertical pass of the statistics, then the SSIM map, its derivative maps and the L1/MSE sums;
 * each derivative row goes straight into its horizontal pass (the backward's first blur), so the
 * maps themselves are never stored. */
LOSS_CLONES static void ssim_v_task(void *p, int task, int thread) {
    const pass_ctx *ctx = p;
    const vw_loss_tape *t = ctx->tape;
    int w = t->width, h = t->height, pw = w + 2 * HALF, r0, r1;
    size_t plane = (size_t)w * h;
    row_range(&r0, &r1, task, h);
    float *pad = task_scratch(t, task); /* N_DMAP padded derivative rows, then the SSIM row */
    float *acc = pad + (size_t)N_STATS * pw;
    float *s_row = pad + (size_t)N_DMAP * pw;
    for (int q = 0; q < N_DMAP; q++)
        for (int k = 0; k < HALF; k++)
            pad[(size_t)q * pw + k] = pad[(size_t)q * pw + HALF + w + k] = 0;
    float inv_n = (float)(1.0 / ((double)w * h * 3));
    double s_sum = 0, l1_sum = 0, se_sum = 0;
    for (int r = r0; r < r1; r++) {
        for (int q = 0; q < N_STATS; q++)
            blur_row_v(acc + (size_t)q * w, t->stats + q * plane, ctx->g, r, w, h);
        for (int ch = 0; ch < 3; ch++) {
            const float *mxr = acc + (size_t)(ch * N_Q) * w, *myr = mxr + w, *esq = myr + w, *exy = esq + w;
            float *restrict dmu = pad + (size_t)(ch * 3) * pw + HALF, *restrict dxx = dmu + pw,
                            *restrict dxy = dxx + pw;
            float *restrict srow = s_row;
            /* 4 rows read, 4 written, all apart: more alias checks than GCC versions a loop for,
             * so without ivdep this loop stayed scalar (40 instructions a pixel and channel) */
#pragma GCC ivdep
            for (int c = 0; c < w; c++) {
                float mx = mxr[c], my = myr[c];
                float sxy = exy[c] - mx * my;
                float a1 = 2 * mx * my + VW_SSIM_C1, a2 = 2 * sxy + VW_SSIM_C2;
                float b1 = mx * mx + my * my + VW_SSIM_C1, b2 = esq[c] - mx * mx - my * my + VW_SSIM_C2;
                float inv_b12 = 1.0f / (b1 * b2); /* one division: b1 >= C1, b2 >= C2, so no underflow */
                float inv_b1 = b2 * inv_b12, inv_b2 = b1 * inv_b12;
                float sv = a1 * a2 * inv_b12;
                srow[c] = sv;
                dmu[c] = inv_n * (2 * my * (a2 - a1) * inv_b12 - 2 * mx * sv * inv_b1 + 2 * mx * sv * inv_b2);
                dxx[c] = inv_n * (-sv * inv_b2);
                dxy[c] = inv_n * (2 * a1 * inv_b12);
            }
            s_sum += sum_lanes(srow, w); /* summed apart: the loop above vectorises */
        }
        for (int q = 0; q < N_DMAP; q++)
            blur_row_h(t->dmap_h + q * plane + (size_t)r * w, pad + (size_t)q * pw, ctx->g, w);
        const float *xr = t->x + (size_t)r * w * 3, *yr = t->y + (size_t)r * w * 3;
        float row_l1, row_se;
        abs_sq_lanes(&row_l1, &row_se, xr, yr, 3 * w);
        l1_sum += row_l1;
        se_sum += row_se;
    }
    double *out = t->partial + (size_t)task * 4;
    out[0] = s_sum;
    out[1] = l1_sum;
    out[2] = se_sum;
    out[3] = 0;
}

vw_status vw_loss_forward(vw_loss_value *out, vw_loss_tape *tape, const float *x, const float *y, int width, int height,
                          float lambda, vw_pool *pool, vw_error *err) {
    vw_status s = tape_reserve(tape, width, height, err);
    if (s != VW_OK) return s;
    tape->width = width;
    tape->height = height;
    tape->lambda = lambda;
    tape->x = x;
    tape->y = y;
    pass_ctx ctx = {.tape = tape};
    vw_ssim_window(ctx.g);
    int tasks = n_row_tasks(height);
    vw_pool_run(pool, tasks, stats_h_task, &ctx);
    vw_pool_run(pool, tasks, ssim_v_task, &ctx);
    double s_sum = 0, l1_sum = 0, se_sum = 0;
    for (int i = 0; i < tasks; i++) {
        s_sum += tape->partial[i * 4 + 0];
        l1_sum += tape->partial[i * 4 + 1];
        se_sum += tape->partial[i * 4 + 2];
    }
    double n = (double)width * height * 3;
    out->ssim = (float)(s_sum / n);
    out->l1 = (float)(l1_sum / n);
    out->mse = (float)(se_sum / n);
    out->loss = (1 - lambda) * out->l1 + lambda * (1 - out->ssim);
    return VW_OK;
}

/* Vertical pass of the derivative planes, combined with x, y and the L1 term into d_x. */
LOSS_CLONES static void grad_v_task(void *p, int task, int thread) {
    const pass_ctx *ctx = p;
    const vw_loss_tape *t = ctx->tape;
    int w = t->width, h = t->height, r0, r1;
    size_t plane = (size_t)w * h;
    row_range(&r0, &r1, task, h);
    float *acc = task_scratch(t, task) + (size_t)N_STATS * (w + 2 * HALF);
    float l1_scale = (float)((1 - t->lambda) / ((double)w * h * 3));
    float lam = t->lambda;
    for (int r = r0; r < r1; r++) {
        for (int q = 0; q < N_DMAP; q++)
            blur_row_v(acc + (size_t)q * w, t->dmap_h + q * plane, ctx->g, r, w, h);
        const float *xr = t->x + (size_t)r * w * 3, *yr = t->y + (size_t)r * w * 3;
        float *dr = ctx->d_x + (size_t)r * w * 3;
        /* the three channels of a pixel in one iteration: whole groups of 3 loads and stores,
         * which vectorise with shuffles (a channel at a time, the stride-3 stores did not) */
#pragma GCC ivdep /* d_x, the images and the rows lie apart */
        for (int c = 0; c < w; c++)
            for (int ch = 0; ch < 3; ch++) {
                const float *bmu = acc + (size_t)(ch * 3) * w, *bxx = bmu + w, *bxy = bxx + w;
                float xv = xr[3 * c + ch], yv = yr[3 * c + ch], d = xv - yv;
                float sign = (float)((d > 0) - (d < 0));
                float d_ssim = bmu[c] + 2 * xv * bxx[c] + yv * bxy[c];
                dr[3 * c + ch] = l1_scale * sign - lam * d_ssim;
            }
    }
}

void vw_loss_backward(float *d_x, const vw_loss_tape *tape, vw_pool *pool) {
    pass_ctx ctx = {.tape = tape, .d_x = d_x};
    vw_ssim_window(ctx.g);
    int tasks = n_row_tasks(tape->height);
    vw_pool_run(pool, tasks, grad_v_task, &ctx);
}

double vw_ssim_reference(const float *x, const float *y, int width, int height) {
    float g1[VW_SSIM_WINDOW];
    vw_ssim_window(g1);
    double sum = 0;
    for (int r = 0; r < height; r++)
        for (int c = 0; c < width; c++)
            for (int ch = 0; ch < 3; ch++) {
                double mx = 0, my = 0, exx = 0, eyy = 0, exy = 0;
                for (int i = -HALF; i <= HALF; i++)
                    for (int j = -HALF; j <= HALF; j++) {
                        int rr = r + i, cc = c + j;
                        if (rr < 0 || rr >= height || cc < 0 || cc >= width) continue; /* zero padding */
                        double gw = (double)g1[i + HALF] * g1[j + HALF];
                        double a = x[((size_t)rr * width + cc) * 3 + ch], b = y[((size_t)rr * width + cc) * 3 + ch];
                        mx += gw * a;
                        my += gw * b;
                        exx += gw * a * a;
                        eyy += gw * b * b;
                        exy += gw * a * b;
                    }
                double sxx = exx - mx * mx, syy = eyy - my * my, sxy = exy - mx * my;
                double c1 = VW_SSIM_C1, c2 = VW_SSIM_C2;
                sum += (2 * mx * my + c1) * (2 * sxy + c2) / ((mx * mx + my * my + c1) * (sxx + syy + c2));
            }
    return sum / ((double)width * height * 3);
}

float vw_psnr(float mse) {
    if (!(mse > 0)) return PSNR_EXACT;
    return (float)(-10.0 * log10((double)mse));
}
