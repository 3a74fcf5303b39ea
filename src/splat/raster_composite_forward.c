/* raster_composite_forward.c: the forward's compositing of one 16x16 tile, the hottest loop of
 * training (raster_forward.c runs it over the tiles). Built twice, as this file (SSE, the baseline)
 * and as raster_composite_forward_v3.c (x86-64-v3: AVX2 + FMA, where vw__vi_any and
 * vw__vall_below are one vptest / vmovmskps: raster_simd.h); vw__composite_forward_pick chooses at
 * run time. Both are built with -ffp-contract=fast (CMakeLists.txt), so the v3 build fuses
 * a * b + c and differs from the baseline in the last bits; one machine always runs the same build. */
#include "splat/raster_composite.h"

#include "splat/raster_simd.h"

#define TILE_PX (VW_TILE_SIZE * VW_TILE_SIZE)

/* Live pixels of rows [r0, r1) from their lanes; returns how many fewer there are. */
static inline int recount_rows(int *row_alive, const vw__vi *alive, int r0, int r1) {
    int fewer = 0;
    for (int r = r0; r < r1; r++) {
        int n = 0;
        for (int v = 0; v < VW__ROW_VECS; v++)
            n -= vw__vi_hsum(alive[r * VW__ROW_VECS + v]); /* lanes -1 or 0 */
        fewer += row_alive[r] - n;
        row_alive[r] = n;
    }
    return fewer;
}

/* Walks the tile's list front to back, each Gaussian over the 8-pixel vectors (raster_simd.h)
 * that touch its alpha box (pixels outside the box fail the alpha rule anyway, so this only saves
 * work), with masks instead of branches inside a vector; a vector whose lanes all lie below the
 * splat's power cutoff is skipped before its exp, and rows whose pixels all stopped are skipped.
 * Pixels outside the image start dead. */
/* record (a constant in each caller, so each build has a copy without it): also write each
 * entry's largest blend weight T * alpha over the tile's pixels to t->entry_weight [j]. */
