#include "report/run_report.h"

#include <assert.h>
#include <cjson/cJSON.h>
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"
#include "core/fileio.h"
#include "core/plot.h"
#include "core/sort.h"
#include "data/splat_ply.h"
#include "report/html.h"
#include "veggie/catalog.h"
#include "report/counts_plot.h"
#include "veggie/regularizer.h"

enum { MAX_VIEWS_SHOWN = 8, MAX_EVAL_SHOWN = 4, D_HIST_BINS = 40 };
/* Every file the report reads or writes lies at most this many bytes below the run folder (the
 * longest: "render/compare/" and a 255-byte file name), so one check of the run folder's length in
 * vw_run_report_write covers every path the sections build. */
enum { RUN_SUBPATH_MAX = 300 };
static const size_t JSON_MAX_BYTES = 64u << 20;

typedef struct report_ctx {
    const char *run;
    char fig_dir[VW_PATH_MAX];
    vw_html html;
} report_ctx;

/* dir/name for a name below the run folder; fits by the length check in vw_run_report_write. */
static void join_below_run(char out[VW_PATH_MAX], const char *dir, const char *name) {
    vw_status s = vw_path_join(out, VW_PATH_MAX, dir, name, NULL);
    assert(s == VW_OK && strlen(name) < RUN_SUBPATH_MAX);
    (void)s;
}

static void run_path(char out[VW_PATH_MAX], const report_ctx *c, const char *name) {
    join_below_run(out, c->run, name);
}

static cJSON *read_json(const char *path) {
    char *text;
    size_t size;
    vw_error err;
    if (!vw_path_is_file(path) || vw_read_file(&text, &size, path, JSON_MAX_BYTES, &err) != VW_OK) return NULL;
    cJSON *j = cJSON_Parse(text);
    free(text);
    return j;
}

static double json_number(const cJSON *o, const char *key, double fallback) {
    const cJSON *v = cJSON_GetObjectItemCaseSensitive(o, key);
    return cJSON_IsNumber(v) ? v->valuedouble : fallback;
}

static void note(report_ctx *c, const char *fmt, const char *arg) {
    char msg[4200];
    snprintf(msg, sizeof msg, fmt, arg);
    vw_html_paragraph(&c->html, msg);
}

/* ---- training curves from metrics.csv ---- */

static void plot_columns(report_ctx *c, const vw_csv *t, const char *png, const char *title, const char *y_label,
                         const char *const *cols, int n_cols) {
    int x = vw_csv_column(t, "step");
    float *buf = malloc((size_t)t->n_rows * (size_t)(n_cols + 1) * sizeof(float));
    vw_plot_series s[4];
    int n = 0;
    if (!buf || x < 0) {
        free(buf);
        return;
    }
    vw_csv_get_column(buf, t, x);
    for (int i = 0; i < n_cols && n < 4; i++) {
        int k = vw_csv_column(t, cols[i]);
        if (k < 0) continue;
        float *y = buf + (size_t)(n + 1) * (size_t)t->n_rows;
        vw_csv_get_column(y, t, k);
        s[n] = (vw_plot_series){cols[i], buf, y, t->n_rows, {0, 0, 0}};
        n++;
    }
    char path[VW_PATH_MAX];
    join_below_run(path, c->fig_dir, png);
    vw_error err;
    const vw_plot_options o = {0, 0, title, "step", y_label, 0};
    if (n > 0 && vw_plot_write_png(path, s, n, &o, &err) == VW_OK) vw_html_image(&c->html, path, title, 960);
    free(buf);
}

static void section_curves(report_ctx *c) {
    char csv[VW_PATH_MAX];
    run_path(csv, c, "metrics.csv");
    vw_html_heading(&c->html, 2, "Training");
    vw_csv t;
    vw_error err;
    if (vw_csv_read(&t, csv, &err) != VW_OK) {
        note(c, "No training metrics: %s", err.msg);
        return;
    }
    static const char *const loss_cols[] = {"loss", "l1", "veggie_loss"};
    static const char *const psnr_cols[] = {"psnr"};
    static const char *const count_cols[] = {"gaussians"};
    plot_columns(c, &t, "loss.png", "Loss of the training view (0.8 L1 + 0.2 (1 - SSIM)) and the veggie loss", "loss",
                 loss_cols, 3);
    plot_columns(c, &t, "psnr.png", "PSNR of the training view (dB)", "dB", psnr_cols, 1);
    plot_columns(c, &t, "gaussians.png", "Gaussians during training", "Gaussians", count_cols, 1);
    char png[VW_PATH_MAX];
    join_below_run(png, c->fig_dir, "counts.png");
    if (vw_counts_plot(png, csv, "Gaussians per vegetable during training (paper Figure 3)", &err) == VW_OK)
        vw_html_image(&c->html, png, "Gaussians per vegetable against the step (the paper's Figure 3)", 960);
    vw_csv_free(&t);
}

