/* sh_basis.h: the real SH basis of 3DGS (Kerbl et al. 2023, forward.cu computeColorFromSH, with
 * its signs) up to degree 3, on a batch of unit directions (gauss_simd.h), and the gradient of a
 * weighted sum of the basis functions. Shared by sh_forward.c and sh_backward.c. */
#ifndef VW_SH_BASIS_H
#define VW_SH_BASIS_H

#include "core/gaussians.h"
#include "splat/gauss_simd.h"

#define VW__SH_BASIS_MAX 16 /* (VW_SH_MAX_DEGREE + 1)^2 */

/* 3DGS's SH constants: C1 = sqrt(3 / 4pi), C2 and C3 the degree 2 and 3 normalisations. */
#define VW__SH_C1 0.4886025119029199f
#define VW__SH_C2_0 1.0925484305920792f
#define VW__SH_C2_1 -1.0925484305920792f
#define VW__SH_C2_2 0.31539156525252005f
#define VW__SH_C2_3 -1.0925484305920792f
#define VW__SH_C2_4 0.5462742152960396f
#define VW__SH_C3_0 -0.5900435899266435f
#define VW__SH_C3_1 2.890611442640554f
#define VW__SH_C3_2 -0.4570457994644658f
#define VW__SH_C3_3 0.3731763325901154f
#define VW__SH_C3_4 -0.4570457994644658f
#define VW__SH_C3_5 1.445305721320277f
#define VW__SH_C3_6 -0.5900435899266435f

/* b[k] for k < (degree + 1)^2 at the unit directions d. */
static inline void vw__sh_basis_v(vw__gf b[VW__SH_BASIS_MAX], int degree, const vw__gf d[3]) {
    vw__gf x = d[0], y = d[1], z = d[2];
    b[0] = vw__gf_set1(VW_SH_C0);
    if (degree < 1) return;
    b[1] = -VW__SH_C1 * y;
    b[2] = VW__SH_C1 * z;
    b[3] = -VW__SH_C1 * x;
    if (degree < 2) return;
    vw__gf xx = x * x, yy = y * y, zz = z * z, xy = x * y, yz = y * z, xz = x * z;
    b[4] = VW__SH_C2_0 * xy;
    b[5] = VW__SH_C2_1 * yz;
    b[6] = VW__SH_C2_2 * (2.0f * zz - xx - yy);
    b[7] = VW__SH_C2_3 * xz;
    b[8] = VW__SH_C2_4 * (xx - yy);
    if (degree < 3) return;
    b[9] = VW__SH_C3_0 * y * (3.0f * xx - yy);
    b[10] = VW__SH_C3_1 * xy * z;
    b[11] = VW__SH_C3_2 * y * (4.0f * zz - xx - yy);
    b[12] = VW__SH_C3_3 * z * (2.0f * zz - 3.0f * xx - 3.0f * yy);
    b[13] = VW__SH_C3_4 * x * (4.0f * zz - xx - yy);
    b[14] = VW__SH_C3_5 * z * (xx - yy);
    b[15] = VW__SH_C3_6 * x * (xx - 3.0f * yy);
}

/* dd = sum_{k >= 1} w[k] db_k/dd at d (d's components taken as free variables), k < (degree+1)^2. */
static inline void vw__sh_basis_grad_dot(vw__gf dd[3], const vw__gf w[VW__SH_BASIS_MAX], int degree,
                                         const vw__gf d[3]) {
    vw__gf x = d[0], y = d[1], z = d[2];
    dd[0] = dd[1] = dd[2] = vw__gf_set1(0.0f);
    if (degree < 1) return;
    dd[1] += w[1] * -VW__SH_C1;
    dd[2] += w[2] * VW__SH_C1;
    dd[0] += w[3] * -VW__SH_C1;
    if (degree < 2) return;
    vw__gf xx = x * x, yy = y * y, zz = z * z, xy = x * y, yz = y * z, xz = x * z;
    dd[0] += w[4] * (VW__SH_C2_0 * y), dd[1] += w[4] * (VW__SH_C2_0 * x);
    dd[1] += w[5] * (VW__SH_C2_1 * z), dd[2] += w[5] * (VW__SH_C2_1 * y);
    dd[0] += w[6] * (-2.0f * VW__SH_C2_2 * x), dd[1] += w[6] * (-2.0f * VW__SH_C2_2 * y);
    dd[2] += w[6] * (4.0f * VW__SH_C2_2 * z);
    dd[0] += w[7] * (VW__SH_C2_3 * z), dd[2] += w[7] * (VW__SH_C2_3 * x);
    dd[0] += w[8] * (2.0f * VW__SH_C2_4 * x), dd[1] += w[8] * (-2.0f * VW__SH_C2_4 * y);
    if (degree < 3) return;
    dd[0] += w[9] * (6.0f * VW__SH_C3_0 * xy), dd[1] += w[9] * (VW__SH_C3_0 * (3.0f * xx - 3.0f * yy));
    dd[0] += w[10] * (VW__SH_C3_1 * yz), dd[1] += w[10] * (VW__SH_C3_1 * xz), dd[2] += w[10] * (VW__SH_C3_1 * xy);
    dd[0] += w[11] * (-2.0f * VW__SH_C3_2 * xy), dd[1] += w[11] * (VW__SH_C3_2 * (4.0f * zz - xx - 3.0f * yy));
    dd[2] += w[11] * (8.0f * VW__SH_C3_2 * yz);
    dd[0] += w[12] * (-6.0f * VW__SH_C3_3 * xz), dd[1] += w[12] * (-6.0f * VW__SH_C3_3 * yz);
    dd[2] += w[12] * (VW__SH_C3_3 * (6.0f * zz - 3.0f * xx - 3.0f * yy));
    dd[0] += w[13] * (VW__SH_C3_4 * (4.0f * zz - 3.0f * xx - yy)), dd[1] += w[13] * (-2.0f * VW__SH_C3_4 * xy);
    dd[2] += w[13] * (8.0f * VW__SH_C3_4 * xz);
    dd[0] += w[14] * (2.0f * VW__SH_C3_5 * xz), dd[1] += w[14] * (-2.0f * VW__SH_C3_5 * yz);
    dd[2] += w[14] * (VW__SH_C3_5 * (xx - yy));
    dd[0] += w[15] * (VW__SH_C3_6 * (3.0f * xx - 3.0f * yy)), dd[1] += w[15] * (-6.0f * VW__SH_C3_6 * xy);
}

/* The batch's unit view directions: (mean - center) / |mean - center| (0 for a zero vector),
 * also 1 / |mean - center| in *il. */
static inline void vw__sh_dirs(vw__gf d[3], vw__gf *il, const vw__gf m[3], const float center[3]) {
    vw__gf v[3] = {m[0] - center[0], m[1] - center[1], m[2] - center[2]};
    vw__gf len = vw__gf_sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    *il = vw__gf_sel(len > 0.0f, 1.0f / len, vw__gf_set1(0.0f));
    for (int k = 0; k < 3; k++)
        d[k] = v[k] * *il;
}

#endif
