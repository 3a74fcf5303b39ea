/* raster.c: the vw_raster handle (raster.h): made from a descriptor, its forward and backward
 * dispatched through the backend's table (raster_backend.h) after the checks every backend shares. */
#include "splat/raster.h"

#include <math.h>
#include <stdlib.h>

#include "splat/raster_backend.h"
#include "splat/raster_tape.h"

static const vw_raster_backend_i cpu = {"cpu", vw__raster_cpu_forward, vw__raster_cpu_backward, NULL};
static const vw_raster_backend_i reference = {"reference", vw__raster_reference_forward, NULL, NULL};

static const vw_raster_backend_i *const backends[VW_RASTER_BACKEND_COUNT] = {
    [VW_RASTER_CPU] = &cpu,
    [VW_RASTER_REFERENCE] = &reference,
};

vw_raster_desc vw_raster_desc_defaults(void) {
    return (vw_raster_desc){.backend = VW_RASTER_CPU, .pool = NULL, .threads = 0};
}

vw_status vw_raster_new(vw_raster **out, const vw_raster_desc *desc, vw_error *err) {
    *out = NULL;
    if ((unsigned)desc->backend >= VW_RASTER_BACKEND_COUNT)
        return vw_error_set(err, VW_ERR_ARG, NULL, "rasterizer: unknown backend %d", (int)desc->backend);
    if (desc->threads < 0)
        return vw_error_set(err, VW_ERR_ARG, NULL, "rasterizer: negative thread count %d", desc->threads);
    vw_raster *r = calloc(1, sizeof *r);
    if (!r) return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot allocate the handle");
    r->iface = backends[desc->backend];
    r->backend = desc->backend;
    r->pool = desc->pool;
    if (!desc->pool && desc->threads > 1) {
        r->pool = r->own_pool = vw_pool_new(desc->threads);
        if (!r->own_pool) {
            free(r);
            return vw_error_set(err, VW_ERR_NOMEM, NULL, "rasterizer: cannot start %d threads", desc->threads);
        }
    }
    *out = r;
    return VW_OK;
}

void vw_raster_free(vw_raster *r) {
    if (!r) return;
    if (r->iface->free) r->iface->free(r);
    vw_pool_free(r->own_pool);
    free(r);
}

const char *vw_raster_name(const vw_raster *r) {
    return r->iface->name;
}

int vw_raster_has_backward(const vw_raster *r) {
    return r->iface->backward != NULL;
}

vw_raster_tape *vw_raster_tape_new(const vw_raster *r) {
    vw_raster_tape *t = calloc(1, sizeof *t);
    if (!t) return NULL;
    t->backend = r->backend;
    t->work = calloc(1, sizeof *t->work);
    if (!t->work) {
        free(t);
        return NULL;
    }
    return t;
}

void vw_raster_tape_free(vw_raster_tape *t) {
    if (!t) return;
    free(t->splat), free(t->clamped), free(t->radii), free(t->rect), free(t->isect_start);
    free(t->order), free(t->order_tmp), free(t->keys), free(t->keys_tmp);
    free(t->tile_start), free(t->tile_last), free(t->slot_start), free(t->chunk_count), free(t->tile_ids),
        free(t->gauss_isect);
    free(t->entry_weight), free(t->max_weight);
    free(t->rgb), free(t->alpha), free(t->out_depth), free(t->final_T), free(t->n_contrib);
    if (t->work) free(t->work->partial);
    free(t->work);
    free(t);
}

static vw_status check_inputs(const vw_gaussians *g, const vw_camera *cam, const vw_raster_settings *s, vw_error *err) {
    if (s->sh_degree < 0 || s->sh_degree > VW_SH_MAX_DEGREE)
        return vw_error_set(err, VW_ERR_ARG, NULL, "rasterizer: SH degree %d is outside 0..%d", s->sh_degree,
                            VW_SH_MAX_DEGREE);
    if (cam->width <= 0 || cam->height <= 0 || cam->width > 65536 || cam->height > 65536)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "rasterizer: image size %dx%d is out of range", cam->width,
                            cam->height);
    if (!(cam->fx > 0 && cam->fy > 0 && isfinite(cam->cx) && isfinite(cam->cy)))
        return vw_error_set(err, VW_ERR_VALUE, NULL, "rasterizer: bad intrinsics fx %g fy %g cx %g cy %g", cam->fx,
                            cam->fy, cam->cx, cam->cy);
    if (g->n < 0) return vw_error_set(err, VW_ERR_VALUE, NULL, "rasterizer: negative Gaussian count %d", g->n);
    return VW_OK;
}

vw_status vw_raster_forward(vw_raster *r, vw_raster_out *out, vw_raster_tape *tape, const vw_gaussians *g,
                            const vw_camera *cam, const vw_raster_settings *s, vw_error *err) {
    if (tape->backend != r->backend)
        return vw_error_set(err, VW_ERR_ARG, NULL, "rasterizer: a %s tape given to the %s backend",
                            backends[tape->backend]->name, r->iface->name);
    vw_status st = check_inputs(g, cam, s, err);
    if (st != VW_OK) return st;
    return r->iface->forward(r, out, tape, g, cam, s, err);
}

vw_status vw_raster_backward(vw_raster *r, vw_gaussians *d_g, float *d_mean2d, const float *d_rgb, const float *d_alpha,
                             const vw_raster_tape *tape, const vw_gaussians *g, vw_error *err) {
    if (!r->iface->backward)
        return vw_error_set(err, VW_ERR_UNSUPPORTED, NULL, "rasterizer: the %s backend has no backward",
                            r->iface->name);
    if (tape->backend != r->backend)
        return vw_error_set(err, VW_ERR_ARG, NULL, "rasterizer: a %s tape given to the %s backend",
                            backends[tape->backend]->name, r->iface->name);
    if (tape->settings.no_backward)
        return vw_error_set(err, VW_ERR_ARG, NULL, "rasterizer: the tape's forward ran with no_backward set");
    if (d_g->n != g->n || g->n != tape->n)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "rasterizer: %d gradients, %d Gaussians, %d in the tape", d_g->n,
                            g->n, tape->n);
    return r->iface->backward(r, d_g, d_mean2d, d_rgb, d_alpha, tape, g, err);
}
