/* mesh.c: allocation, bounds and the small geometric operations the catalog is built from. */
#include "veggie/mesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

vw_status vw_mesh_alloc(vw_mesh *m, int n_vertices, int n_triangles, vw_error *err) {
    memset(m, 0, sizeof *m);
    if (n_vertices < 0 || n_triangles < 0)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "mesh with %d vertices and %d triangles", n_vertices, n_triangles);
    size_t nv = (size_t)n_vertices, nt = (size_t)n_triangles;
    m->positions = malloc(nv * 3 * sizeof(float) + 1);
    m->normals = malloc(nv * 3 * sizeof(float) + 1);
    m->colors = malloc(nv * 3 + 1);
    m->indices = malloc(nt * 3 * sizeof(uint32_t) + 1);
    if (!m->positions || !m->normals || !m->colors || !m->indices) {
        vw_mesh_free(m);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "mesh of %d vertices, %d triangles", n_vertices, n_triangles);
    }
    m->n_vertices = n_vertices;
    m->n_triangles = n_triangles;
    return VW_OK;
}

void vw_mesh_free(vw_mesh *m) {
    if (!m) return;
    free(m->positions);
    free(m->normals);
    free(m->colors);
    free(m->indices);
    memset(m, 0, sizeof *m);
}

void vw_mesh_bounds(float lo[3], float hi[3], const vw_mesh *m) {
    for (int k = 0; k < 3; k++)
        lo[k] = hi[k] = 0.0f;
    for (int i = 0; i < m->n_vertices; i++) {
        const float *p = m->positions + 3 * i;
        for (int k = 0; k < 3; k++) {
            if (i == 0 || p[k] < lo[k]) lo[k] = p[k];
            if (i == 0 || p[k] > hi[k]) hi[k] = p[k];
        }
    }
}

vw_status vw_mesh_append(vw_mesh *dst, const vw_mesh *src, vw_error *err) {
    vw_mesh out;
    vw_status s = vw_mesh_alloc(&out, dst->n_vertices + src->n_vertices, dst->n_triangles + src->n_triangles, err);
    if (s) return s;
    size_t nv0 = (size_t)dst->n_vertices, nv1 = (size_t)src->n_vertices;
    size_t nt0 = (size_t)dst->n_triangles, nt1 = (size_t)src->n_triangles;
    if (nv0) {
        memcpy(out.positions, dst->positions, nv0 * 3 * sizeof(float));
        memcpy(out.normals, dst->normals, nv0 * 3 * sizeof(float));
        memcpy(out.colors, dst->colors, nv0 * 3);
    }
    if (nt0) memcpy(out.indices, dst->indices, nt0 * 3 * sizeof(uint32_t));
    if (nv1) {
        memcpy(out.positions + nv0 * 3, src->positions, nv1 * 3 * sizeof(float));
        memcpy(out.normals + nv0 * 3, src->normals, nv1 * 3 * sizeof(float));
        memcpy(out.colors + nv0 * 3, src->colors, nv1 * 3);
    }
    for (size_t i = 0; i < nt1 * 3; i++)
        out.indices[nt0 * 3 + i] = src->indices[i] + (uint32_t)nv0;
    vw_mesh_free(dst);
    *dst = out;
    return VW_OK;
}

vw_status vw_mesh_copy(vw_mesh *dst, const vw_mesh *src, vw_error *err) {
    memset(dst, 0, sizeof *dst);
    return vw_mesh_append(dst, src, err);
}

void vw_mesh_transform(vw_mesh *m, const float R[9], const float t[3]) {
    for (int i = 0; i < m->n_vertices; i++) {
        float *p = m->positions + 3 * i;
        float x = p[0], y = p[1], z = p[2];
        for (int k = 0; k < 3; k++)
            p[k] = R[3 * k] * x + R[3 * k + 1] * y + R[3 * k + 2] * z + t[k];
    }
    vw_mesh_compute_normals(m);
}

