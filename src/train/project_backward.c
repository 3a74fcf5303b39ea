/* project_backward.c: backward of vw__project, per Gaussian (3DGS / gsplat's derivation, made exact
 * for the guard-band clamp: a clamped x/z passes no gradient to x and its own to z).
 *
 * Chain: conic -> cov2d (inverse of a 2x2) -> A = T M rows (cov2d = A A^T + low-pass) -> T (and so
 * J and t) and M = R S -> R (then the quaternion, through its normalisation) and log-scales;
 * t -> mean through W^T; mean2d -> t. The forward's intermediates are recomputed, not stored. */
#include <math.h>

#include "core/math3.h"
#include "train/raster_internal.h"

/* dL/dcov2d (a, b, c with b the off-diagonal as one scalar) from dL/dconic. */
static void conic_backward(float d_cov[3], const float d_conic[3], float a, float b, float c) {
    float det = a * c - b * b;
    float i2 = 1.0f / (det * det);
    float dA = d_conic[0], dB = d_conic[1], dC = d_conic[2];
    d_cov[0] = (-c * c * dA + b * c * dB - b * b * dC) * i2;
    d_cov[1] = (2.0f * b * c * dA - (a * c + b * b) * dB + 2.0f * a * b * dC) * i2;
    d_cov[2] = (-b * b * dA + a * b * dB - a * a * dC) * i2;
}

/* dL/dq of R(q / |q|) given G = dL/dR (row-major). */
static void quat_backward(float d_q[4], const float G[9], const float q[4]) {
    float n = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    float w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    float dn[4];
    dn[0] = 2.0f * (-z * G[1] + y * G[2] + z * G[3] - x * G[5] - y * G[6] + x * G[7]);
    dn[1] = 2.0f * (y * G[1] + z * G[2] + y * G[3] - 2.0f * x * G[4] - w * G[5] + z * G[6] + w * G[7] - 2.0f * x * G[8]);
    dn[2] = 2.0f * (-2.0f * y * G[0] + x * G[1] + w * G[2] + x * G[3] + z * G[5] - w * G[6] + z * G[7] - 2.0f * y * G[8]);
    dn[3] = 2.0f * (-2.0f * z * G[0] - w * G[1] + x * G[2] + w * G[3] - 2.0f * z * G[4] + y * G[5] + x * G[6] + y * G[7]);
    float qn[4] = {w, x, y, z};
    float dot = qn[0] * dn[0] + qn[1] * dn[1] + qn[2] * dn[2] + qn[3] * dn[3];
    for (int i = 0; i < 4; i++) d_q[i] += (dn[i] - qn[i] * dot) / n;
}

