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

/* The sixteen vegetables of the paper (apple ... sweet_pepper), generated: the default pantry. */
vw_status vw_catalog_builtin(vw_catalog *c, vw_error *err);
/* The full pantry: the sixteen, then eleven more that fill the holes of their colour range (dark,
 * white, blue-purple, yellow: aubergine ... corn, catalog_pantry.c), 27 in all. */
vw_status vw_catalog_builtin_full(vw_catalog *c, vw_error *err);
/* The Kenney food kit's closed whole vegetables and fruit (VW_CATALOG_KENNEY_N files of its GLB
 * folder, vw_catalog_kenney_files). dir is the kit's folder, its "Models/GLB format" or any folder
 * that holds the files. Each mesh is repaired (vw_mesh_repair: welded for the check, flipped when
 * inside out) or the load fails naming the file; the folder's other files are not read. */
#define VW_CATALOG_KENNEY_N 23
vw_status vw_catalog_load_kenney(vw_catalog *c, const char *dir, vw_error *err);
extern const char *const vw_catalog_kenney_files[VW_CATALOG_KENNEY_N];

/* One entry point for the `--assets SPEC` option of every command:
 *   NULL or ""       the default pantry (vw_catalog_builtin);
 *   "builtin"        the same;
 *   "builtin:full"   the full pantry (vw_catalog_builtin_full);
 *   "kenney:DIR"     the Kenney subset from DIR (vw_catalog_load_kenney);
 *   anything else    a folder of assets (vw_catalog_load_assets). */
vw_status vw_catalog_open(vw_catalog *c, const char *spec, vw_error *err);
/* 1 when spec names one of the generated pantries (z up), 0 for files (y up, glTF / OBJ). */
int vw_catalog_spec_is_builtin(const char *spec);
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
 * that fits one fits the other within 3 % per ratio. */
#define VW_CATALOG_NEAR_DISTANCE 0.05f
/* ... and closer than this in mean colour (sRGB Euclidean, at most sqrt 3; 0.15 is about 38 of 255
 * levels on one channel) look alike too: neither shape nor colour-aware assignment tells them apart
 * well, nor does a viewer at a few pixels. veggie catalog warns about such near pairs; a pair that
 * is near in shape only is listed as told apart by colour alone. */
#define VW_CATALOG_NEAR_COLOR 0.15f
/* Euclidean distance of two vegetables' mean colours (sRGB in [0, 1]). */
float vw_catalog_color_distance(const vw_vegetable *a, const vw_vegetable *b);
/* 1 when a and b are a near pair: closer than VW_CATALOG_NEAR_DISTANCE in ratio space and than
 * VW_CATALOG_NEAR_COLOR in mean colour. */
int vw_catalog_is_near_pair(const vw_vegetable *a, const vw_vegetable *b);

/* Extents sorted ascending (a <= b <= c) and their ratios (a/b, a/c, b/c), each in (0, 1]. */
void vw_vegetable_sorted_ratios(float sorted[3], float ratios[3], const vw_vegetable *v);

#endif