/* ---- vegetables: distribution and D from splat.ply ---- */

static vw_status load_catalog(vw_catalog *cat, const cJSON *config, vw_error *err) {
    const cJSON *opts = cJSON_GetObjectItemCaseSensitive(config, "options");
    const cJSON *assets = cJSON_GetObjectItemCaseSensitive(opts, "assets");
    return vw_catalog_open(cat, cJSON_IsString(assets) ? assets->valuestring : NULL, err);
}

static void d_histogram(report_ctx *c, const float *d, int n) {
    float hi = 0;
    for (int i = 0; i < n; i++)
        hi = d[i] > hi ? d[i] : hi;
    if (!(hi > 0)) hi = 1;
    float x[D_HIST_BINS], y[D_HIST_BINS] = {0};
    for (int b = 0; b < D_HIST_BINS; b++)
        x[b] = hi * ((float)b + 0.5f) / D_HIST_BINS;
    for (int i = 0; i < n; i++) {
        int b = (int)(d[i] / hi * D_HIST_BINS);
        y[b < D_HIST_BINS ? b : D_HIST_BINS - 1] += 1;
    }
    vw_plot_series s = {"Gaussians", x, y, D_HIST_BINS, {0, 0, 0}};
    const vw_plot_options o = {0, 0, "Histogram of D, each Gaussian's distance to its vegetable", "D", "Gaussians", 1};
    char path[VW_PATH_MAX];
    join_below_run(path, c->fig_dir, "d_hist.png");
    vw_error err;
    if (vw_plot_write_png(path, &s, 1, &o, &err) == VW_OK) vw_html_image(&c->html, path, "Histogram of D", 960);
}

static void distribution_table(report_ctx *c, const vw_catalog *cat, const int *counts, const double *d_sum, int n) {
    enum { CELL = VW_VEGGIE_NAME_MAX }; /* a cell holds a vegetable's name or a number */
    int rows = cat->n + 1;
    char(*text)[CELL] = calloc((size_t)rows * 4, sizeof *text);
    const char **cells = calloc((size_t)rows * 4, sizeof *cells);
    if (!text || !cells) {
        free(text);
        free(cells);
        return;
    }
    static const char *const head[4] = {"vegetable", "Gaussians", "share", "mean D"};
    for (int k = 0; k < 4; k++)
        cells[k] = head[k];
    for (int v = 0; v < cat->n; v++) {
        char *row = text[4 * (v + 1)];
        snprintf(row, CELL, "%s", cat->items[v].name);
        snprintf(row + CELL, CELL, "%d", counts[v]);
        snprintf(row + 2 * CELL, CELL, "%.1f %%", n ? 100.0 * counts[v] / n : 0.0);
        snprintf(row + 3 * CELL, CELL, counts[v] ? "%.4f" : "-", counts[v] ? d_sum[v] / counts[v] : 0.0);
        for (int k = 0; k < 4; k++)
            cells[4 * (v + 1) + k] = row + CELL * k;
    }
    vw_html_table(&c->html, cells, rows, 4);
    free(text);
    free(cells);
}

