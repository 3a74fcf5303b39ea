/* gaussians.h: the splat's parameters as structure-of-arrays in one block.
 *
 * The same layout holds parameters, their gradients (d_*) and both Adam moments, so that
 * densification (clone, split, prune) is one index remap applied to all of them together.
 *
 * Groups and their per-Gaussian widths (floats):
 *   VW_G_MEANS      [n][3]   world position
 *   VW_G_LOG_SCALES [n][3]   log standard deviations along the Gaussian's own axes
 *   VW_G_QUATS      [n][4]   rotation quaternion w, x, y, z (not necessarily unit: normalise on use)
 *   VW_G_OPACITY    [n][1]   opacity logit (opacity = sigmoid)
 *   VW_G_SH_DC      [n][3]   SH degree-0 coefficient per channel (colour = 0.5 + C0 * dc + ...)
 *   VW_G_SH_REST    [n][15][3] SH coefficients 1..15, coefficient-major, RGB innermost
 *                            (the PLY's f_rest_* are channel-major: convert at I/O)
 * Element i of group k starts at g->group[k] + i * vw_group_width[k].
 */
#ifndef VW_GAUSSIANS_H
#define VW_GAUSSIANS_H

#include <stddef.h>

#include "core/status.h"

typedef enum vw_group {
    VW_G_MEANS,
    VW_G_LOG_SCALES,
    VW_G_QUATS,
    VW_G_OPACITY,
    VW_G_SH_DC,
    VW_G_SH_REST,
    VW_G_COUNT
} vw_group;

#define VW_SH_MAX_DEGREE 3
#define VW_SH_REST_COEFFS 15 /* (3+1)^2 - 1 */
#define VW_SH_C0 0.28209479177387814f

extern const int vw_group_width[VW_G_COUNT];
extern const char *const vw_group_name[VW_G_COUNT];

/* Floats per Gaussian over all groups (59). */
int vw_gaussians_stride(void);

typedef struct vw_gaussians {
    int n;        /* Gaussians in use */
    int capacity; /* Gaussians the block has room for */
    float *block; /* one allocation; groups back to back, each capacity * width floats */
    float *group[VW_G_COUNT];
} vw_gaussians;

/* Allocates room for capacity (>= n) Gaussians, all values zero. */
vw_status vw_gaussians_init(vw_gaussians *g, int n, int capacity, vw_error *err);
void vw_gaussians_free(vw_gaussians *g);
/* Grows the block to at least capacity, keeping the values of the first n. */
vw_status vw_gaussians_reserve(vw_gaussians *g, int capacity, vw_error *err);
/* Zeroes the first n Gaussians of every group. */
void vw_gaussians_zero(vw_gaussians *g);
/* Copies src (n and values) into dst, growing dst as needed. */
vw_status vw_gaussians_copy(vw_gaussians *dst, const vw_gaussians *src, vw_error *err);
/* Rebuilds g as new[i] = old[src_index[i]] for i in [0, n_new); indices may repeat (clones) or be
 * left out (prunes); rows past n_new are zero afterwards. In place when n_new <= capacity: the
 * leading rows whose sources only move down (kept Gaussians in order) are moved where they lie,
 * and only the rest go through a buffer, so a densification that keeps most Gaussians needs no
 * second copy of the block (the old way's peak held both). Grows the block when n_new > capacity. */
vw_status vw_gaussians_remap(vw_gaussians *g, const int *src_index, int n_new, vw_error *err);
/* The same, copying only the first copy_width[k] floats of each row of group k (NULL: all); the
 * other floats of a row keep the destination row's values where it was in use (row < n), and are
 * zero in rows past the old count. */
vw_status vw_gaussians_remap_columns(vw_gaussians *g, const int *src_index, int n_new, const size_t *copy_width,
                                     vw_error *err);

static inline float *vw_means(const vw_gaussians *g) {
    return g->group[VW_G_MEANS];
}
static inline float *vw_log_scales(const vw_gaussians *g) {
    return g->group[VW_G_LOG_SCALES];
}
static inline float *vw_quats(const vw_gaussians *g) {
    return g->group[VW_G_QUATS];
}
static inline float *vw_opacity(const vw_gaussians *g) {
    return g->group[VW_G_OPACITY];
}
static inline float *vw_sh_dc(const vw_gaussians *g) {
    return g->group[VW_G_SH_DC];
}
static inline float *vw_sh_rest(const vw_gaussians *g) {
    return g->group[VW_G_SH_REST];
}

#endif
