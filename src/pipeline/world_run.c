/* world_run.c: the world stage of a run (world_run.h). */
#include "pipeline/world_run.h"

#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"
#include "core/fileio.h"
#include "core/math3.h"
#include "pipeline/run_folder.h"
#include "pipeline/world_internal.h"
#include "render/auto_k.h"
#include "render/orbit.h"
#include "train/densify.h"
#include "veggie/regularizer.h"

void vw_run_world_defaults(vw_run_world_options *o) {
    memset(o, 0, sizeof *o);
    o->opacity_min = VW_DENSIFY_PRUNE_OPACITY; /* what training keeps */
    o->flatten = VW_COLOR_FLATTEN_DEFAULT;     /* tint and mix only: own keeps its colours whole */
}

#define W(field) offsetof(vw_run_world_options, field)
#define HIDE VW_OPT_HIDE_DEFAULT
const vw_opt vw_run_world_opts[] = {
    {"data", 0, VW_OPT_STRING, W(data), "DATA", "dataset (cameras for --views dataset, --isolate and the up axis)", 0,
     0, NULL, 0},
    {"assets", 0, VW_OPT_STRING, W(assets), "SPEC",
     "vegetables: builtin (the default sixteen), builtin:full (27), kenney:DIR (the food kit) or a folder of meshes", 0,
     0, NULL, 0},
    {"k", 0, VW_OPT_FLOAT, W(k), "K",
     "half-extent in standard deviations (default 1.5, by area matching; under tint and mix with a dataset, "
     "chosen by likeness to the training photos)",
     0.01, 100, .flags = HIDE},
    {"auto-k", 0, VW_OPT_FLAG, W(auto_k), NULL,
     "choose k so the vegetables' coverage matches the splat's alpha (needs --data; under tint and mix, in place of "
     "the likeness choice)",
     0, 0, NULL, 0},
    {"scale", 0, VW_OPT_CHOICE, W(scale_mode), "MODE", "uniform (vegetable undistorted) or axis (fits the Gaussian)",
     .choices = "uniform|axis"},
    {"opacity-min", 0, VW_OPT_FLOAT, W(opacity_min), "A", "keep Gaussians with opacity >= A", 0, 1, NULL, 0},
    {"crop", 0, VW_OPT_STRING, W(crop), "x0,y0,z0,x1,y1,z1", "keep means inside this axis-aligned box", 0, 0, NULL, 0},
    {"obox", 0, VW_OPT_STRING, W(obox), "cx,cy,cz,rx,ry,rz,hx,hy,hz",
     "oriented box: centre, XYZ Euler degrees, half sizes", 0, 0, NULL, 0},
    {"size-min", 0, VW_OPT_FLOAT, W(size_min), "S", "drop Gaussians whose largest sigma is below S", 0, 1e9,
     .flags = HIDE},
    {"size-max", 0, VW_OPT_FLOAT, W(size_max), "S", "drop Gaussians whose largest sigma is above S", 0, 1e9,
     .flags = HIDE},
    {"max-instances", 0, VW_OPT_INT, W(max_instances), "N", "keep the N most important (opacity * volume^2/3)", 0, 2e9,
     .flags = HIDE},
    {"isolate", 0, VW_OPT_FLAG, W(isolate), NULL,
     "keep what the cameras look at: drop the unseen, the far, the wall behind, floaters", 0, 0, NULL, 0},
    {"isolate-radius", 0, VW_OPT_FLOAT, W(isolate_radius), "R",
     "radius of the kept sphere about the subject (default: automatic)", 0, 1e9, .flags = HIDE},
    {"color", 0, VW_OPT_STRING, W(color), "MODE",
     "own (the default: each vegetable in its own colours), tint (its light and dark on the colour the photos show "
     "it in, or its Gaussian's: --color-from) or mix:W (W in 0..1: own^(1-W) tint^W, channel by channel)",
     0, 0, NULL, 0},
    {"light", 0, VW_OPT_CHOICE, W(light), "KIND",
     "auto (capture under tint and mix, sun under own), sun (our sun and sky) or capture (none: the photos' light "
     "is in the colours)",
     .choices = "auto|sun|capture"},
    {"color-from", 0, VW_OPT_CHOICE, W(color_from), "SOURCE",
     "tint and mix: photos (fitted to the dataset's training photos; the Gaussians' without a dataset) or splat "
     "(the Gaussians' colours)",
     .choices = "photos|splat"},
    {"flatten", 0, VW_OPT_FLOAT, W(flatten), "F",
     "tint and mix: take this share of the contrast out of the vegetables' light and dark (0: all of it kept, 1: "
     "each vegetable flat in its colour)",
     0, 1, NULL, 0},
    {"threads", 0, VW_OPT_INT, W(threads), "N", "threads (0: all cores)", 0, 1024, NULL, 0},
    {"keep-hidden", 0, VW_OPT_FLAG, W(keep_hidden), NULL,
     "keep the Gaussians no camera of the dataset shows (default: they are dropped)", 0, 0, NULL, 0},
};
_Static_assert(sizeof vw_run_world_opts / sizeof vw_run_world_opts[0] == VW_RUN_WORLD_N_OPTS, "world options");

