/* Tests of src/report: the self-contained HTML report. */
#include <stdlib.h>

#include "core/fileio.h"
#include "data/splat_ply.h"
#include "report/run_report.h"
#include "report/html.h"
#include "vw_test.h"

static char *read_back(const char *path) {
    char *data = NULL;
    size_t n;
    vw_error err;
    if (vw_read_file(&data, &n, path, 0, &err) != VW_OK) return NULL;
    return data;
}

static void test_report_embeds_and_escapes(void) {
    const char *dir = vw_test_tmpdir("test_report/basic");
    VW_REQUIRE(dir);
    char img[4096], out[4096];
    vw_path_join(img, sizeof img, dir, "x.png", NULL);
    vw_path_join(out, sizeof out, dir, "report.html", NULL);
    vw_error err;
    VW_REQUIRE_OK(vw_write_file(img, "Ma", 2, &err), &err);
    vw_html h;
    vw_html_begin(&h, "Run <1> & co");
    vw_html_heading(&h, 2, "Views");
    const char *cells[] = {"view", "PSNR", "r_0", "31.2"};
    vw_html_table(&h, cells, 2, 2);
    vw_html_image(&h, img, "side by side", 800);
    vw_html_image(&h, "no/such.png", "gone", 800);
    VW_REQUIRE_OK(vw_html_write(&h, out, &err), &err);
    vw_html_free(&h);
    char *html = read_back(out);
    VW_REQUIRE(html);
    VW_CHECK(strstr(html, "<title>Run &lt;1&gt; &amp; co</title>") != NULL);
    VW_CHECK(strstr(html, "data:image/png;base64,TWE=\"") != NULL); /* base64("Ma") */
    VW_CHECK(strstr(html, "<th>PSNR</th>") && strstr(html, "<td>31.2</td>"));
    VW_CHECK(strstr(html, "missing image: no/such.png") != NULL);
    VW_CHECK(strstr(html, "</html>") != NULL);
    free(html);
}

static void test_base64_lengths(void) {
    const char *dir = vw_test_tmpdir("test_report/b64");
    VW_REQUIRE(dir);
    const char *cases[][2] = {{"Man", "TWFu"}, {"M", "TQ=="}, {"Many", "TWFueQ=="}};
    for (int i = 0; i < 3; i++) {
        char img[4096], out[4096], want[64];
        vw_path_join(img, sizeof img, dir, "y.png", NULL);
        vw_path_join(out, sizeof out, dir, "r.html", NULL);
        vw_error err;
        VW_REQUIRE_OK(vw_write_file(img, cases[i][0], strlen(cases[i][0]), &err), &err);
        vw_html h;
        vw_html_begin(&h, "t");
        vw_html_image(&h, img, NULL, 0);
        VW_REQUIRE_OK(vw_html_write(&h, out, &err), &err);
        vw_html_free(&h);
        char *html = read_back(out);
        VW_REQUIRE(html);
        snprintf(want, sizeof want, "base64,%s\"", cases[i][1]);
        VW_CHECK(strstr(html, want) != NULL);
        free(html);
    }
}

static void write_text(const char *dir, const char *name, const char *text) {
    char path[4096];
    vw_path_join(path, sizeof path, dir, name, NULL);
    vw_error err;
    vw_write_file(path, text, strlen(text), &err);
}

