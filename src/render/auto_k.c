/* auto_k.c: the hull scale k whose Veggie World silhouette best matches the splat's alpha on the
 * dataset's views (auto_k.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/auto_k.h"
#include "render/render.h"
#include "splat/raster.h"

#define AUTO_K_VIEWS 4  /* views compared, spread over the dataset */
#define AUTO_K_STEPS 10 /* golden-section steps: the bracket shrinks to 0.618^10 = 0.8% */
#define AUTO_K_SPP 4

typedef struct auto_ctx {
    const vw_world_source *src;
    vw_scale_mode mode;
    const vw_camera *cams;
    int n_cams;
    float *alpha;    /* the splat's alpha, views back to back */
    float *coverage; /* one view */
    uint8_t *rgb;
    vw_pool *pool;
} auto_ctx;

/* *out: the mean |coverage - alpha| over the views at hull scale k. */
static vw_status mismatch(double *out, auto_ctx *x, float k, vw_error *err) {
    vw_world w;
    vw_build_options bo = {k, x->mode};
    vw_status s = vw_world_build(&w, NULL, x->src, &bo, err);
    if (s != VW_OK) return s;
    vw_renderer *r;
    if ((s = vw_renderer_new(&r, &w, err)) != VW_OK) {
        vw_world_free(&w);
        return s;
    }
    vw_render_options ro = {.spp = AUTO_K_SPP, .adaptive = -1, .ao_samples = -1, .no_shadows = 1, .transparent = 1};
    double sum = 0;
    long n = 0;
    size_t off = 0;
    for (int v = 0; v < x->n_cams; v++) {
        const vw_camera *cam = &x->cams[v];
        if ((s = vw_render_view(x->rgb, x->coverage, NULL, r, cam, &ro, x->pool, NULL, err)) != VW_OK) break;
        size_t px = (size_t)cam->width * cam->height;
        for (size_t i = 0; i < px; i++)
            sum += fabs(x->coverage[i] - x->alpha[off + i]);
        off += px, n += (long)px;
    }
    vw_renderer_free(r);
    vw_world_free(&w);
    *out = sum / (n > 0 ? n : 1);
    return s;
}

void vw_auto_k_defaults(vw_auto_k_options *o) {
    o->mode = VW_SCALE_UNIFORM;
    o->max_px = VW_AUTO_K_MAX_PX;
    o->k_lo = VW_AUTO_K_LO;
    o->k_hi = VW_AUTO_K_HI;
}

vw_status vw_auto_k(float *k_best, double *mismatch_best, const vw_world_source *src, const vw_camera *cams, int n_cams,
                    const vw_auto_k_options *o, vw_pool *pool, vw_error *err) {
    const vw_gaussians *g = src->g;
    const int *keep = src->keep;
    int n_keep = src->n_keep, max_px = o->max_px;
    float k_lo = o->k_lo, k_hi = o->k_hi;
    if (n_cams <= 0) return vw_error_set(err, VW_ERR_ARG, NULL, "automatic k needs cameras (a dataset)");
    if (!(k_lo > 0 && k_hi > k_lo))
        return vw_error_set(err, VW_ERR_ARG, NULL, "automatic k: bad range [%g, %g]", k_lo, k_hi);
    int nv = n_cams < AUTO_K_VIEWS ? n_cams : AUTO_K_VIEWS;
    vw_camera views[AUTO_K_VIEWS];
    size_t total = 0, most = 0;
    for (int v = 0; v < nv; v++) {
        views[v] = cams[(size_t)v * n_cams / nv];
        views[v].dist.active = 0;
        int f = 1;
        while ((views[v].width > views[v].height ? views[v].width : views[v].height) / f >
               (max_px > 0 ? max_px : VW_AUTO_K_MAX_PX))
            f++;
        if (f > 1) vw_camera_downscale(&views[v], f);
        size_t px = (size_t)views[v].width * views[v].height;
        total += px;
        most = px > most ? px : most;
    }
    /* The splat's alpha from the Gaussians that are kept. */
    vw_gaussians sub;
    memset(&sub, 0, sizeof sub);
    vw_status s = vw_gaussians_init(&sub, g->n, g->n > 0 ? g->n : 1, err);
    if (s == VW_OK) s = vw_gaussians_copy(&sub, g, err);
    if (s == VW_OK && keep) s = vw_gaussians_remap(&sub, keep, n_keep, err);
    auto_ctx x = {
        src, o->mode, views, nv, malloc(total * sizeof(float)), malloc(most * sizeof(float)), malloc(most * 3), pool};
    vw_raster *raster = NULL;
    vw_raster_desc rd = vw_raster_desc_defaults();
    rd.pool = pool;
    if (s == VW_OK) s = vw_raster_new(&raster, &rd, err);
    vw_raster_tape *tape = raster ? vw_raster_tape_new(raster) : NULL;
    if (s == VW_OK && (!x.alpha || !x.coverage || !x.rgb || !tape))
        s = vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for automatic k");
    size_t off = 0;
    for (int v = 0; v < nv && s == VW_OK; v++) {
        vw_raster_out ro;
        vw_raster_settings rs = {.sh_degree = 0, .background = {0, 0, 0}, .no_backward = 1};
        s = vw_raster_forward(raster, &ro, tape, &sub, &views[v], &rs, err);
        if (s == VW_OK) memcpy(x.alpha + off, ro.alpha, (size_t)views[v].width * views[v].height * sizeof(float));
        off += (size_t)views[v].width * views[v].height;
    }
    /* Golden-section search: coverage grows with k, so the mismatch has one valley. */
    const double phi = 0.6180339887498949;
    double a = k_lo, b = k_hi, c1 = b - phi * (b - a), c2 = a + phi * (b - a), f1 = 0, f2 = 0;
    if (s == VW_OK) s = mismatch(&f1, &x, (float)c1, err);
    if (s == VW_OK) s = mismatch(&f2, &x, (float)c2, err);
    for (int it = 0; it < AUTO_K_STEPS && s == VW_OK; it++) {
        if (f1 <= f2) {
            b = c2, c2 = c1, f2 = f1, c1 = b - phi * (b - a);
            s = mismatch(&f1, &x, (float)c1, err);
        } else {
            a = c1, c1 = c2, f1 = f2, c2 = a + phi * (b - a);
            s = mismatch(&f2, &x, (float)c2, err);
        }
    }
    if (s == VW_OK) {
        *k_best = (float)(f1 <= f2 ? c1 : c2);
        if (mismatch_best) *mismatch_best = f1 <= f2 ? f1 : f2;
    }
    vw_raster_tape_free(tape);
    vw_raster_free(raster);
    free(x.alpha), free(x.coverage), free(x.rgb);
    vw_gaussians_free(&sub);
    return s;
}
