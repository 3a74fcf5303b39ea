/* contact_sheet.c: the catalog's vegetables in a grid (contact_sheet.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/plot.h"
#include "render/contact_sheet.h"
#include "render/render.h"
#include "world/world.h"

#define SHEET_CELL_DEFAULT 192
#define SHEET_LABEL_PX 22      /* room under each vegetable for its name */
#define SHEET_FOV 30.0f
#define SHEET_SPACING 8.0f     /* vegetables this many bounding radii apart: none sees another */

static float radius_of(const vw_mesh *m) {
    float r = 0;
    for (int v = 0; v < m->n_vertices; v++) {
        const float *p = m->positions + 3 * v;
        r = fmaxf(r, sqrtf(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]));
    }
    return r > 0 ? r : 1;
}

vw_status vw_contact_sheet_write(const char *png_path, const vw_catalog *c, const vw_contact_sheet_options *o,
                                 vw_pool *pool, vw_error *err) {
    static const vw_contact_sheet_options none;
    if (!o) o = &none;
    if (c->n <= 0) return vw_error_set(err, VW_ERR_VALUE, png_path, "the catalog is empty: nothing to show");
    int cell = o->cell > 0 ? o->cell : SHEET_CELL_DEFAULT;
    int cols = o->cols > 0 ? o->cols : (int)ceil(sqrt((double)c->n));
    int rows = (c->n + cols - 1) / cols, ch = cell + SHEET_LABEL_PX;
    int W = cols * cell, H = rows * ch;
    /* One world: the vegetables in a row along x, far apart, each at its own scale 1. For the low
     * detail, a catalog whose full meshes are the low ones. */
    vw_catalog shown = *c;
    vw_vegetable *items = NULL;
    if (o->low) {
        items = malloc((size_t)c->n * sizeof *items);
        if (!items) return vw_error_set(err, VW_ERR_NOMEM, png_path, "no memory");
        memcpy(items, c->items, (size_t)c->n * sizeof *items);
        for (int v = 0; v < c->n; v++)
            if (items[v].mesh_low.n_triangles > 0) items[v].mesh = items[v].mesh_low;
        shown.items = items;
    }
    float rmax = 0, *rad = malloc((size_t)c->n * sizeof *rad);
    vw_instance *inst = calloc((size_t)c->n, sizeof *inst);
    uint8_t *sheet = malloc((size_t)W * H * 3), *cellpx = malloc((size_t)cell * cell * 3);
    vw_status s = VW_OK;
    if (!rad || !inst || !sheet || !cellpx) {
        s = vw_error_set(err, VW_ERR_NOMEM, png_path, "no memory for a %dx%d sheet", W, H);
        goto done;
    }
    for (int v = 0; v < c->n; v++) rad[v] = radius_of(&shown.items[v].mesh), rmax = fmaxf(rmax, rad[v]);
    for (int v = 0; v < c->n; v++) {
        inst[v].pos[0] = SHEET_SPACING * rmax * v;
        inst[v].rot[0] = inst[v].rot[4] = inst[v].rot[8] = 1;
        inst[v].scale[0] = inst[v].scale[1] = inst[v].scale[2] = 1;
        inst[v].veggie = v;
    }
    vw_world w = {c->n, inst, &shown, {0, 0, 0}, {0, 0, 0}, 0};
    vw_world_update_bounds(&w);
    vw_renderer *r = NULL;
    s = vw_renderer_new(&r, &w, err);
    if (s != VW_OK) goto done;
    memset(sheet, 255, (size_t)W * H * 3);
    const float up[3] = {0, 0, 1};
    vw_render_options ro = {.spp = o->spp, .up = {0, 0, 1}, .lod_pixels = -1};
    for (int v = 0; v < c->n && s == VW_OK; v++) {
        float d = 1.1f * rad[v] / sinf(0.5f * SHEET_FOV * (float)M_PI / 180);
        const float *t = inst[v].pos;
        float eye[3] = {t[0] - d * 0.612f, t[1] - d * 0.612f, t[2] + d * 0.5f}; /* 30 degrees up */
        vw_camera cam;
        vw_camera_look_at(&cam, eye, t, up, SHEET_FOV, cell, cell);
        s = vw_render_view(cellpx, NULL, NULL, r, &cam, &ro, pool, NULL, err);
        int cx = (v % cols) * cell, cy = (v / cols) * ch;
        for (int y = 0; y < cell && s == VW_OK; y++)
            memcpy(sheet + 3 * ((size_t)(cy + y) * W + cx), cellpx + 3 * (size_t)y * cell, (size_t)cell * 3);
        static const uint8_t ink[3] = {30, 30, 30};
        int tw = vw_plot_text_width(c->items[v].name);
        vw_plot_draw_text(sheet, W, H, cx + (cell - tw) / 2, cy + cell + (SHEET_LABEL_PX - vw_plot_text_height()) / 2,
                          c->items[v].name, ink);
    }
    vw_renderer_free(r);
    if (s == VW_OK) s = vw_render_write_png(png_path, sheet, W, H, err);
done:
    free(items), free(rad), free(inst), free(sheet), free(cellpx);
    return s;
}
