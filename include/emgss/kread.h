/* SPDX-License-Identifier: MIT */
/* kread.h: the kernel angle read-out (a reduced GRNN over K prototypes) of the estimator. */
#ifndef EMGSS_KREAD_H
#define EMGSS_KREAD_H

/**
 * @file
 * A kernel read-out maps a history of per-frame log-features to a joint angle by
 * Nadaraya-Watson regression over n_k prototypes (a general regression network reduced to K
 * centres):
 *
 *   d_k     = sum_i wt_i (x_i - c[k][i])^2,     x_i = log(max(feature(lag), 1e-6))
 *   theta_j = sum_k exp(b_k - d_k) y[k][j] / sum_k exp(b_k - d_k)
 *
 * with i over (lag l = 0..n_lags-1 at lag_step frames, feature), lag-major, lag 0 the newest
 * frame (the ridge read-out's layout, ridge.h). wt_i folds the features' standardisation and
 * the kernel's spread (wt_i = 1 / (2 sigma^2 sd_i^2)), b_k is the log of the number of
 * training rows the prototype stands for. The estimator fuses it in place of the ridge angle
 * read-out, as the same measurement of theta_j with the same R entry (estimator.h).
 * Calibration fits the prototypes (calib.h: the read-out's blocked CV keeps the kernel or the
 * ridge angle read-out).
 *
 * The object keeps a ring of span = (n_lags - 1) lag_step + 1 frames of log-features in a
 * caller buffer (EMGSS_KREAD_BUF_LEN), the number of frames pushed and of consecutive clean
 * frames (both capped at span), like the ridge read-out. Cost per frame: n_in logs, n_k dim
 * multiply-adds (dim = n_lags n_in), n_k exps; no heap, no double.
 */

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* EMGSS_KREAD_MAX_K: at most this many prototypes; EMGSS_KREAD_MAX_DIM: at most this many
 * inputs (lags x channels x features). Build capacities (emgss_config.h; host default 64
 * each; 0 = no kernel read-out: the cfg then carries one unused slot). */
/** Prototype rows in the cfg (at least 1, so the arrays are valid C). */
#define EMGSS_KREAD_K_LEN (EMGSS_KREAD_MAX_K ? EMGSS_KREAD_MAX_K : 1u)
/** Input entries in the cfg (at least 1). */
#define EMGSS_KREAD_DIM_LEN (EMGSS_KREAD_MAX_DIM ? EMGSS_KREAD_MAX_DIM : 1u)

/** The kernel read-out's parameters. Plain data: it can be written as a C initialiser. */
typedef struct emgss_kread_cfg {
    uint8_t n_k;        /**< prototypes, 0 = off (then nothing else is read) */
    uint8_t n_lags;     /**< lags of the input, >= 1 when n_k > 0 */
    uint8_t lag_step;   /**< frames between lags (>= 1 when n_lags > 1) */
    emgss_real wt[EMGSS_KREAD_DIM_LEN];    /**< per-input weight, 1/(log-feature)^2, >= 0 */
    emgss_real c[EMGSS_KREAD_K_LEN][EMGSS_KREAD_DIM_LEN]; /**< prototypes, log-feature units */
    emgss_real b[EMGSS_KREAD_K_LEN];       /**< log prior weight of each prototype */
    emgss_real y[EMGSS_KREAD_K_LEN][EMGSS_MAX_JOINTS]; /**< angle of each prototype, rad */
} emgss_kread_cfg;

/** Frames the history spans: (n_lags - 1) lag_step + 1 (lag_step 0 counts as 1); 0 when off. */
#define EMGSS_KREAD_SPAN(n_k, n_lags, lag_step)                                                  \
    (((n_k) && (n_lags)) ? ((size_t)(n_lags) - 1u) * ((lag_step) ? (size_t)(lag_step) : 1u) + 1u \
                         : (size_t)0)
/** Buffer length in elements: span frames of n_in log-features; 0 when off. */
#define EMGSS_KREAD_BUF_LEN(n_k, n_lags, lag_step, n_in) \
    (EMGSS_KREAD_SPAN(n_k, n_lags, lag_step) * (size_t)(n_in))

/** Result bits of emgss_kread_read (the ridge read-out's meaning, ridge.h). */
#define EMGSS_KREAD_COMPUTED 0x1u /**< th written */
#define EMGSS_KREAD_VALID 0x2u /**< computed from a history of real frames only, finite */
#define EMGSS_KREAD_FUSE  0x4u /**< computed, finite, and the last span frames were clean */

/** The kernel read-out's history (fields private). A struct copy shares the caller buffer. */
typedef struct emgss_kread {
    const emgss_kread_cfg *cfg; /* borrowed */
    emgss_real *ring;           /* caller buffer: span frames x n_in log-features */
    size_t n_in, span, step, pos, filled, clean;
    uint8_t n_joints, pad;
} emgss_kread;

/** Which cfg field emgss_kread_check refused (static strings). */
typedef struct emgss_kread_error {
    const char *field;   /**< e.g. "kread.n_k", "kread.c"; NULL when OK */
    int index;           /**< prototype or -1 */
    int entry;           /**< entry within the row, or -1 */
} emgss_kread_error;

/** Validate cfg for n_joints joints and n_in features per frame.
 *  @return EMGSS_OK (also when n_k == 0: nothing else is read); EMGSS_EINVAL (n_k >
 *          EMGSS_KREAD_MAX_K, n_lags 0, n_lags n_in > EMGSS_KREAD_MAX_DIM, add not 0/1,
 *          n_joints 0 or > EMGSS_MAX_JOINTS, n_in 0); EMGSS_ENUMERIC (a weight wt that is
 *          negative or not finite, a prototype c, b or y entry that is not finite). */
emgss_status emgss_kread_check(const emgss_kread_cfg *cfg, size_t n_joints, size_t n_in, emgss_kread_error *err);

/** Buffer length in elements (EMGSS_KREAD_BUF_LEN); 0 when cfg is NULL or off. */
size_t emgss_kread_buf_len(const emgss_kread_cfg *cfg, size_t n_in);

/** Validate, borrow cfg (it must outlive k) and buf, and reset.
 *  @param[in] buf [buf_len] >= emgss_kread_buf_len(cfg, n_in) elements (NULL when that is 0).
 *  @param pad 1: the first frame after init/reset fills the whole history (as ridge.pad).
 *  @return EMGSS_OK; emgss_kread_check's codes; EMGSS_ESIZE (buf NULL or too short). */
emgss_status emgss_kread_init(emgss_kread *k, const emgss_kread_cfg *cfg, size_t n_joints, size_t n_in, int pad,
                              emgss_real *buf, size_t buf_len);

/** Back to just-initialised: empty history, no clean frames. */
void emgss_kread_reset(emgss_kread *k);

/** Push one frame of features (the ridge read-out's input: the estimator's normalised
 *  measurement features, [n_in]); clean 0 restarts the clean count. Cost: n_in logs. */
void emgss_kread_push(emgss_kread *k, const emgss_real *feat, int clean);

/** The kernel read-out of the newest frame.
 *  @param[out] th [n_joints] angle read-outs, rad, written when a bit is set.
 *  @return EMGSS_KREAD_* bits; 0 = off, history not full (without pad), or not finite.
 *  Cost: n_k n_lags n_in multiply-adds and n_k exps. */
unsigned emgss_kread_read(const emgss_kread *k, emgss_real *th);

#ifdef __cplusplus
}
#endif
#endif
