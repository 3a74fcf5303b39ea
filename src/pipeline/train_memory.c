/* train_memory.c: the training stage's memory limit and estimates (train_internal.h). */
#include <sys/resource.h>

#include "core/units.h"
#include "pipeline/train_internal.h"
#include "train/memory.h"

/* Pixels of every view and of the largest, after downscale f (as the image loader sizes them). */
static void count_pixels(double *n_px, double *max_px, const vw_scene *scene, int f) {
    *n_px = *max_px = 0;
    for (int i = 0; i < scene->n_views; i++) {
        double px = (double)(scene->views[i].cam.width / f) * (double)(scene->views[i].cam.height / f);
        *n_px += px;
        if (px > *max_px) *max_px = px;
    }
}

/* Pixels of the loaded photos, and whether any keeps an alpha channel. */
static void count_image_pixels(double *n_px, double *max_px, int *alpha, const vw_image *images, int n) {
    *n_px = *max_px = 0;
    *alpha = 0;
    for (int i = 0; i < n; i++) {
        double px = (double)images[i].width * images[i].height;
        *n_px += px;
        if (px > *max_px) *max_px = px;
        *alpha |= images[i].alpha != NULL;
    }
}

/* The photos (float RGB, alpha not counted) and the per-pixel work must fit, else one message
 * naming what they need and the downscale that would fit. */
vw_status vw_run_images_fit(const vw_scene *scene, void *user, vw_error *err) {
    const vw_run_memory_check *c = user;
    double n_px, max_px, limit = c->limit;
    count_pixels(&n_px, &max_px, scene, c->downscale);
    vw_train_memory m;
    vw_train_memory_estimate(&m, n_px, 0, max_px, 0);
    if (m.total <= limit) return VW_OK;
    char need[32], have[32];
    vw_format_bytes(need, sizeof need, m.total);
    vw_format_bytes(have, sizeof have, limit);
    int g = c->downscale;
    for (int k = 0; k < 8 && m.total > limit; k++) {
        g *= 2;
        count_pixels(&n_px, &max_px, scene, g);
        vw_train_memory_estimate(&m, n_px, 0, max_px, 0);
    }
    if (m.total <= limit)
        return vw_error_set(err, VW_ERR_NOMEM, NULL,
                            "%d images need %s before any Gaussian, over --max-memory %s; try --downscale %d",
                            scene->n_views, need, have, g);
    return vw_error_set(err, VW_ERR_NOMEM, NULL, "%d images need %s before any Gaussian, over --max-memory %s",
                        scene->n_views, need, have);
}

vw_status vw_run_memory_cap(vw_train_options *o, const vw_dataset *ds, double limit, const char *limit_text, int n0,
                            FILE *log, vw_error *err) {
    double n_px, max_px;
    int alpha;
    count_image_pixels(&n_px, &max_px, &alpha, ds->images, ds->scene.n_views);
    long cap = vw_train_memory_max_gaussians(limit, n_px, alpha, max_px);
    if (cap < n0 || cap < 1) {
        vw_train_memory m;
        vw_train_memory_estimate(&m, n_px, alpha, max_px, n0);
        char need[32];
        vw_format_bytes(need, sizeof need, m.total);
        return vw_error_set(err, VW_ERR_NOMEM, NULL,
                            "%d initial Gaussians and the images need %s, over --max-memory %s", n0, need, limit_text);
    }
    if (cap < o->densify.max_gaussians) {
        o->densify.max_gaussians = (int)cap;
        if (log) fprintf(log, "veggie train: --max-memory %s caps the Gaussian count at %ld\n", limit_text, cap);
    }
    return VW_OK;
}

void vw_run_print_estimate(FILE *log, const vw_image *images, int n_views, int n0, int n_max) {
    if (!log) return;
    double n_px, max_px;
    int alpha;
    count_image_pixels(&n_px, &max_px, &alpha, images, n_views);
    vw_train_memory a, b;
    vw_train_memory_estimate(&a, n_px, alpha, max_px, n0);
    vw_train_memory_estimate(&b, n_px, alpha, max_px, n_max);
    char s_img[32], s_px[32], s_a[32], s_b[32];
    vw_format_bytes(s_img, sizeof s_img, a.images);
    vw_format_bytes(s_px, sizeof s_px, a.pixels + a.base);
    vw_format_bytes(s_a, sizeof s_a, a.total);
    vw_format_bytes(s_b, sizeof s_b, b.total);
    fprintf(log,
            "veggie train: peak memory estimate %s with %d Gaussians, %s at the cap of %d (images %s, %.0f bytes a "
            "Gaussian, work and program %s)\n",
            s_a, n0, s_b, n_max, s_img, a.per_gaussian, s_px);
}

/* The measured peak (resident) against the estimate for the largest count the run reached. */
void vw_run_print_peak(FILE *log, const vw_trainer *t) {
    struct rusage ru;
    if (!log || getrusage(RUSAGE_SELF, &ru) != 0) return;
    int n_max = t->params.n;
    for (int i = 0; i < t->n_metrics; i++)
        if (t->metrics[i].n_gaussians > n_max) n_max = t->metrics[i].n_gaussians;
    double n_px, max_px;
    int alpha;
    count_image_pixels(&n_px, &max_px, &alpha, t->data.images, t->data.n_views);
    vw_train_memory m;
    vw_train_memory_estimate(&m, n_px, alpha, max_px, n_max);
    char s_rss[32], s_est[32];
    vw_format_bytes(s_rss, sizeof s_rss, (double)ru.ru_maxrss * 1024.0);
    vw_format_bytes(s_est, sizeof s_est, m.total);
    fprintf(log, "veggie train: peak resident memory %s; estimate %s for the most Gaussians reached (%d): ratio %.2f\n",
            s_rss, s_est, n_max, (double)ru.ru_maxrss * 1024.0 / m.total);
}