void vw__project_backward(float d_mean[3], float d_log_scale[3], float d_quat[4], const float d_mean2d[2],
                          const float d_conic[3], const float mean[3], const float log_scale[3], const float quat[4],
                          const vw__cam *c) {
    /* Recompute the forward. */
    float t[3];
    vw_mat3_mul_vec(t, c->R, mean);
    t[0] += c->t[0], t[1] += c->t[1], t[2] += c->t[2];
    float u = t[0] / t[2], v = t[1] / t[2];
    /* the clamp in comparisons (fminf / fmaxf are libm calls at our -march); u, v are finite here */
    float uc = u > -c->clamp_xn ? u : -c->clamp_xn, vc = v > -c->clamp_yn ? v : -c->clamp_yn;
    uc = uc < c->clamp_xp ? uc : c->clamp_xp;
    vc = vc < c->clamp_yp ? vc : c->clamp_yp;
    float iz = 1.0f / t[2];
    float j00 = c->fx * iz, j02 = -c->fx * uc * iz, j11 = c->fy * iz, j12 = -c->fy * vc * iz;
    const float *W = c->R;
    float T0[3], T1[3];
    for (int k = 0; k < 3; k++) {
        T0[k] = j00 * W[k] + j02 * W[6 + k];
        T1[k] = j11 * W[3 + k] + j12 * W[6 + k];
    }
    float R[9];
    vw_quat_to_mat3(R, quat);
    float s[3] = {expf(log_scale[0]), expf(log_scale[1]), expf(log_scale[2])};
    float a0[3], a1[3];
    for (int k = 0; k < 3; k++) {
        a0[k] = (T0[0] * R[k] + T0[1] * R[3 + k] + T0[2] * R[6 + k]) * s[k];
        a1[k] = (T1[0] * R[k] + T1[1] * R[3 + k] + T1[2] * R[6 + k]) * s[k];
    }
    float ca = a0[0] * a0[0] + a0[1] * a0[1] + a0[2] * a0[2] + VW_LOWPASS_PX;
    float cb = a0[0] * a1[0] + a0[1] * a1[1] + a0[2] * a1[2];
    float cc = a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2] + VW_LOWPASS_PX;

    /* conic -> cov2d -> rows of A = T M. */
    float d_cov[3];
    conic_backward(d_cov, d_conic, ca, cb, cc);
    float d_a0[3], d_a1[3];
    for (int k = 0; k < 3; k++) {
        d_a0[k] = 2.0f * d_cov[0] * a0[k] + d_cov[1] * a1[k];
        d_a1[k] = d_cov[1] * a0[k] + 2.0f * d_cov[2] * a1[k];
    }
    /* A[r][k] = (T[r] . R[:, k]) s[k] */
    float d_T0[3] = {0, 0, 0}, d_T1[3] = {0, 0, 0}, G[9];
    for (int k = 0; k < 3; k++) {
        d_log_scale[k] += d_a0[k] * a0[k] + d_a1[k] * a1[k];
        for (int i = 0; i < 3; i++) {
            d_T0[i] += d_a0[k] * R[3 * i + k] * s[k];
            d_T1[i] += d_a1[k] * R[3 * i + k] * s[k];
            G[3 * i + k] = (d_a0[k] * T0[i] + d_a1[k] * T1[i]) * s[k];
        }
    }
    quat_backward(d_quat, G, quat);

    /* T = J W -> J -> t. */
    float d_j00 = 0, d_j02 = 0, d_j11 = 0, d_j12 = 0;
    for (int k = 0; k < 3; k++) {
        d_j00 += d_T0[k] * W[k];
        d_j02 += d_T0[k] * W[6 + k];
        d_j11 += d_T1[k] * W[3 + k];
        d_j12 += d_T1[k] * W[6 + k];
    }
    float iz2 = iz * iz;
    float d_t[3] = {0, 0, 0};
    d_t[2] += -c->fx * iz2 * d_j00 - c->fy * iz2 * d_j11;
    /* j02 = -fx uc / z: unclamped uc = x / z, so j02 = -fx x / z^2. */
    if (uc == u) {
        d_t[0] += -c->fx * iz2 * d_j02;
        d_t[2] += 2.0f * c->fx * t[0] * iz2 * iz * d_j02;
    } else {
        d_t[2] += c->fx * uc * iz2 * d_j02;
    }
    if (vc == v) {
        d_t[1] += -c->fy * iz2 * d_j12;
        d_t[2] += 2.0f * c->fy * t[1] * iz2 * iz * d_j12;
    } else {
        d_t[2] += c->fy * vc * iz2 * d_j12;
    }
    /* mean2d = (fx x / z + cx, fy y / z + cy) */
    d_t[0] += c->fx * iz * d_mean2d[0];
    d_t[1] += c->fy * iz * d_mean2d[1];
    d_t[2] += -c->fx * t[0] * iz2 * d_mean2d[0] - c->fy * t[1] * iz2 * d_mean2d[1];
    /* t = W mean + t_cam */
    for (int k = 0; k < 3; k++) d_mean[k] += W[k] * d_t[0] + W[3 + k] * d_t[1] + W[6 + k] * d_t[2];
}
