/* SPDX-License-Identifier: MIT */
/* rng.h: a seeded PRNG for property tests (splitmix64 + Box-Muller). Failures print the seed. */
#ifndef EMGSS_TEST_RNG_H
#define EMGSS_TEST_RNG_H

#include <math.h>
#include <stdint.h>

typedef struct xt_rng { uint64_t s; } xt_rng;

static inline uint64_t xt_rng_u64(xt_rng *r)
{
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}
/** Uniform in [0, 1). */
static inline double xt_rng_unif(xt_rng *r) { return (double)(xt_rng_u64(r) >> 11) * 0x1.0p-53; }
/** Uniform in [lo, hi). */
static inline double xt_rng_range(xt_rng *r, double lo, double hi) { return lo + (hi - lo) * xt_rng_unif(r); }
/** Integer in [lo, hi]. */
static inline int xt_rng_int(xt_rng *r, int lo, int hi) { return lo + (int)(xt_rng_u64(r) % (uint64_t)(hi - lo + 1)); }
/** Standard normal. */
static inline double xt_rng_normal(xt_rng *r)
{
    double u1 = xt_rng_unif(r), u2 = xt_rng_unif(r);
    if (u1 < 1e-300) u1 = 1e-300;
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}
#endif
