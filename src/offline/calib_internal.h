/* SPDX-License-Identifier: MIT */
/* calib_internal.h: the steps of emgss_calib_run, for calib*.c and their tests (emgss_offline internal). */
#ifndef EMGSS_OFFLINE_CALIB_INTERNAL_H
#define EMGSS_OFFLINE_CALIB_INTERNAL_H

/*
 * emgss_calib_run (calib.c) runs these steps in order over one context (docs/calibration.md):
 *
 *   emgss__calib_features      per trial: front-end features, frame angle, usable frames
 *     emgss__calib_smooth_angle  (zero-phase low-pass and central differences of the angle)
 *   emgss__calib_normalise     feature references / IRL lambdas, normalised and log features
 *   emgss__calib_grid_search   activation and passive-exponent grid, each point by
 *     emgss__calib_fit_dynamics  (the least squares of the dynamics, eq. 14)
 *   emgss__calib_load_gains    per-channel activation gain per kg (load terms)
 *   emgss__calib_store_dynamics the chosen fit into the cfg
 *   emgss__calib_meas          eq. 18 per channel and feature, R from its residuals
 *   emgss__calib_noise         Q from the dynamics and integration residuals
 *   emgss__calib_readouts      the ridge read-outs (angle, velocity, lead candidates)
 *   emgss__calib_init_state    x0, P0, joint limits, rest activations
 *   emgss__calib_select_q / emgss__calib_select_lead  blocked CV of the whole estimator
 *
 * Every step returns an emgss_status and, on failure, names itself and what failed in
 * ctx->rep->why (a static string) and ctx->rep->why_index.
 */

#include "emgss/calib.h"
#include "lsq.h"

#define EMGSS__CALIB_NJ EMGSS_EST_MAX_JOINTS
#define EMGSS__CALIB_NCH EMGSS_EST_MAX_CH
/* Frames at each trial's start left out of every fit (filter and feature transients). */
#define EMGSS__CALIB_WARMUP 20u

/* Allocation of every calib*.c and lsq.c buffer: malloc(n * size) and calloc(n, size), NULL
 * on overflow of n * size. Defined in calib_alloc.c; a test may define both itself (the
 * linker then leaves calib_alloc.o out of the static library) to make allocations fail. */
void *emgss__calib_malloc(size_t n, size_t size);
void *emgss__calib_calloc(size_t n, size_t size);

/* One trial's working data. */
typedef struct emgss__calib_td {
    size_t nf;
    double load;
    emgss_est_feat *feat;   /* [nf] raw features */
    double *th, *thd, *thdd;/* [nf * nj] smoothed angle and derivatives */
    uint8_t *use;           /* [nf] usable for fitting */
    double *z;              /* [nf * nz] normalised measurement features */
    double *e;              /* [nf * n_ch] normalised MAV (activation-dynamics input) */
    double *a;              /* [nf * n_ch] activations at the current grid point */
    double *lz;             /* [nf * nz] log of the normalised features (ridge sensor) */
} emgss__calib_td;

/* Pairs of the model: one per (channel, joint it is assigned to). */
typedef struct emgss__calib_pairs {
    unsigned n;
    unsigned ch[EMGSS_DYN_MAX_PAIRS], joint[EMGSS_DYN_MAX_PAIRS];
} emgss__calib_pairs;

/* One read-out's weights: ridge_w's layout (1 + EMGSS_EST_RIDGE_MAX), then the quadratic
 * weights (ridge_wq's layout, EMGSS_EST_RIDGE_QMAX). */
#define EMGSS__CALIB_RIDGE_QOFF (1u + EMGSS_EST_RIDGE_MAX)
typedef emgss_real emgss__calib_wrow[EMGSS__CALIB_RIDGE_QOFF + EMGSS_EST_RIDGE_QMAX];

/* The read-outs the CV selection needs: those of the 4 folds (trained without quarter f) and
 * the full fits `lead` frames ahead, with their CV variances. */
