/* raster_forward.c: the tiled forward of 3DGS on the CPU.
 *
 * Stages, each a pass over the vw_pool with tasks that write disjoint outputs (so the result does
 * not depend on the thread count or the scheduling):
 *   1. project: per Gaussian, EWA projection, tile rect, opacity, SH colour (tasks of index ranges);
 *   2. sort: the visible Gaussians by depth, a stable LSD radix sort of the float bits (serial);
 *   3. bin: the depth order cut into VW__BIN_CHUNKS chunks; each counts its tiles, one serial pass
 *      turns counts into cursors, each fills its own slots: a stable counting sort by tile, so each
 *      tile's list comes out front to back with no per-tile sort;
 *   4. composite: one task per tile, Gaussian-major over the tile's pixels, front to back.
 * No allocation happens inside any of them: buffers are grown before, in the tape. */
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "train/raster_tape.h"

#define PROJECT_CHUNK 2048 /* Gaussians per projection task */

vw_raster_tape *vw_raster_tape_new(void) {
    vw_raster_tape *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->work = calloc(1, sizeof *t->work);
    if (!t->work) {
        free(t);
        return NULL;
    }
    return t;
}

void vw_raster_tape_free(vw_raster_tape *t) {
    if (!t) return;
    free(t->mean2d), free(t->conic), free(t->ext), free(t->depth), free(t->opacity), free(t->color);
    free(t->clamped), free(t->radii), free(t->rect), free(t->isect_start);
    free(t->order), free(t->order_tmp), free(t->keys), free(t->keys_tmp);
    free(t->tile_start), free(t->chunk_count), free(t->tile_ids), free(t->gauss_isect);
    free(t->rgb), free(t->alpha), free(t->out_depth), free(t->final_T), free(t->n_contrib);
    if (t->work) free(t->work->partial);
    free(t->work);
    free(t);
}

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
    if (!(GROW(t->mean2d, 2 * c) && GROW(t->conic, 3 * c) && GROW(t->ext, 2 * c) && GROW(t->depth, c) &&
          GROW(t->opacity, c) && GROW(t->color, 3 * c) && GROW(t->clamped, c) && GROW(t->radii, c) &&
          GROW(t->rect, 4 * c) && GROW(t->isect_start, c + 1) && GROW(t->order, c) && GROW(t->order_tmp, c) &&
          GROW(t->keys, c) && GROW(t->keys_tmp, c))) {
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
        if (!(GROW(t->tile_start, tiles + 1) && GROW(t->chunk_count, VW__BIN_CHUNKS * tiles))) {
            t->cap_tiles = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate %zu tiles", tiles);
        }
        t->cap_tiles = tiles + 1;
    }
    return VW_OK;
}

static vw_status reserve_isects(vw_raster_tape *t, size_t n_isect, int backward, vw_error *err) {
    if (n_isect > t->cap_isect) {
        size_t c = n_isect + n_isect / 4 + 64;
        if (!(GROW(t->tile_ids, c) && GROW(t->gauss_isect, c))) {
            t->cap_isect = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate %zu tile intersections",
                                n_isect);
        }
        t->cap_isect = c;
    }
    vw__raster_work *w = t->work;
    if (backward && n_isect > w->cap_partial) {
        size_t c = n_isect + n_isect / 4 + 64;
        if (!GROW(w->partial, c * VW__P_COUNT)) {
            w->cap_partial = 0;
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate gradients of %zu tile intersections",
                                n_isect);
        }
        w->cap_partial = c;
    }
    return VW_OK;
}

/* ---- 1. projection ---- */

typedef struct project_ctx {
    vw_raster_tape *t;
    const vw_gaussians *g;
} project_ctx;

