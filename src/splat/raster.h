/* raster.h: the differentiable tile rasterizer of 3D Gaussian splatting, forward and backward,
 * behind a handle (vw_raster_new) whose backend is the CPU kernels or the double reference.
 *
 * Forward (raster_forward.c, the CPU backend): project each Gaussian (EWA Jacobian, +0.3 px low-pass on the 2D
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
 * Reference (raster_reference.c, the VW_RASTER_REFERENCE backend): every pixel against every
 * Gaussian in double precision, no tiles, no culling shortcuts beyond the same rules; the oracle of
 * the tests, forward only.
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
#define VW_SILHOUETTE_ALPHA 0.5f     /* a pixel is in a silhouette (a subject mask) when its alpha is above 1/2 */
#define VW_NEAR_PLANE 0.01f          /* Gaussians closer than this (camera z) are culled */

typedef struct vw_raster_settings {
    int sh_degree;       /* active SH degree, 0..3 */
    float background[3]; /* composited behind the splat */
    int no_backward;     /* 1: render only; the forward skips sizing the backward's work buffer */
    int max_weight;      /* 1: also out.max_weight, each Gaussian's largest blend weight (CPU backend) */
} vw_raster_settings;

/* ---- the handle ----
 * A rasterizer is a handle made from a descriptor, like a ggml backend: the descriptor names the
 * backend and the threads, the handle's forward and backward go through that backend's table of
 * functions (raster_backend.h). Two backends:
 *   VW_RASTER_CPU        the tiled float kernels (raster_forward.c, raster_backward.c): what
 *                        training, evaluation and rendering run;
 *   VW_RASTER_REFERENCE  the double-precision oracle (raster_reference.c), forward only: every
 *                        pixel against every Gaussian, slow and obvious on purpose.
 * A handle is used by one thread at a time (its pool is not reentrant). */
typedef enum vw_raster_backend { VW_RASTER_CPU = 0, VW_RASTER_REFERENCE, VW_RASTER_BACKEND_COUNT } vw_raster_backend;

typedef struct vw_raster_desc {
    vw_raster_backend backend;
    vw_pool *pool; /* borrowed, outlives the handle; NULL: the handle's own pool of `threads` */
    int threads;   /* only when pool is NULL: 0 or 1 run on the caller's thread, n > 1 starts n - 1 workers */
} vw_raster_desc;

typedef struct vw_raster vw_raster;

/* The descriptor of the CPU backend on the caller's thread (zero is that too). */
vw_raster_desc vw_raster_desc_defaults(void);

/* Makes *out from desc.
 * out:  set to the new handle on VW_OK, to NULL otherwise.
 * desc: backend one of vw_raster_backend (VW_ERR_ARG otherwise); threads >= 0 (VW_ERR_ARG).
 * Fails with VW_ERR_NOMEM when the handle or its threads cannot be made. */
vw_status vw_raster_new(vw_raster **out, const vw_raster_desc *desc, vw_error *err);

/* Frees the handle and its own pool (a borrowed pool is left alone). NULL is allowed. Tapes made
 * by the handle are freed separately, before or after. */
void vw_raster_free(vw_raster *r);

/* The backend's name ("cpu", "reference"), for messages and benchmarks. */
const char *vw_raster_name(const vw_raster *r);

/* 1 when the backend has a backward (the reference has none). */
int vw_raster_has_backward(const vw_raster *r);

/* ---- the tape ----
 * What the forward produces and what the backward reads: the outputs, per-Gaussian projections,
 * tile lists and per-pixel final transmittance (raster_tape.h). The forward fills it, the backward
 * reads it through a const pointer and nothing else; buffers grow when a forward needs more and are
 * kept between calls. Valid until the next forward into the same tape. */
typedef struct vw_raster_tape vw_raster_tape;

/* A tape for r's forwards (only r's, or handles of the same backend).
 * Returns NULL when out of memory. */
vw_raster_tape *vw_raster_tape_new(const vw_raster *r);

/* NULL is allowed. */
void vw_raster_tape_free(vw_raster_tape *tape);

typedef struct vw_raster_out {
    int width, height;
    const float *rgb;        /* [height][width][3] */
    const float *alpha;      /* [height][width] */
    const float *depth;      /* [height][width] */
    const int *radii;        /* [n] screen radius in pixels of each Gaussian; 0 when culled */
    int n_visible;           /* Gaussians with radius > 0 */
    const float *max_weight; /* [n] settings.max_weight: the largest T_i alpha_i Gaussian i has in any pixel (its
                                share of that pixel's colour), 0 where it never counts; else NULL */
} vw_raster_out;

/* ---- forward and backward ---- */

/* Renders g through cam into tape; out points into the tape (valid until its next forward).
 * r:    any backend.
 * out:  written on VW_OK.
 * tape: from vw_raster_tape_new of a handle of r's backend.
 * g:    n >= 0 Gaussians in the layout of core/gaussians.h, SH coefficients up to s->sh_degree read.
 * cam:  1..65536 pixels each way, fx, fy > 0, cx, cy finite (VW_ERR_VALUE otherwise).
 * s:    sh_degree 0..VW_SH_MAX_DEGREE (VW_ERR_ARG otherwise); no_backward 1 when no backward follows.
 * Fails with VW_ERR_NOMEM when the tape cannot grow; the tape is then unusable until a forward
 * succeeds. */
vw_status vw_raster_forward(vw_raster *r, vw_raster_out *out, vw_raster_tape *tape, const vw_gaussians *g,
                            const vw_camera *cam, const vw_raster_settings *s, vw_error *err);

/* Accumulates into d_g the gradient of the loss, given dL/dcolour and dL/dalpha of the tape's forward.
 * r:        a backend with a backward (VW_ERR_UNSUPPORTED otherwise); the CPU's cannot fail.
 * d_g:      same n as g, zeroed by the caller before the first accumulation.
 * d_mean2d: [n][2] accumulates dL/d(pixel position of the mean), for densification; may be NULL.
 * d_rgb:    [h][w][3], the forward's image size.
 * d_alpha:  [h][w] or NULL (no loss on alpha).
 * tape:     filled by the last forward of g through a handle of r's backend, with no_backward 0.
 * g:        what that forward rendered, unchanged since.
 * The result is the same bits for any pool or thread count. */
vw_status vw_raster_backward(vw_raster *r, vw_gaussians *d_g, float *d_mean2d, const float *d_rgb, const float *d_alpha,
                             const vw_raster_tape *tape, const vw_gaussians *g, vw_error *err);

#endif
