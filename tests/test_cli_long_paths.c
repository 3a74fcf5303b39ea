/* test_cli_long_paths.c: a command given a folder whose files' paths would pass VW_PATH_MAX
 * (the binary, via VW_VEGGIE) exits 1 with one message naming the path and its length, before
 * writing anything; a path far past the limit is shown by its two ends, not cut to nothing. train -o
 * and run -o with a folder that leaves no room for a run's files are refused before they make it
 * (they used to leave an empty folder behind). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "scene_fixtures.h"
#include "vw_test.h"

static char g_log[VW_PATH_MAX];

/* A path of len bytes below root, in folders of at most 200 characters. */
static void long_path(char *out, size_t size, const char *root, size_t len) {
    snprintf(out, size, "%s", root);
    while (strlen(out) + 1 < len) {
        size_t n = strlen(out), seg = len - n - 1 < 200 ? len - n - 1 : 200;
        out[n] = '/';
        memset(out + n + 1, 'd', seg);
        out[n + 1 + seg] = 0;
    }
}

/* demo -o DIR with DIR/scene/transforms_test.json past the limit: refused before the folder is made
 * (it used to render the scene first and then fail with "cannot write: File name too long"). */
static void test_demo_output_too_long(void) {
    const char *root = vw_test_tmpdir("test_cli_long_paths/demo");
    VW_REQUIRE(root);
    static char out[VW_PATH_MAX + 64], args[2 * VW_PATH_MAX];
    long_path(out, sizeof out, root, VW_PATH_MAX - 20);
    snprintf(args, sizeof args, "demo --quick -o '%s'", out);
    VW_CHECK_INT(vw_test_veggie(args, g_log), 1);
    char *text = vw_test_read(g_log);
    VW_REQUIRE(text);
    printf("  %.200s...\n", text);
    VW_CHECK(strncmp(text, "veggie demo: ", 13) == 0);
    VW_CHECK(strstr(text, "/scene: path to transforms_test.json is 4103 bytes, more than the 4095 allowed") != NULL);
    VW_CHECK(strstr(text, "...") != NULL);               /* the folder's 4082 bytes by their two ends */
    VW_CHECK(strchr(text, '\n') == strrchr(text, '\n')); /* one line */
    free(text);
    VW_CHECK(!vw_path_is_dir(out));
}

/* demo -o with a folder itself past the limit: named by its ends with its length. */
static void test_demo_output_far_too_long(void) {
    const char *root = vw_test_tmpdir("test_cli_long_paths/far");
    VW_REQUIRE(root);
    static char out[VW_PATH_MAX + 1200], args[VW_PATH_MAX + 1300];
    long_path(out, sizeof out, root, VW_PATH_MAX + 1000);
    snprintf(args, sizeof args, "demo --quick -o '%s'", out);
    VW_CHECK_INT(vw_test_veggie(args, g_log), 1);
    char *text = vw_test_read(g_log);
    VW_REQUIRE(text);
    char want[64];
    snprintf(want, sizeof want, "is %zu bytes, more than the 4095 allowed\n", strlen(out));
    VW_CHECK(strstr(text, want) != NULL);
    VW_CHECK(strstr(text, "veggie demo: path to tmp/test_cli_long_paths/far/ddd") == text);
    free(text);
}

/* A two-view NeRF-synthetic dataset of 32x24 photos. */
static void tiny_dataset(const char *dir) {
    cJSON *root = cJSON_CreateObject(), *frames = cJSON_AddArrayToObject(root, "frames");
    cJSON_AddNumberToObject(root, "camera_angle_x", 0.8);
    for (int k = 0; k < 2; k++) {
        char name[32];
        snprintf(name, sizeof name, "./v%d", k);
        cJSON_AddItemToArray(frames, fx_frame(name, k));
        snprintf(name, sizeof name, "v%d.png", k);
        VW_REQUIRE(fx_write_png(dir, name, 32, 24, 3, k) == 0);
    }
    VW_REQUIRE(fx_write_json(dir, "transforms.json", root) == 0);
}

/* train -o, run -o and demo -o with 3900 bytes of folder: refused, naming it, and nothing made. */
static void test_run_folder_without_room(void) {
    const char *root = vw_test_tmpdir("test_cli_long_paths/train");
    VW_REQUIRE(root);
    static char data[VW_PATH_MAX], out[VW_PATH_MAX + 64], args[3 * VW_PATH_MAX];
    snprintf(data, sizeof data, "%s/data", root);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(data, &err), &err);
    tiny_dataset(data);
    long_path(out, sizeof out, root, 3900);
    const char *cmds[3] = {"train '%s' -o '%s' -n 2", "run '%s' -o '%s' -n 2", "demo --quick%.0s -o '%s'"};
    for (int c = 0; c < 3; c++) {
        snprintf(args, sizeof args, cmds[c], data, out);
        VW_CHECK_INT(vw_test_veggie(args, g_log), 1);
        char *text = vw_test_read(g_log);
        VW_REQUIRE(text);
        printf("  %.160s...\n", text);
        VW_CHECK(strstr(text, c < 2 ? "is 3900 bytes: the files under it need"
                                    : "/run: path is 3904 bytes: the files") != NULL);
        free(text);
        VW_CHECK(!vw_path_is_dir(out));
    }
}

int main(void) {
    const char *dir = vw_test_tmpdir("test_cli_long_paths");
    if (!dir) return 1;
    snprintf(g_log, sizeof g_log, "%s/out.txt", dir);
    VW_RUN(test_demo_output_too_long);
    VW_RUN(test_demo_output_far_too_long);
    VW_RUN(test_run_folder_without_room);
    return vw_test_finish();
}
