/* cmd_train.c: `veggie train DATA -o RUN`: load a posed scene, train a splat with the veggie
 * regularizer, write RUN/{config.json, metrics.csv, checkpoint.bin, splat.ply, eval.json, eval/}.
 *
 * config.json holds every option by its command-line name with its resolved value. `--resume RUN`
 * reads RUN/config.json first as the defaults (options given on the command line still win), then
 * RUN/checkpoint.bin, and goes on from the saved step.
 */
#include <cJSON.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <dirent.h>
#include <errno.h>
#include <sys/resource.h>
#include <unistd.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/fileio.h"
#include "core/progress.h"
#include "core/sort.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/ply_points.h"
#include "data/splat_ply.h"
#include "report/run_report.h"
#include "train/dataset.h"
#include "train/eval.h"
#include "train/init.h"
#include "train/memory.h"
#include "train/train.h"
#include "veggie/catalog.h"
#include "veggie/regularizer.h"
#include "world/world.h"
#include "world/isolate.h"

/* Random init: a cube around the point the cameras look at, of half-side this times their median
 * distance to it (3DGS's cube of half-side 1.3 for NeRF-synthetic cameras 4.03 away). A cube around
 * the cameras themselves (the earlier rule) filled the lego's views with floaters near the lens. */
#define INIT_BOX_FRACTION 0.32
/* A point cloud the dataset does not name but ships beside it (instant-ngp's fox, COLMAP exports) */
#define INIT_POINTS_BESIDE "points3D.ply"

static volatile sig_atomic_t g_interrupt;
static void on_signal(int sig) {
    (void)sig;
    g_interrupt = 1;
}

typedef struct train_cli {
    const char *output, *init_points, *resume, *assets, *max_memory;
    int iterations, downscale, threads, seed, init_random, holdout_every;
    float background[3];
    int sh_degree, sh_degree_every;
    float ssim_lambda;
    int lr_means_steps;
    float lr_means, lr_means_final, lr_scales, lr_quats, lr_opacity, lr_sh_dc, lr_sh_rest;
    int densify_from, densify_until, densify_every, reset_every, prune_screen_until, max_gaussians, split_count;
    float densify_grad, densify_size, split_scale_div, prune_opacity, reset_opacity, prune_world, prune_screen;
    int no_veggie, veggie_start, veggie_dropout;
    float veggie_weight, veggie_rho, veggie_color_weight, veggie_tolerance;
    int checkpoint_every, eval_every, metrics_every, stop_after, no_eval_images, inject_nan_at;
} train_cli;

static void cli_defaults(train_cli *c) {
    memset(c, 0, sizeof *c);
    vw_train_options o = {0};
    vw_train_options_resolve(&o);
    c->iterations = o.iterations;
    c->downscale = 1;
    c->init_random = VW_TRAIN_RANDOM_POINTS;
    c->holdout_every = 8;
    c->sh_degree = o.sh_degree;
    c->sh_degree_every = 0; /* 0: resolved from --iterations (1000, or a thirtieth of a shorter run) */
    c->ssim_lambda = o.ssim_lambda;
    c->lr_means = o.lr[VW_G_MEANS];
    c->lr_means_final = o.lr_means_final;
    c->lr_scales = o.lr[VW_G_LOG_SCALES];
    c->lr_quats = o.lr[VW_G_QUATS];
    c->lr_opacity = o.lr[VW_G_OPACITY];
    c->lr_sh_dc = o.lr[VW_G_SH_DC];
    c->lr_sh_rest = o.lr[VW_G_SH_REST];
    const vw_densify_options *d = &o.densify;
    c->densify_from = 0;  /* 0: resolved from --iterations (500, or a fifth of a shorter run) */
    c->densify_until = 0; /* 0: resolved from --iterations (half the run, at most 15000) */
    c->densify_every = d->refine_every;
    c->reset_every = d->reset_every;
    c->prune_screen_until = d->stop_screen_size_at;
    c->max_gaussians = d->max_gaussians;
    c->split_count = d->n_split;
    c->densify_grad = d->grad_threshold;
    c->densify_size = d->size_threshold;
    c->split_scale_div = d->split_scale_div;
    c->prune_opacity = d->prune_opacity;
    c->reset_opacity = d->reset_opacity;
    c->prune_world = d->prune_world_scale;
    c->prune_screen = d->prune_screen_size;
    c->veggie_start = o.veggie.start_step;
    c->veggie_dropout = (int)o.veggie.dropout;
    c->veggie_weight = o.veggie.lambda;
    c->veggie_rho = o.veggie.rho;
    c->veggie_color_weight = o.veggie.color_weight;
    c->veggie_tolerance = o.veggie.tolerance;
    c->checkpoint_every = o.checkpoint_every;
    c->metrics_every = o.metrics_every;
}

#define OPT(name, s, type, field, meta, help, lo, hi)                                                                  \
    { name, s, type, &c->field, meta, help, lo, hi, NULL }

