/* contact_sheet.h: a grid picture of a catalog's vegetables, for `veggie catalog -o sheet.png`.
 * Owner: render-export (cmd_catalog.c, the catalog helper's, calls it). Each vegetable is rendered
 * by the Veggie World tracer (render.h) in its own cell, framed by its bounding sphere, seen from
 * the same direction (30 degrees up, from -x -y), lit as `veggie render` lights it, its name below. */
#ifndef VW_CONTACT_SHEET_H
#define VW_CONTACT_SHEET_H

#include "core/pool.h"
#include "core/status.h"
#include "veggie/catalog.h"

typedef struct vw_contact_sheet_options {
    int cell;   /* cell size in pixels; 0: 192 */
    int cols;   /* cells across; 0: ceil(sqrt(n)) */
    int spp;    /* samples per pixel; 0: 16 */
    int low;    /* 1: show the low-detail meshes */
} vw_contact_sheet_options;

/* Writes the sheet as a PNG, atomically. o may be NULL. Fails on an empty catalog. */
vw_status vw_contact_sheet_write(const char *png_path, const vw_catalog *c, const vw_contact_sheet_options *o,
                                 vw_pool *pool, vw_error *err);

#endif
