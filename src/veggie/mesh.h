/* mesh.h: an indexed triangle mesh with per-vertex colours; the form every vegetable takes.
 *
 * Owned by the veggie stage (mesh.c). Besides the allocation and bounds the rest of the program
 * uses, it has the small set of operations the catalog is built from: append one mesh to another,
 * transform, recompute normals, recentre, and the checks the tests use (closedness, volume).
 */
#ifndef VW_MESH_H
#define VW_MESH_H

#include <stdint.h>

#include "core/status.h"

typedef struct vw_mesh {
    int n_vertices;
    int n_triangles;
    float *positions;  /* [n_vertices][3] */
    float *normals;    /* [n_vertices][3], unit */
    uint8_t *colors;   /* [n_vertices][3], sRGB */
    uint32_t *indices; /* [n_triangles][3], counter-clockwise seen from outside */
} vw_mesh;

vw_status vw_mesh_alloc(vw_mesh *m, int n_vertices, int n_triangles, vw_error *err);
void vw_mesh_free(vw_mesh *m);
/* Axis-aligned bounds. An empty mesh gives lo = hi = 0. */
void vw_mesh_bounds(float lo[3], float hi[3], const vw_mesh *m);

/* Appends src's vertices and triangles to dst (dst may be empty, zero-initialised). */
vw_status vw_mesh_append(vw_mesh *dst, const vw_mesh *src, vw_error *err);
/* Deep copy (dst is overwritten, not freed first). */
vw_status vw_mesh_copy(vw_mesh *dst, const vw_mesh *src, vw_error *err);
/* p <- R p + t for every vertex (R row-major 3x3, a proper rotation times a positive scale);
 * normals are recomputed. */
void vw_mesh_transform(vw_mesh *m, const float R[9], const float t[3]);
/* Area-weighted vertex normals from the faces (a vertex with no area keeps (0, 0, 1)). */
void vw_mesh_compute_normals(vw_mesh *m);
/* Moves the mesh so its bounding box is centred on the origin. */
void vw_mesh_recentre(vw_mesh *m);
/* Reverses the winding of every triangle. */
void vw_mesh_flip(vw_mesh *m);
/* Signed volume by the divergence theorem (positive when the triangles face outward). */
double vw_mesh_signed_volume(const vw_mesh *m);
/* Surface area. */
double vw_mesh_area(const vw_mesh *m);
/* Area-weighted mean vertex colour in [0, 1] (sRGB values averaged as stored). */
void vw_mesh_mean_color(float rgb[3], const vw_mesh *m);

/* Closedness check: every undirected edge is used by exactly two triangles, once in each
 * direction (so the surface is closed and consistently oriented), no triangle repeats a vertex
 * and every index is in range. Returns VW_OK or VW_ERR_VALUE with the first offending edge.
 * Allocates a work buffer (VW_ERR_NOMEM when it cannot). */
vw_status vw_mesh_check_closed(const vw_mesh *m, vw_error *err);

/* What vw_mesh_repair did. */
typedef struct vw_mesh_repair_report {
    int welded;  /* vertices that share another's position (the topology treats them as one) */
    int dropped; /* triangles dropped: two corners at one position */
    int flipped; /* 1: the closed surface faced inward and every triangle was flipped */
} vw_mesh_repair_report;

/* Makes m closed and outward facing where it can. Vertices at one position (to 1e-6 of the box
 * diagonal) count as one vertex for the topology; they stay split in m, since the split vertices
 * carry colour edges (a texture palette's swatches). Triangles with two corners at one position are
 * dropped; when the welded surface is closed but encloses a negative volume every triangle is
 * flipped; normals are recomputed. Closed here: every welded edge a->b is matched by as many b->a
 * (shells may touch along an edge, as a stem on a fruit does in the low-poly kits). Fails with
 * VW_ERR_VALUE and the first open edge (m keeps the drops) when it is not, when an index is out of
 * range or when every triangle collapses. */
vw_status vw_mesh_repair(vw_mesh *m, vw_mesh_repair_report *rep, vw_error *err);

#endif