static void project_task(void *p, int task, int thread) {
    project_ctx *ctx = p;
    vw_raster_tape *t = ctx->t;
    const vw_gaussians *g = ctx->g;
    int i0 = task * PROJECT_CHUNK, i1 = i0 + PROJECT_CHUNK < t->n ? i0 + PROJECT_CHUNK : t->n;
    const float *means = vw_means(g), *ls = vw_log_scales(g), *qs = vw_quats(g), *op = vw_opacity(g);
    const float *dc = vw_sh_dc(g), *rest = vw_sh_rest(g);
    for (int i = i0; i < i1; i++) {
        vw__proj pr;
        int n_tiles = 0;
        int *rect = t->rect + 4 * i;
        if (vw__project(&pr, means + 3 * i, ls + 3 * i, qs + 4 * i, &t->cam))
            n_tiles = vw__tile_rect(rect, pr.mean2d[0], pr.mean2d[1], pr.radius, t->tiles_x, t->tiles_y);
        t->isect_start[i + 1] = n_tiles;
        if (!n_tiles) {
            t->radii[i] = 0;
            rect[0] = rect[1] = rect[2] = rect[3] = 0;
            continue;
        }
        t->radii[i] = pr.radius;
        t->mean2d[2 * i] = pr.mean2d[0], t->mean2d[2 * i + 1] = pr.mean2d[1];
        memcpy(t->conic + 3 * i, pr.conic, sizeof pr.conic);
        t->depth[i] = pr.depth;
        float o = vw_sigmoidf(op[i]);
        t->opacity[i] = o;
        vw__alpha_extent(t->ext + 2 * i, pr.cov2d, o);
        const float *m = means + 3 * i;
        float dir[3] = {m[0] - t->cam.center[0], m[1] - t->cam.center[1], m[2] - t->cam.center[2]};
        vw__sh_color(t->color + 3 * i, t->clamped + i, t->settings.sh_degree, dir, dc + 3 * i,
                     rest + 3 * VW_SH_REST_COEFFS * (size_t)i);
    }
}

/* ---- 2. depth sort ---- */

static uint32_t float_key(float z) {
    uint32_t u;
    memcpy(&u, &z, sizeof u);
    return u; /* z >= VW_NEAR_PLANE > 0: the bits order like the values */
}

