/* raster_reference.c: the plain twin of the tiled rasterizer, in double precision.
 *
 * Every pixel against every visible Gaussian, sorted by depth once for the whole image (ties by
 * index, like the tiled path's stable sort). Same rules as the tiled path (raster_internal.h):
 * near plane and guard-band culling, the clamped Jacobian, radius = ceil(3 sqrt(lambda_max)), the
 * tile-rect rule, alpha <= 0.99, skip alpha < 1/255, stop before T would fall under 1e-4. No tiles
 * lists, no sorting tricks, no pixel boxes: it is slow and obvious on purpose. */
#include <math.h>
#include <stdlib.h>

#include "splat/raster_backend.h"
#include "splat/raster_internal.h"
#include "splat/raster_tape.h"

static void quat_to_mat3_d(double R[9], const double q[4]) {
    double n = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    R[0] = 1 - 2 * (y * y + z * z), R[1] = 2 * (x * y - w * z), R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z), R[4] = 1 - 2 * (x * x + z * z), R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y), R[7] = 2 * (y * z + w * x), R[8] = 1 - 2 * (x * x + y * y);
}

int vw__project_d(vw__proj_d *p, const double mean[3], const double log_scale[3], const double quat[4],
                  const vw_camera *cam) {
    p->radius = 0;
    const double *W = cam->R;
    double t[3];
    for (int r = 0; r < 3; r++)
        t[r] = W[3 * r] * mean[0] + W[3 * r + 1] * mean[1] + W[3 * r + 2] * mean[2] + cam->t[r];
    if (!(t[2] >= (double)VW_NEAR_PLANE)) return 0;
    double tan_x = 0.5 * cam->width / cam->fx, tan_y = 0.5 * cam->height / cam->fy;
    double xp = (cam->width - cam->cx) / cam->fx, xn = cam->cx / cam->fx;
    double yp = (cam->height - cam->cy) / cam->fy, yn = cam->cy / cam->fy;
    double u = t[0] / t[2], v = t[1] / t[2];
    double cull = VW_GUARD_CULL_FRAC, clamp = VW_GUARD_CLAMP_FRAC;
    if (!(u <= xp + cull * tan_x && u >= -(xn + cull * tan_x) && v <= yp + cull * tan_y && v >= -(yn + cull * tan_y)))
        return 0;
    double uc = fmin(fmax(u, -(xn + clamp * tan_x)), xp + clamp * tan_x);
    double vc = fmin(fmax(v, -(yn + clamp * tan_y)), yp + clamp * tan_y);
    /* J (2x3) at the clamped point, then cov2d = J W Sigma W^T J^T. */
    double J[6] = {cam->fx / t[2], 0, -cam->fx * uc / t[2], 0, cam->fy / t[2], -cam->fy * vc / t[2]};
    double R[9], s[3], Sigma[9];
    quat_to_mat3_d(R, quat);
    for (int k = 0; k < 3; k++)
        s[k] = exp(log_scale[k]);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double acc = 0;
            for (int k = 0; k < 3; k++)
                acc += R[3 * i + k] * s[k] * s[k] * R[3 * j + k];
            Sigma[3 * i + j] = acc;
        }
    double T[6]; /* J W */
    for (int r = 0; r < 2; r++)
        for (int k = 0; k < 3; k++)
            T[3 * r + k] = J[3 * r] * W[k] + J[3 * r + 1] * W[3 + k] + J[3 * r + 2] * W[6 + k];
    double C[4];
    for (int r = 0; r < 2; r++)
        for (int q = 0; q < 2; q++) {
            double acc = 0;
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    acc += T[3 * r + i] * Sigma[3 * i + j] * T[3 * q + j];
            C[2 * r + q] = acc;
        }
    double a = C[0] + VW_LOWPASS_PX, b = C[1], c = C[3] + VW_LOWPASS_PX;
    double det = a * c - b * b;
    if (!(det > 0) || !isfinite(det)) return 0;
    p->cov2d[0] = a, p->cov2d[1] = b, p->cov2d[2] = c;
    p->conic[0] = c / det, p->conic[1] = -b / det, p->conic[2] = a / det;
    double mid = 0.5 * (a + c);
    double lambda = mid + sqrt(fmax((double)VW_EIGEN_FLOOR, mid * mid - det));
    p->mean2d[0] = cam->fx * u + cam->cx;
    p->mean2d[1] = cam->fy * v + cam->cy;
    p->depth = t[2];
    p->radius = (int)fmin(ceil((double)VW_RADIUS_SIGMAS * sqrt(lambda)), 1e8);
    return p->radius > 0;
}

