/* SPDX-License-Identifier: MIT */
/* splitmix.h: the offline code's one pseudo-random generator, splitmix64 (emgss_offline internal). */
#ifndef EMGSS_OFFLINE_SPLITMIX_H
#define EMGSS_OFFLINE_SPLITMIX_H

#include <stdint.h>

/* splitmix64 (Steele, Lea and Flood 2014): advance the state *s and return the next 64-bit
 * output. Deterministic for a seed; the state lives with the caller (no global state). */
static inline uint64_t emgss__splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

#endif
