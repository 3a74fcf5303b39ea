/* loss.h: the photometric loss of 3D Gaussian splatting and its hand-written backward.
 *
 *   L = (1 - lambda) * L1 + lambda * (1 - SSIM),   lambda = 0.2 (3DGS, splatfacto)
 *
 * L1 is the mean absolute difference over every pixel and channel. SSIM is the mean of the SSIM
 * map of Wang et al. 2004 over every pixel and channel, each channel on its own, with statistics
 * taken under an 11x11 Gaussian window of sigma 1.5 (normalised to sum 1) and zero padding at the
 * borders, as 3DGS's ssim() does with conv2d(padding=5).
 *
 * Fast path (vw_loss_forward / vw_loss_backward): the window is separable, so every blur is a
 * horizontal then a vertical 11-tap pass over planar rows (one plane per statistic and channel, so
 * the inner loops run along a row and vectorise); each pass is threaded over blocks of rows.
 * The forward computes, per pixel and channel, dS/dmu_x, dS/dE[x^2] and dS/dE[xy] and keeps their
 * horizontal blur in the tape (the window is symmetric, so the adjoint of the blur is the same
 * blur); the backward adds the vertical blur and combines them with x and y. The blurs sum their
 * 11 taps in a fixed order per pixel, so the SSE and AVX2 builds of the passes give the same bits;
 * the x86-64-v3 build (AVX2 with FMA, picked at run time where the CPU has it) rounds each fused
 * multiply-add once, so its bits differ from theirs, but one machine always runs the same build.
 * Per-task partial sums are added in task order, so the result does not depend on thread timing.
 *
 * Oracle (vw_ssim_reference): the direct 2D window in double precision, for the tests.
 *
 * Images are float RGB [height][width][3]; x is the render, y the photo.
 */
#ifndef VW_LOSS_H
#define VW_LOSS_H

#include <stddef.h>

#include "core/pool.h"
#include "core/status.h"

#define VW_SSIM_WINDOW 11          /* 3DGS / splatfacto: 11x11 window */
#define VW_SSIM_SIGMA 1.5f         /* 3DGS / splatfacto: Gaussian window sigma */
#define VW_SSIM_C1 (0.01f * 0.01f) /* Wang et al. 2004: (K1 L)^2, K1 = 0.01, L = 1 */
#define VW_SSIM_C2 (0.03f * 0.03f) /* Wang et al. 2004: (K2 L)^2, K2 = 0.03, L = 1 */
#define VW_LOSS_SSIM_LAMBDA 0.2f   /* 3DGS / splatfacto: weight of (1 - SSIM) */

typedef struct vw_loss_value {
    float loss; /* (1 - lambda) * l1 + lambda * (1 - ssim) */
    float l1;   /* mean |x - y| */
    float ssim; /* mean SSIM */
    float mse;  /* mean (x - y)^2, for PSNR */
} vw_loss_value;

/* Work buffers and what the backward reads; grown as needed, reused across calls. */
typedef struct vw_loss_tape {
    int width, height;
    float lambda;
    const float *x, *y; /* the inputs of the last forward (not owned) */
    float *stats;       /* [12][h][w] horizontal pass of x, y, x^2 + y^2, xy, plane ch * 4 + q */
    float *dmap_h;      /* [9][h][w] horizontal pass of dS/dmu_x, dS/dE[x^2], dS/dE[xy] (/ N), plane ch * 3 + q */
    float *scratch;     /* per task: 12 zero-padded rows and 12 row accumulators */
    double *partial;    /* [n_tasks][4] per-task sums of ssim, l1, squared error */
    size_t capacity_px, capacity_scratch;
    int capacity_tasks;
} vw_loss_tape;

void vw_loss_tape_init(vw_loss_tape *tape);
void vw_loss_tape_free(vw_loss_tape *tape);

/* Computes the loss of render x against photo y and fills the tape for vw_loss_backward.
 * x, y: [height][width][3]; they must stay unchanged until the backward. lambda in [0, 1].
 * Fails only when the work buffers cannot be allocated. */
vw_status vw_loss_forward(vw_loss_value *out, vw_loss_tape *tape, const float *x, const float *y, int width, int height,
                          float lambda, vw_pool *pool, vw_error *err);

/* Writes (does not accumulate) d_x [height][width][3] = dL/dx of the last forward. */
void vw_loss_backward(float *d_x, const vw_loss_tape *tape, vw_pool *pool);

/* The normalised 1D window (VW_SSIM_WINDOW taps). */
void vw_ssim_window(float w[VW_SSIM_WINDOW]);

/* Mean SSIM by the direct 2D window in double precision (the oracle). */
double vw_ssim_reference(const float *x, const float *y, int width, int height);

/* PSNR in dB of a mean squared error (images in [0, 1]); 99 for an exact match. */
float vw_psnr(float mse);

#endif
