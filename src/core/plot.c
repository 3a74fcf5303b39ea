/* plot.c: a small software line plotter. Layout: a left margin for the y tick numbers and label,
 * a bottom margin for the x ones, a right margin for the legend, the title on top. */
#include "core/plot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wshadow"
#include <stb_easy_font.h>
#pragma GCC diagnostic pop
#include <stb_image_write.h>

#include "core/fileio.h"

#define FONT_SCALE 2  /* stb_easy_font glyphs are about 6 x 7 pixels: doubled to be legible */
#define TICK_TARGET 6 /* about this many ticks per axis */
#define LINE_WIDTH 2
#define MARGIN 16

static const uint8_t PALETTE[VW_PLOT_PALETTE_SIZE][3] = {
    {0x1f, 0x77, 0xb4}, {0xff, 0x7f, 0x0e}, {0x2c, 0xa0, 0x2c}, {0xd6, 0x27, 0x28},
    {0x94, 0x67, 0xbd}, {0x8c, 0x56, 0x4b}, {0xe3, 0x77, 0xc2}, {0x7f, 0x7f, 0x7f},
    {0xbc, 0xbd, 0x22}, {0x17, 0xbe, 0xcf}, {0xae, 0xc7, 0xe8}, {0xff, 0xbb, 0x78},
    {0x98, 0xdf, 0x8a}, {0xff, 0x98, 0x96}, {0xc5, 0xb0, 0xd5}, {0xc4, 0x9c, 0x94},
};

void vw_plot_palette(uint8_t rgb[3], int i) {
    i %= VW_PLOT_PALETTE_SIZE;
    if (i < 0) i += VW_PLOT_PALETTE_SIZE;
    memcpy(rgb, PALETTE[i], 3);
}

void vw_plot_size(int *width, int *height, const vw_plot_options *o) {
    *width = o && o->width > 0 ? o->width : VW_PLOT_DEFAULT_WIDTH;
    *height = o && o->height > 0 ? o->height : VW_PLOT_DEFAULT_HEIGHT;
}

typedef struct canvas {
    uint8_t *rgb;
    int w, h;
} canvas;

static void fill_rect(canvas *c, int x0, int y0, int x1, int y1, const uint8_t col[3]) {
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > c->w) x1 = c->w;
    if (y1 > c->h) y1 = c->h;
    for (int y = y0; y < y1; y++)
        for (int x = x0; x < x1; x++)
            memcpy(c->rgb + 3 * ((size_t)y * c->w + x), col, 3);
}

/* Text: stb_easy_font emits axis-aligned quads (4 vertices of 16 bytes: x, y, z, colour). */
static int text_width(const char *s) {
    return stb_easy_font_width((char *)s) * FONT_SCALE;
}
static int text_height(void) {
    return 7 * FONT_SCALE;
}

static void draw_text(canvas *c, int x, int y, const char *s, const uint8_t col[3], int vertical) {
    char vbuf[48 * 1024]; /* about 600 bytes a glyph: room for 80 characters */
    int nq = stb_easy_font_print(0, 0, (char *)s, NULL, vbuf, (int)sizeof vbuf);
    for (int q = 0; q < nq; q++) {
        const float *v0 = (const float *)(vbuf + (size_t)q * 64), *v2 = (const float *)(vbuf + (size_t)q * 64 + 32);
        int qx0 = (int)v0[0] * FONT_SCALE, qy0 = (int)v0[1] * FONT_SCALE;
        int qx1 = (int)v2[0] * FONT_SCALE, qy1 = (int)v2[1] * FONT_SCALE;
        if (!vertical)
            fill_rect(c, x + qx0, y + qy0, x + qx1, y + qy1, col);
        else
            fill_rect(c, x + qy0, y - qx1, x + qy1, y - qx0, col); /* rotated 90 degrees, reading up */
    }
}

