/* train.c: the training loop (see train.h). */
#include "train/train.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "core/simd.h" /* VW_SIMD_CLONES: the finite check's AVX2 clone */
#include "splat/visibility.h"

#define RNG_STREAM 0x76656767ULL /* "vegg": the trainer's PCG32 stream */

const char *const vw_train_phase_name[VW_PHASE_COUNT] = {"forward", "loss", "backward", "veggie", "adam", "densify"};

void vw_train_defaults(vw_train_options *o) {
    static const float lr_default[VW_G_COUNT] = {VW_LR_MEANS_INIT, VW_LR_LOG_SCALES, VW_LR_QUATS,
                                                 VW_LR_OPACITY,    VW_LR_SH_DC,      VW_LR_SH_REST};
    memset(o, 0, sizeof *o);
    o->iterations = VW_TRAIN_ITERATIONS;
    o->sh_degree = VW_TRAIN_SH_DEGREE;
    o->ssim_lambda = VW_LOSS_SSIM_LAMBDA;
    memcpy(o->lr, lr_default, sizeof o->lr);
    o->lr_means_final = VW_LR_MEANS_FINAL;
    vw_densify_defaults(&o->densify);
    o->densify.start_step = 0; /* from the run's length (vw_train_options_resolve) */
    o->densify.stop_step = 0;
    o->use_veggie = 1;
    vw_veggie_options_default(&o->veggie);
    o->veggie.color_weight = VW_VEGGIE_TRAIN_COLOR_WEIGHT;
    o->checkpoint_every = VW_TRAIN_CHECKPOINT_EVERY;
    o->metrics_every = VW_TRAIN_METRICS_EVERY;
}

/* A step count from the run's length: `share` of it, capped at `full` (3DGS's value for 30000
 * steps), and `full` when the share rounds to 0. */
static int from_length(int share, int full) {
    return share > 0 && share < full ? share : full;
}

void vw_train_options_resolve(vw_train_options *o) {
    if (o->sh_degree < 0) o->sh_degree = 0;
    if (o->sh_degree > VW_SH_MAX_DEGREE) o->sh_degree = VW_SH_MAX_DEGREE;
    /* the fox at 1000 steps, held-out: every 1000 steps (degree 0 throughout) 29.13 dB, every 500
     * 29.20, 250 30.11, 100 30.25, 34 (the proportion) 30.23 */
    if (o->sh_degree_every == 0) {
        int share = o->iterations / VW_TRAIN_SH_RUN_SHARE;
        o->sh_degree_every = share < 1 ? 1 : share < VW_TRAIN_SH_EVERY ? share : VW_TRAIN_SH_EVERY;
    }
    if (o->ssim_lambda < 0) o->ssim_lambda = 0;
    if (o->lr_means_steps <= 0)
        o->lr_means_steps = o->iterations > VW_LR_MEANS_STEPS ? o->iterations : VW_LR_MEANS_STEPS;
    /* 3DGS refines (and resets opacities) during the first half of its 30000 steps: a shorter run
     * keeps that proportion, or a reset on its last step would leave every opacity at the reset
     * value (a 3000-step demo lost 8 dB to that). */
    if (o->densify.stop_step == 0) o->densify.stop_step = from_length(o->iterations / 2, VW_DENSIFY_STOP);
    /* and starts after a fifth of a run shorter than 2500 steps (500 of 3DGS's 30000 would leave a
     * 1000-step run none: measured on the fox at 1000 steps, refining from 200 to 500 gives 27.8k
     * Gaussians and 29.1 dB held-out, none 27.3 dB) */
    if (o->densify.start_step == 0) o->densify.start_step = from_length(o->iterations / 5, VW_DENSIFY_START);
}

/* Options no run can use: one message naming the field (a struct not filled by vw_train_defaults
 * shows here as iterations 0). */
