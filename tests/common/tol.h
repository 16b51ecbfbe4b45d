/* SPDX-License-Identifier: MIT */
/* tol.h: test tolerances, each with its reason. The double build checks the reference
 * manifest's tolerances as given; the float build uses the float ones documented here. */
#ifndef EMGSS_TEST_TOL_H
#define EMGSS_TEST_TOL_H

#include "emgss/types.h"

/* f32 against a double reference: CMSIS-DSP accepts 2e-4 relative and 94 dB for its f32
 * biquad; we ask relative error <= 1e-4 of the array's peak and SNR >= 90 dB, loosened only
 * where a case documents why (recursive filters with poles near z = 1 amplify the rounding of
 * float coefficients by the condition number of the section). */
#define XT_TOL_F32_NW   1e-4
#define XT_TOL_F32_SNR  90.0

/* tol_of(double_tol, float_tol): the tolerance for the build's emgss_real. */
#if EMGSS_REAL_IS_FLOAT
#define XT_TOL(dbl, flt) (flt)
#define XT_IS_FLOAT 1
#else
#define XT_TOL(dbl, flt) (dbl)
#define XT_IS_FLOAT 0
#endif

#endif
