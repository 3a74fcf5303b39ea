/* raster_simd.h: the compositing kernels' 8-wide arithmetic, in GCC / Clang vector extensions (no
 * intrinsics): on x86-64 the compiler lowers a vector to two SSE registers, or to one AVX2
 * register in the clones that VW__SIMD_CLONES asks for (chosen at run time; no FMA, so both give
 * the same bits). Forward (raster_forward.c) and backward (raster_backward.c) evaluate each splat
 * with these same functions, so they take the same alpha, skip and stop decisions bit for bit.
 * A tile row of 16 pixels is 2 vectors. */
#ifndef VW_RASTER_SIMD_H
#define VW_RASTER_SIMD_H

#include <stdint.h>

#include "train/raster.h"

/* 32-byte vectors passed between static inline functions: GCC warns that their ABI differs
 * with and without AVX, which cannot matter for functions that are always inlined. */
#pragma GCC diagnostic ignored "-Wpsabi"

#define VW__LANES 8
#define VW__ROW_VECS (VW_TILE_SIZE / VW__LANES)

typedef float vw__vf __attribute__((vector_size(4 * VW__LANES)));
typedef int32_t vw__vi __attribute__((vector_size(4 * VW__LANES)));

/* The compositing loops get an AVX2 clone on x86-64 (GCC's function multi-versioning). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(__SANITIZE_THREAD__)
#define VW__SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define VW__SIMD_CLONES
#endif

static inline vw__vf vw__vf_set1(float x) { return (vw__vf){0} + x; }
static inline vw__vi vw__vi_set1(int32_t x) { return (vw__vi){0} + x; }

/* m ? a : b lane by lane, m all ones or all zeros per lane (what comparisons give). */
static inline vw__vf vw__vf_select(vw__vi m, vw__vf a, vw__vf b) {
    return (vw__vf)((m & (vw__vi)a) | (~m & (vw__vi)b));
}
static inline vw__vi vw__vi_select(vw__vi m, vw__vi a, vw__vi b) { return (m & a) | (~m & b); }

/* exp(x) for x <= 0 with ~2 ulp error: Cephes expf's range reduction (x = n ln2 + r, ln2 split in
 * two) and degree-6 polynomial; exactly 0 for x <= -87. |x| < ~10^3 here (the power is bounded
 * by the alpha box and the low-pass), so the int conversion cannot overflow. */
static inline vw__vf vw__vf_exp(vw__vf x) {
    vw__vi n = __builtin_convertvector(x * 1.44269504088896341f - 0.5f, vw__vi); /* round(x / ln2), x <= 0 */
    n = vw__vi_select(n > -126, n, vw__vi_set1(-126));
    vw__vf fn = __builtin_convertvector(n, vw__vf);
    vw__vf r = x - fn * 0.693359375f;
    r = r - fn * -2.12194440e-4f;
    vw__vf p = vw__vf_set1(1.9875691500e-4f);
    p = p * r + 1.3981999507e-3f;
    p = p * r + 8.3334519073e-3f;
    p = p * r + 4.1665795894e-2f;
    p = p * r + 1.6666665459e-1f;
    p = p * r + 5.0000001201e-1f;
    p = p * r * r + r + 1.0f;
    vw__vf scale = (vw__vf)((n + 127) << 23);
    return (vw__vf)((vw__vi)(p * scale) & (x > -87.0f));
}

/* The splat at 8 pixels of one row: power = -0.5 (a dx^2 + c dy^2) - b dx dy with (dx, dy) =
 * mean2d - pixel centre; vis = exp(power); alpha = min(0.99, opacity vis). */
typedef struct vw__vsplat {
    vw__vf dx, power, vis, raw, alpha;
} vw__vsplat;

static inline vw__vsplat vw__veval(float mx, float dy, float ca, float cb, float cc, float opacity,
                                       vw__vf px) {
    vw__vsplat s;
    s.dx = mx - px;
    s.power = -0.5f * (ca * s.dx * s.dx + cc * dy * dy) - cb * s.dx * dy;
    s.vis = vw__vf_exp(s.power);
    s.raw = opacity * s.vis;
    s.alpha = vw__vf_select(s.raw < VW_ALPHA_MAX, s.raw, vw__vf_set1(VW_ALPHA_MAX));
    return s;
}

/* Lanes where the splat takes part: power <= 0 and alpha >= 1/255. */
static inline vw__vi vw__vpasses(const vw__vsplat *s) { return (s->power <= 0.0f) & (s->alpha >= VW_ALPHA_MIN); }

static inline float vw__vf_hsum(vw__vf v) { return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7])); }
static inline int32_t vw__vi_hsum(vw__vi v) { return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7])); }

#endif
