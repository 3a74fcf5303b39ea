/* `veggie demo --scene phone --quick`: the sheep on a wooden floor as a phone capture shows it (half
 * a circle of cameras, portrait and landscape frames, no points, so training starts from random
 * points). What a user of a phone capture needs from the Veggie World, checked against the scene's
 * truth (demo/capture_scene.h: y up, the sheep in vw_capture_subject_box(), the floor's top at the
 * box's bottom): the world stands up, is the sheep and not the floor, and nothing is left under the
 * floor, where the random starts that no view sees would be. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/pool.h"
#include "demo/capture_scene.h"
#include "pipeline/world_run.h"
#include "vw_test.h"

static char dir[4096], run[4200];

static void test_phone_demo_runs(void) {
    const char *veggie = getenv("VW_VEGGIE"), *tmp = vw_test_tmpdir("test_demo_phone");
    VW_REQUIRE(veggie && tmp);
    snprintf(dir, sizeof dir, "%s", tmp);
    char cmd[8400];
    snprintf(cmd, sizeof cmd, "'%s' demo --scene phone --quick --no-mp4 -o '%s' > '%s/log.txt' 2>&1", veggie, dir, dir);
    int rc = system(cmd);
    VW_CHECK_INT(rc, 0);
    snprintf(run, sizeof run, "%s/run", dir);
    const char *files[] = {"splat.ply", "veggie_eval.json", "report.html", "render/turntable.gif",
                           "render/compare/frame_000.png"};
    for (int i = 0; i < 5; i++) {
        char path[4300];
        snprintf(path, sizeof path, "%s/%s", run, files[i]);
        if (!vw_path_is_file(path)) printf("  missing %s\n", path);
        VW_CHECK(vw_path_is_file(path));
    }
    if (rc) {
        snprintf(cmd, sizeof cmd, "tail -n 20 '%s/log.txt'", dir);
        VW_CHECK(system(cmd) == 0);
    }
}

/* The isolated world of the run, as render and export build it. */
static void test_phone_world_is_the_subject(void) {
    VW_REQUIRE(run[0]);
    vw_run_world_options o;
    vw_run_world_defaults(&o);
    o.isolate = 1;
    vw_pool *pool = vw_pool_new(2);
    VW_REQUIRE(pool);
    vw_run_world w;
    vw_error err;
    vw_status s = vw_run_world_build(&w, run, &o, pool, stdout, &err);
    vw_pool_free(pool);
    if (s != VW_OK) printf("  %s\n", err.msg);
    VW_REQUIRE(s == VW_OK);
    float lo[3], hi[3];
    vw_capture_subject_box(lo, hi, 0);
    printf("  the sheep's box (%.3f, %.3f, %.3f) to (%.3f, %.3f, %.3f)\n", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    /* Upright: up from the floor, not the cameras' mean (which leans about 22 degrees here). */
    double tilt = acos(fmin(1.0, fabs(w.up[1]))) * 180 / M_PI;
    printf("  up (%.3f, %.3f, %.3f), %.2f degrees off the truth, from %s; the cameras' mean is %.1f off it\n", w.up[0],
           w.up[1], w.up[2], tilt, w.up_from == VW_UP_SUPPORT ? "the floor" : "elsewhere", w.camera_tilt_deg);
    VW_CHECK(w.up_from == VW_UP_SUPPORT);
    VW_CHECK(tilt < 3); /* the floor's normal, refit by least squares, to a few degrees */
    /* The subject: the instances' centres lie in the sheep's box (grown by a quarter of a sheep's
     * height for the Gaussians on its surface and their vegetables' size); none under the floor. */
    float margin = 0.25f * (hi[1] - lo[1]);
    int inside = 0, below = 0;
    for (int i = 0; i < w.world.n; i++) {
        const float *p = w.world.inst[i].pos;
        int in = 1;
        for (int a = 0; a < 3; a++)
            in &= p[a] >= lo[a] - margin && p[a] <= hi[a] + margin;
        inside += in;
        below += p[1] < lo[1] - margin;
    }
    double share = w.world.n ? (double)inside / w.world.n : 0;
    printf("  %d instances: %.1f %% in the sheep's box, %d under the floor\n", w.world.n, 100 * share, below);
    VW_CHECK(w.world.n > 300);
    VW_CHECK(share > 0.95); /* 1.00 measured with the random starts on the views' rays; 0.91 from the cube
                               alone, the rest floaters in the sky above the sheep */
    VW_CHECK(below <= w.world.n / 100);
    vw_run_world_free(&w);
}

int main(void) {
    VW_RUN(test_phone_demo_runs);
    VW_RUN(test_phone_world_is_the_subject);
    return vw_test_finish();
}
