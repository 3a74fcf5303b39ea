/* raster_backend.h: the table of functions behind a vw_raster handle (ggml's ggml_backend_i).
 *
 * raster.c checks what every backend would check (the tape's backend, the inputs' ranges) and
 * dispatches; a backend implements only the work. A backend's forward fills the tape's outputs
 * (n, settings, width, height, radii, rgb, alpha, out_depth, n_visible) and whatever its backward
 * reads; its backward reads the tape through a const pointer. Not a public interface: raster.c
 * and the backends' files include it. */
#ifndef VW_RASTER_BACKEND_H
#define VW_RASTER_BACKEND_H

#include "splat/raster.h"

typedef struct vw_raster_backend_i {
    const char *name;
    /* Renders g through cam into tape (raster.h's vw_raster_forward, inputs already checked). */
    vw_status (*forward)(vw_raster *r, vw_raster_out *out, vw_raster_tape *tape, const vw_gaussians *g,
                         const vw_camera *cam, const vw_raster_settings *s, vw_error *err);
    /* Accumulates the gradients (raster.h's vw_raster_backward); NULL: the backend has none. */
    vw_status (*backward)(vw_raster *r, vw_gaussians *d_g, float *d_mean2d, const float *d_rgb, const float *d_alpha,
                          const vw_raster_tape *tape, const vw_gaussians *g, vw_error *err);
    /* Frees r->context; NULL: the backend keeps none. */
    void (*free)(vw_raster *r);
} vw_raster_backend_i;

struct vw_raster {
    const vw_raster_backend_i *iface;
    vw_raster_backend backend;
    vw_pool *pool;     /* what the kernels run on: borrowed, own_pool, or NULL (the caller's thread) */
    vw_pool *own_pool; /* made by vw_raster_new when the descriptor gave none */
    void *context;     /* the backend's own state */
};

/* The CPU backend's forward (raster_forward.c) and backward (raster_backward.c). */
vw_status vw__raster_cpu_forward(vw_raster *r, vw_raster_out *out, vw_raster_tape *tape, const vw_gaussians *g,
                                 const vw_camera *cam, const vw_raster_settings *s, vw_error *err);
vw_status vw__raster_cpu_backward(vw_raster *r, vw_gaussians *d_g, float *d_mean2d, const float *d_rgb,
                                  const float *d_alpha, const vw_raster_tape *tape, const vw_gaussians *g,
                                  vw_error *err);

/* The double-precision reference's forward (raster_reference.c); it has no backward. */
vw_status vw__raster_reference_forward(vw_raster *r, vw_raster_out *out, vw_raster_tape *tape, const vw_gaussians *g,
                                       const vw_camera *cam, const vw_raster_settings *s, vw_error *err);

#endif