/* --crop and --obox into the selection options. */
static vw_status selection_options(vw_select_options *so, const vw_run_world_options *o, vw_error *err) {
    memset(so, 0, sizeof *so);
    so->opacity_min = o->opacity_min;
    so->size_min = o->size_min, so->size_max = o->size_max;
    so->max_instances = o->max_instances;
    so->isolate = o->isolate, so->isolate_radius = o->isolate_radius;
    so->keep_hidden = o->keep_hidden;
    float b[9];
    if (o->crop) {
        if (vw_csv_parse_floats(b, 6, o->crop, NULL) != 0)
            return vw_error_set(err, VW_ERR_ARG, NULL, "--crop wants six numbers x0,y0,z0,x1,y1,z1, got \"%s\"",
                                o->crop);
        so->has_crop = 1;
        memcpy(so->crop_lo, b, 3 * sizeof *b), memcpy(so->crop_hi, b + 3, 3 * sizeof *b);
    }
    if (o->obox) {
        if (vw_csv_parse_floats(b, 9, o->obox, NULL) != 0 || !(b[6] > 0 && b[7] > 0 && b[8] > 0))
            return vw_error_set(err, VW_ERR_ARG, NULL,
                                "--obox wants nine numbers cx,cy,cz,rx,ry,rz,hx,hy,hz (half sizes > 0), got \"%s\"",
                                o->obox);
        so->has_obox = 1;
        memcpy(so->obox_center, b, 3 * sizeof *b);
        vw_mat3_from_euler_deg(so->obox_rot, b + 3);
        memcpy(so->obox_half, b + 6, 3 * sizeof *b);
    }
    return VW_OK;
}

/* INPUT's splat: the file, or a run folder's splat.ply (veggify's veggie.ply); a folder that is no
 * (finished) run says so. */
static vw_status read_input(vw_run_world *w, const char *input, vw_error *err) {
    static const char *const names[] = {"splat.ply", "veggie.ply"};
    if (!vw_path_is_dir(input)) {
        snprintf(w->input, sizeof w->input, "%s", input);
        if (!vw_path_is_file(input))
            return vw_error_set(err, VW_ERR_IO, input,
                                "no such file (expected a veggie splat .ply, or a run folder with splat.ply)");
        return vw_splat_read(&w->splat, w->input, err);
    }
    for (int i = 0; i < 2; i++) {
        vw_status s = vw_path_join(w->input, sizeof w->input, input, names[i], err);
        if (s != VW_OK) return s;
        if (vw_path_is_file(w->input)) return vw_splat_read(&w->splat, w->input, err);
    }
    if (vw_run_state_of(input) == VW_RUN_STARTED)
        return vw_error_set(err, VW_ERR_IO, input,
                            "the run has no splat.ply yet: its training stopped before the end (go on with veggie "
                            "train DATA --resume %s)",
                            input);
    vw_status s = vw_run_check(input, err);
    return s != VW_OK ? s : vw_error_set(err, VW_ERR_IO, input, "no splat.ply (%s)", VW_RUN_FOLDER_HOLDS);
}

