/* run_all.c: the stages of `veggie run` in order, each skipped when its stamp and outputs say it
 * is finished (run_all.h); the presets and the options. */
#include "pipeline/run_all.h"

#include <dirent.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/progress.h"
#include "data/scene_load.h"
#include "pipeline/run_all_internal.h"
#include "report/frames_out.h"
#include "report/run_report.h"
#include "veggie/catalog.h"
#include "world/color.h"

/* quick: 1000 steps, where the demo scene's held-out PSNR has risen most of the way (200 steps
 * 27 dB, 1000 33 dB; the 3000-step demo 34.8), about a minute for all of `veggie run` on it on 2 cores; 512 px
 * and 200k Gaussians (0.6 GB) keep a phone capture to minutes. default: 3DGS's 7000-step result
 * at about 1 kpx (mip-NeRF 360's images_4), a 1M cap (2.8 GB). best: the full 30000 steps at 3DGS's
 * own 1600 px limit, with the trainer's default cap of 2M (5.6 GB). The turntable grows alike. */
const vw_run_preset vw_run_presets[VW_RUN_PRESET_COUNT] = {
    {"quick", 1000, 512, 200000, 24, 256, 4},
    {"default", 7000, 1024, 1000000, 60, 512, 16},
    {"best", 30000, 1600, 2000000, 120, 768, 32},
};

const char *const vw_run_stage_name[VW_STAGE_COUNT] = {"process", "train", "turntable", "views",
                                                       "export",  "eval",  "report"};

static const char *const stage_what[VW_STAGE_COUNT] = {
    "camera poses for the photos with COLMAP",
    "a Gaussian splat with the veggie regularizer",
    "a turntable of the subject's Veggie World (GIF, MP4)",
    "photo | splat | Veggie World from the dataset's cameras",
    "glTF, instance PLY and a Blender script",
    "splat and Veggie World against the held-out photos",
    "report.html with every stage's time",
};

void vw_run_all_defaults(vw_run_all_options *o) {
    memset(o, 0, sizeof *o);
    o->preset = VW_RUN_PRESET_DEFAULT;
    o->holdout_every = VW_DEFAULT_HOLDOUT_EVERY;
    vw_process_defaults(&o->process);
    vw_run_world_defaults(&o->world);
}

#define A(field) offsetof(vw_run_all_options, field)
#define HIDE VW_OPT_HIDE_DEFAULT
const vw_opt vw_run_all_opts[VW_RUN_ALL_N_OPTS] = {
    {"preset", 0, VW_OPT_CHOICE, A(preset), "P",
     "quick (1000 steps, <= 512 px, 200k Gaussians), default (7000, 1024 px, 1M), best (30000, 1600 px, 2M)",
     .choices = "quick|default|best"},
    {"iterations", 'n', VW_OPT_INT, A(iterations), "N", "training steps (default: the preset's)", 1, 1e8,
     .flags = HIDE},
    {"downscale", 0, VW_OPT_INT, A(downscale), "F", "divide the photos' size by F (default: the preset's size limit)",
     1, 64, .flags = HIDE},
    {"max-gaussians", 0, VW_OPT_INT, A(max_gaussians), "N", "cap on the Gaussian count (default: the preset's)", 1, 2e8,
     .flags = HIDE},
    {"max-memory", 0, VW_OPT_STRING, A(max_memory), "SIZE", "training memory limit (2G, 512M)", 0, 0, NULL, 0},
    {"holdout-every", 0, VW_OPT_INT, A(holdout_every), "N",
     "hold out every Nth photo for the evaluation when the data names no split (-1: none, no evaluation)", -1, 1e6,
     NULL, 0},
    {"frames", 0, VW_OPT_INT, A(frames), "N", "turntable frames (default: the preset's)", 1, 100000, .flags = HIDE},
    {"size", 0, VW_OPT_INT, A(size), "PX", "turntable frame size (default: the preset's)", 16, 16384, .flags = HIDE},
    {"spp", 0, VW_OPT_INT, A(spp), "N", "samples per pixel of the renders (default: the preset's)", 1, 256,
     .flags = HIDE},
    {"matcher", 0, VW_OPT_CHOICE, A(process.matcher), "M",
     "photos and video: COLMAP's matching (auto: exhaustive for photos up to 300, else sequential)",
     .choices = "auto|exhaustive|sequential"},
    {"max-features", 0, VW_OPT_INT, A(process.max_features), "N", "photos and video: SIFT features per image", 64, 1e6,
     NULL, 0},
    {"no-mp4", 0, VW_OPT_FLAG, A(no_mp4), NULL, "no turntable.mp4 even when ffmpeg is installed", 0, 0, NULL, 0},
    {"threads", 'j', VW_OPT_INT, A(threads), "N", "threads (0: every core)", 0, 1024, NULL, 0},
};

