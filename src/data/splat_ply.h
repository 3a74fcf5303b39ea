/* splat_ply.h: Gaussian splats in the standard 3DGS (INRIA) PLY layout (point clouds: ply_points.h).
 *
 * Layout: x y z nx ny nz f_dc_0..2 f_rest_0..(3*K-1) opacity scale_0..2 rot_0..3, where opacity is
 * a logit, scale_* are log standard deviations, rot_* is a w x y z quaternion (accepted
 * unnormalised), f_rest is channel-major (all R coefficients, then G, then B) and K is 0, 3, 8 or
 * 15 for SH degree 0..3. Read: binary little/big endian and ASCII, any property order, float or
 * double or integer types; unknown properties are kept. Write: binary little endian, plus our
 * `veggie` (catalog index, -1 for none) and `veggie_perm` (0..5) when present.
 */
#ifndef VW_SPLAT_PLY_H
#define VW_SPLAT_PLY_H

#include <stdint.h>

#include "core/assignment.h"
#include "core/gaussians.h"
#include "core/status.h"

#define VW_PLY_NAME_MAX 64

typedef struct vw_splat {
    vw_gaussians g;
    int sh_degree;        /* 0..3, from the number of f_rest properties */
    vw_assignment assign; /* `veggie` and `veggie_perm`: assign.veggie NULL when the file has no
                             `veggie` (then assign.n = 0), assign.perm NULL without `veggie_perm` */
    int n_extra;          /* unknown properties kept from the file */
    char (*extra_names)[VW_PLY_NAME_MAX];
    float *extra; /* [n][n_extra] */
} vw_splat;

vw_status vw_splat_read(vw_splat *s, const char *path, vw_error *err);
vw_status vw_splat_write(const char *path, const vw_splat *s, vw_error *err);
void vw_splat_free(vw_splat *s);

#endif
