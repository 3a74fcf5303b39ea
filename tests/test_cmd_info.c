/* `veggie info` (the binary, via VW_VEGGIE) on generated inputs: a dataset, a splat .ply with
 * vegetables, a point cloud, a run folder; bad input exits 1 with "veggie info: <file>: <problem>",
 * bad usage exits 2. */
#include <sys/wait.h>

#include "core/gaussians.h"
#include "data/splat_ply.h"
#include "scene_fixtures.h"
#include "vw_test.h"

static char g_dir[4096];
static const char *g_veggie;

/* Runs `veggie info ARGS`, returns the exit code and the output (stdout + stderr) in out. */
static int run_info(char *out, size_t size, const char *args) {
    char cmd[8192], log[4200];
    snprintf(log, sizeof log, "%s/out.txt", g_dir);
    snprintf(cmd, sizeof cmd, "'%s' info %s > '%s' 2>&1", g_veggie, args, log);
    int st = system(cmd);
    out[0] = 0;
    FILE *fp = fopen(log, "rb");
    if (fp) {
        size_t n = fread(out, 1, size - 1, fp);
        out[n] = 0;
        fclose(fp);
    }
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

#define CHECK_HAS(text, needle)                                                                                        \
    do {                                                                                                               \
        if (strstr((text), (needle)))                                                                                  \
            vw_test_passed_checks++;                                                                                   \
        else                                                                                                           \
            vw_test_fail(__FILE__, __LINE__, "output lacks \"%s\":\n%s", (needle), (text));                            \
    } while (0)

static void test_info_dataset(void) {
    char ds[4200], args[8400], out[16384];
    snprintf(ds, sizeof ds, "%s/ds", g_dir);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(ds, &err), &err);
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "fl_x", 30);
    cJSON_AddNumberToObject(root, "fl_y", 31);
    cJSON_AddNumberToObject(root, "cx", 12);
    cJSON_AddNumberToObject(root, "cy", 9);
    cJSON_AddNumberToObject(root, "w", 24);
    cJSON_AddNumberToObject(root, "h", 18);
    cJSON_AddNumberToObject(root, "k1", 0.01);
    cJSON *frames = cJSON_AddArrayToObject(root, "frames");
    for (int k = 0; k < 10; k++) {
        char name[32];
        snprintf(name, sizeof name, "f%d.png", k);
        if (k != 4) fx_write_png(ds, name, 24, 18, 3, k);
        cJSON_AddItemToArray(frames, fx_frame(name, k));
    }
    fx_write_json(ds, "transforms.json", root);
    snprintf(args, sizeof args, "'%s'", ds);
    VW_CHECK_INT(run_info(out, sizeof out, args), 0);
    CHECK_HAS(out, "instant-ngp transforms.json");
    CHECK_HAS(out, "9 found, 10 listed, 1 missing");
    CHECK_HAS(out, "train 7, val 0, test 2");
    CHECK_HAS(out, "24x18 (all views)");
    CHECK_HAS(out, "fx 30.0000 fy 31.0000 cx 12.0000 cy 9.0000 px (shared by all views)");
    CHECK_HAS(out, "OpenCV k1 0.01 k2 0 k3 0 p1 0 p2 0 on 9 of 9 views");
    CHECK_HAS(out, "all 9 headers read");
    /* --downscale changes the memory estimate: 9 x 12 x 9 x 3 floats */
    snprintf(args, sizeof args, "'%s' --downscale 2 --holdout-every -1", ds);
    VW_CHECK_INT(run_info(out, sizeof out, args), 0);
    CHECK_HAS(out, "train 9, val 0, test 0");
    CHECK_HAS(out, "11.7 kB"); /* 9 views x 12 x 9 pixels x 3 floats */
    /* An image that no longer matches its camera: exit 1 naming it. */
    fx_write_png(ds, "f7.png", 20, 18, 3, 7);
    snprintf(args, sizeof args, "'%s'", ds);
    VW_CHECK_INT(run_info(out, sizeof out, args), 1);
    CHECK_HAS(out, "veggie info: ");
    CHECK_HAS(out, "f7.png: image is 20x18 but its camera (f7.png) says 24x18");
}

