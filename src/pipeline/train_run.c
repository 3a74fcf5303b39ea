/* train_run.c: the training stage of a run (train_run.h). */
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "core/units.h"
#include "data/splat_ply.h"
#include "pipeline/train_internal.h"
#include "report/run_report.h"
#include "train/eval.h"
#include "veggie/catalog.h"

vw_status vw_run_train_resume_options(vw_run_train_options *o, vw_run_config *cfg, const char *run, vw_error *err) {
    vw_status s = vw_run_config_read(cfg, run, err);
    if (s == VW_OK) s = vw_opts_from_json(vw_run_train_opts, VW_RUN_TRAIN_N_OPTS, o, cfg->options, cfg->path, err);
    if (s != VW_OK) vw_run_config_free(cfg);
    return s;
}

/* What one training run holds while it runs. */
typedef struct train_job {
    const vw_run_train_options *o;
    const char *run; /* the folder written */
    double mem_limit;
    vw_dataset ds;
    vw_catalog catalog;
    vw_gaussians init;
    vw_trainer t;
    vw_pool *pool;
} train_job;

/* The pantry spec with its folder absolute, as the dataset is: the run's later commands open it
 * from wherever they run. NULL (the built-in sixteen) stays null. */
static void assets_absolute(cJSON *options, const char *spec) {
    if (!spec) return;
    char text[PATH_MAX + 8];
    vw_assets_canonical(text, sizeof text, spec);
    cJSON_ReplaceItemInObjectCaseSensitive(options, "assets", cJSON_CreateString(text));
}

static vw_status write_config(const train_job *j, vw_error *err) {
    const vw_trainer *t = &j->t;
    cJSON *root = cJSON_CreateObject();
    /* absolute, so the run finds its dataset from any working folder (veggie run does the same) */
    char abs[PATH_MAX];
    cJSON_AddStringToObject(root, "data", realpath(j->o->data, abs) ? abs : j->o->data);
    cJSON *options = vw_opts_to_json(vw_run_train_opts, VW_RUN_TRAIN_N_OPTS, j->o);
    if (options) assets_absolute(options, j->o->assets);
    cJSON_AddItemToObject(root, "options", options);
    cJSON *r = cJSON_CreateObject();
    cJSON_AddNumberToObject(r, "scene_extent", t->data.extent);
    cJSON_AddNumberToObject(r, "views_train", t->n_train);
    cJSON_AddNumberToObject(r, "views_eval", t->n_eval);
    cJSON_AddNumberToObject(r, "gaussians_init", j->init.n);
    cJSON_AddNumberToObject(r, "width", t->data.cams[0].width);
    cJSON_AddNumberToObject(r, "height", t->data.cams[0].height);
    cJSON_AddNumberToObject(r, "veggie_lambda", t->opt.veggie.lambda);
    cJSON_AddNumberToObject(r, "densify_from", t->opt.densify.start_step);
    cJSON_AddNumberToObject(r, "densify_until", t->opt.densify.stop_step);
    cJSON_AddNumberToObject(r, "lr_means_steps", t->opt.lr_means_steps);
    cJSON_AddNumberToObject(r, "sh_degree_every", t->opt.sh_degree_every);
    cJSON_AddNumberToObject(r, "adam_beta1", t->adam.beta1);
    cJSON_AddNumberToObject(r, "adam_beta2", t->adam.beta2);
    cJSON_AddNumberToObject(r, "adam_eps", t->adam.eps);
    cJSON_AddItemToObject(root, "resolved", r);
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    char path[VW_PATH_MAX];
    vw_status s = vw_path_join(path, sizeof path, j->run, "config.json", err);
    if (s == VW_OK)
        s = text ? vw_write_file(path, text, strlen(text), err) : vw_error_set(err, VW_ERR_NOMEM, path, "cannot print");
    free(text);
    return s;
}

