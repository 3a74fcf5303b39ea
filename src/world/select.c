/* select.c: which Gaussians become vegetables (world.h). Filters run in a fixed order: vegetable,
 * opacity, crop boxes, size, isolation (cameras' region, then floaters), then the budget. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "world/world.h"

/* Isolation's automatic radius: the subject is dense around the cameras' focus. The radius is this
 * factor times the distance that holds half the remaining Gaussians, and never more than the
 * median camera distance (whatever is level with or behind the cameras is background). */
#define VW_ISOLATE_HALF_MASS_FACTOR 2.0f
/* ...and what the cameras look at: a Gaussian stays when it projects, in front of the camera, into
 * the central VW_ISOLATE_CENTRAL of the frame (that share of the width and of the height) in at
 * least VW_ISOLATE_VOTE of the views. Photographers centre their subject; the background drifts
 * out of the centre as the camera moves around it. */
#define VW_ISOLATE_CENTRAL 0.5f
#define VW_ISOLATE_VOTE 0.5f

float vw_gaussian_importance(const vw_gaussians *g, int i) {
    const float *ls = vw_log_scales(g) + 3 * i;
    float op = vw_sigmoidf(vw_opacity(g)[i]);
    /* volume^(2/3) = exp(2/3 * sum of log sigmas): the area the Gaussian shows. */
    return op * expf((2.0f / 3.0f) * (ls[0] + ls[1] + ls[2]));
}

/* Camera centre -R^T t (our own, so selection does not wait for scene.c). */
static void cam_center(double c[3], const vw_camera *cam) {
    for (int a = 0; a < 3; a++) c[a] = -(cam->R[a] * cam->t[0] + cam->R[3 + a] * cam->t[1] + cam->R[6 + a] * cam->t[2]);
}

int vw_cameras_focus(float focus[3], const vw_camera *cams, int n_cams) {
    /* Minimise sum_i |(I - d_i d_i^T)(x - c_i)|^2: (sum A_i) x = sum A_i c_i, A_i = I - d_i d_i^T. */
    double A[9] = {0}, b[3] = {0};
    if (n_cams < 2) return -1;
    for (int i = 0; i < n_cams; i++) {
        double c[3], d[3];
        cam_center(c, &cams[i]);
        /* The optical axis (camera +z) in the world is row 2 of the world-to-camera rotation. */
        for (int a = 0; a < 3; a++) d[a] = cams[i].R[6 + a];
        double n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (int a = 0; a < 3; a++) d[a] /= n;
        for (int r = 0; r < 3; r++)
            for (int s = 0; s < 3; s++) {
                double a = (r == s) - d[r] * d[s];
                A[3 * r + s] += a;
                b[r] += a * c[s];
            }
    }
    double det = A[0] * (A[4] * A[8] - A[5] * A[7]) - A[1] * (A[3] * A[8] - A[5] * A[6]) +
                 A[2] * (A[3] * A[7] - A[4] * A[6]);
    double tr = A[0] + A[4] + A[8];
    if (!(fabs(det) > 1e-9 * tr * tr * tr)) return -1;
    double inv[9] = {
        A[4] * A[8] - A[5] * A[7], A[2] * A[7] - A[1] * A[8], A[1] * A[5] - A[2] * A[4],
        A[5] * A[6] - A[3] * A[8], A[0] * A[8] - A[2] * A[6], A[2] * A[3] - A[0] * A[5],
        A[3] * A[7] - A[4] * A[6], A[1] * A[6] - A[0] * A[7], A[0] * A[4] - A[1] * A[3],
    };
    for (int r = 0; r < 3; r++) focus[r] = (float)((inv[3 * r] * b[0] + inv[3 * r + 1] * b[1] + inv[3 * r + 2] * b[2]) / det);
    return 0;
}

