/* raster_simd.h: the compositing kernels' 4-wide arithmetic, in GCC / Clang vector extensions (SSE
 * on x86-64, NEON on arm64; no intrinsics). Forward (raster_forward.c) and backward
 * (raster_backward.c) evaluate each splat with these same functions, so they take the same
 * alpha, skip and stop decisions bit for bit. A tile row of 16 pixels is 4 vectors. */
#ifndef VW_RASTER_SIMD_H
#define VW_RASTER_SIMD_H

#include <stdint.h>

#include "train/raster.h"

typedef float vw__v4f __attribute__((vector_size(16)));
typedef int32_t vw__v4i __attribute__((vector_size(16)));

#define VW__V4 4
#define VW__ROW_VECS (VW_TILE_SIZE / VW__V4)

static inline vw__v4f vw__v4f_set1(float x) { return (vw__v4f){x, x, x, x}; }
static inline vw__v4i vw__v4i_set1(int32_t x) { return (vw__v4i){x, x, x, x}; }

/* m ? a : b lane by lane, m all ones or all zeros per lane (what comparisons give). */
static inline vw__v4f vw__v4f_select(vw__v4i m, vw__v4f a, vw__v4f b) {
    return (vw__v4f)((m & (vw__v4i)a) | (~m & (vw__v4i)b));
}
static inline vw__v4i vw__v4i_select(vw__v4i m, vw__v4i a, vw__v4i b) { return (m & a) | (~m & b); }

/* exp(x) for x <= 0 with ~2 ulp error: Cephes expf's range reduction (x = n ln2 + r, ln2 split in
 * two) and degree-6 polynomial; exactly 0 for x <= -87. |x| < ~10^3 here (the power is bounded
 * by the alpha box and the low-pass), so the int conversion cannot overflow. */
static inline vw__v4f vw__v4f_exp(vw__v4f x) {
    vw__v4i n = __builtin_convertvector(x * 1.44269504088896341f - 0.5f, vw__v4i); /* round(x / ln2), x <= 0 */
    n = vw__v4i_select(n > -126, n, vw__v4i_set1(-126));
    vw__v4f fn = __builtin_convertvector(n, vw__v4f);
    vw__v4f r = x - fn * 0.693359375f;
    r = r - fn * -2.12194440e-4f;
    vw__v4f p = vw__v4f_set1(1.9875691500e-4f);
    p = p * r + 1.3981999507e-3f;
    p = p * r + 8.3334519073e-3f;
    p = p * r + 4.1665795894e-2f;
    p = p * r + 1.6666665459e-1f;
    p = p * r + 5.0000001201e-1f;
    p = p * r * r + r + 1.0f;
    vw__v4f scale = (vw__v4f)((n + 127) << 23);
    return (vw__v4f)((vw__v4i)(p * scale) & (x > -87.0f));
}

/* The splat at 4 pixels of one row: power = -0.5 (a dx^2 + c dy^2) - b dx dy with (dx, dy) =
 * mean2d - pixel centre; vis = exp(power); alpha = min(0.99, opacity vis). */
typedef struct vw__v4_splat {
    vw__v4f dx, power, vis, raw, alpha;
} vw__v4_splat;

static inline vw__v4_splat vw__v4_eval(float mx, float dy, float ca, float cb, float cc, float opacity,
                                       vw__v4f px) {
    vw__v4_splat s;
    s.dx = mx - px;
    s.power = -0.5f * (ca * s.dx * s.dx + cc * dy * dy) - cb * s.dx * dy;
    s.vis = vw__v4f_exp(s.power);
    s.raw = opacity * s.vis;
    s.alpha = vw__v4f_select(s.raw < VW_ALPHA_MAX, s.raw, vw__v4f_set1(VW_ALPHA_MAX));
    return s;
}

/* Lanes where the splat takes part: power <= 0 and alpha >= 1/255. */
static inline vw__v4i vw__v4_passes(const vw__v4_splat *s) { return (s->power <= 0.0f) & (s->alpha >= VW_ALPHA_MIN); }

static inline float vw__v4f_hsum(vw__v4f v) { return (v[0] + v[1]) + (v[2] + v[3]); }
static inline int32_t vw__v4i_hsum(vw__v4i v) { return (v[0] + v[1]) + (v[2] + v[3]); }

#endif