typedef struct emgss__calib_readout_fits {
    emgss__calib_wrow fold_a[4][EMGSS__CALIB_NJ], fold_v[4][EMGSS__CALIB_NJ];
    emgss__calib_wrow lead_a[EMGSS__CALIB_NJ], lead_v[EMGSS__CALIB_NJ];
    double lead_var_a[EMGSS__CALIB_NJ], lead_var_v[EMGSS__CALIB_NJ];
    unsigned lead, n_lc;    /* lead frames (0: none), lead candidates 1..3 */
    uint8_t skip[4];        /* 1: quarter f left out of the CV (fallback: no training rows) */
    emgss_kread_cfg *fold_k;/* [5] the kernel read-outs of the folds, then of all rows (NULL:
                               none; calib_kread.c) */
} emgss__calib_readout_fits;

/* The whole calibration's state (emgss_calib_run fills it step by step). */
typedef struct emgss__calib_ctx {
    const emgss_est_cfg *base;
    emgss_calib_opts opt;           /* a copy: ridge_lags may be lowered to the capacity */
    const emgss_calib_trial *trials;
    size_t n_trials;
    emgss__calib_td *td;            /* [n_trials] */
    unsigned n_ch, nj, nfe;
    size_t nz;                      /* n_ch * nfe: the eq. 18 measurements */
    size_t fl;                      /* samples per frame: the estimator's frame_len */
    double frame_s;
    double *tmp;                    /* [2 * total frames + 1] quantile scratch */
    size_t n_loads;                 /* distinct loads among the trials */
    double max_load;
    emgss__calib_pairs pm;
    emgss_calib_report *rep;
} emgss__calib_ctx;

/* A step's failure: sets rep->why / why_index (the first failure only) and returns st. */
emgss_status emgss__calib_fail(emgss__calib_ctx *c, emgss_status st, const char *why, long index);
/* Before a fallback retries a failed step: clears rep->why / why_index. */
void emgss__calib_unfail(emgss__calib_ctx *c);
/* A fallback that succeeded: appends note (a static string) to rep->fallback. */
void emgss__calib_note(emgss__calib_ctx *c, const char *note);

/* The least-squares fit of the dynamics: every joint's regressor weights, residual and total
 * sums of squares over n frame pairs; score the sum of rss / tss over the joints fitted. */
typedef struct emgss__calib_dyn_fit {
    double w[EMGSS__CALIB_NJ][EMGSS_LSQ_MAX_P];
    size_t p[EMGSS__CALIB_NJ];
    double rss[EMGSS__CALIB_NJ], tss[EMGSS__CALIB_NJ];
    size_t n;
    double score;
} emgss__calib_dyn_fit;

/* ---- features (calib_prep.c) ---- */
/* q-quantile (nearest rank) of v[0..n), n > 0, sorting a copy in tmp[n]. */
double emgss__calib_quantile(const double *v, size_t n, double q, double *tmp);
/* Feature `which` (EMGSS_EST_F_*) of channel ch, in double. */
double emgss__calib_feat_of(const emgss_est_feat *f, unsigned ch, unsigned which);
/* Smooth (zero-phase 2nd-order Butterworth low-pass at min(fc_hz, 0.45 / frame_s), NaN gaps
 * filled by the previous value) and differentiate (central differences, one-sided at the
 * ends) the frame angle ang[nf * nj]. @return EMGSS_OK; EMGSS_ENUMERIC (a joint without any
 * finite angle); EMGSS_ENOMEM; a status of the filter design or emgss_sosfiltfilt. */
emgss_status emgss__calib_smooth_angle(const double *ang, size_t nf, unsigned nj, double frame_s, double fc_hz,
                                       double *th, double *thd, double *thdd);
/* Per trial: allocate td[t], run the front end (est: a model-free, open-loop estimator of
 * base), the smoothed frame angle and the usable frames; sums the usable frames into
 * ctx->rep->n_frames. */
emgss_status emgss__calib_features(emgss__calib_ctx *c, emgss_est *fe);
/* Feature references (mean trial peak) or IRL lambdas into out; then every trial's z, e, lz. */
emgss_status emgss__calib_normalise(emgss__calib_ctx *c, emgss_est_cfg *out);

/* ---- dynamics (calib_dyn.c) ---- */
/* The muscle-joint pairs of b (one per channel and joint it acts on) into pm, at most
 * EMGSS_EST_MAX_PAIRS. @return the number b has: more than pm->n = refuse the model. */
