/* Tests of `veggie train` (src/cli/cmd_train.c) end to end on a nerfstudio-style dataset the test
 * writes (the fixture scene, 8 views of 32x32 PNGs, a transforms.json): the run folder's files,
 * config.json's options, --stop-after then --resume, and bad input (missing data, a broken
 * checkpoint) failing with one message and a non-zero exit. */
#include <cJSON.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/wait.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "data/image.h"
#include "train_fixtures.h"
#include "vw_test.h"

static char g_data[4096];

/* Writes the fixture as transforms.json (camera-to-world, OpenGL axes) plus images/NNN.png. */
static int write_dataset(const char *dir, const fixture *f) {
    vw_error err;
    char path[4096], images[4096];
    vw_path_join(images, sizeof images, dir, "images", NULL);
    if (vw_mkdir_p(images, &err) != VW_OK) return -1;
    cJSON *root = cJSON_CreateObject(), *frames = cJSON_CreateArray();
    const vw_camera *c0 = &f->cams[0];
    cJSON_AddNumberToObject(root, "fl_x", c0->fx);
    cJSON_AddNumberToObject(root, "fl_y", c0->fy);
    cJSON_AddNumberToObject(root, "cx", c0->cx);
    cJSON_AddNumberToObject(root, "cy", c0->cy);
    cJSON_AddNumberToObject(root, "w", c0->width);
    cJSON_AddNumberToObject(root, "h", c0->height);
    for (int v = 0; v < f->n_views; v++) {
        char name[64];
        snprintf(name, sizeof name, "images/%03d.png", v);
        vw_path_join(path, sizeof path, dir, name, NULL);
        if (vw_image_write_png(path, &f->images[v], &err) != VW_OK) return -1;
        const vw_camera *c = &f->cams[v];
        double m[16] = {0};
        for (int r = 0; r < 3; r++) {
            for (int k = 0; k < 3; k++)
                m[4 * r + k] = c->R[3 * k + r] * (k == 0 ? 1 : -1); /* R^T, y and z flipped */
            m[4 * r + 3] = -(c->R[r] * c->t[0] + c->R[3 + r] * c->t[1] + c->R[6 + r] * c->t[2]);
        }
        m[15] = 1;
        cJSON *fr = cJSON_CreateObject(), *rows = cJSON_CreateArray();
        cJSON_AddStringToObject(fr, "file_path", name);
        for (int r = 0; r < 4; r++)
            cJSON_AddItemToArray(rows, cJSON_CreateDoubleArray(m + 4 * r, 4));
        cJSON_AddItemToObject(fr, "transform_matrix", rows);
        cJSON_AddItemToArray(frames, fr);
    }
    cJSON_AddItemToObject(root, "frames", frames);
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    vw_path_join(path, sizeof path, dir, "transforms.json", NULL);
    int rc = vw_write_file(path, text, strlen(text), &err) == VW_OK ? 0 : -1;
    free(text);
    return rc;
}

