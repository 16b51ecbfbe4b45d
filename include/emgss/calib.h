/* SPDX-License-Identifier: MIT */
/* calib.h: offline calibration of a subject's estimator from recorded trials (emgss_offline). */
#ifndef EMGSS_CALIB_H
#define EMGSS_CALIB_H

/**
 * @file
 * From training trials (raw sEMG plus a measured angle, a known external load) to a complete
 * emgss_est_cfg (docs/calibration.md):
 *
 *  1. features: the estimator's own front end (estimator.h, emgss_est_features), so the
 *     calibration sees exactly the numbers the device will;
 *  2. the angle: averaged per frame (robust to goniometers held in steps), low-passed with a
 *     zero-phase Butterworth (smooth_hz), differentiated by central differences;
 *  3. normalisation: per channel and feature the trial peak (99th percentile); with two or
 *     more distinct loads the IRL lambdas of eq. 22 are fitted to (load, peak) (irl.h),
 *     otherwise a fixed reference (the mean peak);
 *  4. dynamics: for each point of a grid over the nonlinear parameters (A, g = g1 = g2, delay d,
 *     passive exponent s4) the activations are recomputed and the model, linear in
 *     (s0, s1, s2, s3 per muscle-joint pair, s5 per joint, and the damping for the emgss model),
 *     is solved by least squares against the smoothed acceleration one frame ahead (eq. 14);
 *     the grid point with the least residual wins;
 *  5. measurement: eq. 18 per channel and feature by least squares; R = the full covariance of
 *     the residuals (one channel's RMS and WC are strongly correlated); Q from the dynamics
 *     and integration residuals;
 *  6. model EMGSS only: the ridge sensor (a read-out of lagged log-features, linear plus the
 *     squares of the most recent lags, and one of the velocity; regularisation and the number
 *     of squared lags chosen by blocked cross-validation inside the training frames), fused
 *     by the UKF as measurements of theta and thd with their cross-validated error variances,
 *     behind a fixed 5-sd innovation gate;
 *  7. initial state, P0 and joint limits from the training angles;
 *  8. model EMGSS only: per joint, by the blocked CV of the whole estimator, the Q scale, whether
 *     the Hill terms are kept, and whether the read-outs are those fitted a few frames ahead.
 *
 * Deterministic; bounded time (the grid is fixed; each point is one pass over the frames);
 * computed in double (the front end runs in emgss_real as on the device). Allocates with
 * malloc (hosted); no stdio.
 */

#include "emgss/estimator.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum emgss_calib_model {
    EMGSS_CALIB_PAPER = 0,  /**< the paper exactly: eq. 14 (Euler), eq. 18 RMS+WC, no damping,
                                 no ridge sensor */
    EMGSS_CALIB_EMGSS = 1   /**< the paper plus viscous damping and the fused ridge sensor */
} emgss_calib_model;

/** One training trial. */
typedef struct emgss_calib_trial {
    const emgss_real *emg;     /**< [n_samples * n_ch] raw, interleaved, input units */
    size_t n_samples;
    const double *angle_rad;   /**< [n_samples * n_joints] measured angle at fs; NaN = missing */
    double load_kg;            /**< external load of this trial, >= 0 */
    const uint8_t *use_frame;  /**< [n_samples / frame_len] 1 = usable for fitting; NULL = all */
} emgss_calib_trial;

