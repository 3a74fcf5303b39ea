#include "capture/align.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Eigenvector of the largest eigenvalue of a symmetric 4 x 4 matrix (cyclic Jacobi rotations:
 * A = V diag V^T, to convergence). */
static void largest_eigenvector(double v_out[4], double A[4][4]) {
    double V[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = 0;
        for (int p = 0; p < 4; p++)
            for (int q = p + 1; q < 4; q++)
                off += A[p][q] * A[p][q];
        if (off < 1e-30) break;
        for (int p = 0; p < 4; p++)
            for (int q = p + 1; q < 4; q++) {
                if (fabs(A[p][q]) < 1e-300) continue;
                double theta = 0.5 * (A[q][q] - A[p][p]) / A[p][q];
                double t = (theta >= 0 ? 1 : -1) / (fabs(theta) + sqrt(theta * theta + 1)), c = 1 / sqrt(t * t + 1),
                       s = t * c;
                for (int k = 0; k < 4; k++) { /* A <- A J */
                    double akp = A[k][p], akq = A[k][q];
                    A[k][p] = c * akp - s * akq, A[k][q] = s * akp + c * akq;
                }
                for (int k = 0; k < 4; k++) { /* A <- J^T A */
                    double apk = A[p][k], aqk = A[q][k];
                    A[p][k] = c * apk - s * aqk, A[q][k] = s * apk + c * aqk;
                }
                for (int k = 0; k < 4; k++) {
                    double vkp = V[k][p], vkq = V[k][q];
                    V[k][p] = c * vkp - s * vkq, V[k][q] = s * vkp + c * vkq;
                }
            }
    }
    int best = 0;
    for (int k = 1; k < 4; k++)
        if (A[k][k] > A[best][best]) best = k;
    for (int k = 0; k < 4; k++)
        v_out[k] = V[k][best];
}

static void quat_to_matrix(double R[9], const double q[4]) {
    double w = q[0], x = q[1], y = q[2], z = q[3];
    const double m[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                         2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                         2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    memcpy(R, m, sizeof m);
}

/* Horn's matrix N from the cross-covariance S[a][b] = sum (src_a)(dst_b) of centred points. */
static void horn_matrix(double N[4][4], const double S[3][3]) {
    double xx = S[0][0], xy = S[0][1], xz = S[0][2], yx = S[1][0], yy = S[1][1], yz = S[1][2], zx = S[2][0],
           zy = S[2][1], zz = S[2][2];
    const double n[4][4] = {{xx + yy + zz, yz - zy, zx - xz, xy - yx},
                            {yz - zy, xx - yy - zz, xy + yx, zx + xz},
                            {zx - xz, xy + yx, -xx + yy - zz, yz + zy},
                            {xy - yx, zx + xz, yz + zy, -xx - yy + zz}};
    memcpy(N, n, sizeof n);
}

vw_status vw_similarity_fit(vw_similarity *out, const double *src, const double *dst, int n, vw_error *err) {
    if (n < 3) return vw_error_set(err, VW_ERR_VALUE, "alignment", "%d point pairs, need at least 3", n);
    double ms[3] = {0}, md[3] = {0}, S[3][3] = {{0}}, var_s = 0;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++)
            ms[a] += src[3 * i + a] / n, md[a] += dst[3 * i + a] / n;
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++) {
            double sa = src[3 * i + a] - ms[a];
            var_s += sa * sa;
            for (int b = 0; b < 3; b++)
                S[a][b] += sa * (dst[3 * i + b] - md[b]);
        }
    double N[4][4], q[4];
    horn_matrix(N, S);
    largest_eigenvector(q, N);
    quat_to_matrix(out->R, q);
    /* scale: sum over points of (dst - md) . R (src - ms), over sum |src - ms|^2 (Umeyama's) */
    double num = 0;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++)
            num += out->R[3 * b + a] * S[a][b];
    if (!(var_s > 1e-18) || !(num > 0))
        return vw_error_set(err, VW_ERR_VALUE, "alignment", "the points are all in one place or do not correspond");
    out->s = num / var_s;
    for (int a = 0; a < 3; a++)
        out->t[a] = md[a] - out->s * (out->R[3 * a] * ms[0] + out->R[3 * a + 1] * ms[1] + out->R[3 * a + 2] * ms[2]);
    return VW_OK;
}

/* Angle of the rotation truth * (est * sim.R^T)^T = truth * sim.R * est^T, in degrees. */
static double rotation_error_deg(const double Rt[9], const double Re[9], const double Q[9]) {
    double M[9] = {0}, T[9] = {0};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                M[3 * i + j] += Rt[3 * i + k] * Q[3 * k + j];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                T[3 * i + j] += M[3 * i + k] * Re[3 * j + k];
    double c = 0.5 * (T[0] + T[4] + T[8] - 1);
    return acos(c > 1 ? 1 : c < -1 ? -1 : c) * 180.0 / M_PI;
}

static void apply_sim(double p[3], const vw_similarity *q, const double x[3]) {
    for (int a = 0; a < 3; a++)
        p[a] = q->s * (q->R[3 * a] * x[0] + q->R[3 * a + 1] * x[1] + q->R[3 * a + 2] * x[2]) + q->t[a];
}

static void accumulate(vw_pose_errors *out, const double *ce, const double *ct, const vw_camera *est,
                       const vw_camera *truth, int n) {
    double mean[3] = {0};
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++)
            mean[a] += ct[3 * i + a] / n;
    for (int i = 0; i < n; i++) {
        double p[3], d2 = 0, r2 = 0;
        apply_sim(p, &out->sim, ce + 3 * i);
        for (int a = 0; a < 3; a++) {
            d2 += (p[a] - ct[3 * i + a]) * (p[a] - ct[3 * i + a]);
            r2 += (ct[3 * i + a] - mean[a]) * (ct[3 * i + a] - mean[a]);
        }
        double rot = rotation_error_deg(truth[i].R, est[i].R, out->sim.R), d = sqrt(d2);
        out->rot_mean_deg += rot / n, out->pos_mean += d / n, out->spread += sqrt(r2) / n;
        if (rot > out->rot_max_deg) out->rot_max_deg = rot;
        if (d > out->pos_max) out->pos_max = d;
    }
}

vw_status vw_pose_compare(vw_pose_errors *out, const vw_camera *est, const vw_camera *truth, int n, vw_error *err) {
    memset(out, 0, sizeof *out);
    if (n < 3) return vw_error_set(err, VW_ERR_VALUE, "alignment", "%d cameras, need at least 3", n);
    double *ce = malloc(sizeof(double) * 6 * (size_t)n), *ct = ce ? ce + 3 * (size_t)n : NULL;
    if (!ce) return vw_error_set(err, VW_ERR_NOMEM, "alignment", "%d cameras", n);
    for (int i = 0; i < n; i++) {
        vw_camera_center(ce + 3 * i, &est[i]);
        vw_camera_center(ct + 3 * i, &truth[i]);
    }
    vw_status s = vw_similarity_fit(&out->sim, ce, ct, n, err);
    if (s == VW_OK) accumulate(out, ce, ct, est, truth, n), out->n = n;
    free(ce);
    return s;
}
