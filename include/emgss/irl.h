/* SPDX-License-Identifier: MIT */
/* irl.h: interference rejection of external load, psi(m) and feature normalisation (Xi 2021, eqs. 22-23). */
#ifndef EMGSS_IRL_H
#define EMGSS_IRL_H

/**
 * @file
 * Xi et al. 2021, section II-C-4 (after ref. [27] of the paper):
 *
 *     psi(m) = lambda0 + lambda1 m + lambda2 m^2                 (eq. 22, one per feature)
 *     RMS^n = RMS / psi_RMS(m),   WC^n = WC / psi_WC(m)          (eq. 23)
 *
 * m is the external load in kg (the paper: 0 or 3 kg tied to the ankle); psi(m) is the peak
 * of a feature recorded under load m. A session fixes m, so emgss_irl_init() evaluates every
 * psi once (in double) and emgss_irl_process() only divides. emgss_irl_fit() estimates the
 * lambdas from (load, peak feature) pairs by least squares.
 *
 * Libraries: emgss_irl_psi and emgss_irl_scale are in emgss_core (the estimator normalises
 * with emgss_irl_scale); the IRL object (emgss_irl_init, emgss_irl_process) and
 * emgss_irl_fit are in emgss_offline (src/offline/irl.c): calibration and tests use them, the
 * firmware does not.
 */

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define EMGSS_IRL_MAX_FEAT 32u   /**< features per frame (e.g. 16 channels x {RMS, WC}) */
#define EMGSS_IRL_NCOEF    3u    /**< lambda0..lambda2 */

typedef struct emgss_irl_cfg {
    size_t n_feat;          /**< 1..EMGSS_IRL_MAX_FEAT, features per frame */
    const double *lambda;   /**< [3 * n_feat]: feature f uses lambda[3f .. 3f+2] = lambda0..2; read at init only */
    double load_kg;         /**< the session's external load m, finite, >= 0 */
} emgss_irl_cfg;

typedef struct emgss_irl {
    size_t n_feat;                   /**< read-only */
    emgss_real psi[EMGSS_IRL_MAX_FEAT]; /**< read-only: psi_f(load_kg), each > 0 */
} emgss_irl;

/** psi(m) = lambda0 + lambda1 m + lambda2 m^2 (eq. 22) in double, Horner form. */
double emgss_irl_psi(const double lambda[EMGSS_IRL_NCOEF], double load_kg);

/** The estimator's normalisation factor 1/psi(load_kg) (eq. 23 as a multiplication), with
 *  the one validation of a psi (also emgss_irl_init's): psi computed in double, then
 *  inv_psi = (emgss_real)(1 / psi).
 *  @param[out] inv_psi may be NULL (validation only); written only on success.
 *  @return EMGSS_OK; EMGSS_EINVAL (lambda NULL, load_kg < 0, psi(load_kg) <= 0);
 *          EMGSS_ENUMERIC (load_kg or a lambda NaN/Inf, psi not finite, or in float builds
 *          psi outside [FLT_MIN, FLT_MAX]). Cost: a few flops in double (init time). */
emgss_status emgss_irl_scale(const double lambda[EMGSS_IRL_NCOEF], double load_kg, emgss_real *inv_psi);

/** Evaluate psi_f(load_kg) for every feature.
 *  @return EMGSS_OK; EMGSS_EINVAL (irl/cfg/lambda NULL, n_feat 0 or > EMGSS_IRL_MAX_FEAT,
 *          load_kg < 0, or some psi_f(load_kg) <= 0 -- e.g. the paper's Table II psi_RMS at
 *          3 kg is -1.2008); EMGSS_ENUMERIC (load_kg or a lambda NaN/Inf, or a psi that does
 *          not fit in emgss_real). irl is unchanged on failure. Cost O(n_feat). */
emgss_status emgss_irl_init(emgss_irl *irl, const emgss_irl_cfg *cfg);

/** out = in / psi per feature (eq. 23), n_frames frames of n_feat interleaved values.
 *  in == out allowed (no partial overlap). NaN/Inf propagate (x/psi with psi > 0 finite).
 *  Cost: 1 division per value, no libm. */
void emgss_irl_process(const emgss_irl *irl, const emgss_real *in, emgss_real *out, size_t n_frames);

/** Least-squares fit of psi(m) to (load_kg[i], peak[i]), i < n, in double.
 *  The loads are centred and scaled to [-1, 1] and the 3-column (or smaller) problem is solved
 *  by a streaming Givens QR (no normal equations), then mapped back to lambdas in kg.
 *  The order drops when the data cannot support it: with n_coef requested coefficients and
 *  d distinct loads (two loads are distinct when they differ by more than 1e-9 max(1, max|m|)),
 *  min(n_coef, d) coefficients are fitted and the rest of lambda is set to 0.
 *  @param[in]  load_kg [n] finite, >= 0;  peak [n] finite
 *  @param[in]  n_coef  1..3 (3 = the paper's quadratic)
 *  @param[out] lambda  [3]; written only on OK/WREDUCED
 *  @param[out] n_used  number of coefficients fitted (may be NULL)
 *  @return EMGSS_OK; EMGSS_WREDUCED (fewer distinct loads than n_coef: lower order fitted,
 *          e.g. loads {0, 3} with n_coef 3 give a line through the two mean peaks);
 *          EMGSS_EINVAL (n == 0, a pointer NULL, n_coef not 1..3, a value NaN/Inf, a load < 0).
 *  Cost O(n), no allocation. */
emgss_status emgss_irl_fit(const double *load_kg, const double *peak, size_t n, size_t n_coef,
                           double lambda[EMGSS_IRL_NCOEF], size_t *n_used);

#ifdef __cplusplus
}
#endif
#endif
