/* catalog.h: the vegetables. A built-in set made by our own code (catalog_builtin.c), or any folder
 * of assets loaded with assimp (catalog_assets.c). catalog.c: measuring, finding, freeing.
 *
 * Each vegetable's mesh is in its canonical frame: centred on its bounding box's centre, its axes
 * those of the box, and `extents` S = the box's size along x, y, z (what the regularizer matches).
 */
#ifndef VW_CATALOG_H
#define VW_CATALOG_H

#include "core/status.h"
#include "veggie/mesh.h"

#define VW_VEGGIE_NAME_MAX 64
/* The most vegetables one catalog holds (veggie indices are int16, statistics arrays fixed). */
#define VW_CATALOG_MAX 256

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

/* The sixteen vegetables of the paper (apple ... sweet_pepper), generated. */
vw_status vw_catalog_builtin(vw_catalog *c, vw_error *err);
/* Every OBJ, glTF/GLB, PLY, FBX and STL file in dir (not recursive), in name order; the vegetable
 * is named after the file (without extension). Fails naming the file when one cannot be read. */
vw_status vw_catalog_load_assets(vw_catalog *c, const char *dir, vw_error *err);
void vw_catalog_free(vw_catalog *c);
/* Index of the vegetable called name, or -1. */
int vw_catalog_find(const vw_catalog *c, const char *name);

/* Puts v's meshes in the canonical frame (both moved by the full mesh's box centre), measures the
 * extents and the mean colour. When has_low is 0 the low mesh is made a copy of the full one.
 * Fails when the mesh is empty or flat along an axis (an extent <= 0 has no ratios). */
vw_status vw_vegetable_finish(vw_vegetable *v, int has_low, vw_error *err);

/* Distance between two vegetables' shapes in ratio space, as the regularizer sees it: the smaller of
 * D(R(a), b) and D(R(b), a) (D of regularizer.h, minimised over the 6 permutations). */
float vw_catalog_pair_distance(const vw_vegetable *a, const vw_vegetable *b);
/* Two vegetables closer than this in ratio space are near duplicates for the regularizer: a Gaussian
 * that fits one fits the other within 3 % per ratio (veggie catalog warns about them). */
#define VW_CATALOG_NEAR_DISTANCE 0.05f

/* Extents sorted ascending (a <= b <= c) and their ratios (a/b, a/c, b/c), each in (0, 1]. */
void vw_vegetable_sorted_ratios(float sorted[3], float ratios[3], const vw_vegetable *v);

#endif