static void section_vegetables(report_ctx *c, const cJSON *config) {
    vw_html_heading(&c->html, 2, "Vegetables");
    char path[VW_PATH_MAX];
    run_path(path, c, "splat.ply");
    vw_splat sp;
    vw_error err;
    if (vw_splat_read(&sp, path, &err) != VW_OK) {
        note(c, "No splat: %s", err.msg);
        return;
    }
    vw_catalog cat;
    if (!sp.assign.veggie) {
        note(c, "%s carries no vegetables (trained without the regularizer; run veggie veggify).", path);
    } else if (load_catalog(&cat, config, &err) != VW_OK) {
        note(c, "Cannot load the catalog: %s", err.msg);
    } else {
        int n = sp.g.n, *counts = calloc((size_t)cat.n, sizeof(int));
        double *d_sum = calloc((size_t)cat.n, sizeof(double));
        float *d = malloc((size_t)(n ? n : 1) * sizeof(float));
        int m = 0;
        for (int i = 0; counts && d_sum && d && i < n; i++) {
            int v = sp.assign.veggie[i];
            if (v < 0 || v >= cat.n) continue;
            float s[3], r[3];
            for (int k = 0; k < 3; k++)
                s[k] = expf(vw_log_scales(&sp.g)[3 * i + k]);
            vw_veggie_ratios(r, s);
            d[m] = vw_veggie_distance(NULL, r, cat.items[v].extents);
            d_sum[v] += d[m];
            counts[v]++;
            m++;
        }
        if (counts && d_sum && d && m > 0) {
            float *sorted = malloc((size_t)m * sizeof(float));
            double mean = 0;
            for (int i = 0; i < m; i++)
                mean += d[i];
            char msg[512];
            if (sorted) {
                memcpy(sorted, d, (size_t)m * sizeof(float));
                qsort(sorted, (size_t)m, sizeof(float), vw_cmp_float);
                snprintf(msg, sizeof msg, "%d Gaussians with a vegetable. D: mean %.4f, median %.4f.", m, mean / m,
                         (double)sorted[m / 2]);
                vw_html_paragraph(&c->html, msg);
                free(sorted);
            }
            distribution_table(c, &cat, counts, d_sum, m);
            d_histogram(c, d, m);
        }
        free(counts);
        free(d_sum);
        free(d);
        vw_catalog_free(&cat);
    }
    vw_splat_free(&sp);
}

/* ---- evaluation ---- */

static void eval_table(report_ctx *c, const cJSON *eval, const cJSON *veg) {
    const cJSON *views = cJSON_GetObjectItemCaseSensitive(eval, "views");
    const cJSON *vviews = cJSON_GetObjectItemCaseSensitive(veg, "views");
    int n = cJSON_GetArraySize(views), rows = n + 2;
    enum { COLS = 9 };
    char(*text)[32] = calloc((size_t)rows * COLS, sizeof *text);
    const char **cells = calloc((size_t)rows * COLS, sizeof *cells);
    if (!text || !cells) goto done;
    static const char *const head[COLS] = {"view",         "splat PSNR",   "splat SSIM",
                                           "veggie IoU",   "veggie SSIM",  "veggie PSNR",
                                           "subject SSIM", "subject PSNR", "subject \u0394E"};
    for (int k = 0; k < COLS; k++)
        cells[k] = head[k];
    for (int r = 1; r < rows; r++) {
        const cJSON *e = r <= n ? cJSON_GetArrayItem(views, r - 1) : eval;
        const cJSON *v = r <= n ? cJSON_GetArrayItem(vviews, r - 1) : veg;
        const cJSON *name = cJSON_GetObjectItemCaseSensitive(e, "name");
        char *row = text[COLS * r];
        snprintf(row, 32, "%s", r > n ? "mean" : cJSON_IsString(name) ? name->valuestring : "?");
        const char *keys[COLS - 1][2] = {{"psnr", "mean_psnr"},
                                         {"ssim", "mean_ssim"},
                                         {"iou", "mean_iou"},
                                         {"ssim", "mean_ssim"},
                                         {"psnr", "mean_psnr"},
                                         {"mask_ssim", "mean_mask_ssim"},
                                         {"mask_psnr", "mean_mask_psnr"},
                                         {"mask_delta_e", "mean_mask_delta_e"}};
        for (int k = 0; k < COLS - 1; k++) {
            const cJSON *src = k < 2 ? e : v;
            double x = json_number(src, keys[k][r > n], NAN);
            const char *fmt = k == 0 || k == 4 || k == 6 ? "%.2f dB" : k == 7 ? "%.1f" : "%.4f";
            snprintf(row + 32 * (k + 1), 32, isfinite(x) ? fmt : "-", x);
        }
        for (int k = 0; k < COLS; k++)
            cells[COLS * r + k] = row + 32 * k;
    }
    vw_html_table(&c->html, cells, rows, COLS);
done:
    free(text);
    free(cells);
}

static int list_pngs(char names[][256], int max, const char *dir, const char *ext) {
    DIR *d = opendir(dir);
    if (!d) return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) && n < max)
        if (vw_path_has_ext(e->d_name, ext) && strlen(e->d_name) < 256) snprintf(names[n++], 256, "%s", e->d_name);
    closedir(d);
    qsort(names, (size_t)n, 256, (int (*)(const void *, const void *))strcmp);
    return n;
}

