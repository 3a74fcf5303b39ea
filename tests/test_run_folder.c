/* Tests of the run-folder rules (pipeline/run_folder.h) and of the commands that take a run: a
 * folder that is no run is named as such, with what a run folder holds, by `render` and `eval`;
 * a new run refuses a folder of other files; an earlier run's outputs are cleared. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "core/fileio.h"
#include "pipeline/run_folder.h"
#include "vw_test.h"

static void put(const char *dir, const char *name, const char *text) {
    char path[4096];
    vw_error err;
    vw_path_join(path, sizeof path, dir, name, NULL);
    if (vw_write_file(path, text, strlen(text), &err) != VW_OK) vw_test_fail(__FILE__, __LINE__, "%s", err.msg);
}

static void test_states(void) {
    char dir[4096], sub[4096];
    snprintf(dir, sizeof dir, "%s", vw_test_tmpdir("test_run_folder/states"));
    vw_error err;
    vw_path_join(sub, sizeof sub, dir, "absent", NULL);
    VW_CHECK_INT(vw_run_state_of(sub), VW_RUN_ABSENT);
    VW_CHECK_OK(vw_run_check_new(sub, &err), &err);
    VW_CHECK(vw_run_check(sub, &err) != VW_OK && strstr(err.msg, "no such run folder"));
    VW_CHECK_INT(vw_run_state_of(dir), VW_RUN_ABSENT); /* empty */
    put(dir, "notes.txt", "mine");
    VW_CHECK_INT(vw_run_state_of(dir), VW_RUN_NOT_A_RUN);
    VW_CHECK(vw_run_check_new(dir, &err) != VW_OK && strstr(err.msg, "not a run"));
    VW_CHECK(vw_run_check(dir, &err) != VW_OK && strstr(err.msg, "not a run folder") &&
             strstr(err.msg, "config.json and splat.ply"));
    put(dir, "config.json", "{\"data\": \"scene\", \"options\": {}}");
    VW_CHECK_INT(vw_run_state_of(dir), VW_RUN_STARTED);
    VW_CHECK_OK(vw_run_check(dir, &err), &err);
    VW_CHECK_OK(vw_run_check_new(dir, &err), &err);
    put(dir, "splat.ply", "ply");
    VW_CHECK_INT(vw_run_state_of(dir), VW_RUN_TRAINED);
    vw_run_config c;
    VW_REQUIRE_OK(vw_run_config_read(&c, dir, &err), &err);
    VW_CHECK_STR(c.data, "scene");
    vw_run_config_free(&c);
    put(dir, "config.json", "{\"options\": 3}");
    VW_CHECK(vw_run_config_read(&c, dir, &err) == VW_ERR_FORMAT && strstr(err.msg, "config.json"));
}

/* A run's pantry from its config.json; a config that cannot say is refused, not taken for none. */
static void test_run_assets(void) {
    char dir[VW_PATH_MAX], spec[64] = "x";
    snprintf(dir, sizeof dir, "%s", vw_test_tmpdir("test_run_folder/assets"));
    vw_error err;
    VW_CHECK_OK(vw_run_assets(spec, sizeof spec, dir, &err), &err); /* an empty folder: no run */
    VW_CHECK_STR(spec, "");
    VW_CHECK_OK(vw_run_assets(spec, sizeof spec, NULL, &err), &err);
    put(dir, "config.json", "{\"data\": \"scene\", \"options\": {}}");
    VW_CHECK_OK(vw_run_assets(spec, sizeof spec, dir, &err), &err); /* a run that names none */
    VW_CHECK_STR(spec, "");
    put(dir, "config.json", "{\"data\": \"scene\", \"options\": {\"assets\": null}}");
    VW_CHECK_OK(vw_run_assets(spec, sizeof spec, dir, &err), &err); /* as train writes it */
    VW_CHECK_STR(spec, "");
    put(dir, "config.json", "{\"data\": \"scene\", \"options\": {\"assets\": \"kenney:food\"}}");
    VW_CHECK_OK(vw_run_assets(spec, sizeof spec, dir, &err), &err);
    VW_CHECK_STR(spec, "kenney:food");
    VW_CHECK_FAILS(vw_run_assets(spec, 8, dir, &err), &err, VW_ERR_ARG, "\"assets\" is 11 bytes, more than the 7");
    VW_CHECK_STR(spec, "");
    put(dir, "config.json", "{\"data\": \"scene\", \"options\": {\"assets\": 3}}");
    VW_CHECK_FAILS(vw_run_assets(spec, sizeof spec, dir, &err), &err, VW_ERR_FORMAT,
                   "config.json: \"assets\" is not a");
    put(dir, "config.json", "{\"options\": 3}");
    VW_CHECK_FAILS(vw_run_assets(spec, sizeof spec, dir, &err), &err, VW_ERR_FORMAT, "not a run's config.json");
}

