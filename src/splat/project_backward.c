/* project_backward.c: backward of vw__project, 8 Gaussians a vector (gauss_simd.h), in float
 * (3DGS / gsplat's derivation, made exact for the guard-band clamp: a clamped x/z passes no
 * gradient to x and its own to z).
 *
 * Chain: conic -> cov2d (inverse of a 2x2) -> A = T M rows (cov2d = A A^T + low-pass) -> T (and so
 * J and t) and M = R S -> R (then the quaternion, through its normalisation) and log-scales;
 * t -> mean through W^T; mean2d -> t. The forward's intermediates are recomputed, not stored. */
#include <math.h>

#include "splat/gauss_simd.h"
#include "splat/raster_internal.h"

/* dL/dcov2d (a, b, c with b the off-diagonal as one scalar) from dL/dconic. */
static inline void conic_backward(vw__gf d_cov[3], const vw__gf d_conic[3], vw__gf a, vw__gf b, vw__gf c) {
    vw__gf det = a * c - b * b;
    vw__gf i2 = 1.0f / (det * det);
    vw__gf dA = d_conic[0], dB = d_conic[1], dC = d_conic[2];
    d_cov[0] = (-c * c * dA + b * c * dB - b * b * dC) * i2;
    d_cov[1] = (2.0f * b * c * dA - (a * c + b * b) * dB + 2.0f * a * b * dC) * i2;
    d_cov[2] = (-b * b * dA + a * b * dB - a * a * dC) * i2;
}

/* dL/dq of R(q / |q|) given G = dL/dR (row-major); qn = q / |q|. */
static inline void quat_backward(vw__gf d_q[4], const vw__gf G[9], const vw__gf qn[4], vw__gf qlen) {
    vw__gf w = qn[0], x = qn[1], y = qn[2], z = qn[3];
    vw__gf dn[4];
    dn[0] = 2.0f * (-z * G[1] + y * G[2] + z * G[3] - x * G[5] - y * G[6] + x * G[7]);
    dn[1] =
        2.0f * (y * G[1] + z * G[2] + y * G[3] - 2.0f * x * G[4] - w * G[5] + z * G[6] + w * G[7] - 2.0f * x * G[8]);
    dn[2] =
        2.0f * (-2.0f * y * G[0] + x * G[1] + w * G[2] + x * G[3] + z * G[5] - w * G[6] + z * G[7] - 2.0f * y * G[8]);
    dn[3] =
        2.0f * (-2.0f * z * G[0] - w * G[1] + x * G[2] + w * G[3] - 2.0f * z * G[4] + y * G[5] + x * G[6] + y * G[7]);
    vw__gf dot = w * dn[0] + x * dn[1] + y * dn[2] + z * dn[3];
    for (int i = 0; i < 4; i++)
        d_q[i] = (dn[i] - qn[i] * dot) / qlen;
}