unsigned emgss__calib_make_pairs(const emgss_est_cfg *b, emgss__calib_pairs *pm);
/* td[t].a for (A, g, d) (ACTIVATION input: the clipped rows). @return EMGSS_OK, EMGSS_ENOMEM,
 * or the activation object's init status. */
emgss_status emgss__calib_activation(const emgss_est_cfg *base, const emgss__calib_td *t, unsigned n_ch, double A,
                                     double g, unsigned d, double *a);
/* Least squares of every joint's acceleration one frame ahead (td[].thdd) on its regressor
 * (a, a th, a th^2, exp(s4 th) per pair; -sin th; -thd if damping; -L sin th, -L thd if
 * load_cols; a times 1 + gam[ch] L if gam) over the usable frame pairs; only >= 0: that joint
 * alone (the others' entries of out are left as they were). acc[nj] accumulators of
 * EMGSS_LSQ_MAX_P columns. @return EMGSS_OK; EMGSS_ESIZE (too many columns); EMGSS_ENUMERIC
 * (fewer than p + 10 rows, a singular fit); EMGSS_ENOMEM. */
emgss_status emgss__calib_fit_dynamics(const emgss__calib_pairs *pm, const emgss__calib_td *td, size_t n_trials,
                                       unsigned n_ch, unsigned nj, double s4, int damping, const double *gam,
                                       int load_cols, int only, emgss_lsq *acc, emgss__calib_dyn_fit *out);
/* The grid over (A, g = g1 = g2, d, s4) with the least dynamics score (ties: the first);
 * leaves td[].a at the chosen point. */
emgss_status emgss__calib_grid_search(emgss__calib_ctx *c, emgss_lsq *acc, emgss__calib_dyn_fit *best,
                                      emgss__calib_dyn_fit *cur, double *A, double *g, unsigned *d, double *s4);
/* Per joint the activation gain per kg, then per channel around it; gam[n_ch] out. */
emgss_status emgss__calib_load_gains(emgss__calib_ctx *c, emgss_lsq *acc, double s4, emgss__calib_dyn_fit *cur,
                                     double *gam);
/* The dynamics step: grid search, load gains, the final fit stored into out. */
emgss_status emgss__calib_dynamics(emgss__calib_ctx *c, emgss_est_cfg *out);

/* ---- measurement and noise (calib_meas.c) ---- */
/* Eq. 18 per channel and feature by least squares into out->channels; R (stride
 * emgss_est_meas_len(out): set out->ridge first) the covariance of the residuals. */
emgss_status emgss__calib_meas(emgss__calib_ctx *c, emgss_est_cfg *out);
/* Eq. 18 and R's eq. 18 block refitted without each CV quarter and the frames within a
 * read-out span of it (calib_ridge.c's rule), so that the CV runs (calib_cv.c) score the
 * measurement model held out like the read-outs. */
typedef struct emgss__calib_meas_cv {
    emgss_real c[4][EMGSS__CALIB_NCH][EMGSS_DYN_MAX_FEAT][EMGSS_DYN_CH_NCOEF]; /* channels[].c of fold f */
    emgss_real R[4][2 * EMGSS__CALIB_NCH][2 * EMGSS__CALIB_NCH];            /* R's eq. 18 block, nz x nz */
    uint8_t ok[4];   /* 0: too few frames or a singular fit: the full fit stands in */
} emgss__calib_meas_cv;
/* The four folds' eq. 18 and R (out: the full fit, its layout). @return EMGSS_OK or
 * EMGSS_ENOMEM (a fold that cannot be fitted takes the full fit, ok[f] = 0). */
emgss_status emgss__calib_meas_folds(emgss__calib_ctx *c, const emgss_est_cfg *out, size_t span,
                                     emgss__calib_meas_cv *mf);
/* Q (diagonal): the acceleration residual variance (rep->dyn_rmse_rad_s2), the velocity and
 * angle integration residuals of the smoothed angle. */
void emgss__calib_noise(const emgss__calib_ctx *c, emgss_est_cfg *out);
/* x0, P0, the joint limits and the rest activations. */
void emgss__calib_init_state(emgss__calib_ctx *c, emgss_est_cfg *out);

