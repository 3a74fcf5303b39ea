/* Tests of src/core/plot.c and src/veggie/counts_plot.c: the plot draws its series where they
 * belong, writes a PNG that reads back, and the counts plot reads metrics.csv. */
#include <stb_image.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"
#include "core/fileio.h"
#include "core/plot.h"
#include "report/counts_plot.h"
#include "vw_test.h"

static int count_color(const uint8_t *rgb, int w, int x0, int y0, int x1, int y1, const uint8_t col[3]) {
    int n = 0;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            n += memcmp(rgb + 3 * ((size_t)y * w + x), col, 3) == 0;
    return n;
}

static void test_series_drawn_where_they_belong(void) {
    float x[50], up[50], down[50];
    for (int i = 0; i < 50; i++) {
        x[i] = (float)i * 100;
        up[i] = (float)i;
        down[i] = 49.0f - (float)i;
    }
    const vw_plot_series s[2] = {{"up", x, up, 50, {200, 0, 0}}, {"down", x, down, 50, {0, 0, 200}}};
    const vw_plot_options o = {640, 400, "title", "step", "value", 1};
    int w, h;
    vw_plot_size(&w, &h, &o);
    VW_REQUIRE(w == 640 && h == 400);
    uint8_t *rgb = malloc((size_t)w * h * 3);
    vw_error err;
    VW_REQUIRE_OK(vw_plot_render(rgb, s, 2, &o, &err), &err);
    const uint8_t red[3] = {200, 0, 0}, blue[3] = {0, 0, 200}, black[3] = {0, 0, 0};
    /* "up" rises: red in the top right quarter and the bottom left, not the top left. */
    int tl = count_color(rgb, w, 0, 0, w / 3, h / 3, red),
        br = count_color(rgb, w, w / 3, 2 * h / 3, 2 * w / 3, h, red);
    VW_CHECK(count_color(rgb, w, w / 2, 0, w, h / 2, red) > 50);
    VW_CHECK(count_color(rgb, w, 0, h / 2, w / 2, h, red) > 50);
    VW_CHECK(tl < 5 && br < 200);
    VW_CHECK(count_color(rgb, w, 0, 0, w / 2, h / 2, blue) > 50);
    VW_CHECK(count_color(rgb, w, 0, 0, w, h, black) > 500); /* axes, ticks and text */
    free(rgb);
}

static void test_png_written_and_not_blank(void) {
    const char *dir = vw_test_tmpdir("test_plot/png");
    VW_REQUIRE(dir);
    char path[4096];
    vw_path_join(path, sizeof path, dir, "p.png", NULL);
    float x[3] = {0, 1, 2}, y[3] = {0.5f, NAN, 0.25f};
    const vw_plot_series s[1] = {{"with a gap", x, y, 3, {0, 0, 0}}};
    vw_error err;
    VW_REQUIRE_OK(vw_plot_write_png(path, s, 1, NULL, &err), &err);
    int w, h, n;
    uint8_t *img = stbi_load(path, &w, &h, &n, 3);
    VW_REQUIRE(img);
    VW_CHECK_INT(w, VW_PLOT_DEFAULT_WIDTH);
    VW_CHECK_INT(h, VW_PLOT_DEFAULT_HEIGHT);
    int non_white = 0;
    for (int i = 0; i < w * h * 3; i++)
        non_white += img[i] != 255;
    VW_CHECK(non_white > 1000);
    uint8_t c0[3];
    vw_plot_palette(c0, 0);
    VW_CHECK(count_color(img, w, 0, 0, w, h, c0) > 10);
    stbi_image_free(img);
    /* A bad path fails with the path in the message and leaves nothing. */
    char bad[4200];
    vw_path_join(bad, sizeof bad, dir, "no/such/dir/p.png", NULL);
    VW_CHECK_FAILS(vw_plot_write_png(bad, s, 1, NULL, &err), &err, VW_ERR_IO, "no/such/dir");
    const vw_plot_options tiny = {50, 50, NULL, NULL, NULL, 0};
    VW_CHECK_FAILS(vw_plot_write_png(path, s, 1, &tiny, &err), &err, VW_ERR_VALUE, "too small");
}

