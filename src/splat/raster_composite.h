/* raster_composite.h: the compositing kernels of one tile, forward and backward, each built for
 * the baseline (SSE) and for x86-64-v3 (AVX2 + FMA), and the run-time choice between the builds.
 * A function pointer rather than GCC's target_clones: only a whole translation unit built for
 * x86-64-v3 may use AVX instructions the generic vector code cannot express (vptest, vmovmskps),
 * which take 5-6% of these loops' instructions off (callgrind, the trained fox). */
#ifndef VW_RASTER_COMPOSITE_H
#define VW_RASTER_COMPOSITE_H

#include "splat/raster_tape.h"

#ifdef VW__COMPOSITE_V3
#define VW__ISA(name) name##_v3
#else
#define VW__ISA(name) name
#endif

typedef void vw__composite_forward_fn(vw_raster_tape *t, int tile);
typedef void vw__composite_backward_fn(const vw_raster_tape *t, const float *d_rgb, const float *d_alpha, int tile);

/* Composites tile `tile` of the tape's last forward into its per-pixel outputs and tile_last. */
vw__composite_forward_fn vw__composite_forward_tile, vw__composite_forward_tile_v3;
/* Writes the tile's backward slots (work->partial) from dL/dC (d_rgb [h][w][3]) and dL/dalpha
 * (d_alpha [h][w] or NULL). */
vw__composite_backward_fn vw__composite_backward_tile, vw__composite_backward_tile_v3;

/* The same, also writing each list entry's largest blend weight to entry_weight (tape.h). */
vw__composite_forward_fn vw__composite_forward_weights_tile, vw__composite_forward_weights_tile_v3;

/* The builds for this CPU: x86-64-v3 where it has AVX2 and FMA. */
vw__composite_forward_fn *vw__composite_forward_pick(void);
vw__composite_forward_fn *vw__composite_forward_weights_pick(void);
vw__composite_backward_fn *vw__composite_backward_pick(void);

/* Tests only: 1 makes the picks return the baseline builds on any CPU (not thread-safe). */
void vw__composite_force_baseline(int on);

#endif
