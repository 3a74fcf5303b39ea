/* The demo end to end, as `veggie demo --quick`: every stage's output exists, is well formed, is not
 * blank, and its figures are sane; then the report opened in headless Chromium shows its images. */
#include <math.h>
#include <stdlib.h>
#include <unistd.h>
#include <string.h>

#include "core/fileio.h"
#include "data/image.h"
#include "vw_test.h"

static char run[4096];

static const char *in_run(const char *name) {
    static char path[4200];
    snprintf(path, sizeof path, "%s/%s", run, name);
    return path;
}

/* Standard deviation of an image's pixels: a blank (one-colour) image has none. */
static double image_spread(const char *path) {
    vw_image img;
    vw_error err;
    if (vw_image_read(&img, path, &err) != VW_OK) {
        printf("  %s\n", err.msg);
        return -1;
    }
    double s = 0, s2 = 0;
    size_t n = (size_t)img.width * img.height * 3;
    for (size_t i = 0; i < n; i++) {
        s += img.rgb[i];
        s2 += (double)img.rgb[i] * img.rgb[i];
    }
    vw_image_free(&img);
    double mean = s / (double)n;
    return sqrt(fmax(0, s2 / (double)n - mean * mean));
}

static double json_number(const char *path, const char *key) {
    char *text;
    size_t n;
    vw_error err;
    if (vw_read_file(&text, &n, path, 0, &err) != VW_OK) return NAN;
    char needle[128];
    snprintf(needle, sizeof needle, "\"%s\":", key);
    const char *p = strstr(text, needle);
    double v = p ? strtod(p + strlen(needle), NULL) : NAN;
    free(text);
    return v;
}

static void test_quick_demo_outputs(void) {
    const char *veggie = getenv("VW_VEGGIE");
    const char *dir = vw_test_tmpdir("test_demo");
    VW_REQUIRE(veggie && dir);
    char cmd[8400];
    snprintf(cmd, sizeof cmd, "'%s' demo --quick --no-mp4 -o '%s' > '%s/log.txt' 2>&1", veggie, dir, dir);
    int rc = system(cmd);
    VW_CHECK_INT(rc, 0);
    snprintf(run, sizeof run, "%s/run", dir);
    const char *files[] = {"config.json",      "metrics.csv",  "splat.ply",   "eval.json",
                           "veggie_eval.json", "timings.json", "report.html", "render/turntable.gif"};
    for (int i = 0; i < 8; i++)
        VW_CHECK(vw_path_is_file(in_run(files[i])));
    const char *images[] = {"render/compare/r_0.png", "render/frame_0000.png", "figures/loss.png",
                            "figures/counts.png",     "figures/d_hist.png",    "eval_veggie/r_0.png"};
    for (int i = 0; i < 6; i++) {
        double spread = image_spread(in_run(images[i]));
        if (spread > 0.02)
            vw_test_passed_checks++;
        else
            vw_test_fail(__FILE__, __LINE__, "%s is blank or unreadable (spread %.4f)", images[i], spread);
    }
    double psnr = json_number(in_run("eval.json"), "mean_psnr");
    double iou = json_number(in_run("veggie_eval.json"), "mean_iou");
    double vssim = json_number(in_run("veggie_eval.json"), "mean_ssim");
    VW_CHECK(psnr > 20 && psnr < 60); /* the splat learnt the sheep */
    VW_CHECK(iou > 0.6 && iou <= 1);  /* the vegetables cover the splat's silhouette */
    VW_CHECK(vssim > 0.3 && vssim <= 1);
    VW_CHECK(json_number(in_run("timings.json"), "train") > 0);
}

/* Headless Chromium renders the report; the screenshot must show the embedded images, not a blank
 * or text-only page (the embedded PNGs bring colour: count the pixels that are not grey). */
