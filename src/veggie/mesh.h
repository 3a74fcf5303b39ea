/* mesh.h: an indexed triangle mesh with per-vertex colours; the form every vegetable takes. */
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
/* Axis-aligned bounds. */
void vw_mesh_bounds(float lo[3], float hi[3], const vw_mesh *m);

#endif
