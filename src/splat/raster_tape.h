/* raster_tape.h: what vw_raster_forward leaves for vw_raster_backward (and the tests), laid out
 * for the CPU backend; the reference backend fills only the outputs.
 *
 * The forward fills every field; the backward reads the tape through a const pointer and writes
 * only into `work`, a buffer the forward already sized (so the backward never allocates and
 * cannot fail). Buffers grow when a forward needs more and are kept between calls.
 *
 * Intersections: each visible Gaussian g covers the tiles of its rect; its k-th tile (rect in row
 * order) is intersection gauss_isect[isect_start[g] + k], a position in tile_ids (binning), then
 * the backward's slot of that pair (see the slots below; rewritten once compositing has sized
 * them, so that the backward's per-Gaussian sums read their slots without walking tiles). Each tile's
 * range [tile_start[t], tile_start[t+1]) of tile_ids lists its Gaussians front to back (a stable
 * depth sort, so ties keep index order, the same order as the reference). */
#ifndef VW_RASTER_TAPE_H
#define VW_RASTER_TAPE_H

#include <stddef.h>
#include <stdint.h>

#include "splat/raster.h"
#include "splat/raster_internal.h"

/* Per intersection the backward's compositing writes these partial gradients (one slot per tile
 * and Gaussian, so no two tasks ever write the same float); a per-Gaussian pass then sums a
 * Gaussian's slots in tile order. The result does not depend on threads or scheduling. Only list
 * entries before their tile's last contributor (tile_last) have a slot. */
enum {
    VW__P_MEAN2D_X,
    VW__P_MEAN2D_Y,
    VW__P_CONIC_A,
    VW__P_CONIC_B,
    VW__P_CONIC_C,
    VW__P_OPACITY, /* dL/d(opacity after the sigmoid) */
    VW__P_COLOR_R,
    VW__P_COLOR_G,
    VW__P_COLOR_B,
    VW__P_COUNT
};

typedef struct vw__raster_work {
    float *partial; /* [n_slots][VW__P_COUNT], tile t's entry j at slot_start[t] + j, j < tile_last[t] */
    size_t cap_partial;
} vw__raster_work;

/* A projected Gaussian, what compositing reads: one record (52 bytes) so that a tile's walk
 * through its list touches one or two cache lines per Gaussian. */
typedef struct vw__splat {
    float mx, my;       /* mean2d, pixels */
    float ca, cb, cc;   /* conic */
    float opacity;      /* sigmoid of the logit */
    float r, g, b;      /* SH colour after the clamp at 0 */
    float depth;        /* camera z */
    float ext_x, ext_y; /* half-extents of the alpha >= 1/255 box, see vw__alpha_extent */
    float cutoff;       /* vw__power_cutoff(opacity): vectors whose power lies below it are skipped */
} vw__splat;

/* The compositing walks prefetch the splat record this many list entries ahead: the records are
 * read in depth order, scattered over memory, and the load was the single hottest instruction. */
#define VW__PREFETCH_AHEAD 8

/* The depth-sort chunks of the binning: each chunk counts and fills its own per-tile cursors. */
#define VW__BIN_CHUNKS 16

struct vw_raster_tape {
    vw_raster_backend backend; /* whose forwards fill it (vw_raster_tape_new) */

    /* what the last forward was given (every backend fills these and the outputs: radii, rgb,
     * alpha, out_depth, n_visible; the rest is the CPU backend's) */
    int n; /* Gaussians */
    vw__cam cam;
    vw_raster_settings settings;
    int width, height, tiles_x, tiles_y, n_tiles;

    /* per Gaussian [n] (meaningful where radii > 0) */
    vw__splat *splat; /* [n] */
    uint8_t *clamped; /* [n] bit k: channel k was clamped */
    int *radii;       /* [n] pixels, 0 when culled (off screen, behind the near plane) */
    int *rect;        /* [n][4] tile rect x0 y0 x1 y1 (exclusive) */
    int *isect_start; /* [n + 1] prefix sums of the tile counts */
    size_t cap_n;

    /* visible Gaussians front to back */
    int n_visible;
    int *order;         /* [n_visible] */
    int *order_tmp;     /* [n] radix sort work */
    uint32_t *keys;     /* [n] */
    uint32_t *keys_tmp; /* [n] */

    /* tiles */
    int n_isect;
    int *tile_start; /* [n_tiles + 1] */
    int *tile_last;  /* [n_tiles] the largest n_contrib in the tile: later list entries never count */
    int *slot_start; /* [n_tiles + 1] prefix sums of tile_last: the backward's slots */
    int n_slots;
    int *chunk_count; /* [VW__BIN_CHUNKS][n_tiles]: counts, then cursors */
    size_t cap_tiles;
    int *tile_ids;    /* [n_isect] Gaussian index */
    int *gauss_isect; /* [n_isect] position in tile_ids; after the forward (unless no_backward) the slot, -1 for none */
    float *entry_weight; /* [n_isect] settings.max_weight only: tile list entry j's largest T * alpha */
    size_t cap_isect;
    float *max_weight; /* [n] settings.max_weight only: each Gaussian's largest T * alpha in any pixel */
    size_t cap_weight_isect, cap_weight_n;

    /* per pixel [height][width] */
    float *rgb;       /* [h][w][3] */
    float *alpha;     /* 1 - final_T */
    float *out_depth; /* sum of T_i alpha_i z_i */
    float *final_T;   /* transmittance after the last contributor */
    int *n_contrib;   /* 1 + tile-list index of the last contributing Gaussian, 0 for none */
    size_t cap_px;

    vw__raster_work *work; /* the backward's scratch, sized by the forward */
};

/* The compositing backward alone (for its finite-difference test): d2d [n][VW__P_COUNT] gets each
 * Gaussian's dL/d(mean2d, conic, opacity after the sigmoid, colour after the clamp); zero where
 * culled. */
void vw__raster_backward_2d(float *d2d, const float *d_rgb, const float *d_alpha, const vw_raster_tape *tape,
                            vw_pool *pool);

/* min(max(x, lo), hi) without libm's NaN-aware calls, in the forms that are one maxss and one minss
 * (no branch: the span's ends are data the predictor cannot learn); NaN gives lo. */
static inline float vw__clampf(float x, float lo, float hi) {
    x = x > lo ? x : lo;
    return x < hi ? x : hi;
}

/* Shared by forward and backward: the pixel columns [*a, *b) (or rows) of the tile range
 * [lo, hi) whose centres p + 0.5 lie in [m - e, m + e]. Empty when e < 0. */
static inline void vw__pixel_span(int *a, int *b, float m, float e, int lo, int hi) {
    float fa = ceilf(m - e - 0.5f), fb = floorf(m + e - 0.5f) + 1.0f;
    fa = vw__clampf(fa, (float)lo, (float)hi);
    fb = vw__clampf(fb, (float)lo, (float)hi);
    *a = (int)fa;
    *b = e < 0.0f ? *a : (int)fb;
}

#endif
