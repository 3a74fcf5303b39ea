/* bench_process_fox: veggie process on the fox's 50 photos without their poses (COLMAP 3.8, CPU
 * SIFT, 2 threads), then the recovered cameras aligned to transforms.json's by a similarity
 * (capture/align.h) and compared: images registered, rotation and position errors, reprojection
 * error, wall time per stage (docs/benchmarks.md, "veggie process").
 *
 *   bench_process_fox [DATA_DIR (default ../shared/data)] [--camera-model auto|opencv|simple_radial]
 *                     [--feature-size PX] [--max-features N] [--threads N] [--out DIR (default bench-process-fox)]
 *
 * Position errors are given as a share of the spread of the true camera centres (their mean
 * distance from their centroid), since transforms.json's units are instant-ngp's own. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "capture/align.h"
#include "capture/capture.h"
#include "core/fileio.h"
#include "core/progress.h"
#include "data/scene.h"
#include "data/scene_load.h"

static const char *base_name(const char *p) {
    const char *s = strrchr(p, '/');
    return s ? s + 1 : p;
}

static int compare(const char *ws, const char *truth_path) {
    vw_scene est, truth;
    vw_scene_options so = {.holdout_every = -1};
    vw_error err;
    if (vw_scene_load(&est, ws, &so, &err) != VW_OK || vw_scene_load(&truth, truth_path, &so, &err) != VW_OK) {
        fprintf(stderr, "bench_process_fox: %s\n", err.msg);
        return 1;
    }
    vw_camera *e = calloc((size_t)est.n_views + 1, sizeof *e), *t = calloc((size_t)est.n_views + 1, sizeof *t);
    int n = 0;
    for (int i = 0; e && t && i < est.n_views; i++)
        for (int j = 0; j < truth.n_views; j++)
            if (strcmp(base_name(est.views[i].name), base_name(truth.views[j].name)) == 0)
                e[n] = est.views[i].cam, t[n++] = truth.views[j].cam;
    vw_pose_errors pe;
    int rc = vw_pose_compare(&pe, e, t, n, &err) != VW_OK;
    if (rc)
        fprintf(stderr, "bench_process_fox: %s\n", err.msg);
    else
        printf("poses: %d cameras matched; rotation error mean %.3f max %.3f deg; position error mean %.2f%% max "
               "%.2f%% of the cameras' spread (%.3f units); fx %.1f px (transforms.json: %.1f)\n",
               n, pe.rot_mean_deg, pe.rot_max_deg, 100 * pe.pos_mean / pe.spread, 100 * pe.pos_max / pe.spread,
               pe.spread, e[0].fx, t[0].fx);
    free(e);
    free(t);
    vw_scene_free(&est);
    vw_scene_free(&truth);
    return rc;
}

int main(int argc, char **argv) {
    const char *root = "../shared/data", *out = "bench-process-fox";
    vw_process_options o;
    vw_process_defaults(&o);
    o.threads = 2;
    o.overwrite = 1;
    o.progress = stderr;
    for (int i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--camera-model") == 0 && i + 1 < argc) {
            const char *m = argv[++i];
            o.camera_model = strcmp(m, "opencv") == 0          ? VW_CAPTURE_MODEL_OPENCV
                             : strcmp(m, "simple_radial") == 0 ? VW_CAPTURE_MODEL_SIMPLE_RADIAL
                                                               : VW_CAPTURE_MODEL_AUTO;
        } else if (strcmp(argv[i], "--feature-size") == 0 && i + 1 < argc) {
            o.feature_size = atoi(argv[++i]);
        } else if (strcmp(argv[i], "--max-features") == 0 && i + 1 < argc) {
            o.max_features = atoi(argv[++i]);
        } else if (strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
            o.threads = atoi(argv[++i]);
        } else if (strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
            out = argv[++i];
        } else {
            root = argv[i];
        }
    }
    char photos[VW_PATH_MAX], truth[VW_PATH_MAX];
    snprintf(photos, sizeof photos, "%s/fox/images", root);
    snprintf(truth, sizeof truth, "%s/fox/transforms.json", root);
    vw_process_result r;
    vw_error err;
    double t0 = vw_time_now();
    if (vw_process_run(&r, photos, out, &o, &err) != VW_OK) {
        fprintf(stderr, "bench_process_fox: %s\n", err.msg);
        return 1;
    }
    printf("fox: %d of %d registered (%d models), %ld points, reprojection %.3f px, camera %s, %s matching, "
           "feature size %d, %d features at most, %d threads\n",
           r.n_registered, r.n_given, r.n_models, r.n_points, r.mean_reproj_px, vw_capture_model_name[r.camera_model],
           vw_capture_matcher_name[r.matcher], o.feature_size, o.max_features, o.threads);
    printf("wall: %.1f s (input %.1f, features %.1f, matching %.1f, mapping %.1f, summary %.1f)\n", vw_time_now() - t0,
           r.seconds[0], r.seconds[1], r.seconds[2], r.seconds[3], r.seconds[4]);
    return compare(out, truth);
}
