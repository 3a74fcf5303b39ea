/* eval_run.c: the evaluation stage of a run (eval_run.h). */
#include "pipeline/eval_run.h"

#include <cJSON.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "pipeline/run_folder.h"
#include "render/orbit.h"
#include "render/render.h"
#include "report/run_report.h"
#include "report/world_eval.h"
#include "train/dataset.h"
#include "train/eval.h"

void vw_run_eval_defaults(vw_run_eval_options *o) {
    memset(o, 0, sizeof *o);
    vw_run_world_defaults(&o->world);
}

/* What the run was trained with (config.json): the dataset and how its photos were loaded. */
typedef struct run_config {
    cJSON *root;
    const char *data;
    vw_dataset_options ds;
} run_config;

static const cJSON *option(const cJSON *opts, const char *name) {
    return cJSON_GetObjectItemCaseSensitive(opts, name);
}

static vw_status read_config(run_config *rc, const char *run, vw_error *err) {
    memset(rc, 0, sizeof *rc);
    vw_run_config cfg;
    vw_status s = vw_run_config_read(&cfg, run, err);
    if (s != VW_OK) return s;
    rc->root = cfg.root;
    const cJSON *opts = cfg.options;
    const cJSON *data = cJSON_GetObjectItemCaseSensitive(rc->root, "data");
    rc->data = data->valuestring;
    const cJSON *v;
    if (cJSON_IsNumber(v = option(opts, "downscale"))) rc->ds.downscale = v->valueint;
    if (cJSON_IsNumber(v = option(opts, "holdout-every"))) rc->ds.holdout_every = v->valueint;
    if (cJSON_IsArray(v = option(opts, "background")) && cJSON_GetArraySize(v) == 3)
        for (int k = 0; k < 3; k++)
            rc->ds.background[k] = (float)cJSON_GetArrayItem(v, k)->valuedouble;
    rc->ds.held_out_only = 1;

    return VW_OK;
}

/* The evaluation history eval.json already holds (training's), kept in the rewritten file. */
static int read_history(vw_eval_point **out, const char *path) {
    *out = NULL;
    char *text;
    size_t size;
    vw_error err;
    if (!vw_path_is_file(path) || vw_read_file(&text, &size, path, 64u << 20, &err) != VW_OK) return 0;
    cJSON *root = cJSON_Parse(text);
    free(text);
    const cJSON *h = cJSON_GetObjectItemCaseSensitive(root, "history");
    int n = cJSON_GetArraySize(h);
    *out = n > 0 ? calloc((size_t)n, sizeof **out) : NULL;
    if (!*out) n = 0;
    for (int i = 0; i < n; i++) {
        const cJSON *e = cJSON_GetArrayItem(h, i);
        vw_eval_point *p = &(*out)[i];
        p->step = (long)cJSON_GetNumberValue(cJSON_GetObjectItemCaseSensitive(e, "step"));
        p->seconds = cJSON_GetNumberValue(cJSON_GetObjectItemCaseSensitive(e, "seconds"));
        p->n_gaussians = (int)cJSON_GetNumberValue(cJSON_GetObjectItemCaseSensitive(e, "gaussians"));
        p->psnr = (float)cJSON_GetNumberValue(cJSON_GetObjectItemCaseSensitive(e, "psnr"));
        p->ssim = (float)cJSON_GetNumberValue(cJSON_GetObjectItemCaseSensitive(e, "ssim"));
    }
    cJSON_Delete(root);
    return n;
}

static vw_status eval_splat(const char *run, const vw_run_world *cw, const vw_dataset *ds, const run_config *rc,
                            const vw_run_eval_options *o, vw_pool *pool, vw_error *err) {
    int n = ds->scene.n_views, *views = malloc((size_t)n * sizeof *views);
    if (!views) return vw_error_set(err, VW_ERR_NOMEM, run, "views");
    for (int i = 0; i < n; i++)
        views[i] = i;
    char png_dir[VW_PATH_MAX], path[VW_PATH_MAX];
    vw_status s = vw_path_join(png_dir, sizeof png_dir, run, "eval", err);
    if (s == VW_OK) s = vw_path_join(path, sizeof path, run, "eval.json", err);
    vw_eval_result r;
    if (s == VW_OK && !o->no_images) s = vw_run_clear_pngs(png_dir, err);
    if (s == VW_OK)
        s = vw_eval_views(&r, &cw->splat.g, &ds->data, views, n, cw->splat.sh_degree, rc->ds.background,
                          o->no_images ? NULL : png_dir, pool, NULL, err);
    free(views);
    if (s != VW_OK) return s;
    vw_eval_point *hist;
    int n_hist = read_history(&hist, path);
    s = vw_eval_write_json(path, &r, &ds->data, hist, n_hist, err);
    if (o->log)
        fprintf(o->log, "splat: PSNR %.2f dB, SSIM %.4f over %d held-out views\n", r.mean_psnr, r.mean_ssim, r.n);
    free(hist);
    vw_eval_result_free(&r);
    return s;
}

