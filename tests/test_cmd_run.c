/* test_cmd_run.c: `veggie run` end to end on the built-in demo scene (a posed dataset made here,
 * no shared data): every output of every stage; a rerun skips them all and touches nothing; a
 * stage whose stamp is gone runs again with those after it, and changed settings do the same
 * (another --color: the world stages, not training); a
 * run interrupted mid-training (SIGTERM after its first checkpoint) exits 130 and, run again, goes
 * on from the checkpoint to the same splat.ply bytes as the run never interrupted; the generated
 * phone capture goes through every stage too; data without held-out views (a lone
 * transforms_train.json, --holdout-every -1) runs every stage but eval, which says why, and its
 * report says "not evaluated"; bad input is one message and no output. */
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "demo/capture_scene.h"
#include "demo/dataset.h"
#include "report/frames_out.h"
#include "vw_test.h"

static char g_dir[1024], g_scene[1100];

/* Small and fast: 12 views of 64 px, 1000 steps (checkpoints every 100 under the run's rule),
 * a 3-frame turntable of 48 px at 1 spp. */
#define RUN_ARGS "--preset quick --iterations 1000 --frames 3 --size 48 --spp 1 --threads 2"

static int in(const char *dir, const char *name) {
    char p[2400];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return vw_path_is_file(p) || vw_path_is_dir(p);
}

/* Modification time in ns (0: none). */
static long long mtime_of(const char *dir, const char *name) {
    char p[2400];
    struct stat st;
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return stat(p, &st) == 0 ? (long long)st.st_mtim.tv_sec * 1000000000LL + st.st_mtim.tv_nsec : 0;
}

static const char *const OUTPUTS[] = {"run/config.json",
                                      "run/splat.ply",
                                      "run/eval.json",
                                      "run/veggie_eval.json",
                                      "run/report.html",
                                      "run/timings.json",
                                      "run/render/frame_0002.png",
                                      "run/render/turntable.gif",
                                      "run/render/views/test_r_0.png",
                                      "run/render/compare/test_r_0.png",
                                      "export/world.glb",
                                      "export/instances.ply",
                                      "export/build_scene.py",
                                      "export/prototypes/00_apple.ply",
                                      "stamps/train",
                                      "stamps/turntable",
                                      "stamps/views",
                                      "stamps/export",
                                      "stamps/eval",
                                      "stamps/report"};
enum { N_OUTPUTS = sizeof OUTPUTS / sizeof OUTPUTS[0] };

static void check_outputs(const char *out) {
    for (int i = 0; i < N_OUTPUTS; i++) {
        if (!in(out, OUTPUTS[i])) printf("  missing %s/%s\n", out, OUTPUTS[i]);
        VW_CHECK(in(out, OUTPUTS[i]));
    }
    if (vw_ffmpeg_available()) VW_CHECK(in(out, "run/render/turntable.mp4"));
    VW_CHECK(!in(out, "data")); /* a posed dataset is used where it is */
}

