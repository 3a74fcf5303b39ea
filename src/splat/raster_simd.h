/* raster_simd.h: the compositing kernels' 8-wide arithmetic (half a tile row) on core/simd.h's
 * lane types and helpers: a vector is one AVX2 register in the x86-64-v3 builds of raster_composite_*.c, two
 * SSE registers in the baseline ones (raster_composite.h chooses at run time). Those files are
 * built with -ffp-contract=fast (CMakeLists.txt), so their x86-64-v3 builds fuse a * b + c into FMA
 * and differ from the baseline in the last bits; on one machine the same build always runs. The
 * two mask tests (vw__vi_any in core/simd.h, vw__vall_below here) use AVX's vptest and vmovmskps
 * where the build has AVX (GCC's generic vectors fold lanes with shuffles instead). Forward and backward evaluate each
 * splat with these same inline functions, so they take the same alpha, skip and stop decisions bit for bit. */
#ifndef VW_RASTER_SIMD_H
#define VW_RASTER_SIMD_H

#include <math.h>
#include <stdint.h>

#include "core/simd.h"
#include "splat/raster.h"
#include "splat/simd_exp.h"

#define VW__ROW_VECS (VW_TILE_SIZE / VW__LANES) /* a tile row is two vectors */

/* exp(x) for x <= 0 with ~2 ulp error (simd_exp.h); exactly 0 for x <= -87. |x| < ~10^3 here
 * (the power is bounded by the alpha box and the low-pass), so the int conversion cannot
 * overflow. */
static inline vw__vf vw__vf_exp(vw__vf x) {
    vw__vi n = __builtin_convertvector(x * 1.44269504088896341f - 0.5f, vw__vi); /* round(x / ln2), x <= 0 */
    n = vw__vi_select(n > -126, n, vw__vi_set1(-126));
    return (vw__vf)((vw__vi)vw__exp_reduced(x, n) & (x > -87.0f));
}

/* A splat's terms along a tile row that do not depend on the row: dx = mean_x - pixel centre,
 * a_dx2 = -0.5 a dx^2 and b_dx = -b dx, so that on the row at dy = mean_y - row centre
 * power = -0.5 (a dx^2 + c dy^2) - b dx dy = a_dx2 + dy b_dx - 0.5 c dy^2. */
typedef struct vw__vrow {
    vw__vf dx, a_dx2, b_dx;
} vw__vrow;

static inline vw__vrow vw__vrow_make(float mx, float ca, float cb, vw__vf px) {
    vw__vrow e;
    e.dx = mx - px;
    e.a_dx2 = (-0.5f * ca) * e.dx * e.dx;
    e.b_dx = -cb * e.dx;
    return e;
}

/* The splat on one row: power; vis = exp(power); raw = opacity vis; alpha = min(0.99, raw). */
typedef struct vw__vsplat {
    vw__vf power, vis, raw, alpha;
} vw__vsplat;

/* The row's power; c_dy2 = -0.5 c dy^2 (vw__row_c_dy2), the same scalar in forward and backward. */
static inline vw__vsplat vw__vpower(const vw__vrow *e, float dy, float c_dy2) {
    vw__vsplat s;
    s.power = (e->a_dx2 + dy * e->b_dx) + c_dy2;
    return s;
}

static inline float vw__row_c_dy2(float cc, float dy) {
    return (-0.5f * cc) * dy * dy;
}

/* The second half: vis, raw and alpha from the power. */
static inline void vw__valpha(vw__vsplat *s, float opacity) {
    s->vis = vw__vf_exp(s->power);
    s->raw = opacity * s->vis;
    s->alpha = vw__vf_select(s->raw < VW_ALPHA_MAX, s->raw, vw__vf_set1(VW_ALPHA_MAX));
}

/* Margin of vw__power_cutoff, in units of the power (a factor e^-0.001 on alpha): far above the
 * ~1e-6 relative error of logf, of vw__vf_exp (~2 ulp) and of the product with the opacity. */
#define VW__CUTOFF_MARGIN 1e-3f

/* A power below which a splat of this opacity fails the alpha rule for certain:
 * opacity exp(power) < VW_ALPHA_MIN e^-margin. A vector whose lanes all lie below it takes no
 * part, so the compositing loops skip it before the exp; a skip changes no bit, since such lanes
 * add only zeros (to sums that start at +0 and so are never -0). NaN opacity gives NaN: no skip. */
static inline float vw__power_cutoff(float opacity) {
    return logf(VW_ALPHA_MIN / opacity) - VW__CUTOFF_MARGIN;
}

#if defined(__AVX__)
/* 1 when every lane of the power lies below the cutoff (a NaN lane is not below): vmovmskps. */
static inline int vw__vall_below(vw__vf power, float cutoff) {
    return __builtin_ia32_movmskps256((vw__vf)(power < cutoff)) == 0xff;
}
#else
/* 1 when every lane of the power lies below the cutoff (a NaN lane is not below). */
static inline int vw__vall_below(vw__vf power, float cutoff) {
    return !vw__vi_any(~(power < cutoff));
}
#endif

/* Lanes where the splat takes part: power <= 0 and alpha >= 1/255. */
static inline vw__vi vw__vpasses(const vw__vsplat *s) {
    return (s->power <= 0.0f) & (s->alpha >= VW_ALPHA_MIN);
}

#endif
