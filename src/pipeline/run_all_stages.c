/* run_all_stages.c: the work of each stage of `veggie run` (run_all.h), its settings as stamped and
 * the outputs that show it done. */
#include <dirent.h>
#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "data/scene_load.h"
#include "pipeline/eval_run.h"
#include "pipeline/export_run.h"
#include "pipeline/render_run.h"
#include "pipeline/run_all_internal.h"
#include "pipeline/run_folder.h"
#include "report/run_report.h"

static int exists_in(const char *dir, const char *name) {
    char p[VW_PATH_MAX];
    return vw_path_join(p, sizeof p, dir, name, NULL) == VW_OK && (vw_path_is_file(p) || vw_path_is_dir(p));
}

/* The smallest power of two that brings the photos' long side to the preset's limit (or
 * --downscale); and how many views training holds out (split as the trainer splits them). */
static vw_status choose_downscale(vw__run_all *r, vw_error *err) {
    vw_scene sc;
    vw_scene_options so = {.holdout_every = r->o->holdout_every};
    vw_status s = vw_scene_load(&sc, r->res->data, &so, err);
    if (s != VW_OK) return s;
    int side = 0;
    r->n_held_out = 0;
    r->split_named = sc.has_explicit_split;
    r->n_views = sc.n_views;
    for (int i = 0; i < sc.n_views; i++) {
        int l = sc.views[i].cam.width > sc.views[i].cam.height ? sc.views[i].cam.width : sc.views[i].cam.height;
        side = l > side ? l : side;
        r->n_held_out += sc.views[i].split != VW_SPLIT_TRAIN;
    }
    vw_scene_free(&sc);
    int limit = vw_run_presets[r->o->preset].max_side, f = 1;
    while (side / f > limit && f < 64)
        f *= 2;
    r->downscale = r->o->downscale ? r->o->downscale : f;
    return VW_OK;
}

/* The input as the process stamp names it: its absolute path (photos, photos/ and ./photos are
 * one input), and what is in it: a folder's file count and total size (a photo added or removed
 * reruns the poses), a video's size and modification time. */
static void input_signature(char *out, size_t size, const char *input) {
    char abs[PATH_MAX];
    if (!realpath(input, abs)) snprintf(abs, sizeof abs, "%s", input);
    struct stat st;
    long long files = 0, bytes = 0;
    DIR *d = vw_path_is_dir(abs) ? opendir(abs) : NULL;
    for (struct dirent *e; d && (e = readdir(d)) != NULL;) {
        char p[VW_PATH_MAX];
        if (e->d_name[0] == '.' || vw_path_join(p, sizeof p, abs, e->d_name, NULL) != VW_OK) continue;
        if (stat(p, &st) == 0 && S_ISREG(st.st_mode)) files++, bytes += (long long)st.st_size;
    }
    if (d) {
        closedir(d);
        snprintf(out, size, "%s (%lld files, %lld bytes)", abs, files, bytes);
    } else if (stat(abs, &st) == 0) {
        snprintf(out, size, "%s (%lld bytes, modified %lld)", abs, (long long)st.st_size, (long long)st.st_mtime);
    } else {
        snprintf(out, size, "%s", abs);
    }
}

/* The world's settings as the stamps name them: only those not the defaults (" color tint
 * assets builtin:full"), so that a folder an earlier veggie run finished stays finished. */
static void world_key(char *out, size_t size, const vw__run_all *r) {
    int own = strcmp(r->color, "own") == 0;
    /* tint and mix: in the photos' light, colours fitted to them, their contrast cut (an earlier
     * tint was none of these) */
    char flat[32];
    snprintf(flat, sizeof flat, " flatten %g", (double)VW_COLOR_FLATTEN_DEFAULT);
    snprintf(out, size, "%s%s%s%s%s%s", own ? "" : " color ", own ? "" : r->color,
             own ? "" : " light capture photos k likeness", own ? "" : flat, r->assets ? " assets " : "",
             r->assets ? r->assets : "");
}

