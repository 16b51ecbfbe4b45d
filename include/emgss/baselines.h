/* SPDX-License-Identifier: MIT */
/* baselines.h: the paper's Table IV comparison methods, GRNN, BPNN and NARX-MLP (emgss_offline). */
#ifndef EMGSS_BASELINES_H
#define EMGSS_BASELINES_H

/**
 * @file
 * Three learned regressors of a joint angle from a window of per-frame features, the
 * baselines of Xi et al. 2021, Table IV (docs/evaluation.md, "Table IV baselines"):
 *
 *   input row  r(k) = [ z(k), z(k - s), ..., z(k - (L-1) s) ]        (L = n_lags, s = lag_step)
 *              z = (x - mean) / sd per feature column, training-frame statistics only
 *   GRNN       y(k) = sum_i y_i exp(-|r(k) - r_i|^2 / (2 sigma^2)) / sum_i exp(...)
 *              (Specht 1991: Nadaraya-Watson over the training rows r_i; sigma chosen by
 *              blocked 4-fold CV inside the training frames)
 *   BPNN       y(k) = W2 tanh(W1 r(k) + b1) + b2          (one hidden layer; back-propagation,
 *              Adam on mini-batches, L2 decay, early stopping on an inner validation block)
 *   NARX       the same network with [ r(k), yhat(k - f), ..., yhat(k - F f) ] as input
 *              (F = n_fb, f = fb_step): trained with teacher forcing, then n_dagger rounds
 *              on its own closed-loop outputs over the training frames (DAgger); run CLOSED
 *              LOOP by emgss_bl_predict: it never reads a measured angle of the frames it
 *              predicts, only y0 at the start.
 *
 * Targets are standardised by the training rows' mean and SD. A training row is a frame k
 * with use[k] != 0, k >= (L-1) s, every feature of its window finite and every target finite.
 * Everything is deterministic for a cfg (seed included): a small RNG (splitmix64) lives in
 * the fit call, no global state. Computes in double; allocates (malloc); no stdio.
 */

#include <stddef.h>
#include <stdint.h>

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** At most this many targets (joints). */
#define EMGSS_BL_MAX_Y 4u
/** At most this many inputs per row (window and feedback). */
#define EMGSS_BL_MAX_IN 512u
/** At most this many hidden units. */
#define EMGSS_BL_MAX_HIDDEN 64u
/** The GRNN spread grid's size: sigma = emgss_bl_grnn_sigma[i] sqrt(n_in), standardised units. */
#define EMGSS_BL_GRNN_N_SIGMA 10u
/** The GRNN spread grid (relative to sqrt(n_in), ascending). */
extern const double emgss_bl_grnn_sigma[EMGSS_BL_GRNN_N_SIGMA];

typedef enum emgss_bl_kind {
    EMGSS_BL_GRNN = 0,  /**< general regression neural network (kernel regression) */
    EMGSS_BL_BPNN = 1,  /**< feed-forward network, back-propagation */
    EMGSS_BL_NARX = 2   /**< the same with its own past outputs fed back, closed loop */
} emgss_bl_kind;

/** One sequence (a trial) of frames. */
typedef struct emgss_bl_seq {
    const double *x;      /**< [n_frames * n_x] per-frame features */
    const double *y;      /**< [n_frames * n_y] targets (rad), NaN = unknown; only read by
                               emgss_bl_fit (may be NULL for emgss_bl_predict) */
    const uint8_t *use;   /**< [n_frames] nonzero = may be a training frame; NULL = all */
    size_t n_frames;
} emgss_bl_seq;