/* eval.json: the final evaluation, after the history training kept. */
static vw_status write_eval(train_job *j, vw_eval_result *ev, vw_error *err) {
    vw_trainer *t = &j->t;
    char path[VW_PATH_MAX], dir[VW_PATH_MAX];
    vw_status s = vw_path_join(dir, sizeof dir, j->run, "eval", err);
    int images = !j->o->no_eval_images && t->n_eval > 0;
    if (s == VW_OK && images) s = vw_run_clear_pngs(dir, err);
    if (s == VW_OK) s = vw_trainer_eval(ev, t, images ? dir : NULL, err);
    if (s != VW_OK) return s;
    vw_eval_point *hist = malloc(((size_t)t->n_evals + 1) * sizeof *hist);
    if (!hist) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the history");
    if (t->n_evals) memcpy(hist, t->evals, (size_t)t->n_evals * sizeof *hist);
    int n_hist = t->n_evals;
    if (t->n_eval > 0 && (n_hist == 0 || hist[n_hist - 1].step != t->step))
        hist[n_hist++] = (vw_eval_point){t->step, t->seconds, t->params.n, ev->mean_psnr, ev->mean_ssim};
    s = vw_path_join(path, sizeof path, j->run, "eval.json", err);
    if (s == VW_OK) s = vw_eval_write_json(path, ev, &t->data, hist, n_hist, err);
    free(hist);
    return s;
}

/* splat.ply, with each Gaussian's vegetable when the regularizer was on. */
static vw_status write_splat(train_job *j, vw_error *err) {
    vw_trainer *t = &j->t;
    vw_splat sp;
    memset(&sp, 0, sizeof sp);
    sp.g = t->params;
    sp.sh_degree = vw_trainer_sh_degree(t);
    if (t->opt.use_veggie && t->params.n > 0) {
        vw_status s = vw_trainer_assign_veggies(t, err);
        if (s != VW_OK) return s;
        sp.assign = t->veggie;
    }
    char path[VW_PATH_MAX];
    vw_status s = vw_path_join(path, sizeof path, j->run, "splat.ply", err);
    return s == VW_OK ? vw_splat_write(path, &sp, err) : s;
}

/* The scene and its photos (the memory check first), the catalog, the initial Gaussians. */
static vw_status load_inputs(train_job *j, vw_error *err) {
    const vw_run_train_options *o = j->o;
    vw_run_memory_check fit = {o->downscale, j->mem_limit};
    vw_dataset_options dso = {.holdout_every = o->holdout_every,
                              .downscale = o->downscale,
                              .progress = o->log,
                              .before_images = j->mem_limit > 0 ? vw_run_images_fit : NULL,
                              .user = &fit};
    memcpy(dso.background, o->train.background, sizeof dso.background);
    vw_status s = vw_dataset_load(&j->ds, o->data, &dso, j->pool, err);
    if (s == VW_OK && o->train.use_veggie) s = vw_catalog_open(&j->catalog, o->assets, err);
    if (s != VW_OK) return s;
    if (o->resume) return vw_gaussians_init(&j->init, 0, 1, err);
    return vw_run_initial_gaussians(&j->init, o, &j->ds, err);
}

/* The folder: refused when it holds other files; an earlier run's outputs go unless resuming. */
static vw_status prepare_folder(const train_job *j, vw_error *err) {
    if (j->o->resume) return vw_run_check(j->o->resume, err);
    vw_status s = vw_run_check_room(j->run, VW_RUN_NAME_ROOM, err);
    if (s == VW_OK) s = vw_run_check_new(j->run, err);
    if (s == VW_OK && vw_run_state_of(j->run) != VW_RUN_ABSENT) s = vw_run_clear_outputs(j->run, err);
    return s;
}

