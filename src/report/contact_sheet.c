/* contact_sheet.c: the catalog as a labelled grid of ray-traced vegetables. */
#include "report/contact_sheet.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "core/plot.h"
#include "render/orbit.h"
#include "render/render.h"
#include "report/frames_out.h"
#include "world/world.h"

#define VW_SHEET_SPACING 50.0f /* instances this far apart (each normalised to size 1): no neighbour in view */
#define VW_SHEET_FOV 30.0f
#define VW_SHEET_AZIMUTH 0.52f /* radians: the three-quarter view */
#define VW_SHEET_ELEVATION 0.44f
#define VW_SHEET_LABEL 24 /* pixels under each image for its name */

/* The viewing direction (from the object to the eye) for a given up: azimuth around up from the
 * "front" axis, elevation above the horizontal plane. Front: -y for z-up, +z for y-up, else any. */
static void view_dir(float dir[3], const float up[3]) {
    float front[3] = {0, -1, 0};
    if (fabsf(up[2]) < 0.9f) {
        front[0] = 0;
        front[1] = 0;
        front[2] = 1;
    }
    float side[3];
    vw_vec3_cross(side, up, front);
    vw_vec3_normalize(side);
    float ce = cosf(VW_SHEET_ELEVATION), se = sinf(VW_SHEET_ELEVATION);
    for (int k = 0; k < 3; k++)
        dir[k] = ce * (cosf(VW_SHEET_AZIMUTH) * front[k] + sinf(VW_SHEET_AZIMUTH) * side[k]) + se * up[k];
    vw_vec3_normalize(dir);
}

/* A catalog whose meshes are the low-detail ones (shallow: it borrows the meshes). */
static vw_catalog low_view(const vw_catalog *c, vw_vegetable *items) {
    for (int i = 0; i < c->n; i++) {
        items[i] = c->items[i];
        items[i].mesh = c->items[i].mesh_low;
    }
    return (vw_catalog){c->n, items};
}

vw_status vw_catalog_sheet_render(uint8_t **rgb, int *width, int *height, const vw_catalog *c,
                                  const vw_contact_options *o, vw_pool *pool, vw_error *err) {
    *rgb = NULL;
    if (c->n <= 0) return vw_error_set(err, VW_ERR_VALUE, NULL, "the catalog is empty");
    int cell = o && o->cell > 0 ? o->cell : 256;
    float up[3] = {0, 0, 1};
    if (o && (o->up[0] != 0 || o->up[1] != 0 || o->up[2] != 0)) memcpy(up, o->up, sizeof up);
    vw_vec3_normalize(up);
    int cols = (int)ceil(sqrt((double)c->n)), rows = (c->n + cols - 1) / cols;
    int W = cols * cell, H = rows * (cell + VW_SHEET_LABEL);
    vw_vegetable *low_items = o && o->low_detail ? malloc((size_t)c->n * sizeof *low_items) : NULL;
    vw_catalog low = {0, NULL};
    if (low_items) low = low_view(c, low_items);
    const vw_catalog *cat = low_items ? &low : c;
    vw_world w;
    memset(&w, 0, sizeof w);
    w.n = c->n;
    w.catalog = cat;
    w.inst = calloc((size_t)c->n, sizeof *w.inst);
    uint8_t *sheet = malloc((size_t)W * H * 3), *img = malloc((size_t)cell * cell * 3);
    vw_status s = VW_OK;
    if (!w.inst || !sheet || !img || (o && o->low_detail && !low_items))
        s = vw_error_set(err, VW_ERR_NOMEM, NULL, "contact sheet of %d x %d", W, H);
    for (int i = 0; i < c->n && !s; i++) {
        vw_instance *in = &w.inst[i];
        const float *e = c->items[i].extents;
        float size = fmaxf(e[0], fmaxf(e[1], e[2]));
        in->pos[0] = VW_SHEET_SPACING * (float)i;
        in->rot[0] = in->rot[4] = in->rot[8] = 1.0f;
        in->scale[0] = in->scale[1] = in->scale[2] = 1.0f / size;
        in->veggie = i;
    }
    vw_renderer *r = NULL;
    if (!s) {
        vw_world_update_bounds(&w);
        s = vw_renderer_new(&r, &w, err);
    }
    if (!s) memset(sheet, 255, (size_t)W * H * 3);
    vw_render_options ro;
    memset(&ro, 0, sizeof ro);
    ro.spp = o ? o->spp : 0;
    memcpy(ro.up, up, sizeof up);
    ro.lod_pixels = -1.0f;
    float dir[3];
    view_dir(dir, up);
    /* The object, scaled to size 1, fits in a sphere of radius sqrt(3)/2. */
    float dist = 0.87f / sinf(0.5f * VW_SHEET_FOV * 3.14159265f / 180.0f) * 1.05f;
    const uint8_t black[3] = {0, 0, 0};
    for (int i = 0; i < c->n && !s; i++) {
        const float *target = w.inst[i].pos;
        float eye[3] = {target[0] + dist * dir[0], target[1] + dist * dir[1], target[2] + dist * dir[2]};
        vw_camera cam;
        vw_camera_look_at(&cam, eye, target, up, VW_SHEET_FOV, cell, cell);
        s = vw_render_view(img, NULL, NULL, r, &cam, &ro, pool, NULL, err);
        if (s) break;
        int x0 = (i % cols) * cell, y0 = (i / cols) * (cell + VW_SHEET_LABEL);
        for (int y = 0; y < cell; y++)
            memcpy(sheet + 3 * ((size_t)(y0 + y) * W + x0), img + 3 * (size_t)y * cell, 3 * (size_t)cell);
        char label[VW_VEGGIE_NAME_MAX];
        snprintf(label, sizeof label, "%s", c->items[i].name);
        while (strlen(label) > 1 && vw_plot_text_width(label) > cell - 8)
            label[strlen(label) - 1] = 0;
        vw_plot_draw_text(sheet, W, H, x0 + (cell - vw_plot_text_width(label)) / 2, y0 + cell + 4, label, black);
    }
    vw_renderer_free(r);
    free(w.inst);
    free(img);
    free(low_items);
    if (s) {
        free(sheet);
        return s;
    }
    *rgb = sheet;
    *width = W;
    *height = H;
    return VW_OK;
}

vw_status vw_catalog_sheet_write(const char *path, const vw_catalog *c, const vw_contact_options *o, vw_pool *pool,
                                 vw_error *err) {
    uint8_t *rgb;
    int w, h;
    vw_status s = vw_catalog_sheet_render(&rgb, &w, &h, c, o, pool, err);
    if (s) return s;
    s = vw_render_write_png(path, rgb, w, h, err);
    free(rgb);
    return s;
}
