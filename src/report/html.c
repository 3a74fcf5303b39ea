#include "report/html.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"

static void put(vw_html *h, const char *s, size_t n) {
    if (h->failed) return;
    if (h->len + n + 1 > h->cap) {
        size_t cap = h->cap ? h->cap : 4096;
        while (cap < h->len + n + 1)
            cap *= 2;
        char *b = realloc(h->buf, cap);
        if (!b) {
            h->failed = 1;
            return;
        }
        h->buf = b;
        h->cap = cap;
    }
    memcpy(h->buf + h->len, s, n);
    h->len += n;
    h->buf[h->len] = 0;
}

static void puts_raw(vw_html *h, const char *s) {
    put(h, s, strlen(s));
}

static void putf(vw_html *h, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void putf(vw_html *h, const char *fmt, ...) {
    char tmp[1024];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
    va_end(ap);
    if (n > 0) put(h, tmp, (size_t)n < sizeof tmp ? (size_t)n : sizeof tmp - 1);
}

/* Text with &, <, > and " escaped. */
static void put_text(vw_html *h, const char *s) {
    for (; *s; s++) {
        switch (*s) {
        case '&':
            puts_raw(h, "&amp;");
            break;
        case '<':
            puts_raw(h, "&lt;");
            break;
        case '>':
            puts_raw(h, "&gt;");
            break;
        case '"':
            puts_raw(h, "&quot;");
            break;
        default:
            put(h, s, 1);
        }
    }
}

void vw_html_begin(vw_html *h, const char *title) {
    memset(h, 0, sizeof *h);
    puts_raw(h, "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>");
    put_text(h, title);
    puts_raw(h, "</title><style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
                "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:3px 8px;"
                "text-align:right}th{background:#f0f0f0}figure{margin:1em 0}figcaption{color:#555;"
                "font-size:90%}img{border:1px solid #ddd;image-rendering:auto}</style></head><body>\n<h1>");
    put_text(h, title);
    puts_raw(h, "</h1>\n");
}

void vw_html_heading(vw_html *h, int level, const char *text) {
    if (level < 2) level = 2;
    if (level > 4) level = 4;
    putf(h, "<h%d>", level);
    put_text(h, text);
    putf(h, "</h%d>\n", level);
}

void vw_html_paragraph(vw_html *h, const char *text) {
    puts_raw(h, "<p>");
    put_text(h, text);
    puts_raw(h, "</p>\n");
}

void vw_html_table(vw_html *h, const char *const *cells, int n_rows, int n_cols) {
    puts_raw(h, "<table>\n");
    for (int r = 0; r < n_rows; r++) {
        puts_raw(h, "<tr>");
        for (int c = 0; c < n_cols; c++) {
            puts_raw(h, r == 0 ? "<th>" : "<td>");
            put_text(h, cells[r * n_cols + c] ? cells[r * n_cols + c] : "");
            puts_raw(h, r == 0 ? "</th>" : "</td>");
        }
        puts_raw(h, "</tr>\n");
    }
    puts_raw(h, "</table>\n");
}

static const char B64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

static void put_base64(vw_html *h, const unsigned char *d, size_t n) {
    char quad[4];
    for (size_t i = 0; i < n; i += 3) {
        unsigned v = (unsigned)d[i] << 16 | (i + 1 < n ? (unsigned)d[i + 1] << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
        quad[0] = B64[v >> 18 & 63];
        quad[1] = B64[v >> 12 & 63];
        quad[2] = i + 1 < n ? B64[v >> 6 & 63] : '=';
        quad[3] = i + 2 < n ? B64[v & 63] : '=';
        put(h, quad, 4);
    }
}

static void embed(vw_html *h, const char *path, const char *mime, const char *caption, int max_width_px) {
    char *data;
    size_t size;
    vw_error err;
    puts_raw(h, "<figure>");
    if (vw_read_file(&data, &size, path, 0, &err) != VW_OK) {
        puts_raw(h, "<p><em>missing image: ");
        put_text(h, err.msg);
        puts_raw(h, "</em></p>");
    } else {
        putf(h, "<img style=\"max-width:%dpx;width:100%%\" alt=\"", max_width_px > 0 ? max_width_px : 1000);
        put_text(h, caption ? caption : "");
        putf(h, "\" src=\"data:%s;base64,", mime);
        put_base64(h, (const unsigned char *)data, size);
        puts_raw(h, "\">");
        free(data);
    }
    if (caption) {
        puts_raw(h, "<figcaption>");
        put_text(h, caption);
        puts_raw(h, "</figcaption>");
    }
    puts_raw(h, "</figure>\n");
}

void vw_html_image(vw_html *h, const char *png_path, const char *caption, int max_width_px) {
    embed(h, png_path, "image/png", caption, max_width_px);
}

void vw_html_gif(vw_html *h, const char *gif_path, const char *caption, int max_width_px) {
    embed(h, gif_path, "image/gif", caption, max_width_px);
}

vw_status vw_html_write(vw_html *h, const char *path, vw_error *err) {
    puts_raw(h, "</body></html>\n");
    if (h->failed) return vw_error_set(err, VW_ERR_NOMEM, path, "out of memory building the report");
    return vw_write_file(path, h->buf, h->len, err);
}

void vw_html_free(vw_html *h) {
    free(h->buf);
    memset(h, 0, sizeof *h);
}