/* Runs veggie with args, stderr to errfile; returns the exit code. */
static int run_veggie(const char *args, const char *errfile) {
    const char *bin = getenv("VW_VEGGIE");
    if (!bin) return -1;
    char cmd[8192];
    snprintf(cmd, sizeof cmd, "%s %s >/dev/null 2>%s", bin, args, errfile);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* vw_test_tmpdir returns a shared buffer: keep a copy. */
static const char *tmpdir_copy(char *out, size_t size, const char *name) {
    const char *d = vw_test_tmpdir(name);
    if (!d) return NULL;
    snprintf(out, size, "%s", d);
    return out;
}

static void test_run_folder(void) {
    char run_buf[4096];
    const char *run = tmpdir_copy(run_buf, sizeof run_buf, "test_cmd_train/run");
    char log_buf[4096];
    const char *log = tmpdir_copy(log_buf, sizeof log_buf, "test_cmd_train/log");
    VW_REQUIRE(run && log);
    char args[8192], errfile[4096], path[4096];
    vw_path_join(errfile, sizeof errfile, log, "stderr.txt", NULL);
    snprintf(args, sizeof args,
             "train %s -o %s -n 60 -j 2 --init-random 300 --checkpoint-every 20 --eval-every 30 --seed 3", g_data, run);
    VW_REQUIRE(run_veggie(args, errfile) == 0);
    const char *files[] = {"config.json", "metrics.csv", "checkpoint.bin",
                           "splat.ply",   "eval.json",   "eval/000_000.png"};
    for (size_t i = 0; i < sizeof files / sizeof files[0]; i++) {
        vw_path_join(path, sizeof path, run, files[i], NULL);
        if (!vw_path_is_file(path)) vw_test_fail(__FILE__, __LINE__, "missing %s", path);
    }
    vw_path_join(path, sizeof path, run, "config.json", NULL);
    VW_CHECK(vw_test_file_has(path, "\"iterations\":\t60"));
    VW_CHECK(vw_test_file_has(path, "\"densify-grad\""));
    VW_CHECK(vw_test_file_has(path, "\"veggie-dropout\":\t\"repeated\""));
    /* the dataset, given relative to this folder, is named absolute: the run finds it from anywhere */
    char want[4096], text[4096 + 16];
    VW_REQUIRE(realpath(g_data, want) != NULL);
    snprintf(text, sizeof text, "\"data\":\t\"%s\"", want);
    VW_CHECK(g_data[0] != '/' && want[0] == '/' && vw_test_file_has(path, text));
    vw_path_join(path, sizeof path, run, "eval.json", NULL);
    VW_CHECK(vw_test_file_has(path, "\"mean_psnr\""));
    VW_CHECK(vw_test_file_has(path, "\"history\""));
    vw_path_join(path, sizeof path, run, "metrics.csv", NULL);
    VW_CHECK(vw_test_file_has(path, "step,seconds,loss"));
    VW_CHECK(vw_test_file_has(path, "count_carrot"));
    vw_path_join(path, sizeof path, run, "splat.ply", NULL);
    VW_CHECK(vw_test_file_has(path, "property short veggie") || vw_test_file_has(path, "veggie"));
}

/* A pantry folder given relative is named absolute in config.json (kenney:DIR's folder too), so
 * later commands open it from any working folder; the built-in ones stay as they are. */
static void test_pantry_named_absolute(void) {
    char dir_buf[4096];
    const char *dir = tmpdir_copy(dir_buf, sizeof dir_buf, "test_cmd_train/pantry");
    VW_REQUIRE(dir && dir[0] != '/');
    char pantry[4200], run[4200], args[16384], errfile[4300], path[4300], want[PATH_MAX], text[PATH_MAX + 32];
    snprintf(pantry, sizeof pantry, "%s/veg", dir);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(pantry, &err), &err);
    static const char cube[] = "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
                               "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    const char *names[2] = {"cube.obj", "box.obj"};
    for (int k = 0; k < 2; k++) {
        vw_path_join(path, sizeof path, pantry, names[k], NULL);
        VW_REQUIRE_OK(vw_write_file(path, cube, sizeof cube - 1, &err), &err);
    }
    snprintf(run, sizeof run, "%s/run", dir);
    snprintf(errfile, sizeof errfile, "%s/stderr.txt", dir);
    snprintf(args, sizeof args, "train %s -o %s -n 4 --init-random 50 --assets %s", g_data, run, pantry);
    VW_REQUIRE(run_veggie(args, errfile) == 0);
    VW_REQUIRE(realpath(pantry, want) != NULL);
    snprintf(text, sizeof text, "\"assets\":\t\"%s\"", want);
    vw_path_join(path, sizeof path, run, "config.json", NULL);
    VW_CHECK(vw_test_file_has(path, text));
    snprintf(args, sizeof args, "train %s -o %s -n 4 --init-random 50 --assets builtin:full", g_data, run);
    VW_REQUIRE(run_veggie(args, errfile) == 0);
    VW_CHECK(vw_test_file_has(path, "\"assets\":\t\"builtin:full\""));
    /* Another pantry than the run's: the vegetables are chosen again by shape from it (the run's
     * indices, up to 26, are outside the two cubes: every Gaussian kept, the old reading failed on
     * "vegetable 8 outside the catalog"); the run's own pantry keeps them. */
    char out[4300], log[4300], cmd[32768];
    snprintf(out, sizeof out, "%s/export", dir);
    snprintf(log, sizeof log, "%s/export.txt", dir);
    snprintf(cmd, sizeof cmd, "%s export %s -o %s --assets %s --opacity-min 0 >%s 2>&1", getenv("VW_VEGGIE"), run, out,
             pantry, log);
    VW_CHECK_INT(system(cmd), 0);
    VW_CHECK(vw_test_file_has(log, "choosing its vegetables again by shape from"));
    snprintf(args, sizeof args, "%s export %s -o %s --assets builtin:full >%s 2>&1", getenv("VW_VEGGIE"), run, out,
             log);
    VW_CHECK_INT(system(args), 0);
    VW_CHECK(!vw_test_file_has(log, "again by shape"));
    /* a config.json whose pantry is no string: with --assets given, the indices are not trusted */
    snprintf(cmd, sizeof cmd, "sed -i 's/\"assets\":\\t\"builtin:full\"/\"assets\":\\t5/' %s", path);
    VW_REQUIRE(system(cmd) == 0 && vw_test_file_has(path, "\"assets\":\t5"));
    snprintf(cmd, sizeof cmd, "%s export %s -o %s --assets builtin:full >%s 2>&1", getenv("VW_VEGGIE"), run, out, log);
    VW_CHECK_INT(system(cmd), 0);
    VW_CHECK(vw_test_file_has(log, "(unreadable in its config.json): choosing its vegetables again"));
}