static int build_table(vw_opt *t, train_cli *c) {
    const vw_opt opts[] = {
        OPT("output", 'o', VW_OPT_STRING, output, "RUN", "run folder to write (required unless --resume)", 0, 0),
        OPT("resume", 0, VW_OPT_STRING, resume, "RUN", "go on from RUN/checkpoint.bin with RUN/config.json's options",
            0, 0),
        OPT("iterations", 'n', VW_OPT_INT, iterations, "N", "training steps (default 30000)", 1, 1e8),
        OPT("downscale", 0, VW_OPT_INT, downscale, "F", "divide the images' size by F (1, 2, 4, 8 ...)", 1, 64),
        OPT("threads", 'j', VW_OPT_INT, threads, "N", "threads (0: every online CPU)", 0, 256),
        OPT("seed", 0, VW_OPT_INT, seed, "N", "random seed (views, splits, random init)", 0, 2147483647),
        {"background", 0, VW_OPT_FLOAT3, c->background, "R,G,B", "background colour in [0,1] (default 0,0,0)", 0, 1,
         NULL},
        OPT("holdout-every", 0, VW_OPT_INT, holdout_every, "N",
            "hold out every Nth image when the data names no split (-1: none)", -1, 1e6),
        OPT("init-points", 0, VW_OPT_STRING, init_points, "PLY", "start from this point cloud instead of the dataset's",
            0, 0),
        OPT("init-random", 0, VW_OPT_INT, init_random, "N",
            "random points when there is no point cloud (default 100000)", 1, 1e8),
        OPT("max-gaussians", 0, VW_OPT_INT, max_gaussians, "N", "hard cap on the Gaussian count", 1, 2e8),
        OPT("max-memory", 0, VW_OPT_STRING, max_memory, "SIZE",
            "memory limit (2G, 512M): caps the Gaussian count, refuses images that do not fit", 0, 0),
        OPT("sh-degree", 0, VW_OPT_INT, sh_degree, "D", "largest SH degree (0..3)", 0, 3),
        OPT("sh-degree-every", 0, VW_OPT_INT, sh_degree_every, "N",
            "raise the SH degree every N steps (1000, or a thirtieth of a shorter run)", 0, 1e8),
        OPT("ssim-lambda", 0, VW_OPT_FLOAT, ssim_lambda, "W", "weight of 1-SSIM in the loss (0.2)", 0, 1),
        OPT("lr-means", 0, VW_OPT_FLOAT, lr_means, "LR", "means' initial rate, times the scene extent (1.6e-4)", 0, 10),
        OPT("lr-means-final", 0, VW_OPT_FLOAT, lr_means_final, "LR", "means' final rate, times the extent (1.6e-6)", 0,
            10),
        OPT("lr-means-steps", 0, VW_OPT_INT, lr_means_steps, "N",
            "steps of the means' decay (the run's length, at least 30000)", 0, 1e8),
        OPT("lr-scales", 0, VW_OPT_FLOAT, lr_scales, "LR", "log-scales' rate (0.005)", 0, 10),
        OPT("lr-quats", 0, VW_OPT_FLOAT, lr_quats, "LR", "quaternions' rate (0.001)", 0, 10),
        OPT("lr-opacity", 0, VW_OPT_FLOAT, lr_opacity, "LR", "opacity logits' rate (0.05)", 0, 10),
        OPT("lr-sh-dc", 0, VW_OPT_FLOAT, lr_sh_dc, "LR", "SH degree-0 rate (0.0025)", 0, 10),
        OPT("lr-sh-rest", 0, VW_OPT_FLOAT, lr_sh_rest, "LR", "higher SH rate (0.000125)", 0, 10),
        OPT("densify-from", 0, VW_OPT_INT, densify_from, "STEP",
            "first refinement after this step (500, or a fifth of a shorter run)", 0, 1e8),
        OPT("densify-until", 0, VW_OPT_INT, densify_until, "STEP",
            "last refinement step (half the iterations, at most 15000; -1: never densify)", -1, 1e8),
        OPT("densify-every", 0, VW_OPT_INT, densify_every, "N", "steps between refinements (100)", 1, 1e8),
        OPT("densify-grad", 0, VW_OPT_FLOAT, densify_grad, "G", "mean screen-space gradient threshold (0.0002)", 0, 1),
        OPT("densify-size", 0, VW_OPT_FLOAT, densify_size, "F", "clone at or below F x extent, split above (0.01)", 0,
            10),
        OPT("split-count", 0, VW_OPT_INT, split_count, "N", "samples a split Gaussian becomes (2)", 2, 16),
        OPT("split-scale-div", 0, VW_OPT_FLOAT, split_scale_div, "F", "split samples' scales divided by F (1.6)", 1,
            100),
        OPT("prune-opacity", 0, VW_OPT_FLOAT, prune_opacity, "A", "prune below this opacity (0.1; -1: off)", -1, 1),
        OPT("reset-opacity-every", 0, VW_OPT_INT, reset_every, "N",
            "reset opacities every N steps while refining (3000; -1: off)", -1, 1e8),
        OPT("reset-opacity", 0, VW_OPT_FLOAT, reset_opacity, "A", "the opacity a reset clamps to (0.2)", 0.001, 0.999),
        OPT("prune-world-scale", 0, VW_OPT_FLOAT, prune_world, "F", "prune larger than F x extent (0.5; -1: off)", -1,
            100),
        OPT("prune-screen-size", 0, VW_OPT_FLOAT, prune_screen, "F", "prune wider than F x image size (0.15; -1: off)",
            -1, 100),
        OPT("prune-screen-until", 0, VW_OPT_INT, prune_screen_until, "STEP", "screen-size pruning stops here (4000)", 1,
            1e8),
        OPT("no-veggie", 0, VW_OPT_FLAG, no_veggie, NULL, "train without the veggie regularizer", 0, 0),
        OPT("veggie-weight", 0, VW_OPT_FLOAT, veggie_weight, "L", "veggie regularizer weight lambda", 0, 1e6),
        OPT("veggie-start", 0, VW_OPT_INT, veggie_start, "STEP", "first step with the regularizer (paper: 100)", 0,
            1e8),
        OPT("veggie-rho", 0, VW_OPT_FLOAT, veggie_rho, "R", "dropout cap on one vegetable's share (1/6)", 0.001, 1),
        {"veggie-dropout", 0, VW_OPT_CHOICE, &c->veggie_dropout, "RULE", "veggie dropout rule", 0, 0,
         "repeated|single|none"},
        OPT("veggie-color-weight", 0, VW_OPT_FLOAT, veggie_color_weight, "W",
            "colour-aware assignment weight (0: shape only)", 0, 1e6),
        OPT("veggie-tolerance", 0, VW_OPT_FLOAT, veggie_tolerance, "D", "a Gaussian fits its vegetable when D <= this",
            0, 1e6),
        OPT("assets", 0, VW_OPT_STRING, assets, "DIR", "vegetable assets instead of the built-in catalog", 0, 0),
        OPT("checkpoint-every", 0, VW_OPT_INT, checkpoint_every, "N",
            "write RUN/checkpoint.bin every N steps (-1: only at the end)", -1, 1e8),
        OPT("eval-every", 0, VW_OPT_INT, eval_every, "N",
            "evaluate on the held-out views every N steps (0: at the end)", 0, 1e8),
        OPT("metrics-every", 0, VW_OPT_INT, metrics_every, "N", "a metrics.csv row every N steps (10)", 1, 1e8),
        OPT("stop-after", 0, VW_OPT_INT, stop_after, "N", "stop with a checkpoint after N steps (resume later)", 0,
            1e8),
        OPT("no-eval-images", 0, VW_OPT_FLAG, no_eval_images, NULL, "skip the RUN/eval/*.png side-by-sides", 0, 0),
        OPT("inject-nan-at", 0, VW_OPT_INT, inject_nan_at, "STEP",
            "testing aid: poison step STEP's gradient with a NaN (the step is skipped)", 0, 1e8),
    };
    int n = (int)(sizeof opts / sizeof opts[0]);
    memcpy(t, opts, sizeof opts);
    return n;
}