/** Hyper-parameters (emgss_bl_cfg_default gives those of docs/evaluation.md). */
typedef struct emgss_bl_cfg {
    emgss_bl_kind kind;
    unsigned n_lags;      /**< L, 1..; L n_x (+ n_fb n_y) <= EMGSS_BL_MAX_IN */
    unsigned lag_step;    /**< s, frames, >= 1 */
    unsigned n_hidden;    /**< BPNN, NARX: 1..EMGSS_BL_MAX_HIDDEN */
    unsigned n_fb;        /**< NARX: output delays F, 1..8 */
    unsigned fb_step;     /**< NARX: frames between delays f, >= 1 */
    unsigned max_epochs;  /**< BPNN, NARX: epochs of each training stage, >= 1 */
    unsigned patience;    /**< early stopping: epochs without a better validation error */
    unsigned batch;       /**< mini-batch rows, >= 1 */
    double lr;            /**< Adam step size, > 0 */
    double l2;            /**< weight decay (added gradient l2 w), >= 0 */
    unsigned n_dagger;    /**< NARX: closed-loop refinement rounds, 0..4 */
    unsigned max_rows;    /**< GRNN: training rows kept (evenly strided), >= 16 */
    double sigma;         /**< GRNN: 0 = choose the spread by blocked CV over the grid; > 0 =
                               this spread (standardised units), no CV */
    uint64_t seed;        /**< initial weights and batch order */
} emgss_bl_cfg;

/** A trained model (fields read-only; free with emgss_bl_free). */
typedef struct emgss_bl_model {
    emgss_bl_cfg cfg;
    unsigned n_x, n_y, n_in;   /**< features per frame, targets, inputs per row */
    size_t span;               /**< (L - 1) s: frames of history a row needs */
    double *xm, *xs;           /**< [n_x] feature standardisation */
    double ym[EMGSS_BL_MAX_Y], ys[EMGSS_BL_MAX_Y]; /**< target standardisation */
    size_t n_rows;             /**< training rows used */
    double sigma;              /**< GRNN: the chosen spread (standardised units) */
    double *tx, *ty;           /**< GRNN: [n_rows * n_in], [n_rows * n_y] the kept rows */
    double *w;                 /**< BPNN, NARX: W1 [H n_in], b1 [H], W2 [n_y H], b2 [n_y] */
    size_t n_w;
    unsigned epochs;           /**< BPNN, NARX: epochs run in total over the stages */
} emgss_bl_model;

/** The documented defaults for kind (seed 1). */
void emgss_bl_cfg_default(emgss_bl_cfg *cfg, emgss_bl_kind kind);

/**
 * Train a model on the training rows of seq[0..n_seq).
 * @param[in] cfg  hyper-parameters (copied)
 * @param[in] seq  [n_seq] sequences, each with x and y
 * @param[in] n_x  features per frame, >= 1; n_y targets, 1..EMGSS_BL_MAX_Y
 * @param[out] m   on EMGSS_OK the model (emgss_bl_free); on failure nothing to free
 * @return EMGSS_OK; EMGSS_EINVAL (a cfg field out of range, NULL arguments, sizes over the
 *         capacities); EMGSS_ENUMERIC (fewer than 20 training rows, a non-finite weight after
 *         training); EMGSS_ENOMEM.
 * Cost: GRNN O(R^2 n_in) for the CV (R = kept rows); BPNN O(epochs R n_in H).
 */
emgss_status emgss_bl_fit(const emgss_bl_cfg *cfg, const emgss_bl_seq *seq, size_t n_seq, unsigned n_x,
                          unsigned n_y, emgss_bl_model *m);

/**
 * Predict frames [lo, hi) of seq (its y is not read). Frames with an incomplete or
 * non-finite window (k < span) get NaN. NARX runs closed loop from lo: its fed-back outputs
 * before lo are y0, inside [lo, hi) its own predictions.
 * @param[in]  y0  [n_y] NARX's start (rad), NULL = the training mean; ignored otherwise
 * @param[out] out [(hi - lo) * n_y] rad
 * @return EMGSS_OK; EMGSS_EINVAL (NULL, lo > hi or hi > n_frames); EMGSS_ENOMEM (NARX).
 */
emgss_status emgss_bl_predict(const emgss_bl_model *m, const emgss_bl_seq *seq, size_t lo, size_t hi,
                              const double *y0, double *out);

/** Free what emgss_bl_fit allocated (safe on a zeroed or freed model). */
void emgss_bl_free(emgss_bl_model *m);

#ifdef __cplusplus
}
#endif
#endif
