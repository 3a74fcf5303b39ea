/* regularizer.h: the veggie regularizer and veggie dropout (paper 3.1.1-3.1.3; SPEC.md).
 *
 * For a Gaussian with s = exp(log_scale): R_g = (sx/sy, sx/sz, sy/sz). For vegetable v and each of
 * the 6 axis permutations p, R_{v,p} is the same ratio vector of the permuted extents.
 * D(g,v) = min_p |R_g - R_{v,p}|, v*(g) = argmin over the vegetables not dropped.
 * Loss = lambda * |(D(g, v*(g)))_g|_2 / sqrt(N)  (normalised so lambda does not depend on N).
 * v* and p* are fixed within a step; the gradient flows to the log-scales through the ratios.
 */
#ifndef VW_REGULARIZER_H
#define VW_REGULARIZER_H

#include <stdint.h>

#include "core/gaussians.h"
#include "core/pool.h"
#include "veggie/catalog.h"

typedef enum vw_dropout {
    VW_DROPOUT_REPEATED, /* drop the most used vegetable until none exceeds rho (default) */
    VW_DROPOUT_SINGLE,   /* the paper's: drop once per step */
    VW_DROPOUT_NONE,
    VW_DROPOUT_COUNT
} vw_dropout;

typedef struct vw_veggie_options {
    float lambda;        /* loss weight */
    int start_step;      /* first step with the loss on (paper: 100) */
    float rho;           /* dropout cap on any vegetable's share (paper: 1/6) */
    vw_dropout dropout;
    float color_weight;  /* > 0: add colour distance to D for assignment (colour-aware option) */
    float tolerance;     /* a Gaussian "fits" when D <= tolerance (for the statistics) */
} vw_veggie_options;

/* Filled by the defaults (the chosen lambda etc.). */
void vw_veggie_options_default(vw_veggie_options *o);

typedef struct vw_veggie_stats {
    int n_veggies;
    int counts[256];     /* per vegetable */
    float max_share;     /* share of the most used vegetable */
    float mean_d, median_d;
    float frac_fit;      /* share with D <= tolerance */
    float entropy_norm;  /* entropy of the distribution / log(n_veggies) */
} vw_veggie_stats;

/* Assigns every Gaussian its vegetable and permutation (with dropout), returns the loss, and
 * accumulates its gradient into d_log_scales [n][3] when not NULL. veggie [n], perm [n] outputs.
 * stats may be NULL. */
float vw_veggie_step(float *d_log_scales, int16_t *veggie, uint8_t *perm, vw_veggie_stats *stats,
                     const vw_gaussians *g, const vw_catalog *c, const vw_veggie_options *o, vw_pool *pool);

#endif