static void images_from(report_ctx *c, const char *sub, int max, const char *caption) {
    char dir[VW_PATH_MAX], names[16][256];
    run_path(dir, c, sub);
    int n = list_pngs(names, max < 16 ? max : 16, dir, "png");
    if (n == 0) note(c, "No images in %s yet.", dir);
    for (int i = 0; i < n; i++) {
        char path[VW_PATH_MAX], cap[512];
        join_below_run(path, dir, names[i]);
        if (snprintf(cap, sizeof cap, "%s: %s", names[i], caption) < 0) continue; /* a longer one is cut */
        vw_html_image(&c->html, path, cap, 1000);
    }
}

/* The views training held out (config.json's resolved views_eval); -1 when it does not say. */
static int held_out_views(const cJSON *config) {
    const cJSON *r = cJSON_GetObjectItemCaseSensitive(config, "resolved");
    const cJSON *n = cJSON_GetObjectItemCaseSensitive(r, "views_eval");
    return cJSON_IsNumber(n) ? n->valueint : -1;
}

static void section_evaluation(report_ctx *c, const cJSON *config) {
    char path[VW_PATH_MAX];
    run_path(path, c, "eval.json");
    cJSON *eval = read_json(path);
    run_path(path, c, "veggie_eval.json");
    cJSON *veg = read_json(path);
    vw_html_heading(&c->html, 2, "Evaluation on the held-out views");
    if (!veg && held_out_views(config) == 0) { /* an eval on another split since counts */
        vw_html_paragraph(&c->html, "Not evaluated: training held no view out, so there is none the splat did not "
                                    "see to measure it against. Hold some out: --holdout-every N for data that names "
                                    "no split, or a test split (transforms_test.json).");
        cJSON_Delete(eval);
        cJSON_Delete(veg);
        return;
    }
    if (!eval && !veg)
        note(c, "No evaluation yet (%s): run veggie eval.", c->run);
    else
        eval_table(c, eval, veg);
    vw_html_paragraph(&c->html, "Veggie IoU: the Veggie World's silhouette (its coverage above one half) against the "
                                "splat's (alpha above one half); veggie SSIM and PSNR: the Veggie World render "
                                "against the photo; subject: the same on the subject's mask (the selected splat's "
                                "alpha above one half), with the mean colour difference \u0394E (CIE76, Lab).");
    const cJSON *mode = cJSON_GetObjectItemCaseSensitive(veg, "color");
    const cJSON *light = cJSON_GetObjectItemCaseSensitive(veg, "light");
    const cJSON *from = cJSON_GetObjectItemCaseSensitive(veg, "colors_from");
    const cJSON *flat = cJSON_GetObjectItemCaseSensitive(veg, "flatten");
    char what[200], cut[48] = "";
    if (cJSON_IsNumber(flat) && flat->valuedouble > 0) snprintf(cut, sizeof cut, ", flatten %g", flat->valuedouble);
    snprintf(what, sizeof what, "%s%s%s, light %s", cJSON_IsString(mode) ? mode->valuestring : "own",
             cJSON_IsString(from) && strcmp(from->valuestring, "photos") == 0 ? " (fitted to the training photos)" : "",
             cut, cJSON_IsString(light) ? light->valuestring : "sun");
    if (veg)
        note(c, "Veggie World colours: %s (veggie eval --color own|tint|mix:W, --light, --color-from, --flatten).",
             what);
    images_from(c, "eval", MAX_EVAL_SHOWN, "photo | splat render | error");
    cJSON_Delete(eval);
    cJSON_Delete(veg);
}

/* ---- timings and options ---- */

