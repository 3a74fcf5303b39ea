/* sh_forward.c: view-dependent colour from real spherical harmonics up to degree 3, the basis and
 * constants of 3DGS (Kerbl et al. 2023, forward.cu computeColorFromSH), including its signs. */
#include <math.h>

#include "train/raster_internal.h"

/* 3DGS's SH constants: C1 = sqrt(3 / 4pi), C2 and C3 the degree 2 and 3 normalisations. */
static const float SH_C1 = 0.4886025119029199f;
static const float SH_C2[5] = {1.0925484305920792f, -1.0925484305920792f, 0.31539156525252005f,
                               -1.0925484305920792f, 0.5462742152960396f};
static const float SH_C3[7] = {-0.5900435899266435f, 2.890611442640554f, -0.4570457994644658f,
                               0.3731763325901154f, -0.4570457994644658f, 1.445305721320277f,
                               -0.5900435899266435f};

void vw__sh_basis(float *b, float (*g)[3], int degree, const float d[3]) {
    float x = d[0], y = d[1], z = d[2];
    b[0] = VW_SH_C0;
    if (g) g[0][0] = g[0][1] = g[0][2] = 0.0f;
    if (degree < 1) return;
    b[1] = -SH_C1 * y;
    b[2] = SH_C1 * z;
    b[3] = -SH_C1 * x;
    if (g) {
        g[1][0] = 0, g[1][1] = -SH_C1, g[1][2] = 0;
        g[2][0] = 0, g[2][1] = 0, g[2][2] = SH_C1;
        g[3][0] = -SH_C1, g[3][1] = 0, g[3][2] = 0;
    }
    if (degree < 2) return;
    float xx = x * x, yy = y * y, zz = z * z, xy = x * y, yz = y * z, xz = x * z;
    b[4] = SH_C2[0] * xy;
    b[5] = SH_C2[1] * yz;
    b[6] = SH_C2[2] * (2.0f * zz - xx - yy);
    b[7] = SH_C2[3] * xz;
    b[8] = SH_C2[4] * (xx - yy);
    if (g) {
        g[4][0] = SH_C2[0] * y, g[4][1] = SH_C2[0] * x, g[4][2] = 0;
        g[5][0] = 0, g[5][1] = SH_C2[1] * z, g[5][2] = SH_C2[1] * y;
        g[6][0] = -2.0f * SH_C2[2] * x, g[6][1] = -2.0f * SH_C2[2] * y, g[6][2] = 4.0f * SH_C2[2] * z;
        g[7][0] = SH_C2[3] * z, g[7][1] = 0, g[7][2] = SH_C2[3] * x;
        g[8][0] = 2.0f * SH_C2[4] * x, g[8][1] = -2.0f * SH_C2[4] * y, g[8][2] = 0;
    }
    if (degree < 3) return;
    b[9] = SH_C3[0] * y * (3.0f * xx - yy);
    b[10] = SH_C3[1] * xy * z;
    b[11] = SH_C3[2] * y * (4.0f * zz - xx - yy);
    b[12] = SH_C3[3] * z * (2.0f * zz - 3.0f * xx - 3.0f * yy);
    b[13] = SH_C3[4] * x * (4.0f * zz - xx - yy);
    b[14] = SH_C3[5] * z * (xx - yy);
    b[15] = SH_C3[6] * x * (xx - 3.0f * yy);
    if (g) {
        g[9][0] = 6.0f * SH_C3[0] * xy, g[9][1] = SH_C3[0] * (3.0f * xx - 3.0f * yy), g[9][2] = 0;
        g[10][0] = SH_C3[1] * yz, g[10][1] = SH_C3[1] * xz, g[10][2] = SH_C3[1] * xy;
        g[11][0] = -2.0f * SH_C3[2] * xy, g[11][1] = SH_C3[2] * (4.0f * zz - xx - 3.0f * yy);
        g[11][2] = 8.0f * SH_C3[2] * yz;
        g[12][0] = -6.0f * SH_C3[3] * xz, g[12][1] = -6.0f * SH_C3[3] * yz;
        g[12][2] = SH_C3[3] * (6.0f * zz - 3.0f * xx - 3.0f * yy);
        g[13][0] = SH_C3[4] * (4.0f * zz - 3.0f * xx - yy), g[13][1] = -2.0f * SH_C3[4] * xy;
        g[13][2] = 8.0f * SH_C3[4] * xz;
        g[14][0] = 2.0f * SH_C3[5] * xz, g[14][1] = -2.0f * SH_C3[5] * yz, g[14][2] = SH_C3[5] * (xx - yy);
        g[15][0] = SH_C3[6] * (3.0f * xx - 3.0f * yy), g[15][1] = -6.0f * SH_C3[6] * xy, g[15][2] = 0;
    }
}

void vw__sh_color(float rgb[3], uint8_t *clamped, int degree, const float dir[3], const float dc[3],
                  const float *rest) {
    if (degree == 0) { /* the direction is not needed: the same sums as below with nb = 1 */
        uint8_t mask = 0;
        for (int ch = 0; ch < 3; ch++) {
            float v = VW_SH_C0 * dc[ch] + 0.5f;
            if (v < 0.0f) {
                v = 0.0f;
                mask |= (uint8_t)(1u << ch);
            }
            rgb[ch] = v;
        }
        *clamped = mask;
        return;
    }
    float len = sqrtf(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    float il = len > 0.0f ? 1.0f / len : 0.0f;
    float d[3] = {dir[0] * il, dir[1] * il, dir[2] * il};
    float b[VW_SH_BASIS_MAX];
    vw__sh_basis(b, NULL, degree, d);
    int nb = (degree + 1) * (degree + 1);
    uint8_t mask = 0;
    for (int ch = 0; ch < 3; ch++) {
        float v = b[0] * dc[ch];
        for (int k = 1; k < nb; k++) v += b[k] * rest[3 * (k - 1) + ch];
        v += 0.5f;
        if (v < 0.0f) {
            v = 0.0f;
            mask |= (uint8_t)(1u << ch);
        }
        rgb[ch] = v;
    }
    *clamped = mask;
}