static void test_stop_and_resume(void) {
    char run_buf[4096];
    const char *run = tmpdir_copy(run_buf, sizeof run_buf, "test_cmd_train/resume");
    char log_buf[4096];
    const char *log = tmpdir_copy(log_buf, sizeof log_buf, "test_cmd_train/log2");
    VW_REQUIRE(run && log);
    char args[8192], errfile[4096], path[4096];
    vw_path_join(errfile, sizeof errfile, log, "stderr.txt", NULL);
    snprintf(args, sizeof args, "train %s -o %s -n 40 --init-random 200 --no-veggie --stop-after 25", g_data, run);
    VW_REQUIRE(run_veggie(args, errfile) == 0);
    vw_path_join(path, sizeof path, run, "splat.ply", NULL);
    VW_CHECK(!vw_path_is_file(path)); /* not finished: no splat yet */
    snprintf(args, sizeof args, "train %s --resume %s", g_data, run);
    VW_REQUIRE(run_veggie(args, errfile) == 0);
    VW_CHECK(vw_test_file_has(errfile, "resuming"));
    VW_CHECK(vw_test_file_has(errfile, "at step 25"));
    VW_CHECK(vw_path_is_file(path));
    vw_path_join(path, sizeof path, run, "metrics.csv", NULL);
    VW_CHECK(vw_test_file_has(path, "\n40,"));
    /* a damaged checkpoint is refused, naming it */
    vw_path_join(path, sizeof path, run, "checkpoint.bin", NULL);
    vw_error err;
    VW_REQUIRE_OK(vw_write_file(path, "junk", 4, &err), &err);
    VW_CHECK(run_veggie(args, errfile) == 1);
    VW_CHECK(vw_test_file_has(errfile, "checkpoint.bin: not a veggie checkpoint"));
}

/* -o into a folder of other files is refused before anything is written; into an earlier run it
 * replaces that run's outputs (no stale evaluation images or files are left among the new). */