/* Vegetables for a splat without them, by shape with the default options (as `veggie veggify`). */
static vw_status assign_by_shape(vw_splat *sp, const vw_catalog *c, vw_pool *pool, vw_error *err) {
    vw_veggie_options vo;
    vw_veggie_options_default(&vo);
    vw_assignment_free(&sp->assign); /* a splat may carry a permutation without a vegetable */
    vw_status s = vw_assignment_reserve(&sp->assign, 1, err);
    return s == VW_OK ? vw_veggie_assign_once(&sp->assign, NULL, NULL, &sp->g, c, &vo, pool, err) : s;
}

/* The dataset's cameras (NULL and 0 without one). */
static vw_status scene_cameras(vw_camera **cams, const vw_run_world *w, vw_error *err) {
    const vw_scene *sc = vw__run_world_scene(w);
    *cams = NULL;
    if (!w->has_scene || sc->n_views == 0) return VW_OK;
    *cams = malloc((size_t)sc->n_views * sizeof **cams);
    if (!*cams) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d cameras", sc->n_views);
    for (int i = 0; i < sc->n_views; i++)
        (*cams)[i] = sc->views[i].cam;
    return VW_OK;
}

/* Every view of a is one of b's (the same name and size): a is b, or a split or subset of it. */
static int views_among(const vw_scene *a, const vw_scene *b) {
    for (int i = 0; i < a->n_views; i++) {
        const vw_view *x = &a->views[i];
        int found = 0;
        for (int j = 0; j < b->n_views && !found; j++) {
            const vw_view *y = &b->views[j];
            found = strcmp(x->name ? x->name : "", y->name ? y->name : "") == 0 && x->cam.width == y->cam.width &&
                    x->cam.height == y->cam.height;
        }
        if (!found) return 0;
    }
    return 1;
}

/* The run's held-out rule and background (the defaults when the input is no run). */
static void run_extras(vw_run_world *w, const cJSON *opts) {
    const cJSON *h = opts ? cJSON_GetObjectItemCaseSensitive(opts, "holdout-every") : NULL;
    const cJSON *b = opts ? cJSON_GetObjectItemCaseSensitive(opts, "background") : NULL;
    w->run_holdout_every = cJSON_IsNumber(h) ? h->valueint : 0;
    for (int k = 0; k < 3; k++)
        w->run_background[k] =
            cJSON_IsArray(b) && cJSON_GetArraySize(b) == 3 ? (float)cJSON_GetArrayItem(b, k)->valuedouble : 1.0f;
}

/* The dataset of a world: --data, else the one the run (input) was trained on. A --data given for
 * a run must hold the run's views (else it would be evaluated against other photos); when the
 * run's dataset has moved away, the given one is taken as it is. A split of the run's dataset
 * (its transforms_test.json, say) is among its views. */
