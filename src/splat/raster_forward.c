/* raster_forward.c: the tiled forward of 3DGS on the CPU.
 *
 * Stages, each a pass over the vw_pool with tasks that write disjoint outputs (so the result does
 * not depend on the thread count or the scheduling):
 *   1. project: per Gaussian, EWA projection, tile rect, opacity, SH colour (tasks of index ranges,
 *      8 Gaussians a vector: gauss_simd.h);
 *   2. sort: the visible Gaussians by depth, a stable LSD radix sort of the float bits (serial);
 *   3. bin: the depth order cut into VW__BIN_CHUNKS chunks; each counts its tiles, one serial pass
 *      turns counts into cursors, each fills its own slots: a stable counting sort by tile, so each
 *      tile's list comes out front to back with no per-tile sort;
 *   4. composite: tasks of COMPOSITE_TILES consecutive tiles, each tile Gaussian-major over its
 *      pixels, front to back.
 * No allocation happens inside any of them: buffers are grown before, in the tape. */
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "splat/raster_backend.h"
#include "splat/raster_composite.h"
#include "splat/raster_simd.h"
#include "splat/raster_tape.h"

#define PROJECT_CHUNK 2048    /* Gaussians per projection task */
#define BIN_PREFETCH_AHEAD 16 /* binning reads each Gaussian's rect this many entries ahead */
/* Consecutive tiles per compositing task. Neighbouring tiles share many splats, so a thread that
 * walks them one after the other finds the records in its cache; with one tile a task, two
 * threads take alternate tiles and each loses that (bench_raster's 28k Gaussians at 269x479: the
 * 2-thread forward's median 6.6-7.1 -> 5.8-6.4 ms over five back-to-back pairs of runs). */
#define COMPOSITE_TILES 4

/* Grows *p to hold `count` elements of `size` bytes; contents are not kept. */
static int grow(void **p, size_t count, size_t size) {
    void *q = realloc(*p, count * size > 0 ? count * size : 1);
    if (!q) return 0;
    *p = q;
    return 1;
}

#define GROW(ptr, count) grow((void **)&(ptr), (count), sizeof *(ptr))

static vw_status reserve_gaussians(vw_raster_tape *t, size_t n, vw_error *err) {
    if (n + 1 <= t->cap_n) return VW_OK;
    size_t c = n + n / 4 + 16;
    if (!(GROW(t->splat, c) && GROW(t->clamped, c) && GROW(t->radii, c) && GROW(t->rect, 4 * c) &&
          GROW(t->isect_start, c + 1) && GROW(t->order, c) && GROW(t->order_tmp, c) && GROW(t->keys, c) &&
          GROW(t->keys_tmp, c))) {
        t->cap_n = 0;
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate buffers for %zu Gaussians", n);
    }
    t->cap_n = c;
    return VW_OK;
}

static vw_status reserve_pixels(vw_raster_tape *t, size_t px, size_t tiles, vw_error *err) {
    if (px > t->cap_px) {
        if (!(GROW(t->rgb, 3 * px) && GROW(t->alpha, px) && GROW(t->out_depth, px) && GROW(t->final_T, px) &&
              GROW(t->n_contrib, px))) {
            t->cap_px = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate a %zu-pixel image", px);
        }
        t->cap_px = px;
    }
    if (tiles + 1 > t->cap_tiles) {
        if (!(GROW(t->tile_start, tiles + 1) && GROW(t->tile_last, tiles + 1) && GROW(t->slot_start, tiles + 1) &&
              GROW(t->chunk_count, VW__BIN_CHUNKS * tiles))) {
            t->cap_tiles = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate %zu tiles", tiles);
        }
        t->cap_tiles = tiles + 1;
    }
    return VW_OK;
}

static vw_status reserve_isects(vw_raster_tape *t, size_t n_isect, vw_error *err) {
    if (n_isect > t->cap_isect) {
        size_t c = n_isect + n_isect / 4 + 64;
        if (!(GROW(t->tile_ids, c) && GROW(t->gauss_isect, c))) {
            t->cap_isect = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate %zu tile intersections", n_isect);
        }
        t->cap_isect = c;
    }
    return VW_OK;
}

/* settings.max_weight: the per-entry and per-Gaussian weights, the entries zeroed (an entry the
 * walk never reaches, past its tile's stop, counts 0). */