static void test_run_rerun_and_stamps(void) {
    char out[1200], log[1300], args[4096];
    snprintf(out, sizeof out, "%s/out", g_dir);
    snprintf(log, sizeof log, "%s/run.log", g_dir);
    snprintf(args, sizeof args, "run '%s' -o '%s' " RUN_ARGS, g_scene, out);
    double t0 = vw_time_now();
    VW_REQUIRE(vw_test_veggie(args, log) == 0);
    printf("  first run %.1f s\n", vw_time_now() - t0);
    check_outputs(out);
    VW_CHECK(vw_test_file_has(log, "preset quick: 1000 steps (--iterations)"));
    VW_CHECK(vw_test_file_has(log, "at most 200000 Gaussians"));
    VW_CHECK(vw_test_file_has(log, "a posed dataset: no processing"));
    VW_CHECK(vw_test_file_has(log, "[7/7] report"));
    VW_CHECK(vw_test_file_has(log, "(6 stages run, 0 done earlier)"));
    VW_CHECK(vw_test_file_has(log, "isolation dropped:"));
    long long t_splat = mtime_of(out, "run/splat.ply"), t_gif = mtime_of(out, "run/render/turntable.gif"),
              t_glb = mtime_of(out, "export/world.glb"), t_report = mtime_of(out, "run/report.html");
    /* a rerun: every stage skipped, nothing written */
    t0 = vw_time_now();
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    double rerun = vw_time_now() - t0;
    printf("  rerun %.2f s\n", rerun);
    VW_CHECK(rerun < 10); /* a scene load and stats only (measured 0.1 s) */
    VW_CHECK(vw_test_file_has(log, "(0 stages run, 6 done earlier)"));
    VW_CHECK(t_splat == mtime_of(out, "run/splat.ply") && t_gif == mtime_of(out, "run/render/turntable.gif"));
    VW_CHECK(t_glb == mtime_of(out, "export/world.glb") && t_report == mtime_of(out, "run/report.html"));
    /* the export's stamp gone (as a run killed in that stage leaves it): export and what follows
     * run again, the earlier stages stay */
    char p[1400];
    snprintf(p, sizeof p, "%s/stamps/export", out);
    VW_REQUIRE(remove(p) == 0);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "(3 stages run, 3 done earlier)"));
    VW_CHECK(t_splat == mtime_of(out, "run/splat.ply") && t_gif == mtime_of(out, "run/render/turntable.gif"));
    VW_CHECK(t_glb < mtime_of(out, "export/world.glb") && t_report < mtime_of(out, "run/report.html"));
    check_outputs(out);
    /* other turntable settings: that stage and the later ones again, with the new frames only */
    snprintf(args, sizeof args, "run '%s' -o '%s' " RUN_ARGS " --frames 2", g_scene, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "settings changed (was: frames 3 size 48"));
    VW_CHECK(vw_test_file_has(log, "(5 stages run, 1 done earlier)"));
    VW_CHECK(t_splat == mtime_of(out, "run/splat.ply"));
    VW_CHECK(in(out, "run/render/frame_0001.png") && !in(out, "run/render/frame_0002.png"));
    /* --assets builtin and --color own are the defaults: nothing to do */
    snprintf(args, sizeof args, "run '%s' -o '%s' " RUN_ARGS " --frames 2 --assets builtin --color own", g_scene, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "(0 stages run, 6 done earlier)"));
    /* another colour mode: the world stages again, not training */
    snprintf(args, sizeof args, "run '%s' -o '%s' " RUN_ARGS " --frames 2 --color tint", g_scene, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "vegetables builtin, colour tint (--color)"));
    VW_CHECK(vw_test_file_has(log, "settings changed (was: frames 2 size 48 spp 1 mp4"));
    VW_CHECK(vw_test_file_has(log, "(5 stages run, 1 done earlier)"));
    VW_CHECK(t_splat == mtime_of(out, "run/splat.ply"));
    VW_CHECK(vw_test_file_has(log, "colour: tint ("));
    const char *world_stamps[] = {"stamps/turntable", "stamps/views", "stamps/export", "stamps/eval"};
    for (int i = 0; i < 4; i++) {
        snprintf(p, sizeof p, "%s/%s", out, world_stamps[i]);
        VW_CHECK(vw_test_file_has(p, " color tint light capture photos k likeness flatten 0.6\n"));
    }
    snprintf(p, sizeof p, "%s/stamps/train", out);
    VW_CHECK(!vw_test_file_has(p, "color"));
    snprintf(p, sizeof p, "%s/run/veggie_eval.json", out);
    VW_CHECK(vw_test_file_has(p, "\"tint\""));
    VW_CHECK(vw_test_file_has(p, "\"capture\"") && vw_test_file_has(p, "\"photos\""));
    VW_CHECK(vw_test_file_has(log, "colours from ") && vw_test_file_has(log, "automatic k: "));
    /* the first world stage chose k, by likeness; the other three took it */
    char *text = vw_test_read(log);
    VW_REQUIRE(text != NULL);
    int n_k = 0;
    for (const char *q = text; (q = strstr(q, "automatic k: ")) != NULL; q++)
        n_k++;
    VW_CHECK_INT(n_k, 1);
    VW_CHECK(strstr(text, "subject PSNR") != NULL);
    free(text);
    snprintf(p, sizeof p, "%s/run/report.html", out);
    VW_CHECK(
        vw_test_file_has(p, "Veggie World colours: tint (fitted to the training photos), flatten 0.6, light capture"));
    /* a colour or a pantry that is none: said before any stage, nothing changed */
    long long t_stamp = mtime_of(out, "stamps/eval");
    snprintf(args, sizeof args, "run '%s' -o '%s' " RUN_ARGS " --color purple", g_scene, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "purple") && !vw_test_file_has(log, "[1/7]"));
    snprintf(args, sizeof args, "run '%s' -o '%s' " RUN_ARGS " --assets kenney:%s/no-kit", g_scene, out, g_dir);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "no-kit") && !vw_test_file_has(log, "[1/7]"));
    VW_CHECK(t_stamp == mtime_of(out, "stamps/eval"));
    /* the help lists the world options veggie run takes, and only those */
    VW_CHECK_INT(vw_test_veggie("run --help", log), 0);
    VW_CHECK(vw_test_file_has(log, "--color MODE") && vw_test_file_has(log, "--assets SPEC") &&
             !vw_test_file_has(log, "--crop"));
}