/* Stable LSD radix sort of t->order (n_visible ids) by depth, 8 bits a pass. */
static void sort_by_depth(vw_raster_tape *t) {
    int n = t->n_visible;
    int *ids = t->order, *ids_tmp = t->order_tmp;
    uint32_t *k = t->keys, *k_tmp = t->keys_tmp;
    if (n == 0) return;
    for (int i = 0; i < n; i++) k[i] = float_key(t->depth[ids[i]]);
    for (int shift = 0; shift < 32; shift += 8) {
        int count[257] = {0};
        for (int i = 0; i < n; i++) count[((k[i] >> shift) & 255u) + 1]++;
        if (count[((k[0] >> shift) & 255u) + 1] == n) continue; /* one bucket: nothing moves */
        for (int b = 0; b < 256; b++) count[b + 1] += count[b];
        for (int i = 0; i < n; i++) {
            int dst = count[(k[i] >> shift) & 255u]++;
            k_tmp[dst] = k[i];
            ids_tmp[dst] = ids[i];
        }
        uint32_t *ks = k; k = k_tmp; k_tmp = ks;
        int *is = ids; ids = ids_tmp; ids_tmp = is;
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

/* ---- 4. compositing ---- */

#define TILE_PX (VW_TILE_SIZE * VW_TILE_SIZE)

static void composite_task(void *p, int tile, int thread) {
    vw_raster_tape *t = p;
    int x0 = (tile % t->tiles_x) * VW_TILE_SIZE, y0 = (tile / t->tiles_x) * VW_TILE_SIZE;
    int x1 = x0 + VW_TILE_SIZE < t->width ? x0 + VW_TILE_SIZE : t->width;
    int y1 = y0 + VW_TILE_SIZE < t->height ? y0 + VW_TILE_SIZE : t->height;
    float T[TILE_PX], acc[TILE_PX][3], dep[TILE_PX];
    int last[TILE_PX];
    unsigned char done[TILE_PX];
    for (int i = 0; i < TILE_PX; i++) {
        T[i] = 1.0f, acc[i][0] = acc[i][1] = acc[i][2] = 0.0f, dep[i] = 0.0f, last[i] = 0, done[i] = 0;
    }
    int active = (x1 - x0) * (y1 - y0);
    int start = t->tile_start[tile], end = t->tile_start[tile + 1];
    for (int j = start; j < end && active > 0; j++) {
        int g = t->tile_ids[j];
        float mx = t->mean2d[2 * g], my = t->mean2d[2 * g + 1];
        const float *con = t->conic + 3 * g;
        float op = t->opacity[g], z = t->depth[g];
        const float *col = t->color + 3 * g;
        int ax, bx, ay, by;
        vw__pixel_span(&ax, &bx, mx, t->ext[2 * g], x0, x1);
        vw__pixel_span(&ay, &by, my, t->ext[2 * g + 1], y0, y1);
        for (int y = ay; y < by; y++) {
            float dy = my - ((float)y + 0.5f);
            for (int x = ax; x < bx; x++) {
                int q = (y - y0) * VW_TILE_SIZE + (x - x0);
                if (done[q]) continue;
                float dx = mx - ((float)x + 0.5f);
                float power = vw__splat_power(con, dx, dy);
                if (power > 0.0f) continue;
                float alpha = vw__splat_alpha(op, power);
                if (alpha < VW_ALPHA_MIN) continue;
                float next_T = T[q] * (1.0f - alpha);
                if (next_T < VW_T_MIN) {
                    done[q] = 1;
                    active--;
                    continue;
                }
                float w = alpha * T[q];
                acc[q][0] += w * col[0], acc[q][1] += w * col[1], acc[q][2] += w * col[2];
                dep[q] += w * z;
                T[q] = next_T;
                last[q] = j - start + 1;
            }
        }
    }
    const float *bg = t->settings.background;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            int q = (y - y0) * VW_TILE_SIZE + (x - x0);
            size_t o = (size_t)y * t->width + x;
            for (int ch = 0; ch < 3; ch++) t->rgb[3 * o + ch] = acc[q][ch] + T[q] * bg[ch];
            t->alpha[o] = 1.0f - T[q];
            t->out_depth[o] = dep[q];
            t->final_T[o] = T[q];
            t->n_contrib[o] = last[q];
        }
}

/* ---- the whole forward ---- */

static vw_status check_inputs(const vw_gaussians *g, const vw_camera *cam, const vw_raster_settings *s, vw_error *err) {
    if (s->sh_degree < 0 || s->sh_degree > VW_SH_MAX_DEGREE)
        return vw_error_set(err, VW_ERR_ARG, NULL, "rasterizer: SH degree %d is outside 0..%d", s->sh_degree,
                            VW_SH_MAX_DEGREE);
    if (cam->width <= 0 || cam->height <= 0 || cam->width > 65536 || cam->height > 65536)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "rasterizer: image size %dx%d is out of range", cam->width,
                            cam->height);
    if (!(cam->fx > 0 && cam->fy > 0 && isfinite(cam->cx) && isfinite(cam->cy)))
        return vw_error_set(err, VW_ERR_VALUE, NULL, "rasterizer: bad intrinsics fx %g fy %g cx %g cy %g", cam->fx,
                            cam->fy, cam->cx, cam->cy);
    if (g->n < 0) return vw_error_set(err, VW_ERR_VALUE, NULL, "rasterizer: negative Gaussian count %d", g->n);
    return VW_OK;
}

vw_status vw_raster_forward(vw_raster_out *out, vw_raster_tape *t, const vw_gaussians *g, const vw_camera *cam,
                            const vw_raster_settings *s, vw_pool *pool, vw_error *err) {
    vw_status st = check_inputs(g, cam, s, err);
    if (st != VW_OK) return st;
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
    if ((st = reserve_isects(t, (size_t)total, !s->no_backward, err)) != VW_OK) return st;

    sort_by_depth(t);
    bin_ctx bc = {t, 0};
    vw_pool_run(pool, VW__BIN_CHUNKS, bin_task, &bc);
    bin_cursors(t);
    bc.fill = 1;
    vw_pool_run(pool, VW__BIN_CHUNKS, bin_task, &bc);

    vw_pool_run(pool, t->n_tiles, composite_task, t);

    out->width = t->width, out->height = t->height;
    out->rgb = t->rgb, out->alpha = t->alpha, out->depth = t->out_depth;
    out->radii = t->radii;
    out->n_visible = n_visible;
    return VW_OK;
}