#define MAX_OPTS 64

/* config.json: every option under its command-line name. */
static cJSON *options_json(const vw_opt *t, int n) {
    cJSON *o = cJSON_CreateObject();
    for (int i = 0; i < n; i++) {
        const vw_opt *p = &t[i];
        switch (p->type) {
        case VW_OPT_FLAG:
        case VW_OPT_INT:
            cJSON_AddNumberToObject(o, p->name, *(int *)p->dest);
            break;
        case VW_OPT_FLOAT:
            cJSON_AddNumberToObject(o, p->name, *(float *)p->dest);
            break;
        case VW_OPT_STRING:
            if (*(const char **)p->dest)
                cJSON_AddStringToObject(o, p->name, *(const char **)p->dest);
            else
                cJSON_AddNullToObject(o, p->name);
            break;
        case VW_OPT_FLOAT3: {
            const float *f = p->dest;
            cJSON *a = cJSON_CreateArray();
            for (int k = 0; k < 3; k++)
                cJSON_AddItemToArray(a, cJSON_CreateNumber(f[k]));
            cJSON_AddItemToObject(o, p->name, a);
            break;
        }
        case VW_OPT_CHOICE: {
            int idx = *(int *)p->dest, k = 0;
            char buf[64] = "";
            for (const char *s = p->choices; *s; k++) {
                const char *bar = strchr(s, '|');
                size_t len = bar ? (size_t)(bar - s) : strlen(s);
                if (k == idx) snprintf(buf, sizeof buf, "%.*s", (int)len, s);
                if (!bar) break;
                s = bar + 1;
            }
            cJSON_AddStringToObject(o, p->name, buf);
            break;
        }
        }
    }
    return o;
}

