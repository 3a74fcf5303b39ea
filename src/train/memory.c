/* memory.c: the training memory estimate (see memory.h). */
#include "train/memory.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "core/gaussians.h"
#include "splat/raster_tape.h"
#include "veggie/regularizer.h"

#define FLOAT_BYTES 4.0
/* Headroom: the parameters start at n + n/2 (vw_trainer_init) and the densifier's reserve grows
 * by a quarter; the gradients, work and tape grow to n + n/4 (train.c, raster_forward.c). */
#define PARAM_SLACK 1.5
#define WORK_SLACK 1.25
/* Tile intersections per Gaussian on average (16x16 tiles): an allowance, not a bound (a Gaussian
 * as wide as the image covers every tile); the measured peak against this estimate is in the
 * docs/reliability.md (Memory). */
#define ISECTS_PER_GAUSSIAN 10.0
#define TAPE_BYTES_PER_GAUSSIAN                                                                                        \
    (64.0 + 1 + 4 + 16 + 4 + 4 * 4)                       /* splat record, clamped, radii, rect, isect_start, sort */
#define ISECT_BYTES (2 * 4.0 + VW__P_COUNT * FLOAT_BYTES) /* tile_ids, gauss_isect, partial */
#define DENSIFY_BYTES (4.0 + 4 + 4 + 1 + 4 * 2)           /* accumulators; what/index during refinement */
/* d_mean2d, the assignment (veggie id, permutation) and the regularizer's context */
#define TRAIN_WORK_BYTES (2 * 4.0 + 2 + 1 + VW_VEGGIE_BYTES_PER_GAUSSIAN)
/* Per pixel: tape rgb+alpha+depth+T+n_contrib (7 floats), loss statistics (12) and the blurred
 * derivative maps (9), the image gradient (3), the evaluation's render and its PNG (4). */
#define PIXEL_BYTES ((7.0 + 12 + 9 + 3 + 4) * FLOAT_BYTES)
/* The program, Embree, assimp, the built-in catalog, thread stacks: `veggie train --resume` of a
 * finished 64 px run (no step taken) peaked at 15 MiB resident; 32 MiB leaves room. */
#define BASE_BYTES (32.0 * 1024 * 1024)

static double bytes_per_gaussian(void) {
    double g = vw_gaussians_stride() * FLOAT_BYTES;
    /* parameters + two moments at PARAM_SLACK, and a second copy of each for when the densifier
     * grows a block past its capacity (it remaps in place otherwise, and copies one block at a
     * time: an upper bound); gradients at WORK_SLACK */
    double state = 3 * g * PARAM_SLACK + 3 * g + g * WORK_SLACK;
    double work = (TRAIN_WORK_BYTES + TAPE_BYTES_PER_GAUSSIAN + ISECTS_PER_GAUSSIAN * ISECT_BYTES) * WORK_SLACK;
    return state + work + DENSIFY_BYTES;
}

void vw_train_memory_estimate(vw_train_memory *m, double n_pixels, int with_alpha, double max_pixels,
                              double n_gaussians) {
    m->images = n_pixels * (with_alpha ? 4 : 3) * FLOAT_BYTES;
    m->per_gaussian = bytes_per_gaussian();
    m->gaussians = n_gaussians * m->per_gaussian;
    m->pixels = max_pixels * PIXEL_BYTES;
    m->base = BASE_BYTES;
    m->total = m->images + m->gaussians + m->pixels + m->base;
}

long vw_train_memory_max_gaussians(double limit, double n_pixels, int with_alpha, double max_pixels) {
    vw_train_memory m;
    vw_train_memory_estimate(&m, n_pixels, with_alpha, max_pixels, 0);
    if (m.total >= limit) return 0;
    double n = floor((limit - m.total) / m.per_gaussian);
    return n > 2e9 ? 2000000000L : (long)n;
}
