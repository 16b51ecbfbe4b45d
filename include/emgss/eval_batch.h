/* SPDX-License-Identifier: MIT */
/* eval_batch.h: the evaluation protocol over many units (subjects or trials), each on its own (emgss_offline). */
#ifndef EMGSS_EVAL_BATCH_H
#define EMGSS_EVAL_BATCH_H

/**
 * @file
 * A study evaluates each unit (a subject: its trials pooled into one calibration; or a single
 * trial) on its own with emgss_eval_run (eval.h), then summarises across units:
 *
 * - a unit's score of a method and joint is the mean of its trials' RMSE and of their CC
 *   (for a one-trial unit: that trial's score, unchanged);
 * - the summary is the mean and sample SD of the units' scores over the units where the
 *   method ran and scored (SD NaN for fewer than 2 units: there is no spread to report).
 *
 * A unit whose evaluation fails is kept with its status; it has no scores and is left out of
 * the summary (n counts the units summarised), the others run as usual.
 *
 * Pooling check (emgss_eval_angle_range, emgss_eval_ranges_disagree): trials pooled into one
 * calibration should measure the same angle the same way. A trial's range of a joint is the
 * EMGSS_EVAL_RANGE_PCT-th to (100 - EMGSS_EVAL_RANGE_PCT)-th percentile of its finite angle
 * samples; two ranges disagree when they overlap by less than EMGSS_EVAL_RANGE_OVERLAP of the
 * narrower one (different zeros or signs: the 10 UCI subjects' knee ranges run from -128..-5 to
 * 5..117 deg). Angles in radians. Allocates with malloc; no stdio; deterministic.
 */

#include <stddef.h>

#include "emgss/eval.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Percentile (each side) of a trial's angle range in the pooling check. */
#define EMGSS_EVAL_RANGE_PCT 5
/** Two ranges disagree when they overlap by less than this share of the narrower one. */
#define EMGSS_EVAL_RANGE_OVERLAP 0.5

/** One unit: its trials, evaluated together (pooled calibration), with its configuration. */
typedef struct emgss_eval_unit {
    const emgss_est_cfg *base;        /**< as for emgss_eval_run */
    const emgss_eval_trial *trials;   /**< [n_trials] */
    size_t n_trials;
} emgss_eval_unit;

/** Across units, one method and joint: mean and sample SD of the units' scores. */
typedef struct emgss_eval_summary {
    double rmse_mean_rad, rmse_sd_rad; /**< NaN when n == 0; SD NaN when n < 2 */
    double cc_mean, cc_sd;             /**< over the units with a finite CC (n_cc of them) */
    size_t n, n_cc;                    /**< units summarised */
} emgss_eval_summary;

/** Called after each unit: done units of n_units (the unit's status), user as given. */
typedef void (*emgss_eval_progress_fn)(void *user, size_t done, size_t n_units, emgss_status unit_status);

typedef struct emgss_eval_batch {
    size_t n_units;
    unsigned n_joints;                 /**< the first unit's */
    emgss_eval_result *unit;           /**< [n_units] emgss_eval_run's result (where it failed: nothing
                                            allocated, failed_fold / failed_method as it set them) */
    emgss_status *status;              /**< [n_units] emgss_eval_run's status */
    size_t n_failed;                   /**< units whose status is not EMGSS_OK */
    int ran[EMGSS_EVAL_N_METHODS];     /**< 1: the method ran in some unit */
    double *rmse_rad;                  /**< [(u * EMGSS_EVAL_N_METHODS + m) * n_joints + j]: unit u's
                                            score (NaN where the method did not run or the unit failed) */
    double *cc;                        /**< the same for CC */
    emgss_eval_summary summary[EMGSS_EVAL_N_METHODS][EMGSS_EST_MAX_JOINTS];
} emgss_eval_batch;

/**
 * Evaluate every unit on its own (emgss_eval_run with opt) and summarise across units.
 * @param opt       as for emgss_eval_run; its progress hook, when set, is called within each
 *                  unit's run (done counting from 1 again in each unit)
 * @param progress  NULL, or called after each unit (for a progress display)
 * @param[out] out  filled on EMGSS_OK (free with emgss_eval_batch_free); on failure nothing to free
 * @return EMGSS_OK (at least one unit evaluated); EMGSS_EINVAL (no unit, a NULL pointer, units
 *         with different n_joints); EMGSS_ENOMEM (anywhere; the units' runs included); the
 *         first unit's status when every unit failed.
 */
emgss_status emgss_eval_batch_run(const emgss_eval_unit *units, size_t n_units, const emgss_eval_opts *opt,
                                  emgss_eval_progress_fn progress, void *user, emgss_eval_batch *out);

/** Free what emgss_eval_batch_run allocated (safe on a zeroed or freed batch). */
void emgss_eval_batch_free(emgss_eval_batch *b);

/** The pooling check's range of one joint of a trial (n_joints: angle_rad's stride): the
 *  EMGSS_EVAL_RANGE_PCT-th and (100 - EMGSS_EVAL_RANGE_PCT)-th percentiles (nearest rank below,
 *  sorted[floor(p (n - 1))]) of its finite angle samples, in rad; both NaN when there is none.
 *  @return EMGSS_OK; EMGSS_EINVAL (a NULL pointer, joint >= n_joints); EMGSS_ENOMEM. */
emgss_status emgss_eval_angle_range(const emgss_eval_trial *t, unsigned n_joints, unsigned joint, double *lo_rad,
                                    double *hi_rad);

/** 1 when the ranges [lo_a, hi_a] and [lo_b, hi_b] overlap by less than EMGSS_EVAL_RANGE_OVERLAP
 *  of the narrower one (or are disjoint), else 0 (also when a bound is NaN: nothing to compare). */
int emgss_eval_ranges_disagree(double lo_a, double hi_a, double lo_b, double hi_b);

#ifdef __cplusplus
}
#endif
#endif
