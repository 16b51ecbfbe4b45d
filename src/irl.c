/* SPDX-License-Identifier: MIT */
/* irl.c: external-load rejection psi(m) (eq. 22) and its validated inverse (eq. 23), core part. */
#include <float.h>
#include <math.h>
#include "emgss/irl.h"

double emgss_irl_psi(const double lambda[EMGSS_IRL_NCOEF], double m)
{
    return lambda[0] + m * (lambda[1] + m * lambda[2]); /* eq. 22, Horner */
}

/* The one validation of a psi: lambdas and load finite, load >= 0, psi finite and > 0, and
 * (float builds) psi and 1/psi representable. */
static emgss_status psi_checked(const double lambda[EMGSS_IRL_NCOEF], double load_kg, double *psi)
{
    if (lambda == NULL) return EMGSS_EINVAL;
    if (!isfinite(load_kg)) return EMGSS_ENUMERIC;
    if (!(load_kg >= 0.0)) return EMGSS_EINVAL;
    if (!isfinite(lambda[0]) || !isfinite(lambda[1]) || !isfinite(lambda[2])) return EMGSS_ENUMERIC;
    const double p = emgss_irl_psi(lambda, load_kg);
    if (!isfinite(p)) return EMGSS_ENUMERIC;
    /* psi is a peak feature value: a non-positive one would flip or blow up eq. 23. */
    if (!(p > 0.0)) return EMGSS_EINVAL;
#if EMGSS_REAL_IS_FLOAT
    if (p > (double)FLT_MAX || p < (double)FLT_MIN) return EMGSS_ENUMERIC;
#endif
    *psi = p;
    return EMGSS_OK;
}

emgss_status emgss_irl_scale(const double lambda[EMGSS_IRL_NCOEF], double load_kg, emgss_real *inv_psi)
{
    double p = 0.0;
    emgss_status st = psi_checked(lambda, load_kg, &p);
    if (st != EMGSS_OK) return st;
    if (inv_psi) *inv_psi = (emgss_real)(1.0 / p);
    return EMGSS_OK;
}