/* Resume: the saved options become the defaults. Strings stay owned by `root` (kept alive). */
static int options_from_json(const vw_opt *t, int n, const cJSON *o, const char *path) {
    for (int i = 0; i < n; i++) {
        const vw_opt *p = &t[i];
        if (!strcmp(p->name, "resume") || !strcmp(p->name, "output") || !strcmp(p->name, "stop-after")) continue;
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, p->name);
        if (!v || cJSON_IsNull(v)) continue;
        int ok = 1;
        switch (p->type) {
        case VW_OPT_FLAG:
        case VW_OPT_INT:
            ok = cJSON_IsNumber(v);
            if (ok) *(int *)p->dest = v->valueint;
            break;
        case VW_OPT_FLOAT:
            ok = cJSON_IsNumber(v);
            if (ok) *(float *)p->dest = (float)v->valuedouble;
            break;
        case VW_OPT_STRING:
            ok = cJSON_IsString(v);
            if (ok) *(const char **)p->dest = v->valuestring;
            break;
        case VW_OPT_FLOAT3:
            ok = cJSON_IsArray(v) && cJSON_GetArraySize(v) == 3;
            for (int k = 0; ok && k < 3; k++) {
                const cJSON *e = cJSON_GetArrayItem(v, k);
                ok = cJSON_IsNumber(e);
                if (ok) ((float *)p->dest)[k] = (float)e->valuedouble;
            }
            break;
        case VW_OPT_CHOICE: {
            ok = cJSON_IsString(v);
            int k = 0, found = -1;
            for (const char *s = p->choices; ok && *s; k++) {
                const char *bar = strchr(s, '|');
                size_t len = bar ? (size_t)(bar - s) : strlen(s);
                if (strlen(v->valuestring) == len && !strncmp(s, v->valuestring, len)) found = k;
                if (!bar) break;
                s = bar + 1;
            }
            ok = found >= 0;
            if (ok) *(int *)p->dest = found;
            break;
        }
        }
        if (!ok) {
            fprintf(stderr, "veggie train: %s: option \"%s\" has a bad value\n", path, p->name);
            return -1;
        }
    }
    return 0;
}

static void to_options(vw_train_options *o, const train_cli *c) {
    memset(o, 0, sizeof *o);
    o->iterations = c->iterations;
    o->seed = (uint64_t)c->seed;
    memcpy(o->background, c->background, sizeof o->background);
    o->sh_degree = c->sh_degree > 0 ? c->sh_degree : -1;
    o->sh_degree_every = c->sh_degree_every;
    o->ssim_lambda = c->ssim_lambda > 0 ? c->ssim_lambda : -1;
    o->lr[VW_G_MEANS] = c->lr_means;
    o->lr[VW_G_LOG_SCALES] = c->lr_scales;
    o->lr[VW_G_QUATS] = c->lr_quats;
    o->lr[VW_G_OPACITY] = c->lr_opacity;
    o->lr[VW_G_SH_DC] = c->lr_sh_dc;
    o->lr[VW_G_SH_REST] = c->lr_sh_rest;
    o->lr_means_final = c->lr_means_final;
    o->lr_means_steps = c->lr_means_steps;
    vw_densify_options *d = &o->densify;
    d->start_step = c->densify_from;
    d->stop_step = c->densify_until;
    d->refine_every = c->densify_every;
    d->grad_threshold = c->densify_grad;
    d->size_threshold = c->densify_size;
    d->n_split = c->split_count;
    d->split_scale_div = c->split_scale_div;
    d->prune_opacity = c->prune_opacity;
    d->reset_every = c->reset_every;
    d->reset_opacity = c->reset_opacity;
    d->prune_world_scale = c->prune_world;
    d->prune_screen_size = c->prune_screen;
    d->stop_screen_size_at = c->prune_screen_until;
    d->max_gaussians = c->max_gaussians;
    o->use_veggie = !c->no_veggie;
    o->veggie.lambda = c->veggie_weight;
    o->veggie.start_step = c->veggie_start;
    o->veggie.rho = c->veggie_rho;
    o->veggie.dropout = (vw_dropout)c->veggie_dropout;
    o->veggie.color_weight = c->veggie_color_weight;
    o->veggie.tolerance = c->veggie_tolerance;
    o->checkpoint_every = c->checkpoint_every;
    o->metrics_every = c->metrics_every;
    o->eval_every = c->eval_every;
    o->stop_after = c->stop_after;
    o->inject_nan_at = c->inject_nan_at;
}

static const char *find_resume(int argc, char **argv) {
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--resume") && i + 1 < argc) return argv[i + 1];
        if (!strncmp(argv[i], "--resume=", 9)) return argv[i] + 9;
    }
    return NULL;
}