typedef struct emgss_calib_opts {
    emgss_calib_model model;
    double smooth_hz;          /**< angle low-pass before differentiation (default 8 Hz) */
    int irl;                   /**< -1 auto (>= 2 distinct loads), 0 off, 1 on (default -1) */
    unsigned ridge_lags;       /**< ridge sensor lags (default 16; fewer when lags x channels x
                                    features would exceed EMGSS_EST_RIDGE_MAX) */
    unsigned ridge_lag_step;   /**< frames between lags (default 6: about 1 s of history) */
    double limit_margin;       /**< joint-limit margin as a fraction of the range (0.02) */
    int ridge_vel;             /**< EMGSS model: also read out each joint's velocity from the
                                    ridge features and fuse it (default 1) */
    int q_select;              /**< EMGSS model: scale each joint's Q by the factor of
                                    {0.5, 1, 2, 4, 8} with the least blocked-CV angle error of
                                    the whole estimator (default 1) */
    unsigned ridge_quad;       /**< EMGSS model: the angle read-out also gets the squares of the
                                    log-features of this many most recent lags (ridge_n_quad;
                                    fewer when over EMGSS_EST_RIDGE_QMAX weights; 0 = off) */
    int hill_select;           /**< EMGSS model with q_select: per joint, also score the model
                                    without its Hill terms (muscle gains and gravity zeroed, damping
                                    kept) with every Q scale, and keep the better (default 1) */
    unsigned ridge_lead;       /**< EMGSS model with q_select: per joint, the read-outs may be
                                    fitted to the angle (and velocity) this many frames ahead, when
                                    the blocked CV of the whole estimator says so (default 3; 0 =
                                    off; only with 2 n_joints <= 4) */
    int load_dyn;              /**< EMGSS model, trials at >= 2 distinct loads: fit the joint
                                    model's load terms (act_gain_per_kg, s5_per_kg, damping_per_kg
                                    of emgss_est_cfg) with the dynamics (default 1) */
    int ridge_pad;             /**< EMGSS model: the cfg's ridge_pad (default 1: the read-outs
                                    run from the first frame after init, their history filled
                                    with it); the blocked-CV runs of the Q, Hill and lead choices
                                    run without it, on histories of real frames */
    int meas_select;           /**< EMGSS model with q_select: the blocked-CV runs fit eq. 18
                                    and R without each quarter (like the read-outs), and R's
                                    eq. 18 block is scaled by the factor of {1, 10, 10^4} with
                                    the least blocked-CV angle error (default 1; 0 = the eq. 18
                                    fit on all frames in those runs, no scaling) */
    int kread;                 /**< EMGSS model: 1 (default) = the kernel angle read-out
                                    (kread.h) is a candidate: the read-out's blocked CV keeps
                                    it (replacing or correcting the ridge angle read-out) when
                                    its error over the held-out quarters is below the ridge
                                    read-out's; 0 = the ridge read-out only */
} emgss_calib_opts;

/** Room for the fallback notes of emgss_calib_report (further notes are dropped). */
#define EMGSS_CALIB_MAX_FALLBACK 4u

