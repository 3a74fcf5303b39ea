/* project_forward.c: EWA projection of one 3D Gaussian to a 2D splat (3DGS, Zwicker et al. 2001).
 *
 * Sigma = R S S^T R^T with R from the normalised quaternion and S = diag(exp(log_scale));
 * t = R_cam mean + t_cam; J the Jacobian of the perspective map at t, with x/z and y/z clamped to
 * the guard band; cov2d = J W Sigma W^T J^T + VW_LOWPASS_PX I computed as (T M)(T M)^T with
 * T = J W, M = R S (symmetric positive semi-definite by construction). The backward
 * (project_backward.c) is in float. */
#include <math.h>

#include "splat/gauss_simd.h"
#include "splat/raster_internal.h"

void vw__cam_from_camera(vw__cam *c, const vw_camera *cam) {
    c->width = cam->width, c->height = cam->height;
    c->fx = (float)cam->fx, c->fy = (float)cam->fy, c->cx = (float)cam->cx, c->cy = (float)cam->cy;
    for (int i = 0; i < 9; i++)
        c->R[i] = (float)cam->R[i];
    for (int i = 0; i < 3; i++)
        c->t[i] = (float)cam->t[i];
    for (int i = 0; i < 9; i++)
        c->Rd[i] = cam->R[i];
    for (int i = 0; i < 3; i++)
        c->td[i] = cam->t[i];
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
 * float intermediates lose the 1e-5 agreement with the reference. 8 Gaussians a vector
 * (gauss_simd.h); only exp(log_scale) is taken in float (its ~1e-7 relative error is far below
 * what the agreement needs), so that the backward's float recomputation starts from the same s. */
VW__GAUSS_CLONES void vw__project_batch(vw__proj *p, const vw__gbatch *b, const vw__gparams *g, const vw__cam *c) {
    int ids[VW__GB];
    for (int l = 0; l < VW__GB; l++)
        ids[l] = b->ids[l < b->n ? l : 0];
    vw__gf mf[3], lsf[3], qf[4];
    vw__gf_gather(mf, g->means, 3, 3, ids);
    vw__gf_gather(lsf, g->log_scales, 3, 3, ids);
    vw__gf_gather(qf, g->quats, 4, 4, ids);
    const double *W = c->Rd;
    vw__gd m[3] = {vw__gd_from_f(mf[0]), vw__gd_from_f(mf[1]), vw__gd_from_f(mf[2])}, t[3];
    for (int r = 0; r < 3; r++)
        t[r] = W[3 * r] * m[0] + W[3 * r + 1] * m[1] + W[3 * r + 2] * m[2] + c->td[r];
    vw__gl keep = t[2] >= (double)VW_NEAR_PLANE;
    vw__gd u = t[0] / t[2], v = t[1] / t[2];
    keep &=
        (u <= (double)c->cull_xp) & (u >= (double)-c->cull_xn) & (v <= (double)c->cull_yp) & (v >= (double)-c->cull_yn);
    /* the clamp in comparisons, as fmin(fmax(u, lo), hi) where u is finite */
    vw__gd uc = vw__gd_sel(u > (double)-c->clamp_xn, u, vw__gd_set1(-c->clamp_xn));
    uc = vw__gd_sel(uc < (double)c->clamp_xp, uc, vw__gd_set1(c->clamp_xp));
    vw__gd vc = vw__gd_sel(v > (double)-c->clamp_yn, v, vw__gd_set1(-c->clamp_yn));
    vc = vw__gd_sel(vc < (double)c->clamp_yp, vc, vw__gd_set1(c->clamp_yp));
    vw__gd iz = 1.0 / t[2];
    /* J = [[fx/z, 0, -fx uc/z], [0, fy/z, -fy vc/z]]; T = J W. */
    vw__gd j00 = c->fxd * iz, j02 = -c->fxd * uc * iz, j11 = c->fyd * iz, j12 = -c->fyd * vc * iz;
    vw__gd T0[3], T1[3];
    for (int k = 0; k < 3; k++) {
        T0[k] = j00 * W[k] + j02 * W[6 + k];
        T1[k] = j11 * W[3 + k] + j12 * W[6 + k];
    }
    vw__gd q[4];
    for (int k = 0; k < 4; k++)
        q[k] = vw__gd_from_f(qf[k]);
    vw__gd n = vw__gd_sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    vw__gd w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    vw__gd R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
                   2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                   2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
    vw__gd s[3];
    for (int k = 0; k < 3; k++)
        s[k] = vw__gd_from_f(vw__gf_exp(lsf[k]));
    /* (T M)[r][k] = sum_i T[r][i] R[i][k] s[k] */
    vw__gd a0[3], a1[3];
    for (int k = 0; k < 3; k++) {
        a0[k] = (T0[0] * R[k] + T0[1] * R[3 + k] + T0[2] * R[6 + k]) * s[k];
        a1[k] = (T1[0] * R[k] + T1[1] * R[3 + k] + T1[2] * R[6 + k]) * s[k];
    }
    vw__gd ca = a0[0] * a0[0] + a0[1] * a0[1] + a0[2] * a0[2] + VW_LOWPASS_PX;
    vw__gd cb = a0[0] * a1[0] + a0[1] * a1[1] + a0[2] * a1[2];
    vw__gd cc = a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2] + VW_LOWPASS_PX;
    vw__gd det = ca * cc - cb * cb;
    keep &= (det > 0.0) & (det - det == 0.0); /* positive and finite */
    vw__gd idet = 1.0 / det;
    vw__gf con[3] = {vw__gf_from_d(cc * idet), vw__gf_from_d(-cb * idet), vw__gf_from_d(ca * idet)};
    vw__gf cov[3] = {vw__gf_from_d(ca), vw__gf_from_d(cb), vw__gf_from_d(cc)};
    vw__gd mid = 0.5 * (ca + cc), disc = mid * mid - det;
    vw__gd sl =
        vw__gd_sqrt(mid + vw__gd_sqrt(vw__gd_sel(disc > (double)VW_EIGEN_FLOOR, disc, vw__gd_set1(VW_EIGEN_FLOOR))));
    vw__gf mx = vw__gf_from_d(c->fxd * u + c->cxd), my = vw__gf_from_d(c->fyd * v + c->cyd), dz = vw__gf_from_d(t[2]);
    for (int l = 0; l < b->n; l++) {
        vw__proj *o = p + l;
        o->radius = 0;
        if (!keep[l]) continue;
        o->conic[0] = con[0][l], o->conic[1] = con[1][l], o->conic[2] = con[2][l];
        o->cov2d[0] = cov[0][l], o->cov2d[1] = cov[1][l], o->cov2d[2] = cov[2][l];
        o->mean2d[0] = mx[l], o->mean2d[1] = my[l];
        o->depth = dz[l];
        /* Beyond the cull band a radius cannot matter: cap it so that it fits an int. */
        o->radius = (int)fmin(ceil((double)VW_RADIUS_SIGMAS * sl[l]), 1e8);
    }
}

int vw__project(vw__proj *p, const float mean[3], const float log_scale[3], const float quat[4], const vw__cam *c) {
    vw__gbatch b = {1, {0}};
    vw__gparams g = {mean, log_scale, quat, NULL, NULL};
    vw__project_batch(p, &b, &g, c);
    return p->radius > 0;
}