static int fail_err(const vw_error *err) {
    return vw_cli_fail("train", err->msg);
}

/* The cube random points start in: around the cameras' focus (their mean centre when their axes
 * are parallel), of half-side INIT_BOX_FRACTION times their median distance to it. */
static void random_box(float lo[3], float hi[3], const vw_scene *scene) {
    int n = scene->n_views;
    vw_camera *cams = malloc((size_t)(n > 0 ? n : 1) * sizeof *cams);
    double *dist = malloc((size_t)(n > 0 ? n : 1) * sizeof *dist);
    float focus[3] = {0, 0, 0};
    double half = 1.0;
    if (cams && dist && n > 0) {
        for (int i = 0; i < n; i++)
            cams[i] = scene->views[i].cam;
        if (vw_cameras_focus(focus, cams, n) != 0 || !isfinite(focus[0] + focus[1] + focus[2])) {
            memset(focus, 0, sizeof focus);
            for (int i = 0; i < n; i++) {
                double ctr[3];
                vw_camera_center(ctr, &cams[i]);
                for (int a = 0; a < 3; a++)
                    focus[a] += (float)(ctr[a] / n);
            }
        }
        for (int i = 0; i < n; i++) {
            double ctr[3], d = 0;
            vw_camera_center(ctr, &cams[i]);
            for (int a = 0; a < 3; a++)
                d += (ctr[a] - focus[a]) * (ctr[a] - focus[a]);
            dist[i] = sqrt(d);
        }
        qsort(dist, (size_t)n, sizeof *dist, vw_cmp_double);
        if (dist[n / 2] > 0) half = INIT_BOX_FRACTION * dist[n / 2];
    }
    for (int a = 0; a < 3; a++) {
        lo[a] = focus[a] - (float)half;
        hi[a] = focus[a] + (float)half;
    }
    free(cams);
    free(dist);
}

static vw_status init_from_ply(vw_gaussians *g, const char *path, vw_error *err) {
    vw_points pts;
    vw_status s = vw_points_read(&pts, path, err);
    if (s != VW_OK) return s;
    s = vw_init_from_points(g, pts.xyz, pts.rgb, pts.n, pts.n, err);
    vw_points_free(&pts);
    if (s != VW_OK) vw_error_prefix(err, path);
    return s;
}

/* DATA/points3D.ply when DATA is a folder (or DATA's folder when it is a file) that has one. */
static int points_beside(char *path, size_t size, const char *data_path) {
    char dir[4096];
    if (vw_path_is_dir(data_path))
        snprintf(dir, sizeof dir, "%s", data_path);
    else {
        snprintf(dir, sizeof dir, "%s", data_path);
        char *slash = strrchr(dir, '/');
        if (slash)
            *slash = 0;
        else
            snprintf(dir, sizeof dir, ".");
    }
    return vw_path_join(path, size, dir, INIT_POINTS_BESIDE, NULL) == 0 && vw_path_is_file(path);
}

/* Initial Gaussians: --init-points, else the dataset's points, else a points3D.ply beside the
 * dataset, else random in a cube around the cameras' focus. */
static vw_status initial_gaussians(vw_gaussians *g, const train_cli *c, const char *data_path, const vw_scene *scene,
                                   vw_error *err) {
    if (c->init_points) return init_from_ply(g, c->init_points, err);
    char beside[4096];
    if (scene->n_points == 0 && points_beside(beside, sizeof beside, data_path)) {
        vw_note("starting from %s (the dataset names no points; --init-points overrides)", beside);
        return init_from_ply(g, beside, err);
    }
    if (scene->n_points > 0)
        return vw_init_from_points(g, scene->points, scene->point_rgb, scene->n_points, scene->n_points, err);
    float lo[3], hi[3];
    random_box(lo, hi, scene);
    vw_rng rng;
    vw_rng_seed(&rng, (uint64_t)c->seed, 0x696e6974ULL /* "init" */);
    return vw_init_random(g, c->init_random, lo, hi, c->init_random, &rng, err);
}

/* A run killed (SIGKILL, power loss) while writing leaves "<file>.tmp.<pid>" (core/fileio.h) beside
 * the intact previous file. On resume, remove those of processes that no longer exist. */
static void remove_stale_temporaries(const char *run) {
    DIR *d = opendir(run);
    if (!d) return;
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *tmp = strstr(e->d_name, ".tmp.");
        if (!tmp) continue;
        char *end;
        long pid = strtol(tmp + 5, &end, 10);
        if (*end || pid <= 0 || pid == (long)getpid() || kill((pid_t)pid, 0) == 0 || errno != ESRCH) continue;
        char path[4096];
        if (vw_path_join(path, sizeof path, run, e->d_name, NULL) == 0 && unlink(path) == 0)
            fprintf(stderr, "veggie train: removed %s, left by an interrupted write\n", path);
    }
    closedir(d);
}