static vw_status check_options(const vw_train_options *o, vw_error *err) {
    const vw_densify_options *d = &o->densify;
    const char *bad = o->iterations < 1                                   ? "iterations must be at least 1"
                      : o->metrics_every < 1                              ? "metrics_every must be at least 1"
                      : d->refine_every < 1                               ? "densify.refine_every must be at least 1"
                      : d->n_split < 2                                    ? "densify.n_split must be at least 2"
                      : !(d->split_scale_div > 0)                         ? "densify.split_scale_div must be positive"
                      : !(d->reset_opacity > 0)                           ? "densify.reset_opacity must be positive"
                      : d->max_gaussians < 1                              ? "densify.max_gaussians must be at least 1"
                      : !(o->lr[VW_G_MEANS] > 0 && o->lr_means_final > 0) ? "the means' rates must be positive"
                      : o->use_veggie && !(o->veggie.rho > 0 && o->veggie.rho <= 1) ? "veggie.rho must be in (0, 1]"
                                                                                    : NULL;
    return bad ? vw_error_set(err, VW_ERR_ARG, NULL, "training options: %s (start from vw_train_defaults)", bad)
               : VW_OK;
}

int vw_trainer_sh_degree(const vw_trainer *t) {
    long d = t->step / t->opt.sh_degree_every;
    return d < t->opt.sh_degree ? (int)d : t->opt.sh_degree;
}

/* Work buffers for the current Gaussian count. */
static vw_status grow_work(vw_trainer *t, vw_error *err) {
    int n = t->params.n;
    if (n > t->work_capacity || n > t->grads.capacity) {
        int cap = n + n / 4 + 64;
        /* a fresh zeroed block, not a copy: the gradients are zeroed before each use anyway, and
         * the SH-rest part past sh_rest_live is then never written (nor resident) */
        vw_gaussians_free(&t->grads);
        t->grads_clean = 0;
        vw_status s = vw_gaussians_init(&t->grads, 0, cap, err);
        if (s != VW_OK) return s;
        t->grads_clean = 1;
        float *d = realloc(t->d_mean2d, (size_t)cap * 2 * sizeof *d);
        if (d) t->d_mean2d = d;
        if (!d) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate work for %d Gaussians", cap);
        if ((s = vw_assignment_reserve(&t->veggie, cap, err)) != VW_OK) return s;
        if (t->veggie_ctx && (s = vw_veggie_ctx_reserve(t->veggie_ctx, cap, err)) != VW_OK) return s;
        t->work_capacity = cap;
    }
    t->grads.n = n;
    return VW_OK;
}

static vw_status pick_views(vw_trainer *t, vw_error *err) {
    const vw_train_data *d = &t->data;
    t->train_views = malloc((size_t)(d->n_views > 0 ? d->n_views : 1) * sizeof(int));
    t->eval_views = malloc((size_t)(d->n_views > 0 ? d->n_views : 1) * sizeof(int));
    if (!t->train_views || !t->eval_views) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate view lists");
    int n_test = 0;
    for (int i = 0; i < d->n_views; i++)
        n_test += d->split[i] == VW_SPLIT_TEST;
    vw_split held_out = n_test > 0 ? VW_SPLIT_TEST : VW_SPLIT_VAL;
    for (int i = 0; i < d->n_views; i++) {
        if (d->split[i] == VW_SPLIT_TRAIN)
            t->train_views[t->n_train++] = i;
        else if (d->split[i] == held_out)
            t->eval_views[t->n_eval++] = i;
    }
    if (t->n_train == 0)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "no training views (all %d are held out)", d->n_views);
    size_t max_px = 0;
    for (int i = 0; i < d->n_views; i++) {
        const vw_camera *c = &d->cams[i];
        const vw_image *im = &d->images[i];
        if (c->width != im->width || c->height != im->height)
            return vw_error_set(err, VW_ERR_VALUE, d->names ? d->names[i] : NULL,
                                "view %d: image is %dx%d but its camera is %dx%d", i, im->width, im->height, c->width,
                                c->height);
        size_t px = (size_t)c->width * (size_t)c->height;
        if (px > max_px) max_px = px;
    }
    t->d_rgb = malloc(max_px * 3 * sizeof(float) + 1);
    if (!t->d_rgb) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the image gradient");
    return VW_OK;
}