/* ---- read-outs (calib_ridge.c) ---- */
/* out->ridge.n_lags, lag_step, vel as the read-out step will fit them (0 lags: none). */
void emgss__calib_readout_layout(emgss__calib_ctx *c, emgss_est_cfg *out);
/* One ridge read-out per joint (nc lead candidates), lambda and nq by blocked 4-fold CV; see
 * calib_ridge.c. @return EMGSS_OK; EMGSS_EINVAL (sizes over capacity); EMGSS_ENUMERIC (no
 * usable row, no finite CV error, a singular final fit); EMGSS_ENOMEM. */
emgss_status emgss__calib_fit_ridge(const emgss_est_cfg *b, const emgss__calib_td *td, size_t n_trials, unsigned nt,
                                    unsigned lags, unsigned step, int vel, unsigned nq, unsigned lead, unsigned nc,
                                    emgss__calib_wrow *w_out, double *var_out, double *lambda_out, unsigned *nq_out,
                                    emgss__calib_wrow (*fold_w)[EMGSS__CALIB_NJ]);
/* The same with relax (the fallback): CV quarters whose training sums hold no row are left out
 * of the lambda and nq choice and their fold read-outs are the full one; skip_out[4] (may be
 * NULL) gets those quarters OR-ed in. relax = 0 is emgss__calib_fit_ridge. */
emgss_status emgss__calib_fit_ridge_ex(const emgss_est_cfg *b, const emgss__calib_td *td, size_t n_trials,
                                       unsigned nt, unsigned lags, unsigned step, int vel, unsigned nq, unsigned lead,
                                       unsigned nc, int relax, emgss__calib_wrow *w_out, double *var_out,
                                       double *lambda_out, unsigned *nq_out,
                                       emgss__calib_wrow (*fold_w)[EMGSS__CALIB_NJ], uint8_t *skip_out);
/* The read-out step (EMGSS model): the angle and velocity read-outs into out (and R's
 * read-out diagonal), the fold and lead read-outs into rf. */
emgss_status emgss__calib_readouts(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits *rf);
/* The kernel angle read-out (calib_kread.c, after the ridge read-outs): its prototypes and
 * spread by the read-out's blocked CV (the same quarters and margins as the ridge fit), kept
 * in place of the ridge angle read-out when its CV error summed over the joints is below the
 * ridge one's: then out->kread (all rows), rf->fold_k (allocated: the 4 folds', then all
 * rows'), R's angle read-out diagonal and var_rad2 from its CV error, no lead candidates
 * (rf->lead 0), the report's kread_k and kread_sigma; else out->kread off.
 * @return EMGSS_OK (also when it is not kept); EMGSS_ENOMEM. */
emgss_status emgss__calib_kread(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits *rf);
void emgss__calib_ridge_put(const emgss_real *src, emgss_real *w, emgss_real *wq);

/* ---- CV selection (calib_cv.c) ---- */
#define EMGSS__CALIB_QSEL_N 5
/* The Q-scale grids without (row 0) and with (row 1) the Hill terms zeroed. */
extern const double emgss__calib_qsel_grid[2][EMGSS__CALIB_QSEL_N];
/* Per joint the (Hill, scale) cell of err[h][qi][j] with the least error over n_h rows
 * (ties: scale 1 with the Hill model, then the first). */
void emgss__calib_pick_q(const double (*err)[EMGSS__CALIB_QSEL_N][EMGSS__CALIB_NJ], unsigned n_h, unsigned nj,
                         unsigned *h_out, unsigned *qi_out);
#define EMGSS__CALIB_MSEL_N 3
/* The scales of R's eq. 18 block scored by the measurement choice ({1, 10, 1e4}). */
extern const double emgss__calib_msel_grid[EMGSS__CALIB_MSEL_N];
/* The candidate h < nc of qerr[h][f] (the squared angle error of CV quarter f, summed over
 * the joints) with the least total over the quarters (ties: the first). */
unsigned emgss__calib_pick_meas(const double (*qerr)[4], unsigned nc);
/* Per joint the lead candidate of err[h][j] (h < nc) with the least error (ties: lead 0). */
void emgss__calib_pick_lead(const double (*err)[EMGSS__CALIB_NJ], unsigned nc, unsigned nj, unsigned *h_out);

