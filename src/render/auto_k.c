/* auto_k.c: the hull scale k whose Veggie World best matches the splat's alpha, or the photos, on
 * the dataset's views (auto_k.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/auto_k.h"
#include "render/color_fit.h"
#include "render/composite.h"
#include "render/render.h"
#include "splat/raster.h"
#include "train/loss.h"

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
static vw_status mismatch(double *out, void *ctx, float k, vw_error *err) {
    auto_ctx *x = ctx;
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

/* How many times a view is downscaled for its long side to be at most max_px. */
static int view_factor(const vw_camera *c, int max_px) {
    int f = 1;
    while ((c->width > c->height ? c->width : c->height) / f > max_px)
        f++;
    return f;
}

/* alpha gets the splat's alpha from src's kept Gaussians in each of views [nv], back to back. */
static vw_status splat_alpha(float *alpha, const vw_world_source *src, const vw_camera *views, int nv, vw_pool *pool,
                             vw_error *err) {
    const vw_gaussians *g = src->g;
    vw_gaussians sub;
    memset(&sub, 0, sizeof sub);
    vw_status s = vw_gaussians_init(&sub, g->n, g->n > 0 ? g->n : 1, err);
    if (s == VW_OK) s = vw_gaussians_copy(&sub, g, err);
    if (s == VW_OK && src->keep) s = vw_gaussians_remap(&sub, src->keep, src->n_keep, err);
    vw_raster *raster = NULL;
    vw_raster_desc rd = vw_raster_desc_defaults();
    rd.pool = pool;
    if (s == VW_OK) s = vw_raster_new(&raster, &rd, err);
    vw_raster_tape *tape = raster ? vw_raster_tape_new(raster) : NULL;
    if (s == VW_OK && !tape) s = vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for the splat's alpha");
    size_t off = 0;
    for (int v = 0; v < nv && s == VW_OK; v++) {
        vw_raster_out ro;
        vw_raster_settings rs = {.sh_degree = 0, .background = {0, 0, 0}, .no_backward = 1};
        s = vw_raster_forward(raster, &ro, tape, &sub, &views[v], &rs, err);
        if (s == VW_OK) memcpy(alpha + off, ro.alpha, (size_t)views[v].width * views[v].height * sizeof(float));
        off += (size_t)views[v].width * views[v].height;
    }
    vw_raster_tape_free(tape);
    vw_raster_free(raster);
    vw_gaussians_free(&sub);
    return s;
}

typedef vw_status (*objective_fn)(double *out, void *ctx, float k, vw_error *err);

/* Golden-section search for the k in [lo, hi] that minimises f (one valley). */
static vw_status golden(float *k_best, double *f_best, double lo, double hi, int steps, objective_fn f, void *ctx,
                        vw_error *err) {
    const double phi = 0.6180339887498949;
    double a = lo, b = hi, c1 = b - phi * (b - a), c2 = a + phi * (b - a), f1 = 0, f2 = 0;
    vw_status s = f(&f1, ctx, (float)c1, err);
    if (s == VW_OK) s = f(&f2, ctx, (float)c2, err);
    for (int it = 0; it < steps && s == VW_OK; it++) {
        if (f1 <= f2) {
            b = c2, c2 = c1, f2 = f1, c1 = b - phi * (b - a);
            s = f(&f1, ctx, (float)c1, err);
        } else {
            a = c1, c1 = c2, f1 = f2, c2 = a + phi * (b - a);
            s = f(&f2, ctx, (float)c2, err);
        }
    }
    if (s == VW_OK) {
        *k_best = (float)(f1 <= f2 ? c1 : c2);
        if (f_best) *f_best = f1 <= f2 ? f1 : f2;
    }
    return s;
}

