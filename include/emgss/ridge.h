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
 *
 * The object emgss_ridge keeps the history in transposed (direct-form II-transposed FIR) form:
 * a read-out is a sum over lags of a function of one frame, so each pushed frame adds its
 * terms to the partial sums of the span = (n_lags - 1) lag_step + 1 outputs it is part of (a
 * ring of span x n_out accumulators, n_out = n_joints (1 + vel), in a caller buffer,
 * EMGSS_RIDGE_BUF_LEN, with one row of n_in log-features), rather than span frames of
 * features; the result equals the sum above but for the order of summation (oldest lag
 * first, rounding only). It also keeps the number of frames pushed (capped at span) and the
 * number of consecutive clean frames (capped at span). A read-out is:
 *   - computed once the history is full, or from the first frame with pad = 1 (the other
 *     slots then hold copies of the first frame);
 *   - valid (EMGSS_RIDGE_VALID) when computed from span real frames and finite;
 *   - fusable (EMGSS_RIDGE_FUSE) when computed, finite, and the last span frames were all
 *     clean (the caller says whether a frame is clean, e.g. every EMG channel in use; with pad
 *     the first frame counts for the whole fill).
 * Cost per frame: n_in logs, n_joints (1 + vel) (n_lags n_in) + n_joints n_quad n_in
 * multiply-adds; no heap, no double.
 */

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** At most this many joints (the build's EMGSS_MAX_JOINTS, emgss_config.h). */
#define EMGSS_RIDGE_MAX_JOINTS EMGSS_MAX_JOINTS
/* EMGSS_RIDGE_MAX: at most this many linear weights per joint (lags x channels x features);
 * EMGSS_RIDGE_QMAX: at most this many quadratic weights per joint (n_quad x channels x
 * features). Build capacities (emgss_config.h; host default 256 each). */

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

/** Frames the history spans: (n_lags - 1) lag_step + 1 (lag_step 0 counts as 1); 0 when
 *  n_lags == 0. */
#define EMGSS_RIDGE_SPAN(n_lags, lag_step) \
    ((n_lags) ? ((size_t)(n_lags) - 1u) * ((lag_step) ? (size_t)(lag_step) : 1u) + 1u : (size_t)0)
/** Buffer length in elements for n_joints joints, vel (0/1) and n_in features per frame:
 *  n_in (the newest frame's log-features) + span n_joints (1 + vel) accumulators; 0 when
 *  n_lags == 0. */
#define EMGSS_RIDGE_BUF_LEN(n_lags, lag_step, vel, n_joints, n_in)                              \
    ((n_lags) ? (size_t)(n_in) + EMGSS_RIDGE_SPAN(n_lags, lag_step) * (size_t)(n_joints) *         \
                    ((vel) ? 2u : 1u)                                                          \
              : (size_t)0)

/** Result bits of emgss_ridge_read. */
#define EMGSS_RIDGE_COMPUTED 0x1u /**< th (and vel) written */
#define EMGSS_RIDGE_VALID    0x2u /**< computed from a history of real frames only, finite */
#define EMGSS_RIDGE_FUSE     0x4u /**< computed, finite, and the last span frames were clean */

/** The read-outs' history (fields private; emgss_ridge_valid() and the read-out bits say what
 *  it holds). A struct copy shares the caller buffer: init another object instead. */
typedef struct emgss_ridge {
    const emgss_ridge_cfg *cfg; /* borrowed */
    emgss_real *lf;             /* caller buffer: the newest frame's n_in log-features, */
    emgss_real *acc;            /* then span slots of n_out partial read-outs (slot = frame
                                   mod span; angles, then velocities) */
    size_t n_in, span, step, pos, filled, clean, newest;
    uint8_t n_joints, n_out;
} emgss_ridge;

/** Which cfg field emgss_ridge_check refused (static strings). */
typedef struct emgss_ridge_error {
    const char *field;   /**< e.g. "ridge.n_quad", "ridge.w"; NULL when OK */
    int index;           /**< joint (weights) or -1 */
    int entry;           /**< weight index within the joint's row, or -1 */
} emgss_ridge_error;

/** Validate cfg for n_joints joints and n_in features per frame.
 *  @param[out] err where it failed (may be NULL).
 *  @return EMGSS_OK; EMGSS_EINVAL (n_joints 0 or > EMGSS_RIDGE_MAX_JOINTS, n_in 0, n_lags
 *          n_in > EMGSS_RIDGE_MAX, n_quad > n_lags or n_quad n_in > EMGSS_RIDGE_QMAX, vel or
 *          pad not 0/1, gate < 0 or NaN: checked also when n_lags == 0); EMGSS_ENUMERIC (a
 *          weight that is read, w, wv when vel, wq, is NaN or infinite; n_lags == 0 reads
 *          none). var_rad2 and vel_var are informational and not checked. */
emgss_status emgss_ridge_check(const emgss_ridge_cfg *cfg, size_t n_joints, size_t n_in,
                               emgss_ridge_error *err);

/** Buffer length in elements for cfg, n_joints joints and n_in features per frame
 *  (EMGSS_RIDGE_BUF_LEN); 0 when cfg is NULL or n_lags == 0. */
size_t emgss_ridge_buf_len(const emgss_ridge_cfg *cfg, size_t n_joints, size_t n_in);

/** Validate (emgss_ridge_check), borrow cfg (it must outlive r) and buf, and reset.
 *  @param[in] buf [buf_len] >= emgss_ridge_buf_len(cfg, n_joints, n_in) elements (may be NULL when
 *             that is 0, i.e. n_lags == 0: the object is then inert and reads compute nothing).
 *  @return EMGSS_OK; emgss_ridge_check's codes; EMGSS_ESIZE (buf NULL or too short). */
emgss_status emgss_ridge_init(emgss_ridge *r, const emgss_ridge_cfg *cfg, size_t n_joints,
                              size_t n_in, emgss_real *buf, size_t buf_len);

/** Back to just-initialised: empty history (accumulators at the biases), no clean frames. */
void emgss_ridge_reset(emgss_ridge *r);

/** Push one frame: lf_i = log(max(feat[i], 1e-6)), its terms added to the read-outs of the
 *  span outputs it is part of (the first frame after init/reset also stands for every earlier
 *  frame when cfg->pad), and count the frame clean or not.
 *  @param[in] feat  [n_in] features (the estimator's normalised measurement features).
 *  @param[in] clean nonzero: a clean frame (counts towards EMGSS_RIDGE_FUSE); 0 restarts the
 *             count. Cost: n_in logs, n_joints (1 + vel) n_lags n_in + n_joints n_quad n_in
 *             multiply-adds (the first frame with pad: up to span times the additions). */
void emgss_ridge_push(emgss_ridge *r, const emgss_real *feat, int clean);

/** The read-outs of the history's newest frame (after a push; O(n_joints), the sums were
 *  formed by the pushes).
 *  @param[out] th  [n_joints] angle read-outs, rad (written when COMPUTED)
 *  @param[out] vel [n_joints] velocity read-outs, rad/s; 0 when cfg->vel == 0 (written when
 *              COMPUTED)
 *  @return EMGSS_RIDGE_* bits; 0 = nothing usable: history not full without pad, off, or a
 *          read-out not finite (th / vel may then hold it). */
unsigned emgss_ridge_read(const emgss_ridge *r, emgss_real *th, emgss_real *vel);

/** 1 when the history holds span real frames (no pad fill left), else 0. */
int emgss_ridge_valid(const emgss_ridge *r);

#ifdef __cplusplus
}
#endif
#endif