vw_status vw_trainer_init(vw_trainer *t, const vw_train_options *o, const vw_train_data *data, const vw_gaussians *init,
                          vw_pool *pool, vw_error *err) {
    memset(t, 0, sizeof *t);
    t->opt = *o;
    vw_train_options_resolve(&t->opt);
    t->data = *data;
    t->pool = pool;
    t->hidden_step = -1;
    vw_loss_tape_init(&t->loss_tape);
    vw_rng_seed(&t->rng, t->opt.seed, RNG_STREAM);
    vw_status s = check_options(&t->opt, err);
    if (s != VW_OK) goto fail;
    if (t->opt.use_veggie && (!t->opt.catalog || t->opt.catalog->n < 1)) {
        s = vw_error_set(err, VW_ERR_ARG, NULL, "the veggie regularizer needs a catalog of vegetables");
        goto fail;
    }
    if ((s = pick_views(t, err)) != VW_OK) goto fail;
    if (t->opt.use_veggie &&
        (s = vw_veggie_ctx_new(&t->veggie_ctx, t->opt.catalog, &t->opt.veggie, 0, NULL, err)) != VW_OK)
        goto fail;
    int cap = init->n + init->n / 2 + 16;
    if ((s = vw_gaussians_init(&t->params, 0, cap, err)) != VW_OK) goto fail;
    if ((s = vw_gaussians_copy(&t->params, init, err)) != VW_OK) goto fail;
    if ((s = vw_adam_init(&t->adam, init->n, cap, 0, 0, 0, err)) != VW_OK) goto fail;
    if ((s = vw_densify_state_init(&t->dens, init->n, err)) != VW_OK) goto fail;
    if ((s = vw_gaussians_init(&t->grads, 0, cap, err)) != VW_OK) goto fail;
    if ((s = grow_work(t, err)) != VW_OK) goto fail;
    vw_raster_desc rd = vw_raster_desc_defaults();
    rd.pool = pool;
    if ((s = vw_raster_new(&t->raster, &rd, err)) != VW_OK) goto fail;
    t->tape = vw_raster_tape_new(t->raster);
    if (!t->tape) {
        s = vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the rasterizer's tape");
        goto fail;
    }
    return VW_OK;
fail:
    vw_trainer_free(t);
    return s;
}

void vw_trainer_free(vw_trainer *t) {
    vw_gaussians_free(&t->params);
    vw_gaussians_free(&t->grads);
    vw_adam_free(&t->adam);
    vw_densify_state_free(&t->dens);
    vw_loss_tape_free(&t->loss_tape);
    vw_raster_tape_free(t->tape);
    vw_raster_free(t->raster);
    free(t->train_views);
    free(t->eval_views);
    free(t->metrics);
    free(t->evals);
    free(t->d_mean2d);
    free(t->d_rgb);
    vw_assignment_free(&t->veggie);
    vw_veggie_ctx_free(t->veggie_ctx);
    free(t->finite_ok);
    memset(t, 0, sizeof *t);
}

/* The regularizer's loss into row->veggie_loss (0 before its start step), its gradient into
 * t->grads, its statistics into row. */
static vw_status veggie_term(vw_trainer *t, vw_metrics_row *row, vw_error *err) {
    if (!t->opt.use_veggie || t->step < t->opt.veggie.start_step || t->params.n == 0) return VW_OK;
    vw_status s = vw_veggie_assign(&t->veggie, &row->veggie_loss, t->veggie_ctx, &t->params, t->pool, err);
    if (s == VW_OK)
        s = vw_veggie_backward(vw_log_scales(&t->grads), t->veggie_ctx, &t->veggie, &t->params, t->pool, err);
    if (s != VW_OK) return s;
    vw_veggie_stats stats;
    vw_veggie_stats_get(&stats, t->veggie_ctx);
    int nv = t->opt.catalog->n < VW_TRAIN_METRICS_MAX_VEGGIES ? t->opt.catalog->n : VW_TRAIN_METRICS_MAX_VEGGIES;
    row->n_veggies = nv;
    for (int i = 0; i < nv; i++)
        row->veggie_counts[i] = stats.counts[i];
    row->max_share = stats.max_share;
    row->mean_d = stats.mean_d;
    row->median_d = stats.median_d;
    row->frac_fit = stats.frac_fit;
    row->entropy_norm = stats.entropy_norm;
    return VW_OK;
}

