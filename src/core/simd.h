/* simd.h: what vectorised code in every folder shares.
 *
 * - VW_SIMD_CLONES: an AVX2 clone of a function beside its baseline build, picked at load time
 *   (GCC's function multi-versioning), for row passes over arrays (the loss, Adam, checks).
 * - 8-lane float and int vectors (GCC vector extensions: one AVX2 register in code built for
 *   x86-64-v3, two SSE registers in the baseline) and their lane helpers: broadcasts, selects,
 *   any-lane tests and horizontal sums in a fixed order (the same bits on every call).
 * - The floating-point mode of x86's MXCSR: flush-to-zero and denormals-are-zero set for a stretch
 *   of work and restored after it, so the mode of one stage never leaks into the next stage that
 *   runs on the same threads.
 */
#ifndef VW_SIMD_H
#define VW_SIMD_H

#include <stdint.h>

#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#define VW_HAVE_MXCSR 1
#else
#define VW_HAVE_MXCSR 0
#endif

/* 32-byte vectors passed between static inline functions: GCC warns that their ABI differs
 * with and without AVX, which cannot matter for functions that are always inlined. */
#pragma GCC diagnostic ignored "-Wpsabi"

/* Clones are built with GCC on x86-64, not with clang nor under ASan / TSan; VW_HAVE_SIMD_CLONES
 * says which, for files that name clones of their own (the loss's x86-64-v3 one). */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__) &&               \
    !defined(__SANITIZE_THREAD__)
#define VW_HAVE_SIMD_CLONES 1
#define VW_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define VW_HAVE_SIMD_CLONES 0
#define VW_SIMD_CLONES
#endif

#define VW__LANES 8

typedef float vw__vf __attribute__((vector_size(4 * VW__LANES)));
typedef int32_t vw__vi __attribute__((vector_size(4 * VW__LANES)));

static inline vw__vf vw__vf_set1(float x) {
    return (vw__vf){0} + x;
}
static inline vw__vi vw__vi_set1(int32_t x) {
    return (vw__vi){0} + x;
}

/* m ? a : b lane by lane, m all ones or all zeros per lane (what comparisons give). */
static inline vw__vf vw__vf_select(vw__vi m, vw__vf a, vw__vf b) {
    return (vw__vf)((m & (vw__vi)a) | (~m & (vw__vi)b));
}
static inline vw__vi vw__vi_select(vw__vi m, vw__vi a, vw__vi b) {
    return (m & a) | (~m & b);
}

/* Halves of a vector, for the reductions below (GCC 12's __builtin_shufflevector). */
typedef float vw__vf4 __attribute__((vector_size(16)));
typedef int32_t vw__vi4 __attribute__((vector_size(16)));

#if defined(__AVX__)
typedef long long vw__v4di __attribute__((vector_size(32)));

/* 1 when any lane of m is non-zero: vptest. */
static inline int vw__vi_any(vw__vi m) {
    return !__builtin_ia32_ptestz256((vw__v4di)m, (vw__v4di)m);
}
#else
/* 1 when any lane of m is non-zero: an OR folded 8 -> 4 lanes, then two 64-bit halves. */
static inline int vw__vi_any(vw__vi m) {
    vw__vi4 b = __builtin_shufflevector(m, m, 0, 1, 2, 3) | __builtin_shufflevector(m, m, 4, 5, 6, 7);
    typedef int64_t v2 __attribute__((vector_size(16)));
    v2 c = (v2)b;
    return (c[0] | c[1]) != 0;
}
#endif

/* The largest of the 8 lanes (lane order: NaN lanes are passed over unless lane 0 is one). */
static inline float vw__vf_hmax(vw__vf v) {
    float m = v[0];
    for (int l = 1; l < VW__LANES; l++)
        m = v[l] > m ? v[l] : m;
    return m;
}

/* Sums of the 8 lanes, folded in halves (a fixed order: the same bits on every call). */
static inline float vw__vf_hsum(vw__vf v) {
    vw__vf4 b = __builtin_shufflevector(v, v, 0, 1, 2, 3) + __builtin_shufflevector(v, v, 4, 5, 6, 7);
    return (b[0] + b[2]) + (b[1] + b[3]);
}
static inline int32_t vw__vi_hsum(vw__vi v) {
    vw__vi4 b = __builtin_shufflevector(v, v, 0, 1, 2, 3) + __builtin_shufflevector(v, v, 4, 5, 6, 7);
    return (b[0] + b[2]) + (b[1] + b[3]);
}

/* ---- the floating-point mode ---- */

/* MXCSR bits: results below the normal range become zero (FTZ), denormal inputs read as zero (DAZ). */
#define VW_MXCSR_FTZ 0x8000u
#define VW_MXCSR_DAZ 0x0040u
/* The sticky exception flags (invalid, denormal, divide, overflow, underflow, precision): status,
 * not mode; any arithmetic may set them. The rest of MXCSR is the mode. */
#define VW_MXCSR_FLAGS 0x003fu

/* A thread's floating-point mode (its MXCSR, flags included; 0 where there is none). */
typedef struct vw_fp_mode {
    unsigned mxcsr;
} vw_fp_mode;

/* The calling thread's mode. */
static inline vw_fp_mode vw_fp_mode_get(void) {
#if VW_HAVE_MXCSR
    return (vw_fp_mode){_mm_getcsr()};
#else
    return (vw_fp_mode){0};
#endif
}

/* Sets FTZ and DAZ on the calling thread (denormals slow down Embree's traversal, and the images
 * cannot show them) and returns the mode before, for vw_fp_mode_restore on the same thread. */
static inline vw_fp_mode vw_fp_denormals_off(void) {
    vw_fp_mode before = vw_fp_mode_get();
#if VW_HAVE_MXCSR
    _mm_setcsr(before.mxcsr | VW_MXCSR_FTZ | VW_MXCSR_DAZ);
#endif
    return before;
}

/* Puts back the mode vw_fp_denormals_off (or vw_fp_mode_get) returned on this thread; the exception
 * flags raised since are kept. */
static inline void vw_fp_mode_restore(vw_fp_mode m) {
#if VW_HAVE_MXCSR
    _mm_setcsr((m.mxcsr & ~VW_MXCSR_FLAGS) | (_mm_getcsr() & VW_MXCSR_FLAGS));
#else
    (void)m;
#endif
}

#endif