static void stamp_path(char *p, size_t size, const vw__run_all *r, const char *name) {
    if (vw_path_join(p, size, r->stamps, name, NULL) != VW_OK) p[0] = 0;
}

void vw__run_all_stamp_read(const vw__run_all *r, const char *name, char *buf, size_t size) {
    char p[VW_PATH_MAX], *text = NULL;
    size_t n;
    vw_error err;
    buf[0] = 0;
    stamp_path(p, sizeof p, r, name);
    if (p[0] && vw_path_is_file(p) && vw_read_file(&text, &n, p, 1 << 16, &err) == VW_OK)
        snprintf(buf, size, "%s", text);
    free(text);
}

vw_status vw__run_all_stamp_write(const vw__run_all *r, const char *name, const char *text, vw_error *err) {
    char p[VW_PATH_MAX];
    vw_status s = vw_mkdir_p(r->stamps, err);
    if (s == VW_OK) s = vw_path_join(p, sizeof p, r->stamps, name, err);
    return s == VW_OK ? vw_write_file(p, text, strlen(text), err) : s;
}

/* OUT: absent, empty, or an earlier veggie run's (stamps/ or run/ in it); never a folder of
 * other files. */
static vw_status check_out(const char *out, vw_error *err) {
    vw_status s = vw_run_check_room(out, VW_RUN_NAME_ROOM + sizeof "/run", err); /* OUT/run is a run folder */
    if (s != VW_OK) return s;
    if (vw_path_is_file(out)) return vw_error_set(err, VW_ERR_IO, out, "is a file; veggie run -o wants a folder");
    DIR *d = opendir(out);
    if (!d) return vw_path_check_creatable(out, err);
    int other = 0;
    for (struct dirent *e; (e = readdir(d));) {
        const char *n = e->d_name;
        if (strcmp(n, ".") == 0 || strcmp(n, "..") == 0) continue;
        other |= strcmp(n, "stamps") != 0 && strcmp(n, "run") != 0 && strcmp(n, "data") != 0 &&
                 strcmp(n, "export") != 0 && strncmp(n, "data.", 5) != 0; /* process: data.partial, data.old */
    }
    closedir(d);
    if (other)
        return vw_error_set(err, VW_ERR_IO, out,
                            "a folder of other files: veggie run writes data/, run/, export/ and stamps/ into an "
                            "empty folder or one an earlier veggie run made");
    return VW_OK;
}

/* --color parsed and another pantry than the default opened once, so that a typo stops the run
 * before training. */
static vw_status check_world(vw__run_all *r, vw_error *err) {
    const vw_run_world_options *w = &r->o->world;
    vw_color_options c;
    vw_status s = vw_color_parse(&c, w->color, err);
    if (s != VW_OK) return s;
    vw_color_name(r->color, &c);
    r->assets = w->assets && w->assets[0] && strcmp(w->assets, "builtin") != 0 ? w->assets : NULL;
    vw_catalog cat;
    if (r->assets && (s = vw_catalog_open(&cat, r->assets, err)) == VW_OK) vw_catalog_free(&cat);
    return s;
}

