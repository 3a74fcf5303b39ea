/* densify.h: adaptive density control of 3D Gaussian splatting (clone, split, prune, opacity reset).
 *
 * After each backward, vw_densify_accumulate adds, for every Gaussian visible in the view, the norm
 * of the gradient of its projected mean in NDC-like units (dL/dpixel_x * W/2, dL/dpixel_y * H/2:
 * 3DGS's and gsplat's convention, in which the 2e-4 threshold is meant), counts the view, and keeps
 * its largest screen radius as a fraction of max(W, H).
 * Every `refine_every` steps from `start_step` to `stop_step`, vw_densify_step:
 *   - prunes Gaussians with opacity < prune_opacity, and after the first opacity reset those whose
 *     largest world scale exceeds prune_world_scale * extent or (before stop_screen_size_at) whose
 *     screen size exceeded prune_screen_size;
 *   - of the rest, those whose mean accumulated gradient exceeds grad_threshold are cloned (largest
 *     scale <= size_threshold * extent: an exact copy) or split (into n_split samples drawn from the
 *     Gaussian, scales divided by split_scale_div; the original goes);
 *   - never lets the count pass max_gaussians: the candidates with the largest gradients go first;
 *   - every reset_every steps before stop_step clamps opacities to reset_opacity (none at
 *     stop_step itself, as in 3DGS: no refinement would follow it).
 * Parameters and both Adam moments are rebuilt with ONE index list (vw_gaussians_remap on each);
 * the moments of new Gaussians (clones and split samples) start at zero, as in 3DGS and gsplat, and
 * so do the opacity moments after a reset. The accumulators restart after every refinement.
 * Defaults: splatfacto at the time of the paper (docs/method.md), named below.
 */
#ifndef VW_DENSIFY_H
#define VW_DENSIFY_H

#include "core/gaussians.h"
#include "core/status.h"
#include "train/adam.h"
#include "train/rng.h"

#define VW_DENSIFY_REFINE_EVERY 100
#define VW_DENSIFY_START 500
#define VW_DENSIFY_STOP 15000
#define VW_DENSIFY_GRAD_THRESHOLD 2e-4f
#define VW_DENSIFY_SIZE_THRESHOLD 0.01f /* of the extent: clone at or below, split above */
#define VW_DENSIFY_N_SPLIT 2
#define VW_DENSIFY_SPLIT_SCALE_DIV 1.6f /* 3DGS: scales / (0.8 * N) with N = 2 */
#define VW_DENSIFY_PRUNE_OPACITY 0.1f   /* splatfacto cull_alpha_thresh (3DGS: 0.005) */
#define VW_DENSIFY_RESET_EVERY 3000
#define VW_DENSIFY_RESET_OPACITY 0.2f     /* splatfacto: 2 * cull_alpha_thresh (3DGS: 0.01) */
#define VW_DENSIFY_PRUNE_WORLD_SCALE 0.5f /* of the extent: splatfacto cull_scale_thresh */
#define VW_DENSIFY_PRUNE_SCREEN 0.15f     /* of max(W, H): splatfacto cull_screen_size */
#define VW_DENSIFY_STOP_SCREEN 4000       /* splatfacto stop_screen_size_at */
#define VW_DENSIFY_MAX_GAUSSIANS 2000000  /* default hard cap (memory on a 2-core box) */

/* Start from vw_densify_defaults. Zero or a negative value switches a rule off where that makes
 * sense (prune_opacity, prune_world_scale, prune_screen_size, reset_every, stop_step). */
typedef struct vw_densify_options {
    int refine_every, start_step, stop_step;
    float grad_threshold, size_threshold;
    int n_split;
    float split_scale_div;
    float prune_opacity;
    int reset_every;
    float reset_opacity;
    float prune_world_scale, prune_screen_size;
    int stop_screen_size_at;
    int max_gaussians;
} vw_densify_options;

/* Every field's default: the defines above. */
void vw_densify_defaults(vw_densify_options *o);

/* Per-Gaussian accumulators since the last refinement. */
typedef struct vw_densify_state {
    int n, capacity;
    float *grad_sum;   /* [n] sum over views of the NDC gradient norm of the mean */
    int *vis_count;    /* [n] views in which it was visible */
    float *max_screen; /* [n] largest radius / max(W, H) */
} vw_densify_state;

vw_status vw_densify_state_init(vw_densify_state *st, int n, vw_error *err);
void vw_densify_state_free(vw_densify_state *st);
/* Sets n and zeroes the accumulators, growing the arrays when needed. */
vw_status vw_densify_state_reset(vw_densify_state *st, int n, vw_error *err);

/* d_mean2d [n][2] dL/d(pixel position), radii [n] (0: not visible) of one view of width x height. */
void vw_densify_accumulate(vw_densify_state *st, const float *d_mean2d, const int *radii, int width, int height);

typedef struct vw_densify_report {
    int refined; /* 1 when this step refined */
    int reset;   /* 1 when opacities were reset */
    int n_before, n_cloned, n_split, n_pruned, n_after;
    int n_capped; /* candidates left out by max_gaussians */
} vw_densify_report;

/* To be called after step `step` (steps done, 1-based) has updated the parameters. Does nothing
 * unless the step is a refinement or reset step. o must be resolved; params, adam moments and st
 * must have the same n. rng draws the split samples. */
vw_status vw_densify_step(vw_densify_report *rep, vw_gaussians *params, vw_adam *adam, vw_densify_state *st,
                          const vw_densify_options *o, long step, float extent, vw_rng *rng, vw_error *err);

/* Removes the Gaussians whose prune [n] is non-zero from params and both Adam moments (one remap,
 * the kept keep their order) and resets st to the new count; rep counts them in n_pruned. */
vw_status vw_densify_prune(vw_densify_report *rep, vw_gaussians *params, vw_adam *adam, vw_densify_state *st,
                           const unsigned char *prune, vw_error *err);

#endif