static void test_output_folder_rules(void) {
    char dir_buf[4096], log_buf[4096];
    const char *dir = tmpdir_copy(dir_buf, sizeof dir_buf, "test_cmd_train/not_a_run");
    const char *log = tmpdir_copy(log_buf, sizeof log_buf, "test_cmd_train/log4");
    VW_REQUIRE(dir && log);
    char args[8192], errfile[4096], path[4096];
    vw_error err;
    vw_path_join(errfile, sizeof errfile, log, "stderr.txt", NULL);
    vw_path_join(path, sizeof path, dir, "holiday.jpg", NULL);
    VW_REQUIRE_OK(vw_write_file(path, "photo", 5, &err), &err);
    snprintf(args, sizeof args, "train %s -o %s -n 10 --init-random 100", g_data, dir);
    VW_CHECK(run_veggie(args, errfile) == 1);
    VW_CHECK(vw_test_file_has(errfile, "not a run"));
    VW_CHECK(vw_test_file_has(errfile, "config.json"));
    VW_CHECK(vw_path_is_file(path));
    vw_path_join(path, sizeof path, dir, "config.json", NULL);
    VW_CHECK(!vw_path_is_file(path));

    char run_buf[4096];
    const char *run = tmpdir_copy(run_buf, sizeof run_buf, "test_cmd_train/rerun");
    VW_REQUIRE(run);
    snprintf(args, sizeof args, "train %s -o %s -n 12 --init-random 100 --no-veggie", g_data, run);
    VW_REQUIRE(run_veggie(args, errfile) == 0);
    const char *stale[] = {"eval/999_stale.png", "veggie_eval.json", "eval_veggie/000_000.png"};
    vw_path_join(path, sizeof path, run, "eval_veggie", NULL);
    VW_REQUIRE_OK(vw_mkdir_p(path, &err), &err);
    for (size_t i = 0; i < sizeof stale / sizeof stale[0]; i++) {
        vw_path_join(path, sizeof path, run, stale[i], NULL);
        VW_REQUIRE_OK(vw_write_file(path, "old", 3, &err), &err);
    }
    VW_REQUIRE(run_veggie(args, errfile) == 0);
    for (size_t i = 0; i < sizeof stale / sizeof stale[0]; i++) {
        vw_path_join(path, sizeof path, run, stale[i], NULL);
        if (vw_path_is_file(path)) vw_test_fail(__FILE__, __LINE__, "%s left by the earlier run", path);
    }
    vw_path_join(path, sizeof path, run, "eval/000_000.png", NULL);
    VW_CHECK(vw_path_is_file(path));
    /* eval names the held-out view as training did, and leaves no earlier image beside its own */
    vw_path_join(path, sizeof path, run, "eval/999_stale.png", NULL);
    VW_REQUIRE_OK(vw_write_file(path, "old", 3, &err), &err);
    snprintf(args, sizeof args, "eval %s --spp 1", run);
    VW_REQUIRE(run_veggie(args, errfile) == 0);
    VW_CHECK(!vw_path_is_file(path));
    vw_path_join(path, sizeof path, run, "eval/000_000.png", NULL);
    VW_CHECK(vw_path_is_file(path));
}

/* --help prints the defaults from the library's defaults struct. */
static void test_help_defaults(void) {
    char log_buf[4096];
    const char *log = tmpdir_copy(log_buf, sizeof log_buf, "test_cmd_train/log5");
    VW_REQUIRE(log);
    char cmd[8192], out[4096];
    vw_path_join(out, sizeof out, log, "help.txt", NULL);
    snprintf(cmd, sizeof cmd, "%s train --help >%s 2>&1", getenv("VW_VEGGIE"), out);
    VW_REQUIRE(system(cmd) == 0);
    VW_CHECK(vw_test_file_has(out, "training steps [default 30000]"));
    VW_CHECK(vw_test_file_has(out, "weight of 1-SSIM in the loss [default 0.2]"));
    VW_CHECK(vw_test_file_has(out, "(repeated|single|none) [default repeated]"));
    VW_CHECK(vw_test_file_has(out, "steps between refinements [default 100]"));
}

static void test_bad_input(void) {
    char log_buf[4096];
    const char *log = tmpdir_copy(log_buf, sizeof log_buf, "test_cmd_train/log3");
    VW_REQUIRE(log);
    char errfile[4096];
    vw_path_join(errfile, sizeof errfile, log, "stderr.txt", NULL);
    VW_CHECK(run_veggie("train /nonexistent/scene -o /tmp/vw_never", errfile) == 1);
    VW_CHECK(vw_test_file_has(errfile, "/nonexistent/scene"));
    VW_CHECK(!vw_path_is_dir("/tmp/vw_never"));
    VW_CHECK(run_veggie("train", errfile) == 2);
    char args[8192];
    snprintf(args, sizeof args, "train %s -o %s/x --iterations -5", g_data, log);
    VW_CHECK(run_veggie(args, errfile) == 2);
    VW_CHECK(vw_test_file_has(errfile, "--iterations"));
}

int main(void) {
    vw_log_set(NULL, NULL);
    fixture f;
    if (fixture_make(&f, 80, 8, 32, 13) != 0) return 1;
    char dir_buf[4096];
    const char *dir = tmpdir_copy(dir_buf, sizeof dir_buf, "test_cmd_train/data");
    if (!dir || write_dataset(dir, &f) != 0) return 1;
    snprintf(g_data, sizeof g_data, "%s", dir);
    fixture_free(&f);
    VW_RUN(test_run_folder);
    VW_RUN(test_stop_and_resume);
    VW_RUN(test_pantry_named_absolute);
    VW_RUN(test_output_folder_rules);
    VW_RUN(test_help_defaults);
    VW_RUN(test_bad_input);
    return vw_test_finish();
}