/* The paths, what the input is, the preset's settings under the explicit options. */
static vw_status plan(vw__run_all *r, const char *input, const char *out, vw_error *err) {
    const vw_run_all_options *o = r->o;
    if (!vw_path_is_file(input) && !vw_path_is_dir(input))
        return vw_error_set(err, VW_ERR_IO, input, "no such folder of photos, video file or dataset");
    vw_status s = check_out(out, err);
    if (s == VW_OK) s = check_world(r, err);
    if (s != VW_OK) return s;
    r->input = input;
    r->is_capture = !vw_scene_is_dataset(input);
    vw_run_all_result *res = r->res;
    if ((s = vw_path_join(r->stamps, sizeof r->stamps, out, "stamps", err)) != VW_OK ||
        (s = vw_path_join(res->run, sizeof res->run, out, "run", err)) != VW_OK ||
        (s = vw_path_join(res->export_dir, sizeof res->export_dir, out, "export", err)) != VW_OK ||
        (s = vw_path_join(r->render, sizeof r->render, res->run, "render", err)) != VW_OK)
        return s;
    if (!r->is_capture && !realpath(input, res->data)) /* config.json names it: absolute, for any working folder */
        s = vw_error_set(err, VW_ERR_IO, input, "cannot resolve the path");
    const vw_run_preset *p = &vw_run_presets[o->preset];
    r->iterations = o->iterations ? o->iterations : p->iterations;
    r->max_gaussians = o->max_gaussians ? o->max_gaussians : p->max_gaussians;
    r->frames = o->frames ? o->frames : p->frames;
    r->size = o->size ? o->size : p->frame_size;
    r->spp = o->spp ? o->spp : p->spp;
    r->mp4 = !o->no_mp4 && vw_ffmpeg_available();
    return s;
}

static void log_plan(const vw__run_all *r) {
    const vw_run_all_options *o = r->o;
    if (!o->log) return;
    const vw_run_preset *p = &vw_run_presets[o->preset];
    char dz[64];
    if (o->downscale)
        snprintf(dz, sizeof dz, "downscale %d (--downscale)", o->downscale);
    else
        snprintf(dz, sizeof dz, "photos downscaled to at most %d px", p->max_side);
    fprintf(o->log,
            "veggie run: preset %s: %d steps%s, %s, at most %d Gaussians%s; turntable %d frames of %d px, %d spp%s; "
            "vegetables %s%s, colour %s%s\n",
            p->name, r->iterations, o->iterations ? " (--iterations)" : "", dz, r->max_gaussians,
            o->max_gaussians ? " (--max-gaussians)" : "", r->frames, r->size, r->spp,
            r->mp4      ? ", GIF and MP4"
            : o->no_mp4 ? ", GIF (--no-mp4)"
                        : ", GIF (no ffmpeg: no MP4)",
            r->assets ? r->assets : "builtin", r->assets ? " (--assets)" : "", r->color,
            o->world.color ? " (--color)" : "");
    fprintf(o->log, "veggie run: %s is %s\n", r->input,
            r->is_capture ? (vw_path_is_dir(r->input) ? "a folder of photos: poses first" : "a video: poses first")
                          : "a posed dataset: no processing");
}

static void stage_begin(const vw__run_all *r, int k) {
    if (!r->o->log) return;
    char el[32];
    vw_format_duration(el, sizeof el, vw_time_now() - r->t_start);
    fprintf(r->o->log, "\n[%d/%d] %s: %s (%s so far)\n", k + 1, VW_STAGE_COUNT, vw_run_stage_name[k], stage_what[k],
            el);
}

/* The stamps of stage k and every one after it: gone before k runs again. */
static vw_status clear_stamps_from(const vw__run_all *r, int k, vw_error *err) {
    for (int i = k; i < VW_STAGE_COUNT; i++) {
        char p[VW_PATH_MAX];
        stamp_path(p, sizeof p, r, vw_run_stage_name[i]);
        if (p[0] && vw_path_is_file(p) && remove(p) != 0)
            return vw_error_set(err, VW_ERR_IO, p, "cannot remove the stamp");
    }
    return VW_OK;
}

