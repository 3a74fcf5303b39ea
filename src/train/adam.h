/* adam.h: Adam (Kingma and Ba 2015) over the Gaussian block, one learning rate per group.
 *
 * Parameters, gradients and both moments are vw_gaussians in the same layout, so densification
 * remaps all four with one index list (densify.c). The step count t is shared by all groups.
 * Update, as PyTorch's Adam (what 3DGS and splatfacto run):
 *   m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2
 *   p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
 * The means' rate decays exponentially over the run and is scaled by the scene extent
 * (vw_means_lr); the defaults are splatfacto's at the time of the paper (docs/method.md).
 */
#ifndef VW_ADAM_H
#define VW_ADAM_H

#include "core/gaussians.h"
#include "core/pool.h"
#include "core/status.h"

#define VW_ADAM_BETA1 0.9f
#define VW_ADAM_BETA2 0.999f
#define VW_ADAM_EPS 1e-15f /* 3DGS / splatfacto: eps=1e-15 */

#define VW_LR_MEANS_INIT 1.6e-4f  /* times the scene extent */
#define VW_LR_MEANS_FINAL 1.6e-6f /* times the scene extent, reached after VW_LR_MEANS_STEPS */
#define VW_LR_MEANS_STEPS 30000   /* 3DGS position_lr_max_steps: the decay's length, whatever the run's */
#define VW_LR_SH_DC 2.5e-3f
#define VW_LR_SH_REST (VW_LR_SH_DC / 20.0f) /* 1.25e-4 */
#define VW_LR_OPACITY 0.05f
#define VW_LR_LOG_SCALES 0.005f
#define VW_LR_QUATS 0.001f

typedef struct vw_adam {
    vw_gaussians m, v; /* first and second moments, same n as the parameters */
    long t;            /* steps taken */
    float beta1, beta2, eps;
    /* SH-rest coefficients (a prefix) whose moments may be non-zero: the most vw_adam_step has
     * updated; past it both moments are +0 in every row, so densification copies only the prefix
     * and the rest of the block is never written (pages that are never touched cost no memory). */
    int sh_rest_live;
} vw_adam;

/* Zero moments for n Gaussians (room for capacity). beta1 = beta2 = eps = 0 there means default. */
vw_status vw_adam_init(vw_adam *a, int n, int capacity, float beta1, float beta2, float eps, vw_error *err);
void vw_adam_free(vw_adam *a);

/* One step on every group: params -= update(grad). lr[k] is group k's rate (0 freezes it).
 * params, grad and a's moments must have the same n.
 * sh_rest_coeffs (0..VW_SH_REST_COEFFS): only the first sh_rest_coeffs SH-rest coefficients of each
 * Gaussian are updated; the others' gradients are not read. Where a coefficient's gradient and
 * both its moments are zero the update leaves all three as they are, bit for bit (m = b1 0 + (1 - b1) 0 = +0,
 * and x - 0 / (0 + eps) = x), so skipping the SH bands that are not active yet is exact as long as
 * their moments are still zero (vw_trainer tracks that). */
void vw_adam_step(vw_gaussians *params, vw_adam *a, const vw_gaussians *grad, const float lr[VW_G_COUNT],
                  int sh_rest_coeffs, vw_pool *pool);

/* vw_adam_step, and every gradient float it reads is set to +0 in the same pass (a frozen group,
 * lr 0, is zeroed too; the SH-rest coefficients past sh_rest_coeffs are neither read nor zeroed). The
 * trainer's backward accumulates into a zeroed block: consuming it here spares a separate pass
 * that zeroed 28k x 236 bytes every step. The parameters and moments get the same bits as from
 * vw_adam_step. */
void vw_adam_step_consume(vw_gaussians *params, vw_adam *a, vw_gaussians *grad, const float lr[VW_G_COUNT],
                          int sh_rest_coeffs, vw_pool *pool);

/* The means' rate at `step` of `max_steps`: extent * init * (final / init)^(step / max_steps),
 * clamped to final after the last step (log-linear interpolation, as splatfacto's scheduler). */
float vw_means_lr(float init, float final, float extent, long step, long max_steps);

#endif