void vw__sh_color_d(double rgb[3], int degree, const double dir[3], const double dc[3], const double *rest) {
    double len = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    double x = dir[0] / len, y = dir[1] / len, z = dir[2] / len;
    double b[16];
    b[0] = 0.28209479177387814;
    b[1] = -0.4886025119029199 * y, b[2] = 0.4886025119029199 * z, b[3] = -0.4886025119029199 * x;
    double xx = x * x, yy = y * y, zz = z * z;
    b[4] = 1.0925484305920792 * x * y, b[5] = -1.0925484305920792 * y * z;
    b[6] = 0.31539156525252005 * (2 * zz - xx - yy), b[7] = -1.0925484305920792 * x * z;
    b[8] = 0.5462742152960396 * (xx - yy);
    b[9] = -0.5900435899266435 * y * (3 * xx - yy), b[10] = 2.890611442640554 * x * y * z;
    b[11] = -0.4570457994644658 * y * (4 * zz - xx - yy), b[12] = 0.3731763325901154 * z * (2 * zz - 3 * xx - 3 * yy);
    b[13] = -0.4570457994644658 * x * (4 * zz - xx - yy), b[14] = 1.445305721320277 * z * (xx - yy);
    b[15] = -0.5900435899266435 * x * (xx - 3 * yy);
    int nb = (degree + 1) * (degree + 1);
    for (int ch = 0; ch < 3; ch++) {
        double v = b[0] * dc[ch];
        for (int k = 1; k < nb; k++)
            v += b[k] * rest[3 * (k - 1) + ch];
        v += 0.5;
        rgb[ch] = v < 0 ? 0 : v;
    }
}

void vw__composite_pixel_d(double rgb[3], double *alpha, double *depth, double *w_max, const vw__splats_d *s,
                           const int *ids, int n_ids, int px, int py, const float background[3]) {
    int tx = px / VW_TILE_SIZE, ty = py / VW_TILE_SIZE;
    double T = 1, acc[3] = {0, 0, 0}, dep = 0;
    for (int k = 0; k < n_ids; k++) {
        int g = ids[k];
        const int *r = s->rect + 4 * g;
        if (tx < r[0] || tx >= r[2] || ty < r[1] || ty >= r[3]) continue;
        double dx = s->mean2d[2 * g] - (px + 0.5), dy = s->mean2d[2 * g + 1] - (py + 0.5);
        const double *con = s->conic + 3 * g;
        double power = -0.5 * (con[0] * dx * dx + con[2] * dy * dy) - con[1] * dx * dy;
        if (power > 0) continue;
        double a = fmin((double)VW_ALPHA_MAX, s->opacity[g] * exp(power));
        if (a < (double)VW_ALPHA_MIN) continue;
        double next_T = T * (1 - a);
        if (next_T < (double)VW_T_MIN) break;
        double w = a * T;
        if (w_max && w > w_max[g]) w_max[g] = w;
        for (int ch = 0; ch < 3; ch++)
            acc[ch] += w * s->color[3 * g + ch];
        dep += w * s->depth[g];
        T = next_T;
    }
    for (int ch = 0; ch < 3; ch++)
        rgb[ch] = acc[ch] + T * background[ch];
    *alpha = 1 - T;
    *depth = dep;
}

typedef struct depth_id {
    double z;
    int id;
} depth_id;

