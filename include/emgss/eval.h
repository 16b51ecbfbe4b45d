/* SPDX-License-Identifier: MIT */
/* eval.h: the k-fold evaluation protocol behind every headline figure (emgss_offline). */
#ifndef EMGSS_EVAL_H
#define EMGSS_EVAL_H

/**
 * @file
 * K-fold cross-validation of the estimator and its baselines on in-memory trials
 * (docs/evaluation.md); `emgss evaluate` is a thin wrapper around emgss_eval_run.
 *
 * Folds (emgss_eval_fold_bounds): with EMGSS_EVAL_SPLIT_BLOCKS fold f tests frames
 * [f n / K, (f + 1) n / K) of every trial of n frames; with EMGSS_EVAL_SPLIT_TRIALS fold f
 * tests trial i whole when i mod K == f (K is lowered to the number of trials). Every frame is
 * tested in exactly one fold.
 *
 * Guards (emgss_eval_train_mask): for a test block [lo, hi) its fold's calibration sees the
 * trial's angle with the block set to NaN, and uses no frame in [lo - before, hi + after):
 *     before = EMGSS_EVAL_SMOOTH_GUARD (the zero-phase angle smoothing's reach),
 *     after  = H + EMGSS_EVAL_SMOOTH_GUARD, with the feature history
 *     H = (ridge_lags - 1) ridge_lag_step + ceil(wc_window / frame_len) + EMGSS_EVAL_DELAY_GUARD
 * (calib.h's default EMGSS read-out), so no training frame's features overlap the block.
 * A trial with fewer than 2 s of training frames in a fold is left out of that fold's
 * calibration (its frames still count for the mean baseline).
 *
 * Each test block runs the whole trial through the estimator causally (the EMG before the
 * block is input, not a label) and restarts the state at the block's first frame, from the
 * prior x0 (EMGSS_EVAL_INIT_PRIOR) or with the angle set to the measured frame angle and the
 * velocity and acceleration to 0 (EMGSS_EVAL_INIT_MEASURED).
 *
 * The Table IV baselines (baselines.h: grnn, bpnn, narx) train on the same trials and frames
 * as the calibrations (the training mask, and no frame the front end flags flat, saturated or
 * non-finite), on the front end's per-frame log RMS, WC and MAV (raw input; the log of |row|
 * for frame-rate input), standardised with the fold's training statistics; their seed is
 * 1 + fold. NARX runs closed loop through each test block from the prior (the training mean
 * angle, as x0) or the measured angle of its first frame (EMGSS_EVAL_INIT_MEASURED).
 *
 * Scoring (emgss_eval_score_of): the estimate of every frame against the frame-mean measured
 * angle (emgss_calib_frame_angle); the first skip_start frames of a trial (the read-out's
 * history not yet full) and frames without a finite estimate or angle are not scored. RMSE
 * and Pearson CC per trial and joint over the test frames of all folds.
 *
 * Angles are in radians throughout (callers convert for display). Allocates with malloc;
 * no stdio; deterministic.
 */

#include <stddef.h>
#include <stdint.h>

#include "emgss/calib.h"
#include "emgss/estimator.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Frames left out of training on each side of a test block for the angle smoothing (0.25 s
 *  at 10 ms frames: the 8 Hz zero-phase low-pass of calibration reaches no further). */
#define EMGSS_EVAL_SMOOTH_GUARD 25u
/** Frames of activation delay in the feature-history guard (>= calibration's largest, 4). */
#define EMGSS_EVAL_DELAY_GUARD 8u
/** Extra frames, beyond the read-out's span and the WC window, not scored at a trial's start. */
#define EMGSS_EVAL_SKIP_EXTRA 20u
/** The ridge baseline's history: RIDGE_LAGS lags RIDGE_STEP frames apart (the last 200 ms at
 *  10 ms frames), linear, of the current angle. */
#define EMGSS_EVAL_RIDGE_LAGS 10u
#define EMGSS_EVAL_RIDGE_STEP 2u

typedef enum emgss_eval_split {
    EMGSS_EVAL_SPLIT_BLOCKS = 0, /**< contiguous blocks of every trial */
    EMGSS_EVAL_SPLIT_TRIALS = 1  /**< whole trials held out */
} emgss_eval_split;

typedef enum emgss_eval_init {
    EMGSS_EVAL_INIT_PRIOR = 0,    /**< each test block starts from the training prior x0 */
    EMGSS_EVAL_INIT_MEASURED = 1  /**< ... from the measured angle of its first frame */
} emgss_eval_init;