/* A run folder as the trainer leaves it: the report draws every figure it can from it. */
static void test_run_report_from_a_run_folder(void) {
    const char *dir = vw_test_tmpdir("test_report/run");
    VW_REQUIRE(dir);
    char run[4096];
    snprintf(run, sizeof run, "%s", dir);
    write_text(run, "config.json", "{\"data\": \"scene\", \"options\": {\"iterations\": 30, \"seed\": 1}}");
    write_text(run, "metrics.csv",
               "step,seconds,loss,l1,psnr,veggie_loss,gaussians,count_apple,count_carrot\n"
               "10,1.0,0.30,0.20,14.0,0.5,100,40,60\n20,2.0,0.20,0.12,18.0,0.3,120,60,60\n30,3.0,0.10,0.05,22.0,0.2,"
               "130,70,60\n");
    write_text(run, "eval.json",
               "{\"mean_psnr\": 21.5, \"mean_ssim\": 0.81, \"views\": [{\"name\": \"r_0\", "
               "\"psnr\": 21.5, \"ssim\": 0.81}]}");
    vw_error err;
    VW_REQUIRE_OK(vw_run_timing_add(run, "train", 3.0, &err), &err);
    VW_REQUIRE_OK(vw_run_timing_add(run, "train", 4.5, &err), &err); /* replaces */
    vw_splat sp;
    memset(&sp, 0, sizeof sp);
    VW_REQUIRE_OK(vw_gaussians_init(&sp.g, 50, 50, &err), &err);
    int16_t veg[50];
    uint8_t perm[50] = {0};
    for (int i = 0; i < 50; i++) {
        veg[i] = (int16_t)(i % 3);
        vw_log_scales(&sp.g)[3 * i] = -2.0f - 0.02f * (float)i;
        vw_quats(&sp.g)[4 * i] = 1;
    }
    sp.assign.veggie = veg;
    sp.assign.perm = perm;
    char ply[4096];
    vw_path_join(ply, sizeof ply, run, "splat.ply", NULL);
    VW_REQUIRE_OK(vw_splat_write(ply, &sp, &err), &err);
    vw_gaussians_free(&sp.g);
    VW_REQUIRE_OK(vw_run_report_write(run, &err), &err);
    const char *figs[] = {"figures/loss.png",   "figures/psnr.png", "figures/counts.png",
                          "figures/d_hist.png", "report.html",      "timings.json"};
    for (int i = 0; i < 6; i++) {
        char p[4200];
        vw_path_join(p, sizeof p, run, figs[i], NULL);
        if (!vw_path_is_file(p))
            vw_test_fail(__FILE__, __LINE__, "missing %s", p);
        else
            vw_test_passed_checks++;
    }
    char html_path[4200];
    vw_path_join(html_path, sizeof html_path, run, "report.html", NULL);
    char *html = read_back(html_path);
    VW_REQUIRE(html);
    VW_CHECK(strstr(html, "21.50 dB") != NULL);            /* the evaluation table */
    VW_CHECK(strstr(html, "<td>4.5</td>") != NULL);        /* the timing was replaced */
    VW_CHECK(strstr(html, "<td>iterations</td>") != NULL); /* the options */
    VW_CHECK(strstr(html, "50 Gaussians with a vegetable") != NULL);
    VW_CHECK(strstr(html, "No turntable yet") != NULL); /* missing pieces are noted */
    free(html);
    VW_CHECK_FAILS(vw_run_report_write("tmp/no/such/run", &err), &err, VW_ERR_IO, "not a run folder");
}

/* A run folder so deep that the report's files below it would pass VW_PATH_MAX: refused up front. */
static void test_run_report_refuses_a_too_deep_run(void) {
    const char *dir = vw_test_tmpdir("test_report/deep");
    VW_REQUIRE(dir);
    char deep[VW_PATH_MAX], part[201];
    memset(part, 'd', 200);
    part[200] = 0;
    VW_REQUIRE(strlen(dir) < 3000);
    snprintf(deep, sizeof deep, "%s", dir);
    while (strlen(deep) < 3900) {
        char next[VW_PATH_MAX];
        VW_REQUIRE(vw_path_join(next, sizeof next, deep, part, NULL) == VW_OK);
        memcpy(deep, next, sizeof deep);
    }
    vw_error err;
    VW_REQUIRE_OK(vw_mkdir_p(deep, &err), &err);
    VW_CHECK_FAILS(vw_run_report_write(deep, &err), &err, VW_ERR_ARG, "more than the 3794 a report allows");
}

int main(void) {
    VW_RUN(test_run_report_from_a_run_folder);
    VW_RUN(test_run_report_refuses_a_too_deep_run);
    VW_RUN(test_report_embeds_and_escapes);
    VW_RUN(test_base64_lengths);
    return vw_test_finish();
}