vw_status vw_trainer_assign_veggies(vw_trainer *t, vw_error *err) {
    if (!t->veggie_ctx) return vw_error_set(err, VW_ERR_ARG, NULL, "the run has no veggie regularizer");
    vw_status s = grow_work(t, err);
    float loss;
    if (s == VW_OK) s = vw_veggie_assign(&t->veggie, &loss, t->veggie_ctx, &t->params, t->pool, err);
    return s;
}

/* SH-rest coefficients of degree d: (d + 1)^2 - 1. */
static int sh_rest_coeffs(int degree) {
    return (degree + 1) * (degree + 1) - 1;
}

/* Zeroes the gradients of every group, of the SH rest only its first sh_rest_live coefficients
 * (the others are zero already: nothing writes them). */
static void zero_grads(vw_trainer *t) {
    vw_gaussians *g = &t->grads;
    for (int k = 0; k < VW_G_COUNT; k++) {
        if (k == VW_G_SH_REST && t->sh_rest_live < VW_SH_REST_COEFFS) continue;
        memset(g->group[k], 0, (size_t)g->n * (size_t)vw_group_width[k] * sizeof(float));
    }
    if (t->sh_rest_live > 0 && t->sh_rest_live < VW_SH_REST_COEFFS) {
        size_t w = (size_t)vw_group_width[VW_G_SH_REST], live = 3 * (size_t)t->sh_rest_live;
        float *rest = g->group[VW_G_SH_REST];
        for (int i = 0; i < g->n; i++)
            memset(rest + (size_t)i * w, 0, live * sizeof(float));
    }
}

#define FINITE_PER_TASK 2048           /* Gaussians per task of the finite check (as Adam's) */
#define FLOAT_EXP_ALL_ONES 0x7f800000u /* IEEE 754 binary32: an exponent of all ones is inf or NaN */

/* 1 when every float of x[0..n) is finite: |x| as an integer is below the all-ones exponent
 * exactly when x is neither infinite nor NaN; a maximum over the integers vectorises. */
static inline int all_finite(const float *restrict x, size_t n) {
    uint32_t m = 0;
    for (size_t i = 0; i < n; i++) {
        uint32_t b;
        memcpy(&b, &x[i], sizeof b);
        b &= 0x7fffffffu;
        m = b > m ? b : m;
    }
    return m < FLOAT_EXP_ALL_ONES;
}

typedef struct finite_ctx {
    const vw_trainer *t;
    unsigned char *ok; /* [tasks] */
} finite_ctx;

/* Rows [i0, i1) of every gradient group (of the SH rest the live prefix) and of d_mean2d. */
VW_SIMD_CLONES static void finite_task(void *p, int task, int thread) {
    const finite_ctx *c = p;
    const vw_trainer *t = c->t;
    size_t i0 = (size_t)task * FINITE_PER_TASK,
           i1 = i0 + FINITE_PER_TASK < (size_t)t->grads.n ? i0 + FINITE_PER_TASK : (size_t)t->grads.n;
    int ok = all_finite(t->d_mean2d + 2 * i0, 2 * (i1 - i0));
    for (int k = 0; k < VW_G_COUNT; k++) {
        size_t w = (size_t)vw_group_width[k];
        const float *g = t->grads.group[k];
        if (k != VW_G_SH_REST || t->sh_rest_live >= VW_SH_REST_COEFFS)
            ok &= all_finite(g + i0 * w, (i1 - i0) * w);
        else
            for (size_t i = i0; t->sh_rest_live > 0 && i < i1; i++)
                ok &= all_finite(g + i * w, 3 * (size_t)t->sh_rest_live);
    }
    c->ok[task] = (unsigned char)ok;
}