static void test_counts_plot_from_metrics_csv(void) {
    const char *dir = vw_test_tmpdir("test_plot/counts");
    VW_REQUIRE(dir);
    char csv[4096], png[4096];
    vw_path_join(csv, sizeof csv, dir, "metrics.csv", NULL);
    vw_path_join(png, sizeof png, dir, "counts.png", NULL);
    const char text[] = "step,loss,count_carrot,count_apple,max_share\n"
                        "0,0.5,100,900,0.9\n100,0.4,600,400,0.6\n200,0.3,800,200,0.8\n";
    vw_error err;
    VW_REQUIRE_OK(vw_write_file(csv, text, strlen(text), &err), &err);
    VW_REQUIRE_OK(vw_counts_plot(png, csv, NULL, &err), &err);
    int w, h, n;
    uint8_t *img = stbi_load(png, &w, &h, &n, 3);
    VW_REQUIRE(img);
    uint8_t c0[3], c1[3], c2[3];
    vw_plot_palette(c0, 0);
    vw_plot_palette(c1, 1);
    vw_plot_palette(c2, 2);
    VW_CHECK(count_color(img, w, 0, 0, w, h, c0) > 50); /* carrot */
    VW_CHECK(count_color(img, w, 0, 0, w, h, c1) > 50); /* apple */
    VW_CHECK(count_color(img, w, 0, 0, w, h, c2) == 0); /* only two count columns */
    stbi_image_free(img);
    const char bad_row[] = "step,count_carrot\n0,1\n100\n";
    VW_REQUIRE_OK(vw_write_file(csv, bad_row, strlen(bad_row), &err), &err);
    VW_CHECK_FAILS(vw_counts_plot(png, csv, NULL, &err), &err, VW_ERR_FORMAT, "line 3");
    const char no_counts[] = "step,loss\n0,1\n";
    VW_REQUIRE_OK(vw_write_file(csv, no_counts, strlen(no_counts), &err), &err);
    VW_CHECK_FAILS(vw_counts_plot(png, csv, NULL, &err), &err, VW_ERR_FORMAT, "count_");
    const char not_num[] = "step,count_a\n0,x\n";
    VW_REQUIRE_OK(vw_write_file(csv, not_num, strlen(not_num), &err), &err);
    VW_CHECK_FAILS(vw_counts_plot(png, csv, NULL, &err), &err, VW_ERR_FORMAT, "column count_a: \"x\" is not a number");
}

/* An option's comma-separated numbers: exactly n finite ones, or a message naming the bad one. */
static void test_parse_floats(void) {
    float v[3];
    vw_error err;
    VW_REQUIRE_OK(vw_csv_parse_floats(v, 3, "1,-2.5,3e2", &err), &err);
    VW_CHECK(v[0] == 1.0f && v[1] == -2.5f && v[2] == 300.0f);
    VW_CHECK_FAILS(vw_csv_parse_floats(v, 3, "1,x,3", &err), &err, VW_ERR_ARG, "value 2 of 3 is not a finite number");
    VW_CHECK_FAILS(vw_csv_parse_floats(v, 3, "1,inf,3", &err), &err, VW_ERR_ARG, "value 2 of 3 is not a finite number");
    VW_CHECK_FAILS(vw_csv_parse_floats(v, 3, "1,2", &err), &err, VW_ERR_ARG,
                   "3 comma-separated numbers expected, got 2");
    VW_CHECK_FAILS(vw_csv_parse_floats(v, 3, "1,2,3,4", &err), &err, VW_ERR_ARG,
                   "3 comma-separated numbers expected, got more");
}

int main(void) {
    VW_RUN(test_series_drawn_where_they_belong);
    VW_RUN(test_png_written_and_not_blank);
    VW_RUN(test_counts_plot_from_metrics_csv);
    VW_RUN(test_parse_floats);
    return vw_test_finish();
}