static inline __attribute__((always_inline)) void composite_tile(vw_raster_tape *t, int tile, const int record) {
    int x0 = (tile % t->tiles_x) * VW_TILE_SIZE, y0 = (tile / t->tiles_x) * VW_TILE_SIZE;
    int x1 = x0 + VW_TILE_SIZE < t->width ? x0 + VW_TILE_SIZE : t->width;
    int y1 = y0 + VW_TILE_SIZE < t->height ? y0 + VW_TILE_SIZE : t->height;
    enum { NV = TILE_PX / VW__LANES };
    vw__vf T[NV], cr[NV], cg[NV], cb[NV], dep[NV], pxc[VW__ROW_VECS];
    vw__vi last[NV], alive[NV];
    for (int v = 0; v < VW__ROW_VECS; v++)
        for (int l = 0; l < VW__LANES; l++)
            pxc[v][l] = (float)(x0 + VW__LANES * v + l) + 0.5f;
    for (int i = 0; i < NV; i++) {
        T[i] = vw__vf_set1(1.0f);
        cr[i] = cg[i] = cb[i] = dep[i] = vw__vf_set1(0.0f);
        last[i] = vw__vi_set1(0);
        for (int l = 0; l < VW__LANES; l++) {
            int q = VW__LANES * i + l, x = x0 + q % VW_TILE_SIZE, y = y0 + q / VW_TILE_SIZE;
            alive[i][l] = x < x1 && y < y1 ? -1 : 0;
        }
    }
    int active = (x1 - x0) * (y1 - y0);
    int row_alive[VW_TILE_SIZE]; /* live pixels per row: dead rows are skipped */
    for (int r = 0; r < VW_TILE_SIZE; r++)
        row_alive[r] = y0 + r < y1 ? x1 - x0 : 0;
    int start = t->tile_start[tile], end = t->tile_start[tile + 1];
    for (int j = start; j < end && active > 0; j++) {
        if (j + VW__PREFETCH_AHEAD < end) __builtin_prefetch(t->splat + t->tile_ids[j + VW__PREFETCH_AHEAD]);
        const vw__splat sp = t->splat[t->tile_ids[j]];
        int ax, bx, ay, by;
        vw__pixel_span(&ax, &bx, sp.mx, sp.ext_x, x0, x1);
        int v0 = (ax - x0) / VW__LANES, v1 = (bx - x0 + VW__LANES - 1) / VW__LANES; /* vectors touching the box */
        if (v0 >= v1) continue; /* the box misses the tile's columns (a tenth of the entries on the fox) */
        vw__pixel_span(&ay, &by, sp.my, sp.ext_y, y0, y1);
        vw__vrow e[VW__ROW_VECS];
        for (int v = v0; v < v1; v++)
            e[v] = vw__vrow_make(sp.mx, sp.ca, sp.cb, pxc[v]);
        vw__vi idx = vw__vi_set1(j - start + 1), stopped = vw__vi_set1(0);
        vw__vf w_max = vw__vf_set1(0.0f);
        for (int y = ay; y < by; y++) {
            int r = y - y0;
            if (!row_alive[r]) continue;
            float dy = sp.my - ((float)y + 0.5f), c_dy2 = vw__row_c_dy2(sp.cc, dy);
            for (int v = v0; v < v1; v++) {
                int i = r * VW__ROW_VECS + v;
                vw__vsplat s = vw__vpower(&e[v], dy, c_dy2);
                if (vw__vall_below(s.power, sp.cutoff)) continue; /* a third of the vectors on the fox */
                vw__valpha(&s, sp.opacity);
                vw__vf next_T = T[i] * (1.0f - s.alpha);
                vw__vi valid = alive[i] & vw__vpasses(&s);
                vw__vi stop = valid & (next_T < VW_T_MIN);
                vw__vi take = valid & ~stop;
                vw__vf w = vw__vf_select(take, s.alpha * T[i], vw__vf_set1(0.0f));
                cr[i] += w * sp.r, cg[i] += w * sp.g, cb[i] += w * sp.b, dep[i] += w * sp.depth;
                if (record) w_max = vw__vf_select(w > w_max, w, w_max);
                T[i] = vw__vf_select(take, next_T, T[i]);
                last[i] = vw__vi_select(take, idx, last[i]);
                alive[i] &= ~stop;
                stopped |= stop;
            }
        }
        /* Rare: a pixel of this entry's rows stopped. Recounted once an entry, not once a row (the
         * check was a tenth of the loop's instructions); no other row of the entry depends on it. */
        if (vw__vi_any(stopped)) active -= recount_rows(row_alive, alive, ay - y0, by - y0);
        if (record) t->entry_weight[j] = vw__vf_hmax(w_max);
    }
    const float *bg = t->settings.background;
    int tile_last = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            int q = (y - y0) * VW_TILE_SIZE + (x - x0), i = q / VW__LANES, l = q % VW__LANES;
            if (last[i][l] > tile_last) tile_last = last[i][l];
            size_t o = (size_t)y * t->width + x;
            float Tq = T[i][l];
            t->rgb[3 * o] = cr[i][l] + Tq * bg[0];
            t->rgb[3 * o + 1] = cg[i][l] + Tq * bg[1];
            t->rgb[3 * o + 2] = cb[i][l] + Tq * bg[2];
            t->alpha[o] = 1.0f - Tq;
            t->out_depth[o] = dep[i][l];
            t->final_T[o] = Tq;
            t->n_contrib[o] = last[i][l];
        }
    t->tile_last[tile] = tile_last;
}

void VW__ISA(vw__composite_forward_tile)(vw_raster_tape *t, int tile) {
    composite_tile(t, tile, 0);
}

void VW__ISA(vw__composite_forward_weights_tile)(vw_raster_tape *t, int tile) {
    composite_tile(t, tile, 1);
}

#ifndef VW__COMPOSITE_V3
static int force_baseline; /* tests: run the baseline build on a CPU that has x86-64-v3 */

void vw__composite_force_baseline(int on) {
    force_baseline = on;
}

/* x86-64-v3 needs AVX2 and FMA (and the OS's AVX state, which __builtin_cpu_supports checks). */
static int cpu_has_v3(void) {
#if defined(__x86_64__) && defined(__GNUC__)
    return !force_baseline && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
    return 0;
#endif
}

vw__composite_forward_fn *vw__composite_forward_pick(void) {
    return cpu_has_v3() ? vw__composite_forward_tile_v3 : vw__composite_forward_tile;
}

vw__composite_forward_fn *vw__composite_forward_weights_pick(void) {
    return cpu_has_v3() ? vw__composite_forward_weights_tile_v3 : vw__composite_forward_weights_tile;
}

vw__composite_backward_fn *vw__composite_backward_pick(void) {
    return cpu_has_v3() ? vw__composite_backward_tile_v3 : vw__composite_backward_tile;
}
#endif