/* The step's loss and every gradient (parameters' and screen-space) are finite. */
static int step_is_finite(vw_trainer *t, float loss) {
    if (!isfinite(loss)) return 0;
    int tasks = (t->grads.n + FINITE_PER_TASK - 1) / FINITE_PER_TASK;
    if (tasks > t->cap_finite) {
        unsigned char *ok = realloc(t->finite_ok, (size_t)tasks);
        if (!ok) { /* no room for the per-task flags: check on the caller alone */
            finite_ctx c1 = {t, (unsigned char[1]){0}};
            int all = 1;
            for (int k = 0; k < tasks; k++) {
                finite_task(&c1, k, 0);
                all &= c1.ok[0];
            }
            return all;
        }
        t->finite_ok = ok;
        t->cap_finite = tasks;
    }
    finite_ctx c = {t, t->finite_ok};
    vw_pool_run(t->pool, tasks, finite_task, &c);
    int all = 1;
    for (int k = 0; k < tasks; k++)
        all &= t->finite_ok[k];
    return all;
}

/* Prunes the Gaussians that no training view shows (splat/visibility.h). */
static vw_status prune_hidden(vw_trainer *t, vw_error *err) {
    int n = t->params.n;
    float *w = malloc((size_t)(n > 0 ? n : 1) * sizeof *w);
    unsigned char *hidden = malloc((size_t)(n > 0 ? n : 1));
    vw_camera *cams = malloc((size_t)(t->n_train > 0 ? t->n_train : 1) * sizeof *cams);
    vw_status s = VW_OK;
    if (!w || !hidden || !cams) s = vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate visibility for %d", n);
    for (int k = 0; s == VW_OK && k < t->n_train; k++)
        cams[k] = t->data.cams[t->train_views[k]];
    if (s == VW_OK) s = vw_splat_max_weight(w, t->raster, t->tape, &t->params, cams, t->n_train, 0, err);
    int k = s == VW_OK ? vw_splat_hidden(hidden, w, n) : 0;
    if (k > 0) {
        vw_densify_report rep;
        s = vw_densify_prune(&rep, &t->params, &t->adam, &t->dens, hidden, err);
        if (s == VW_OK) s = grow_work(t, err);
        t->n_hidden_pruned += k;
    }
    t->hidden_step = t->step;
    free(w), free(hidden), free(cams);
    return s;
}

/* Adds the time since the last mark to phase k of the step's breakdown. */
typedef struct phase_clock {
    double *seconds; /* [VW_PHASE_COUNT] */
    double mark;
} phase_clock;

static void phase_end(phase_clock *c, int k) {
    double now = vw_time_now();
    c->seconds[k] += now - c->mark;
    c->mark = now;
}

/* Renders view v, and the loss of the render against its photo with d_rgb, the loss's gradient. */
static vw_status step_forward(vw_trainer *t, vw_raster_out *out, vw_loss_value *lv, const vw_raster_settings *rs, int v,
                              phase_clock *clk, vw_error *err) {
    const vw_camera *cam = &t->data.cams[v];
    const vw_image *img = &t->data.images[v];
    vw_status s = vw_raster_forward(t->raster, out, t->tape, &t->params, cam, rs, err);
    if (s != VW_OK) return s;
    phase_end(clk, VW_PHASE_FORWARD);
    s = vw_loss_forward(lv, &t->loss_tape, out->rgb, img->rgb, cam->width, cam->height, t->opt.ssim_lambda, t->pool,
                        err);
    if (s != VW_OK) return s;
    vw_loss_backward(t->d_rgb, &t->loss_tape, t->pool);
    phase_end(clk, VW_PHASE_LOSS);
    return VW_OK;
}

