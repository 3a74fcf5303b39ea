/* cmd_demo.c: `veggie demo`: the whole pipeline on the built-in sheep, no download.
 *
 * Stages, each the ordinary command a user would run (so the demo shows them how):
 *   1 scene  the sheep rendered by our ray tracer into DIR/scene (transforms_{train,test}.json), or,
 *            with --scene phone, the sheep on a wooden floor as a phone capture shows it
 *            (demo/capture_scene.h: half a circle of cameras, portrait and landscape frames, no
 *            points, so training starts from random ones; views, turntable and eval --isolate)
 *   2 train  as veggie train DIR/scene -o DIR/run (with the veggie regularizer)
 *   3 views  as veggie render DIR/run --views dataset: photo | splat | Veggie World on the test views
 *   4 orbit  as veggie render DIR/run: a turntable (PNG frames, GIF, MP4 when ffmpeg is there)
 *   5 eval   veggie eval DIR/run: splat and Veggie World against the held-out photos
 *   6 report DIR/run/report.html with the stages' timings
 */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/fileio.h"
#include "core/progress.h"
#include "demo/capture_scene.h"
#include "demo/dataset.h"
#include "pipeline/eval_run.h"
#include "pipeline/render_run.h"
#include "pipeline/run_folder.h"
#include "pipeline/train_run.h"
#include "report/run_report.h"

enum { N_STAGES = 6 };

typedef enum demo_scene { DEMO_SHEEP, DEMO_PHONE, DEMO_SCENE_COUNT } demo_scene;

typedef struct demo_cli {
    const char *out;
    int quick, iterations, size, views, frames, threads, no_mp4, scene;
} demo_cli;

/* The settings of a default and a --quick demo; explicit options override them. n_test is the
 * sheep's held-out views (the phone capture holds out every 8th, as veggie train does for a
 * transforms.json without a split); init_random 0: the trainer's default. */
typedef struct demo_plan {
    int n_train, n_test, size, iterations, frames, frame_size, spp, init_random;
} demo_plan;

static const demo_plan DEFAULT_PLAN[DEMO_SCENE_COUNT] = {{48, 8, 160, 3000, 36, 256, 8, 0},
                                                         {36, 0, 160, 2000, 36, 256, 8, 30000}};
static const demo_plan QUICK_PLAN[DEMO_SCENE_COUNT] = {{16, 4, 96, 300, 12, 128, 4, 0},
                                                       {24, 0, 96, 1000, 12, 128, 4, 10000}};

typedef struct demo_run {
    char dir[VW_PATH_MAX], scene[VW_PATH_MAX], test_json[VW_PATH_MAX], run[VW_PATH_MAX];
    int n_threads, phone;
    demo_plan plan;
    double t_start;
    int stage;
} demo_run;

static void stage_begin(demo_run *d, const char *name, const char *what) {
    char el[32];
    vw_format_duration(el, sizeof el, vw_time_now() - d->t_start);
    fprintf(stderr, "\n[%d/%d] %s: %s (%s so far)\n", ++d->stage, N_STAGES, name, what, el);
}

/* A render stage, as `veggie render DIR/run ...` runs it, timed into timings.json. */
static int stage_render(demo_run *d, const char *name, vw_run_render_options *o) {
    o->world.threads = d->n_threads;
    o->log = stderr;
    double t0 = vw_time_now();
    vw_run_render_result r;
    vw_error err;
    if (vw_run_render(&r, d->run, o, &err) != VW_OK) {
        vw_cli_fail("demo", err.msg);
        fprintf(stderr, "veggie demo: stage '%s' failed\n", name);
        return 1;
    }
    printf("%d %s to %s/ in %.2f s%s%s\n", r.n, o->views == VW_RUN_VIEWS_ORBIT ? "orbit frames" : "dataset views",
           r.outdir, r.seconds, r.gif ? ", turntable.gif" : "", r.mp4 ? ", turntable.mp4" : "");
    fflush(stdout);
    if (vw_run_timing_add(d->run, name, vw_time_now() - t0, &err) != VW_OK) return vw_cli_fail("demo", err.msg);
    return 0;
}

/* The evaluation stage, as `veggie eval DIR/run --spp N` runs it, timed into timings.json. */
static int stage_eval(demo_run *d) {
    vw_run_eval_options o;
    vw_run_eval_defaults(&o);
    o.spp = d->plan.spp;
    o.world.threads = d->n_threads;
    o.world.isolate = d->phone;
    o.log = stderr;
    double t0 = vw_time_now();
    vw_error err;
    if (vw_run_eval(d->run, &o, &err) != VW_OK) {
        vw_cli_fail("demo", err.msg);
        fprintf(stderr, "veggie demo: stage 'eval' failed\n");
        return 1;
    }
    printf("wrote %s/eval.json, %s/veggie_eval.json and %s/report.html\n", d->run, d->run, d->run);
    fflush(stdout);
    if (vw_run_timing_add(d->run, "eval", vw_time_now() - t0, &err) != VW_OK) return vw_cli_fail("demo", err.msg);
    return 0;
}