static void key_value_table(report_ctx *c, const cJSON *obj, const char *fmt_number) {
    int n = cJSON_GetArraySize(obj);
    if (n <= 0) return;
    char(*text)[160] = calloc((size_t)(n + 1) * 2, sizeof *text);
    const char **cells = calloc((size_t)(n + 1) * 2, sizeof *cells);
    if (text && cells) {
        cells[0] = "name";
        cells[1] = "value";
        int r = 1;
        for (const cJSON *it = obj->child; it; it = it->next, r++) {
            snprintf(text[2 * r], 160, "%s", it->string ? it->string : "");
            if (cJSON_IsNumber(it))
                snprintf(text[2 * r + 1], 160, fmt_number, it->valuedouble);
            else if (cJSON_IsString(it))
                snprintf(text[2 * r + 1], 160, "%s", it->valuestring);
            else if (cJSON_IsBool(it))
                snprintf(text[2 * r + 1], 160, "%s", cJSON_IsTrue(it) ? "true" : "false");
            else {
                char *p = cJSON_PrintUnformatted(it);
                snprintf(text[2 * r + 1], 160, "%s", p ? p : "");
                free(p);
            }
            cells[2 * r] = text[2 * r];
            cells[2 * r + 1] = text[2 * r + 1];
        }
        vw_html_table(&c->html, cells, n + 1, 2);
    }
    free(text);
    free(cells);
}

static void section_summary(report_ctx *c, const cJSON *config) {
    const cJSON *data = cJSON_GetObjectItemCaseSensitive(config, "data");
    char msg[4400];
    snprintf(msg, sizeof msg, "Run folder %s%s%s.", c->run, cJSON_IsString(data) ? ", trained on " : "",
             cJSON_IsString(data) ? data->valuestring : "");
    vw_html_paragraph(&c->html, msg);
}

static void section_render(report_ctx *c) {
    vw_html_heading(&c->html, 2, "The dataset's views: photo | splat | Veggie World");
    images_from(c, "render/compare", MAX_VIEWS_SHOWN, "photo | splat | Veggie World");
    char gif[VW_PATH_MAX];
    run_path(gif, c, "render/turntable.gif");
    vw_html_heading(&c->html, 2, "Turntable");
    if (vw_path_is_file(gif))
        vw_html_gif(&c->html, gif, "The Veggie World turning", 640);
    else
        note(c, "No turntable yet (%s): run veggie render.", gif);
}

vw_status vw_run_report_write(const char *run_dir, vw_error *err) {
    if (!vw_path_is_dir(run_dir)) return vw_error_set(err, VW_ERR_IO, run_dir, "not a run folder");
    if (strlen(run_dir) + 1 + RUN_SUBPATH_MAX >= VW_PATH_MAX)
        return vw_error_set(err, VW_ERR_ARG, run_dir, "run folder path is %zu bytes, more than the %d a report allows",
                            strlen(run_dir), VW_PATH_MAX - 2 - RUN_SUBPATH_MAX);
    report_ctx c = {.run = run_dir};
    run_path(c.fig_dir, &c, "figures");
    vw_status s = vw_mkdir_p(c.fig_dir, err);
    if (s != VW_OK) return s;
    char path[VW_PATH_MAX];
    run_path(path, &c, "config.json");
    cJSON *config = read_json(path);
    run_path(path, &c, "timings.json");
    cJSON *timings = read_json(path);
    vw_html_begin(&c.html, "Veggie World run report");
    section_summary(&c, config);
    section_render(&c);
    section_curves(&c);
    section_vegetables(&c, config);
    section_evaluation(&c, config);
    vw_html_heading(&c.html, 2, "Timings (seconds)");
    if (timings)
        key_value_table(&c, timings, "%.1f");
    else
        note(&c, "No stage timings in %s.", run_dir);
    vw_html_heading(&c.html, 2, "Options");
    if (config)
        key_value_table(&c, cJSON_GetObjectItemCaseSensitive(config, "options"), "%g");
    else
        note(&c, "No config.json in %s.", run_dir);
    run_path(path, &c, "report.html");
    s = vw_html_write(&c.html, path, err);
    vw_html_free(&c.html);
    cJSON_Delete(config);
    cJSON_Delete(timings);
    return s;
}

vw_status vw_run_timing_add(const char *run_dir, const char *stage, double seconds, vw_error *err) {
    char path[VW_PATH_MAX];
    vw_status s = vw_path_join(path, sizeof path, run_dir, "timings.json", err);
    if (s != VW_OK) return s;
    cJSON *t = read_json(path);
    if (!t) t = cJSON_CreateObject();
    cJSON_DeleteItemFromObjectCaseSensitive(t, stage);
    cJSON_AddNumberToObject(t, stage, seconds);
    char *text = cJSON_Print(t);
    cJSON_Delete(t);
    s = text ? vw_write_file(path, text, strlen(text), err) : vw_error_set(err, VW_ERR_NOMEM, path, "json");
    free(text);
    return s;
}
