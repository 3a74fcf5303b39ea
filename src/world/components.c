/* components.c: connected components of points on a voxel grid (components.h): two
 * points are connected when their cells touch (26-neighbourhood). Cells are sorted by key and
 * joined by union-find; a neighbour is found by binary search among the sorted keys. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/alloc.h"
#include "world/components.h"

#define CC_BITS 21 /* cell coordinates packed into 3 x 21 bits */

typedef struct cc_key {
    int64_t key;
    int idx;
} cc_key;

static int64_t pack(int64_t x, int64_t y, int64_t z) {
    const int64_t m = (1 << CC_BITS) - 1, o = 1 << (CC_BITS - 1);
    return ((x + o) & m) | (((y + o) & m) << CC_BITS) | (((z + o) & m) << (2 * CC_BITS));
}

static int cmp_key(const void *a, const void *b) {
    const cc_key *x = a, *y = b;
    if (x->key != y->key) return (x->key > y->key) - (x->key < y->key);
    return (x->idx > y->idx) - (x->idx < y->idx);
}

static int find_root(int *parent, int a) {
    while (parent[a] != a)
        a = parent[a] = parent[parent[a]];
    return a;
}

/* Index of key among the n_cells sorted unique keys, or -1. */
static int cell_index(const int64_t *keys, int n_cells, int64_t key) {
    int lo = 0, hi = n_cells - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        if (keys[mid] == key) return mid;
        if (keys[mid] < key)
            lo = mid + 1;
        else
            hi = mid - 1;
    }
    return -1;
}

/* The work buffers of one call, each [m] (cxyz [m][3]). */
typedef struct cc_work {
    cc_key *kv;
    int64_t *keys;
    int *parent, *cell_of, *cxyz, *lab;
} cc_work;

static void work_free(cc_work *w, const vw_allocator *alloc) {
    vw_dealloc(alloc, w->kv), vw_dealloc(alloc, w->keys), vw_dealloc(alloc, w->parent);
    vw_dealloc(alloc, w->cell_of), vw_dealloc(alloc, w->cxyz), vw_dealloc(alloc, w->lab);
    memset(w, 0, sizeof *w);
}

/* Sorts the points' cells into w; returns the number of distinct cells. */
static int sort_cells(cc_work *w, const float *pts, int m, float cell) {
    for (int i = 0; i < m; i++) {
        int c[3];
        for (int a = 0; a < 3; a++)
            c[a] = (int)floorf((pts[3 * i + a] - pts[a]) / cell);
        w->kv[i].key = pack(c[0], c[1], c[2]);
        w->kv[i].idx = i;
    }
    qsort(w->kv, (size_t)m, sizeof *w->kv, cmp_key);
    int n_cells = 0;
    for (int t = 0; t < m; t++) {
        if (t == 0 || w->kv[t].key != w->kv[t - 1].key) {
            w->keys[n_cells] = w->kv[t].key;
            int i = w->kv[t].idx;
            for (int a = 0; a < 3; a++)
                w->cxyz[3 * n_cells + a] = (int)floorf((pts[3 * i + a] - pts[a]) / cell);
            n_cells++;
        }
        w->cell_of[w->kv[t].idx] = n_cells - 1;
    }
    return n_cells;
}

/* Joins touching cells: parent [n_cells] gets each cell's link toward its component's lowest. */
static void join_cells(cc_work *w, int n_cells) {
    int *parent = w->parent;
    const int *cxyz = w->cxyz;
    for (int c = 0; c < n_cells; c++)
        parent[c] = c;
    for (int c = 0; c < n_cells; c++)
        for (int dz = -1; dz <= 1; dz++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    if (!dx && !dy && !dz) continue;
                    int o = cell_index(w->keys, n_cells,
                                       pack(cxyz[3 * c] + dx, cxyz[3 * c + 1] + dy, cxyz[3 * c + 2] + dz));
                    if (o < 0) continue;
                    int a = find_root(parent, c), b = find_root(parent, o);
                    if (a != b) parent[a > b ? a : b] = a < b ? a : b;
                }
}

vw_status vw_components(int *label, int *n_labels, int *sizes, const float *pts, int m, float cell,
                        const vw_allocator *alloc, vw_error *err) {
    *n_labels = 0;
    if (m == 0) return VW_OK;
    cc_work w = {vw_alloc(alloc, (size_t)m * sizeof *w.kv),       vw_alloc(alloc, (size_t)m * sizeof *w.keys),
                 vw_alloc(alloc, (size_t)m * sizeof *w.parent),   vw_alloc(alloc, (size_t)m * sizeof *w.cell_of),
                 vw_alloc(alloc, (size_t)m * 3 * sizeof *w.cxyz), NULL};
    int n_cells = 0;
    if (w.kv && w.keys && w.parent && w.cell_of && w.cxyz) {
        n_cells = sort_cells(&w, pts, m, cell);
        join_cells(&w, n_cells);
        w.lab = vw_alloc(alloc, (size_t)n_cells * sizeof *w.lab);
    }
    if (!w.lab) {
        work_free(&w, alloc);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory to find the connected pieces of %d points", m);
    }
    /* Labels 0.. in order of each component's lowest cell. */
    for (int c = 0; c < n_cells; c++)
        w.lab[c] = -1;
    for (int c = 0; c < n_cells; c++) {
        int r = find_root(w.parent, c);
        if (w.lab[r] < 0) w.lab[r] = (*n_labels)++;
        w.lab[c] = w.lab[r];
    }
    if (sizes) memset(sizes, 0, (size_t)*n_labels * sizeof *sizes);
    for (int i = 0; i < m; i++) {
        label[i] = w.lab[w.cell_of[i]];
        if (sizes) sizes[label[i]]++;
    }
    work_free(&w, alloc);
    return VW_OK;
}