/* The phone capture: d->plan.n_train views over half a circle, portrait and landscape mixed. */
static vw_status make_phone(demo_run *d, vw_pool *pool, vw_error *err) {
    vw_capture_options o = {.n_views = d->plan.n_train, .size = d->plan.size, .progress = stderr};
    vw_status s = vw_capture_make(d->scene, &o, pool, err);
    if (s == VW_OK)
        fprintf(stderr, "wrote %s (%d views over half a circle, %dx%d and %dx%d, no points)\n", d->scene, o.n_views,
                o.size, o.size * 3 / 4, o.size * 3 / 4, o.size);
    return s;
}

static vw_status make_sheep(demo_run *d, vw_pool *pool, vw_error *err) {
    vw_demo_dataset_options o = {
        .n_train = d->plan.n_train, .n_test = d->plan.n_test, .size = d->plan.size, .progress = stderr};
    vw_status s = vw_demo_make_dataset(d->scene, &o, pool, err);
    if (s == VW_OK)
        fprintf(stderr, "wrote %s (%d training and %d test views, %dx%d)\n", d->scene, o.n_train, o.n_test, o.size,
                o.size);
    return s;
}

static int stage_scene(demo_run *d) {
    stage_begin(d, "scene",
                d->phone ? "rendering a phone capture of the sheep on a floor"
                         : "rendering the built-in sheep from known "
                           "cameras");
    vw_pool *pool = vw_pool_new(0);
    vw_error err;
    double t0 = vw_time_now();
    vw_status s = !pool      ? vw_error_set(&err, VW_ERR_NOMEM, NULL, "threads")
                  : d->phone ? make_phone(d, pool, &err)
                             : make_sheep(d, pool, &err);
    vw_pool_free(pool);
    if (s != VW_OK) return vw_cli_fail("demo", err.msg);
    fprintf(stderr, "scene made in %.1f s\n", vw_time_now() - t0);
    return 0;
}

/* The training stage, as `veggie train DIR/scene -o DIR/run --background 1,1,1` runs it. */
static int stage_train(demo_run *d) {
    vw_run_train_options o;
    vw_run_train_defaults(&o);
    o.data = d->scene;
    o.run = d->run;
    o.threads = d->n_threads;
    o.train.iterations = d->plan.iterations;
    if (d->plan.init_random) o.init_random = d->plan.init_random;
    if (!d->phone) /* the sheep's photos are transparent around it; the phone's have a sky */
        o.train.background[0] = o.train.background[1] = o.train.background[2] = 1;
    o.log = stderr;
    o.interrupt = vw_cli_catch_interrupts();
    vw_run_train_result res;
    vw_error err;
    vw_status s = vw_run_train(&res, &o, &err);
    vw_cli_release_interrupts();
    if (s != VW_OK) {
        vw_cli_fail("demo", err.msg);
        fprintf(stderr, "veggie demo: stage 'train' failed%s\n",
                s == VW_ERR_INTERRUPTED ? "; its checkpoint is in the run folder" : "");
        return s == VW_ERR_INTERRUPTED ? 130 : 1;
    }
    printf("trained %ld steps, %d Gaussians; held-out PSNR %.2f dB, SSIM %.4f over %d views; wrote %s/\n", res.step,
           res.n_gaussians, res.psnr, res.ssim, res.n_eval, d->run);
    fflush(stdout);
    return 0;
}

static int run_demo(demo_run *d, const demo_cli *c) {
    double t_scene = vw_time_now();
    if (stage_scene(d)) return 1;
    t_scene = vw_time_now() - t_scene;

    stage_begin(d, "train", "a Gaussian splat with the veggie regularizer");
    if (stage_train(d)) return 1;
    vw_error err;
    if (vw_run_timing_add(d->run, "scene", t_scene, &err) != VW_OK) return vw_cli_fail("demo", err.msg);

    stage_begin(d, "views", "photo | splat | Veggie World from the test cameras");
    vw_run_render_options views;
    vw_run_render_defaults(&views);
    views.views = VW_RUN_VIEWS_DATASET;
    views.world.data = d->phone ? d->scene : d->test_json;
    views.world.isolate = d->phone;
    views.spp = d->plan.spp;
    if (stage_render(d, "views", &views)) return 1;

    stage_begin(d, "orbit", "a turntable of the Veggie World");
    vw_run_render_options orbit;
    vw_run_render_defaults(&orbit);
    orbit.world.data = d->scene;
    orbit.world.isolate = d->phone;
    orbit.frames = d->plan.frames;
    orbit.width = orbit.height = d->plan.frame_size;
    orbit.spp = d->plan.spp;
    orbit.gif = 1;
    orbit.mp4 = !c->no_mp4;
    if (stage_render(d, "orbit", &orbit)) return 1;

    stage_begin(d, "eval", "splat and Veggie World against the held-out photos");
    if (stage_eval(d)) return 1;

    stage_begin(d, "report", "report.html");
    if (vw_run_timing_add(d->run, "total", vw_time_now() - d->t_start, &err) != VW_OK ||
        vw_run_report_write(d->run, &err) != VW_OK)
        return vw_cli_fail("demo", err.msg);
    char el[32];
    vw_format_duration(el, sizeof el, vw_time_now() - d->t_start);
    printf("demo done in %s: open %s/report.html (turntable: %s/render/turntable.gif)\n", el, d->run, d->run);
    return 0;
}

