/* html.h: a self-contained HTML report (RUN/report.html): headings, paragraphs, tables and PNG
 * images embedded as base64 data URIs, so the one file can be mailed or opened anywhere.
 * Build it in memory, then write it atomically. */
#ifndef VW_HTML_H
#define VW_HTML_H

#include <stddef.h>

#include "core/status.h"

typedef struct vw_html {
    char *buf;
    size_t len, cap;
    int failed; /* an allocation failed; vw_html_write reports it */
} vw_html;

void vw_html_begin(vw_html *h, const char *title);
void vw_html_heading(vw_html *h, int level, const char *text);
void vw_html_paragraph(vw_html *h, const char *text);
/* cells: n_rows * n_cols strings, row-major; the first row is the header. */
void vw_html_table(vw_html *h, const char *const *cells, int n_rows, int n_cols);
/* Embeds a PNG file; a missing file becomes a visible note, not an error. */
void vw_html_image(vw_html *h, const char *png_path, const char *caption, int max_width_px);
/* Embeds a GIF file (the turntable). */
void vw_html_gif(vw_html *h, const char *gif_path, const char *caption, int max_width_px);
vw_status vw_html_write(vw_html *h, const char *path, vw_error *err);
void vw_html_free(vw_html *h);

#endif
