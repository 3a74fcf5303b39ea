/* plot.h: line plots written as PNG images: axes, ticks with numbers, axis labels, a title, a
 * legend, any number of series with their own colours. For the per-vegetable count curves (the
 * paper's Figure 3) and for loss / PSNR curves. Text is drawn with stb_easy_font (libstb-dev).
 *
 * Owned by the veggie stage (plot.c); any stage may use it.
 */
#ifndef VW_PLOT_H
#define VW_PLOT_H

#include <stdint.h>

#include "core/status.h"

typedef struct vw_plot_series {
    const char *name;   /* legend label; NULL: left out of the legend */
    const float *x, *y; /* [n]; a non-finite point breaks the line */
    int n;
    uint8_t rgb[3]; /* all zero: the palette colour of the series' index */
} vw_plot_series;

typedef struct vw_plot_options {
    int width, height;                     /* pixels; 0: 960 x 600 */
    const char *title, *x_label, *y_label; /* NULL: none */
    int y_from_zero;                       /* 1: the y axis starts at 0 (counts) */
} vw_plot_options;

#define VW_PLOT_DEFAULT_WIDTH 960
#define VW_PLOT_DEFAULT_HEIGHT 600
#define VW_PLOT_PALETTE_SIZE 16

/* The i-th palette colour (i modulo VW_PLOT_PALETTE_SIZE): tab10 then the lighter tab20 tones. */
void vw_plot_palette(uint8_t rgb[3], int i);
/* Width and height the options resolve to. */
void vw_plot_size(int *width, int *height, const vw_plot_options *o);
/* Draws the plot into rgb [height][width][3] (sizes from vw_plot_size). */
vw_status vw_plot_render(uint8_t *rgb, const vw_plot_series *s, int n_series, const vw_plot_options *o, vw_error *err);
/* Renders and writes a PNG atomically. */
vw_status vw_plot_write_png(const char *path, const vw_plot_series *s, int n_series, const vw_plot_options *o,
                            vw_error *err);

/* Text in the plots' font (stb_easy_font at twice its size) into any RGB image, clipped; top-left
 * corner at (x, y). For labels on other figures (the catalog's contact sheet). */
void vw_plot_draw_text(uint8_t *rgb, int width, int height, int x, int y, const char *text, const uint8_t col[3]);
int vw_plot_text_width(const char *text);
int vw_plot_text_height(void);

#endif
