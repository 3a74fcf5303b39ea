/* regularizer.h: the veggie regularizer and veggie dropout (paper 3.1.1-3.1.3; docs/method.md).
 *
 * For a Gaussian with s = exp(log_scale): R_g = (sx/sy, sx/sz, sy/sz). For vegetable v and each of
 * the 6 axis permutations p, R_{v,p} is the same ratio vector of the permuted extents
 * S_p = (S[P[0]], S[P[1]], S[P[2]]), P = vw_axis_perm[p] (axis_perm.h).
 * D(g,v) = min_p |R_g - R_{v,p}|, v*(g) = argmin over the vegetables not dropped.
 * Loss = lambda * |(D(g, v*(g)))_g|_2 / sqrt(N) = lambda * sqrt(mean_g D^2): normalised so that
 * lambda does not depend on the Gaussian count N.
 * v* and p* are fixed within a step; the gradient flows to the log-scales through the ratios:
 *   dL/dD_g = lambda D_g / (sqrt(N) |D|_2), dR_xy/dlog_sx = R_xy, dR_xy/dlog_sy = -R_xy, etc.
 *
 * Colour-aware assignment (color_weight w > 0): v* = argmin_v D(g,v) + w |c_g - m_v|_2, where
 * c_g = clamp(0.5 + C0 * sh_dc) is the Gaussian's base colour and m_v the vegetable's mean colour
 * (both sRGB in [0, 1]). Only the shape term D enters the loss and the statistics.
 *
 * Dropout (share of vegetable v = Gaussians assigned to v / N):
 *   NONE:     no dropout.
 *   SINGLE:   one round, as the paper wrote it: every vegetable whose share exceeds rho in the
 *             first assignment is dropped (D = infinity for every Gaussian) and its Gaussians
 *             reassigned once; a vegetable that then exceeds rho stays.
 *   REPEATED: the default, and ours: rounds of "the most used vegetable over the cap keeps its
 *             floor(rho N) best-fitting Gaussians and is dropped (D = infinity) for every other
 *             Gaussian, which fall to their next choice among the vegetables not yet full", until
 *             none exceeds rho. It guarantees the cap whenever n_veggies * rho >= 1 (else the last
 *             open vegetable takes the rest; stats.max_share shows it). Dropping whole vegetables
 *             repeatedly, the literal reading, cascades: measured on a thin-biased synthetic set
 *             (tests/test_regularizer.c) it ended with one vegetable at 91 % and entropy 0.13,
 *             worse than no dropout (0.65), so the drop is per Gaussian beyond the cap.
 *             stats.dropped marks the full (closed) vegetables.
 *
 * Threads: work is split in fixed chunks of Gaussians (VW_VEGGIE_CHUNK), per-chunk sums reduced in
 * chunk order, so results do not depend on the thread count.
 * Owned by the veggie stage (regularizer.c); the trainer runs it each step, `veggify` and the world
 * commands once.
 */
#ifndef VW_REGULARIZER_H
#define VW_REGULARIZER_H

#include <stdint.h>

#include "core/alloc.h"
#include "core/assignment.h"
#include "core/gaussians.h"
#include "core/status.h"
#include "core/pool.h"
#include "veggie/axis_perm.h"
#include "veggie/catalog.h"

#define VW_VEGGIE_CHUNK 4096
/* The permutations are those of axis_perm.h (vw_axis_perm[p][j]: the vegetable axis placed along the
 * Gaussian's axis j), so veggie_perm means one thing to the regularizer and the world builder. */
#define VW_VEGGIE_N_PERMS VW_AXIS_PERM_COUNT

typedef enum vw_dropout {
    VW_DROPOUT_REPEATED, /* cap every vegetable at rho, overflow to next choices (default) */
    VW_DROPOUT_SINGLE,   /* the paper's: drop once per step */
    VW_DROPOUT_NONE,
    VW_DROPOUT_COUNT
} vw_dropout;

/* "repeated", "single", "none" (the CLI's choice names, in enum order). */
extern const char *const vw_dropout_name[VW_DROPOUT_COUNT];

/* Defaults, and where they come from. */
/* Chosen by measurement (docs/benchmarks.md "Regularizer weight": lego 100x100, 1500 steps): the largest
 * weight tried (0.01, 0.03, 0.1, 1, 10) whose held-out PSNR cost is <= 1 dB while mean D drops >= 5x.
 * 0.01: -0.42 dB, median D 0.67 -> 0.015; 0.03: -1.17 dB; 0.1: -2.06 dB. */
#define VW_VEGGIE_DEFAULT_LAMBDA 0.01f
#define VW_VEGGIE_DEFAULT_START 100         /* paper 3.1.1 */
#define VW_VEGGIE_DEFAULT_RHO (1.0f / 6.0f) /* paper 3.1.3 */
#define VW_VEGGIE_DEFAULT_TOLERANCE 0.1f    /* "fits": ratios within 0.1 (about 10 %) of the vegetable's */
/* Training's colour-aware assignment weight (veggie train --veggie-color-weight): 0, shape only,
 * the paper's, by measurement (docs/benchmarks.md, "End to end"). 0.5 brings a world in the
 * vegetables' own colours 1.1-2.2 dB closer to the photos, but under --color tint, the world that
 * looks like the scene, it is no better on the lego, the fox and the figurine (-0.2 to +0.6 dB) and
 * 3-4 dB worse on the demo's white sheep (three seeds), whose wool overflows from garlic into cut
 * peaches with dark stones. Post-hoc assignment (veggify) is shape only too. */
