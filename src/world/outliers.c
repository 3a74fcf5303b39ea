/* outliers.c: statistical outlier removal (PCL's SOR filter, world.h vw_outliers) over a hash
 * grid: a point is a floater when its mean distance to its VW_OUTLIER_NEIGHBOURS nearest neighbours
 * exceeds the mean of that over all points by more than n_std standard deviations. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "core/sort.h"
#include "world/outliers.h"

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

static size_t key_hash(int64_t k) {
    return (size_t)(((uint64_t)k * 0x9E3779B97F4A7C15ull) >> 17);
}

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
    for (int a = 0; a < 3; a++)
        c[a] = (int)floorf((p[a] - gr->origin[a]) / gr->h);
}

static void grid_free(grid *gr, const vw_allocator *alloc) {
    vw_dealloc(alloc, gr->order);
    vw_dealloc(alloc, gr->slots);
    memset(gr, 0, sizeof *gr);
}

/* Returns 0, or -1 without memory (gr then holds nothing). */
static int grid_build(grid *gr, const float *pts, int m, float h, const vw_allocator *alloc) {
    memset(gr, 0, sizeof *gr);
    gr->h = h;
    memcpy(gr->origin, pts, 3 * sizeof(float));
    keyed *kv = vw_alloc(alloc, (size_t)m * sizeof *kv);
    size_t cap = 16;
    while (cap < (size_t)m * 2)
        cap <<= 1;
    gr->slots = vw_alloc(alloc, cap * sizeof *gr->slots);
    gr->order = vw_alloc(alloc, (size_t)m * sizeof *gr->order);
    if (!kv || !gr->slots || !gr->order) {
        vw_dealloc(alloc, kv);
        grid_free(gr, alloc);
        return -1;
    }
    gr->mask = cap - 1;
    for (size_t s = 0; s < cap; s++)
        gr->slots[s].key = INT64_MIN;
    for (int i = 0; i < m; i++) {
        int c[3];
        cell_of(c, gr, pts + 3 * i);
        kv[i].key = cell_key(c[0], c[1], c[2]);
        kv[i].idx = i;
    }
    qsort(kv, (size_t)m, sizeof *kv, cmp_keyed);
    for (int i = 0; i < m;) {
        int j = i;
        while (j < m && kv[j].key == kv[i].key)
            j++;
        size_t s = key_hash(kv[i].key) & gr->mask;
        while (gr->slots[s].key != INT64_MIN)
            s = (s + 1) & gr->mask;
        gr->slots[s] = (grid_cell){kv[i].key, i, j - i};
        i = j;
    }
    for (int i = 0; i < m; i++)
        gr->order[i] = kv[i].idx;
    vw_dealloc(alloc, kv);
    return 0;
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
                            while (s > 0 && best[s - 1] > d2)
                                best[s] = best[s - 1], s--;
                            best[s] = d2;
                        } else if (d2 < best[K - 1]) {
                            int s = K - 1;
                            while (s > 0 && best[s - 1] > d2)
                                best[s] = best[s - 1], s--;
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
    for (int s = 0; s < K; s++)
        sum += s < nb ? sqrtf(best[s]) : far;
    return (float)(sum / K);
}

/* The grid's cell side from the robust (10th-90th percentile) extent of pts [m][3], ~4 points a
 * cell; tmp [m] is work. */
static float cell_side(float *tmp, const float *pts, int m) {
    double vol = 1;
    for (int a = 0; a < 3; a++) {
        for (int i = 0; i < m; i++)
            tmp[i] = pts[3 * i + a];
        qsort(tmp, (size_t)m, sizeof *tmp, vw_cmp_float);
        float ext = tmp[(int)(0.9 * (m - 1))] - tmp[(int)(0.1 * (m - 1))];
        vol *= ext > 1e-9f ? ext / 0.8 : 1e-9;
    }
    return (float)cbrt(vol * 4.0 / m);
}

vw_status vw_outliers(uint8_t *out, float *median_knn, const float *pts, int m, float n_std, const vw_allocator *alloc,
                      vw_error *err) {
    memset(out, 0, (size_t)m);
    if (median_knn) *median_knn = 0;
    if (m <= VW_OUTLIER_NEIGHBOURS) return VW_OK;
    float *tmp = vw_alloc(alloc, (size_t)m * sizeof *tmp), *mk = vw_alloc(alloc, (size_t)m * sizeof *mk);
    grid gr;
    if (!tmp || !mk || grid_build(&gr, pts, m, cell_side(tmp, pts, m), alloc) != 0) {
        vw_dealloc(alloc, tmp);
        vw_dealloc(alloc, mk);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for the outlier filter over %d points", m);
    }
    double s = 0, s2 = 0;
    for (int i = 0; i < m; i++) {
        mk[i] = mean_knn(&gr, pts, i);
        s += mk[i];
        s2 += (double)mk[i] * mk[i];
    }
    double mean = s / m, sd = sqrt(fmax(0.0, s2 / m - mean * mean));
    for (int i = 0; i < m; i++)
        out[i] = mk[i] > mean + n_std * sd;
    if (median_knn) {
        qsort(mk, (size_t)m, sizeof *mk, vw_cmp_float);
        *median_knn = mk[m / 2];
    }
    grid_free(&gr, alloc);
    vw_dealloc(alloc, tmp);
    vw_dealloc(alloc, mk);
    return VW_OK;
}
