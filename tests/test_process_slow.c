/* veggie process end to end, with COLMAP and ffmpeg for real and no shared data: the built-in
 * sheep, in a textured room (demo/backdrop.h), rendered from 72 known cameras on a ring (5 degrees
 * apart); every second one (36, 10 degrees apart: a walk around the subject) as photos, and all 72
 * as a video whose odd frames are blurred, so that keeping the sharper of each pair keeps the same
 * 36; the recovered cameras compared with the true ones after a similarity alignment; veggie
 * train run on the result.
 *
 * Thresholds. A pixel of these 224 px views with a 40 degree field is 0.18 degrees and COLMAP
 * registers them to under half a pixel, but one ring at one height is the turntable configuration,
 * in which focal length and distance trade off: the focal comes out a few % off (measured 296-304
 * px for 307.7, a radial k1 of -0.07 absorbing it; 7% allowed) and every camera tilted by up to
 * about that much in angle (measured photos 0.26-0.72 mean, 0.44-0.92 worst, over two such rings).
 * So: rotation error 1.0 degree mean, 1.5 worst (a wrong model, a flipped camera or a broken chain
 * is tens). Positions, against the ring's radius: 1% mean and 3% worst (measured 0.33-0.65% and
 * 0.62-1.2%; a drifting chain is far more). The video goes through H.264 and sequential matching,
 * so it is allowed 1.5 times these (measured 0.80 / 1.15 degrees, 1.1% / 1.9%). */
#include <stdlib.h>
#include <string.h>

#include "capture/align.h"
#include "capture/capture.h"
#include "capture/spawn.h"
#include "core/fileio.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "demo/dataset.h"
#include "vw_test.h"

enum { N_RING = 72, N_VIEWS = 36, SIZE = 224 };
static const double FOCAL_ALLOW = 0.07;

/* buffer sizes grow by level so that no path built from another can be cut */
static char g_dir[1024], g_scene[1100];

static int have_tools(void) {
    char p[4096];
    return vw_program_find(p, sizeof p, "colmap") && vw_program_find(p, sizeof p, "ffmpeg");
}

/* The ring index in a name like "./test/r_12", "r_12.png" or "frame_00012.png"; -1 if none. */
static int view_index(const char *name) {
    const char *base = strrchr(name, '/');
    base = base ? base + 1 : name;
    const char *u = strchr(base, '_');
    return u ? atoi(u + 1) : -1;
}

/* The processed workspace's cameras against the true ones, matched by index. */
static void check_poses(const char *workspace, double scale_allow, int min_registered) {
    char truth_path[1200];
    snprintf(truth_path, sizeof truth_path, "%s/transforms_test.json", g_scene);
    vw_scene est, truth;
    vw_scene_options so = {.holdout_every = -1};
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&est, workspace, &so, &err), &err);
    VW_REQUIRE_OK(vw_scene_load(&truth, truth_path, &so, &err), &err);
    vw_camera e[N_RING], t[N_RING];
    int n = 0;
    for (int i = 0; i < est.n_views; i++) {
        int k = view_index(est.views[i].name);
        for (int j = 0; j < truth.n_views; j++)
            if (k >= 0 && view_index(truth.views[j].name) == k && n < N_RING)
                e[n] = est.views[i].cam, t[n++] = truth.views[j].cam;
    }
    VW_CHECK(n >= min_registered);
    vw_pose_errors pe;
    VW_REQUIRE_OK(vw_pose_compare(&pe, e, t, n, &err), &err);
    printf("  focal %.1f px (true %.1f)\n", n ? e[0].fx : 0.0, n ? t[0].fx : 0.0);
    printf("  %s: %d cameras, rotation error mean %.3f max %.3f deg, position error mean %.4f max %.4f "
           "(%.2f%% / %.2f%% of the ring radius %.2f)\n",
           workspace, n, pe.rot_mean_deg, pe.rot_max_deg, pe.pos_mean, pe.pos_max, 100 * pe.pos_mean / pe.spread,
           100 * pe.pos_max / pe.spread, pe.spread);
    VW_CHECK(n > 0 && fabs(e[0].fx / t[0].fx - 1) < FOCAL_ALLOW);
    VW_CHECK(pe.rot_mean_deg < 1.0 * scale_allow);
    VW_CHECK(pe.rot_max_deg < 1.5 * scale_allow);
    VW_CHECK(pe.pos_mean < 0.01 * scale_allow * pe.spread);
    VW_CHECK(pe.pos_max < 0.03 * scale_allow * pe.spread);
    vw_scene_free(&est);
    vw_scene_free(&truth);
}