/* A thick line by dense sampling (the plots are small; clarity over speed). */
static void draw_line(canvas *c, float x0, float y0, float x1, float y1, const uint8_t col[3], int clip[4]) {
    float len = fmaxf(fabsf(x1 - x0), fabsf(y1 - y0));
    int steps = (int)ceilf(len * 2) + 1;
    for (int i = 0; i <= steps; i++) {
        float t = (float)i / steps;
        int x = (int)lrintf(x0 + (x1 - x0) * t), y = (int)lrintf(y0 + (y1 - y0) * t);
        int xa = x - LINE_WIDTH / 2, ya = y - LINE_WIDTH / 2;
        int xb = xa + LINE_WIDTH, yb = ya + LINE_WIDTH;
        if (xa < clip[0]) xa = clip[0];
        if (ya < clip[1]) ya = clip[1];
        if (xb > clip[2]) xb = clip[2];
        if (yb > clip[3]) yb = clip[3];
        if (xa < xb && ya < yb) fill_rect(c, xa, ya, xb, yb, col);
    }
}

/* Tick step: 1, 2 or 5 times a power of ten, giving about TICK_TARGET ticks over the range. */
static double nice_step(double range) {
    double raw = range / TICK_TARGET, p = pow(10.0, floor(log10(raw))), f = raw / p;
    return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * p;
}

static void format_tick(char *out, size_t n, double v, double step) {
    if (fabs(v) < step * 1e-6) v = 0;
    int decimals = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
    if (fabs(v) >= 1e6 || (fabs(v) > 0 && fabs(v) < 1e-4))
        snprintf(out, n, "%.2g", v);
    else
        snprintf(out, n, "%.*f", decimals, v);
}

static void data_range(double lo[2], double hi[2], const vw_plot_series *s, int ns) {
    lo[0] = lo[1] = INFINITY;
    hi[0] = hi[1] = -INFINITY;
    for (int k = 0; k < ns; k++)
        for (int i = 0; i < s[k].n; i++) {
            float x = s[k].x[i], y = s[k].y[i];
            if (!isfinite(x) || !isfinite(y)) continue;
            if (x < lo[0]) lo[0] = x;
            if (x > hi[0]) hi[0] = x;
            if (y < lo[1]) lo[1] = y;
            if (y > hi[1]) hi[1] = y;
        }
    for (int a = 0; a < 2; a++) {
        if (!(lo[a] <= hi[a])) {
            lo[a] = 0;
            hi[a] = 1;
        } else if (hi[a] - lo[a] < 1e-12 * fmax(1.0, fabs(hi[a]))) {
            double pad = fabs(hi[a]) > 0 ? 0.5 * fabs(hi[a]) : 0.5;
            lo[a] -= pad;
            hi[a] += pad;
        }
    }
}

static void series_color(uint8_t col[3], const vw_plot_series *s, int k) {
    if (s->rgb[0] | s->rgb[1] | s->rgb[2])
        memcpy(col, s->rgb, 3);
    else
        vw_plot_palette(col, k);
}

/* Where the plot area lies on the canvas and how data maps onto it. */
typedef struct frame {
    double lo[2], hi[2], step[2]; /* x and y: the range, widened to whole ticks, and the tick step */
    int left, right, top, bottom; /* the plot area in pixels */
    double sx, sy;                /* pixels per data unit */
    int th;                       /* text height */
} frame;

/* The axes' ranges and tick steps from the data. */
static void frame_ranges(frame *f, const vw_plot_series *s, int ns, const vw_plot_options *o) {
    data_range(f->lo, f->hi, s, ns);
    if (o && o->y_from_zero && f->lo[1] > 0) f->lo[1] = 0;
    for (int a = 0; a < 2; a++) {
        f->step[a] = nice_step(f->hi[a] - f->lo[a]);
        f->lo[a] = floor(f->lo[a] / f->step[a] + 1e-9) * f->step[a];
        f->hi[a] = ceil(f->hi[a] / f->step[a] - 1e-9) * f->step[a];
    }
}

