/* raster_backward.c: the hand-written backward of the tiled rasterizer (3DGS's backward.cu, on
 * the CPU).
 *
 * 1. Compositing, one task per tile (raster_composite_backward.c): one backward slot per (tile,
 *    Gaussian) pair of the work buffer, to dL/d(mean2d, conic, opacity, colour).
 * 2. Per Gaussian (tasks of index ranges): sum its slots in tile order (each intersection's slot
 *    resolved by the forward), then the sigmoid, the SH (sh_backward.c) and the projection
 *    (project_backward.c), 8 Gaussians with gradients a vector (gauss_simd.h).
 * So the gradients are the same bits for any thread count and any scheduling. */
#include <assert.h>
#include <string.h>

#include "splat/raster_backend.h"
#include "splat/raster_composite.h"
#include "splat/raster_simd.h"
#include "splat/raster_tape.h"

#define GAUSS_CHUNK 2048 /* Gaussians per task of the per-Gaussian pass */

typedef struct bwd_ctx {
    const vw_raster_tape *t;
    const float *d_rgb;   /* [h][w][3] */
    const float *d_alpha; /* [h][w] or NULL */
    /* per-Gaussian pass */
    vw_gaussians *d_g;
    float *d_mean2d;
    const vw_gaussians *g;
    float *d2d;                         /* [n][VW__P_COUNT] for vw__raster_backward_2d, else NULL */
    vw__composite_backward_fn *tile_fn; /* the compositing build for this CPU */
} bwd_ctx;

static void composite_backward_task(void *p, int tile, int thread) {
    const bwd_ctx *ctx = p;
    ctx->tile_fn(ctx->t, ctx->d_rgb, ctx->d_alpha, tile);
}

/* Sums Gaussian i's slots, in the order of its tiles (the rect in row order), skipping its list
 * entries past their tile's last contributor (they have no slot). Returns 0 when none counts. */
static int reduce_one(float out[VW__P_COUNT], const vw_raster_tape *t, int i, int prefetch_only) {
    _Static_assert(VW__P_COUNT == VW__LANES + 1, "a slot is one vector and one float");
    const float *partial = t->work->partial;
    int any = 0;
    vw__vf acc = vw__vf_set1(0.0f); /* slot floats 0..7, summed lane by lane: the same sums */
    float last = 0.0f;
    for (int e = t->isect_start[i]; e < t->isect_start[i + 1]; e++) {
        int s = t->gauss_isect[e]; /* the slot, see raster_tape.h */
        if (s < 0) continue;
        const float *slot = partial + (size_t)s * VW__P_COUNT;
        if (prefetch_only) {
            __builtin_prefetch(slot);
            continue;
        }
        vw__vf v;
        memcpy(&v, slot, sizeof v);
        acc += v, last += slot[VW__LANES];
        any = 1;
    }
    memcpy(out, &acc, sizeof acc);
    out[VW__LANES] = last;
    return any;
}

/* The Gaussians of a batch with their reduced slots, through the sigmoid, the SH and the
 * projection: each a pure function of its own slots (gauss_simd.h). */
static void backward_batch(const bwd_ctx *ctx, const vw__gbatch *b, const float (*r)[VW__P_COUNT]) {
    const vw_raster_tape *t = ctx->t;
    const vw_gaussians *g = ctx->g;
    vw_gaussians *d = ctx->d_g;
    for (int l = 0; l < b->n; l++) {
        int i = b->ids[l];
        if (ctx->d_mean2d) {
            ctx->d_mean2d[2 * i] += r[l][VW__P_MEAN2D_X];
            ctx->d_mean2d[2 * i + 1] += r[l][VW__P_MEAN2D_Y];
        }
        float o = t->splat[i].opacity;
        vw_opacity(d)[i] += r[l][VW__P_OPACITY] * o * (1.0f - o);
    }
    vw__gparams gp = {vw_means(g), vw_log_scales(g), vw_quats(g), vw_sh_dc(g), vw_sh_rest(g)};
    vw__ggrads dp = {vw_means(d), vw_log_scales(d), vw_quats(d), vw_sh_dc(d), vw_sh_rest(d)};
    vw__sh_color_backward_batch(&dp, b, r[0] + VW__P_COLOR_R, VW__P_COUNT, t->clamped, t->settings.sh_degree,
                                t->cam.center, &gp);
    vw__project_backward_batch(&dp, b, r[0] + VW__P_MEAN2D_X, VW__P_COUNT, &gp, &t->cam);
}

static void gaussian_backward_task(void *p, int task, int thread) {
    const bwd_ctx *ctx = p;
    const vw_raster_tape *t = ctx->t;
    int i0 = task * GAUSS_CHUNK, i1 = i0 + GAUSS_CHUNK < t->n ? i0 + GAUSS_CHUNK : t->n;
    vw__gbatch b = {0, {0}};
    float r[VW__GB][VW__P_COUNT];
    for (int i = i0; i < i1; i++) {
        /* The slots of a Gaussian lie scattered over the tiles' ranges: fetch a few Gaussians ahead. */
        if (i + VW__PREFETCH_AHEAD < t->n) reduce_one(r[b.n], t, i + VW__PREFETCH_AHEAD, 1);
        if (t->radii[i] == 0) continue;
        if (!reduce_one(r[b.n], t, i, 0)) continue; /* hidden behind others everywhere: no gradient */
        if (ctx->d2d) {
            memcpy(ctx->d2d + (size_t)i * VW__P_COUNT, r[b.n], sizeof r[b.n]);
            continue;
        }
        b.ids[b.n++] = i;
        if (b.n == VW__GB) backward_batch(ctx, &b, (const float(*)[VW__P_COUNT])r), b.n = 0;
    }
    if (b.n) backward_batch(ctx, &b, (const float(*)[VW__P_COUNT])r);
}

static void run_backward(bwd_ctx *ctx, vw_pool *pool) {
    const vw_raster_tape *t = ctx->t;
    assert(!t->settings.no_backward && "vw_raster_forward ran with no_backward set");
    assert(t->n_slots == 0 || t->work->cap_partial >= (size_t)t->n_slots);
    vw_pool_run(pool, t->n_tiles, composite_backward_task, ctx);
    vw_pool_run(pool, (t->n + GAUSS_CHUNK - 1) / GAUSS_CHUNK, gaussian_backward_task, ctx);
}

vw_status vw__raster_cpu_backward(vw_raster *r, vw_gaussians *d_g, float *d_mean2d, const float *d_rgb,
                                  const float *d_alpha, const vw_raster_tape *tape, const vw_gaussians *g,
                                  vw_error *err) {
    assert(d_g->n == g->n && g->n == tape->n);
    bwd_ctx ctx = {tape, d_rgb, d_alpha, d_g, d_mean2d, g, NULL, vw__composite_backward_pick()};
    run_backward(&ctx, r->pool);
    return VW_OK;
}

void vw__raster_backward_2d(float *d2d, const float *d_rgb, const float *d_alpha, const vw_raster_tape *tape,
                            vw_pool *pool) {
    memset(d2d, 0, (size_t)tape->n * VW__P_COUNT * sizeof(float));
    bwd_ctx ctx = {tape, d_rgb, d_alpha, NULL, NULL, NULL, d2d, vw__composite_backward_pick()};
    run_backward(&ctx, pool);
}