static pid_t spawn_run(const char *out, const char *log) {
    char *argv[32];
    int n = 0;
    char args[] = RUN_ARGS;
    argv[n++] = getenv("VW_VEGGIE"), argv[n++] = "run", argv[n++] = g_scene, argv[n++] = "-o", argv[n++] = (char *)out;
    for (char *t = strtok(args, " "); t && n < 30; t = strtok(NULL, " "))
        argv[n++] = t;
    argv[n] = NULL;
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (fd >= 0) dup2(fd, 1), dup2(fd, 2), close(fd);
        execv(argv[0], argv);
        _exit(127);
    }
    return pid;
}

/* The step of "interrupted at step N" and of the training bar's "train M/1000 ... interrupted". */
static int interrupted_steps(const char *log, long *step, long *shown) {
    char *d = NULL;
    size_t n = 0;
    vw_error err;
    if (vw_read_file(&d, &n, log, 0, &err) != VW_OK) return 0;
    const char *a = strstr(d, "interrupted at step ");
    int ok = a && sscanf(a, "interrupted at step %ld", step) == 1;
    for (char *line = strtok(d, "\r\n"); line; line = strtok(NULL, "\r\n"))
        if (strncmp(line, "train ", 6) == 0 && strstr(line, " interrupted"))
            ok &= sscanf(line, "train %ld/", shown) == 1;
    free(d);
    return ok;
}

/* veggie run into out, SIGTERM once ckpt (its first checkpoint) is there; its wait status, or -1
 * when it could not start or ended before a checkpoint. */
static int run_until_checkpoint(const char *out, const char *log, const char *ckpt) {
    pid_t pid = spawn_run(out, log);
    if (pid <= 0) return -1;
    double t0 = vw_time_now();
    int st = 0, gone = 0;
    while (!vw_path_is_file(ckpt) && vw_time_now() - t0 < 120 && !gone)
        gone = waitpid(pid, &st, WNOHANG) == pid, nanosleep(&(struct timespec){0, 5000000}, NULL);
    if (gone) return -1;
    kill(pid, SIGTERM);
    return waitpid(pid, &st, 0) == pid ? st : -1;
}

/* SIGTERM once the first checkpoint is there: exit 130 with the line to go on; run again, it
 * resumes and ends with the bytes of the uninterrupted run's splat (test_run_rerun_and_stamps'). */
static void test_killed_mid_training(void) {
    char out[1200], log[1300], args[4096], ckpt[1300], a[1300], b[1300];
    snprintf(out, sizeof out, "%s/killed", g_dir);
    snprintf(log, sizeof log, "%s/killed.log", g_dir);
    snprintf(ckpt, sizeof ckpt, "%s/run/checkpoint.bin", out);
    int st = run_until_checkpoint(out, log, ckpt);
    VW_REQUIRE(st >= 0);
    VW_CHECK(WIFEXITED(st) && WEXITSTATUS(st) == 130);
    VW_CHECK(vw_test_file_has(log, "veggie run: train: interrupted at step"));
    long step = -1, shown = -2;
    VW_CHECK(interrupted_steps(log, &step, &shown));
    printf("  interrupted at step %ld, the bar's last line %ld/1000\n", step, shown);
    VW_CHECK(step > 0 && step < 1000 && shown == step);
    VW_CHECK(vw_test_file_has(log, "go on with: veggie run"));
    VW_CHECK(vw_path_is_file(ckpt));
    VW_CHECK(!in(out, "run/splat.ply") && !in(out, "stamps/train"));
    snprintf(args, sizeof args, "run '%s' -o '%s' " RUN_ARGS, g_scene, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "going on with"));
    VW_CHECK(vw_test_file_has(log, "resuming"));
    check_outputs(out);
    snprintf(a, sizeof a, "%s/out/run/splat.ply", g_dir);
    snprintf(b, sizeof b, "%s/run/splat.ply", out);
    VW_CHECK(vw_test_same_file(a, b));
}