/* Pixels of every view and of the largest, after downscale f (as the image loader sizes them). */
static void count_pixels(double *n_px, double *max_px, const vw_scene *scene, int f) {
    *n_px = *max_px = 0;
    for (int i = 0; i < scene->n_views; i++) {
        double px = (double)(scene->views[i].cam.width / f) * (double)(scene->views[i].cam.height / f);
        *n_px += px;
        if (px > *max_px) *max_px = px;
    }
}

/* --max-memory before loading: the images (float RGB, alpha not counted) and the per-pixel work
 * must fit, else one message naming what they need and the downscale that would fit. */
static vw_status check_images_fit(const vw_scene *scene, int f, double limit, vw_error *err) {
    double n_px, max_px;
    count_pixels(&n_px, &max_px, scene, f);
    vw_train_memory m;
    vw_train_memory_estimate(&m, n_px, 0, max_px, 0);
    if (m.total <= limit) return VW_OK;
    char need[32], have[32];
    vw_format_bytes(need, sizeof need, m.total);
    vw_format_bytes(have, sizeof have, limit);
    int g = f;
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

typedef struct fit_check {
    int downscale;
    double limit;
} fit_check;

static vw_status images_fit(const vw_scene *scene, void *user, vw_error *err) {
    const fit_check *f = user;
    return check_images_fit(scene, f->downscale, f->limit, err);
}

/* Prints the estimate for n0 Gaussians and for the cap n_max. */
static void print_estimate(const vw_image *images, int n_views, int n0, int n_max) {
    double n_px = 0, max_px = 0;
    int alpha = 0;
    for (int i = 0; i < n_views; i++) {
        double px = (double)images[i].width * images[i].height;
        n_px += px;
        if (px > max_px) max_px = px;
        alpha |= images[i].alpha != NULL;
    }
    vw_train_memory a, b;
    vw_train_memory_estimate(&a, n_px, alpha, max_px, n0);
    vw_train_memory_estimate(&b, n_px, alpha, max_px, n_max);
    char s_img[32], s_px[32], s_a[32], s_b[32];
    vw_format_bytes(s_img, sizeof s_img, a.images);
    vw_format_bytes(s_px, sizeof s_px, a.pixels + a.base);
    vw_format_bytes(s_a, sizeof s_a, a.total);
    vw_format_bytes(s_b, sizeof s_b, b.total);
    fprintf(stderr,
            "veggie train: peak memory estimate %s with %d Gaussians, %s at the cap of %d (images %s, %.0f bytes a "
            "Gaussian, work and program %s)\n",
            s_a, n0, s_b, n_max, s_img, a.per_gaussian, s_px);
}

/* The measured peak (resident) against the estimate for the largest count the run reached. */
static void print_peak(const vw_trainer *t) {
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0) return;
    int n_max = t->params.n;
    for (int i = 0; i < t->n_metrics; i++)
        if (t->metrics[i].n_gaussians > n_max) n_max = t->metrics[i].n_gaussians;
    double n_px = 0, max_px = 0;
    int alpha = 0;
    for (int i = 0; i < t->data.n_views; i++) {
        double px = (double)t->data.images[i].width * t->data.images[i].height;
        n_px += px;
        if (px > max_px) max_px = px;
        alpha |= t->data.images[i].alpha != NULL;
    }
    vw_train_memory m;
    vw_train_memory_estimate(&m, n_px, alpha, max_px, n_max);
    char s_rss[32], s_est[32];
    vw_format_bytes(s_rss, sizeof s_rss, (double)ru.ru_maxrss * 1024.0);
    vw_format_bytes(s_est, sizeof s_est, m.total);
    fprintf(stderr,
            "veggie train: peak resident memory %s; estimate %s for the most Gaussians reached (%d): ratio %.2f\n",
            s_rss, s_est, n_max, (double)ru.ru_maxrss * 1024.0 / m.total);
}

static vw_status write_config(const char *run, const vw_opt *table, int n_opts, const char *data, const vw_trainer *t,
                              int n_init, vw_error *err) {
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "data", data);
    cJSON_AddItemToObject(root, "options", options_json(table, n_opts));
    cJSON *r = cJSON_CreateObject();
    cJSON_AddNumberToObject(r, "scene_extent", t->data.extent);
    cJSON_AddNumberToObject(r, "views_train", t->n_train);
    cJSON_AddNumberToObject(r, "views_eval", t->n_eval);
    cJSON_AddNumberToObject(r, "gaussians_init", n_init);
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
    char path[4096];
    vw_path_join(path, sizeof path, run, "config.json", NULL);
    vw_status s =
        text ? vw_write_file(path, text, strlen(text), err) : vw_error_set(err, VW_ERR_NOMEM, path, "cannot print");
    free(text);
    return s;
}