/* Margins from the widest labels; fails when the canvas leaves no room for the axes. */
static vw_status frame_layout(frame *f, const canvas *c, const vw_plot_series *s, int ns, const vw_plot_options *o,
                              vw_error *err) {
    int legend_w = 0;
    for (int k = 0; k < ns; k++)
        if (s[k].name && text_width(s[k].name) + 40 > legend_w) legend_w = text_width(s[k].name) + 40;
    int ytick_w = 0;
    for (double v = f->lo[1]; v <= f->hi[1] + f->step[1] * 0.5; v += f->step[1]) {
        char t[32];
        format_tick(t, sizeof t, v, f->step[1]);
        if (text_width(t) > ytick_w) ytick_w = text_width(t);
    }
    int th = f->th = text_height();
    f->left = MARGIN + (o && o->y_label ? th + MARGIN : 0) + ytick_w + 10;
    f->right = c->w - MARGIN - (legend_w ? legend_w + MARGIN : 0);
    f->top = MARGIN + (o && o->title ? th + MARGIN : 0);
    f->bottom = c->h - MARGIN - th - 10 - (o && o->x_label ? th + MARGIN : 0);
    if (f->right - f->left < 50 || f->bottom - f->top < 50)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "plot of %d x %d pixels leaves no room for the axes", c->w, c->h);
    f->sx = (f->right - f->left) / (f->hi[0] - f->lo[0]);
    f->sy = (f->bottom - f->top) / (f->hi[1] - f->lo[1]);
    return VW_OK;
}

/* Grid, ticks and their numbers, the box, the title and the axis labels. */
static void draw_axes(canvas *c, const frame *f, const vw_plot_options *o) {
    const uint8_t black[3] = {0, 0, 0}, grid[3] = {228, 228, 228}, grey[3] = {90, 90, 90};
    int left = f->left, right = f->right, top = f->top, bottom = f->bottom, th = f->th;
    for (double v = f->lo[0]; v <= f->hi[0] + f->step[0] * 0.5; v += f->step[0]) {
        int x = left + (int)lrint((v - f->lo[0]) * f->sx);
        fill_rect(c, x, top, x + 1, bottom, grid);
        fill_rect(c, x, bottom, x + 1, bottom + 6, black);
        char t[32];
        format_tick(t, sizeof t, v, f->step[0]);
        draw_text(c, x - text_width(t) / 2, bottom + 10, t, black, 0);
    }
    for (double v = f->lo[1]; v <= f->hi[1] + f->step[1] * 0.5; v += f->step[1]) {
        int y = bottom - (int)lrint((v - f->lo[1]) * f->sy);
        fill_rect(c, left, y, right, y + 1, grid);
        fill_rect(c, left - 6, y, left, y + 1, black);
        char t[32];
        format_tick(t, sizeof t, v, f->step[1]);
        draw_text(c, left - 10 - text_width(t), y - th / 2, t, black, 0);
    }
    fill_rect(c, left, top, right + 1, top + 1, black);
    fill_rect(c, left, bottom, right + 1, bottom + 1, black);
    fill_rect(c, left, top, left + 1, bottom + 1, black);
    fill_rect(c, right, top, right + 1, bottom + 1, black);
    if (o && o->title) draw_text(c, (left + right) / 2 - text_width(o->title) / 2, MARGIN, o->title, black, 0);
    if (o && o->x_label)
        draw_text(c, (left + right) / 2 - text_width(o->x_label) / 2, c->h - MARGIN - th, o->x_label, grey, 0);
    if (o && o->y_label) draw_text(c, MARGIN, (top + bottom) / 2 + text_width(o->y_label) / 2, o->y_label, grey, 1);
}