#define VW_VEGGIE_TRAIN_COLOR_WEIGHT 0.0f

typedef struct vw_veggie_options {
    float lambda;   /* loss weight */
    int start_step; /* first step with the loss on (paper: 100); applied by the caller */
    float rho;      /* dropout cap on any vegetable's share (paper: 1/6) */
    vw_dropout dropout;
    float color_weight; /* > 0: add colour distance to D for assignment (colour-aware option) */
    float tolerance;    /* a Gaussian "fits" when D <= tolerance (for the statistics) */
} vw_veggie_options;

/* Filled by the defaults (the chosen lambda etc.). */
void vw_veggie_options_default(vw_veggie_options *o);

typedef struct vw_veggie_stats {
    int n_veggies;
    int counts[VW_CATALOG_MAX]; /* per vegetable */
    float max_share;            /* share of the most used vegetable */
    float mean_d, median_d;
    float frac_fit;                  /* share with D <= tolerance */
    float entropy_norm;              /* entropy of the distribution / log(n_veggies) */
    float mean_color_d;              /* mean |base colour - the vegetable's mean colour| (sRGB, 0..sqrt 3) */
    float loss;                      /* the loss vw_veggie_assign returned */
    int n_rounds;                    /* assignment rounds (1 + dropout rounds) */
    int n_dropped;                   /* vegetables dropped this step */
    uint8_t dropped[VW_CATALOG_MAX]; /* 1 where dropped */
} vw_veggie_stats;

/* The ratio vector (sx/sy, sx/sz, sy/sz) of three positive sizes. */
void vw_veggie_ratios(float r[3], const float s[3]);
/* min over the 6 permutations p of |r - R(S_p)|, and that p in *perm (may be NULL). */
float vw_veggie_distance(int *perm, const float r[3], const float extents[3]);

/* ---- the regularizer's context ----
 *
 * Plan, then compute: the context holds the catalog's permuted ratio vectors and every work buffer
 * for up to `capacity` Gaussians, allocated by vw_veggie_ctx_new and vw_veggie_ctx_reserve (when the
 * Gaussian count grows) and never by a step. Per step: vw_veggie_assign (forward: v*, p*, D and the
 * loss), vw_veggie_backward (the gradient to the log-scales), vw_veggie_stats_get when wanted.
 * Nothing in a step allocates, the C library's included (the dropout ranks by quickselect, no qsort).
 * One context serves one caller at a time. */
typedef struct vw_veggie_ctx vw_veggie_ctx;

/* Work bytes per Gaussian a context holds (with the repeated dropout, 8 fewer without). */
#define VW_VEGGIE_BYTES_PER_GAUSSIAN 21

/* A context for catalog c (c->n in [1, VW_CATALOG_MAX]; not copied: it must outlive the context)
 * and options o (copied), with room for capacity >= 0 Gaussians. alloc: NULL for malloc/free, else
 * every block of the context comes from it. Fails only without memory. */
vw_status vw_veggie_ctx_new(vw_veggie_ctx **out, const vw_catalog *c, const vw_veggie_options *o, int capacity,
                            const vw_allocator *alloc, vw_error *err);
void vw_veggie_ctx_free(vw_veggie_ctx *x); /* x may be NULL */
/* Room for at least capacity Gaussians (it only grows). Forgets the last assignment. */
vw_status vw_veggie_ctx_reserve(vw_veggie_ctx *x, int capacity, vw_error *err);
int vw_veggie_ctx_capacity(const vw_veggie_ctx *x);

/* Forward: assigns every Gaussian of g its vegetable and permutation (with dropout) into a
 * (a->n = g->n) and returns the loss in *loss. Needs g->n <= the context's capacity and a's
 * capacity (else VW_ERR_ARG: reserve first). The context keeps D per Gaussian and what the backward
 * and the statistics need. */
vw_status vw_veggie_assign(vw_assignment *a, float *loss, vw_veggie_ctx *x, const vw_gaussians *g, vw_pool *pool,
                           vw_error *err);
/* D(g, v*(g)) per Gaussian [n] of the last vw_veggie_assign. */
const float *vw_veggie_distances(const vw_veggie_ctx *x);
/* Backward: accumulates the gradient of the last assignment's loss into d_log_scales [g->n][3].
 * a and g as given to that vw_veggie_assign (log-scales unchanged since); VW_ERR_ARG when their
 * counts are not the assignment's. */
vw_status vw_veggie_backward(float *d_log_scales, const vw_veggie_ctx *x, const vw_assignment *a, const vw_gaussians *g,
                             vw_pool *pool, vw_error *err);
/* The statistics of the last vw_veggie_assign (a zero-Gaussian one: n_veggies set, the rest 0). */
void vw_veggie_stats_get(vw_veggie_stats *st, vw_veggie_ctx *x);

/* One assignment, for a caller that assigns once (veggify, a splat without vegetables): grows a to
 * g->n, assigns with a context made and freed here, fills st when not NULL, the loss in *loss when
 * not NULL. Fails only without memory. */
vw_status vw_veggie_assign_once(vw_assignment *a, float *loss, vw_veggie_stats *st, const vw_gaussians *g,
                                const vw_catalog *c, const vw_veggie_options *o, vw_pool *pool, vw_error *err);

#endif
