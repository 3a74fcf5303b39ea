/* counts_plot.c: count_<vegetable> columns of metrics.csv as a line plot. */
#include "report/counts_plot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/csv.h"
#include "core/plot.h"

vw_status vw_counts_plot(const char *png_path, const char *csv_path, const char *title, vw_error *err) {
    vw_csv t;
    vw_status s = vw_csv_read(&t, csv_path, err);
    if (s) return s;
    int x_col = 0, n_series = 0;
    for (int k = 0; k < t.n_cols; k++) {
        if (strcmp(t.names[k], "step") == 0) x_col = k;
        n_series += strncmp(t.names[k], "count_", 6) == 0;
    }
    float *cols = NULL;
    vw_plot_series *series = NULL;
    if (n_series == 0)
        s = vw_error_set(err, VW_ERR_FORMAT, csv_path, "no count_<vegetable> columns");
    else if (t.n_rows == 0)
        s = vw_error_set(err, VW_ERR_FORMAT, csv_path, "no rows after the header");
    if (!s) {
        cols = malloc((size_t)t.n_rows * (n_series + 1) * sizeof *cols);
        series = calloc((size_t)n_series, sizeof *series);
        if (!cols || !series) s = vw_error_set(err, VW_ERR_NOMEM, csv_path, "plot data");
    }
    if (!s) {
        float *x = cols;
        for (int r = 0; r < t.n_rows; r++)
            x[r] = t.values[(size_t)r * t.n_cols + x_col];
        int j = 0;
        for (int k = 0; k < t.n_cols; k++) {
            if (strncmp(t.names[k], "count_", 6) != 0) continue;
            float *y = cols + (size_t)(j + 1) * t.n_rows;
            for (int r = 0; r < t.n_rows; r++)
                y[r] = t.values[(size_t)r * t.n_cols + k];
            series[j] = (vw_plot_series){t.names[k] + 6, x, y, t.n_rows, {0, 0, 0}};
            j++;
        }
        const vw_plot_options o = {0, 0, title ? title : "Gaussians per vegetable", "step", "count", 1};
        s = vw_plot_write_png(png_path, series, n_series, &o, err);
    }
    free(cols);
    free(series);
    vw_csv_free(&t);
    return s;
}