/* Stage k: skipped when finished with these settings, else run and stamped. */
static vw_status one_stage(vw__run_all *r, int k, int *redo, vw_error *err) {
    vw_run_all_result *res = r->res;
    stage_begin(r, k);
    if (k == VW_STAGE_PROCESS && !r->is_capture) {
        if (r->o->log) fprintf(r->o->log, "not needed: %s has its poses\n", r->input);
        return VW_OK;
    }
    char key[1024], had[1024];
    vw_status s = vw__run_all_key(r, k, key, sizeof key, err);
    if (s != VW_OK) return s;
    vw__run_all_stamp_read(r, vw_run_stage_name[k], had, sizeof had);
    int no_eval = vw__run_all_no_eval(r, k); /* the stage runs (its stamp says why it measured nothing) */
    if (!*redo && strcmp(had, key) == 0 && vw__run_all_outputs(r, k)) {
        res->stage[k] = no_eval ? VW_RUN_STAGE_NOT_NEEDED : VW_RUN_STAGE_SKIPPED;
        if (no_eval)
            vw__run_all_note_no_eval(r);
        else if (r->o->log)
            fprintf(r->o->log, "done earlier (stamps/%s, and its outputs are there): skipped\n", vw_run_stage_name[k]);
        return VW_OK;
    }
    if (r->o->log && had[0] && strcmp(had, key) != 0 && !*redo)
        fprintf(r->o->log, "settings changed (was: %s): running it again\n", strtok(had, "\n"));
    if ((s = clear_stamps_from(r, k, err)) != VW_OK) return s;
    *redo = 1;
    double t0 = vw_time_now();
    if ((s = vw__run_all_stage(r, k, err)) != VW_OK) return s;
    res->stage[k] = no_eval ? VW_RUN_STAGE_NOT_NEEDED : VW_RUN_STAGE_RAN;
    res->seconds[k] = vw_time_now() - t0;
    vw_error note;
    if (k != VW_STAGE_PROCESS && !no_eval &&
        vw_run_timing_add(res->run, vw_run_stage_name[k], res->seconds[k], &note) != VW_OK)
        vw_warn("no timing: %s", note.msg);
    return vw__run_all_stamp_write(r, vw_run_stage_name[k], key, err);
}

vw_status vw_run_all(vw_run_all_result *res, const char *input, const char *out, const vw_run_all_options *o,
                     vw_error *err) {
    memset(res, 0, sizeof *res);
    res->failed = -1;
    vw__run_all r;
    memset(&r, 0, sizeof r);
    r.o = o, r.res = res, r.t_start = vw_time_now();
    if (o->preset < 0 || o->preset >= VW_RUN_PRESET_COUNT)
        return vw_error_set(err, VW_ERR_ARG, NULL, "no preset %d (quick, default, best)", o->preset);
    vw_status s = plan(&r, input, out, err);
    if (s == VW_OK) s = vw_mkdir_p(out, err);
    char abs[VW_PATH_MAX]; /* OUT/data, absolute as the run's config.json will name it */
    if (s == VW_OK && r.is_capture && !realpath(out, abs))
        s = vw_error_set(err, VW_ERR_IO, out, "cannot resolve the path");
    if (s == VW_OK && r.is_capture) s = vw_path_join(res->data, sizeof res->data, abs, "data", err);
    if (s != VW_OK) return s;
    log_plan(&r);
    int redo = 0;
    for (int k = 0; k < VW_STAGE_COUNT; k++) {
        r.fresh = redo; /* a stage before training ran again: no checkpoint of the old data */
        if ((s = one_stage(&r, k, &redo, err)) != VW_OK) {
            res->failed = k;
            return s;
        }
        if (o->interrupt && *o->interrupt && k + 1 < VW_STAGE_COUNT) { /* a signal during a stage that has none */
            return vw_error_set(err, VW_ERR_INTERRUPTED, NULL, "interrupted; %s and the stages before it are done",
                                vw_run_stage_name[k]);
        }
    }
    return VW_OK;
}