static void test_info_splat_and_run(void) {
    char run[4200], args[8400], out[16384], path[4300];
    snprintf(run, sizeof run, "%s/run", g_dir);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(run, &err), &err);
    vw_splat sp;
    memset(&sp, 0, sizeof sp);
    enum { N = 200 };
    VW_REQUIRE_OK(vw_gaussians_init(&sp.g, N, N, &err), &err);
    sp.sh_degree = 1;
    int16_t veg[N];
    uint8_t perm[N];
    for (int i = 0; i < N; i++) {
        for (int k = 0; k < 3; k++)
            vw_means(&sp.g)[i * 3 + k] = (float)(i % 10) - 4.5f + (float)k;
        vw_quats(&sp.g)[i * 4] = 1;
        vw_opacity(&sp.g)[i] = i < 50 ? -5.0f : 2.0f;
        veg[i] = (int16_t)(i < 20 ? -1 : i % 3);
        perm[i] = (uint8_t)(i % 6);
    }
    sp.assign.veggie = veg;
    sp.assign.perm = perm;
    snprintf(path, sizeof path, "%s/splat.ply", run);
    VW_REQUIRE_OK(vw_splat_write(path, &sp, &err), &err);
    vw_gaussians_free(&sp.g);
    snprintf(args, sizeof args, "'%s'", path);
    VW_CHECK_INT(run_info(out, sizeof out, args), 0);
    CHECK_HAS(out, "gaussians:   200");
    CHECK_HAS(out, "sh degree:   1");
    CHECK_HAS(out, "bounds:      (-4.500 -3.500 -2.500) .. (4.500 5.500 6.500)");
    CHECK_HAS(out, "150 (75.0 %) at 0.1 or more");
    CHECK_HAS(out, "180 assigned, 20 none");
    CHECK_HAS(out, "0 apple                   60   30.0 %");
    /* The run folder: its config's settings, then the splat. */
    fx_write_text(run, "config.json", "{\"data\": \"somewhere\", \"iterations\": 3000, \"resolved\": {\"width\": 64}}");
    snprintf(args, sizeof args, "'%s'", run);
    VW_CHECK_INT(run_info(out, sizeof out, args), 0);
    CHECK_HAS(out, "run:         ");
    CHECK_HAS(out, "iterations: 3000");
    CHECK_HAS(out, "resolved.width: 64");
    CHECK_HAS(out, "gaussians:   200");
    CHECK_HAS(out, "(names from the run's pantry, builtin)");
    CHECK_HAS(out, "0 apple                   60   30.0 %");
    /* A run trained with another pantry (--assets DIR): its vegetables are named from it. */
    char pantry[4300], cfg[8800];
    snprintf(pantry, sizeof pantry, "%s/pantry", g_dir);
    VW_REQUIRE_OK(vw_mkdir_p(pantry, &err), &err);
    static const char cube[] = "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\n"
                               "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    const char *names[3] = {"kiwi.obj", "lime.obj", "plum.obj"};
    for (int k = 0; k < 3; k++)
        fx_write_text(pantry, names[k], cube);
    snprintf(cfg, sizeof cfg, "{\"data\": \"somewhere\", \"options\": {\"assets\": \"%s\"}}", pantry);
    fx_write_text(run, "config.json", cfg);
    VW_CHECK_INT(run_info(out, sizeof out, args), 0);
    CHECK_HAS(out, "(names from the run's pantry, ");
    CHECK_HAS(out, "0 kiwi                    60   30.0 %");
    /* A point cloud is summarised as one. */
    fx_write_text(g_dir, "pc.ply",
                  "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
                  "end_header\n0 0 0\n1 2 3\n");
    snprintf(args, sizeof args, "'%s/pc.ply'", g_dir);
    VW_CHECK_INT(run_info(out, sizeof out, args), 0);
    CHECK_HAS(out, "count:       2 (a point cloud, not a splat");
}

static void test_info_bad_input(void) {
    char args[8400], out[16384];
    snprintf(args, sizeof args, "'%s/none'", g_dir);
    VW_CHECK_INT(run_info(out, sizeof out, args), 1);
    CHECK_HAS(out, "veggie info: ");
    CHECK_HAS(out, "/none: no such file or folder");
    fx_write_text(g_dir, "broken.ply",
                  "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nend_header\n");
    snprintf(args, sizeof args, "'%s/broken.ply'", g_dir);
    VW_CHECK_INT(run_info(out, sizeof out, args), 1);
    CHECK_HAS(out, "veggie info: ");
    CHECK_HAS(out, "broken.ply: ");
    fx_write_text(g_dir, "transforms.json", "{\"frames\": [");
    snprintf(args, sizeof args, "'%s/transforms.json'", g_dir);
    VW_CHECK_INT(run_info(out, sizeof out, args), 1);
    CHECK_HAS(out, "transforms.json: bad JSON");
    /* A COLMAP model whose images/ folder is missing: exit 1 saying so, no zero-view summary. */
    char colmap[4200];
    snprintf(colmap, sizeof colmap, "%s/colmap/sparse/0", g_dir);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(colmap, &err), &err);
    fx_write_text(colmap, "cameras.txt", "1 PINHOLE 64 48 50 50 32 24\n");
    fx_write_text(colmap, "images.txt", "1 1 0 0 0 0 0 4 1 a.png\n\n2 1 0 0 0 1 0 4 1 b.png\n\n");
    fx_write_text(colmap, "points3D.txt", "");
    snprintf(args, sizeof args, "'%s/colmap'", g_dir);
    VW_CHECK_INT(run_info(out, sizeof out, args), 1);
    CHECK_HAS(out, "veggie info: ");
    CHECK_HAS(out, "no images found: 2 listed");
    VW_CHECK(strstr(out, "1.797e308") == NULL && strstr(out, "views:") == NULL);
    VW_CHECK_INT(run_info(out, sizeof out, ""), 2);
    VW_CHECK_INT(run_info(out, sizeof out, "--no-such-option x"), 2);
    VW_CHECK_INT(run_info(out, sizeof out, "x --downscale 0"), 2);
    VW_CHECK_INT(run_info(out, sizeof out, "--help"), 0);
    CHECK_HAS(out, "usage: veggie info PATH");
}

int main(void) {
    g_veggie = getenv("VW_VEGGIE");
    if (!g_veggie || !*g_veggie) {
        printf("VW_VEGGIE is not set: run through ctest\n");
        return 1;
    }
    const char *d = vw_test_tmpdir("test_cmd_info");
    if (!d) return 1;
    snprintf(g_dir, sizeof g_dir, "%s", d);
    VW_RUN(test_info_dataset);
    VW_RUN(test_info_splat_and_run);
    VW_RUN(test_info_bad_input);
    return vw_test_finish();
}
