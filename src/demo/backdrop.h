/* backdrop.h: a textured room around the demo sheep, so that its views can stand in for photos.
 *
 * The sheep alone on a transparent background gives SIFT a few dozen features per view (its wool
 * is smooth), too few for structure from motion. A real capture has a background full of texture;
 * the backdrop is one: a floor under the subject, a few boxes on it and a sphere around the scene, made of cells of
 * flat random colours (dark or light, on a coarser random tint so matches are not ambiguous).
 * The floor and the boxes matter most: a floor and a far wall alone are a plane and a panorama to
 * COLMAP's two-view geometry (it will not start a model from such a pair); boxes near the subject
 * give depth and wide triangulation angles. Deterministic: the same mesh every call.
 */
#ifndef VW_DEMO_BACKDROP_H
#define VW_DEMO_BACKDROP_H

#include "core/status.h"
#include "veggie/mesh.h"

typedef struct vw_demo_backdrop {
    float radius;            /* the sphere's, centred on the origin */
    int rings;               /* its rings of 2 * rings cells (>= 4) */
    float floor_y;           /* a square floor at this height, */
    float floor_half;        /* from -floor_half to floor_half in x and z, */
    int floor_cells;         /* in floor_cells x floor_cells cells (0: no floor) */
    int n_boxes;             /* boxes standing on the floor, */
    float box_near, box_far; /* between these distances from the vertical axis, */
    float box_size;          /* about this big (0.6 to 1.4 times) */
    unsigned seed;           /* the cells' random colours */
} vw_demo_backdrop;

/* One mesh: the sphere, the floor and the boxes, made of cells of one flat random colour each. */
vw_status vw_demo_backdrop_mesh(vw_mesh *out, const vw_demo_backdrop *b, vw_error *err);

#endif
