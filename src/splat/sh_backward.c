/* sh_backward.c: backward of vw__sh_color, on batches (sh_forward.c): to the coefficients (per
 * channel, zero for a channel the forward clamped at 0) and to the unnormalised view direction
 * (so to the mean). */
#include <math.h>

#include "splat/sh_basis.h"

VW__GAUSS_CLONES void vw__sh_color_backward_batch(const vw__ggrads *d, const vw__gbatch *b, const float *d_rgb,
                                                  int d_stride, const uint8_t *clamped, int degree,
                                                  const float center[3], const vw__gparams *g) {
    int ids[VW__GB];
    for (int l = 0; l < VW__GB; l++)
        ids[l] = b->ids[l < b->n ? l : 0];
    vw__gf gr[3];
    vw__gi cl;
    for (int l = 0; l < VW__GB; l++) {
        int lane = l < b->n ? l : 0;
        for (int ch = 0; ch < 3; ch++)
            gr[ch][l] = d_rgb[lane * d_stride + ch];
        cl[l] = clamped[ids[l]];
    }
    for (int ch = 0; ch < 3; ch++)
        gr[ch] = vw__gf_sel(((cl >> ch) & 1) != 0, vw__gf_set1(0.0f), gr[ch]);
    vw__gf d_dc[3];
    if (degree == 0) { /* no direction term: the same as below with nb = 1 */
        for (int ch = 0; ch < 3; ch++)
            d_dc[ch] = VW_SH_C0 * gr[ch];
        vw__gf_scatter_add(d->dc, 3, 3, d_dc, ids, b->n);
        return;
    }
    int nb = (degree + 1) * (degree + 1), n_rest = 3 * (nb - 1);
    vw__gf m[3], dir[3], il, bs[VW__SH_BASIS_MAX], w[VW__SH_BASIS_MAX], rest[3 * VW_SH_REST_COEFFS],
        d_rest[3 * VW_SH_REST_COEFFS];
    vw__gf_gather(m, g->means, 3, 3, ids);
    vw__sh_dirs(dir, &il, m, center);
    vw__sh_basis_v(bs, degree, dir);
    const float *rows[VW__GB];
    float *d_rows[VW__GB];
    for (int l = 0; l < VW__GB; l++) {
        size_t o = (size_t)3 * VW_SH_REST_COEFFS * ids[l];
        rows[l] = g->rest + o, d_rows[l] = d->rest + o;
    }
    vw__gf_gather_rows(rest, rows, n_rest);
    for (int ch = 0; ch < 3; ch++)
        d_dc[ch] = bs[0] * gr[ch];
    for (int k = 1; k < nb; k++) {
        const vw__gf *c = rest + 3 * (k - 1);
        for (int ch = 0; ch < 3; ch++)
            d_rest[3 * (k - 1) + ch] = bs[k] * gr[ch];
        w[k] = c[0] * gr[0] + c[1] * gr[1] + c[2] * gr[2];
    }
    vw__gf dd[3];
    vw__sh_basis_grad_dot(dd, w, degree, dir);
    /* d = v / |v|: dL/dv = (dL/dd - d (d . dL/dd)) / |v|; nothing where no channel has a gradient
     * (so that infinite coefficients there give no NaN) */
    vw__gi any = (gr[0] != 0.0f) | (gr[1] != 0.0f) | (gr[2] != 0.0f);
    vw__gf dot = dir[0] * dd[0] + dir[1] * dd[1] + dir[2] * dd[2], d_m[3];
    for (int i = 0; i < 3; i++)
        d_m[i] = vw__gf_sel(any, (dd[i] - dir[i] * dot) * il, vw__gf_set1(0.0f));
    vw__gf_scatter_add(d->dc, 3, 3, d_dc, ids, b->n);
    vw__gf_scatter_add_rows(d_rows, b->n, d_rest, n_rest);
    vw__gf_scatter_add(d->means, 3, 3, d_m, ids, b->n);
}

void vw__sh_color_backward(float d_dc[3], float *d_rest, float d_dir[3], const float d_rgb[3], uint8_t clamped,
                           int degree, const float dir[3], const float *rest) {
    static const float origin[3] = {0, 0, 0}; /* dir - 0 = dir exactly */
    vw__gbatch b = {1, {0}};
    vw__gparams g = {dir, NULL, NULL, NULL, rest};
    vw__ggrads dg = {d_dir, NULL, NULL, d_dc, d_rest};
    vw__sh_color_backward_batch(&dg, &b, d_rgb, 0, &clamped, degree, origin, &g);
}