static int cmp_depth(const void *a, const void *b) {
    const depth_id *x = a, *y = b;
    if (x->z != y->z) return x->z < y->z ? -1 : 1;
    return (x->id > y->id) - (x->id < y->id);
}

/* vw__raster_reference_d, and radii [n] (may be NULL) gets each Gaussian's radius, 0 where culled or
 * off the tile grid, w_max [n] (may be NULL, zeroed by the caller) its largest blend weight. */
static int reference_d(double *rgb, double *alpha, double *depth, int *radii, double *w_max, const vw_gaussians *g,
                       const vw_camera *cam, const vw_raster_settings *set) {
    int n = g->n;
    int tiles_x = (cam->width + VW_TILE_SIZE - 1) / VW_TILE_SIZE,
        tiles_y = (cam->height + VW_TILE_SIZE - 1) / VW_TILE_SIZE;
    size_t nn = n > 0 ? (size_t)n : 1;
    double *buf = malloc(nn * 12 * sizeof(double));
    int *rect = malloc(nn * 4 * sizeof(int)), *ids = malloc(nn * sizeof(int));
    depth_id *order = malloc(nn * sizeof *order);
    if (!buf || !rect || !ids || !order) {
        free(buf), free(rect), free(ids), free(order);
        return 0;
    }
    vw__splats_d s = {buf, buf + 2 * nn, buf + 5 * nn, buf + 6 * nn, buf + 9 * nn, rect};
    double c[3];
    for (int i = 0; i < 3; i++)
        c[i] = -(cam->R[i] * cam->t[0] + cam->R[3 + i] * cam->t[1] + cam->R[6 + i] * cam->t[2]);
    int n_vis = 0;
    for (int i = 0; i < n; i++) {
        if (radii) radii[i] = 0;
        double m[3], ls[3], q[4], dc[3], rest[3 * VW_SH_REST_COEFFS];
        for (int k = 0; k < 3; k++)
            m[k] = vw_means(g)[3 * i + k], ls[k] = vw_log_scales(g)[3 * i + k];
        for (int k = 0; k < 4; k++)
            q[k] = vw_quats(g)[4 * i + k];
        for (int k = 0; k < 3; k++)
            dc[k] = vw_sh_dc(g)[3 * i + k];
        for (int k = 0; k < 3 * VW_SH_REST_COEFFS; k++)
            rest[k] = vw_sh_rest(g)[(size_t)3 * VW_SH_REST_COEFFS * i + k];
        vw__proj_d p;
        if (!vw__project_d(&p, m, ls, q, cam)) continue;
        /* The tile rect, as vw__tile_rect does it, in double. */
        double r = p.radius, ts = VW_TILE_SIZE;
        double x0 = fmin(fmax(floor((p.mean2d[0] - r) / ts), 0), tiles_x),
               x1 = fmin(fmax(ceil((p.mean2d[0] + r) / ts), 0), tiles_x);
        double y0 = fmin(fmax(floor((p.mean2d[1] - r) / ts), 0), tiles_y),
               y1 = fmin(fmax(ceil((p.mean2d[1] + r) / ts), 0), tiles_y);
        if (!(x1 > x0 && y1 > y0)) continue;
        if (radii) radii[i] = p.radius;
        int *ri = rect + 4 * i;
        ri[0] = (int)x0, ri[1] = (int)y0, ri[2] = (int)x1, ri[3] = (int)y1;
        buf[2 * i] = p.mean2d[0], buf[2 * i + 1] = p.mean2d[1];
        for (int k = 0; k < 3; k++)
            buf[2 * nn + 3 * i + k] = p.conic[k];
        buf[5 * nn + i] = 1.0 / (1.0 + exp(-(double)vw_opacity(g)[i]));
        double dir[3] = {m[0] - c[0], m[1] - c[1], m[2] - c[2]};
        vw__sh_color_d(buf + 6 * nn + 3 * i, set->sh_degree, dir, dc, rest);
        buf[9 * nn + i] = p.depth;
        order[n_vis].z = p.depth, order[n_vis].id = i;
        n_vis++;
    }
    qsort(order, (size_t)n_vis, sizeof *order, cmp_depth);
    for (int k = 0; k < n_vis; k++)
        ids[k] = order[k].id;
    for (int py = 0; py < cam->height; py++)
        for (int px = 0; px < cam->width; px++) {
            size_t o = (size_t)py * cam->width + px;
            vw__composite_pixel_d(rgb + 3 * o, alpha + o, depth + o, w_max, &s, ids, n_vis, px, py, set->background);
        }
    free(buf), free(rect), free(ids), free(order);
    return 1;
}