vw_status vw_auto_k(float *k_best, double *mismatch_best, const vw_world_source *src, const vw_camera *cams, int n_cams,
                    const vw_auto_k_options *o, vw_pool *pool, vw_error *err) {
    int max_px = o->max_px > 0 ? o->max_px : VW_AUTO_K_MAX_PX;
    if (n_cams <= 0) return vw_error_set(err, VW_ERR_ARG, NULL, "automatic k needs cameras (a dataset)");
    if (!(o->k_lo > 0 && o->k_hi > o->k_lo))
        return vw_error_set(err, VW_ERR_ARG, NULL, "automatic k: bad range [%g, %g]", o->k_lo, o->k_hi);
    int nv = n_cams < AUTO_K_VIEWS ? n_cams : AUTO_K_VIEWS;
    vw_camera views[AUTO_K_VIEWS];
    size_t total = 0, most = 0;
    for (int v = 0; v < nv; v++) {
        views[v] = cams[(size_t)v * n_cams / nv];
        views[v].dist.active = 0;
        vw_camera_downscale(&views[v], view_factor(&views[v], max_px));
        size_t px = (size_t)views[v].width * views[v].height;
        total += px;
        most = px > most ? px : most;
    }
    auto_ctx x = {
        src, o->mode, views, nv, malloc(total * sizeof(float)), malloc(most * sizeof(float)), malloc(most * 3), pool};
    vw_status s = x.alpha && x.coverage && x.rgb ? splat_alpha(x.alpha, src, views, nv, pool, err)
                                                 : vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for automatic k");
    /* coverage grows with k, so the mismatch has one valley */
    if (s == VW_OK) s = golden(k_best, mismatch_best, o->k_lo, o->k_hi, AUTO_K_STEPS, mismatch, &x, err);
    free(x.alpha), free(x.coverage), free(x.rgb);
    return s;
}

/* The likeness search's views: the fit views' cameras and photos, then the judge views', each
 * downscaled; the judge views' subject masks. */
typedef struct likeness_ctx {
    const vw_world_source *src;
    const vw_likeness_input *in;
    vw_scale_mode mode;
    vw_camera *cams; /* [n_fit + n_judge] */
    vw_image *photos;
    int n_fit, n_judge;
    uint8_t *mask; /* the judge views' subject masks, back to back */
    uint8_t *rgb;
    float *coverage, *over;
    vw_pool *pool;
} likeness_ctx;

/* The world at hull scale k in the colours it would get: tint from the Gaussians, then fitted on
 * the fit views when in->fit. *r its renderer. */
static vw_status coloured_world(vw_world *w, vw_renderer **r, likeness_ctx *x, float k, vw_error *err) {
    vw_build_options bo = {k, x->mode};
    vw_status s = vw_world_build(w, NULL, x->src, &bo, err);
    if (s != VW_OK) return s;
    w->light = x->in->light;
    *r = NULL;
    if ((s = vw_world_tint(w, x->in->pattern_k, x->in->color, err)) == VW_OK) s = vw_renderer_new(r, w, err);
    vw_render_options ro = {.up = {x->in->up[0], x->in->up[1], x->in->up[2]}};
    if (s == VW_OK && x->in->fit) s = vw_color_fit(w, *r, x->cams, x->photos, x->n_fit, &ro, x->pool, NULL, NULL, err);
    return s;
}

/* *out: the mean squared error (sRGB) over the judge views' subject masks of the world at k. */
static vw_status likeness(double *out, void *ctx, float k, vw_error *err) {
    likeness_ctx *x = ctx;
    vw_world w;
    memset(&w, 0, sizeof w);
    vw_renderer *r = NULL;
    vw_status s = coloured_world(&w, &r, x, k, err);
    vw_render_options ro = {.spp = AUTO_K_SPP, .adaptive = -1, .transparent = 1};
    memcpy(ro.up, x->in->up, sizeof ro.up);
    double se = 0;
    long n = 0;
    size_t off = 0;
    for (int v = 0; v < x->n_judge && s == VW_OK; v++) {
        const vw_camera *cam = &x->cams[x->n_fit + v];
        const float *photo = x->photos[x->n_fit + v].rgb;
        int px = cam->width * cam->height;
        if ((s = vw_render_view(x->rgb, x->coverage, NULL, r, cam, &ro, x->pool, NULL, err)) != VW_OK) break;
        vw_render_over(x->over, x->rgb, x->coverage, px, x->in->background);
        for (int p = 0; p < px; p++, off++) {
            if (!x->mask[off]) continue;
            for (int c = 0; c < 3; c++)
                se += (x->over[3 * p + c] - photo[3 * p + c]) * (x->over[3 * p + c] - photo[3 * p + c]);
            n++;
        }
    }
    vw_renderer_free(r);
    vw_world_free(&w);
    *out = n > 0 ? se / (3.0 * (double)n) : 1.0;
    return s;
}

/* Picks up to VW_LIKENESS_VIEWS of the views spread over them, alternately fit and judge views,
 * downscaled with their photos. */
