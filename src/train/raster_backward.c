/* raster_backward.c: the hand-written backward of the tiled rasterizer (3DGS's backward.cu, on
 * the CPU).
 *
 * 1. Compositing, one task per tile: each pixel walks its Gaussians back to front, starting at its
 *    last contributor with the stored final T, and recovers T_i = T_{i+1} / (1 - alpha_i). With
 *    g = dL/dC of the pixel and s = sum_{j>i} T_j alpha_j (c_j . g) (what lies behind i):
 *      dL/dalpha_i = T_i (c_i . g) - (s + T_final (bg . g) - T_final dL/dalpha_pixel) / (1 - alpha_i)
 *      dL/dc_i     = T_i alpha_i g
 *    then through alpha = opacity exp(power) (no gradient where the 0.99 cap holds) to the
 *    opacity, the conic and the 2D mean. The tile writes one slot per (tile, Gaussian) pair of the
 *    work buffer: no two tasks touch the same float.
 * 2. Per Gaussian (tasks of index ranges): sum its slots in tile order, then the sigmoid, the SH
 *    (sh_backward.c) and the projection (project_backward.c).
 * So the gradients are the same bits for any thread count and any scheduling. */
#include <assert.h>
#include <string.h>

#include "train/raster_tape.h"

#define TILE_PX (VW_TILE_SIZE * VW_TILE_SIZE)
#define GAUSS_CHUNK 2048 /* Gaussians per task of the per-Gaussian pass */

typedef struct bwd_ctx {
    const vw_raster_tape *t;
    const float *d_rgb;   /* [h][w][3] */
    const float *d_alpha; /* [h][w] or NULL */
    /* per-Gaussian pass */
    vw_gaussians *d_g;
    float *d_mean2d;
    const vw_gaussians *g;
    float *d2d; /* [n][VW__P_COUNT] for vw__raster_backward_2d, else NULL */
} bwd_ctx;

static void composite_backward_task(void *p, int tile, int thread) {
    const bwd_ctx *ctx = p;
    const vw_raster_tape *t = ctx->t;
    float *partial = t->work->partial;
    int x0 = (tile % t->tiles_x) * VW_TILE_SIZE, y0 = (tile / t->tiles_x) * VW_TILE_SIZE;
    int x1 = x0 + VW_TILE_SIZE < t->width ? x0 + VW_TILE_SIZE : t->width;
    int y1 = y0 + VW_TILE_SIZE < t->height ? y0 + VW_TILE_SIZE : t->height;
    int start = t->tile_start[tile], end = t->tile_start[tile + 1];
    float T[TILE_PX], S[TILE_PX], Q[TILE_PX], G[TILE_PX][3];
    int last[TILE_PX];
    int jmax = 0;
    const float *bg = t->settings.background;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            int q = (y - y0) * VW_TILE_SIZE + (x - x0);
            size_t o = (size_t)y * t->width + x;
            float Tf = t->final_T[o];
            const float *g = ctx->d_rgb + 3 * o;
            G[q][0] = g[0], G[q][1] = g[1], G[q][2] = g[2];
            T[q] = Tf;
            S[q] = 0.0f;
            Q[q] = Tf * (bg[0] * g[0] + bg[1] * g[1] + bg[2] * g[2]) - (ctx->d_alpha ? Tf * ctx->d_alpha[o] : 0.0f);
            last[q] = t->n_contrib[o];
            if (last[q] > jmax) jmax = last[q];
        }
    if (start + jmax < end)
        memset(partial + (size_t)(start + jmax) * VW__P_COUNT, 0,
               (size_t)(end - start - jmax) * VW__P_COUNT * sizeof(float));
    for (int j = jmax - 1; j >= 0; j--) {
        int gi = t->tile_ids[start + j];
        float mx = t->mean2d[2 * gi], my = t->mean2d[2 * gi + 1];
        const float *con = t->conic + 3 * gi;
        float op = t->opacity[gi];
        const float *col = t->color + 3 * gi;
        float d_mx = 0, d_my = 0, d_a = 0, d_b = 0, d_c = 0, d_op = 0, d_col[3] = {0, 0, 0};
        int ax, bx, ay, by;
        vw__pixel_span(&ax, &bx, mx, t->ext[2 * gi], x0, x1);
        vw__pixel_span(&ay, &by, my, t->ext[2 * gi + 1], y0, y1);
        for (int y = ay; y < by; y++) {
            float dy = my - ((float)y + 0.5f);
            for (int x = ax; x < bx; x++) {
                int q = (y - y0) * VW_TILE_SIZE + (x - x0);
                if (j >= last[q]) continue;
                float dx = mx - ((float)x + 0.5f);
                float power = vw__splat_power(con, dx, dy);
                if (power > 0.0f) continue;
                float alpha = vw__splat_alpha(op, power);
                if (alpha < VW_ALPHA_MIN) continue;
                float vis = expf(power);
                float one_minus = 1.0f - alpha;
                float Ti = T[q] / one_minus;
                float cg = col[0] * G[q][0] + col[1] * G[q][1] + col[2] * G[q][2];
                float d_alpha = Ti * cg - (S[q] + Q[q]) / one_minus;
                S[q] += Ti * alpha * cg;
                T[q] = Ti;
                float w = alpha * Ti;
                d_col[0] += w * G[q][0], d_col[1] += w * G[q][1], d_col[2] += w * G[q][2];
                if (op * vis < VW_ALPHA_MAX) {
                    d_op += vis * d_alpha;
                    float d_power = d_alpha * alpha;
                    d_mx -= d_power * (con[0] * dx + con[1] * dy);
                    d_my -= d_power * (con[2] * dy + con[1] * dx);
                    d_a -= 0.5f * d_power * dx * dx;
                    d_b -= d_power * dx * dy;
                    d_c -= 0.5f * d_power * dy * dy;
                }
            }
        }
        float *slot = partial + (size_t)(start + j) * VW__P_COUNT;
        slot[VW__P_MEAN2D_X] = d_mx, slot[VW__P_MEAN2D_Y] = d_my;
        slot[VW__P_CONIC_A] = d_a, slot[VW__P_CONIC_B] = d_b, slot[VW__P_CONIC_C] = d_c;
        slot[VW__P_OPACITY] = d_op;
        slot[VW__P_COLOR_R] = d_col[0], slot[VW__P_COLOR_G] = d_col[1], slot[VW__P_COLOR_B] = d_col[2];
    }
}