/** The methods compared, in output order. */
typedef enum emgss_eval_method {
    EMGSS_EVAL_MEAN = 0,  /**< the training frames' mean angle */
    EMGSS_EVAL_HMM,       /**< the paper's model run open loop (no measurement update) */
    EMGSS_EVAL_UKF,       /**< the paper's model + UKF, no IRL */
    EMGSS_EVAL_UKF_IRL,   /**< the same with IRL (only when the trials' loads differ) */
    EMGSS_EVAL_RIDGE,     /**< ridge regression of the last 200 ms of log-features */
    EMGSS_EVAL_EMGSS,     /**< emgss's model (calib.h EMGSS defaults) */
    EMGSS_EVAL_GRNN,      /**< Table IV baseline: GRNN (baselines.h), when opts.baselines */
    EMGSS_EVAL_BPNN,      /**< Table IV baseline: BPNN, when opts.baselines */
    EMGSS_EVAL_NARX,      /**< Table IV baseline: NARX-MLP run closed loop, when opts.baselines */
    EMGSS_EVAL_N_METHODS
} emgss_eval_method;

/** One trial: n_ch, n_joints and fs_hz are those of the base configuration. */
typedef struct emgss_eval_trial {
    const emgss_real *emg;     /**< [n_samples * n_ch] raw (or frame rows), interleaved */
    size_t n_samples;          /**< rows of emg */
    const double *angle_rad;   /**< [n_samples * n_joints] measured angle; NaN = missing */
    double load_kg;            /**< external load, >= 0 */
} emgss_eval_trial;

/**
 * A progress hook: called by emgss_eval_run after each step, one calibrated method (ran[m]) in
 * one fold, whether it ran or failed there: done = 1, 2, ..., n_steps (each once, increasing),
 * n_steps = the folds used times the methods run (the same in every call), fold (0-based) and
 * method the step just done. user is emgss_eval_opts.progress_user. For a display only: the
 * run does not depend on it (the result is the same, bit for bit, with or without a hook). Not
 * called when the run stops early (out of memory, arguments refused).
 */
typedef void (*emgss_eval_step_fn)(void *user, size_t done, size_t n_steps, unsigned fold, emgss_eval_method method);

typedef struct emgss_eval_opts {
    unsigned n_folds;          /**< K, 2..100 (default 5) */
    emgss_eval_split split;    /**< default EMGSS_EVAL_SPLIT_BLOCKS */
    emgss_eval_init init;      /**< default EMGSS_EVAL_INIT_PRIOR */
    int irl;                   /**< IRL of the ridge and emgss methods: -1 auto, 0 off, 1 on */
    int baselines;             /**< 1 (default): also the Table IV baselines grnn, bpnn, narx;
                                    0: not run (ran[] 0, no estimate) */
    emgss_eval_step_fn progress; /**< NULL (default): none; else called after each fold's method */
    void *progress_user;       /**< passed to progress, not touched by the run */
} emgss_eval_opts;

/** The guard and start-skip lengths of a protocol, in frames. */
typedef struct emgss_eval_guard {
    size_t before;     /**< training frames left out before a test block */
    size_t after;      /**< ... after it */
    size_t skip_start; /**< frames not scored at the start of each trial */
} emgss_eval_guard;

/** RMSE (rad) and Pearson CC over n scored frames (NaN when n < 2; CC NaN for a constant);
 *  for a method with a per-frame variance (emgss_eval_var_score_of) the calibration of its sd
 *  over the n_var scored frames that have one (all NaN, n_var 0, for the others). */
typedef struct emgss_eval_score {
    double rmse_rad, cc;
    size_t n;
    double coverage_1sd;       /**< share (0..1) of frames with |estimate - measured| <= sd */
    double coverage_2sd;       /**< ... <= 2 sd */
    double rms_sd_rad;         /**< sqrt(mean variance), rad */
    double nll;                /**< mean Gaussian negative log-likelihood per frame, of the
                                    measured angle in rad: 0.5 ln(2 pi var) + 0.5 e^2 / var */
    size_t n_var;              /**< frames of the four above */
} emgss_eval_score;

/** Per trial. Arrays are [n_frames * n_joints] unless said; NaN where there is nothing. */
typedef struct emgss_eval_trial_result {
    size_t n_frames;                          /**< n_samples / frame_len */
    double *angle_rad;                        /**< the reference: frame-mean measured angle */
    uint8_t *scored;                          /**< [n_frames] 1 = at or after skip_start */
    double *pred_rad[EMGSS_EVAL_N_METHODS];   /**< every method's estimate in its test frames */
    double *sensor_rad;                       /**< emgss's own fused ridge read-out */
    double *var_rad2[EMGSS_EVAL_N_METHODS];   /**< the estimate's per-frame angle variance
                                                   (emgss_est_out.angle_var, rad^2) of the
                                                   methods that have one (ukf, ukf_irl, emgss;
                                                   emgss_eval_has_var), else NULL */
    emgss_eval_score score[EMGSS_EVAL_N_METHODS][EMGSS_EST_MAX_JOINTS];
} emgss_eval_trial_result;