/* A fresh start under new settings that fails before training (a photo cut short) must not leave
 * the new plan beside the old run's checkpoint: the rerun, the photo mended, trains afresh instead
 * of taking up the old run's Gaussians under the new settings. */
static void test_failed_fresh_start_forgets_checkpoint(void) {
    char out[1200], log[1300], args[4096], ckpt[1300], photo[1300], kept[1400];
    snprintf(out, sizeof out, "%s/replan", g_dir);
    snprintf(log, sizeof log, "%s/replan.log", g_dir);
    snprintf(ckpt, sizeof ckpt, "%s/run/checkpoint.bin", out);
    int st = run_until_checkpoint(out, log, ckpt);
    VW_REQUIRE(st >= 0);
    VW_REQUIRE(vw_path_is_file(ckpt));
    snprintf(photo, sizeof photo, "%s/train/r_0.png", g_scene);
    snprintf(kept, sizeof kept, "%s.kept", photo);
    VW_REQUIRE(rename(photo, kept) == 0);
    char *png = NULL; /* its header (read when the run is planned) whole, its pixels cut short */
    size_t n = 0;
    vw_error err;
    VW_REQUIRE_OK(vw_read_file(&png, &n, kept, 0, &err), &err);
    VW_CHECK_OK(vw_write_file(photo, png, n / 3, &err), &err);
    free(png);
    snprintf(args, sizeof args, "run '%s' -o '%s' " RUN_ARGS " --holdout-every 3", g_scene, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "r_0.png"));
    VW_REQUIRE(rename(kept, photo) == 0);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(!vw_test_file_has(log, "going on with") && !vw_test_file_has(log, "resuming"));
    check_outputs(out);
}

static void copy_file(const char *from, const char *to) {
    char *d = NULL;
    size_t n = 0;
    vw_error err;
    VW_REQUIRE_OK(vw_read_file(&d, &n, from, 0, &err), &err);
    VW_REQUIRE_OK(vw_write_file(to, d, n, &err), &err);
    free(d);
}

/* dir/name -> the scene's name (its images, its points), by absolute path. */
static void link_scene(const char *dir, const char *name) {
    char from[1400], to[1400], abs[4096];
    snprintf(from, sizeof from, "%s/%s", g_scene, name);
    snprintf(to, sizeof to, "%s/%s", dir, name);
    VW_REQUIRE(realpath(from, abs) != NULL);
    VW_REQUIRE(symlink(abs, to) == 0);
}

static int stamp_is(const char *out, const char *stage, const char *text) {
    char p[1400], *d = NULL;
    size_t n = 0;
    vw_error err;
    snprintf(p, sizeof p, "%s/stamps/%s", out, stage);
    int same = vw_read_file(&d, &n, p, 0, &err) == VW_OK && strcmp(d, text) == 0;
    free(d);
    return same;
}

/* The scene's training split alone (transforms_train.json, no test split): every stage runs but
 * eval, whose note says why and how, its stamp says it measured nothing, and the report says so;
 * a rerun skips all; a test split given later runs only eval and the report. */
