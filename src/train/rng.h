/* rng.h: the trainer's own random numbers: PCG32 (O'Neill 2014, the pcg32 "XSH RR" variant).
 *
 * Ours rather than rand(): the same seed gives the same run on every libc, and the whole state is
 * two integers that a checkpoint saves, so a resumed run draws exactly what the uninterrupted
 * one would have drawn.
 */
#ifndef VW_RNG_H
#define VW_RNG_H

#include <math.h>
#include <stdint.h>

typedef struct vw_rng {
    uint64_t state;
    uint64_t inc; /* odd */
} vw_rng;

#define VW_PCG_MULT 6364136223846793005ULL /* PCG32's LCG multiplier */

static inline uint32_t vw_rng_u32(vw_rng *r) {
    uint64_t old = r->state;
    r->state = old * VW_PCG_MULT + r->inc;
    uint32_t xorshifted = (uint32_t)(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = (uint32_t)(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((-rot) & 31u));
}

static inline void vw_rng_seed(vw_rng *r, uint64_t seed, uint64_t stream) {
    r->state = 0;
    r->inc = (stream << 1u) | 1u;
    vw_rng_u32(r);
    r->state += seed;
    vw_rng_u32(r);
}

/* Uniform in [0, 1). */
static inline float vw_rng_uniform(vw_rng *r) {
    return (float)(vw_rng_u32(r) >> 8) * (1.0f / 16777216.0f);
}

/* Uniform integer in [0, n), n > 0, without modulo bias (rejection). */
static inline int vw_rng_below(vw_rng *r, int n) {
    uint32_t un = (uint32_t)n, limit = (uint32_t)(-un) % un; /* 2^32 mod n */
    for (;;) {
        uint32_t x = vw_rng_u32(r);
        if (x >= limit) return (int)(x % un);
    }
}

/* Standard normal by Box-Muller (one of the pair; no hidden cache, so the state stays two words). */
static inline float vw_rng_normal(vw_rng *r) {
    float u1 = ((float)(vw_rng_u32(r) >> 8) + 1.0f) * (1.0f / 16777217.0f); /* (0, 1] */
    float u2 = vw_rng_uniform(r);
    return sqrtf(-2.0f * logf(u1)) * cosf(6.28318530717958647692f * u2);
}

#endif