static vw_status copy_file(const char *dst, const char *src, vw_error *err) {
    char *data;
    size_t n;
    vw_status s = vw_read_file(&data, &n, src, 0, err);
    if (s == VW_OK) s = vw_write_file(dst, data, n, err);
    free(data);
    return s;
}

static void test_photos(void) {
    char photos[2400], ds[1200], run[1200], marker[1100];
    /* a folder name a shell would act on: process must pass it to COLMAP as one argument */
    snprintf(marker, sizeof marker, "%s/INJECTED", g_dir);
    snprintf(photos, sizeof photos, "%s/my photos; $(touch %s)", g_dir, marker);
    snprintf(ds, sizeof ds, "%s/ds photos", g_dir);
    snprintf(run, sizeof run, "%s/run", g_dir);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(photos, &err), &err);
    for (int i = 0; i < N_VIEWS; i++) {
        char src[2600], dst[2600];
        snprintf(src, sizeof src, "%s/test/r_%d.png", g_scene, 2 * i);
        snprintf(dst, sizeof dst, "%s/r_%d.png", photos, 2 * i);
        VW_REQUIRE_OK(copy_file(dst, src, &err), &err);
    }
    vw_process_options o;
    vw_process_defaults(&o);
    o.threads = 2;
    o.progress = stderr;
    vw_process_result r;
    VW_REQUIRE_OK(vw_process_run(&r, photos, ds, &o, &err), &err);
    printf("  photos: %d of %d registered, %ld points, %.3f px, %.1f s features %.1f s matching %.1f s mapping\n",
           r.n_registered, r.n_given, r.n_points, r.mean_reproj_px, r.seconds[1], r.seconds[2], r.seconds[3]);
    VW_CHECK_INT(r.n_given, N_VIEWS);
    VW_CHECK(r.n_registered >= N_VIEWS - 2);
    VW_CHECK(r.mean_reproj_px > 0 && r.mean_reproj_px < 1.0);
    VW_CHECK_INT(r.matcher, VW_CAPTURE_MATCHER_EXHAUSTIVE);
    VW_CHECK(!vw_path_is_file(marker));
    check_poses(ds, 1.0, N_VIEWS - 2);
    /* veggie train reads the workspace as it is */
    const char *veggie = getenv("VW_VEGGIE");
    VW_REQUIRE(veggie != NULL);
    char *argv[] = {(char *)veggie, "train", ds, "-o", run, "--iterations", "30", "--threads", "2", NULL};
    vw_spawn sp = {.argv = argv, .log = stdout};
    VW_CHECK_OK(vw_spawn_run(&sp, &err), &err);
    char splat[1300];
    snprintf(splat, sizeof splat, "%s/splat.ply", run);
    VW_CHECK(vw_path_is_file(splat));
}

/* A 5 x 5 box blur of img in place (motion blur stands in). */
static vw_status blur(vw_image *img, vw_error *err) {
    vw_image src;
    vw_status s = vw_image_alloc(&src, img->width, img->height, 0, err);
    if (s != VW_OK) return s;
    memcpy(src.rgb, img->rgb, sizeof(float) * 3 * (size_t)img->width * img->height);
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++)
            for (int k = 0; k < 3; k++) {
                float acc = 0;
                int cnt = 0;
                for (int dy = -2; dy <= 2; dy++)
                    for (int dx = -2; dx <= 2; dx++) {
                        int xx = x + dx, yy = y + dy;
                        if (xx < 0 || yy < 0 || xx >= img->width || yy >= img->height) continue;
                        acc += src.rgb[((size_t)yy * img->width + xx) * 3 + k], cnt++;
                    }
                img->rgb[((size_t)y * img->width + x) * 3 + k] = acc / cnt;
            }
    vw_image_free(&src);
    return VW_OK;
}