/** What became of one method's calibration and run in one fold. */
typedef struct emgss_eval_fold_info {
    emgss_status status;       /**< EMGSS_OK: calibrated and run; else why the method has no
                                    estimate in this fold's test blocks (they stay NaN) */
    const char *why;           /**< on failure: the calibration report's why (calib.h: the step
                                    and what failed), or a static string of the protocol's own
                                    ("no trial with 2 s of training frames", "the run of the
                                    calibrated cfg failed", "hmm: ukf's calibration failed"); NULL
                                    when it ran */
    long why_index;            /**< the report's why_index (-1: none) */
    unsigned n_fallback;       /**< the calibration's fallbacks (calib.h emgss_calib_report) */
    const char *fallback[EMGSS_CALIB_MAX_FALLBACK];
} emgss_eval_fold_info;

typedef struct emgss_eval_result {
    size_t n_trials;
    unsigned n_joints;
    unsigned n_folds;          /**< K used (split trials: at most n_trials) */
    emgss_eval_split split;
    emgss_eval_init init;
    int loads_differ;          /**< the trials' loads differ (> 1e-9 kg): ukf_irl is run */
    int ran[EMGSS_EVAL_N_METHODS]; /**< 1: the method was run and scored */
    size_t frame_len;          /**< samples per frame (the estimator's est.frame_len) */
    emgss_eval_guard guard;
    double *train_range_rad;   /**< [n_folds * n_joints * 2]: per fold and joint the min and max
                                    of the angle of the frames its mean baseline trained on */
    emgss_eval_trial_result *trial; /**< [n_trials] */
    unsigned failed_fold;      /**< the first fold (1-based) in which a method failed (on EMGSS_OK
                                    too: that fold's blocks are then not scored for it), else 0 */
    emgss_eval_method failed_method; /**< ... and the method whose calibration or run failed */
    unsigned n_failed;         /**< (fold, method) pairs that failed (fold_info status != OK) */
    emgss_eval_fold_info *fold_info; /**< [n_folds * EMGSS_EVAL_N_METHODS], [f * N_METHODS + m]:
                                    per fold and method run (ran[m]) its status, why, fallbacks */
} emgss_eval_result;

/** --blocks: emgss's error in one test block [first, first + len) of a trial in one fold. */
typedef struct emgss_eval_block {
    size_t first, len;         /**< len 0: the trial is not tested in that fold */
    size_t n;                  /**< scored frames */
    double rmse_rad, bias_rad; /**< of emgss's estimate (bias = mean of estimate - measured) */
    double lo_rad, hi_rad;     /**< the measured angle's range over the scored frames */
    double train_lo_rad, train_hi_rad; /**< the fold's training range (train_range_rad) */
    double outside;            /**< share of scored frames outside the training range */
    double sensor_rmse_rad;    /**< RMSE of emgss's ridge read-out (sensor_rad) */
} emgss_eval_block;

/** Defaults: 5 folds, blocks, prior, IRL auto, baselines on, no progress hook. */
void emgss_eval_opts_default(emgss_eval_opts *opt);

/** The method's name as printed ("mean", "hmm", "ukf", "ukf_irl", "ridge", "emgss", "grnn",
 *  "bpnn", "narx"); "?" when m is out of range. */
const char *emgss_eval_method_name(emgss_eval_method m);

/** The guards for base (frame_len from emgss_eval_frame_len). */
emgss_eval_guard emgss_eval_guard_of(const emgss_est_cfg *base, size_t frame_len);

/** The estimator's samples per frame for cfg (emgss_est_frame_len, estimator.h: the one rule).
 *  @return EMGSS_OK; EMGSS_EINVAL (frame_len NULL, or a structure emgss_est_buf_len refuses,
 *          e.g. fs_hz frame_s not a whole number of samples). */
emgss_status emgss_eval_frame_len(const emgss_est_cfg *cfg, size_t *frame_len);

/** The test block [*lo, *hi) of trial `trial` (of n_frames frames) in fold `fold` (< n_folds);
 *  an empty block (*lo == *hi == n_frames) when the trial is not tested in that fold. */
void emgss_eval_fold_bounds(emgss_eval_split split, unsigned n_folds, size_t trial, unsigned fold,
                            size_t n_frames, size_t *lo, size_t *hi);

/** The training mask of a trial for its test block [lo, hi): use[k] = 0 for k in
 *  [lo - guard->before, hi + guard->after), 1 elsewhere; all 1 when lo == hi.
 *  @param[out] use [n_frames] */
