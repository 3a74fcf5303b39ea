/* components.c: connected components of points on a voxel grid (components.h): two
 * points are connected when their cells touch (26-neighbourhood). Cells are sorted by key and
 * joined by union-find; a neighbour is found by binary search among the sorted keys. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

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

int vw_components(int *label, int *n_labels, int *sizes, const float *pts, int m, float cell) {
    *n_labels = 0;
    if (m == 0) return 0;
    cc_key *kv = malloc((size_t)m * sizeof *kv);
    int64_t *keys = malloc((size_t)m * sizeof *keys);
    int *parent = malloc((size_t)m * sizeof *parent), *cell_of = malloc((size_t)m * sizeof *cell_of);
    int *cxyz = malloc((size_t)m * 3 * sizeof *cxyz);
    if (!kv || !keys || !parent || !cell_of || !cxyz) {
        free(kv), free(keys), free(parent), free(cell_of), free(cxyz);
        return -1;
    }
    for (int i = 0; i < m; i++) {
        int c[3];
        for (int a = 0; a < 3; a++)
            c[a] = (int)floorf((pts[3 * i + a] - pts[a]) / cell);
        kv[i].key = pack(c[0], c[1], c[2]);
        kv[i].idx = i;
    }
    qsort(kv, (size_t)m, sizeof *kv, cmp_key);
    int n_cells = 0;
    for (int t = 0; t < m; t++) {
        if (t == 0 || kv[t].key != kv[t - 1].key) {
            keys[n_cells] = kv[t].key;
            int i = kv[t].idx;
            for (int a = 0; a < 3; a++)
                cxyz[3 * n_cells + a] = (int)floorf((pts[3 * i + a] - pts[a]) / cell);
            n_cells++;
        }
        cell_of[kv[t].idx] = n_cells - 1;
    }
    for (int c = 0; c < n_cells; c++)
        parent[c] = c;
    for (int c = 0; c < n_cells; c++)
        for (int dz = -1; dz <= 1; dz++)
            for (int dy = -1; dy <= 1; dy++)
                for (int dx = -1; dx <= 1; dx++) {
                    if (!dx && !dy && !dz) continue;
                    int o =
                        cell_index(keys, n_cells, pack(cxyz[3 * c] + dx, cxyz[3 * c + 1] + dy, cxyz[3 * c + 2] + dz));
                    if (o < 0) continue;
                    int a = find_root(parent, c), b = find_root(parent, o);
                    if (a != b) parent[a > b ? a : b] = a < b ? a : b;
                }
    /* Labels 0.. in order of each component's lowest cell. */
    int *lab = malloc((size_t)n_cells * sizeof *lab);
    if (!lab) {
        free(kv), free(keys), free(parent), free(cell_of), free(cxyz);
        return -1;
    }
    for (int c = 0; c < n_cells; c++)
        lab[c] = -1;
    for (int c = 0; c < n_cells; c++) {
        int r = find_root(parent, c);
        if (lab[r] < 0) lab[r] = (*n_labels)++;
        lab[c] = lab[r];
    }
    if (sizes) memset(sizes, 0, (size_t)*n_labels * sizeof *sizes);
    for (int i = 0; i < m; i++) {
        label[i] = lab[cell_of[i]];
        if (sizes) sizes[label[i]]++;
    }
    free(lab), free(kv), free(keys), free(parent), free(cell_of), free(cxyz);
    return 0;
}
