/* gauss_simd.h: 8-lane arithmetic for the rasterizer's per-Gaussian kernels (projection, SH
 * colour and their backwards), which run on batches of VW__GB Gaussians, one per lane, in
 * structure-of-arrays registers.
 *
 * GCC / Clang vector extensions, no intrinsics. The kernels get an AVX-512 and an AVX2 clone
 * (chosen at run time) beside the baseline; the build's -std=c11 means -ffp-contract=off, so no
 * clone fuses a multiply-add and all of them give the same bits, as do lanes and batch sizes:
 * every lane runs the same operations, and a Gaussian's result never depends on its neighbours
 * in the batch. Lanes past the batch's count repeat lane 0's inputs and are never written back.
 * The files that include this are built with -fno-math-errno so that the per-lane square roots
 * below become vector instructions (sqrt is correctly rounded either way). */
#ifndef VW_GAUSS_SIMD_H
#define VW_GAUSS_SIMD_H

#include <stdint.h>
#include <string.h>

#include "splat/raster_internal.h"
#include "splat/simd_exp.h"

/* 32- and 64-byte vectors passed between static inline functions: GCC warns that their ABI
 * differs with and without AVX, which cannot matter for functions that are always inlined. */
#pragma GCC diagnostic ignored "-Wpsabi"

typedef float vw__gf __attribute__((vector_size(4 * VW__GB)));
typedef int32_t vw__gi __attribute__((vector_size(4 * VW__GB)));
typedef double vw__gd __attribute__((vector_size(8 * VW__GB)));
typedef int64_t vw__gl __attribute__((vector_size(8 * VW__GB)));

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) &&               \
    !defined(__SANITIZE_THREAD__)
#define VW__GAUSS_CLONES __attribute__((target_clones("arch=x86-64-v4", "avx2", "default")))
#else
#define VW__GAUSS_CLONES
#endif

static inline vw__gf vw__gf_set1(float x) {
    return (vw__gf){0} + x;
}
static inline vw__gd vw__gd_set1(double x) {
    return (vw__gd){0} + x;
}

/* m ? a : b lane by lane, m all ones or all zeros per lane (what comparisons give). */
static inline vw__gf vw__gf_sel(vw__gi m, vw__gf a, vw__gf b) {
    return (vw__gf)((m & (vw__gi)a) | (~m & (vw__gi)b));
}
static inline vw__gd vw__gd_sel(vw__gl m, vw__gd a, vw__gd b) {
    return (vw__gd)((m & (vw__gl)a) | (~m & (vw__gl)b));
}

static inline vw__gd vw__gd_from_f(vw__gf x) {
    return __builtin_convertvector(x, vw__gd);
}
static inline vw__gf vw__gf_from_d(vw__gd x) {
    return __builtin_convertvector(x, vw__gf);
}

static inline vw__gf vw__gf_sqrt(vw__gf x) {
    vw__gf r;
    for (int l = 0; l < VW__GB; l++)
        r[l] = __builtin_sqrtf(x[l]);
    return r;
}
static inline vw__gd vw__gd_sqrt(vw__gd x) {
    vw__gd r;
    for (int l = 0; l < VW__GB; l++)
        r[l] = __builtin_sqrt(x[l]);
    return r;
}

static inline vw__gf vw__gf_load(const float *p) {
    vw__gf v;
    memcpy(&v, p, sizeof v);
    return v;
}
static inline void vw__gf_store(float *p, vw__gf v) {
    memcpy(p, &v, sizeof v);
}

/* exp(x) in float for any x, ~2 ulp (simd_exp.h). x is clamped to [-87, 88] first (so 2^n is a
 * normal float and the product cannot overflow); NaN stays NaN. */
static inline vw__gf vw__gf_exp(vw__gf x) {
    vw__gi nan = x != x;
    vw__gf xc = vw__gf_sel(nan, vw__gf_set1(0.0f), x);
    xc = vw__gf_sel(xc > 88.0f, vw__gf_set1(88.0f), xc);
    xc = vw__gf_sel(xc < -87.0f, vw__gf_set1(-87.0f), xc);
    vw__gf tt = xc * 1.44269504088896341f + 0.5f;
    vw__gi n = __builtin_convertvector(tt, vw__gi); /* truncation: floor below, after the fix */
    n += (vw__gi)(__builtin_convertvector(n, vw__gf) > tt);
    return vw__gf_sel(nan, x, vw__exp_reduced(xc, n));
}