static vw_status write_outputs(vw_trainer *t, const char *run, int with_images, vw_eval_result *ev, vw_error *err) {
    char path[4096], dir[4096];
    vw_path_join(dir, sizeof dir, run, "eval", NULL);
    vw_status s = vw_trainer_eval(ev, t, with_images && t->n_eval > 0 ? dir : NULL, err);
    if (s != VW_OK) return s;
    vw_eval_point p;
    memset(&p, 0, sizeof p);
    p.step = t->step;
    p.seconds = t->seconds;
    p.n_gaussians = t->params.n;
    p.psnr = ev->mean_psnr;
    p.ssim = ev->mean_ssim;
    vw_eval_point *hist = malloc(((size_t)t->n_evals + 1) * sizeof *hist);
    if (!hist) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate the history");
    if (t->n_evals) memcpy(hist, t->evals, (size_t)t->n_evals * sizeof *hist);
    int n_hist = t->n_evals;
    if (t->n_eval > 0 && (n_hist == 0 || hist[n_hist - 1].step != t->step)) hist[n_hist++] = p;
    vw_path_join(path, sizeof path, run, "eval.json", NULL);
    s = vw_eval_write_json(path, ev, &t->data, hist, n_hist, err);
    free(hist);
    if (s != VW_OK) return s;

    vw_splat sp;
    memset(&sp, 0, sizeof sp);
    sp.g = t->params;
    sp.sh_degree = vw_trainer_sh_degree(t);
    if (t->opt.use_veggie && t->params.n > 0) {
        if ((s = vw_trainer_assign_veggies(t, err)) != VW_OK) return s;
        sp.assign = t->veggie;
    }
    vw_path_join(path, sizeof path, run, "splat.ply", NULL);
    return vw_splat_write(path, &sp, err);
}