typedef struct emgss_calib_report {
    double act_shape, act_g;   /**< chosen A and g1 = g2 */
    unsigned act_delay_frames; /**< chosen d */
    double s4;                 /**< chosen passive exponent */
    double dyn_rmse_rad_s2[EMGSS_EST_MAX_JOINTS]; /**< acceleration fit residual */
    double dyn_r2[EMGSS_EST_MAX_JOINTS];
    double meas_r2[EMGSS_EST_MAX_CH][2];          /**< eq. 18 fit R^2 per channel, feature */
    double ridge_lambda;
    double ridge_cv_rmse_rad[EMGSS_EST_MAX_JOINTS]; /**< the angle read-out's CV RMSE (the
                                    kernel read-out's when kread_k > 0) */
    unsigned kread_k;          /**< prototypes of the kernel angle read-out kept (opt.kread);
                                    0 = the ridge angle read-out kept */
    double kread_sigma;        /**< its spread, standardised units per sqrt(input) (0: none) */
    double ridge_vel_lambda;   /**< velocity read-out (ridge_vel) */
    double ridge_vel_cv_rmse_rad_s[EMGSS_EST_MAX_JOINTS];
    double q_scale[EMGSS_EST_MAX_JOINTS]; /**< the Q scale chosen per joint (1 = none) */
    int hill[EMGSS_EST_MAX_JOINTS];       /**< 1: the joint keeps its Hill terms (hill_select) */
    double meas_scale;         /**< the factor R's eq. 18 block was scaled by (meas_select; 1 =
                                    as fitted) */
    unsigned ridge_lead[EMGSS_EST_MAX_JOINTS]; /**< frames ahead the joint's read-outs were fitted
                                          to (ridge_lead), 0 = the current angle */
    double act_gain_per_kg[EMGSS_EST_MAX_JOINTS]; /**< load_dyn: the activation gain per kg
                                          of each joint's search (0 = none); each channel's is
                                          then refined around it (the cfg's act_gain_per_kg) */
    int irl_used;
    size_t n_frames;           /**< frames used for fitting */
    const char *why;           /**< NULL after success; after a failure a static string naming
                                    the step and what failed, e.g. "measurement: eq. 18 normal
                                    equations singular (channel why_index)" */
    long why_index;            /**< the trial, channel or joint that why names; -1 if none */
    unsigned ridge_lags;       /**< lags of the read-outs fitted (0: none; fewer than the option's
                                    after the "fewer lags" fallback) */
    unsigned n_fallback;       /**< parts of the model that could not be identified as asked and
                                    were regularised or simplified (0 on every trial that
                                    calibrated before the fallbacks existed) */
    const char *fallback[EMGSS_CALIB_MAX_FALLBACK]; /**< [n_fallback] static strings: what was
                                    dropped and why, in the order applied (docs/calibration.md
                                    2.12) */
} emgss_calib_report;

void emgss_calib_opts_default(emgss_calib_opts *opt, emgss_calib_model model);

/**
 * Calibrate. base gives the preprocessing (input, fs_hz, frame_s, n_ch, band-pass, notch,
 * wc_window, n_feat; ENVELOPE and ACTIVATION inputs: one row per frame, n_feat = 1, the row's
 * values are both the feature and the activation input, as in the estimator), n_joints and the channel-to-joint assignment
 * (base->channels[c].n_joints / joint[]); everything else of *out is computed.
 * Any number of trials (no fixed cap; every trial counts in the references and IRL fit).
 * @return EMGSS_OK;
 *         EMGSS_EINVAL: base, trials or out NULL, no trial, frame-rate input with n_feat != 1, a
 *           trial without emg or angle, a load not finite or < 0, a trial shorter than 2 s of
 *           frames, a channel whose feature is zero in every trial (why_index: the channel);
 *         EMGSS_ENUMERIC: fewer than 100 usable frames, a joint without a finite angle, no grid
 *           point with a solvable dynamics fit, a singular eq. 18 or final fit (a read-out
 *           that cannot be fitted, or an R not positive definite, falls back instead and is
 *           reported in rep->fallback: fewer CV quarters, fewer lags, no read-outs, a shrunk R;
 *           docs/calibration.md 2.12), R not positive definite even as its diagonal;
 *         EMGSS_ENOMEM: out of memory (in any step);
 *         the status of emgss_est_init: base refused (its front end), or a cfg of the CV
 *           selection refused (EMGSS model with q_select);
 *         the status of emgss_butter_design_f64 / emgss_sosfiltfilt (the angle low-pass).
 *         On failure rep->why names the step and what failed, rep->why_index the trial,
 *         channel or joint (-1: none); *out is then unspecified.
 */
emgss_status emgss_calib_run(const emgss_est_cfg *base, const emgss_calib_opts *opt,
                             const emgss_calib_trial *trials, size_t n_trials, emgss_est_cfg *out,
                             emgss_calib_report *rep);

/** Frames of a trial's angle: per-frame mean of angle_rad over the frame's samples (NaN when
 *  all are missing), for n_frames = n_samples / frame_len. Used by calibration and by the
 *  CLI's evaluation, so both compare against the same reference. */
void emgss_calib_frame_angle(const double *angle_rad, size_t n_samples, unsigned n_joints,
                             size_t frame_len, double *out);

#ifdef __cplusplus
}
#endif
#endif
