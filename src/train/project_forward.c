/* project_forward.c: EWA projection of one 3D Gaussian to a 2D splat (3DGS, Zwicker et al. 2001).
 *
 * Sigma = R S S^T R^T with R from the normalised quaternion and S = diag(exp(log_scale));
 * t = R_cam mean + t_cam; J the Jacobian of the perspective map at t, with x/z and y/z clamped to
 * the guard band; cov2d = J W Sigma W^T J^T + VW_LOWPASS_PX I computed as (T M)(T M)^T with
 * T = J W, M = R S (symmetric positive semi-definite by construction). The backward
 * (project_backward.c) is in float. */
#include <math.h>

#include "train/raster_internal.h"

void vw__cam_from_camera(vw__cam *c, const vw_camera *cam) {
    c->width = cam->width, c->height = cam->height;
    c->fx = (float)cam->fx, c->fy = (float)cam->fy, c->cx = (float)cam->cx, c->cy = (float)cam->cy;
    for (int i = 0; i < 9; i++) c->R[i] = (float)cam->R[i];
    for (int i = 0; i < 3; i++) c->t[i] = (float)cam->t[i];
    for (int i = 0; i < 9; i++) c->Rd[i] = cam->R[i];
    for (int i = 0; i < 3; i++) c->td[i] = cam->t[i];
    c->fxd = cam->fx, c->fyd = cam->fy, c->cxd = cam->cx, c->cyd = cam->cy;
    for (int i = 0; i < 3; i++)
        c->center[i] = (float)-(cam->R[0 + i] * cam->t[0] + cam->R[3 + i] * cam->t[1] + cam->R[6 + i] * cam->t[2]);
    /* gsplat: lim_x_pos = (W - cx) / fx + 0.3 tan_fovx, lim_x_neg = cx / fx + 0.3 tan_fovx. */
    double tan_x = 0.5 * cam->width / cam->fx, tan_y = 0.5 * cam->height / cam->fy;
    c->clamp_xp = (float)((cam->width - cam->cx) / cam->fx + VW_GUARD_CLAMP_FRAC * tan_x);
    c->clamp_xn = (float)(cam->cx / cam->fx + VW_GUARD_CLAMP_FRAC * tan_x);
    c->clamp_yp = (float)((cam->height - cam->cy) / cam->fy + VW_GUARD_CLAMP_FRAC * tan_y);
    c->clamp_yn = (float)(cam->cy / cam->fy + VW_GUARD_CLAMP_FRAC * tan_y);
    c->cull_xp = (float)((cam->width - cam->cx) / cam->fx + VW_GUARD_CULL_FRAC * tan_x);
    c->cull_xn = (float)(cam->cx / cam->fx + VW_GUARD_CULL_FRAC * tan_x);
    c->cull_yp = (float)((cam->height - cam->cy) / cam->fy + VW_GUARD_CULL_FRAC * tan_y);
    c->cull_yn = (float)(cam->cy / cam->fy + VW_GUARD_CULL_FRAC * tan_y);
}

/* Computed in double and stored in float: at the near plane (z ~ 0.01, fx / z in the thousands)
 * float intermediates lose the 1e-5 agreement with the reference; this is per Gaussian, so cheap. */
int vw__project(vw__proj *p, const float mean[3], const float log_scale[3], const float quat[4], const vw__cam *c) {
    p->radius = 0;
    const double *W = c->Rd;
    double t[3];
    for (int r = 0; r < 3; r++)
        t[r] = W[3 * r] * mean[0] + W[3 * r + 1] * mean[1] + W[3 * r + 2] * mean[2] + c->td[r];
    if (!(t[2] >= (double)VW_NEAR_PLANE)) return 0;
    double u = t[0] / t[2], v = t[1] / t[2];
    if (!(u <= c->cull_xp && u >= -c->cull_xn && v <= c->cull_yp && v >= -c->cull_yn)) return 0;
    double uc = fmin(fmax(u, -c->clamp_xn), c->clamp_xp);
    double vc = fmin(fmax(v, -c->clamp_yn), c->clamp_yp);
    double iz = 1.0 / t[2];
    /* J = [[fx/z, 0, -fx uc/z], [0, fy/z, -fy vc/z]]; T = J W. */
    double j00 = c->fxd * iz, j02 = -c->fxd * uc * iz, j11 = c->fyd * iz, j12 = -c->fyd * vc * iz;
    double T0[3], T1[3];
    for (int k = 0; k < 3; k++) {
        T0[k] = j00 * W[k] + j02 * W[6 + k];
        T1[k] = j11 * W[3 + k] + j12 * W[6 + k];
    }
    double n = sqrt((double)quat[0] * quat[0] + (double)quat[1] * quat[1] + (double)quat[2] * quat[2] +
                    (double)quat[3] * quat[3]);
    double w = quat[0] / n, x = quat[1] / n, y = quat[2] / n, z = quat[3] / n;
    double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                   2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    double s[3] = {exp(log_scale[0]), exp(log_scale[1]), exp(log_scale[2])};
    /* (T M)[r][k] = sum_i T[r][i] R[i][k] s[k] */
    double a0[3], a1[3];
    for (int k = 0; k < 3; k++) {
        a0[k] = (T0[0] * R[k] + T0[1] * R[3 + k] + T0[2] * R[6 + k]) * s[k];
        a1[k] = (T1[0] * R[k] + T1[1] * R[3 + k] + T1[2] * R[6 + k]) * s[k];
    }
    double ca = a0[0] * a0[0] + a0[1] * a0[1] + a0[2] * a0[2] + VW_LOWPASS_PX;
    double cb = a0[0] * a1[0] + a0[1] * a1[1] + a0[2] * a1[2];
    double cc = a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2] + VW_LOWPASS_PX;
    double det = ca * cc - cb * cb;
    if (!(det > 0.0) || !isfinite(det)) return 0;
    double idet = 1.0 / det;
    p->conic[0] = (float)(cc * idet), p->conic[1] = (float)(-cb * idet), p->conic[2] = (float)(ca * idet);
    p->cov2d[0] = (float)ca, p->cov2d[1] = (float)cb, p->cov2d[2] = (float)cc;
    double mid = 0.5 * (ca + cc);
    double lambda = mid + sqrt(fmax((double)VW_EIGEN_FLOOR, mid * mid - det));
    p->mean2d[0] = (float)(c->fxd * u + c->cxd);
    p->mean2d[1] = (float)(c->fyd * v + c->cyd);
    p->depth = (float)t[2];
    /* Beyond the cull band a radius cannot matter: cap it so that it fits an int. */
    p->radius = (int)fmin(ceil((double)VW_RADIUS_SIGMAS * sqrt(lambda)), 1e8);
    return p->radius > 0;
}