static vw_status find_data(vw_run_world *w, const char *input, const vw_run_world_options *o, FILE *log,
                           vw_error *err) {
    vw_run_config rc;
    const char *run = vw_path_is_dir(input) ? input : o->run; /* o->run: the run a splat file is of */
    int is_run = run && vw_path_is_dir(run) && vw_run_config_read(&rc, run, NULL) == VW_OK;
    vw_status s = VW_OK;
    const char *run_data = is_run ? rc.data : NULL;
    const cJSON *ds = is_run ? cJSON_GetObjectItemCaseSensitive(rc.options, "downscale") : NULL;
    w->run_downscale = cJSON_IsNumber(ds) && ds->valueint > 0 ? ds->valueint : is_run ? 1 : 0;
    run_extras(w, is_run ? rc.options : NULL);
    if (o->data)
        snprintf(w->data_path, sizeof w->data_path, "%s", o->data);
    else if (run_data && !vw_path_is_dir(run_data) && !vw_path_is_file(run_data)) {
        if (log) fprintf(log, "note: the run's dataset %s is not there (moved?): no cameras (--data DATA)\n", run_data);
    } else if (run_data)
        snprintf(w->data_path, sizeof w->data_path, "%s", run_data);
    w->data = w->data_path[0] ? w->data_path : NULL;
    if (w->data) s = vw_scene_load(&w->scene, w->data, NULL, err);
    w->has_scene = w->data && s == VW_OK;
    if (s == VW_OK && o->data && run_data && strcmp(o->data, run_data) != 0 &&
        (vw_path_is_dir(run_data) || vw_path_is_file(run_data))) {
        vw_scene theirs;
        if (vw_scene_load(&theirs, run_data, NULL, NULL) == VW_OK) {
            if (!views_among(&w->scene, &theirs))
                s = vw_error_set(err, VW_ERR_ARG, o->data,
                                 "its views are not among the %d the run %s was trained on (%s, in its config.json): "
                                 "other photos; leave --data out to use the run's",
                                 theirs.n_views, run, run_data);
            if (s == VW_OK) { /* a split of the run's: the world is still made from all of it */
                w->run_scene = theirs, w->has_run_scene = 1;
                snprintf(w->run_data_path, sizeof w->run_data_path, "%s", run_data);
            } else
                vw_scene_free(&theirs);
        }
    }
    if (s == VW_OK && !o->data && w->data && log) fprintf(log, "dataset: %s (the run's, from config.json)\n", w->data);
    if (is_run) vw_run_config_free(&rc);
    return s;
}

/* The pantry of a world: --assets, else the one the run (input, or the run a splat file is of) was trained with (its
 * splat's vegetable indices point into it), else the built-in one. *reassign: --assets names another pantry than the
 * run's, so the indices mean nothing in it. */
static vw_status open_catalog(vw_run_world *w, int *reassign, const char *input, const vw_run_world_options *o,
                              FILE *log, vw_error *err) {
    const char *run = vw_path_is_dir(input) ? input : o->run; /* o->run: the run a splat file is of */
    char spec[VW_PATH_MAX] = "";
    /* with --assets given, a config.json whose pantry cannot be read only means its indices
     * cannot be trusted: the vegetables are chosen again */
    vw_status s = vw_run_assets(spec, sizeof spec, run, o->assets ? NULL : err);
    int unknown = s != VW_OK;
    if (unknown) s = o->assets ? VW_OK : s, spec[0] = 0;
    int is_run = run && vw_path_is_dir(run) && vw_run_state_of(run) >= VW_RUN_STARTED;
    *reassign =
        s == VW_OK && o->assets && is_run && w->splat.assign.veggie && (unknown || !vw_assets_same(spec, o->assets));
    if (s == VW_OK) s = vw_catalog_open(&w->catalog, o->assets ? o->assets : spec[0] ? spec : NULL, err);
    if (s == VW_OK && !o->assets && spec[0] && log)
        fprintf(log, "vegetables: %s (the run's, from config.json)\n", spec);
    if (s == VW_OK && *reassign && log)
        fprintf(log,
                "note: %s was trained with the pantry %s: choosing its vegetables again by shape from %s (as "
                "veggie veggify does)\n",
                run,
                unknown   ? "(unreadable in its config.json)"
                : spec[0] ? spec
                          : "builtin",
                o->assets);
    return s;
}

/* The splat, the catalog, the dataset, the vegetables. */
static vw_status load_inputs(vw_run_world *w, const char *input, const vw_run_world_options *o, vw_pool *pool,
                             FILE *log, vw_error *err) {
    int reassign = 0;
    vw_status s = read_input(w, input, err);
    if (s == VW_OK) s = open_catalog(w, &reassign, input, o, log, err);
    if (s == VW_OK) s = find_data(w, input, o, log, err);
    if (s == VW_OK && !w->has_scene && o->isolate && log) {
        fprintf(log, "note: --isolate without --data: no cameras, so only floaters are removed\n");
    }
    if (s != VW_OK || reassign) return s == VW_OK ? assign_by_shape(&w->splat, &w->catalog, pool, err) : s;
    if (w->splat.assign.veggie) return VW_OK;
    /* A plain 3DGS splat: assign vegetables by shape now, as `veggie veggify` would. */
    if (log)
        fprintf(log, "note: %s has no veggie field: assigning vegetables by shape (veggie veggify does the same)\n",
                w->input);
    return assign_by_shape(&w->splat, &w->catalog, pool, err);
}