static vw_status reserve_weights(vw_raster_tape *t, vw_error *err) {
    size_t ni = (size_t)t->n_isect, n = (size_t)t->n;
    if (ni + 1 > t->cap_weight_isect) {
        size_t c = ni + ni / 4 + 64;
        if (!GROW(t->entry_weight, c)) {
            t->cap_weight_isect = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate %zu blend weights", ni);
        }
        t->cap_weight_isect = c;
    }
    if (n + 1 > t->cap_weight_n) {
        size_t c = n + n / 4 + 16;
        if (!GROW(t->max_weight, c)) {
            t->cap_weight_n = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate %zu blend weights", n);
        }
        t->cap_weight_n = c;
    }
    memset(t->entry_weight, 0, ni * sizeof *t->entry_weight);
    return VW_OK;
}

/* Each Gaussian's largest entry weight, over chunks of Gaussians (a max: any order gives the same). */
static void max_weight_task(void *p, int task, int thread) {
    vw_raster_tape *t = p;
    int i1 = (task + 1) * PROJECT_CHUNK < t->n ? (task + 1) * PROJECT_CHUNK : t->n;
    for (int i = task * PROJECT_CHUNK; i < i1; i++) {
        float w = 0;
        for (int k = t->isect_start[i]; k < t->isect_start[i + 1]; k++)
            w = t->entry_weight[t->gauss_isect[k]] > w ? t->entry_weight[t->gauss_isect[k]] : w;
        t->max_weight[i] = w;
    }
}

/* After compositing: one backward slot per list entry before its tile's last contributor. */
static vw_status reserve_slots(vw_raster_tape *t, vw_error *err) {
    long long total = 0;
    for (int tile = 0; tile < t->n_tiles; tile++) {
        t->slot_start[tile] = (int)total;
        total += t->tile_last[tile];
    }
    t->slot_start[t->n_tiles] = (int)total;
    t->n_slots = (int)total;
    vw__raster_work *w = t->work;
    if ((size_t)total > w->cap_partial) {
        size_t c = (size_t)total + (size_t)total / 4 + 64;
        if (!GROW(w->partial, c * VW__P_COUNT)) {
            w->cap_partial = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL,
                                "rasterizer: cannot allocate gradients of %lld tile intersections", total);
        }
        w->cap_partial = c;
    }
    return VW_OK;
}

/* After reserve_slots: each intersection's position in tile_ids becomes its backward slot, or -1
 * past its tile's last contributor (tasks of Gaussian ranges, disjoint writes). */
static void slot_task(void *p, int task, int thread) {
    vw_raster_tape *t = p;
    int i0 = task * PROJECT_CHUNK, i1 = i0 + PROJECT_CHUNK < t->n ? i0 + PROJECT_CHUNK : t->n;
    for (int i = i0; i < i1; i++) {
        const int *r = t->rect + 4 * i;
        int *e = t->gauss_isect + t->isect_start[i];
        for (int ty = r[1]; ty < r[3]; ty++)
            for (int tx = r[0]; tx < r[2]; tx++, e++) {
                int tile = ty * t->tiles_x + tx, j = *e - t->tile_start[tile];
                *e = j < t->tile_last[tile] ? t->slot_start[tile] + j : -1;
            }
    }
}

/* ---- 1. projection ---- */

typedef struct project_ctx {
    vw_raster_tape *t;
    const vw_gaussians *g;
} project_ctx;

/* Projects Gaussians in batches of VW__GB (gauss_simd.h), then the colours of the visible ones of
 * each batch, again as one batch. */
static void project_task(void *p, int task, int thread) {
    project_ctx *ctx = p;
    vw_raster_tape *t = ctx->t;
    const vw_gaussians *g = ctx->g;
    int i0 = task * PROJECT_CHUNK, i1 = i0 + PROJECT_CHUNK < t->n ? i0 + PROJECT_CHUNK : t->n;
    const float *op = vw_opacity(g);
    vw__gparams gp = {vw_means(g), vw_log_scales(g), vw_quats(g), vw_sh_dc(g), vw_sh_rest(g)};
    for (int b0 = i0; b0 < i1; b0 += VW__GB) {
        vw__gbatch all = {b0 + VW__GB < i1 ? VW__GB : i1 - b0, {0}}, vis = {0, {0}};
        for (int l = 0; l < all.n; l++)
            all.ids[l] = b0 + l;
        vw__proj pr[VW__GB];
        vw__project_batch(pr, &all, &gp, &t->cam);
        for (int l = 0; l < all.n; l++) {
            int i = b0 + l, n_tiles = 0, *rect = t->rect + 4 * i;
            if (pr[l].radius > 0)
                n_tiles = vw__tile_rect(rect, pr[l].mean2d[0], pr[l].mean2d[1], pr[l].radius, t->tiles_x, t->tiles_y);
            t->isect_start[i + 1] = n_tiles;
            if (!n_tiles) {
                t->radii[i] = 0;
                rect[0] = rect[1] = rect[2] = rect[3] = 0;
                continue;
            }
            vis.ids[vis.n++] = i;
            t->radii[i] = pr[l].radius;
            vw__splat *sp = t->splat + i;
            sp->mx = pr[l].mean2d[0], sp->my = pr[l].mean2d[1];
            sp->ca = pr[l].conic[0], sp->cb = pr[l].conic[1], sp->cc = pr[l].conic[2];
            sp->depth = pr[l].depth;
            sp->opacity = vw_sigmoidf(op[i]);
            float ext[2];
            vw__alpha_extent(ext, pr[l].cov2d, sp->opacity);
            sp->ext_x = ext[0], sp->ext_y = ext[1];
            sp->cutoff = vw__power_cutoff(sp->opacity);
        }
        if (!vis.n) continue;
        float rgb[VW__GB][3];
        vw__sh_color_batch(rgb, t->clamped, &vis, t->settings.sh_degree, t->cam.center, &gp);
        for (int l = 0; l < vis.n; l++) {
            vw__splat *sp = t->splat + vis.ids[l];
            sp->r = rgb[l][0], sp->g = rgb[l][1], sp->b = rgb[l][2];
        }
    }
}

