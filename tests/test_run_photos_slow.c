/* test_run_photos_slow.c: `veggie run` on a folder of photos, with COLMAP for real and no shared
 * data: the built-in sheep in a textured room (demo/backdrop.h) photographed from 36 cameras on a
 * ring, 10 degrees apart (the walk around the subject test_process_slow registers), goes through
 * every stage: process into OUT/data, training on it, the subject's world, turntable, views,
 * export, evaluation, report; a rerun skips all seven. Kept small (224 px photos, 100 steps): about
 * 70 s of CPU, COLMAP's exhaustive matching of the 630 pairs most of it (4 minutes of wall time
 * measured on a 2-core machine at a load of 10-15). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "capture/spawn.h"
#include "core/fileio.h"
#include "core/progress.h"
#include "demo/dataset.h"
#include "vw_test.h"

enum { N_VIEWS = 36, SIZE = 224 };

static char g_dir[1024], g_scene[1100];

static int in(const char *dir, const char *name) {
    char p[2400];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    return vw_path_is_file(p) || vw_path_is_dir(p);
}

static vw_status copy_file(const char *dst, const char *src, vw_error *err) {
    char *data;
    size_t n;
    vw_status s = vw_read_file(&data, &n, src, 0, err);
    if (s == VW_OK) s = vw_write_file(dst, data, n, err);
    free(data);
    return s;
}

static void test_photos_to_world(void) {
    char photos[1200], out[1200], log[1300], args[4096];
    snprintf(photos, sizeof photos, "%s/photos", g_dir);
    snprintf(out, sizeof out, "%s/out", g_dir);
    snprintf(log, sizeof log, "%s/run.log", g_dir);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(photos, &err), &err);
    for (int i = 0; i < N_VIEWS; i++) {
        char src[2400], dst[2400];
        snprintf(src, sizeof src, "%s/test/r_%d.png", g_scene, i);
        snprintf(dst, sizeof dst, "%s/r_%d.png", photos, i);
        VW_REQUIRE_OK(copy_file(dst, src, &err), &err);
    }
    snprintf(args, sizeof args,
             "run '%s' -o '%s' --preset quick --iterations 100 --frames 2 --size 48 --spp 1 --threads 2", photos, out);
    double t0 = vw_time_now();
    int rc = vw_test_veggie(args, log);
    printf("  veggie run on %d photos: exit %d in %.1f s\n", N_VIEWS, rc, vw_time_now() - t0);
    VW_REQUIRE(rc == 0);
    VW_CHECK(vw_test_file_has(log, "a folder of photos: poses first"));
    VW_CHECK(vw_test_file_has(log, "images registered"));
    VW_CHECK(vw_test_file_has(log, "(7 stages run, 0 done earlier)"));
    const char *outputs[] = {"data/sparse/0",
                             "data/images/r_0.png",
                             "data/colmap/log.txt",
                             "stamps/process",
                             "run/splat.ply",
                             "run/veggie_eval.json",
                             "run/render/turntable.gif",
                             "run/render/views",
                             "export/world.glb",
                             "run/report.html",
                             "stamps/report"};
    for (size_t i = 0; i < sizeof outputs / sizeof outputs[0]; i++) {
        if (!in(out, outputs[i])) printf("  missing %s/%s\n", out, outputs[i]);
        VW_CHECK(in(out, outputs[i]));
    }
    VW_CHECK(
        vw_test_file_has(log, "/data (the run's, from config.json)")); /* the world's cameras: the processed ones */
    t0 = vw_time_now();
    VW_CHECK_INT(vw_test_veggie(args, log), 0);
    VW_CHECK(vw_test_file_has(log, "(0 stages run, 7 done earlier)"));
    VW_CHECK(vw_time_now() - t0 < 10); /* no COLMAP again */
}

int main(void) {
    char p[4096];
    if (!getenv("VW_VEGGIE") || !vw_program_find(p, sizeof p, "colmap")) {
        printf("skipped: colmap is not installed (sudo apt-get install colmap) or VW_VEGGIE not set\n");
        return 0;
    }
    const char *dir = vw_test_tmpdir("test_run_photos_slow");
    if (!dir) return 1;
    snprintf(g_dir, sizeof g_dir, "%s", dir);
    snprintf(g_scene, sizeof g_scene, "%s/scene", g_dir);
    vw_demo_dataset_options d = {
        .n_train = 2, .n_test = N_VIEWS, .size = SIZE, .spp = 8, .n_points = -1, .backdrop = 1, .progress = stderr};
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    if (!pool || vw_demo_make_dataset(g_scene, &d, pool, &err) != VW_OK) {
        printf("cannot render the scene: %s\n", pool ? err.msg : "no pool");
        return 1;
    }
    vw_pool_free(pool);
    VW_RUN(test_photos_to_world);
    return vw_test_finish();
}
