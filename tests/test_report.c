/* Tests of src/report: the self-contained HTML report. */
#include <stdlib.h>

#include "core/fileio.h"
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
    vw_path_join(img, sizeof img, dir, "x.png");
    vw_path_join(out, sizeof out, dir, "report.html");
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
        vw_path_join(img, sizeof img, dir, "y.png");
        vw_path_join(out, sizeof out, dir, "r.html");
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

int main(void) {
    VW_RUN(test_report_embeds_and_escapes);
    VW_RUN(test_base64_lengths);
    return vw_test_finish();
}
