/* SPDX-License-Identifier: MIT */
/* internal/math.h: libm through wrappers that follow emgss_real (sqrtf or sqrt, ...). */
#ifndef EMGSS_INTERNAL_MATH_H
#define EMGSS_INTERNAL_MATH_H

#include <math.h>
#include "emgss/types.h"

#if EMGSS_REAL_IS_FLOAT
#define emgss_sqrt  sqrtf
#define emgss_exp   expf
#define emgss_expm1 expm1f
#define emgss_log   logf
#define emgss_sin   sinf
#define emgss_cos   cosf
#define emgss_fabs  fabsf
#define emgss_floor floorf
#define emgss_pow   powf
#else
#define emgss_sqrt  sqrt
#define emgss_exp   exp
#define emgss_expm1 expm1
#define emgss_log   log
#define emgss_sin   sin
#define emgss_cos   cos
#define emgss_fabs  fabs
#define emgss_floor floor
#define emgss_pow   pow
#endif

/** True when x is neither NaN nor infinite. */
#define emgss_isfinite(x) isfinite(x)

#include <stdint.h>
#include <string.h>

/** 1 when v[0..len-1] are all finite (no NaN, no infinity), else 0: an exponent field of all
 *  ones is what NaN and infinity have, so the test is on the bits (integer operations that
 *  vectorise, one OR per element, instead of one dependent float addition). */
static inline int emgss__all_finite(const emgss_real *v, size_t len)
{
#if EMGSS_REAL_IS_FLOAT
    typedef uint32_t bits_t;
    const bits_t exp_mask = 0x7f800000u;
#else
    typedef uint64_t bits_t;
    const bits_t exp_mask = 0x7ff0000000000000u;
#endif
    bits_t bad = 0;
    for (size_t i = 0; i < len; i++) {
        bits_t b;
        memcpy(&b, &v[i], sizeof b);
        bad |= (bits_t)((b & exp_mask) == exp_mask);
    }
    return bad ? 0 : 1;
}

#endif
