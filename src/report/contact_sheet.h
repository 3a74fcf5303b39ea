/* contact_sheet.h: every vegetable of a catalog rendered in a grid, each labelled with its name, by
 * the Veggie World ray tracer (render/render.h): one world with one instance per vegetable, far
 * apart, each seen by its own camera from the same three-quarter view, around a chosen up axis
 * (assets are usually y-up). `veggie catalog -o` writes it. */
#ifndef VW_VEGGIE_CONTACT_SHEET_H
#define VW_VEGGIE_CONTACT_SHEET_H

#include "core/pool.h"
#include "core/status.h"
#include "veggie/catalog.h"

typedef struct vw_contact_options {
    int cell;       /* pixels per vegetable image; 0: 256 */
    int spp;        /* samples per pixel; 0: the renderer's default */
    float up[3];    /* the vegetables' up axis; zero: +z (the built-in set; glTF assets are +y) */
    int low_detail; /* 1: show the low-detail meshes */
} vw_contact_options;

/* Renders the sheet into *rgb (malloc'd, [*height][*width][3]). */
vw_status vw_catalog_sheet_render(uint8_t **rgb, int *width, int *height, const vw_catalog *c,
                                  const vw_contact_options *o, vw_pool *pool, vw_error *err);
/* Renders and writes a PNG atomically. */
vw_status vw_catalog_sheet_write(const char *path, const vw_catalog *c, const vw_contact_options *o, vw_pool *pool,
                                 vw_error *err);

#endif