static int cmp_float(const void *a, const void *b) {
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

/* --- a hash grid for the nearest-neighbour distances of the outlier filter --- */

typedef struct grid_cell {
    int64_t key; /* INT64_MIN: empty slot */
    int start, count;
} grid_cell;

typedef struct grid {
    float h, origin[3];
    int *order;       /* point indices sorted by cell */
    grid_cell *slots; /* open addressing, power of two */
    size_t mask;
} grid;

#define GRID_BITS 21 /* cell coordinates packed into 3 x 21 bits */

static int64_t cell_key(int x, int y, int z) {
    const int64_t m = (1 << GRID_BITS) - 1, o = 1 << (GRID_BITS - 1);
    return (((int64_t)x + o) & m) | ((((int64_t)y + o) & m) << GRID_BITS) | ((((int64_t)z + o) & m) << (2 * GRID_BITS));
}

static size_t key_hash(int64_t k) { return (size_t)(((uint64_t)k * 0x9E3779B97F4A7C15ull) >> 17); }

static const grid_cell *grid_find(const grid *gr, int64_t key) {
    for (size_t s = key_hash(key) & gr->mask;; s = (s + 1) & gr->mask) {
        if (gr->slots[s].key == key) return &gr->slots[s];
        if (gr->slots[s].key == INT64_MIN) return NULL;
    }
}

typedef struct keyed {
    int64_t key;
    int idx;
} keyed;

static int cmp_keyed(const void *a, const void *b) {
    const keyed *x = a, *y = b;
    if (x->key != y->key) return (x->key > y->key) - (x->key < y->key);
    return (x->idx > y->idx) - (x->idx < y->idx);
}

static void cell_of(int c[3], const grid *gr, const float *p) {
    for (int a = 0; a < 3; a++) c[a] = (int)floorf((p[a] - gr->origin[a]) / gr->h);
}

static int grid_build(grid *gr, const float *pts, int m, float h) {
    memset(gr, 0, sizeof *gr);
    gr->h = h;
    memcpy(gr->origin, pts, 3 * sizeof(float));
    keyed *kv = malloc((size_t)m * sizeof *kv);
    size_t cap = 16;
    while (cap < (size_t)m * 2) cap <<= 1;
    gr->slots = malloc(cap * sizeof *gr->slots);
    gr->order = malloc((size_t)m * sizeof *gr->order);
    if (!kv || !gr->slots || !gr->order) {
        free(kv);
        return -1;
    }
    gr->mask = cap - 1;
    for (size_t s = 0; s < cap; s++) gr->slots[s].key = INT64_MIN;
    for (int i = 0; i < m; i++) {
        int c[3];
        cell_of(c, gr, pts + 3 * i);
        kv[i].key = cell_key(c[0], c[1], c[2]);
        kv[i].idx = i;
    }
    qsort(kv, (size_t)m, sizeof *kv, cmp_keyed);
    for (int i = 0; i < m;) {
        int j = i;
        while (j < m && kv[j].key == kv[i].key) j++;
        size_t s = key_hash(kv[i].key) & gr->mask;
        while (gr->slots[s].key != INT64_MIN) s = (s + 1) & gr->mask;
        gr->slots[s] = (grid_cell){kv[i].key, i, j - i};
        i = j;
    }
    for (int i = 0; i < m; i++) gr->order[i] = kv[i].idx;
    free(kv);
    return 0;
}

static void grid_free(grid *gr) {
    free(gr->order);
    free(gr->slots);
}

#define SOR_MAX_RINGS 3 /* neighbours further than this many cells count as this far */

/* Mean distance from point q to its VW_OUTLIER_NEIGHBOURS nearest other points. */
static float mean_knn(const grid *gr, const float *pts, int q) {
    enum { K = VW_OUTLIER_NEIGHBOURS };
    float best[K];
    int nb = 0, c[3];
    cell_of(c, gr, pts + 3 * q);
    for (int ring = 0; ring <= SOR_MAX_RINGS; ring++) {
        for (int dz = -ring; dz <= ring; dz++)
            for (int dy = -ring; dy <= ring; dy++)
                for (int dx = -ring; dx <= ring; dx++) {
                    if (abs(dx) != ring && abs(dy) != ring && abs(dz) != ring) continue;
                    const grid_cell *cell = grid_find(gr, cell_key(c[0] + dx, c[1] + dy, c[2] + dz));
                    if (!cell) continue;
                    for (int t = cell->start; t < cell->start + cell->count; t++) {
                        int o = gr->order[t];
                        if (o == q) continue;
                        float d2 = 0;
                        for (int a = 0; a < 3; a++) {
                            float e = pts[3 * o + a] - pts[3 * q + a];
                            d2 += e * e;
                        }
                        if (nb < K) {
                            int s = nb++;
                            while (s > 0 && best[s - 1] > d2) best[s] = best[s - 1], s--;
                            best[s] = d2;
                        } else if (d2 < best[K - 1]) {
                            int s = K - 1;
                            while (s > 0 && best[s - 1] > d2) best[s] = best[s - 1], s--;
                            best[s] = d2;
                        }
                    }
                }
        /* Anything in the next ring is at least ring * h away. */
        float reach = ring * gr->h;
        if (nb == K && best[K - 1] <= reach * reach) break;
    }
    double sum = 0;
    float far = (SOR_MAX_RINGS + 1) * gr->h;
    for (int s = 0; s < K; s++) sum += s < nb ? sqrtf(best[s]) : far;
    return (float)(sum / K);
}

/* Marks floaters among the m points (pts [m][3]): out[i] = 1 to drop. */
static int outliers(uint8_t *out, const float *pts, int m, float n_std) {
    memset(out, 0, (size_t)m);
    if (m <= VW_OUTLIER_NEIGHBOURS) return 0;
    /* Cell size from the robust (10th-90th percentile) extent, ~4 points a cell. */
    float *tmp = malloc((size_t)m * sizeof *tmp), *mk = malloc((size_t)m * sizeof *mk);
    if (!tmp || !mk) {
        free(tmp);
        free(mk);
        return -1;
    }
    double vol = 1;
    for (int a = 0; a < 3; a++) {
        for (int i = 0; i < m; i++) tmp[i] = pts[3 * i + a];
        qsort(tmp, (size_t)m, sizeof *tmp, cmp_float);
        float ext = tmp[(int)(0.9 * (m - 1))] - tmp[(int)(0.1 * (m - 1))];
        vol *= ext > 1e-9f ? ext / 0.8 : 1e-9;
    }
    float h = (float)cbrt(vol * 4.0 / m);
    grid gr;
    if (grid_build(&gr, pts, m, h) != 0) {
        free(tmp);
        free(mk);
        return -1;
    }
    double s = 0, s2 = 0;
    for (int i = 0; i < m; i++) {
        mk[i] = mean_knn(&gr, pts, i);
        s += mk[i];
        s2 += (double)mk[i] * mk[i];
    }
    double mean = s / m, sd = sqrt(fmax(0.0, s2 / m - mean * mean));
    for (int i = 0; i < m; i++) out[i] = mk[i] > mean + n_std * sd;
    grid_free(&gr);
    free(tmp);
    free(mk);
    return 0;
}

/* --- the selection --- */

typedef struct ranked {
    float w;
    int idx;
} ranked;

static int cmp_ranked(const void *a, const void *b) {
    const ranked *x = a, *y = b;
    if (x->w != y->w) return x->w < y->w ? 1 : -1; /* descending importance */
    return (x->idx > y->idx) - (x->idx < y->idx);
}

static int cmp_int(const void *a, const void *b) {
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static int in_obox(const vw_select_options *o, const float *p) {
    for (int c = 0; c < 3; c++) {
        float d = 0;
        for (int r = 0; r < 3; r++) d += (p[r] - o->obox_center[r]) * o->obox_rot[3 * r + c];
        if (fabsf(d) > o->obox_half[c]) return 0;
    }
    return 1;
}

static vw_status isolate(int *keep, int *n, vw_select_stats *st, const float *mu, const vw_camera *cams,
                         int n_cams, const vw_select_options *o, vw_error *err) {
    int m = *n;
    if (m == 0) return VW_OK;
    float *d = malloc((size_t)m * sizeof *d), *pts = malloc((size_t)m * 3 * sizeof *pts);
    uint8_t *drop = malloc((size_t)m);
    if (!d || !pts || !drop) {
        free(d), free(pts), free(drop);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory to isolate %d Gaussians", m);
    }
    float focus[3];
    if (cams && n_cams >= 2 && vw_cameras_focus(focus, cams, n_cams) == 0) {
        float r = o->isolate_radius;
        if (!(r > 0)) {
            for (int t = 0; t < m; t++) {
                float e2 = 0;
                for (int a = 0; a < 3; a++) e2 += (mu[3 * keep[t] + a] - focus[a]) * (mu[3 * keep[t] + a] - focus[a]);
                d[t] = sqrtf(e2);
            }
            qsort(d, (size_t)m, sizeof *d, cmp_float);
            float half = d[m / 2];
            float *cd = malloc((size_t)n_cams * sizeof *cd);
            if (!cd) {
                free(d), free(pts), free(drop);
                return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory");
            }
            for (int i = 0; i < n_cams; i++) {
                double c[3];
                cam_center(c, &cams[i]);
                cd[i] = (float)sqrt((c[0] - focus[0]) * (c[0] - focus[0]) + (c[1] - focus[1]) * (c[1] - focus[1]) +
                                    (c[2] - focus[2]) * (c[2] - focus[2]));
            }
            qsort(cd, (size_t)n_cams, sizeof *cd, cmp_float);
            r = fminf(VW_ISOLATE_HALF_MASS_FACTOR * half, cd[n_cams / 2]);
            free(cd);
        }
        int w = 0;
        for (int t = 0; t < m; t++) {
            float e2 = 0;
            for (int a = 0; a < 3; a++) e2 += (mu[3 * keep[t] + a] - focus[a]) * (mu[3 * keep[t] + a] - focus[a]);
            if (e2 <= r * r) keep[w++] = keep[t];
        }
        /* The central vote. */
        int w2 = 0, need = (int)ceilf(VW_ISOLATE_VOTE * n_cams);
        for (int t = 0; t < w; t++) {
            const float *p = mu + 3 * keep[t];
            int votes = 0;
            for (int i = 0; i < n_cams && votes < need; i++) {
                const vw_camera *c = &cams[i];
                double q[3];
                for (int a = 0; a < 3; a++) q[a] = c->R[3 * a] * p[0] + c->R[3 * a + 1] * p[1] + c->R[3 * a + 2] * p[2] + c->t[a];
                if (!(q[2] > 0)) continue;
                double u = c->fx * q[0] / q[2] + c->cx, v = c->fy * q[1] / q[2] + c->cy;
                votes += fabs(u - 0.5 * c->width) <= 0.5 * VW_ISOLATE_CENTRAL * c->width &&
                         fabs(v - 0.5 * c->height) <= 0.5 * VW_ISOLATE_CENTRAL * c->height;
            }
            if (votes >= need) keep[w2++] = keep[t];
        }
        st->n_region += m - w2;
        m = w2;
        memcpy(st->focus, focus, sizeof focus);
        st->radius = r;
    }
    for (int t = 0; t < m; t++) memcpy(pts + 3 * t, mu + 3 * keep[t], 3 * sizeof(float));
    float n_std = o->outlier_std > 0 ? o->outlier_std : VW_OUTLIER_STD_DEFAULT;
    if (outliers(drop, pts, m, n_std) != 0) {
        free(d), free(pts), free(drop);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for the outlier filter");
    }
    int w = 0;
    for (int t = 0; t < m; t++)
        if (!drop[t]) keep[w++] = keep[t];
    st->n_outlier += m - w;
    *n = w;
    free(d), free(pts), free(drop);
    return VW_OK;
}

vw_status vw_select(int *keep, int *n_keep, vw_select_stats *stats, const vw_gaussians *g, const int16_t *veggie,
                    const vw_camera *cams, int n_cams, const vw_select_options *o, vw_error *err) {
    vw_select_stats st;
    memset(&st, 0, sizeof st);
    static const vw_select_options none;
    if (!o) o = &none;
    *n_keep = 0;
    if (o->has_crop)
        for (int a = 0; a < 3; a++)
            if (!(o->crop_lo[a] <= o->crop_hi[a]))
                return vw_error_set(err, VW_ERR_ARG, NULL, "crop box: min %g > max %g on axis %d", o->crop_lo[a],
                                    o->crop_hi[a], a);
    if (o->size_min < 0 || o->size_max < 0 || (o->size_max > 0 && o->size_min > o->size_max))
        return vw_error_set(err, VW_ERR_ARG, NULL, "size limits: need 0 <= min <= max, got %g and %g", o->size_min,
                            o->size_max);
    if (o->max_instances < 0) return vw_error_set(err, VW_ERR_ARG, NULL, "max instances %d < 0", o->max_instances);
    st.n_in = g->n;
    const float *mu = vw_means(g), *ls = vw_log_scales(g), *op = vw_opacity(g);
    int n = 0;
    for (int i = 0; i < g->n; i++) {
        if (veggie && veggie[i] < 0) { st.n_no_veggie++; continue; }
        if (o->opacity_min > 0 && !(vw_sigmoidf(op[i]) >= o->opacity_min)) { st.n_opacity++; continue; }
        const float *p = mu + 3 * i;
        if (o->has_crop && !(p[0] >= o->crop_lo[0] && p[0] <= o->crop_hi[0] && p[1] >= o->crop_lo[1] &&
                             p[1] <= o->crop_hi[1] && p[2] >= o->crop_lo[2] && p[2] <= o->crop_hi[2])) {
            st.n_crop++;
            continue;
        }
        if (o->has_obox && !in_obox(o, p)) { st.n_crop++; continue; }
        if (o->size_min > 0 || o->size_max > 0) {
            float s = expf(fmaxf(ls[3 * i], fmaxf(ls[3 * i + 1], ls[3 * i + 2])));
            if (s < o->size_min || (o->size_max > 0 && s > o->size_max)) { st.n_size++; continue; }
        }
        keep[n++] = i;
    }
    if (o->isolate) {
        vw_status s = isolate(keep, &n, &st, mu, cams, n_cams, o, err);
        if (s != VW_OK) return s;
    }
    if (o->max_instances > 0 && n > o->max_instances) {
        ranked *r = malloc((size_t)n * sizeof *r);
        if (!r) return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory to rank %d Gaussians", n);
        for (int t = 0; t < n; t++) r[t] = (ranked){vw_gaussian_importance(g, keep[t]), keep[t]};
        qsort(r, (size_t)n, sizeof *r, cmp_ranked);
        for (int t = 0; t < o->max_instances; t++) keep[t] = r[t].idx;
        free(r);
        st.n_budget = n - o->max_instances;
        n = o->max_instances;
        qsort(keep, (size_t)n, sizeof *keep, cmp_int);
    }
    st.n_kept = n;
    *n_keep = n;
    if (stats) *stats = st;
    return VW_OK;
}
