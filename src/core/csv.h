/* csv.h: numeric CSV tables as the program writes them (metrics.csv): a header row of column
 * names, then rows of numbers, comma-separated. Read whole, with one message naming the file and
 * line for anything malformed. */
#ifndef VW_CSV_H
#define VW_CSV_H

#include "core/status.h"

#define VW_CSV_MAX_BYTES (256u << 20)
#define VW_CSV_MAX_COLUMNS 1024

typedef struct vw_csv {
    int n_cols, n_rows;
    char **names;  /* [n_cols], pointers into text */
    float *values; /* [n_rows][n_cols] */
    char *text;    /* the file, owned */
} vw_csv;

vw_status vw_csv_read(vw_csv *t, const char *path, vw_error *err);
void vw_csv_free(vw_csv *t);
/* Index of the column called name, or -1. */
int vw_csv_column(const vw_csv *t, const char *name);
/* Copies column k into out [n_rows]. */
void vw_csv_get_column(float *out, const vw_csv *t, int k);
/* Parses exactly n comma-separated finite floats (an option's "x0,y0,z0,..."). On bad text err
 * says which value is wrong ("value 3 of 6 is not a finite number"); the caller prefixes the option. */
vw_status vw_csv_parse_floats(float *out, int n, const char *text, vw_error *err);

#endif