static void test_clear_outputs(void) {
    char dir[4096], sub[4096], path[4096];
    snprintf(dir, sizeof dir, "%s", vw_test_tmpdir("test_run_folder/clear"));
    vw_error err;
    vw_path_join(sub, sizeof sub, dir, "eval", NULL);
    VW_REQUIRE_OK(vw_mkdir_p(sub, &err), &err);
    put(dir, "config.json", "{}");
    put(dir, "splat.ply", "ply");
    put(dir, "veggie_eval.json", "{}");
    put(dir, "mine.txt", "keep");
    put(sub, "008_0008.png", "png");
    put(sub, "notes.txt", "keep");
    VW_REQUIRE_OK(vw_run_clear_outputs(dir, &err), &err);
    const char *gone[] = {"splat.ply", "veggie_eval.json", "eval/008_0008.png"};
    const char *kept[] = {"config.json", "mine.txt", "eval/notes.txt"};
    for (int i = 0; i < 3; i++) {
        vw_path_join(path, sizeof path, dir, gone[i], NULL);
        if (vw_path_is_file(path)) vw_test_fail(__FILE__, __LINE__, "%s not removed", path);
        vw_path_join(path, sizeof path, dir, kept[i], NULL);
        if (!vw_path_is_file(path)) vw_test_fail(__FILE__, __LINE__, "%s removed", path);
    }
}

static int run_veggie(const char *args, const char *errfile) {
    const char *bin = getenv("VW_VEGGIE");
    if (!bin) return -1;
    char cmd[3 * VW_PATH_MAX + 64];
    snprintf(cmd, sizeof cmd, "%s %s >/dev/null 2>%s", bin, args, errfile);
    int st = system(cmd);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

/* render and eval on a folder that exists but is no run say so, and what a run folder holds. */
static void test_commands_name_a_non_run(void) {
    char dir[VW_PATH_MAX], errfile[VW_PATH_MAX], args[VW_PATH_MAX];
    vw_error err;
    VW_REQUIRE_OK(vw_path_join(errfile, sizeof errfile, vw_test_tmpdir("test_run_folder/log"), "stderr.txt", &err),
                  &err);
    snprintf(dir, sizeof dir, "%s", vw_test_tmpdir("test_run_folder/photos"));
    put(dir, "a.jpg", "jpeg");
    const char *cmds[] = {"render", "eval", "export"};
    for (int i = 0; i < 3; i++) {
        if (snprintf(args, sizeof args, "%s %s%s", cmds[i], dir, i == 2 ? " -o /tmp/vw_never_export" : "") >=
            (int)sizeof args)
            continue;
        VW_CHECK_INT(run_veggie(args, errfile), 1);
        if (!vw_test_file_has(errfile, "not a run folder") || !vw_test_file_has(errfile, "config.json and splat.ply"))
            vw_test_fail(__FILE__, __LINE__, "veggie %s on a folder of photos: no clear message", cmds[i]);
        VW_CHECK(!vw_test_file_has(errfile, "no such file"));
        VW_CHECK(!vw_test_file_has(errfile, "cannot open"));
    }
    /* a run whose training stopped: render says so */
    put(dir, "config.json", "{\"data\": \"scene\", \"options\": {}}");
    if (snprintf(args, sizeof args, "render %s", dir) >= (int)sizeof args) return;
    VW_CHECK_INT(run_veggie(args, errfile), 1);
    VW_CHECK(vw_test_file_has(errfile, "no splat.ply yet") && vw_test_file_has(errfile, "--resume"));
}

int main(void) {
    VW_RUN(test_states);
    VW_RUN(test_run_assets);
    VW_RUN(test_clear_outputs);
    VW_RUN(test_commands_name_a_non_run);
    return vw_test_finish();
}