vw_status vw__run_all_key(vw__run_all *r, int stage, char *key, size_t size, vw_error *err) {
    int n = 0;
    char world[VW_PATH_MAX + 64];
    world_key(world, sizeof world, r);
    switch (stage) {
    case VW_STAGE_PROCESS: {
        char input[PATH_MAX + 96];
        input_signature(input, sizeof input, r->input);
        n = snprintf(key, size, "input %s matcher %s max-features %d\n", input,
                     vw_capture_matcher_name[r->o->process.matcher], r->o->process.max_features);
        break;
    }
    case VW_STAGE_TRAIN: {
        vw_status s = choose_downscale(r, err);
        if (s != VW_OK) return s;
        /* holdout-every came later: stamped only when not the default, so that a folder an earlier
         * veggie run finished stays finished */
        char hold[32] = "";
        if (r->o->holdout_every != VW_DEFAULT_HOLDOUT_EVERY && r->o->holdout_every != 0)
            snprintf(hold, sizeof hold, " holdout-every %d", r->o->holdout_every);
        n = snprintf(key, size, "data %s iterations %d downscale %d max-gaussians %d max-memory %s%s%s%s\n",
                     r->res->data, r->iterations, r->downscale, r->max_gaussians,
                     r->o->max_memory ? r->o->max_memory : "none", hold, r->assets ? " assets " : "",
                     r->assets ? r->assets : ""); /* the pantry: the regularizer's shapes */
        break;
    }
    case VW_STAGE_TURNTABLE:
        n = snprintf(key, size, "frames %d size %d spp %d mp4 %d isolate%s\n", r->frames, r->size, r->spp, r->mp4,
                     world);
        break;
    case VW_STAGE_VIEWS: /* every view of the dataset: a test split added later reruns it */
        n = vw__run_all_no_eval(r, stage)
                ? snprintf(key, size, "not evaluated: no held-out views\n")
                : snprintf(key, size, "spp %d views %d isolate%s\n", r->spp, r->n_views, world);
        break;
    case VW_STAGE_EVAL:
        if (vw__run_all_no_eval(r, stage))
            n = snprintf(key, size, "not evaluated: no held-out views\n");
        else
            n = snprintf(key, size, "spp %d isolate%s\n", r->spp, world);
        break;
    default:
        n = snprintf(key, size, "isolate%s\n", world);
        break;
    }
    return n > 0 && (size_t)n < size ? VW_OK : vw_error_set(err, VW_ERR_ARG, r->input, "path too long");
}

int vw__run_all_outputs(const vw__run_all *r, int stage) {
    const vw_run_all_result *res = r->res;
    switch (stage) {
    case VW_STAGE_PROCESS:
        return exists_in(res->data, "sparse/0");
    case VW_STAGE_TRAIN:
        return vw_run_state_of(res->run) == VW_RUN_TRAINED;
    case VW_STAGE_TURNTABLE:
        return exists_in(r->render, "turntable.gif") && (!r->mp4 || exists_in(r->render, "turntable.mp4"));
    case VW_STAGE_VIEWS:
        return exists_in(r->render, "views");
    case VW_STAGE_EXPORT:
        return exists_in(res->export_dir, "world.glb") && exists_in(res->export_dir, "build_scene.py");
    case VW_STAGE_EVAL:
        return vw__run_all_no_eval(r, stage) ||
               (exists_in(res->run, "eval.json") && exists_in(res->run, "veggie_eval.json"));
    default:
        return exists_in(res->run, "report.html");
    }
}

static vw_status stage_process(vw__run_all *r, vw_error *err) {
    vw_process_options p = r->o->process;
    p.threads = r->o->threads;
    p.overwrite = 1; /* a run killed after process renamed its folder but before the stamp */
    p.progress = r->o->log;
    vw_process_result pr;
    vw_status s = vw_process_run(&pr, r->input, r->res->data, &p, err);
    if (s != VW_OK || !r->o->log) return s;
    fprintf(r->o->log, "%s: %d of %d images registered, %ld points, mean reprojection error %.2f px\n", r->res->data,
            pr.n_registered, pr.n_given, pr.n_points, pr.mean_reproj_px);
    if (pr.n_unregistered > 0) {
        fprintf(r->o->log, "warning: %d image%s did not register (left out of training):", pr.n_unregistered,
                pr.n_unregistered == 1 ? "" : "s");
        for (int i = 0; i < pr.n_unregistered && i < VW_CAPTURE_MAX_LISTED; i++)
            fprintf(r->o->log, " %s", pr.unregistered[i]);
        fprintf(r->o->log, "%s\n", pr.n_unregistered > VW_CAPTURE_MAX_LISTED ? " ... (all in data/process.json)" : "");
    }
    return VW_OK;
}

