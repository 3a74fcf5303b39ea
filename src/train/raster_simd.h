/* raster_simd.h: the compositing kernels' 8-wide arithmetic, in GCC / Clang vector extensions (no
 * intrinsics): on x86-64 the compiler lowers a vector to two SSE registers, or to one AVX2
 * register in the clones that VW__SIMD_CLONES asks for (chosen at run time; no FMA, so both give
 * the same bits). Forward (raster_forward.c) and backward (raster_backward.c) evaluate each splat
 * with these same functions, so they take the same alpha, skip and stop decisions bit for bit.
 * A tile row of 16 pixels is 2 vectors. */
#ifndef VW_RASTER_SIMD_H
#define VW_RASTER_SIMD_H

#include <math.h>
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

/* The first half of vw__veval: dx and power only. */
static inline vw__vsplat vw__vpower(float mx, float dy, float ca, float cb, float cc, vw__vf px) {
    vw__vsplat s;
    s.dx = mx - px;
    s.power = -0.5f * (ca * s.dx * s.dx + cc * dy * dy) - cb * s.dx * dy;
    return s;
}

/* The second half: vis, raw and alpha from the power. */
static inline void vw__valpha(vw__vsplat *s, float opacity) {
    s->vis = vw__vf_exp(s->power);
    s->raw = opacity * s->vis;
    s->alpha = vw__vf_select(s->raw < VW_ALPHA_MAX, s->raw, vw__vf_set1(VW_ALPHA_MAX));
}

static inline vw__vsplat vw__veval(float mx, float dy, float ca, float cb, float cc, float opacity,
                                       vw__vf px) {
    vw__vsplat s = vw__vpower(mx, dy, ca, cb, cc, px);
    vw__valpha(&s, opacity);
    return s;
}

/* Margin of vw__power_cutoff, in units of the power (a factor e^-0.001 on alpha): far above the
 * ~1e-6 relative error of logf, of vw__vf_exp (~2 ulp) and of the product with the opacity. */
#define VW__CUTOFF_MARGIN 1e-3f

/* A power below which a splat of this opacity fails the alpha rule for certain:
 * opacity exp(power) < VW_ALPHA_MIN e^-margin. A vector whose lanes all lie below it takes no
 * part, so the compositing loops skip it before the exp; a skip changes no bit, since such lanes
 * add only zeros (to sums that start at +0 and so are never -0). NaN opacity gives NaN: no skip. */
static inline float vw__power_cutoff(float opacity) { return logf(VW_ALPHA_MIN / opacity) - VW__CUTOFF_MARGIN; }

/* 1 when any lane of m is non-zero (an OR over four 64-bit halves: no intrinsics, so it builds
 * in both clones). */
static inline int vw__vi_any(vw__vi m) {
    typedef int64_t vw__v64 __attribute__((vector_size(4 * VW__LANES)));
    vw__v64 x = (vw__v64)m;
    return ((x[0] | x[1]) | (x[2] | x[3])) != 0;
}

/* 1 when every lane of the power lies below the cutoff (a NaN lane is not below). */
static inline int vw__vall_below(vw__vf power, float cutoff) { return !vw__vi_any(~(power < cutoff)); }

/* Lanes where the splat takes part: power <= 0 and alpha >= 1/255. */
static inline vw__vi vw__vpasses(const vw__vsplat *s) { return (s->power <= 0.0f) & (s->alpha >= VW_ALPHA_MIN); }

static inline float vw__vf_hsum(vw__vf v) { return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7])); }
static inline int32_t vw__vi_hsum(vw__vi v) { return ((v[0] + v[1]) + (v[2] + v[3])) + ((v[4] + v[5]) + (v[6] + v[7])); }

#endif