int vw_cmd_train(int argc, char **argv) {
    train_cli cli, *c = &cli;
    cli_defaults(c);
    vw_opt table[MAX_OPTS];
    int n_opts = build_table(table, c);
    const vw_cmd_spec spec = {
        "train",
        "DATA -o RUN [options]",
        "Train a Gaussian splat with the veggie regularizer on a posed scene (transforms.json or COLMAP).",
        table,
        n_opts,
        1,
        1};
    cJSON *saved = NULL;
    const char *resume = find_resume(argc, argv);
    if (resume) {
        char path[4096], *text;
        size_t size;
        vw_error err;
        vw_path_join(path, sizeof path, resume, "config.json", NULL);
        if (vw_read_file(&text, &size, path, 0, &err) != VW_OK) return fail_err(&err);
        saved = cJSON_Parse(text);
        free(text);
        const cJSON *opts = saved ? cJSON_GetObjectItemCaseSensitive(saved, "options") : NULL;
        if (!cJSON_IsObject(opts) || options_from_json(table, n_opts, opts, path)) {
            cJSON_Delete(saved);
            fprintf(stderr, "veggie train: %s: not a run's config.json\n", path);
            return 1;
        }
    }
    vw_args args;
    int rc = vw_args_parse(&args, &spec, argc, argv);
    if (rc) {
        cJSON_Delete(saved);
        return rc == 1 ? 0 : rc;
    }
    if (!c->output) c->output = c->resume;
    if (!c->output) {
        cJSON_Delete(saved);
        fprintf(stderr, "veggie train: -o RUN is required\nusage: veggie train %s\n", spec.usage);
        return 2;
    }
    const char *data_path = args.positional[0];
    double mem_limit = 0;
    if (c->max_memory && vw_parse_size(&mem_limit, c->max_memory)) {
        cJSON_Delete(saved);
        fprintf(stderr, "veggie train: --max-memory %s: not a size (e.g. 2G, 512M, 100000000)\n", c->max_memory);
        return 2;
    }

    vw_error err;
    vw_dataset ds;
    memset(&ds, 0, sizeof ds);
    vw_catalog catalog;
    memset(&catalog, 0, sizeof catalog);
    vw_gaussians init;
    memset(&init, 0, sizeof init);
    vw_trainer t;
    memset(&t, 0, sizeof t);
    vw_eval_result ev;
    memset(&ev, 0, sizeof ev);
    int code = 1;
    vw_pool *pool = vw_pool_new(c->threads);
    if (!pool) {
        vw_cli_fail("train", "cannot start the threads");
        goto done;
    }
    fit_check fit = {c->downscale, mem_limit};
    vw_dataset_options dso = {.holdout_every = c->holdout_every,
                              .downscale = c->downscale,
                              .progress = stderr,
                              .before_images = mem_limit > 0 ? images_fit : NULL,
                              .user = &fit};
    memcpy(dso.background, c->background, sizeof dso.background);
    if (vw_dataset_load(&ds, data_path, &dso, pool, &err) != VW_OK) goto fail;
    const vw_scene *scene = &ds.scene;
    const vw_camera *cams = ds.cams;
    vw_train_data data = ds.data;

    if (!c->no_veggie) {
        vw_status s =
            c->assets ? vw_catalog_load_assets(&catalog, c->assets, &err) : vw_catalog_builtin(&catalog, &err);
        if (s != VW_OK) goto fail;
    }
    if (!resume && initial_gaussians(&init, c, data_path, scene, &err) != VW_OK) goto fail;
    if (resume && vw_gaussians_init(&init, 0, 1, &err) != VW_OK) goto fail;
    vw_train_options o;
    to_options(&o, c);
    o.catalog = c->no_veggie ? NULL : &catalog;
    o.run_dir = c->output;
    o.progress = stderr;
    o.interrupt = &g_interrupt;
    if (mem_limit > 0) {
        double n_px, max_px;
        int alpha = 0;
        count_pixels(&n_px, &max_px, scene, 1); /* the cameras are downscaled by now */
        for (int i = 0; i < scene->n_views; i++)
            alpha |= ds.images[i].alpha != NULL;
        long cap = vw_train_memory_max_gaussians(mem_limit, n_px, alpha, max_px);
        int n0 = resume ? 0 : init.n;
        if (cap < n0 || cap < 1) {
            vw_train_memory m;
            vw_train_memory_estimate(&m, n_px, alpha, max_px, n0);
            char need[32];
            vw_format_bytes(need, sizeof need, m.total);
            vw_error_set(&err, VW_ERR_NOMEM, NULL, "%d initial Gaussians and the images need %s, over --max-memory %s",
                         n0, need, c->max_memory);
            goto fail;
        }
        if (cap < c->max_gaussians) {
            o.densify.max_gaussians = (int)cap;
            fprintf(stderr, "veggie train: --max-memory %s caps the Gaussian count at %ld\n", c->max_memory, cap);
        }
    }
    if (vw_mkdir_p(c->output, &err) != VW_OK) goto fail;
    if (vw_trainer_init(&t, &o, &data, &init, pool, &err) != VW_OK) goto fail;
    if (resume) {
        char path[4096];
        vw_path_join(path, sizeof path, resume, "checkpoint.bin", NULL);
        remove_stale_temporaries(resume);
        if (vw_checkpoint_read(&t, path, &err) != VW_OK) goto fail;
        fprintf(stderr, "veggie train: resuming %s at step %ld with %d Gaussians\n", resume, t.step, t.params.n);
        if (t.params.n > t.opt.densify.max_gaussians) {
            vw_error_set(&err, VW_ERR_NOMEM, path, "%d Gaussians, over the cap of %d (--max-memory %s)", t.params.n,
                         t.opt.densify.max_gaussians, c->max_memory ? c->max_memory : "none");
            goto fail;
        }
    }
    print_estimate(ds.images, scene->n_views, t.params.n, t.opt.densify.max_gaussians);
    if (write_config(c->output, table, n_opts, data_path, &t, init.n, &err) != VW_OK) goto fail;
    fprintf(stderr, "veggie train: %d training views, %d held out, %dx%d, %d Gaussians, extent %.3g, %d threads\n",
            t.n_train, t.n_eval, cams[0].width, cams[0].height, t.params.n, data.extent, vw_pool_threads(pool));
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    vw_status s = vw_trainer_run(&t, &err);
    signal(SIGINT, SIG_DFL);
    signal(SIGTERM, SIG_DFL);
    if (s == VW_ERR_INTERRUPTED) {
        fprintf(stderr, "veggie train: %s; go on with: veggie train %s --resume %s\n", err.msg, data_path, c->output);
        code = 130;
        goto done;
    }
    if (s != VW_OK) goto fail;
    print_peak(&t);
    if (t.step < t.opt.iterations) {
        printf("stopped after step %ld of %d; checkpoint in %s\n", t.step, t.opt.iterations, c->output);
        code = 0;
        goto done;
    }
    if (write_outputs(&t, c->output, !c->no_eval_images, &ev, &err) != VW_OK) goto fail;
    if (vw_run_timing_add(c->output, "train", t.seconds, &err) != VW_OK ||
        vw_run_report_write(c->output, &err) != VW_OK)
        vw_warn("no report: %s", err.msg); /* the run itself is complete */
    char dur[32];
    vw_format_duration(dur, sizeof dur, t.seconds);
    printf("trained %ld steps in %s (%.1f ms/step), %d Gaussians", t.step, dur, t.seconds * 1000.0 / (double)t.step,
           t.params.n);
    if (ev.n > 0) printf("; held-out PSNR %.2f dB, SSIM %.4f over %d views", ev.mean_psnr, ev.mean_ssim, ev.n);
    printf("; wrote %s/\n", c->output);
    code = 0;
    goto done;
fail:
    fail_err(&err);
done:
    vw_eval_result_free(&ev);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    if (catalog.items) vw_catalog_free(&catalog);
    vw_dataset_free(&ds);
    vw_pool_free(pool);
    cJSON_Delete(saved);
    return code;
}