/* The trainer, from the initial Gaussians or from the checkpoint. */
static vw_status start_trainer(train_job *j, vw_error *err) {
    const vw_run_train_options *o = j->o;
    vw_train_options to = o->train;
    to.catalog = to.use_veggie ? &j->catalog : NULL;
    to.run_dir = j->run;
    to.progress = o->log;
    to.interrupt = o->interrupt;
    vw_status s = VW_OK;
    if (j->mem_limit > 0) s = vw_run_memory_cap(&to, &j->ds, j->mem_limit, o->max_memory, j->init.n, o->log, err);
    if (s == VW_OK) s = vw_mkdir_p(j->run, err);
    if (s == VW_OK) s = vw_trainer_init(&j->t, &to, &j->ds.data, &j->init, j->pool, err);
    if (s != VW_OK || !o->resume) return s;
    char path[VW_PATH_MAX];
    if ((s = vw_path_join(path, sizeof path, o->resume, "checkpoint.bin", err)) != VW_OK) return s;
    vw_run_remove_stale_temporaries(o->resume, o->log);
    if ((s = vw_checkpoint_read(&j->t, path, err)) != VW_OK) return s;
    if (o->log)
        fprintf(o->log, "veggie train: resuming %s at step %ld with %d Gaussians\n", o->resume, j->t.step,
                j->t.params.n);
    if (j->t.params.n > j->t.opt.densify.max_gaussians)
        return vw_error_set(err, VW_ERR_NOMEM, path, "%d Gaussians, over the cap of %d (--max-memory %s)",
                            j->t.params.n, j->t.opt.densify.max_gaussians, o->max_memory ? o->max_memory : "none");
    return VW_OK;
}

static vw_status finish(train_job *j, vw_run_train_result *res, vw_error *err) {
    vw_eval_result ev;
    memset(&ev, 0, sizeof ev);
    vw_status s = write_eval(j, &ev, err);
    if (s == VW_OK) s = write_splat(j, err);
    if (s == VW_OK) {
        res->finished = 1;
        res->n_eval = ev.n;
        res->psnr = ev.mean_psnr;
        res->ssim = ev.mean_ssim;
        vw_error rep;
        if (vw_run_timing_add(j->run, "train", j->t.seconds, &rep) != VW_OK ||
            vw_run_report_write(j->run, &rep) != VW_OK)
            vw_warn("no report: %s", rep.msg); /* the run itself is complete */
    }
    vw_eval_result_free(&ev);
    return s;
}

static vw_status train(train_job *j, vw_run_train_result *res, vw_error *err) {
    const vw_run_train_options *o = j->o;
    vw_status s = load_inputs(j, err);
    if (s == VW_OK) s = prepare_folder(j, err);
    if (s == VW_OK) s = start_trainer(j, err);
    if (s != VW_OK) return s;
    vw_trainer *t = &j->t;
    vw_run_print_estimate(o->log, j->ds.images, j->ds.scene.n_views, t->params.n, t->opt.densify.max_gaussians);
    if ((s = write_config(j, err)) != VW_OK) return s;
    if (o->log)
        fprintf(o->log, "veggie train: %d training views, %d held out, %dx%d, %d Gaussians, extent %.3g, %d threads\n",
                t->n_train, t->n_eval, j->ds.cams[0].width, j->ds.cams[0].height, t->params.n, j->ds.data.extent,
                vw_pool_threads(j->pool));
    s = vw_trainer_run(t, err);
    *res = (vw_run_train_result){
        .step = t->step, .iterations = t->opt.iterations, .seconds = t->seconds, .n_gaussians = t->params.n};
    if (s != VW_OK) return s;
    vw_run_print_peak(o->log, t);
    return t->step < t->opt.iterations ? VW_OK : finish(j, res, err);
}

vw_status vw_run_train(vw_run_train_result *res, const vw_run_train_options *o, vw_error *err) {
    memset(res, 0, sizeof *res);
    train_job j;
    memset(&j, 0, sizeof j);
    j.o = o;
    j.run = o->run ? o->run : o->resume;
    if (!j.run || !o->data) return vw_error_set(err, VW_ERR_ARG, NULL, "a run needs its data and its folder");
    if (o->max_memory && vw_parse_size(&j.mem_limit, o->max_memory, err) != VW_OK) {
        vw_error_prefix(err, "--max-memory");
        return VW_ERR_ARG;
    }
    j.pool = vw_pool_new(o->threads);
    vw_status s = j.pool ? train(&j, res, err) : vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot start the threads");
    vw_trainer_free(&j.t);
    vw_gaussians_free(&j.init);
    if (j.catalog.items) vw_catalog_free(&j.catalog);
    vw_dataset_free(&j.ds);
    vw_pool_free(j.pool);
    return s;
}