/* From the checkpoint when the run was started with these settings (stamps/train.plan) and no
 * stage before it ran again; else afresh: an earlier run's checkpoint removed, then the plan
 * stamped (in that order, so that a failure before training writes its own checkpoint cannot
 * leave the new plan beside the old run's checkpoint, which a rerun would take up). */
static vw_status stage_train(vw__run_all *r, vw_error *err) {
    char key[1024], plan[1024], ckpt[VW_PATH_MAX];
    vw_status s = vw__run_all_key(r, VW_STAGE_TRAIN, key, sizeof key, err);
    if (s != VW_OK) return s;
    vw__run_all_stamp_read(r, "train.plan", plan, sizeof plan);
    int resume = !r->fresh && strcmp(plan, key) == 0 && vw_run_state_of(r->res->run) >= VW_RUN_STARTED &&
                 vw_path_join(ckpt, sizeof ckpt, r->res->run, "checkpoint.bin", NULL) == VW_OK && vw_path_is_file(ckpt);
    vw_run_train_options o;
    vw_run_train_defaults(&o);
    vw_run_config cfg = {0};
    if (resume && (s = vw_run_train_resume_options(&o, &cfg, r->res->run, err)) != VW_OK) return s;
    if (!resume && vw_path_join(ckpt, sizeof ckpt, r->res->run, "checkpoint.bin", err) != VW_OK) return VW_ERR_ARG;
    if (!resume && remove(ckpt) != 0 && errno != ENOENT)
        return vw_error_set(err, VW_ERR_IO, ckpt, "cannot remove the earlier run's checkpoint: %s", strerror(errno));
    if (!resume && (s = vw__run_all_stamp_write(r, "train.plan", key, err)) != VW_OK) return s;
    if (resume)
        o.resume = r->res->run, o.run = NULL;
    else
        o.run = r->res->run;
    o.data = r->res->data;
    o.downscale = r->downscale;
    o.threads = r->o->threads;
    o.max_memory = r->o->max_memory;
    o.assets = r->assets;
    if (r->o->holdout_every) o.holdout_every = r->o->holdout_every;
    o.train.iterations = r->iterations;
    o.train.densify.max_gaussians = r->max_gaussians;
    o.train.checkpoint_every = r->iterations / 10 > 100 ? r->iterations / 10 : 100; /* a kill loses a tenth at most */
    o.interrupt = r->o->interrupt;
    o.log = r->o->log;
    if (r->o->log)
        fprintf(r->o->log, "%s %s: %d steps at downscale %d, at most %d Gaussians, a checkpoint every %d steps\n",
                resume ? "going on with" : "training", r->res->run, r->iterations, r->downscale, r->max_gaussians,
                o.train.checkpoint_every);
    s = vw_run_train(&r->res->train, &o, err);
    r->res->resumed = resume;
    vw_run_config_free(&cfg);
    const vw_run_train_result *t = &r->res->train;
    if (s == VW_OK && !t->finished)
        s = vw_error_set(err, VW_ERR_INTERRUPTED, r->res->run, "training stopped at step %ld of %d", t->step,
                         t->iterations);
    if (s == VW_OK && r->o->log && t->n_eval > 0)
        fprintf(r->o->log,
                "trained %ld steps in %.1f s, %d Gaussians; held-out PSNR %.2f dB, SSIM %.4f over %d views\n", t->step,
                t->seconds, t->n_gaussians, t->psnr, t->ssim, t->n_eval);
    else if (s == VW_OK && r->o->log)
        fprintf(r->o->log, "trained %ld steps in %.1f s, %d Gaussians; no held-out views to measure it on\n", t->step,
                t->seconds, t->n_gaussians);
    return s;
}

/* The world of every stage after training: the subject alone, in --color, of --assets, at the k
 * an earlier stage of this run chose (a choice by likeness traces a dozen worlds). */
static void world_options(vw_run_world_options *w, const vw__run_all *r) {
    w->isolate = 1;
    w->threads = r->o->threads;
    w->color = r->color;
    w->assets = r->assets;
    w->k = r->world_k;
}

