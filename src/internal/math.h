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

#endif