static int plan_demo(demo_run *d, const demo_cli *c) {
    memset(d, 0, sizeof *d);
    d->phone = c->scene == DEMO_PHONE;
    d->plan = c->quick ? QUICK_PLAN[c->scene] : DEFAULT_PLAN[c->scene];
    if (c->iterations) d->plan.iterations = c->iterations;
    if (c->size) d->plan.size = c->size;
    if (c->views) d->plan.n_train = c->views;
    if (c->frames) d->plan.frames = c->frames;
    d->n_threads = c->threads;
    vw_error err;
    /* Every path the demo writes fits, or nothing is written. */
    if (vw_path_join(d->dir, sizeof d->dir, NULL, c->out, &err) != VW_OK ||
        vw_path_join(d->scene, sizeof d->scene, d->dir, "scene", &err) != VW_OK ||
        vw_path_join(d->test_json, sizeof d->test_json, d->scene, "transforms_test.json", &err) != VW_OK ||
        vw_path_join(d->run, sizeof d->run, d->dir, "run", &err) != VW_OK ||
        vw_run_check_room(d->run, VW_RUN_NAME_ROOM, &err) != VW_OK || vw_mkdir_p(d->dir, &err) != VW_OK)
        return vw_cli_fail("demo", err.msg);
    d->t_start = vw_time_now();
    return 0;
}

#define M(field) offsetof(demo_cli, field)
static const vw_opt demo_opts[] = {
    {"output", 'o', VW_OPT_STRING, M(out), "DIR", "where the scene and the run go", 0, 0, NULL, 0},
    {"quick", 0, VW_OPT_FLAG, M(quick), NULL, "a sub-minute version: fewer, smaller views and steps", 0, 0, NULL, 0},
    {"iterations", 0, VW_OPT_INT, M(iterations), "N",
     "training steps (default 3000, phone 2000; quick 300, phone 1000)", 1, 1e7, .flags = VW_OPT_HIDE_DEFAULT},
    {"size", 0, VW_OPT_INT, M(size), "PX", "photo size (default 160; quick 96)", 16, 4096,
     .flags = VW_OPT_HIDE_DEFAULT},
    {"views", 0, VW_OPT_INT, M(views), "N", "training views (default 48, phone 36; quick 16, phone 24)", 2, 10000,
     .flags = VW_OPT_HIDE_DEFAULT},
    {"frames", 0, VW_OPT_INT, M(frames), "N", "turntable frames (default 36; quick 12)", 2, 10000,
     .flags = VW_OPT_HIDE_DEFAULT},
    {"scene", 0, VW_OPT_CHOICE, M(scene), "NAME",
     "sheep (on its own, known cameras all round) or phone (on a floor, a phone's half circle, no points)",
     .choices = "sheep|phone"},
    {"threads", 0, VW_OPT_INT, M(threads), "N", "threads (0: all cores)", 0, 1024, NULL, 0},
    {"no-mp4", 0, VW_OPT_FLAG, M(no_mp4), NULL, "skip the MP4 even when ffmpeg is installed", 0, 0, NULL, 0},
};
static const vw_opt_group demo_groups[] = {VW_OPT_GROUP(demo_opts, 0)};

int vw_cmd_demo(int argc, char **argv) {
    demo_cli c = {.out = "demo-run"}, defaults = c;
    const vw_cmd_spec spec = {"demo",
                              "[-o DIR] [options]",
                              "The whole pipeline on a built-in scene (a sheep made and rendered by our own code): "
                              "scene, training with the veggie regularizer, views, turntable, evaluation, report.",
                              demo_groups,
                              1,
                              0,
                              0};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &c, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    demo_run d;
    if (plan_demo(&d, &c)) return 1;
    return run_demo(&d, &c);
}
