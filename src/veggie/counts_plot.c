/* counts_plot.c: count_<vegetable> columns of metrics.csv as a line plot. */
#include "veggie/counts_plot.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/plot.h"

#define VW_CSV_MAX_BYTES (256u << 20)
#define VW_CSV_MAX_COLUMNS 1024

typedef struct csv_table {
    int n_cols, n_rows;
    char **names;  /* [n_cols], pointers into text */
    float *values; /* [n_rows][n_cols] */
} csv_table;

static void csv_free(csv_table *t) {
    free(t->names);
    free(t->values);
    memset(t, 0, sizeof *t);
}

/* Splits the line at commas in place (line ends at its NUL); returns the field count. */
static int split(char **fields, int max, char *line) {
    int n = 0;
    for (char *p = line;;) {
        char *comma = strchr(p, ',');
        if (n < max) fields[n] = p;
        n++;
        if (!comma) break;
        *comma = 0;
        p = comma + 1;
    }
    return n;
}

static char *next_line(char **cursor) {
    char *s = *cursor;
    if (!s || !*s) return NULL;
    char *nl = strchr(s, '\n');
    if (nl) {
        *nl = 0;
        *cursor = nl + 1;
    } else {
        *cursor = s + strlen(s);
    }
    size_t len = strlen(s);
    if (len && s[len - 1] == '\r') s[len - 1] = 0;
    return s;
}

static vw_status csv_parse(csv_table *t, char *text, const char *path, vw_error *err) {
    memset(t, 0, sizeof *t);
    char *cur = text, *line = next_line(&cur);
    if (!line || !*line) return vw_error_set(err, VW_ERR_FORMAT, path, "empty file, expected a header row");
    char *fields[VW_CSV_MAX_COLUMNS];
    int nc = split(fields, VW_CSV_MAX_COLUMNS, line);
    if (nc > VW_CSV_MAX_COLUMNS) return vw_error_set(err, VW_ERR_FORMAT, path, "%d columns, at most %d", nc, VW_CSV_MAX_COLUMNS);
    t->names = malloc((size_t)nc * sizeof *t->names);
    if (!t->names) return vw_error_set(err, VW_ERR_NOMEM, path, "header");
    memcpy(t->names, fields, (size_t)nc * sizeof *t->names);
    t->n_cols = nc;
    int cap = 0;
    for (int row = 2; (line = next_line(&cur)) != NULL; row++) {
        if (!*line) continue;
        int n = split(fields, VW_CSV_MAX_COLUMNS, line);
        if (n != nc) {
            csv_free(t);
            return vw_error_set(err, VW_ERR_FORMAT, path, "line %d: %d fields, the header has %d", row, n, nc);
        }
        if (t->n_rows == cap) {
            cap = cap ? 2 * cap : 256;
            float *grown = realloc(t->values, (size_t)cap * nc * sizeof *grown);
            if (!grown) {
                csv_free(t);
                return vw_error_set(err, VW_ERR_NOMEM, path, "%d rows", cap);
            }
            t->values = grown;
        }
        for (int k = 0; k < nc; k++) {
            char *end;
            double v = strtod(fields[k], &end);
            if (end == fields[k]) {
                csv_free(t);
                return vw_error_set(err, VW_ERR_FORMAT, path, "line %d, column %s: \"%s\" is not a number", row,
                                    t->names ? t->names[k] : "?", fields[k]);
            }
            t->values[(size_t)t->n_rows * nc + k] = (float)v;
        }
        t->n_rows++;
    }
    return VW_OK;
}

vw_status vw_counts_plot(const char *png_path, const char *csv_path, const char *title, vw_error *err) {
    char *text;
    size_t size;
    vw_status s = vw_read_file(&text, &size, csv_path, VW_CSV_MAX_BYTES, err);
    if (s) return s;
    csv_table t;
    s = csv_parse(&t, text, csv_path, err);
    if (s) {
        free(text);
        return s;
    }
    int x_col = 0, n_series = 0;
    for (int k = 0; k < t.n_cols; k++) {
        if (strcmp(t.names[k], "step") == 0) x_col = k;
        n_series += strncmp(t.names[k], "count_", 6) == 0;
    }
    float *cols = NULL;
    vw_plot_series *series = NULL;
    if (n_series == 0) s = vw_error_set(err, VW_ERR_FORMAT, csv_path, "no count_<vegetable> columns");
    else if (t.n_rows == 0) s = vw_error_set(err, VW_ERR_FORMAT, csv_path, "no rows after the header");
    if (!s) {
        cols = malloc((size_t)t.n_rows * (n_series + 1) * sizeof *cols);
        series = calloc((size_t)n_series, sizeof *series);
        if (!cols || !series) s = vw_error_set(err, VW_ERR_NOMEM, csv_path, "plot data");
    }
    if (!s) {
        float *x = cols;
        for (int r = 0; r < t.n_rows; r++) x[r] = t.values[(size_t)r * t.n_cols + x_col];
        int j = 0;
        for (int k = 0; k < t.n_cols; k++) {
            if (strncmp(t.names[k], "count_", 6) != 0) continue;
            float *y = cols + (size_t)(j + 1) * t.n_rows;
            for (int r = 0; r < t.n_rows; r++) y[r] = t.values[(size_t)r * t.n_cols + k];
            series[j] = (vw_plot_series){t.names[k] + 6, x, y, t.n_rows, {0, 0, 0}};
            j++;
        }
        const vw_plot_options o = {0, 0, title ? title : "Gaussians per vegetable", "step", "count", 1};
        s = vw_plot_write_png(png_path, series, n_series, &o, err);
    }
    free(cols);
    free(series);
    csv_free(&t);
    free(text);
    return s;
}