/* The ring as a video whose odd frames are blurred: keeping the sharper of each pair keeps the
 * even ones, the photos' cameras. */
static void test_video(void) {
    char frames[1200], video[1200], ds[1200];
    snprintf(frames, sizeof frames, "%s/frames", g_dir);
    snprintf(video, sizeof video, "%s/turn around.mp4", g_dir);
    snprintf(ds, sizeof ds, "%s/ds video", g_dir);
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(frames, &err), &err);
    for (int i = 0; i < N_RING; i++) {
        char src[2600], dst[2600];
        snprintf(src, sizeof src, "%s/test/r_%d.png", g_scene, i);
        snprintf(dst, sizeof dst, "%s/f_%d.png", frames, i);
        vw_image img;
        VW_REQUIRE_OK(vw_image_read(&img, src, &err), &err);
        vw_status s = (i & 1) ? blur(&img, &err) : VW_OK;
        if (s == VW_OK) s = vw_image_write_png(dst, &img, &err);
        vw_image_free(&img);
        VW_REQUIRE_OK(s, &err);
    }
    char pattern[1300];
    snprintf(pattern, sizeof pattern, "%s/f_%%d.png", frames);
    char *argv[] = {"ffmpeg", "-nostdin", "-v",       "error",   "-y",   "-framerate", "12",  "-i", pattern,
                    "-c:v",   "libx264",  "-pix_fmt", "yuv420p", "-crf", "12",         video, NULL};
    vw_spawn sp = {.argv = argv, .log = stdout};
    VW_REQUIRE_OK(vw_spawn_run(&sp, &err), &err);
    vw_process_options o;
    vw_process_defaults(&o);
    o.threads = 2;
    o.frames = N_VIEWS;
    o.candidates = 2;
    o.progress = stderr;
    vw_process_result r;
    VW_REQUIRE_OK(vw_process_run(&r, video, ds, &o, &err), &err);
    printf("  video: %d of %d registered, %ld points, %.3f px\n", r.n_registered, r.n_given, r.n_points,
           r.mean_reproj_px);
    VW_CHECK(r.is_video);
    VW_CHECK_INT(r.n_given, N_VIEWS);
    VW_CHECK_INT(r.matcher, VW_CAPTURE_MATCHER_SEQUENTIAL);
    VW_CHECK(r.n_registered >= N_VIEWS - 2);
    /* only sharp (even) frames were kept */
    char images[1300];
    snprintf(images, sizeof images, "%s/images", ds);
    for (int i = 0; i < N_RING; i++) {
        char name[1400];
        snprintf(name, sizeof name, "%s/frame_%05d.png", images, i);
        VW_CHECK(vw_path_is_file(name) == !(i & 1));
    }
    check_poses(ds, 1.5, N_VIEWS - 2);
}

int main(void) {
    if (!have_tools()) {
        printf("skipped: colmap or ffmpeg is not installed (sudo apt-get install colmap ffmpeg)\n");
        return 0;
    }
    const char *dir = vw_test_tmpdir("test_process_slow");
    if (!dir) return 1;
    snprintf(g_dir, sizeof g_dir, "%s", dir);
    snprintf(g_scene, sizeof g_scene, "%s/scene", g_dir);
    vw_demo_dataset_options d = {
        .n_train = 2, .n_test = N_RING, .size = SIZE, .spp = 8, .n_points = -1, .backdrop = 1, .progress = stderr};
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    if (!pool || vw_demo_make_dataset(g_scene, &d, pool, &err) != VW_OK) {
        printf("cannot render the scene: %s\n", pool ? err.msg : "no pool");
        return 1;
    }
    vw_pool_free(pool);
    VW_RUN(test_photos);
    VW_RUN(test_video);
    return vw_test_finish();
}