static void test_no_held_out_views(void) {
    char lone[1200], out[1200], log[1300], args[4096], p[1400], q[1400];
    snprintf(lone, sizeof lone, "%s/lone", g_dir);
    snprintf(out, sizeof out, "%s/lone_out", g_dir);
    snprintf(log, sizeof log, "%s/lone.log", g_dir);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(lone, &err), &err);
    link_scene(lone, "train");
    link_scene(lone, "points3D.ply");
    snprintf(p, sizeof p, "%s/transforms_train.json", g_scene);
    snprintf(q, sizeof q, "%s/transforms_train.json", lone);
    copy_file(p, q);
    snprintf(args, sizeof args,
             "run '%s' -o '%s' --preset quick --iterations 100 --frames 2 --size 48 --spp 1 "
             "--threads 2",
             lone, out);
    VW_REQUIRE(vw_test_veggie(args, log) == 0);
    VW_CHECK(vw_test_file_has(log, "no held-out views to measure it on"));
    VW_CHECK(vw_test_file_has(log, "not evaluated: ") && vw_test_file_has(log, "names every view a training view"));
    VW_CHECK(vw_test_file_has(log, "give it a test split (transforms_test.json beside transforms_train.json)"));
    VW_CHECK(vw_test_file_has(log, "(5 stages run, 0 done earlier; not evaluated: no held-out views)"));
    VW_CHECK(stamp_is(out, "eval", "not evaluated: no held-out views\n"));
    VW_CHECK(!in(out, "run/veggie_eval.json") && in(out, "stamps/report") && in(out, "export/world.glb"));
    snprintf(p, sizeof p, "%s/run/report.html", out);
    VW_CHECK(vw_test_file_has(p, "Not evaluated: training held no view out"));
    long long t_splat = mtime_of(out, "run/splat.ply");
    /* a rerun: nothing runs, the note again */
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "(0 stages run, 5 done earlier; not evaluated: no held-out views)"));
    VW_CHECK(vw_test_file_has(log, "not evaluated: "));
    /* a test split now: training and the turntable stay; the views (now of 14 views), and the
     * stages after them, eval and the report run */
    link_scene(lone, "test");
    snprintf(p, sizeof p, "%s/transforms_test.json", g_scene);
    snprintf(q, sizeof q, "%s/transforms_test.json", lone);
    copy_file(p, q);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "settings changed (was: spp 1 views 12 isolate)"));
    VW_CHECK(vw_test_file_has(log, "(4 stages run, 2 done earlier)"));
    VW_CHECK(t_splat == mtime_of(out, "run/splat.ply") && in(out, "export/world.glb"));
    VW_CHECK(in(out, "run/render/views/test_r_0.png") && in(out, "run/render/views/train_r_0.png"));
    VW_CHECK(in(out, "run/veggie_eval.json") && stamp_is(out, "eval", "spp 1 isolate\n"));
    snprintf(p, sizeof p, "%s/run/report.html", out);
    VW_CHECK(!vw_test_file_has(p, "Not evaluated"));
}

static void test_bad_input(void) {
    char out[1200], log[1300], args[4096], p[1400];
    snprintf(log, sizeof log, "%s/bad.log", g_dir);
    snprintf(out, sizeof out, "%s/bad", g_dir);
    snprintf(args, sizeof args, "run '%s/nothing' -o '%s'", g_dir, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "nothing: no such folder of photos, video file or dataset"));
    VW_CHECK(!vw_path_is_dir(out));
    /* OUT holding other files is refused before anything is written there */
    vw_error err;
    snprintf(p, sizeof p, "%s/mine.txt", out);
    VW_REQUIRE_OK(vw_mkdir_p(out, &err), &err);
    VW_REQUIRE_OK(vw_write_file(p, "x", 1, &err), &err);
    snprintf(args, sizeof args, "run '%s' -o '%s'", g_scene, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "a folder of other files"));
    VW_CHECK(!in(out, "stamps") && !in(out, "run"));
    /* a broken dataset: the train stage names the file */
    char ds[1300];
    snprintf(ds, sizeof ds, "%s/broken", g_dir);
    snprintf(p, sizeof p, "%s/transforms.json", ds);
    VW_REQUIRE_OK(vw_mkdir_p(ds, &err), &err);
    VW_REQUIRE_OK(vw_write_file(p, "{\"frames\": [", 12, &err), &err);
    snprintf(args, sizeof args, "run '%s' -o '%s/bad2' --threads 2", ds, g_dir);
    VW_CHECK_INT(vw_test_veggie(args, log), 1);
    VW_CHECK(vw_test_file_has(log, "veggie run: train: ") && vw_test_file_has(log, "transforms.json"));
    snprintf(args, sizeof args, "run '%s' -o '%s' --preset fast", g_scene, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 2);
    VW_CHECK(vw_test_file_has(log, "--preset"));
}

/* The generated phone capture (demo/capture_scene.h: the sheep on a floor under a sky, half a
 * circle of portrait and landscape frames, no points): a nerfstudio transforms.json goes straight
 * to training from random points, and the world after it is the isolated subject. */