void emgss_eval_train_mask(size_t n_frames, size_t lo, size_t hi, const emgss_eval_guard *guard, uint8_t *use);

/** Running sums of one joint's scores, for a stream that keeps no per-frame arrays (`emgss
 *  estimate` on an hour of data): zero it, emgss_eval_score_add every scored frame,
 *  emgss_eval_score_done. The same figures, bit for bit, as emgss_eval_score_of over the same
 *  frames in the same order (which is built on it). */
typedef struct emgss_eval_score_acc {
    double se, sp, sr, spp, srr, spr;
    size_t n;
} emgss_eval_score_acc;

/** Add one frame: pred and ref in any one unit; skipped unless both are finite. */
void emgss_eval_score_add(emgss_eval_score_acc *acc, double pred, double ref);

/** RMSE and CC of the frames added (NaN when fewer than 2; CC NaN for a constant); the
 *  variance fields of the score NaN (n_var 0). */
emgss_eval_score emgss_eval_score_done(const emgss_eval_score_acc *acc);

/** Score one joint of a trial: pred and ref are [n_frames * n_joints]; frames with scored[k]
 *  == 0 or a non-finite pred or ref are skipped. */
emgss_eval_score emgss_eval_score_of(const double *pred, const double *ref, const uint8_t *scored, size_t n_frames,
                                     unsigned n_joints, unsigned joint);

/** Add the variance scores of one joint to *s (its coverage_1sd .. n_var): over the frames
 *  emgss_eval_score_of scores that also have a finite variance var[k * n_joints + joint] >= 0
 *  (rad^2; var NULL: none); a frame of variance 0 is inside only when its error is 0 and makes
 *  nll infinite. All four NaN and n_var 0 when no frame has a variance. */
void emgss_eval_var_score_of(const double *pred, const double *var, const double *ref, const uint8_t *scored,
                             size_t n_frames, unsigned n_joints, unsigned joint, emgss_eval_score *s);

/** 1 when method m reports a per-frame variance (ukf, ukf_irl, emgss), else 0. */
int emgss_eval_has_var(emgss_eval_method m);

/** Mean and sample SD of the finite values of v[n] (mean NaN when none; SD 0 for fewer than 2). */
void emgss_eval_mean_sd(const double *v, size_t n, double *mean, double *sd);

/**
 * Run the protocol: per fold, the training masks, the mean baseline, the calibrations
 * (emgss_calib_run: the paper's model for ukf and hmm, with IRL for ukf_irl, the linear ridge
 * for ridge, the EMGSS defaults for emgss) and the estimator over every tested trial; then the
 * scores. base as for emgss_calib_run (preprocessing, n_joints, channel-to-joint map).
 * A method whose calibration or run fails in a fold (or a fold without any trial with 2 s of
 * training frames) loses only that fold: its estimates there stay NaN, the failure is in
 * fold_info (with the calibration's why), n_failed and failed_fold / failed_method, and the
 * other folds and methods are scored as usual.
 * @param[out] res  filled on EMGSS_OK; when every calibrated method failed in every fold, its
 *                  fold_info, failed_fold and failed_method say why (no scores); always free
 *                  with emgss_eval_free (safe after any return).
 * @return EMGSS_OK (some fold of some calibrated method ran); EMGSS_EINVAL (no trial, a NULL
 *         emg or angle_rad, n_folds outside 2..100, split trials with fewer than 2 trials, base
 *         rejected by the estimator); EMGSS_ENOMEM (anywhere, calibrations included); the first
 *         fold's failure status (EMGSS_EINVAL, EMGSS_ENUMERIC, ...) when every calibrated
 *         method failed in every fold.
 */
emgss_status emgss_eval_run(const emgss_est_cfg *base, const emgss_eval_opts *opt, const emgss_eval_trial *trials,
                            size_t n_trials, emgss_eval_result *res);

/** Free what emgss_eval_run allocated (safe on a zeroed or freed result). */
void emgss_eval_free(emgss_eval_result *res);

/** Per-block statistics of emgss's estimate for trial, fold (< n_folds) and joint; a block of
 *  len 0 when the trial is not tested in that fold. @return EMGSS_OK; EMGSS_EINVAL (an index
 *  out of range). */
emgss_status emgss_eval_block_of(const emgss_eval_result *res, size_t trial, unsigned fold, unsigned joint,
                                 emgss_eval_block *out);

/** The sample SD (rad) of a trial's scored, finite measured angle (NaN for fewer than 2). */
double emgss_eval_angle_sd(const emgss_eval_result *res, size_t trial, unsigned joint);

#ifdef __cplusplus
}
#endif
#endif
