/* memory.h: an estimate of a training run's peak memory from its counts and resolution, and the
 * Gaussian count a memory limit allows (for `veggie train --max-memory`).
 *
 * Peak = images + Gaussians x bytes per Gaussian + pixels of the largest view x bytes per pixel
 * + a fixed base (the program, its libraries, the catalog, thread stacks touched). Bytes per
 * Gaussian count, with the headroom each buffer grows by (see the constants in memory.c):
 * parameters, gradients, Adam's two moments, the densifier's accumulators and the remap's second
 * copy of parameters and moments, the trainer's work (d_mean2d, veggie ids), the rasterizer's tape
 * (projected splat records, rects, sort keys) and its tile intersections (an average number per
 * Gaussian) with the backward's partial gradients. Bytes per pixel: the rasterizer's output
 * buffers, the loss's SSIM statistics and derivative maps, the image gradient.
 * The real peak was measured against this estimate (docs/reliability.md, Memory).
 */
#ifndef VW_TRAIN_MEMORY_H
#define VW_TRAIN_MEMORY_H

#include <stddef.h>

#include "core/units.h" /* vw_format_bytes for the estimate's callers */

typedef struct vw_train_memory {
    double images;       /* bytes of the loaded views (float RGB, plus alpha when kept) */
    double per_gaussian; /* bytes per Gaussian at the peak */
    double gaussians;    /* n_gaussians x per_gaussian */
    double pixels;       /* per-pixel work for the largest view */
    double base;         /* program, libraries, catalog */
    double total;
} vw_train_memory;

/* n_pixels: sum over views of width x height (after downscale); max_pixels: the largest view's. */
void vw_train_memory_estimate(vw_train_memory *m, double n_pixels, int with_alpha, double max_pixels,
                              double n_gaussians);

/* The largest Gaussian count whose estimate stays within limit bytes (0 when even the images and
 * the base do not fit). */
long vw_train_memory_max_gaussians(double limit, double n_pixels, int with_alpha, double max_pixels);

#endif