int vw__raster_reference_d(double *rgb, double *alpha, double *depth, const vw_gaussians *g, const vw_camera *cam,
                           const vw_raster_settings *set) {
    return reference_d(rgb, alpha, depth, NULL, NULL, g, cam, set);
}

/* Grows the reference's outputs in the tape: rgb, alpha, out_depth for px pixels, radii for n. */
static int reserve_outputs(vw_raster_tape *t, size_t px, size_t n) {
    if (px > t->cap_px) {
        float *rgb = realloc(t->rgb, 3 * px * sizeof *rgb);
        if (rgb) t->rgb = rgb;
        float *alpha = realloc(t->alpha, px * sizeof *alpha);
        if (alpha) t->alpha = alpha;
        float *depth = realloc(t->out_depth, px * sizeof *depth);
        if (depth) t->out_depth = depth;
        if (!rgb || !alpha || !depth) return 0;
        t->cap_px = px;
    }
    if (n + 1 > t->cap_n) {
        int *radii = realloc(t->radii, (n + 1) * sizeof *radii);
        if (!radii) return 0;
        t->radii = radii;
        t->cap_n = n + 1;
    }
    return 1;
}

static int reserve_max_weight(vw_raster_tape *t, size_t n) {
    if (n <= t->cap_weight_n) return 1;
    float *w = realloc(t->max_weight, n * sizeof *w);
    if (!w) return 0;
    t->max_weight = w, t->cap_weight_n = n;
    return 1;
}

vw_status vw__raster_reference_forward(vw_raster *r, vw_raster_out *out, vw_raster_tape *t, const vw_gaussians *g,
                                       const vw_camera *cam, const vw_raster_settings *s, vw_error *err) {
    size_t px = (size_t)cam->width * cam->height, nw = s->max_weight ? (size_t)g->n + 1 : 0;
    double *d = malloc(5 * px * sizeof(double)), *w = s->max_weight ? calloc(nw, sizeof *w) : NULL;
    if (!d || (nw && !w) || !reserve_outputs(t, px, (size_t)g->n) || (nw && !reserve_max_weight(t, nw)) ||
        !reference_d(d, d + 3 * px, d + 4 * px, t->radii, w, g, cam, s)) {
        free(d), free(w);
        t->cap_px = t->cap_n = 0;
        return vw_error_set(err, VW_ERR_NOMEM, NULL,
                            "reference rasterizer: cannot allocate a %dx%d image of %d Gaussians", cam->width,
                            cam->height, g->n);
    }
    for (size_t i = 0; i < 3 * px; i++)
        t->rgb[i] = (float)d[i];
    for (size_t i = 0; i < px; i++)
        t->alpha[i] = (float)d[3 * px + i], t->out_depth[i] = (float)d[4 * px + i];
    for (size_t i = 0; w && i < (size_t)g->n; i++)
        t->max_weight[i] = (float)w[i];
    free(d), free(w);
    t->n = g->n, t->settings = *s, t->width = cam->width, t->height = cam->height;
    t->n_visible = 0;
    for (int i = 0; i < g->n; i++)
        t->n_visible += t->radii[i] > 0;
    out->width = t->width, out->height = t->height;
    out->rgb = t->rgb, out->alpha = t->alpha, out->depth = t->out_depth;
    out->radii = t->radii;
    out->n_visible = t->n_visible;
    out->max_weight = s->max_weight ? t->max_weight : NULL;
    return VW_OK;
}