/* The parameters' gradients: the rasterizer's backward from d_rgb, then the veggie term's. */
static vw_status step_backward(vw_trainer *t, vw_metrics_row *row, phase_clock *clk, vw_error *err) {
    vw_status s = grow_work(t, err);
    if (s != VW_OK) return s;
    if (!t->grads_clean) zero_grads(t);
    t->grads_clean = 0;
    memset(t->d_mean2d, 0, (size_t)t->params.n * 2 * sizeof(float));
    if ((s = vw_raster_backward(t->raster, &t->grads, t->d_mean2d, t->d_rgb, NULL, t->tape, &t->params, err)) != VW_OK)
        return s;
    phase_end(clk, VW_PHASE_BACKWARD);
    memset(row, 0, sizeof *row);
    if ((s = veggie_term(t, row, err)) != VW_OK) return s;
    phase_end(clk, VW_PHASE_VEGGIE);
    return VW_OK;
}

/* A step whose loss or gradient is not finite updates nothing (its gradients are dropped); a
 * finite one feeds densification's statistics. */
static void step_guard(vw_trainer *t, float loss, const vw_raster_out *out, const vw_camera *cam) {
    if (t->opt.inject_nan_at > 0 && t->step + 1 == t->opt.inject_nan_at && t->grads.n > 0) vw_sh_dc(&t->grads)[0] = NAN;
    t->last_skipped = !step_is_finite(t, loss);
    if (t->last_skipped) {
        t->n_skipped++;
        vw_warn("step %ld: non-finite loss or gradient (loss %g); update skipped, parameters and Adam moments kept",
                t->step + 1, (double)loss);
        zero_grads(t); /* now, at the count the backward wrote, before densification changes it */
        t->grads_clean = 1;
    }
    if (!t->last_skipped && t->step < t->opt.densify.stop_step)
        vw_densify_accumulate(&t->dens, t->d_mean2d, out->radii, cam->width, cam->height);
}

/* Adam at this step's learning rates (lr: the means' decayed one), then densification. */
static vw_status step_update(vw_trainer *t, float lr[VW_G_COUNT], phase_clock *clk, vw_error *err) {
    memcpy(lr, t->opt.lr, VW_G_COUNT * sizeof *lr);
    lr[VW_G_MEANS] =
        vw_means_lr(t->opt.lr[VW_G_MEANS], t->opt.lr_means_final, t->data.extent, t->step, t->opt.lr_means_steps);
    phase_end(clk, VW_PHASE_DENSIFY);
    if (!t->last_skipped) {
        vw_adam_step_consume(&t->params, &t->adam, &t->grads, lr, t->sh_rest_live, t->pool);
        t->grads_clean = 1;
    }
    phase_end(clk, VW_PHASE_ADAM);
    t->step++;
    vw_densify_report rep;
    vw_status s =
        vw_densify_step(&rep, &t->params, &t->adam, &t->dens, &t->opt.densify, t->step, t->data.extent, &t->rng, err);
    if (s != VW_OK) return s;
    if ((s = grow_work(t, err)) != VW_OK) return s;
    if (rep.refined && !t->opt.keep_hidden && t->step % VW_HIDDEN_PRUNE_EVERY == 0 && (s = prune_hidden(t, err)))
        return s;
    phase_end(clk, VW_PHASE_DENSIFY);
    return VW_OK;
}

