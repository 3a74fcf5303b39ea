/* catalog.h: the vegetables. A built-in set made by our own code (catalog_builtin.c), or any folder
 * of assets loaded with assimp (catalog_assets.c).
 *
 * Each vegetable's mesh is in its canonical frame: centred on its bounding box's centre, its axes
 * those of the box, and `extents` S = the box's size along x, y, z (what the regularizer matches).
 */
#ifndef VW_CATALOG_H
#define VW_CATALOG_H

#include "core/status.h"
#include "veggie/mesh.h"

#define VW_VEGGIE_NAME_MAX 64

typedef struct vw_vegetable {
    char name[VW_VEGGIE_NAME_MAX]; /* "carrot", "sweet_pepper" */
    vw_mesh mesh;                  /* full detail */
    vw_mesh mesh_low;              /* low detail, for instances a few pixels wide */
    float extents[3];              /* S_x, S_y, S_z */
    float mean_color[3];           /* area-weighted mean colour, sRGB in [0, 1] */
} vw_vegetable;

typedef struct vw_catalog {
    int n;
    vw_vegetable *items;
} vw_catalog;

vw_status vw_catalog_builtin(vw_catalog *c, vw_error *err);
vw_status vw_catalog_load_assets(vw_catalog *c, const char *dir, vw_error *err);
void vw_catalog_free(vw_catalog *c);
/* Index of the vegetable called name, or -1. */
int vw_catalog_find(const vw_catalog *c, const char *name);

#endif