/* Sums Gaussian i's slots, in the order of its tiles. */
static void reduce_one(float out[VW__P_COUNT], const vw_raster_tape *t, int i) {
    for (int k = 0; k < VW__P_COUNT; k++) out[k] = 0.0f;
    const float *partial = t->work->partial;
    for (int e = t->isect_start[i]; e < t->isect_start[i + 1]; e++) {
        const float *slot = partial + (size_t)t->gauss_isect[e] * VW__P_COUNT;
        for (int k = 0; k < VW__P_COUNT; k++) out[k] += slot[k];
    }
}

static void gaussian_backward_task(void *p, int task, int thread) {
    const bwd_ctx *ctx = p;
    const vw_raster_tape *t = ctx->t;
    const vw_gaussians *g = ctx->g;
    vw_gaussians *d = ctx->d_g;
    int i0 = task * GAUSS_CHUNK, i1 = i0 + GAUSS_CHUNK < t->n ? i0 + GAUSS_CHUNK : t->n;
    for (int i = i0; i < i1; i++) {
        if (t->radii[i] == 0) continue;
        float r[VW__P_COUNT];
        reduce_one(r, t, i);
        if (ctx->d2d) {
            memcpy(ctx->d2d + (size_t)i * VW__P_COUNT, r, sizeof r);
            continue;
        }
        if (ctx->d_mean2d) {
            ctx->d_mean2d[2 * i] += r[VW__P_MEAN2D_X];
            ctx->d_mean2d[2 * i + 1] += r[VW__P_MEAN2D_Y];
        }
        float o = t->opacity[i];
        vw_opacity(d)[i] += r[VW__P_OPACITY] * o * (1.0f - o);
        const float *m = vw_means(g) + 3 * i;
        float *d_m = vw_means(d) + 3 * i;
        float dir[3] = {m[0] - t->cam.center[0], m[1] - t->cam.center[1], m[2] - t->cam.center[2]};
        size_t ro = (size_t)3 * VW_SH_REST_COEFFS * i;
        vw__sh_color_backward(vw_sh_dc(d) + 3 * i, vw_sh_rest(d) + ro, d_m, r + VW__P_COLOR_R, t->clamped[i],
                              t->settings.sh_degree, dir, vw_sh_rest(g) + ro);
        vw__project_backward(d_m, vw_log_scales(d) + 3 * i, vw_quats(d) + 4 * i, r + VW__P_MEAN2D_X,
                             r + VW__P_CONIC_A, m, vw_log_scales(g) + 3 * i, vw_quats(g) + 4 * i, &t->cam);
    }
}

static void run_backward(bwd_ctx *ctx, vw_pool *pool) {
    const vw_raster_tape *t = ctx->t;
    assert(!t->settings.no_backward && "vw_raster_forward ran with no_backward set");
    assert(t->n_isect == 0 || t->work->cap_partial >= (size_t)t->n_isect);
    vw_pool_run(pool, t->n_tiles, composite_backward_task, ctx);
    vw_pool_run(pool, (t->n + GAUSS_CHUNK - 1) / GAUSS_CHUNK, gaussian_backward_task, ctx);
}

void vw_raster_backward(vw_gaussians *d_g, float *d_mean2d, const float *d_rgb, const float *d_alpha,
                        const vw_raster_tape *tape, const vw_gaussians *g, vw_pool *pool) {
    assert(d_g->n == g->n && g->n == tape->n);
    bwd_ctx ctx = {tape, d_rgb, d_alpha, d_g, d_mean2d, g, NULL};
    run_backward(&ctx, pool);
}

void vw__raster_backward_2d(float *d2d, const float *d_rgb, const float *d_alpha, const vw_raster_tape *tape,
                            vw_pool *pool) {
    memset(d2d, 0, (size_t)tape->n * VW__P_COUNT * sizeof(float));
    bwd_ctx ctx = {tape, d_rgb, d_alpha, NULL, NULL, NULL, d2d};
    run_backward(&ctx, pool);
}
