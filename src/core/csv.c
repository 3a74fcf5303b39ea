/* csv.c: see csv.h. */
#include "core/csv.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"

void vw_csv_free(vw_csv *t) {
    free(t->names);
    free(t->values);
    free(t->text);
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

/* Fills t from text; on failure the caller frees t (the message may point into text). */
static vw_status csv_parse(vw_csv *t, char *text, const char *path, vw_error *err) {
    char *cur = text, *line = next_line(&cur);
    if (!line || !*line) return vw_error_set(err, VW_ERR_FORMAT, path, "empty file, expected a header row");
    char *fields[VW_CSV_MAX_COLUMNS];
    int nc = split(fields, VW_CSV_MAX_COLUMNS, line);
    if (nc > VW_CSV_MAX_COLUMNS)
        return vw_error_set(err, VW_ERR_FORMAT, path, "%d columns, at most %d", nc, VW_CSV_MAX_COLUMNS);
    t->names = malloc((size_t)nc * sizeof *t->names);
    if (!t->names) return vw_error_set(err, VW_ERR_NOMEM, path, "header");
    memcpy(t->names, fields, (size_t)nc * sizeof *t->names);
    t->n_cols = nc;
    int cap = 0;
    for (int row = 2; (line = next_line(&cur)) != NULL; row++) {
        if (!*line) continue;
        int n = split(fields, VW_CSV_MAX_COLUMNS, line);
        if (n != nc) {
            return vw_error_set(err, VW_ERR_FORMAT, path, "line %d: %d fields, the header has %d", row, n, nc);
        }
        if (t->n_rows == cap) {
            cap = cap ? 2 * cap : 256;
            float *grown = realloc(t->values, (size_t)cap * nc * sizeof *grown);
            if (!grown) {
                return vw_error_set(err, VW_ERR_NOMEM, path, "%d rows", cap);
            }
            t->values = grown;
        }
        for (int k = 0; k < nc; k++) {
            char *end;
            double v = strtod(fields[k], &end);
            if (end == fields[k]) {
                return vw_error_set(err, VW_ERR_FORMAT, path, "line %d, column %s: \"%s\" is not a number", row,
                                    t->names ? t->names[k] : "?", fields[k]);
            }
            t->values[(size_t)t->n_rows * nc + k] = (float)v;
        }
        t->n_rows++;
    }
    return VW_OK;
}

vw_status vw_csv_read(vw_csv *t, const char *path, vw_error *err) {
    memset(t, 0, sizeof *t);
    size_t size;
    vw_status s = vw_read_file(&t->text, &size, path, VW_CSV_MAX_BYTES, err);
    if (s) return s;
    s = csv_parse(t, t->text, path, err);
    if (s) vw_csv_free(t);
    return s;
}

int vw_csv_column(const vw_csv *t, const char *name) {
    for (int k = 0; k < t->n_cols; k++)
        if (strcmp(t->names[k], name) == 0) return k;
    return -1;
}

void vw_csv_get_column(float *out, const vw_csv *t, int k) {
    for (int r = 0; r < t->n_rows; r++)
        out[r] = t->values[(size_t)r * t->n_cols + k];
}

vw_status vw_csv_parse_floats(float *out, int n, const char *text, vw_error *err) {
    const char *p = text;
    for (int i = 0; i < n; i++) {
        char *end;
        out[i] = strtof(p, &end);
        if (end == p || !isfinite(out[i]))
            return vw_error_set(err, VW_ERR_ARG, NULL, "value %d of %d is not a finite number", i + 1, n);
        p = end;
        if (i < n - 1) {
            if (*p != ',')
                return vw_error_set(err, VW_ERR_ARG, NULL, "%d comma-separated numbers expected, got %d", n, i + 1);
            p++;
        }
    }
    if (*p) return vw_error_set(err, VW_ERR_ARG, NULL, "%d comma-separated numbers expected, got more", n);
    return VW_OK;
}