/* The causal estimator runs of the blocked CV. */
typedef struct emgss__calib_cv {
    const emgss_calib_trial *trials;
    const emgss__calib_td *td;
    size_t n_trials, nmax, fl, bl, warm;
    emgss_est_cfg *c;
    emgss_est *est;
    emgss_real *buf;
    emgss_est_out *o;
    const uint8_t *skip;    /* [4] quarters not scored (readout_fits.skip), NULL: none */
    const unsigned *jcol;   /* [nj] per joint the column of the fold read-outs (NULL: col) */
    const emgss_kread_cfg *fold_k; /* [4] non-NULL: fold f's kernel read-out replaces the cfg's */
    const emgss__calib_meas_cv *mf; /* non-NULL: fold f's eq. 18 and R block replace the cfg's */
    double meas_scale;      /* with mf: R's eq. 18 block times this (calib_cv.c select_meas) */
    double *qerr;           /* non-NULL: [4] the squared errors per quarter (all joints) added */
    double *rec;            /* non-NULL: (e^2, angle_var) per joint of every scored frame,
                               [rec_n][nj][2] (calib_var.c), at most rec_cap frames */
    unsigned *rec_blk;      /* with rec: [rec_n] the frame's CV block, trial t quarter f: 4 t + f */
    size_t rec_n, rec_cap;
} emgss__calib_cv;

emgss_status emgss__calib_cv_open(emgss__calib_cv *x, const emgss__calib_ctx *c, const emgss_est_cfg *out);
void emgss__calib_cv_free(emgss__calib_cv *x);
/* x->c holds the cfg to score; the fold read-outs of column col replace its read-outs per
 * fold; adds the squared angle errors to err[nj]. @return EMGSS_OK or emgss_est_init's status. */
emgss_status emgss__calib_cv_run(emgss__calib_cv *x, emgss__calib_wrow (*fw_a)[EMGSS__CALIB_NJ],
                                 emgss__calib_wrow (*fw_v)[EMGSS__CALIB_NJ], unsigned col, double *err);
emgss_status emgss__calib_select_q(emgss__calib_cv *x, emgss_est_cfg *out, emgss__calib_readout_fits *rf,
                                   int hill_select, double *scale_out, int *hill_out);
emgss_status emgss__calib_select_meas(emgss__calib_cv *x, emgss_est_cfg *out, emgss__calib_readout_fits *rf,
                                      double *scale_out);
emgss_status emgss__calib_select_lead(emgss__calib_cv *x, emgss_est_cfg *out, emgss__calib_readout_fits *rf,
                                      unsigned *lead_out);
/* ---- the angle sd (calib_var.c) ---- */
/* The (a, b) of v = a P + b minimising the mean Gaussian NLL of the n pairs (e^2, P) at
 * rec[i stride], rec[i stride + 1]. */
void emgss__calib_var_model(const double *rec, size_t n, size_t stride, double *a_out, double *b_out);
/* The c^2 by which (a, b) must be scaled for 95.45 % of the errors of a new CV block to lie
 * inside +-2 sqrt(a P + b) (1 when undefined): the n pairs' errors, frame i of block blk[i]
 * (NULL: one block), each block's level spread as the predictive of a block not among them
 * (calib_var.c); tmp [2 * EMGSS__CALIB_VAR_NODES * n] scratch. */
#define EMGSS__CALIB_VAR_NODES 5u
double emgss__calib_var_cover(const double *rec, size_t n, size_t stride, const unsigned *blk, double a, double b,
                              double *tmp);
/* Step 9: out's var_scale and var_floor_rad2 from one more blocked-CV run of out, joint j with
 * the fold read-outs of column jcol[j]; var_cap_rad2 the training angles' variance. @return EMGSS_OK, EMGSS_ENOMEM or emgss_est_init's. */
emgss_status emgss__calib_var_fit(emgss__calib_cv *x, emgss_est_cfg *out, emgss__calib_readout_fits *rf,
                                  const unsigned *jcol, emgss__calib_ctx *c);

/* The CV step: select_q then select_lead (EMGSS model with read-outs and q_select). */
emgss_status emgss__calib_cv_select(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits *rf);

#endif
