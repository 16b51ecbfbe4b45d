/* SPDX-License-Identifier: MIT */
/* types.h: the real type, status codes and small helpers shared by every module. */
#ifndef EMGSS_TYPES_H
#define EMGSS_TYPES_H

#include <stddef.h>
#include <stdint.h>
#include "emgss/emgss_config.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The working real type: double on host builds, float with -DEMGSS_REAL_FLOAT=ON.
 *  Offline work (filter design, calibration, least squares) always computes in double. */
#if EMGSS_REAL_IS_FLOAT
typedef float emgss_real;
#define EMGSS_R(x) ((float)(x))
#define EMGSS_REAL_EPS 1.1920929e-07f
#else
typedef double emgss_real;
#define EMGSS_R(x) ((double)(x))
#define EMGSS_REAL_EPS 2.220446049250313e-16
#endif

/** Number of elements of a true array (not a pointer). */
#define EMGSS_ARRAY_LEN(a) (sizeof(a) / sizeof((a)[0]))

/** Status codes. 0 is success, failures are negative, warnings (a result was produced but
 *  something is worth knowing) are positive. */
typedef enum emgss_status {
    EMGSS_OK        =  0,
    EMGSS_WREDUCED  =  1,  /**< fit done at a lower order than asked (too few distinct points) */
    EMGSS_EINVAL    = -1,  /**< cfg field or argument outside its documented range */
    EMGSS_ESIZE     = -2,  /**< caller buffer shorter than EMGSS_*_LEN(), length mismatch */
    EMGSS_ENUMERIC  = -3,  /**< non-finite value, covariance not positive definite */
    EMGSS_EUNSTABLE = -4,  /**< designed filter has a pole on/outside the unit circle */
    EMGSS_EMODEL    = -5,  /**< user callback returned failure */
    EMGSS_EIO       = -6,  /**< emgss_io only: read/write failure */
    EMGSS_EPARSE    = -7,  /**< emgss_io only: malformed input */
    EMGSS_ENOMEM    = -8   /**< offline and io only (they allocate): out of memory */
} emgss_status;

/** A static, human-readable name for a status; never NULL. */
const char *emgss_status_str(emgss_status s);

#ifdef __cplusplus
}
#endif
#endif