VW__GAUSS_CLONES void vw__project_backward_batch(const vw__ggrads *d, const vw__gbatch *b, const float *d_2d,
                                                 int d_stride, const vw__gparams *g, const vw__cam *c) {
    int ids[VW__GB];
    for (int l = 0; l < VW__GB; l++)
        ids[l] = b->ids[l < b->n ? l : 0];
    vw__gf mean[3], ls[3], q[4], d_mean2d[2], d_conic[3];
    vw__gf_gather(mean, g->means, 3, 3, ids);
    vw__gf_gather(ls, g->log_scales, 3, 3, ids);
    vw__gf_gather(q, g->quats, 4, 4, ids);
    for (int l = 0; l < VW__GB; l++) {
        const float *r = d_2d + (l < b->n ? l : 0) * d_stride;
        d_mean2d[0][l] = r[0], d_mean2d[1][l] = r[1];
        d_conic[0][l] = r[2], d_conic[1][l] = r[3], d_conic[2][l] = r[4];
    }
    /* Recompute the forward. */
    const float *W = c->R;
    vw__gf t[3];
    for (int r = 0; r < 3; r++)
        t[r] = W[3 * r] * mean[0] + W[3 * r + 1] * mean[1] + W[3 * r + 2] * mean[2] + c->t[r];
    vw__gf u = t[0] / t[2], v = t[1] / t[2];
    /* the clamp in comparisons; u, v are finite here */
    vw__gf uc = vw__gf_sel(u > -c->clamp_xn, u, vw__gf_set1(-c->clamp_xn));
    vw__gf vc = vw__gf_sel(v > -c->clamp_yn, v, vw__gf_set1(-c->clamp_yn));
    uc = vw__gf_sel(uc < c->clamp_xp, uc, vw__gf_set1(c->clamp_xp));
    vc = vw__gf_sel(vc < c->clamp_yp, vc, vw__gf_set1(c->clamp_yp));
    vw__gf iz = 1.0f / t[2];
    vw__gf j00 = c->fx * iz, j02 = -c->fx * uc * iz, j11 = c->fy * iz, j12 = -c->fy * vc * iz;
    vw__gf T0[3], T1[3];
    for (int k = 0; k < 3; k++) {
        T0[k] = j00 * W[k] + j02 * W[6 + k];
        T1[k] = j11 * W[3 + k] + j12 * W[6 + k];
    }
    vw__gf qlen = vw__gf_sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    vw__gf qn[4] = {q[0] / qlen, q[1] / qlen, q[2] / qlen, q[3] / qlen};
    vw__gf w = qn[0], x = qn[1], y = qn[2], z = qn[3];
    vw__gf R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                   2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    vw__gf s[3] = {vw__gf_exp(ls[0]), vw__gf_exp(ls[1]), vw__gf_exp(ls[2])};
    vw__gf a0[3], a1[3];
    for (int k = 0; k < 3; k++) {
        a0[k] = (T0[0] * R[k] + T0[1] * R[3 + k] + T0[2] * R[6 + k]) * s[k];
        a1[k] = (T1[0] * R[k] + T1[1] * R[3 + k] + T1[2] * R[6 + k]) * s[k];
    }
    vw__gf ca = a0[0] * a0[0] + a0[1] * a0[1] + a0[2] * a0[2] + VW_LOWPASS_PX;
    vw__gf cb = a0[0] * a1[0] + a0[1] * a1[1] + a0[2] * a1[2];
    vw__gf cc = a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2] + VW_LOWPASS_PX;

    /* conic -> cov2d -> rows of A = T M. */
    vw__gf d_cov[3];
    conic_backward(d_cov, d_conic, ca, cb, cc);
    vw__gf d_a0[3], d_a1[3];
    for (int k = 0; k < 3; k++) {
        d_a0[k] = 2.0f * d_cov[0] * a0[k] + d_cov[1] * a1[k];
        d_a1[k] = d_cov[1] * a0[k] + 2.0f * d_cov[2] * a1[k];
    }
    /* A[r][k] = (T[r] . R[:, k]) s[k] */
    vw__gf d_T0[3] = {0}, d_T1[3] = {0}, G[9], d_ls[3];
    for (int k = 0; k < 3; k++) {
        d_ls[k] = d_a0[k] * a0[k] + d_a1[k] * a1[k];
        for (int i = 0; i < 3; i++) {
            d_T0[i] += d_a0[k] * R[3 * i + k] * s[k];
            d_T1[i] += d_a1[k] * R[3 * i + k] * s[k];
            G[3 * i + k] = (d_a0[k] * T0[i] + d_a1[k] * T1[i]) * s[k];
        }
    }
    vw__gf d_q[4];
    quat_backward(d_q, G, qn, qlen);

    /* T = J W -> J -> t. */
    vw__gf d_j00 = {0}, d_j02 = {0}, d_j11 = {0}, d_j12 = {0};
    for (int k = 0; k < 3; k++) {
        d_j00 += d_T0[k] * W[k];
        d_j02 += d_T0[k] * W[6 + k];
        d_j11 += d_T1[k] * W[3 + k];
        d_j12 += d_T1[k] * W[6 + k];
    }
    vw__gf iz2 = iz * iz, zero = vw__gf_set1(0.0f);
    vw__gf d_t[3];
    d_t[2] = -c->fx * iz2 * d_j00 - c->fy * iz2 * d_j11;
    /* j02 = -fx uc / z: unclamped uc = x / z, so j02 = -fx x / z^2; clamped, only z moves it. */
    vw__gi ux = uc == u, vy = vc == v;
    d_t[0] = vw__gf_sel(ux, -c->fx * iz2 * d_j02, zero);
    d_t[2] += vw__gf_sel(ux, 2.0f * c->fx * t[0] * iz2 * iz * d_j02, c->fx * uc * iz2 * d_j02);
    d_t[1] = vw__gf_sel(vy, -c->fy * iz2 * d_j12, zero);
    d_t[2] += vw__gf_sel(vy, 2.0f * c->fy * t[1] * iz2 * iz * d_j12, c->fy * vc * iz2 * d_j12);
    /* mean2d = (fx x / z + cx, fy y / z + cy) */
    d_t[0] += c->fx * iz * d_mean2d[0];
    d_t[1] += c->fy * iz * d_mean2d[1];
    d_t[2] += -c->fx * t[0] * iz2 * d_mean2d[0] - c->fy * t[1] * iz2 * d_mean2d[1];
    /* t = W mean + t_cam */
    vw__gf d_m[3];
    for (int k = 0; k < 3; k++)
        d_m[k] = W[k] * d_t[0] + W[3 + k] * d_t[1] + W[6 + k] * d_t[2];
    vw__gf_scatter_add(d->means, 3, 3, d_m, ids, b->n);
    vw__gf_scatter_add(d->log_scales, 3, 3, d_ls, ids, b->n);
    vw__gf_scatter_add(d->quats, 4, 4, d_q, ids, b->n);
}

void vw__project_backward(float d_mean[3], float d_log_scale[3], float d_quat[4], const float d_mean2d[2],
                          const float d_conic[3], const float mean[3], const float log_scale[3], const float quat[4],
                          const vw__cam *c) {
    float d_2d[5] = {d_mean2d[0], d_mean2d[1], d_conic[0], d_conic[1], d_conic[2]};
    vw__gbatch b = {1, {0}};
    vw__gparams g = {mean, log_scale, quat, NULL, NULL};
    vw__ggrads dg = {d_mean, d_log_scale, d_quat, NULL, NULL};
    vw__project_backward_batch(&dg, &b, d_2d, 0, &g, c);
}