/* The cameras of the dataset's training views (all of them when it holds none out), for what is
 * chosen from the views: the held-out ones are left to judge it. */
static vw_status training_cameras(vw_camera **cams, int *n, const vw_run_world *w, vw_error *err) {
    vw_scene sc = *vw__run_world_scene(w);
    vw_scene_options so = {.holdout_every = w->run_holdout_every};
    *n = 0;
    *cams = malloc((size_t)(sc.n_views > 0 ? sc.n_views : 1) * sizeof **cams);
    if (!*cams) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d cameras", sc.n_views);
    vw_view *views = malloc((size_t)(sc.n_views > 0 ? sc.n_views : 1) * sizeof *views);
    if (!views) {
        free(*cams);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d views", sc.n_views);
    }
    memcpy(views, sc.views, (size_t)sc.n_views * sizeof *views);
    sc.views = views; /* the split the run trained with, on a copy */
    vw_scene_apply_holdout(&sc, &so);
    for (int pass = 0; pass < 2 && *n == 0; pass++)
        for (int i = 0; i < sc.n_views; i++)
            if (pass == 1 || sc.views[i].split == VW_SPLIT_TRAIN) (*cams)[(*n)++] = sc.views[i].cam;
    free(views);
    return VW_OK;
}

/* What the colour modes read while the world is built: the catalog's K per vegetable (its
 * colours rewritten once), the light, and the training photos when the fit or the choice of k
 * needs them. */
typedef struct colour_inputs {
    float *pattern_k;
    vw_light light;
    vw_dataset photos;
    int has_photos;
} colour_inputs;

/* k chosen by likeness (render/auto_k.h) on the run's training photos; *done 0 when there are
 * fewer than two of them or none of the judged ones shows the subject. */
static vw_status likeness_k(int *done, vw_run_world *w, const vw_world_source *src, const vw_run_world_options *o,
                            const colour_inputs *ci, vw_pool *pool, FILE *log, vw_error *err) {
    const vw_dataset *d = &ci->photos;
    int nv = d->scene.n_views;
    vw_camera *cams = malloc((size_t)(nv > 0 ? nv : 1) * sizeof *cams);
    vw_image *photos = malloc((size_t)(nv > 0 ? nv : 1) * sizeof *photos);
    *done = 0;
    if (!cams || !photos) {
        free(cams), free(photos);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d views", nv);
    }
    vw_likeness_input in = {.cams = cams,
                            .photos = photos,
                            .n = vw_dataset_training_views(cams, photos, d),
                            .pattern_k = ci->pattern_k,
                            .color = &w->color,
                            .light = ci->light,
                            .fit = o->color_from == VW_RUN_COLOR_FROM_PHOTOS};
    memcpy(in.up, w->up, sizeof in.up);
    memcpy(in.background, w->run_background, sizeof in.background);
    vw_auto_k_options ko;
    vw_auto_k_defaults(&ko);
    ko.mode = (vw_scale_mode)o->scale_mode;
    ko.max_px = 0; /* the likeness rule's own view size */
    double psnr = 0;
    float k = 0;
    vw_status s = in.n >= 2 ? vw_auto_k_likeness(&k, &psnr, src, &in, &ko, pool, err) : VW_OK;
    *done = s == VW_OK && k > 0;
    if (*done) w->k = k;
    if (*done && log) {
        int m = in.n < VW_LIKENESS_VIEWS ? in.n : VW_LIKENESS_VIEWS;
        char from[64] = " in the Gaussians' colours";
        if (in.fit) snprintf(from, sizeof from, ", its colours fitted on %d others", m - m / 2);
        fprintf(log,
                "automatic k: %.3f (subject PSNR %.2f dB on %d training views%s), as under --color tint and mix with "
                "a dataset (--k K sets one)\n",
                (double)w->k, psnr, m / 2, from);
    }
    free(cams), free(photos);
    return s;
}