static vw_status likeness_views(likeness_ctx *x, int max_px, vw_error *err) {
    const vw_likeness_input *in = x->in;
    int m = in->n < VW_LIKENESS_VIEWS ? in->n : VW_LIKENESS_VIEWS;
    x->n_judge = m / 2, x->n_fit = m - x->n_judge;
    x->cams = calloc((size_t)m, sizeof *x->cams);
    x->photos = calloc((size_t)m, sizeof *x->photos);
    if (!x->cams || !x->photos) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d views", m);
    int fit = 0, judge = x->n_fit;
    vw_status s = VW_OK;
    for (int j = 0; j < m && s == VW_OK; j++) {
        int i = (int)((size_t)j * in->n / m), to = j % 2 == 0 ? fit++ : judge++;
        vw_camera c = in->cams[i];
        c.dist.active = 0; /* the photos are the pinhole's (a dataset's cameras are undistorted) */
        int f = view_factor(&c, max_px);
        vw_camera_downscale(&c, f);
        x->cams[to] = c;
        s = vw_image_downscale(&x->photos[to], &in->photos[i], f, err);
        if (s == VW_OK && (x->photos[to].width != c.width || x->photos[to].height != c.height))
            s = vw_error_set(err, VW_ERR_VALUE, NULL, "photo %d is %dx%d, its camera %dx%d", i, in->photos[i].width,
                             in->photos[i].height, in->cams[i].width, in->cams[i].height);
    }
    return s;
}

/* The judge views' subject masks (the splat's alpha > VW_SILHOUETTE_ALPHA; *n_masked their pixels)
 * and the render buffers. */
static vw_status likeness_masks(likeness_ctx *x, long *n_masked, vw_error *err) {
    size_t total = 0, most = 0;
    for (int v = 0; v < x->n_judge; v++) {
        size_t px = (size_t)x->cams[x->n_fit + v].width * x->cams[x->n_fit + v].height;
        total += px, most = px > most ? px : most;
    }
    float *alpha = malloc((total ? total : 1) * sizeof *alpha);
    x->mask = malloc(total ? total : 1);
    x->rgb = malloc(3 * (most ? most : 1));
    x->coverage = malloc((most ? most : 1) * sizeof *x->coverage);
    x->over = malloc(3 * (most ? most : 1) * sizeof *x->over);
    vw_status s = alpha && x->mask && x->rgb && x->coverage && x->over
                      ? splat_alpha(alpha, x->src, x->cams + x->n_fit, x->n_judge, x->pool, err)
                      : vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for automatic k");
    *n_masked = 0;
    for (size_t p = 0; s == VW_OK && p < total; p++)
        *n_masked += x->mask[p] = alpha[p] > VW_SILHOUETTE_ALPHA;
    free(alpha);
    return s;
}

static void likeness_free(likeness_ctx *x) {
    for (int v = 0; x->photos && v < x->n_fit + x->n_judge; v++)
        vw_image_free(&x->photos[v]);
    free(x->cams), free(x->photos), free(x->mask), free(x->rgb), free(x->coverage), free(x->over);
}

vw_status vw_auto_k_likeness(float *k_best, double *psnr_best, const vw_world_source *src, const vw_likeness_input *in,
                             const vw_auto_k_options *o, vw_pool *pool, vw_error *err) {
    if (in->n < 2)
        return vw_error_set(err, VW_ERR_ARG, NULL, "automatic k by likeness needs two training views, not %d", in->n);
    if (!(o->k_lo > 0 && o->k_hi > o->k_lo))
        return vw_error_set(err, VW_ERR_ARG, NULL, "automatic k: bad range [%g, %g]", o->k_lo, o->k_hi);
    likeness_ctx x = {.src = src, .in = in, .mode = o->mode, .pool = pool};
    vw_status s = likeness_views(&x, o->max_px > 0 ? o->max_px : VW_LIKENESS_MAX_PX, err);
    long n_masked = 0;
    if (s == VW_OK) s = likeness_masks(&x, &n_masked, err);
    double mse = 1;
    *k_best = 0;
    if (s == VW_OK && n_masked > 0) s = golden(k_best, &mse, o->k_lo, o->k_hi, VW_LIKENESS_STEPS, likeness, &x, err);
    if (s == VW_OK && psnr_best) *psnr_best = n_masked == 0 ? 0 : vw_psnr((float)mse);
    likeness_free(&x);
    return s;
}