/* Each series as a polyline clipped to the plot area; a non-finite point breaks the line. */
static void draw_series(canvas *c, const frame *f, const vw_plot_series *s, int ns) {
    int clip[4] = {f->left + 1, f->top + 1, f->right, f->bottom};
    for (int k = 0; k < ns; k++) {
        uint8_t col[3];
        series_color(col, &s[k], k);
        int have_prev = 0;
        float px = 0, py = 0;
        for (int i = 0; i < s[k].n; i++) {
            float xv = s[k].x[i], yv = s[k].y[i];
            if (!isfinite(xv) || !isfinite(yv)) {
                have_prev = 0;
                continue;
            }
            float X = (float)(f->left + (xv - f->lo[0]) * f->sx), Y = (float)(f->bottom - (yv - f->lo[1]) * f->sy);
            if (have_prev)
                draw_line(c, px, py, X, Y, col, clip);
            else
                draw_line(c, X, Y, X, Y, col, clip);
            px = X;
            py = Y;
            have_prev = 1;
        }
    }
}

/* The legend to the right of the plot. */
static void draw_legend(canvas *c, const frame *f, const vw_plot_series *s, int ns) {
    const uint8_t black[3] = {0, 0, 0};
    int ly = f->top, th = f->th;
    for (int k = 0; k < ns; k++) {
        if (!s[k].name) continue;
        uint8_t col[3];
        series_color(col, &s[k], k);
        int lx = f->right + MARGIN;
        fill_rect(c, lx, ly + th / 2 - 2, lx + 24, ly + th / 2 + 2, col);
        draw_text(c, lx + 32, ly, s[k].name, black, 0);
        ly += th + 8;
    }
}

vw_status vw_plot_render(uint8_t *rgb, const vw_plot_series *s, int ns, const vw_plot_options *o, vw_error *err) {
    canvas c;
    vw_plot_size(&c.w, &c.h, o);
    c.rgb = rgb;
    if (c.w < 200 || c.h < 150)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "plot of %d x %d pixels is too small", c.w, c.h);
    for (int k = 0; k < ns; k++)
        if (s[k].n < 0 || (s[k].n > 0 && (!s[k].x || !s[k].y)))
            return vw_error_set(err, VW_ERR_VALUE, NULL, "plot series %d has no data arrays", k);
    const uint8_t white[3] = {255, 255, 255};
    fill_rect(&c, 0, 0, c.w, c.h, white);
    frame f;
    frame_ranges(&f, s, ns, o);
    vw_status st = frame_layout(&f, &c, s, ns, o, err);
    if (st != VW_OK) return st;
    draw_axes(&c, &f, o);
    draw_series(&c, &f, s, ns);
    draw_legend(&c, &f, s, ns);
    return VW_OK;
}

static void write_cb(void *ctx, void *data, int size) {
    vw_atomic_file *f = ctx;
    if (f->fp) fwrite(data, 1, (size_t)size, f->fp);
}

vw_status vw_plot_write_png(const char *path, const vw_plot_series *s, int n_series, const vw_plot_options *o,
                            vw_error *err) {
    int w, h;
    vw_plot_size(&w, &h, o);
    uint8_t *rgb = malloc((size_t)w * h * 3);
    if (!rgb) return vw_error_set(err, VW_ERR_NOMEM, path, "plot image of %d x %d", w, h);
    vw_status st = vw_plot_render(rgb, s, n_series, o, err);
    if (st) {
        free(rgb);
        vw_error_prefix(err, path);
        return st;
    }
    vw_atomic_file f;
    st = vw_atomic_open(&f, path, err);
    if (!st) {
        if (!stbi_write_png_to_func(write_cb, &f, w, h, 3, rgb, w * 3)) {
            vw_atomic_abort(&f);
            st = vw_error_set(err, VW_ERR_IO, path, "PNG encoding failed");
        } else {
            st = vw_atomic_commit(&f, err);
        }
    }
    free(rgb);
    return st;
}

void vw_plot_draw_text(uint8_t *rgb, int width, int height, int x, int y, const char *text, const uint8_t col[3]) {
    canvas c = {rgb, width, height};
    draw_text(&c, x, y, text, col, 0);
}

int vw_plot_text_width(const char *text) {
    return text_width(text);
}
int vw_plot_text_height(void) {
    return text_height();
}