static void test_report_in_chromium(void) {
    if (!run[0]) return;
    const char *chromium = vw_path_is_file("/usr/bin/chromium") ? "/usr/bin/chromium" : NULL;
    VW_REQUIRE(chromium != NULL); /* make test installs it (scripts/install-deps.sh test) */
    char shot[4200], profile[4200], cmd[16384], abs_run[4096];
    if (run[0] != '/') {
        char cwd[2048];
        VW_REQUIRE(getcwd(cwd, sizeof cwd) != NULL);
        VW_REQUIRE(vw_path_join(abs_run, sizeof abs_run, cwd, run, NULL) == VW_OK);
    } else {
        VW_REQUIRE(vw_path_join(abs_run, sizeof abs_run, NULL, run, NULL) == VW_OK);
    }
    snprintf(shot, sizeof shot, "%s/report_screenshot.png", abs_run);
    snprintf(profile, sizeof profile, "%s/chromium-profile", abs_run);
    int len = snprintf(cmd, sizeof cmd,
                       "timeout 120 %s --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
                       "--disable-background-networking --disable-component-update --disable-sync --hide-scrollbars "
                       "--user-data-dir='%s' --window-size=1200,2400 --screenshot='%s' 'file://%s/report.html' > "
                       "'%s/chromium.log' 2>&1",
                       chromium, profile, shot, abs_run, abs_run);
    VW_REQUIRE(len < (int)sizeof cmd);
    VW_CHECK_INT(system(cmd), 0);
    vw_image img;
    vw_error err;
    VW_REQUIRE_OK(vw_image_read(&img, shot, &err), &err);
    VW_CHECK_INT(img.width, 1200);
    long coloured = 0, n = (long)img.width * img.height;
    for (long p = 0; p < n; p++) {
        const float *c = img.rgb + 3 * p;
        float hi = fmaxf(c[0], fmaxf(c[1], c[2])), lo = fminf(c[0], fminf(c[1], c[2]));
        coloured += hi - lo > 0.15f;
    }
    vw_image_free(&img);
    printf("  %ld of %ld screenshot pixels are coloured\n", coloured, n);
    VW_CHECK(coloured > n / 100); /* images shown: at least 1% of the page is colour */
}

/* A run folder remembers its dataset: `veggie export RUN` alone writes an upright Blender script
 * (the sheep stands on y = 0, y up: the cameras' mean up, within a few degrees), `veggie render
 * RUN --views dataset` alone renders the run's views at its training size, and a --data of other
 * photos is refused with one message naming it. */
static void test_run_folder_defaults(void) {
    const char *veggie = getenv("VW_VEGGIE");
    VW_REQUIRE(veggie && run[0]);
    const char *dir = vw_test_tmpdir("test_demo_defaults");
    VW_REQUIRE(dir);
    char cmd[9000], path[4200];
    snprintf(cmd, sizeof cmd, "'%s' export '%s' -o '%s/export' > '%s/export.log' 2>&1", veggie, run, dir, dir);
    VW_REQUIRE(system(cmd) == 0);
    snprintf(path, sizeof path, "%s/export/build_scene.py", dir);
    char *text;
    size_t n;
    vw_error err;
    VW_REQUIRE_OK(vw_read_file(&text, &n, path, 0, &err), &err);
    const char *up = strstr(text, "UP = (");
    double x = 0, y = 0, z = 0;
    VW_REQUIRE(up && sscanf(up, "UP = (%lf, %lf, %lf)", &x, &y, &z) == 3);
    free(text);
    printf("  export's up (%.3f, %.3f, %.3f)\n", x, y, z);
    VW_CHECK(y > cos(5 * M_PI / 180)); /* upright within 5 degrees */
    snprintf(cmd, sizeof cmd, "'%s' render '%s' --views dataset --no-compare --spp 1 -o '%s/views' > '%s/r.log' 2>&1",
             veggie, run, dir, dir);
    VW_REQUIRE(system(cmd) == 0);
    vw_image img;
    snprintf(path, sizeof path, "%s/views/views/train_r_0.png", dir); /* OUTDIR/views/ holds the dataset views */
    VW_REQUIRE_OK(vw_image_read(&img, path, &err), &err);
    VW_CHECK_INT(img.width, 96); /* the quick demo's training size */
    vw_image_free(&img);
    /* Other photos: the demo's scene made again at another size (a short run of it on the side). */
    snprintf(cmd, sizeof cmd,
             "'%s' demo --quick --no-mp4 --size 64 --views 8 --iterations 20 -o '%s/other' > /dev/null 2>&1; "
             "'%s' render '%s' --data '%s/other/scene/transforms_train.json' > '%s/bad.log' 2>&1",
             veggie, dir, veggie, run, dir, dir);
    int rc = system(cmd);
    snprintf(path, sizeof path, "%s/bad.log", dir);
    VW_REQUIRE_OK(vw_read_file(&text, &n, path, 0, &err), &err);
    printf("  --data of other photos: exit %d, %s", rc, text);
    VW_CHECK(rc != 0);
    VW_CHECK(strstr(text, "not among") != NULL);
    free(text);
}

int main(void) {
    VW_RUN(test_quick_demo_outputs);
    VW_RUN(test_run_folder_defaults);
    VW_RUN(test_report_in_chromium);
    return vw_test_finish();
}