static void test_phone_capture(void) {
    char cap[1200], out[1200], log[1300], args[4096];
    snprintf(cap, sizeof cap, "%s/phone", g_dir);
    snprintf(out, sizeof out, "%s/phone_out", g_dir);
    snprintf(log, sizeof log, "%s/phone.log", g_dir);
    vw_capture_options c = {.n_views = 12, .size = 64, .spp = 4, .detail = 8};
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    VW_REQUIRE(pool != NULL);
    vw_status s = vw_capture_make(cap, &c, pool, &err);
    vw_pool_free(pool);
    VW_REQUIRE_OK(s, &err);
    snprintf(args, sizeof args,
             "run '%s' -o '%s' --preset quick --iterations 30 --frames 2 --size 48 --spp 1 --threads 2", cap, out);
    VW_REQUIRE(vw_test_veggie(args, log) == 0);
    VW_CHECK(vw_test_file_has(log, "a posed dataset: no processing"));
    VW_CHECK(vw_test_file_has(log, "isolation dropped:"));
    const char *outputs[] = {"run/splat.ply",        "run/render/turntable.gif", "run/render/views", "export/world.glb",
                             "run/veggie_eval.json", "run/report.html",          "stamps/report"};
    for (size_t i = 0; i < sizeof outputs / sizeof outputs[0]; i++)
        VW_CHECK(in(out, outputs[i]));
    /* the same capture with no view held out (it names no split): no evaluation, said so; and the
     * full pantry in a colour mix, for training and every world stage */
    snprintf(out, sizeof out, "%s/phone_all", g_dir);
    snprintf(args, sizeof args,
             "run '%s' -o '%s' --preset quick --iterations 30 --frames 2 --size 48 --spp 1 --threads 2 "
             "--holdout-every -1 --assets builtin:full --color mix:0.5",
             cap, out);
    VW_REQUIRE(vw_test_veggie(args, log) == 0);
    VW_CHECK(vw_test_file_has(log, "vegetables builtin:full (--assets), colour mix:0.5 (--color)"));
    VW_CHECK(vw_test_file_has(log, "of 27 vegetables"));
    char p[1400];
    snprintf(p, sizeof p, "%s/stamps/train", out);
    VW_CHECK(vw_test_file_has(p, " holdout-every -1 assets builtin:full\n"));
    snprintf(p, sizeof p, "%s/stamps/export", out);
    VW_CHECK(
        vw_test_file_has(p, "isolate color mix:0.5 light capture photos k likeness flatten 0.6 assets builtin:full\n"));
    snprintf(p, sizeof p, "%s/run/config.json", out);
    VW_CHECK(vw_test_file_has(p, "\"builtin:full\""));
    VW_CHECK(vw_test_file_has(log, "not evaluated: --holdout-every -1 holds no view of"));
    VW_CHECK(vw_test_file_has(log, "(5 stages run, 0 done earlier; not evaluated: no held-out views)"));
    VW_CHECK(in(out, "run/report.html") && !in(out, "run/veggie_eval.json"));
    VW_CHECK(stamp_is(out, "eval", "not evaluated: no held-out views\n"));
    /* render and export of that run without --assets take its pantry from config.json (its
     * splat's vegetable indices point into the 27) */
    snprintf(args, sizeof args, "export '%s/run' -o '%s/export_again'", out, out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "vegetables: builtin:full (the run's, from config.json)"));
    VW_CHECK(vw_test_file_has(log, "of 27 vegetables"));
    snprintf(args, sizeof args, "render '%s/run' --frames 2 --width 32 --height 32 --spp 1 -o '%s/render_again'", out,
             out);
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "vegetables: builtin:full (the run's, from config.json)"));
}

int main(void) {
    if (!getenv("VW_VEGGIE")) {
        printf("skip: VW_VEGGIE not set\n");
        return 0;
    }
    const char *dir = vw_test_tmpdir("test_cmd_run");
    if (!dir) return 1;
    snprintf(g_dir, sizeof g_dir, "%s", dir);
    snprintf(g_scene, sizeof g_scene, "%s/scene", g_dir);
    vw_demo_dataset_options d = {.n_train = 12, .n_test = 2, .size = 64, .spp = 4, .n_points = 2000};
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    if (!pool || vw_demo_make_dataset(g_scene, &d, pool, &err) != VW_OK) {
        printf("cannot make the scene: %s\n", pool ? err.msg : "no pool");
        return 1;
    }
    vw_pool_free(pool);
    VW_RUN(test_run_rerun_and_stamps);
    VW_RUN(test_killed_mid_training);
    VW_RUN(test_failed_fresh_start_forgets_checkpoint);
    VW_RUN(test_phone_capture);
    VW_RUN(test_no_held_out_views);
    VW_RUN(test_bad_input);
    return vw_test_finish();
}