/* In-place 8x8 transpose: r[i][j] becomes r[j][i] (the unpack / shuffle / lane-swap sequence of
 * AVX, written as generic shuffles). */
static inline void vw__gf_transpose(vw__gf r[8]) {
    const vw__gi lo = {0, 8, 1, 9, 4, 12, 5, 13}, hi = {2, 10, 3, 11, 6, 14, 7, 15};
    const vw__gi lo2 = {0, 1, 8, 9, 4, 5, 12, 13}, hi2 = {2, 3, 10, 11, 6, 7, 14, 15};
    const vw__gi lo4 = {0, 1, 2, 3, 8, 9, 10, 11}, hi4 = {4, 5, 6, 7, 12, 13, 14, 15};
    vw__gf t[8], u[8];
    for (int k = 0; k < 4; k++) {
        t[2 * k] = __builtin_shuffle(r[2 * k], r[2 * k + 1], lo);
        t[2 * k + 1] = __builtin_shuffle(r[2 * k], r[2 * k + 1], hi);
    }
    for (int k = 0; k < 2; k++) {
        u[4 * k] = __builtin_shuffle(t[4 * k], t[4 * k + 2], lo2);
        u[4 * k + 1] = __builtin_shuffle(t[4 * k], t[4 * k + 2], hi2);
        u[4 * k + 2] = __builtin_shuffle(t[4 * k + 1], t[4 * k + 3], lo2);
        u[4 * k + 3] = __builtin_shuffle(t[4 * k + 1], t[4 * k + 3], hi2);
    }
    for (int k = 0; k < 4; k++) {
        r[k] = __builtin_shuffle(u[k], u[k + 4], lo4);
        r[k + 4] = __builtin_shuffle(u[k], u[k + 4], hi4);
    }
}

/* v[e][l] = rows[l][e] for e < len (len >= 8): rows of len floats, one per lane, read in 8-float
 * blocks; the last block ends at len (it may overlap the one before). */
static inline void vw__gf_gather_rows(vw__gf *v, const float *const rows[VW__GB], int len) {
    for (int off = 0; off < len; off += 8) {
        int o = off + 8 <= len ? off : len - 8;
        vw__gf r[8];
        for (int l = 0; l < VW__GB; l++)
            r[l] = vw__gf_load(rows[l] + o);
        vw__gf_transpose(r);
        /* all 8, also those an overlapping last block shares with the one before (the same
         * values): a fixed count keeps GCC from turning the copy into a memcpy call */
#pragma GCC unroll 8
        for (int j = 0; j < 8; j++)
            v[o + j] = r[j];
    }
}

/* rows[l][e] += v[e][l] for e < len (len >= 8) and lanes l < n: the transpose of the gather. */
static inline void vw__gf_scatter_add_rows(float *const rows[VW__GB], int n, const vw__gf *v, int len) {
    for (int off = 0; off < len; off += 8) {
        int o = off + 8 <= len ? off : len - 8;
        vw__gf r[8];
        for (int j = 0; j < 8; j++)
            r[j] = j < off - o ? vw__gf_set1(0.0f) : v[o + j];
        vw__gf_transpose(r);
        for (int l = 0; l < n; l++)
            vw__gf_store(rows[l] + o, vw__gf_load(rows[l] + o) + r[l]);
    }
}

/* v[k][l] = base[stride * ids[l] + k] for k < width: a small strided gather, lane by lane. */
static inline void vw__gf_gather(vw__gf *v, const float *base, int stride, int width, const int ids[VW__GB]) {
    const float *p[VW__GB];
    for (int l = 0; l < VW__GB; l++)
        p[l] = base + (size_t)stride * ids[l];
    for (int k = 0; k < width; k++)
        v[k] = (vw__gf){p[0][k], p[1][k], p[2][k], p[3][k], p[4][k], p[5][k], p[6][k], p[7][k]};
}

/* base[stride * ids[l] + k] += v[k][l] for lanes l < n. */
static inline void vw__gf_scatter_add(float *base, int stride, int width, const vw__gf *v, const int ids[VW__GB],
                                      int n) {
    for (int l = 0; l < n; l++) {
        float *p = base + (size_t)stride * ids[l];
        for (int k = 0; k < width; k++)
            p[k] += v[k][l];
    }
}

#endif
