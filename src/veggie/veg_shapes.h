/* veg_shapes.h: the primitives the built-in vegetables are made of (internal to src/veggie).
 *
 * One generator does nearly all of it: a closed surface with the topology of a sphere, sampled on
 * a (u, v) grid, u in [0, 1] from the south pole (u = 0) to the north pole (u = 1), v in [0, 1)
 * around. A surface of revolution (lathe), a deformed sphere, ribs, lobes and cloves are callbacks
 * that map (u, v) to a point and a colour. Parts (stems, leaves, florets) are separate closed
 * surfaces appended to the same mesh, so every vegetable is a union of closed, outward-facing
 * shells.
 */
#ifndef VW_VEG_SHAPES_H
#define VW_VEG_SHAPES_H

#include "veggie/mesh.h"

#define VW_PI 3.14159265358979323846f

/* Fills pos and rgb (in [0, 1]) for the surface point (u, v). */
typedef void (*vw_veg_surface_fn)(float pos[3], float rgb[3], float u, float v, const void *ctx);

/* Builds the closed surface on n_rings (>= 2) bands and n_segs (>= 3) segments:
 * 2 + (n_rings - 1) * n_segs vertices and 2 * n_segs * (n_rings - 1) triangles. The winding is
 * chosen so that the signed volume is positive (outward faces), whatever the callback's handedness. */
vw_status vw_veg_surface(vw_mesh *out, int n_rings, int n_segs, vw_veg_surface_fn fn, const void *ctx, vw_error *err);

/* The unit-sphere direction at (u, v): (sin t cos p, sin t sin p, -cos t), t = pi u, p = 2 pi v. */
void vw_veg_sphere_dir(float d[3], float u, float v);

/* A closed part: an ellipsoid of the given radii and colour, rotated by R (row-major) and moved
 * to centre, appended to m. */
vw_status vw_veg_add_ellipsoid(vw_mesh *m, int n_rings, int n_segs, const float radii[3], const float R[9],
                               const float centre[3], const float rgb[3], float noise_amp, vw_error *err);
/* A capped cylinder (rounded ends) of radius r0 at the bottom and r1 at the top, from a to b. */
vw_status vw_veg_add_stalk(vw_mesh *m, int n_rings, int n_segs, const float a[3], const float b[3], float r0, float r1,
                           const float rgb[3], vw_error *err);

/* Grid sizes of one build: the body's and the parts' (stems, leaves, florets). */
typedef struct vw_veg_detail {
    int rings, segs;
    int part_rings, part_segs;
} vw_veg_detail;

/* Builds one vegetable's shells into m (zero-initialised) at the given detail. */
typedef vw_status (*vw_veg_builder)(vw_mesh *m, const vw_veg_detail *dt, vw_error *err);

typedef struct vw_veg_recipe {
    const char *name;
    vw_veg_builder build;
} vw_veg_recipe;

/* The vegetables of the full pantry beyond the paper's sixteen (catalog_pantry.c). */
extern const vw_veg_recipe vw_veg_pantry_extra[];
extern const int vw_veg_pantry_extra_n;

/* Rotation matrices (row-major). */
void vw_veg_rot_x(float R[9], float angle);
void vw_veg_rot_y(float R[9], float angle);
void vw_veg_rot_z(float R[9], float angle);
void vw_veg_mat_mul(float out[9], const float A[9], const float B[9]);

/* Smooth value noise in about [-1, 1], deterministic. */
float vw_veg_noise3(float x, float y, float z, int seed);
float vw_veg_smoothstep(float e0, float e1, float x);
void vw_veg_mix(float out[3], const float a[3], const float b[3], float t);

#endif