vw_status vw_trainer_step(vw_trainer *t, vw_error *err) {
    double t0 = vw_time_now();
    phase_clock clk = {t->phase_seconds, t0};
    int v = t->train_views[vw_rng_below(&t->rng, t->n_train)];
    vw_raster_settings rs = {.sh_degree = vw_trainer_sh_degree(t)};
    if (sh_rest_coeffs(rs.sh_degree) > t->sh_rest_live) t->sh_rest_live = sh_rest_coeffs(rs.sh_degree);
    memcpy(rs.background, t->opt.background, sizeof rs.background);
    vw_raster_out out;
    vw_loss_value lv;
    vw_metrics_row row;
    float lr[VW_G_COUNT];
    vw_status s = step_forward(t, &out, &lv, &rs, v, &clk, err);
    if (s == VW_OK) s = step_backward(t, &row, &clk, err);
    if (s != VW_OK) return s;
    step_guard(t, lv.loss + row.veggie_loss, &out, &t->data.cams[v]);
    if ((s = step_update(t, lr, &clk, err)) != VW_OK) return s;
    t->seconds += vw_time_now() - t0;
    row.step = t->step;
    row.loss = lv.loss + row.veggie_loss;
    row.l1 = lv.l1;
    row.ssim = lv.ssim;
    row.psnr = vw_psnr(lv.mse);
    row.n_gaussians = t->params.n;
    row.sh_degree = rs.sh_degree;
    row.lr_means = lr[VW_G_MEANS];
    row.seconds = t->seconds;
    t->last = row;
    return VW_OK;
}

static int grow_array(void **a, int *cap, int need, size_t size) {
    if (need <= *cap) return 0;
    int c = *cap ? *cap * 2 : 256;
    while (c < need)
        c *= 2;
    void *p = realloc(*a, (size_t)c * size);
    if (!p) return -1;
    *a = p;
    *cap = c;
    return 0;
}

static vw_status add_metrics_row(vw_trainer *t, vw_error *err) {
    if (grow_array((void **)&t->metrics, &t->cap_metrics, t->n_metrics + 1, sizeof *t->metrics))
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot grow the metrics");
    t->metrics[t->n_metrics++] = t->last;
    return VW_OK;
}

vw_status vw_trainer_eval(vw_eval_result *r, vw_trainer *t, const char *png_dir, vw_error *err) {
    vw_eval_scratch scratch = {t->raster, t->tape, &t->loss_tape};
    vw_status s = vw_eval_views(r, &t->params, &t->data, t->eval_views, t->n_eval, vw_trainer_sh_degree(t),
                                t->opt.background, png_dir, t->pool, &scratch, err);
    r->step = t->step;
    return s;
}

static vw_status add_eval_point(vw_trainer *t, vw_error *err) {
    vw_eval_result r;
    vw_status s = vw_trainer_eval(&r, t, NULL, err);
    if (s != VW_OK) return s;
    if (grow_array((void **)&t->evals, &t->cap_evals, t->n_evals + 1, sizeof *t->evals)) {
        vw_eval_result_free(&r);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot grow the evaluation history");
    }
    vw_eval_point p;
    memset(&p, 0, sizeof p);
    p.step = t->step;
    p.seconds = t->seconds;
    p.n_gaussians = t->params.n;
    p.psnr = r.mean_psnr;
    p.ssim = r.mean_ssim;
    t->evals[t->n_evals++] = p;
    vw_eval_result_free(&r);
    return VW_OK;
}

static vw_status save(const vw_trainer *t, vw_error *err) {
    if (!t->opt.run_dir) return VW_OK;
    char path[VW_PATH_MAX];
    vw_status s = vw_path_join(path, sizeof path, t->opt.run_dir, "checkpoint.bin", err);
    if (s == VW_OK) s = vw_checkpoint_write(path, t, err);
    if (s == VW_OK) s = vw_path_join(path, sizeof path, t->opt.run_dir, "metrics.csv", err);
    return s != VW_OK ? s : vw_metrics_write_csv(path, t, err);
}

