/* raster_composite_backward.c: the backward's compositing of one tile (raster_backward.c runs it
 * over the tiles and sums the slots per Gaussian). Built twice like raster_composite_forward.c:
 * the baseline here and x86-64-v3 in raster_composite_backward_v3.c, chosen at run time.
 *
 * Each pixel walks its Gaussians back to front, starting at its last contributor with the stored
 * final T, and recovers T_i = T_{i+1} / (1 - alpha_i). With g = dL/dC of the pixel and
 * s = sum_{j>i} T_j alpha_j (c_j . g) (what lies behind i):
 *   dL/dalpha_i = T_i (c_i . g) - (s + T_final (bg . g) - T_final dL/dalpha_pixel) / (1 - alpha_i)
 *   dL/dc_i     = T_i alpha_i g
 * then through alpha = opacity exp(power) (no gradient where the 0.99 cap holds) to the opacity,
 * the conic and the 2D mean. The tile writes one slot per (tile, Gaussian) pair of the work
 * buffer: no two tasks touch the same float. */
#include "splat/raster_composite.h"

#include "splat/raster_simd.h"

#define TILE_PX (VW_TILE_SIZE * VW_TILE_SIZE)

/* A Gaussian's gradients in one tile. The geometric ones come from three row sums: with
 * d_power per pixel, D = sum over rows of d_power, E = of d_power dy, F = of d_power dy^2 (lane by
 * lane, dx being the lane's), since
 *   dL/dmx = -sum d_power (a dx + b dy), dL/dmy = -sum d_power (c dy + b dx),
 *   dL/da = -0.5 sum d_power dx^2, dL/db = -sum d_power dx dy, dL/dc = -0.5 sum d_power dy^2. */
typedef struct entry_acc {
    vw__vf D, E, F, op, r, g, b;
} entry_acc;

static inline void write_slot(float *slot, const entry_acc *a, const vw__vrow *e, const vw__splat *sp) {
    /* the two vectors of a row are summed lane by lane first, then across the lanes */
    vw__vf Ddx = a[0].D * e[0].dx + a[1].D * e[1].dx;
    vw__vf Ddx2 = (a[0].D * e[0].dx) * e[0].dx + (a[1].D * e[1].dx) * e[1].dx;
    vw__vf Edx = a[0].E * e[0].dx + a[1].E * e[1].dx;
    float s_dx = vw__vf_hsum(Ddx), s_dx2 = vw__vf_hsum(Ddx2), s_dxdy = vw__vf_hsum(Edx);
    float s_dy = vw__vf_hsum(a[0].E + a[1].E), s_dy2 = vw__vf_hsum(a[0].F + a[1].F);
    slot[VW__P_MEAN2D_X] = -(sp->ca * s_dx + sp->cb * s_dy);
    slot[VW__P_MEAN2D_Y] = -(sp->cc * s_dy + sp->cb * s_dx);
    slot[VW__P_CONIC_A] = -0.5f * s_dx2;
    slot[VW__P_CONIC_B] = -s_dxdy;
    slot[VW__P_CONIC_C] = -0.5f * s_dy2;
    slot[VW__P_OPACITY] = vw__vf_hsum(a[0].op + a[1].op);
    slot[VW__P_COLOR_R] = vw__vf_hsum(a[0].r + a[1].r), slot[VW__P_COLOR_G] = vw__vf_hsum(a[0].g + a[1].g);
    slot[VW__P_COLOR_B] = vw__vf_hsum(a[0].b + a[1].b);
}

/* The forward's walk in reverse, 8 pixels a vector with the same kernels (raster_simd.h); each
 * Gaussian's gradients are summed lane by lane over its rows (a tile row's two vectors apart),
 * then across the lanes, in a fixed order. */
