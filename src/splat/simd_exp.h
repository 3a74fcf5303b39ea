/* simd_exp.h: the part of Cephes expf that the rasterizer's two 8-lane vector exps share
 * (vw__vf_exp in raster_simd.h for the compositing, vw__gf_exp in gauss_simd.h for the
 * per-Gaussian passes); each does its own range handling around it.
 *
 * Given x and n = round(x / ln 2), returns 2^n e^r with r = x - n ln 2 (ln 2 split in two, so r is
 * exact) and e^r from the degree-6 polynomial: ~2 ulp. n must keep 2^n a normal float
 * (-126 <= n <= 127). */
#ifndef VW_SIMD_EXP_H
#define VW_SIMD_EXP_H

#include <stdint.h>

/* 32-byte vectors passed between static inline functions: GCC warns that their ABI differs with
 * and without AVX, which cannot matter for functions that are always inlined. */
#pragma GCC diagnostic ignored "-Wpsabi"

typedef float vw__exp_vf __attribute__((vector_size(32)));
typedef int32_t vw__exp_vi __attribute__((vector_size(32)));

static inline vw__exp_vf vw__exp_reduced(vw__exp_vf x, vw__exp_vi n) {
    vw__exp_vf fn = __builtin_convertvector(n, vw__exp_vf);
    vw__exp_vf r = x - fn * 0.693359375f;
    r = r - fn * -2.12194440e-4f;
    vw__exp_vf p = (vw__exp_vf){0} + 1.9875691500e-4f;
    p = p * r + 1.3981999507e-3f;
    p = p * r + 8.3334519073e-3f;
    p = p * r + 4.1665795894e-2f;
    p = p * r + 1.6666665459e-1f;
    p = p * r + 5.0000001201e-1f;
    p = p * r * r + r + 1.0f;
    vw__exp_vf scale = (vw__exp_vf)((n + 127) << 23);
    return p * scale;
}

#endif