static vw_status eval_world(const char *run, const vw_run_world *cw, const vw_dataset *ds, const run_config *rc,
                            const vw_run_eval_options *o, vw_pool *pool, vw_error *err) {
    vw_renderer *r;
    vw_gaussians subject;
    vw_status s = vw_run_world_subject(&subject, cw, err);
    if (s != VW_OK) return s;
    if ((s = vw_renderer_new(&r, &cw->world, err)) != VW_OK) {
        vw_gaussians_free(&subject);
        return s;
    }
    char png_dir[VW_PATH_MAX], path[VW_PATH_MAX];
    if ((s = vw_path_join(png_dir, sizeof png_dir, run, "eval_veggie", err)) != VW_OK ||
        (s = vw_path_join(path, sizeof path, run, "veggie_eval.json", err)) != VW_OK) {
        vw_renderer_free(r);
        vw_gaussians_free(&subject);
        return s;
    }
    vw_world_eval_input in = {.renderer = r,
                              .splat = &cw->splat.g,
                              .subject = &subject,
                              .sh_degree = cw->splat.sh_degree,
                              .cams = ds->cams,
                              .photos = ds->images,
                              .names = ds->names,
                              .n = ds->scene.n_views,
                              .render = {.spp = o->spp},
                              .png_dir = o->no_images ? NULL : png_dir};
    memcpy(in.background, rc->ds.background, sizeof in.background);
    memcpy(in.render.up, cw->up, sizeof in.render.up);
    vw_world_eval e;
    memset(&e, 0, sizeof e);
    s = o->no_images ? VW_OK : vw_run_clear_pngs(png_dir, err);
    if (s == VW_OK) s = vw_world_eval_views(&e, &in, pool, err);
    snprintf(e.color, sizeof e.color, "%s", cw->color_name);
    snprintf(e.light, sizeof e.light, "%s", vw_light_name[cw->world.light]);
    e.fitted = cw->fitted, e.k = cw->k, e.flatten = cw->color.flatten;
    if (s == VW_OK) {
        s = vw_world_eval_write_json(path, &e, ds->names, err);
        if (o->log)
            fprintf(o->log,
                    "Veggie World (colour %s, light %s, k %.2f): silhouette IoU %.3f against the selected splat; on "
                    "the subject PSNR "
                    "%.2f dB, SSIM %.4f, colour difference %.1f (CIE76); over the frame PSNR %.2f dB, SSIM %.4f; %d "
                    "views (%.1f s)\n",
                    e.color, e.light, (double)e.k, e.mean_iou, e.mean_mask_psnr, e.mean_mask_ssim, e.mean_mask_delta_e,
                    e.mean_psnr, e.mean_ssim, e.n, e.seconds);
    }
    vw_world_eval_free(&e);
    vw_renderer_free(r);
    vw_gaussians_free(&subject);
    return s;
}

vw_status vw_run_eval(const char *run, const vw_run_eval_options *o, vw_error *err) {
    run_config rc;
    vw_run_world cw;
    vw_dataset ds;
    memset(&cw, 0, sizeof cw);
    memset(&ds, 0, sizeof ds);
    memset(&rc, 0, sizeof rc);
    vw_pool *pool = vw_pool_new(o->world.threads);
    vw_status s = pool ? read_config(&rc, run, err) : vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot start threads");
    vw_run_world_options wo = o->world;
    if (s == VW_OK) {
        rc.ds.progress = o->log;
        if (o->downscale > 0) rc.ds.downscale = o->downscale;
        s = vw_dataset_load(&ds, wo.data ? wo.data : rc.data, &rc.ds, pool, err);
    }
    if (s == VW_OK) s = vw_run_world_build(&cw, run, &wo, pool, o->log, err);
    if (s == VW_OK) s = eval_splat(run, &cw, &ds, &rc, o, pool, err);
    if (s == VW_OK) s = eval_world(run, &cw, &ds, &rc, o, pool, err);
    if (s == VW_OK) s = vw_run_report_write(run, err);
    vw_run_world_free(&cw);
    vw_dataset_free(&ds);
    cJSON_Delete(rc.root);
    vw_pool_free(pool);
    return s;
}