void VW__ISA(vw__composite_backward_tile)(const vw_raster_tape *t, const float *d_rgb, const float *d_alpha_px,
                                          int tile) {
    float *partial = t->work->partial;
    int x0 = (tile % t->tiles_x) * VW_TILE_SIZE, y0 = (tile / t->tiles_x) * VW_TILE_SIZE;
    int x1 = x0 + VW_TILE_SIZE < t->width ? x0 + VW_TILE_SIZE : t->width;
    int y1 = y0 + VW_TILE_SIZE < t->height ? y0 + VW_TILE_SIZE : t->height;
    int start = t->tile_start[tile];
    enum { NV = TILE_PX / VW__LANES };
    vw__vf T[NV], S[NV], Q[NV], G0[NV], G1[NV], G2[NV], pxc[VW__ROW_VECS];
    vw__vi last[NV];
    for (int v = 0; v < VW__ROW_VECS; v++)
        for (int l = 0; l < VW__LANES; l++)
            pxc[v][l] = (float)(x0 + VW__LANES * v + l) + 0.5f;
    for (int i = 0; i < NV; i++) {
        T[i] = vw__vf_set1(1.0f);
        S[i] = Q[i] = G0[i] = G1[i] = G2[i] = vw__vf_set1(0.0f);
        last[i] = vw__vi_set1(0);
    }
    int jmax = 0, row_last[VW_TILE_SIZE] = {0}; /* the largest n_contrib of each row */
    const float *bg = t->settings.background;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++) {
            int q = (y - y0) * VW_TILE_SIZE + (x - x0), i = q / VW__LANES, l = q % VW__LANES;
            size_t o = (size_t)y * t->width + x;
            float Tf = t->final_T[o];
            const float *g = d_rgb + 3 * o;
            G0[i][l] = g[0], G1[i][l] = g[1], G2[i][l] = g[2];
            T[i][l] = Tf;
            Q[i][l] = Tf * (bg[0] * g[0] + bg[1] * g[1] + bg[2] * g[2]) - (d_alpha_px ? Tf * d_alpha_px[o] : 0.0f);
            last[i][l] = t->n_contrib[o];
            if (t->n_contrib[o] > row_last[y - y0]) row_last[y - y0] = t->n_contrib[o];
            if (t->n_contrib[o] > jmax) jmax = t->n_contrib[o];
        }
    const vw__vf zero = vw__vf_set1(0.0f);
    for (int j = jmax - 1; j >= 0; j--) {
        if (j >= VW__PREFETCH_AHEAD) __builtin_prefetch(t->splat + t->tile_ids[start + j - VW__PREFETCH_AHEAD]);
        const vw__splat sp = t->splat[t->tile_ids[start + j]];
        entry_acc a[VW__ROW_VECS];
        vw__vrow e[VW__ROW_VECS];
        for (int v = 0; v < VW__ROW_VECS; v++) {
            a[v] = (entry_acc){zero, zero, zero, zero, zero, zero, zero};
            e[v] = vw__vrow_make(sp.mx, sp.ca, sp.cb, pxc[v]);
        }
        int ax, bx, ay, by;
        vw__pixel_span(&ax, &bx, sp.mx, sp.ext_x, x0, x1);
        vw__pixel_span(&ay, &by, sp.my, sp.ext_y, y0, y1);
        int v0 = (ax - x0) / VW__LANES, v1 = (bx - x0 + VW__LANES - 1) / VW__LANES;
        if (v0 >= v1) by = ay; /* the box misses the tile's columns: no rows, a zero slot */
        vw__vi jv = vw__vi_set1(j);
        for (int y = ay; y < by; y++) {
            if (j >= row_last[y - y0]) continue; /* no pixel of the row reaches this far back */
            float dy = sp.my - ((float)y + 0.5f), c_dy2 = vw__row_c_dy2(sp.cc, dy), dy2 = dy * dy;
            for (int v = v0; v < v1; v++) {
                int i = (y - y0) * VW__ROW_VECS + v;
                vw__vsplat s = vw__vpower(&e[v], dy, c_dy2);
                if (vw__vall_below(s.power, sp.cutoff)) continue; /* no lane passes: adds only zeros */
                vw__valpha(&s, sp.opacity);
                vw__vi valid = (jv < last[i]) & vw__vpasses(&s);
                vw__vf inv_one_minus = 1.0f / (1.0f - s.alpha); /* alpha <= 0.99 */
                vw__vf Ti = T[i] * inv_one_minus;
                vw__vf cgk = sp.r * G0[i] + sp.g * G1[i] + sp.b * G2[i];
                vw__vf d_alpha = Ti * cgk - (S[i] + Q[i]) * inv_one_minus;
                vw__vf w = vw__vf_select(valid, s.alpha * Ti, zero);
                S[i] += w * cgk; /* w = 0 leaves S as it was */
                T[i] = vw__vf_select(valid, Ti, T[i]);
                a[v].r += w * G0[i], a[v].g += w * G1[i], a[v].b += w * G2[i];
                vw__vi unclamped = valid & (s.raw < VW_ALPHA_MAX);
                vw__vf d_power = vw__vf_select(unclamped, d_alpha * s.alpha, zero);
                a[v].op += vw__vf_select(unclamped, s.vis * d_alpha, zero);
                a[v].D += d_power;
                a[v].E += d_power * dy;
                a[v].F += d_power * dy2;
            }
        }
        write_slot(partial + (size_t)(t->slot_start[tile] + j) * VW__P_COUNT, a, e, &sp);
    }
}
