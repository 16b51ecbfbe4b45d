/* SPDX-License-Identifier: MIT */
/* ridge.h: the learned angle and velocity read-outs ("ridge sensor") of the estimator. */
#ifndef EMGSS_RIDGE_H
#define EMGSS_RIDGE_H

/**
 * @file
 * A read-out maps a history of per-frame log-features to a joint angle (and velocity):
 *
 *   theta_j = w[j][0] + sum_i w[j][1 + i] lf_i + sum_i wq[j][i] lf_i^2
 *   thd_j   = wv[j][0] + sum_i wv[j][1 + i] lf_i                     (when vel = 1)
 *
 * with lf_i = log(max(feature_i(lag), 1e-6)), i over (lag l = 0..n_lags-1 at lag_step frames,
 * channel, feature), lag-major, lag 0 the newest frame; the quadratic sum runs over the n_quad
 * most recent lags only. Calibration fits the weights (calib.h); the estimator fuses the
 * read-outs as measurements of theta_j and thd_j (estimator.h).
 */

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** At most this many joints. */
#define EMGSS_RIDGE_MAX_JOINTS 4u
/** At most this many linear weights per joint (lags x channels x features). */
#define EMGSS_RIDGE_MAX 256u
/** At most this many quadratic weights per joint (n_quad x channels x features). */
#define EMGSS_RIDGE_QMAX 256u

/** The read-outs' parameters. Plain data: it can be written as a C initialiser. */
typedef struct emgss_ridge_cfg {
    uint8_t n_lags;            /**< lags in the history, 0 = off */
    uint8_t lag_step;          /**< frames between lags (>= 1 when n_lags > 1) */
    emgss_real w[EMGSS_RIDGE_MAX_JOINTS][1 + EMGSS_RIDGE_MAX]; /**< angle weights (rad): bias,
                                    then 1 + n_lags n_ch n_feat values */
    emgss_real var_rad2[EMGSS_RIDGE_MAX_JOINTS]; /**< informational: the cross-validated
                                    variance calibration put on R's diagonal for the angle
                                    read-outs (R is what the UKF uses) */
    uint8_t vel;               /**< 1: also a velocity read-out (needs n_lags > 0); 0 = off */
    emgss_real wv[EMGSS_RIDGE_MAX_JOINTS][1 + EMGSS_RIDGE_MAX]; /**< velocity weights (rad/s),
                                    the same features as w */
    emgss_real vel_var[EMGSS_RIDGE_MAX_JOINTS]; /**< informational: (rad/s)^2, the CV variance
                                    calibration put on R's diagonal */
    uint8_t n_quad;            /**< most recent lags whose squared log-features enter theta_j,
                                    0 = off; n_quad <= n_lags, n_quad n_ch n_feat <=
                                    EMGSS_RIDGE_QMAX */
    emgss_real wq[EMGSS_RIDGE_MAX_JOINTS][EMGSS_RIDGE_QMAX]; /**< quadratic weights, i as w */
    emgss_real gate;           /**< innovation gate in standard deviations, 0 = off: joint j's
                                    read-outs leave a frame's update when (theta_j - prior
                                    angle)^2 > gate^2 (P-_angle + R_jj); >= 0 */
    uint8_t pad;               /**< power-on history: 1 = at init and reset the history starts
                                    filled with the first frame's log-features, so the
                                    read-outs are fused from the first frame; the
                                    estimator's RIDGE_VALID flag still waits for a history of
                                    real frames. 0 = the read-outs wait for a full history */
} emgss_ridge_cfg;

#ifdef __cplusplus
}
#endif
#endif
