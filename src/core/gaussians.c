#include "core/gaussians.h"

#include <stdlib.h>
#include <string.h>

const int vw_group_width[VW_G_COUNT] = {3, 3, 4, 1, 3, 3 * VW_SH_REST_COEFFS};
const char *const vw_group_name[VW_G_COUNT] = {"means", "log_scales", "quats", "opacity", "sh_dc", "sh_rest"};

int vw_gaussians_stride(void) {
    int s = 0;
    for (int k = 0; k < VW_G_COUNT; k++)
        s += vw_group_width[k];
    return s;
}

static void point_groups(vw_gaussians *g) {
    float *p = g->block;
    for (int k = 0; k < VW_G_COUNT; k++) {
        g->group[k] = p;
        p += (size_t)g->capacity * (size_t)vw_group_width[k];
    }
}

vw_status vw_gaussians_init(vw_gaussians *g, int n, int capacity, vw_error *err) {
    memset(g, 0, sizeof *g);
    if (n < 0) return vw_error_set(err, VW_ERR_ARG, NULL, "negative Gaussian count %d", n);
    if (capacity < n) capacity = n;
    if (capacity < 1) capacity = 1;
    g->block = calloc((size_t)capacity * (size_t)vw_gaussians_stride(), sizeof(float));
    if (!g->block) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate %d Gaussians", capacity);
    g->n = n;
    g->capacity = capacity;
    point_groups(g);
    return VW_OK;
}

void vw_gaussians_free(vw_gaussians *g) {
    free(g->block);
    memset(g, 0, sizeof *g);
}

vw_status vw_gaussians_reserve(vw_gaussians *g, int capacity, vw_error *err) {
    if (capacity <= g->capacity) return VW_OK;
    vw_gaussians bigger;
    vw_status s = vw_gaussians_init(&bigger, g->n, capacity, err);
    if (s != VW_OK) return s;
    for (int k = 0; k < VW_G_COUNT; k++)
        memcpy(bigger.group[k], g->group[k], (size_t)g->n * (size_t)vw_group_width[k] * sizeof(float));
    vw_gaussians_free(g);
    *g = bigger;
    return VW_OK;
}

void vw_gaussians_zero(vw_gaussians *g) {
    for (int k = 0; k < VW_G_COUNT; k++)
        memset(g->group[k], 0, (size_t)g->n * (size_t)vw_group_width[k] * sizeof(float));
}

vw_status vw_gaussians_copy(vw_gaussians *dst, const vw_gaussians *src, vw_error *err) {
    /* an empty (zeroed) dst gets a block first: memcpy to or from NULL is undefined even for 0 bytes */
    vw_status s = dst->block ? vw_gaussians_reserve(dst, src->n, err) : vw_gaussians_init(dst, 0, src->n, err);
    if (s != VW_OK) return s;
    dst->n = src->n;
    for (int k = 0; src->n > 0 && k < VW_G_COUNT; k++)
        memcpy(dst->group[k], src->group[k], (size_t)src->n * (size_t)vw_group_width[k] * sizeof(float));
    return VW_OK;
}

/* Floats of group k that a remap copies per row: copy_width[k], or all of them. */
static size_t remap_width(const size_t *copy_width, int k) {
    return copy_width ? copy_width[k] : (size_t)vw_group_width[k];
}

/* The remap into a new block (n_new > capacity): every row straight from the old block. */
static vw_status remap_grow(vw_gaussians *g, const int *src_index, int n_new, const size_t *copy_width, vw_error *err) {
    vw_gaussians out;
    vw_status s = vw_gaussians_init(&out, n_new, n_new + n_new / 4, err);
    if (s != VW_OK) return s;
    for (int k = 0; k < VW_G_COUNT; k++) {
        size_t w = (size_t)vw_group_width[k], cw = remap_width(copy_width, k);
        for (int i = 0; cw > 0 && i < n_new; i++)
            memcpy(out.group[k] + (size_t)i * w, g->group[k] + (size_t)src_index[i] * w, cw * sizeof(float));
    }
    vw_gaussians_free(g);
    *g = out;
    return VW_OK;
}

/* Rows [p, n_new) of the remap, read into one buffer (group by group) before anything moves. */
static float *gather_tail(const vw_gaussians *g, const int *src_index, int p, int n_new, const size_t *copy_width) {
    size_t floats = 0;
    for (int k = 0; k < VW_G_COUNT; k++)
        floats += (size_t)(n_new - p) * remap_width(copy_width, k);
    float *tail = malloc((floats > 0 ? floats : 1) * sizeof *tail), *t = tail;
    for (int k = 0; tail && k < VW_G_COUNT; k++) {
        size_t w = (size_t)vw_group_width[k], cw = remap_width(copy_width, k);
        for (int i = p; cw > 0 && i < n_new; i++, t += cw)
            memcpy(t, g->group[k] + (size_t)src_index[i] * w, cw * sizeof(float));
    }
    return tail;
}

/* Row i of group k gets cw floats from src; a row past the old count gets zeros in the rest
 * (rows in use keep theirs: an Adam moment row holds +0 past its live coefficients). */
static void put_row(vw_gaussians *g, int k, int i, const float *src, size_t cw) {
    size_t w = (size_t)vw_group_width[k];
    float *row = g->group[k] + (size_t)i * w;
    if (row != src) memcpy(row, src, cw * sizeof(float));
    if (i >= g->n && cw < w) memset(row + cw, 0, (w - cw) * sizeof(float));
}

vw_status vw_gaussians_remap_columns(vw_gaussians *g, const int *src_index, int n_new, const size_t *copy_width,
                                     vw_error *err) {
    if (n_new > g->capacity) return remap_grow(g, src_index, n_new, copy_width, err);
    /* rows [0, p) read from at or after themselves: moved front to back, each source is still
     * unwritten when read; rows [p, n_new) go through a buffer read before anything moves */
    int p = 0;
    while (p < n_new && src_index[p] >= p)
        p++;
    float *tail = gather_tail(g, src_index, p, n_new, copy_width), *t = tail;
    if (!tail) return vw_error_set(err, VW_ERR_NOMEM, NULL, "cannot allocate %d Gaussians to remap", n_new - p);
    for (int k = 0; k < VW_G_COUNT; k++) {
        size_t w = (size_t)vw_group_width[k], cw = remap_width(copy_width, k);
        for (int i = 0; i < p; i++)
            put_row(g, k, i, g->group[k] + (size_t)src_index[i] * w, cw);
        for (int i = p; i < n_new; i++, t += cw)
            put_row(g, k, i, t, cw);
        if (n_new < g->n) memset(g->group[k] + (size_t)n_new * w, 0, (size_t)(g->n - n_new) * w * sizeof(float));
    }
    free(tail);
    g->n = n_new;
    return VW_OK;
}

vw_status vw_gaussians_remap(vw_gaussians *g, const int *src_index, int n_new, vw_error *err) {
    return vw_gaussians_remap_columns(g, src_index, n_new, NULL, err);
}
