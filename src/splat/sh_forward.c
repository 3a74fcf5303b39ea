/* sh_forward.c: view-dependent colour from real spherical harmonics up to degree 3 (3DGS's basis,
 * sh_basis.h), on batches of Gaussians: the coefficients of 8 Gaussians are read row by row and
 * transposed into lanes (gauss_simd.h), the sums run 8 Gaussians a vector. */
#include <math.h>

#include "splat/sh_basis.h"

VW__GAUSS_CLONES void vw__sh_color_batch(float (*rgb)[3], uint8_t *clamped, const vw__gbatch *b, int degree,
                                         const float center[3], const vw__gparams *g) {
    int ids[VW__GB];
    for (int l = 0; l < VW__GB; l++)
        ids[l] = b->ids[l < b->n ? l : 0];
    vw__gf dc[3], v[3];
    vw__gf_gather(dc, g->dc, 3, 3, ids);
    int nb = (degree + 1) * (degree + 1);
    if (degree == 0) { /* the direction is not needed: the same sums as below with nb = 1 */
        for (int ch = 0; ch < 3; ch++)
            v[ch] = VW_SH_C0 * dc[ch];
    } else {
        vw__gf m[3], d[3], il, bs[VW__SH_BASIS_MAX], rest[3 * VW_SH_REST_COEFFS];
        vw__gf_gather(m, g->means, 3, 3, ids);
        vw__sh_dirs(d, &il, m, center);
        vw__sh_basis_v(bs, degree, d);
        const float *rows[VW__GB];
        for (int l = 0; l < VW__GB; l++)
            rows[l] = g->rest + (size_t)3 * VW_SH_REST_COEFFS * ids[l];
        vw__gf_gather_rows(rest, rows, 3 * (nb - 1));
        for (int ch = 0; ch < 3; ch++) {
            v[ch] = bs[0] * dc[ch];
            for (int k = 1; k < nb; k++)
                v[ch] += bs[k] * rest[3 * (k - 1) + ch];
        }
    }
    for (int l = 0; l < b->n; l++) {
        uint8_t mask = 0;
        for (int ch = 0; ch < 3; ch++) {
            float x = v[ch][l] + 0.5f;
            if (x < 0.0f) {
                x = 0.0f;
                mask |= (uint8_t)(1u << ch);
            }
            rgb[l][ch] = x;
        }
        clamped[ids[l]] = mask;
    }
}

void vw__sh_color(float rgb[3], uint8_t *clamped, int degree, const float dir[3], const float dc[3],
                  const float *rest) {
    static const float origin[3] = {0, 0, 0}; /* dir - 0 = dir exactly */
    vw__gbatch b = {1, {0}};
    vw__gparams g = {dir, NULL, NULL, dc, rest};
    vw__sh_color_batch((float(*)[3])rgb, clamped, &b, degree, origin, &g);
}
