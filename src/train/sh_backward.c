/* sh_backward.c: backward of vw__sh_color: to the coefficients (per channel, zero for a channel the
 * forward clamped at 0) and to the unnormalised view direction (so to the mean). */
#include <math.h>

#include "train/raster_internal.h"

void vw__sh_color_backward(float d_dc[3], float *d_rest, float d_dir[3], const float d_rgb[3], uint8_t clamped,
                           int degree, const float dir[3], const float *rest) {
    float g[3];
    for (int ch = 0; ch < 3; ch++) g[ch] = (clamped >> ch) & 1u ? 0.0f : d_rgb[ch];
    if (g[0] == 0.0f && g[1] == 0.0f && g[2] == 0.0f) return;
    if (degree == 0) { /* no direction term: the same as below with nb = 1 */
        for (int ch = 0; ch < 3; ch++) d_dc[ch] += VW_SH_C0 * g[ch];
        return;
    }
    float len = sqrtf(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    float il = len > 0.0f ? 1.0f / len : 0.0f;
    float d[3] = {dir[0] * il, dir[1] * il, dir[2] * il};
    float b[VW_SH_BASIS_MAX], db[VW_SH_BASIS_MAX][3];
    vw__sh_basis(b, db, degree, d);
    int nb = (degree + 1) * (degree + 1);
    for (int ch = 0; ch < 3; ch++) d_dc[ch] += b[0] * g[ch];
    float dd[3] = {0, 0, 0};
    for (int k = 1; k < nb; k++) {
        const float *c = rest + 3 * (k - 1);
        float *dc = d_rest + 3 * (k - 1);
        for (int ch = 0; ch < 3; ch++) dc[ch] += b[k] * g[ch];
        float w = c[0] * g[0] + c[1] * g[1] + c[2] * g[2];
        dd[0] += w * db[k][0], dd[1] += w * db[k][1], dd[2] += w * db[k][2];
    }
    if (degree < 1) return;
    /* d = v / |v|: dL/dv = (dL/dd - d (d . dL/dd)) / |v| */
    float dot = d[0] * dd[0] + d[1] * dd[1] + d[2] * dd[2];
    for (int i = 0; i < 3; i++) d_dir[i] += (dd[i] - d[i] * dot) * il;
}