static void tri_cross(double n[3], const float *a, const float *b, const float *c) {
    double e1[3], e2[3];
    for (int k = 0; k < 3; k++) {
        e1[k] = (double)b[k] - a[k];
        e2[k] = (double)c[k] - a[k];
    }
    n[0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[2] = e1[0] * e2[1] - e1[1] * e2[0];
}

void vw_mesh_compute_normals(vw_mesh *m) {
    memset(m->normals, 0, (size_t)m->n_vertices * 3 * sizeof(float));
    for (int t = 0; t < m->n_triangles; t++) {
        const uint32_t *ix = m->indices + 3 * t;
        double n[3];
        tri_cross(n, m->positions + 3 * ix[0], m->positions + 3 * ix[1], m->positions + 3 * ix[2]);
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                m->normals[3 * ix[j] + k] += (float)n[k];
    }
    for (int i = 0; i < m->n_vertices; i++) {
        float *n = m->normals + 3 * i;
        float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (len > 0) {
            n[0] /= len;
            n[1] /= len;
            n[2] /= len;
        } else {
            n[0] = 0;
            n[1] = 0;
            n[2] = 1;
        }
    }
}

void vw_mesh_recentre(vw_mesh *m) {
    float lo[3], hi[3];
    vw_mesh_bounds(lo, hi, m);
    for (int i = 0; i < m->n_vertices; i++)
        for (int k = 0; k < 3; k++)
            m->positions[3 * i + k] -= 0.5f * (lo[k] + hi[k]);
}

void vw_mesh_flip(vw_mesh *m) {
    for (int t = 0; t < m->n_triangles; t++) {
        uint32_t tmp = m->indices[3 * t + 1];
        m->indices[3 * t + 1] = m->indices[3 * t + 2];
        m->indices[3 * t + 2] = tmp;
    }
    for (int i = 0; i < m->n_vertices * 3; i++)
        m->normals[i] = -m->normals[i];
}

double vw_mesh_signed_volume(const vw_mesh *m) {
    double v = 0;
    for (int t = 0; t < m->n_triangles; t++) {
        const uint32_t *ix = m->indices + 3 * t;
        const float *a = m->positions + 3 * ix[0], *b = m->positions + 3 * ix[1], *c = m->positions + 3 * ix[2];
        v += (double)a[0] * ((double)b[1] * c[2] - (double)b[2] * c[1]) -
             (double)a[1] * ((double)b[0] * c[2] - (double)b[2] * c[0]) +
             (double)a[2] * ((double)b[0] * c[1] - (double)b[1] * c[0]);
    }
    return v / 6.0;
}

static double tri_area(const vw_mesh *m, int t) {
    const uint32_t *ix = m->indices + 3 * t;
    double n[3];
    tri_cross(n, m->positions + 3 * ix[0], m->positions + 3 * ix[1], m->positions + 3 * ix[2]);
    return 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

double vw_mesh_area(const vw_mesh *m) {
    double a = 0;
    for (int t = 0; t < m->n_triangles; t++)
        a += tri_area(m, t);
    return a;
}

void vw_mesh_mean_color(float rgb[3], const vw_mesh *m) {
    double sum[3] = {0, 0, 0}, total = 0;
    for (int t = 0; t < m->n_triangles; t++) {
        double a = tri_area(m, t);
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 3; k++)
                sum[k] += a * m->colors[3 * m->indices[3 * t + j] + k] / 3.0;
        total += a;
    }
    for (int k = 0; k < 3; k++)
        rgb[k] = total > 0 ? (float)(sum[k] / total / 255.0) : 0.0f;
}

static int cmp_u64(const void *a, const void *b) {
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

static int has_edge(const uint64_t *edges, size_t n, uint64_t e) {
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        if (edges[mid] < e)
            lo = mid + 1;
        else
            hi = mid;
    }
    return lo < n && edges[lo] == e;
}

vw_status vw_mesh_check_closed(const vw_mesh *m, vw_error *err) {
    size_t ne = (size_t)m->n_triangles * 3;
    if (ne == 0) return vw_error_set(err, VW_ERR_VALUE, NULL, "mesh has no triangles");
    uint64_t *edges = malloc(ne * sizeof *edges);
    if (!edges) return vw_error_set(err, VW_ERR_NOMEM, NULL, "edge list of %zu edges", ne);
    vw_status s = VW_OK;
    for (int t = 0; t < m->n_triangles && !s; t++) {
        const uint32_t *ix = m->indices + 3 * t;
        for (int j = 0; j < 3; j++) {
            if (ix[j] >= (uint32_t)m->n_vertices) {
                s = vw_error_set(err, VW_ERR_VALUE, NULL, "triangle %d: index %u out of range", t, ix[j]);
                break;
            }
            if (ix[j] == ix[(j + 1) % 3]) {
                s = vw_error_set(err, VW_ERR_VALUE, NULL, "triangle %d repeats vertex %u", t, ix[j]);
                break;
            }
            edges[3 * (size_t)t + j] = ((uint64_t)ix[j] << 32) | ix[(j + 1) % 3];
        }
    }
    if (!s) qsort(edges, ne, sizeof *edges, cmp_u64);
    for (size_t i = 0; i < ne && !s; i++) {
        uint32_t a = (uint32_t)(edges[i] >> 32), b = (uint32_t)edges[i];
        if (i + 1 < ne && edges[i + 1] == edges[i])
            s = vw_error_set(err, VW_ERR_VALUE, NULL, "edge %u->%u used twice in the same direction", a, b);
        else if (!has_edge(edges, ne, ((uint64_t)b << 32) | a))
            s = vw_error_set(err, VW_ERR_VALUE, NULL, "edge %u->%u has no opposite (a hole or a flipped face)", a, b);
    }
    free(edges);
    return s;
}

typedef struct weld_key {
    int64_t q[3];
    uint32_t index;
} weld_key;

static int cmp_weld(const void *a, const void *b) {
    const weld_key *x = a, *y = b;
    for (int k = 0; k < 3; k++)
        if (x->q[k] != y->q[k]) return x->q[k] < y->q[k] ? -1 : 1;
    return x->index < y->index ? -1 : x->index > y->index;
}

/* weld[i] = the lowest index of the vertices at vertex i's position (quantised to eps). */
static vw_status weld_map(uint32_t *weld, int *n_welded, const vw_mesh *m, vw_error *err) {
    weld_key *keys = malloc((size_t)m->n_vertices * sizeof *keys);
    if (!keys) return vw_error_set(err, VW_ERR_NOMEM, NULL, "weld keys for %d vertices", m->n_vertices);
    float lo[3], hi[3];
    vw_mesh_bounds(lo, hi, m);
    double diag = sqrt((double)(hi[0] - lo[0]) * (hi[0] - lo[0]) + (double)(hi[1] - lo[1]) * (hi[1] - lo[1]) +
                       (double)(hi[2] - lo[2]) * (hi[2] - lo[2]));
    double eps = diag > 0 ? 1e-6 * diag : 1e-12;
    for (int i = 0; i < m->n_vertices; i++) {
        for (int k = 0; k < 3; k++)
            keys[i].q[k] = (int64_t)llround((m->positions[3 * i + k] - lo[k]) / eps);
        keys[i].index = (uint32_t)i;
    }
    qsort(keys, (size_t)m->n_vertices, sizeof *keys, cmp_weld);
    *n_welded = 0;
    for (int i = 0; i < m->n_vertices; i++) {
        int same = i > 0 && memcmp(keys[i].q, keys[i - 1].q, sizeof keys[i].q) == 0;
        weld[keys[i].index] = same ? weld[keys[i - 1].index] : keys[i].index;
        *n_welded += same;
    }
    free(keys);
    return VW_OK;
}

/* Drops the triangles whose welded corners repeat, from m and from the welded copy w. */
static int drop_collapsed(vw_mesh *m, uint32_t *w) {
    int kept = 0;
    for (int t = 0; t < m->n_triangles; t++) {
        const uint32_t *a = w + 3 * t;
        if (a[0] == a[1] || a[1] == a[2] || a[0] == a[2]) continue;
        memmove(w + 3 * kept, a, 3 * sizeof *w);
        memmove(m->indices + 3 * kept, m->indices + 3 * t, 3 * sizeof *m->indices);
        kept++;
    }
    int dropped = m->n_triangles - kept;
    m->n_triangles = kept;
    return dropped;
}

/* Every edge a->b is matched by as many b->a (the triangles' boundary is zero: a closed, consistently
 * oriented surface, where shells may touch along an edge). */
static vw_status check_balanced(const uint32_t *ix, int n_triangles, vw_error *err) {
    size_t ne = (size_t)n_triangles * 3;
    uint64_t *e = malloc(ne * sizeof *e);
    if (!e) return vw_error_set(err, VW_ERR_NOMEM, NULL, "edge list of %zu edges", ne);
    for (size_t t = 0; t < (size_t)n_triangles; t++)
        for (int j = 0; j < 3; j++) {
            uint32_t a = ix[3 * t + j], b = ix[3 * t + (j + 1) % 3], lo = a < b ? a : b, hi = a < b ? b : a;
            e[3 * t + j] = ((uint64_t)lo << 33) | ((uint64_t)hi << 1) | (a > b); /* the undirected edge, then its way */
        }
    qsort(e, ne, sizeof *e, cmp_u64);
    vw_status s = VW_OK;
    for (size_t i = 0; i < ne && !s;) {
        size_t j = i;
        int balance = 0;
        for (; j < ne && e[j] >> 1 == e[i] >> 1; j++)
            balance += (e[j] & 1) ? -1 : 1;
        if (balance)
            s = vw_error_set(err, VW_ERR_VALUE, NULL, "edge %u-%u is open (%d more triangles on one side)",
                             (unsigned)(e[i] >> 33), (unsigned)((e[i] >> 1) & 0xffffffffu),
                             balance < 0 ? -balance : balance);
        i = j;
    }
    free(e);
    return s;
}

vw_status vw_mesh_repair(vw_mesh *m, vw_mesh_repair_report *rep, vw_error *err) {
    memset(rep, 0, sizeof *rep);
    if (m->n_vertices == 0 || m->n_triangles == 0)
        return vw_error_set(err, VW_ERR_VALUE, NULL, "mesh has no triangles");
    uint32_t *weld = malloc((size_t)m->n_vertices * sizeof *weld);
    uint32_t *w = malloc((size_t)m->n_triangles * 3 * sizeof *w);
    vw_status s = weld && w ? VW_OK : vw_error_set(err, VW_ERR_NOMEM, NULL, "repair of %d triangles", m->n_triangles);
    if (!s) s = weld_map(weld, &rep->welded, m, err);
    for (size_t i = 0; i < (size_t)m->n_triangles * 3 && !s; i++) {
        if (m->indices[i] >= (uint32_t)m->n_vertices)
            s = vw_error_set(err, VW_ERR_VALUE, NULL, "triangle %zu: index %u out of range", i / 3, m->indices[i]);
        else
            w[i] = weld[m->indices[i]];
    }
    if (!s) {
        rep->dropped = drop_collapsed(m, w);
        s = m->n_triangles ? check_balanced(w, m->n_triangles, err)
                           : vw_error_set(err, VW_ERR_VALUE, NULL, "every triangle collapsed to a line");
    }
    free(weld);
    free(w);
    if (s) return s;
    if (vw_mesh_signed_volume(m) < 0) {
        vw_mesh_flip(m);
        rep->flipped = 1;
    }
    vw_mesh_compute_normals(m);
    return VW_OK;
}