/* The turntable (views 0) or the dataset's views (1) of the subject's world. */
static vw_status stage_render(vw__run_all *r, int dataset, vw_error *err) {
    vw_run_render_options o;
    vw_run_render_defaults(&o);
    world_options(&o.world, r);
    o.spp = r->spp;
    o.log = r->o->log;
    char dir[VW_PATH_MAX];
    vw_status s = VW_OK;
    if (dataset) {
        o.views = VW_RUN_VIEWS_DATASET;
        if ((s = vw_path_join(dir, sizeof dir, r->render, "views", err)) == VW_OK) s = vw_run_clear_pngs(dir, err);
        if (s == VW_OK && (s = vw_path_join(dir, sizeof dir, r->render, "compare", err)) == VW_OK)
            s = vw_run_clear_pngs(dir, err);
    } else {
        o.frames = r->frames, o.width = o.height = r->size, o.gif = 1, o.mp4 = r->mp4;
        s = vw_run_clear_pngs(r->render, err); /* an earlier turntable's frames past this one's last */
    }
    vw_run_render_result rr;
    if (s == VW_OK) s = vw_run_render(&rr, r->res->run, &o, err);
    if (s == VW_OK) r->world_k = rr.k;
    if (s == VW_OK && r->o->log)
        fprintf(r->o->log, "%d %s to %s/ in %.2f s%s%s\n", rr.n, dataset ? "dataset views" : "orbit frames", rr.outdir,
                rr.seconds, rr.gif ? ", turntable.gif" : "", rr.mp4 ? ", turntable.mp4" : "");
    return s;
}

static vw_status stage_export(vw__run_all *r, vw_error *err) {
    vw_run_export_options o;
    vw_run_export_defaults(&o);
    world_options(&o.world, r);
    o.log = r->o->log;
    vw_run_export_result er;
    vw_status s = vw_run_export(&er, r->res->run, r->res->export_dir, &o, err);
    if (s == VW_OK) r->world_k = er.k;
    if (s == VW_OK && r->o->log)
        fprintf(r->o->log,
                "exported %d instances of %d vegetables to %s/: world.glb, instances.ply, prototypes/, "
                "build_scene.py\n",
                er.n_instances, er.n_vegetables, r->res->export_dir);
    return s;
}

int vw__run_all_no_eval(const vw__run_all *r, int stage) {
    return stage == VW_STAGE_EVAL && r->n_held_out == 0;
}

void vw__run_all_note_no_eval(const vw__run_all *r) {
    if (!r->o->log) return;
    if (r->split_named)
        fprintf(r->o->log,
                "not evaluated: %s names every view a training view, none is held out to measure the splat "
                "against; for PSNR and SSIM on views training never saw, give it a test split "
                "(transforms_test.json beside transforms_train.json)\n",
                r->res->data);
    else
        fprintf(r->o->log,
                "not evaluated: --holdout-every %d holds no view of %s out to measure the splat against; for PSNR "
                "and SSIM on views training never saw, hold some out with --holdout-every N (every Nth view; the "
                "default %d)\n",
                r->o->holdout_every, r->res->data, VW_DEFAULT_HOLDOUT_EVERY);
}

static vw_status stage_eval(vw__run_all *r, vw_error *err) {
    if (vw__run_all_no_eval(r, VW_STAGE_EVAL)) {
        vw__run_all_note_no_eval(r);
        return VW_OK;
    }
    vw_run_eval_options o;
    vw_run_eval_defaults(&o);
    world_options(&o.world, r);
    o.spp = r->spp;
    o.log = r->o->log;
    return vw_run_eval(r->res->run, &o, err);
}

static vw_status stage_report(vw__run_all *r, vw_error *err) {
    vw_status s = VW_OK;
    if (r->res->stage[VW_STAGE_PROCESS] == VW_RUN_STAGE_RAN)
        s = vw_run_timing_add(r->res->run, "process", r->res->seconds[VW_STAGE_PROCESS], err);
    return s == VW_OK ? vw_run_report_write(r->res->run, err) : s;
}

vw_status vw__run_all_stage(vw__run_all *r, int stage, vw_error *err) {
    switch (stage) {
    case VW_STAGE_PROCESS:
        return stage_process(r, err);
    case VW_STAGE_TRAIN:
        return stage_train(r, err);
    case VW_STAGE_TURNTABLE:
        return stage_render(r, 0, err);
    case VW_STAGE_VIEWS:
        return stage_render(r, 1, err);
    case VW_STAGE_EXPORT:
        return stage_export(r, err);
    case VW_STAGE_EVAL:
        return stage_eval(r, err);
    default:
        return stage_report(r, err);
    }
}
