/* raster.h: the differentiable tile rasterizer of 3D Gaussian splatting, forward and backward.
 *
 * Forward (raster_forward.c): project each Gaussian (EWA Jacobian, +0.3 px low-pass on the 2D
 * covariance), cull outside the frustum and before the near plane, evaluate SH colour (degree
 * 0..sh_degree) from the camera centre, bin into 16x16 tiles, sort each tile's list by depth, and
 * composite front to back: alpha_i = min(0.99, opacity * exp(power)) with power =
 * -0.5 (a dx^2 + c dy^2) - b dx dy <= 0, skipped when < 1/255, stop before T would fall under
 * 1e-4 (that Gaussian is left out, as in 3DGS), then C = sum T_i alpha_i c_i + T_final * background.
 * Outputs colour, alpha (1 - T_final) and depth (sum T_i alpha_i z_i, z the camera depth of the mean).
 * Pixel (px, py) is sampled at (px + 0.5, py + 0.5) in the coordinates of cx, cy; a mean projects to
 * (fx x/z + cx, fy y/z + cy) (gsplat's convention). Details: raster_internal.h.
 *
 * Backward (raster_backward.c): from dL/dcolour (and optionally dL/dalpha) back through the
 * compositing, the 2D conic, the projection to means, log-scales, quaternions, opacity logits and
 * SH coefficients. It reads only the const tape the forward filled. Per-task partial gradients are
 * reduced in a fixed order, so one input gives one result whatever the thread timing.
 *
 * Reference (raster_reference.c): every pixel against every Gaussian in double precision, no
 * tiles, no culling shortcuts beyond the same rules; the oracle of the tests.
 */
#ifndef VW_RASTER_H
#define VW_RASTER_H

#include "core/gaussians.h"
#include "core/pool.h"
#include "core/status.h"
#include "data/scene.h"

#define VW_TILE_SIZE 16
#define VW_ALPHA_MAX 0.99f           /* 3DGS: keeps T from reaching 0 in one step */
#define VW_ALPHA_MIN (1.0f / 255.0f) /* 3DGS: contributions below one 8-bit level are skipped */
#define VW_T_MIN 1e-4f               /* 3DGS: stop compositing once transmittance is this small */
#define VW_LOWPASS_PX 0.3f           /* 3DGS: added to the 2D covariance's diagonal (pixels^2) */
#define VW_NEAR_PLANE 0.01f          /* Gaussians closer than this (camera z) are culled */

typedef struct vw_raster_settings {
    int sh_degree;       /* active SH degree, 0..3 */
    float background[3]; /* composited behind the splat */
    int no_backward;     /* 1: render only; the forward skips sizing the backward's work buffer */
} vw_raster_settings;

/* What the forward produces and what the backward reads: the outputs, per-Gaussian projections,
 * tile lists and per-pixel final transmittance. Owned by the tape; valid until the next forward. */
typedef struct vw_raster_tape vw_raster_tape;

vw_raster_tape *vw_raster_tape_new(void);
void vw_raster_tape_free(vw_raster_tape *tape);

typedef struct vw_raster_out {
    int width, height;
    const float *rgb;   /* [height][width][3] */
    const float *alpha; /* [height][width] */
    const float *depth; /* [height][width] */
    const int *radii;   /* [n] screen radius in pixels of each Gaussian; 0 when culled */
    int n_visible;      /* Gaussians with radius > 0 */
} vw_raster_out;

/* Renders g through cam. out points into the tape. */
vw_status vw_raster_forward(vw_raster_out *out, vw_raster_tape *tape, const vw_gaussians *g, const vw_camera *cam,
                            const vw_raster_settings *s, vw_pool *pool, vw_error *err);

/* Accumulates into d_g (same n as g, zeroed by the caller before the first accumulation) the
 * gradient of the loss given d_rgb [h][w][3] and d_alpha [h][w] (may be NULL).
 * d_mean2d: [n][2] accumulates dL/d(pixel position of the mean), for densification; may be NULL. */
void vw_raster_backward(vw_gaussians *d_g, float *d_mean2d, const float *d_rgb, const float *d_alpha,
                        const vw_raster_tape *tape, const vw_gaussians *g, vw_pool *pool);

/* The naive oracle: rgb [h][w][3], alpha [h][w], depth [h][w] allocated by the caller. */
void vw_raster_reference(float *rgb, float *alpha, float *depth, const vw_gaussians *g, const vw_camera *cam,
                         const vw_raster_settings *s);

#endif
