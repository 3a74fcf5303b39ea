/* math3.h: small 3D helpers shared by every stage (inline, no state). Row-major 3x3 matrices. */
#ifndef VW_MATH3_H
#define VW_MATH3_H

#include <math.h>

static inline float vw_sigmoidf(float x) {
    return 1.0f / (1.0f + expf(-x));
}
static inline float vw_logitf(float p) {
    return logf(p / (1.0f - p));
}

/* Rotation matrix (row-major) of the quaternion q = (w, x, y, z), normalised first. */
static inline void vw_quat_to_mat3(float R[9], const float q[4]) {
    float n = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    float w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    R[0] = 1 - 2 * (y * y + z * z);
    R[1] = 2 * (x * y - w * z);
    R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z);
    R[4] = 1 - 2 * (x * x + z * z);
    R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y);
    R[7] = 2 * (y * z + w * x);
    R[8] = 1 - 2 * (x * x + y * y);
}

/* Quaternion (w, x, y, z) of a proper rotation matrix (row-major). */
static inline void vw_mat3_to_quat(float q[4], const float R[9]) {
    float tr = R[0] + R[4] + R[8];
    if (tr > 0) {
        float s = sqrtf(tr + 1.0f) * 2;
        q[0] = 0.25f * s;
        q[1] = (R[7] - R[5]) / s;
        q[2] = (R[2] - R[6]) / s;
        q[3] = (R[3] - R[1]) / s;
    } else if (R[0] > R[4] && R[0] > R[8]) {
        float s = sqrtf(1.0f + R[0] - R[4] - R[8]) * 2;
        q[0] = (R[7] - R[5]) / s;
        q[1] = 0.25f * s;
        q[2] = (R[1] + R[3]) / s;
        q[3] = (R[2] + R[6]) / s;
    } else if (R[4] > R[8]) {
        float s = sqrtf(1.0f + R[4] - R[0] - R[8]) * 2;
        q[0] = (R[2] - R[6]) / s;
        q[1] = (R[1] + R[3]) / s;
        q[2] = 0.25f * s;
        q[3] = (R[5] + R[7]) / s;
    } else {
        float s = sqrtf(1.0f + R[8] - R[0] - R[4]) * 2;
        q[0] = (R[3] - R[1]) / s;
        q[1] = (R[2] + R[6]) / s;
        q[2] = (R[5] + R[7]) / s;
        q[3] = 0.25f * s;
    }
}

/* Vectors of three floats. Each helper evaluates in the order written (left to right, no fused
 * multiply-add at our -march), so code moved onto them keeps its bits. */
static inline float vw_vec3_dot(const float a[3], const float b[3]) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
/* o = a x b; o may alias a or b. */
static inline void vw_vec3_cross(float o[3], const float a[3], const float b[3]) {
    float x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
    o[0] = x, o[1] = y, o[2] = z;
}
/* |a - b|^2 */
static inline float vw_vec3_dist2(const float a[3], const float b[3]) {
    float d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return d0 * d0 + d1 * d1 + d2 * d2;
}
/* v / |v| (each component divided); a zero (or NaN) length leaves v as it is. */
static inline void vw_vec3_normalize(float v[3]) {
    float n = sqrtf(vw_vec3_dot(v, v));
    if (n > 0) v[0] /= n, v[1] /= n, v[2] /= n;
}

static inline void vw_mat3_mul_vec(float out[3], const float M[9], const float v[3]) {
    float a = M[0] * v[0] + M[1] * v[1] + M[2] * v[2];
    float b = M[3] * v[0] + M[4] * v[1] + M[5] * v[2];
    float c = M[6] * v[0] + M[7] * v[1] + M[8] * v[2];
    out[0] = a;
    out[1] = b;
    out[2] = c;
}

/* Rotation (row-major) of XYZ Euler angles in degrees: R = Rz Ry Rx. */
static inline void vw_mat3_from_euler_deg(float R[9], const float deg[3]) {
    float a = deg[0] * (float)M_PI / 180, b = deg[1] * (float)M_PI / 180, c = deg[2] * (float)M_PI / 180;
    float ca = cosf(a), sa = sinf(a), cb = cosf(b), sb = sinf(b), cc = cosf(c), sc = sinf(c);
    R[0] = cc * cb, R[1] = cc * sb * sa - sc * ca, R[2] = cc * sb * ca + sc * sa;
    R[3] = sc * cb, R[4] = sc * sb * sa + cc * ca, R[5] = sc * sb * ca - cc * sa;
    R[6] = -sb, R[7] = cb * sa, R[8] = cb * ca;
}

/* The eigenvalues of the symmetric 3x3 matrix c (row-major), in increasing order (ties in c's
 * diagonal order after the rotations), and their unit eigenvectors as the columns of vecs, by
 * cyclic Jacobi rotations (a handful of sweeps reach double precision; math3.c). */
void vw_sym3_eigen(double vals[3], double vecs[9], const double c[9]);

#endif