/* k given; or chosen by likeness under tint and mix with a dataset; or, under --auto-k (and when
 * too few photos are there for likeness), so the vegetables' coverage matches the splat's alpha. */
static vw_status choose_k(vw_run_world *w, const vw_world_source *src, const vw_run_world_options *o,
                          const colour_inputs *ci, vw_pool *pool, FILE *log, vw_error *err) {
    w->k = o->k > 0 ? o->k : VW_K_DEFAULT;
    /* tint and mix are for likeness: with cameras and no k given, k is chosen for it */
    int likeness = w->color.mode != VW_COLOR_OWN && o->k == 0 && w->has_scene && vw__run_world_scene(w)->n_views > 0;
    if (!o->auto_k && !likeness) return VW_OK;
    if (!w->has_scene || vw__run_world_scene(w)->n_views == 0)
        return vw_error_set(err, VW_ERR_ARG, NULL,
                            "--auto-k needs --data DATA (it compares with the splat's alpha on the dataset's views)");
    if (src->n_keep == 0) return VW_OK;
    int done = 0;
    vw_status s = !o->auto_k && ci->has_photos ? likeness_k(&done, w, src, o, ci, pool, log, err) : VW_OK;
    if (s != VW_OK || done) return s;
    const char *why =
        o->auto_k ? ""
        : ci->has_photos
            ? ", as under --color tint and mix with a dataset (--k K sets one): too few training views (or none "
              "showing the subject) to choose it by likeness"
            : ", as under --color tint and mix with a dataset (--k K sets one): no training photos to choose "
              "it by likeness";
    vw_camera *cams;
    int n_cams;
    if ((s = training_cameras(&cams, &n_cams, w, err)) != VW_OK) return s;
    double mis = 0;
    vw_auto_k_options ko;
    vw_auto_k_defaults(&ko);
    ko.mode = (vw_scale_mode)o->scale_mode;
    s = vw_auto_k(&w->k, &mis, src, cams, n_cams, &ko, pool, err);
    free(cams);
    if (s == VW_OK && log)
        fprintf(log, "automatic k: %.3f (mean |coverage - alpha| %.4f on the dataset's views)%s\n", (double)w->k, mis,
                why);
    return s;
}

static void log_isolation(FILE *log, const vw_run_world *w) {
    const vw_select_stats *t = &w->sel;
    fprintf(log,
            "  isolation dropped: %d seen by under half the views, %d outside the subject's sphere, "
            "%d on or behind the background plane, %d in separate pieces (small, or off the views' centres), %d "
            "floaters, %d too large for the "
            "subject\n",
            t->iso.n_unseen, t->iso.n_region, t->iso.n_background, t->iso.n_pieces, t->iso.n_outlier, t->n_giant);
    if (t->iso.radius > 0)
        fprintf(log, "  isolation: centre (%.3f, %.3f, %.3f) from %d central surface hits, radius %.3f%s\n",
                (double)t->iso.center[0], (double)t->iso.center[1], (double)t->iso.center[2], t->iso.n_hits,
                (double)t->iso.radius, t->iso.has_plane ? "" : ", no background plane");
    else if (w->has_scene)
        fprintf(log,
                "  isolation: only %d surface hits in the views' centres, too few for the subject's extent: "
                "no sphere, no plane (--isolate-radius R sets one about the cameras' look-at point)\n",
                t->iso.n_hits);
    if (t->iso.has_plane)
        fprintf(log, "  isolation: background plane %.3f x + %.3f y + %.3f z + %.3f = 0\n", (double)t->iso.plane[0],
                (double)t->iso.plane[1], (double)t->iso.plane[2], (double)t->iso.plane[3]);
}