vw_status vw_trainer_run(vw_trainer *t, vw_error *err) {
    vw_progress p;
    char extra[160] = ""; /* a run resumed at its last step never fills it */
    vw_progress_begin(&p, t->opt.progress, "train", t->opt.iterations, "it");
    p.done = p.first = t->step; /* a resumed run goes on from its checkpoint's step */
    /* work for the current count: after a checkpoint read it may exceed what init sized, and a run
     * resumed at its last step takes no step (vw_trainer_assign_veggies needs it) */
    vw_status s = grow_work(t, err);
    if (s != VW_OK) return s;
    while (t->step < t->opt.iterations) {
        if (t->opt.interrupt && *t->opt.interrupt) {
            if ((s = save(t, err)) != VW_OK) return s;
            vw_progress_stop(&p, t->step, "interrupted"); /* the step reached, not the total */
            return vw_error_set(err, VW_ERR_INTERRUPTED, NULL, "interrupted at step %ld; checkpoint saved", t->step);
        }
        if ((s = vw_trainer_step(t, err)) != VW_OK) return s;
        if (t->step % t->opt.metrics_every == 0 || t->step == t->opt.iterations || t->step == 1)
            if ((s = add_metrics_row(t, err)) != VW_OK) return s;
        if (t->opt.eval_every > 0 && t->step % t->opt.eval_every == 0 && t->step < t->opt.iterations && t->n_eval > 0)
            if ((s = add_eval_point(t, err)) != VW_OK) return s;
        if (t->opt.checkpoint_every > 0 && t->step % t->opt.checkpoint_every == 0 && t->step < t->opt.iterations)
            if ((s = save(t, err)) != VW_OK) return s;
        snprintf(extra, sizeof extra, "loss %.4f psnr %.2f dB %d gaussians", t->last.loss, t->last.psnr,
                 t->last.n_gaussians);
        vw_progress_update(&p, t->step, extra);
        if (t->opt.stop_after > 0 && t->step >= t->opt.stop_after) break;
    }
    if (t->step >= t->opt.iterations && !t->opt.keep_hidden && t->hidden_step != t->step &&
        (s = prune_hidden(t, err)) != VW_OK)
        return s;
    if ((s = save(t, err)) != VW_OK) return s;
    if (t->step < t->opt.iterations)
        vw_progress_stop(&p, t->step, extra); /* --stop-after */
    else
        vw_progress_end(&p, extra);
    return VW_OK;
}

vw_status vw_metrics_write_csv(const char *path, const vw_trainer *t, vw_error *err) {
    vw_atomic_file f;
    vw_status s = vw_atomic_open(&f, path, err);
    if (s != VW_OK) return s;
    int nv = 0;
    fprintf(f.fp, "step,seconds,loss,l1,ssim,psnr,veggie_loss,gaussians,sh_degree,lr_means");
    if (t->opt.use_veggie && t->opt.catalog) {
        nv = t->opt.catalog->n < VW_TRAIN_METRICS_MAX_VEGGIES ? t->opt.catalog->n : VW_TRAIN_METRICS_MAX_VEGGIES;
        fprintf(f.fp, ",max_share,mean_d,median_d,frac_fit,entropy_norm");
        for (int i = 0; i < nv; i++)
            fprintf(f.fp, ",count_%s", t->opt.catalog->items[i].name);
    }
    fputc('\n', f.fp);
    for (int r = 0; r < t->n_metrics; r++) {
        const vw_metrics_row *m = &t->metrics[r];
        fprintf(f.fp, "%ld,%.3f,%.6g,%.6g,%.6g,%.4f,%.6g,%d,%d,%.6g", m->step, m->seconds, m->loss, m->l1, m->ssim,
                m->psnr, m->veggie_loss, m->n_gaussians, m->sh_degree, m->lr_means);
        if (nv > 0)
            fprintf(f.fp, ",%.4f,%.6g,%.6g,%.4f,%.4f", m->max_share, m->mean_d, m->median_d, m->frac_fit,
                    m->entropy_norm);
        for (int i = 0; i < nv; i++)
            fprintf(f.fp, ",%d", i < m->n_veggies ? m->veggie_counts[i] : 0);
        fputc('\n', f.fp);
    }
    if (ferror(f.fp)) {
        vw_atomic_abort(&f);
        return vw_error_set(err, VW_ERR_IO, path, "write failed");
    }
    return vw_atomic_commit(&f, err);
}