/* ---- 2. depth sort ---- */

static uint32_t float_key(float z) {
    uint32_t u;
    memcpy(&u, &z, sizeof u);
    return u; /* z >= VW_NEAR_PLANE > 0: the bits order like the values */
}

/* Stable LSD radix sort of t->order (n_visible ids) by depth, 8 bits a pass; the four digits'
 * histograms come from one read of the keys, and a digit that is the same for all keys is no
 * pass at all. Serial: its passes over 16 chunks on the pool (tried, tested, not kept) took the
 * sort of 1M keys from 8.3 to 7.2 ms on two threads (the scatter is bound by memory), 1% of that
 * forward, and nothing below 65k visible Gaussians, where training runs. */
static void sort_by_depth(vw_raster_tape *t) {
    int n = t->n_visible;
    int *ids = t->order, *ids_tmp = t->order_tmp;
    uint32_t *k = t->keys, *k_tmp = t->keys_tmp;
    if (n == 0) return;
    int count[4][257];
    memset(count, 0, sizeof count);
    for (int i = 0; i < n; i++) {
        uint32_t key = float_key(t->splat[ids[i]].depth);
        k[i] = key;
        count[0][(key & 255u) + 1]++, count[1][((key >> 8) & 255u) + 1]++;
        count[2][((key >> 16) & 255u) + 1]++, count[3][(key >> 24) + 1]++;
    }
    for (int d = 0; d < 4; d++) {
        int shift = 8 * d, *c = count[d];
        if (c[((k[0] >> shift) & 255u) + 1] == n) continue; /* one bucket: nothing moves */
        for (int b = 0; b < 256; b++)
            c[b + 1] += c[b];
        for (int i = 0; i < n; i++) {
            int dst = c[(k[i] >> shift) & 255u]++;
            k_tmp[dst] = k[i];
            ids_tmp[dst] = ids[i];
        }
        uint32_t *ks = k;
        k = k_tmp;
        k_tmp = ks;
        int *is = ids;
        ids = ids_tmp;
        ids_tmp = is;
    }
    if (ids != t->order) memcpy(t->order, ids, (size_t)n * sizeof *ids);
}

/* ---- 3. binning ---- */

typedef struct bin_ctx {
    vw_raster_tape *t;
    int fill; /* 0: count, 1: fill */
} bin_ctx;

static void bin_task(void *p, int chunk, int thread) {
    bin_ctx *ctx = p;
    vw_raster_tape *t = ctx->t;
    int n = t->n_visible, tx = t->tiles_x;
    int a = (int)((long long)n * chunk / VW__BIN_CHUNKS), b = (int)((long long)n * (chunk + 1) / VW__BIN_CHUNKS);
    int *cur = t->chunk_count + (size_t)chunk * t->n_tiles;
    if (!ctx->fill) memset(cur, 0, (size_t)t->n_tiles * sizeof *cur);
    for (int i = a; i < b; i++) {
        int g = t->order[i];
        if (i + BIN_PREFETCH_AHEAD < b) { /* depth order is random order in memory */
            int h = t->order[i + BIN_PREFETCH_AHEAD];
            __builtin_prefetch(t->rect + 4 * h);
            __builtin_prefetch(t->isect_start + h);
        }
        const int *r = t->rect + 4 * g;
        int *gi = t->gauss_isect + t->isect_start[g];
        for (int y = r[1]; y < r[3]; y++)
            for (int x = r[0]; x < r[2]; x++) {
                int tile = y * tx + x;
                if (ctx->fill) {
                    int pos = cur[tile]++;
                    t->tile_ids[pos] = g;
                    *gi++ = pos;
                } else {
                    cur[tile]++;
                }
            }
    }
}