static void log_summary(FILE *log, const vw_run_world *w, const vw_run_world_options *o, int skipped) {
    const vw_select_stats *t = &w->sel;
    fprintf(log, "%s: %d Gaussians -> %d instances of %d vegetables (k %.2f, %s scale, mean distortion %.2f)\n",
            w->input, t->n_in, w->world.n, w->catalog.n, (double)w->k, vw_scale_mode_name[o->scale_mode],
            w->world.mean_distortion);
    fprintf(log,
            "  dropped: %d no vegetable, %d hidden from every camera, %d opacity < %.3g, %d crop, %d size, %d over "
            "budget, %d non-finite\n",
            t->n_no_veggie, t->n_hidden, t->n_opacity, (double)o->opacity_min, t->n_crop, t->n_size, t->n_budget,
            skipped);
    fprintf(log, "  up: (%.3f, %.3f, %.3f) from the %s", (double)w->up[0], (double)w->up[1], (double)w->up[2],
            vw_up_source_name[w->up_from]);
    if (w->up_from == VW_UP_SUPPORT)
        fprintf(log, " (the cameras' mean up is %.1f degrees off)", (double)w->camera_tilt_deg);
    fprintf(log, "\n");
    if (o->isolate) log_isolation(log, w);
}

/* Up from the isolation's plane when it is a support, else the cameras (world/upright.h). */
static void choose_up(vw_run_world *w, const vw_camera *cams, int n_cams) {
    const vw_isolate_stats *iso = &w->sel.iso;
    w->up_from = vw_choose_up(w->up, NULL, iso->has_plane, iso->plane, cams, n_cams);
    float cam_up[3];
    if (n_cams > 0 && vw_choose_up(cam_up, NULL, 0, NULL, cams, n_cams) == VW_UP_CAMERAS) {
        float d = w->up[0] * cam_up[0] + w->up[1] * cam_up[1] + w->up[2] * cam_up[2];
        w->camera_tilt_deg = acosf(d > 1 ? 1 : d < -1 ? -1 : d) * 180.0f / (float)M_PI;
    }
}

/* Selection, k and placement, once the inputs are loaded. */
static vw_status place(vw_run_world *w, const vw_select_options *so, const vw_run_world_options *o,
                       const colour_inputs *ci, vw_pool *pool, FILE *log, vw_error *err) {
    const vw_gaussians *g = &w->splat.g;
    int *keep = malloc((size_t)(g->n > 0 ? g->n : 1) * sizeof *keep), n_keep = 0;
    vw_camera *cams = NULL;
    vw_status s = keep ? scene_cameras(&cams, w, err) : vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory");
    int n_cams = cams ? vw__run_world_scene(w)->n_views : 0;
    if (s == VW_OK) s = vw_select(keep, &n_keep, &w->sel, g, &w->splat.assign, cams, n_cams, so, err);
    if (s == VW_OK) choose_up(w, cams, n_cams);
    free(cams);
    const vw_world_source src = {g, &w->splat.assign, keep, n_keep, &w->catalog};
    if (s == VW_OK) s = choose_k(w, &src, o, ci, pool, log, err);
    vw_build_options bo = {w->k, (vw_scale_mode)o->scale_mode};
    int skipped = 0;
    if (s == VW_OK) {
        s = vw_world_build(&w->world, &skipped, &src, &bo, err);
        if (s != VW_OK) vw_error_prefix(err, w->input);
    }
    w->keep = keep, w->n_keep = n_keep;
    if (s != VW_OK) return s;
    if (log) log_summary(log, w, o, skipped);
    if (w->world.n == 0)
        return vw_error_set(err, VW_ERR_VALUE, w->input, "no Gaussian is left after selection (see the counts above)");
    return VW_OK;
}

/* The colour inputs: K rewritten into the catalog, the light, and the training photos when the
 * fit or a likeness k reads them. */
