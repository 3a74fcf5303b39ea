/* axis_perm.h: the six axis permutations shared by the regularizer (which picks p*) and the world
 * builder (which honours it), so that `veggie_perm` means one thing everywhere (docs/method.md).
 *
 * Permutation p (0..5) is the triple vw_axis_perm[p] = (p0, p1, p2): vegetable axis p_j goes onto
 * the Gaussian's axis j. The regularizer compares R_g = (sx/sy, sx/sz, sy/sz) with the ratios of
 * the permuted extents (S[p0], S[p1], S[p2]); the world builder maps the vegetable's local axis
 * p_j onto column j of the Gaussian's rotation matrix, scaled from S[p_j] to k * s_j.
 * Order: lexicographic. Odd permutations (a single swap) would mirror the vegetable; the world
 * builder flips one axis for them so every instance is a proper rotation (det +1).
 */
#ifndef VW_AXIS_PERM_H
#define VW_AXIS_PERM_H

#define VW_AXIS_PERM_COUNT 6

static const unsigned char vw_axis_perm[VW_AXIS_PERM_COUNT][3] = {
    {0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0},
};

/* 1 for the odd permutations (1, 2 and 5: one swap), 0 for the even ones. */
static inline int vw_axis_perm_is_odd(int p) {
    return p == 1 || p == 2 || p == 5;
}

#endif