static void bin_cursors(vw_raster_tape *t) {
    int pos = 0;
    for (int tile = 0; tile < t->n_tiles; tile++) {
        t->tile_start[tile] = pos;
        for (int c = 0; c < VW__BIN_CHUNKS; c++) {
            int *cnt = t->chunk_count + (size_t)c * t->n_tiles + tile;
            int k = *cnt;
            *cnt = pos;
            pos += k;
        }
    }
    t->tile_start[t->n_tiles] = pos;
}

/* ---- 4. compositing (raster_composite_forward.c) ---- */

typedef struct composite_ctx {
    vw_raster_tape *t;
    vw__composite_forward_fn *tile_fn; /* the build for this CPU */
} composite_ctx;

static void composite_tiles_task(void *p, int task, int thread) {
    const composite_ctx *c = p;
    int n_tiles = c->t->n_tiles;
    int end = (task + 1) * COMPOSITE_TILES < n_tiles ? (task + 1) * COMPOSITE_TILES : n_tiles;
    for (int tile = task * COMPOSITE_TILES; tile < end; tile++)
        c->tile_fn(c->t, tile);
}

/* ---- the whole forward ---- */

vw_status vw__raster_cpu_forward(vw_raster *r, vw_raster_out *out, vw_raster_tape *t, const vw_gaussians *g,
                                 const vw_camera *cam, const vw_raster_settings *s, vw_error *err) {
    vw_pool *pool = r->pool;
    vw_status st;
    t->n = g->n;
    t->settings = *s;
    vw__cam_from_camera(&t->cam, cam);
    t->width = cam->width, t->height = cam->height;
    t->tiles_x = (cam->width + VW_TILE_SIZE - 1) / VW_TILE_SIZE;
    t->tiles_y = (cam->height + VW_TILE_SIZE - 1) / VW_TILE_SIZE;
    t->n_tiles = t->tiles_x * t->tiles_y;
    if ((st = reserve_gaussians(t, (size_t)g->n, err)) != VW_OK) return st;
    if ((st = reserve_pixels(t, (size_t)cam->width * cam->height, (size_t)t->n_tiles, err)) != VW_OK) return st;

    project_ctx pc = {t, g};
    vw_pool_run(pool, (g->n + PROJECT_CHUNK - 1) / PROJECT_CHUNK, project_task, &pc);

    long long total = 0;
    int n_visible = 0;
    t->isect_start[0] = 0;
    for (int i = 0; i < g->n; i++) {
        int k = t->isect_start[i + 1];
        if (k) t->order[n_visible++] = i;
        total += k;
        if (total > (long long)0x7fffffff - 1)
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: more than 2^31 tile intersections");
        t->isect_start[i + 1] = (int)total;
    }
    t->n_visible = n_visible;
    t->n_isect = (int)total;
    if ((st = reserve_isects(t, (size_t)total, err)) != VW_OK) return st;

    sort_by_depth(t);
    bin_ctx bc = {t, 0};
    vw_pool_run(pool, VW__BIN_CHUNKS, bin_task, &bc);
    bin_cursors(t);
    bc.fill = 1;
    vw_pool_run(pool, VW__BIN_CHUNKS, bin_task, &bc);

    if (s->max_weight && (st = reserve_weights(t, err)) != VW_OK) return st;
    composite_ctx cc = {t, s->max_weight ? vw__composite_forward_weights_pick() : vw__composite_forward_pick()};
    vw_pool_run(pool, (t->n_tiles + COMPOSITE_TILES - 1) / COMPOSITE_TILES, composite_tiles_task, &cc);
    if (s->max_weight) vw_pool_run(pool, (g->n + PROJECT_CHUNK - 1) / PROJECT_CHUNK, max_weight_task, t);
    if (!s->no_backward) {
        if ((st = reserve_slots(t, err)) != VW_OK) return st;
        vw_pool_run(pool, (g->n + PROJECT_CHUNK - 1) / PROJECT_CHUNK, slot_task, t);
    }

    out->width = t->width, out->height = t->height;
    out->rgb = t->rgb, out->alpha = t->alpha, out->depth = t->out_depth;
    out->radii = t->radii;
    out->n_visible = n_visible;
    out->max_weight = s->max_weight ? t->max_weight : NULL;
    return VW_OK;
}