static vw_status colour_prepare(colour_inputs *ci, vw_run_world *w, const vw_run_world_options *o, vw_pool *pool,
                                FILE *log, vw_error *err) {
    memset(ci, 0, sizeof *ci);
    int scene_colors = w->color.mode != VW_COLOR_OWN;
    ci->light = o->light == VW_RUN_LIGHT_CAPTURE || (o->light == VW_RUN_LIGHT_AUTO && scene_colors) ? VW_LIGHT_CAPTURE
                                                                                                    : VW_LIGHT_SUN;
    ci->pattern_k = malloc((size_t)(w->catalog.n > 0 ? w->catalog.n : 1) * sizeof *ci->pattern_k);
    if (!ci->pattern_k) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d vegetables", w->catalog.n);
    vw_color_catalog(ci->pattern_k, &w->catalog, &w->color);
    int fit = o->color_from == VW_RUN_COLOR_FROM_PHOTOS, likeness_k = o->k == 0 && !o->auto_k;
    if (!scene_colors || !w->has_scene || !(fit || likeness_k)) return VW_OK;
    vw_error e;
    vw_status s = vw__run_world_photos(&ci->photos, w, pool, &e);
    ci->has_photos = s == VW_OK;
    if (s == VW_OK || fit) {
        if (s != VW_OK && err) *err = e;
        return s;
    }
    /* only the choice of k wanted them (--color-from splat): the coverage rule stands in */
    if (log) fprintf(log, "note: no training photos for the choice of k by likeness (%s)\n", e.msg);
    return VW_OK;
}

static void colour_free(colour_inputs *ci) {
    free(ci->pattern_k);
    if (ci->has_photos) vw_dataset_free(&ci->photos);
}

vw_status vw_run_world_build(vw_run_world *w, const char *input, const vw_run_world_options *o, vw_pool *pool,
                             FILE *log, vw_error *err) {
    memset(w, 0, sizeof *w);
    w->up[2] = 1;
    vw_select_options so;
    colour_inputs ci;
    memset(&ci, 0, sizeof ci);
    vw_status s = selection_options(&so, o, err);
    if (s == VW_OK) s = vw_color_parse(&w->color, o->color, err);
    w->color.flatten = w->color.mode == VW_COLOR_OWN ? 0 : o->flatten;
    vw_color_name(w->color_name, &w->color);
    if (s == VW_OK) s = load_inputs(w, input, o, pool, log, err);
    if (s == VW_OK) s = colour_prepare(&ci, w, o, pool, log, err);
    if (s == VW_OK) s = place(w, &so, o, &ci, pool, log, err);
    if (s == VW_OK) s = vw_world_tint(&w->world, ci.pattern_k, &w->color, err);
    int scene_colors = w->color.mode != VW_COLOR_OWN;
    w->world.light = ci.light;
    if (s == VW_OK && scene_colors && o->color_from == VW_RUN_COLOR_FROM_PHOTOS && ci.has_photos)
        s = vw__run_world_fit_colors(w, &ci.photos, pool, log, err);
    if (s == VW_OK && log && scene_colors)
        fprintf(log, "  colour: %s (each vegetable's light and dark%s on %s, %.0f %%), light: %s\n", w->color_name,
                w->color.flatten > 0 ? ", its contrast cut" : "",
                w->fitted ? "the colour the photos show it in" : "its Gaussian's colour",
                100.0 * (double)w->color.weight, vw_light_name[w->world.light]);
    if (s == VW_OK && log && w->color.flatten > 0)
        fprintf(log, "  flatten %g: the luminance ratio to the power %g\n", (double)w->color.flatten,
                1.0 - (double)w->color.flatten);
    colour_free(&ci);
    return s;
}

vw_status vw_run_world_subject(vw_gaussians *sub, const vw_run_world *w, vw_error *err) {
    memset(sub, 0, sizeof *sub); /* an output: vw_gaussians_copy would take whatever it held for a block */
    vw_status s = vw_gaussians_copy(sub, &w->splat.g, err);
    return s == VW_OK ? vw_gaussians_remap(sub, w->keep, w->n_keep, err) : s;
}

void vw_run_world_free(vw_run_world *w) {
    free(w->keep);
    vw_world_free(&w->world);
    vw_splat_free(&w->splat);
    vw_catalog_free(&w->catalog);
    if (w->has_scene) vw_scene_free(&w->scene);
    if (w->has_run_scene) vw_scene_free(&w->run_scene);
    memset(w, 0, sizeof *w);
}
