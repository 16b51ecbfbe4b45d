/* SPDX-License-Identifier: MIT */
/* ukf.h: additive-noise unscented Kalman filter with scaled sigma points. */
#ifndef EMGSS_UKF_H
#define EMGSS_UKF_H

/**
 * @file
 * Additive-noise UKF with scaled sigma points (Julier 2002; Wan & van der Merwe 2000), the
 * algorithm of filterpy's UnscentedKalmanFilter + MerweScaledSigmaPoints.
 *
 *   lambda = alpha^2 (n + kappa) - n,  gamma = sqrt(n + lambda)
 *   Wm_0 = lambda/(n + lambda),  Wc_0 = Wm_0 + 1 - alpha^2 + beta,  Wm_i = Wc_i = 1/(2(n + lambda))
 *   sigma points of (x, P), L = chol(P) lower:  X_0 = x,  X_i = x + gamma L[:,i-1],
 *                                               X_{n+i} = x - gamma L[:,i-1],  i = 1..n
 *   predict:  Y_i = f(X_i, u, dt);  x- = sum Wm_i Y_i;  P- = sum Wc_i (Y_i - x-)(..)^T + Q
 *   update:   X_i = sigma points of (x-, P-)  (re-drawn, as filterpy; see EMGSS_UKF_SIGMA_REUSE)
 *             Z_i = h(X_i);  zp = sum Wm_i Z_i;  S = sum Wc_i (Z_i - zp)(..)^T + R
 *             Pxz = sum Wc_i (X_i - x-)(Z_i - zp)^T;  y = z - zp
 *             K = Pxz S^-1;  x+ = x- + K y;  P+ = P- - K S K^T;  NIS = y^T S^-1 y
 * S^-1 is never formed: with S = Ls Ls^T (Cholesky), W = Pxz Ls^-T and v = Ls^-1 y give
 * K y = W v, K S K^T = W W^T and NIS = v^T v.
 *
 * Conventions: state x[n], measurement z[m], n <= EMGSS_UKF_MAX_N, m <= EMGSS_UKF_MAX_M
 * (emgss_config.h). Matrices are row-major and compact: P, Q are n*n, R is m*m, element (i, j)
 * at [i*n + j] resp. [i*m + j]. Covariances must be symmetric; only their lower triangle
 * (i >= j) is read. P is exactly symmetric after every step. Sigma-point arrays hold one point
 * per row (row 0 = mean, 1..n = "+", n+1..2n = "-"), rows of n (or m_used) elements.
 *
 * Failure is transactional: a predict or update that fails (callback failure, non-finite
 * measurement/innovation/result, a covariance that is not positive definite) leaves x, P, nis
 * and m_used exactly as they were and returns a status. Every P the filter accepts has passed
 * a Cholesky factorisation, which is kept for the next step (no redundant factorisation).
 *
 * Memory: everything lives inside emgss_ukf (fixed capacity, no heap, no borrowed buffers), so
 * a struct copy is a complete, independent copy of the filter. Not thread-safe per object.
 * See docs/ukf.md for the algorithm, cost per step and reference cases.
 *
 * Floating point: the golden tests match filterpy bit for bit (double) because every sum and
 * product here is evaluated in the written order with FP contraction off: the library is built
 * with -ffp-contract=off (CMake pins it for gcc and clang; a build that fuses a*b + c into an
 * FMA still works but differs from filterpy in the last bits). Never -ffast-math.
 */

#include <stddef.h>
#include <stdint.h>
#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Row length of the update's internal [W^T | v] array: n + 1 rounded up to a multiple of 4. */
#define EMGSS_UKF_WT_LD(n) ((((size_t)(n)) + 4u) & ~(size_t)3u)

/** Number of sigma points for capacity EMGSS_UKF_MAX_N. */
#define EMGSS_UKF_MAX_SIGMA (2 * EMGSS_UKF_MAX_N + 1)

/** Type of the filter's channel and structure indices (emgss_ukf.idx): uint8_t when
 *  EMGSS_UKF_MAX_M <= 255 (the firmware capacities), else uint16_t. */
#if EMGSS_UKF_MAX_M <= 255
typedef uint8_t emgss_ukf_index;
#else
typedef uint16_t emgss_ukf_index;
#endif

/** Row stride of the covariances' four deviation rows (scratch): max(MAX_N, MAX_M), one
 *  constant for both covariances (the rows are then at fixed offsets from one pointer). */
#define EMGSS_UKF_DEV_LD (EMGSS_UKF_MAX_N > EMGSS_UKF_MAX_M ? EMGSS_UKF_MAX_N : EMGSS_UKF_MAX_M)

/** Length of emgss_ukf.sigmas_fh: h of the sigma points (MAX_SIGMA rows of MAX_M) or f of
 *  them (MAX_SIGMA rows of MAX_N) plus four deviation rows, whichever is longer. */
#define EMGSS_UKF_FH_LEN                                                                      \
    (EMGSS_UKF_MAX_SIGMA * EMGSS_UKF_MAX_M > EMGSS_UKF_MAX_SIGMA * EMGSS_UKF_MAX_N + 4 * EMGSS_UKF_DEV_LD \
         ? EMGSS_UKF_MAX_SIGMA * EMGSS_UKF_MAX_M                                              \
         : EMGSS_UKF_MAX_SIGMA * EMGSS_UKF_MAX_N + 4 * EMGSS_UKF_DEV_LD)

/** Length of the update's [W^T | v | 0] array, which first holds the deviation rows of S. */
#define EMGSS_UKF_WT_LEN                                                                      \
    (EMGSS_UKF_MAX_M * EMGSS_UKF_WT_LD(EMGSS_UKF_MAX_N) > 4 * EMGSS_UKF_DEV_LD                \
         ? EMGSS_UKF_MAX_M * EMGSS_UKF_WT_LD(EMGSS_UKF_MAX_N) : 4 * EMGSS_UKF_DEV_LD)

/**
 * Process model x_next = f(x, u, dt_s). Must write exactly n elements of x_next and return
 * EMGSS_OK; any other return makes emgss_ukf_predict fail with EMGSS_EMODEL.
 * x and x_next never alias. u is the pointer given to emgss_ukf_predict (may be NULL).
 */
typedef emgss_status (*emgss_ukf_fx)(void *user, const emgss_real *x, const emgss_real *u,
                                     emgss_real dt_s, emgss_real *x_next);
/**
 * Measurement model z = h(x). Must write exactly m elements (all channels, also those masked
 * out in emgss_ukf_update_masked) and return EMGSS_OK; anything else gives EMGSS_EMODEL.
 */
typedef emgss_status (*emgss_ukf_hx)(void *user, const emgss_real *x, emgss_real *z);

/**
 * Optional partial process model (emgss_ukf_cfg.f_last_state): like f, but it needs to write
 * only the outputs x_next[i] with f_last_state[i] >= first_state (it may write the others
 * too, or leave them untouched). The UKF calls it for the sigma points x +/- gamma L[:,c],
 * which equal x exactly in the states 0..c-1 (L is lower triangular), with first_state = c;
 * by the declaration the outputs it skips equal those of f(x), and the UKF copies them from
 * there. Same return convention as emgss_ukf_fx.
 */
typedef emgss_status (*emgss_ukf_fx_part)(void *user, const emgss_real *x, const emgss_real *u,
                                          emgss_real dt_s, size_t first_state,
                                          emgss_real *x_next);
/** Optional partial measurement model (emgss_ukf_cfg.h_last_state): as emgss_ukf_fx_part for
 *  h: writes at least the z[j] with h_last_state[j] >= first_state. */
typedef emgss_status (*emgss_ukf_hx_part)(void *user, const emgss_real *x, size_t first_state,
                                          emgss_real *z);

/** Which sigma points feed h in the update. */
typedef enum emgss_ukf_sigma_mode {
    /** Default (filterpy): re-draw sigma points from the predicted (x-, P-). P- includes Q,
     *  so Pxz and S see the process noise. Costs one n x n Cholesky per predict. */
    EMGSS_UKF_SIGMA_REDRAW = 0,
    /** Cheaper: pass the propagated points Y_i = f(X_i) to h directly (Pxz uses Y_i - x-).
     *  Saves that Cholesky and the sigma-point construction, but S and Pxz miss the effect of
     *  Q (they describe P- - Q); fine when Q is small against the propagated spread. Results
     *  differ from filterpy. Falls back to re-drawing when update is not preceded by predict. */
    EMGSS_UKF_SIGMA_REUSE = 1
} emgss_ukf_sigma_mode;

/** Form of the R argument of emgss_ukf_update_masked. */
typedef enum emgss_ukf_rform {
    EMGSS_UKF_R_FULL = 0,  /**< R is m*m row-major (lower triangle read) */
    EMGSS_UKF_R_DIAG = 1,  /**< R is the m diagonal entries (uncorrelated noise) */
    /** R is m*m row-major and exactly symmetric (R_ij == R_ji bit for bit, e.g. a cfg
     *  validated so): its upper triangle is read, along rows. Same results as
     *  EMGSS_UKF_R_FULL, fewer instructions (the filter keeps S's upper triangle). */
    EMGSS_UKF_R_SYM = 2
} emgss_ukf_rform;

/** Configuration; init copies every field (nothing is borrowed). */
typedef struct emgss_ukf_cfg {
    size_t n;                        /**< state dimension, 1..EMGSS_UKF_MAX_N */
    size_t m;                        /**< measurement dimension, 1..EMGSS_UKF_MAX_M */
    emgss_real alpha;                /**< spread, > 0 (typ. 1e-3..1); float builds: >= 0.3 */
    emgss_real beta;                 /**< prior knowledge, finite (2 is optimal for Gaussians) */
    emgss_real kappa;                /**< secondary scaling, finite, kappa > -n (typ. 0 or 3-n) */
    emgss_ukf_fx f;                  /**< process model, required */
    emgss_ukf_hx h;                  /**< measurement model, required */
    void *user;                      /**< passed to f and h; never touched by the UKF */
    emgss_ukf_sigma_mode sigma_mode; /**< EMGSS_UKF_SIGMA_REDRAW (default) or _REUSE */
    /** Optional model structure, for speed (NULL: none, the default). f_last_state [n]:
     *  output x_next[i] of f depends on no state after f_last_state[i] (it does not change
     *  when x_k changes for any k > f_last_state[i]); h_last_state [m]: the same for z[j] of
     *  h. Entries must be < n; both arrays are copied at init. With f_part / h_part the
     *  filter evaluates, for the sigma points of column c (equal to the mean in the states
     *  0..c-1), only the outputs that can differ from the mean point's and copies the others
     *  from it: the results are bit-identical to the unstructured filter's when the
     *  declaration is true (a false one gives wrong results), up to the sign of a zero (the
     *  points are x + 0 there, as in filterpy, so a -0 state becomes +0). Without f_part / h_part the
     *  arrays are not used. Not used for the propagated points of a REUSE update. */
    const uint8_t *f_last_state;
    emgss_ukf_fx_part f_part;        /**< NULL, or the partial f (needs f_last_state) */
    const uint8_t *h_last_state;
    emgss_ukf_hx_part h_part;        /**< NULL, or the partial h (needs h_last_state) */
} emgss_ukf_cfg;

/**
 * The filter. Fields marked read-only may be read at any time (after a successful init);
 * never write them. Diagnostic fields describe the last call and are scratch: a failed call
 * may have overwritten them.
 */
typedef struct emgss_ukf {
    /* --- read-only: the estimate --- */
    emgss_real x[EMGSS_UKF_MAX_N];                    /**< state, n elements */
    emgss_real P[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N];  /**< covariance n*n, exactly symmetric, PD */
    emgss_real nis;        /**< y^T S^-1 y of the last successful update (0 before any) */
    size_t m_used;         /**< measurements used by the last successful update */

    /* --- read-only: constants from init --- */
    size_t n, m;
    emgss_real Wm[EMGSS_UKF_MAX_SIGMA];   /**< mean weights, 2n+1 (filterpy's Wm) */
    emgss_real Wc[EMGSS_UKF_MAX_SIGMA];   /**< covariance weights, 2n+1 (filterpy's Wc) */
    emgss_real lambda;                    /**< alpha^2 (n + kappa) - n */
    emgss_real gamma;                     /**< sqrt(n + lambda) */

    /* --- read-only diagnostics of the last call (scratch) --- */
    /** sigma points drawn by the last predict (of x, P before it) or, in REDRAW mode, by the
     *  last update (of x-, P-); (2n+1) rows of n. A REUSE update copies the propagated points
     *  (from sigmas_fh) here and uses them from here. */
    emgss_real sigmas[EMGSS_UKF_MAX_SIGMA * EMGSS_UKF_MAX_N];
    /** One array for the predict's and the update's points (each is dead during the other
     *  call): after a predict, f of its sigma points, (2n+1) rows of n (filterpy's sigmas_f
     *  before re-draw), followed by scratch; after an update, h of its sigma points, (2n+1)
     *  rows of m_used (used channels only, filterpy's sigmas_h). */
    emgss_real sigmas_fh[EMGSS_UKF_FH_LEN];
    emgss_real zp[EMGSS_UKF_MAX_M];       /**< predicted measurement, m_used */
    emgss_real y[EMGSS_UKF_MAX_M];        /**< innovation z - zp, m_used */
    emgss_ukf_index idx[EMGSS_UKF_MAX_M];        /**< channel of each used measurement, m_used */

    /* --- private --- */
    /* [W^T | v | 0]: m_used rows of EMGSS_UKF_WT_LD(n) (W = Pxz Ls^-T, v = Ls^-1 y; the
     * columns padded with zeros to a multiple of 4 for the four-column solves). The cross
     * covariance Pxz is formed here, transposed ([Pxz^T | y | 0]), and solved in place; before
     * that, in the same update, it holds the deviations of four sigma points for S (4 rows of
     * EMGSS_UKF_DEV_LD). */
    emgss_real Wt[EMGSS_UKF_WT_LEN];
    /* S's upper triangle, packed (row a's elements a..m_used-1, rows one after the other),
     * factorised in place: U = chol(S)^T, same storage */
    emgss_real S[EMGSS_UKF_MAX_M * (EMGSS_UKF_MAX_M + 1) / 2];
    emgss_real S_inv_diag[EMGSS_UKF_MAX_M];             /* 1 / chol(S)_ii */
    /* chol(P)^T (upper; strict lower triangle and row padding 0) when chol_ok; the candidate P's factor is
     * formed here (L is dead by then): a refused candidate leaves chol_ok = 0, and the next
     * step factorises P again (the same operations: the same factor) */
    emgss_real L[EMGSS_UKF_MAX_N * EMGSS_UKF_WT_LD(EMGSS_UKF_MAX_N)];   /* row stride WT_LD(n) */
    emgss_real Pn[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N];   /* scratch: candidate P */
    emgss_real xn[EMGSS_UKF_MAX_N];                     /* scratch: candidate x */
    emgss_real x0[EMGSS_UKF_MAX_N];                     /* for reset */
    emgss_real P0[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N];
    emgss_real cg;                                      /* Wm_1 * gamma */
    emgss_ukf_fx f;
    emgss_ukf_hx h;
    void *user;
    emgss_ukf_sigma_mode sigma_mode;
    /* model structure (cfg.f_part / h_part): outputs sorted by last state (stable), and the
     * number of them with last state < c, i.e. the outputs the points of column c copy */
    emgss_ukf_fx_part f_part;
    emgss_ukf_hx_part h_part;
    emgss_ukf_index h_order[EMGSS_UKF_MAX_M];
    emgss_ukf_index h_cnt[EMGSS_UKF_MAX_N];
    emgss_ukf_index f_order[EMGSS_UKF_MAX_N];
    emgss_ukf_index f_cnt[EMGSS_UKF_MAX_N];
    uint8_t chol_ok;   /* L is the factor of P */
    uint8_t diag_ok;   /* S, S_inv_diag and Wt hold the last successful update's (m_used > 0) */
    uint8_t sigf_ok;   /* REUSE mode: the propagated points of the current (x, P) are in
                          sigmas_fh (1) or were copied to sigmas by an update that failed (2) */
} emgss_ukf;

/** Fill cfg with defaults: n = m = 0, alpha = 0.5, beta = 2, kappa = 0, f = h = user = NULL,
 *  sigma_mode = EMGSS_UKF_SIGMA_REDRAW. The caller then sets n, m, f, h (and user). */
void emgss_ukf_cfg_default(emgss_ukf_cfg *cfg);

/** Validate cfg alone: emgss_ukf_init's EMGSS_EINVAL rules on cfg (not those on x0 and P0).
 *  @return EMGSS_OK; EMGSS_EINVAL (as listed for emgss_ukf_init). Cost O(n + m). */
emgss_status emgss_ukf_cfg_check(const emgss_ukf_cfg *cfg);

/**
 * Validate cfg, compute the weights (once, in double precision, with filterpy's formulas),
 * and set x = x0, P = P0 (lower triangle of P0, mirrored).
 * @param[out] k   the filter (any memory; fully initialised on success).
 * @param[in]  cfg copied.
 * @param[in]  x0  [n] initial state, finite.
 * @param[in]  P0  [n*n] initial covariance, symmetric positive definite; copied (for reset).
 * @return EMGSS_OK;
 *         EMGSS_EINVAL: k, cfg, x0 or P0 NULL; n = 0 or n > EMGSS_UKF_MAX_N; m = 0 or
 *           m > EMGSS_UKF_MAX_M; alpha <= 0 or not finite; beta or kappa not finite;
 *           kappa <= -n (n + lambda must be > 0); weights not finite; f or h NULL; unknown
 *           sigma_mode (e.g. cfg.n = 13 with the default capacity 12); f_part without
 *           f_last_state or h_part without h_last_state; an f_last_state or h_last_state
 *           entry >= n (e.g. 3 with n = 3);
 *         EMGSS_ENUMERIC: x0 not finite, or P0 not positive definite (e.g. P0 = diag(1, 0, 1)).
 * Cost: one n x n Cholesky.
 */
emgss_status emgss_ukf_init(emgss_ukf *k, const emgss_ukf_cfg *cfg, const emgss_real *x0,
                            const emgss_real *P0);

/** Back to the state just after init (x0, P0; nis = 0, m_used = 0): afterwards the filter
 *  behaves bit for bit like a freshly initialised one. Cannot fail (P0 was validated). */
void emgss_ukf_reset(emgss_ukf *k);

/**
 * Replace the state and/or covariance (e.g. inflate P after a failure).
 * @param[in] x  [n] new state, or NULL to keep x.
 * @param[in] P  [n*n] new covariance (lower triangle read), or NULL to keep P.
 * @return EMGSS_OK; EMGSS_ENUMERIC (x not finite, P not positive definite): nothing changed.
 * Cost: one n x n Cholesky when P is given.
 */
emgss_status emgss_ukf_set_state(emgss_ukf *k, const emgss_real *x, const emgss_real *P);

/**
 * Time update: propagate the 2n+1 sigma points of (x, P) through f, then
 * x <- sum Wm_i Y_i, P <- sum Wc_i (Y_i - x)(Y_i - x)^T + Q.
 * @param[in] u    passed unchanged to f (e.g. muscle activations); may be NULL.
 * @param[in] Q    [n*n] process-noise covariance (lower triangle read), or NULL for Q = 0.
 * @param[in] dt_s time step in seconds, passed unchanged to f.
 * @return EMGSS_OK;
 *         EMGSS_EMODEL: f returned a status other than EMGSS_OK;
 *         EMGSS_ENUMERIC: the predicted x or P is not finite, or P is not positive definite
 *           (e.g. Q with a large negative entry); in REUSE mode only finiteness and a
 *           positive diagonal are checked here, the next update factorises P.
 *         On failure x, P, nis, m_used are unchanged.
 * Cost: (2n+1) calls of f, ~ (2n+1) n^2/2 + n^3/6 multiply-adds, n square roots (with
 * f_part: 1 call of f and 2n of f_part, which compute only what the points can change).
 */
emgss_status emgss_ukf_predict(emgss_ukf *k, const emgss_real *u, const emgss_real *Q,
                               emgss_real dt_s);

/**
 * Measurement update with all m measurements and a full R: same as
 * emgss_ukf_update_masked(k, z, R, EMGSS_UKF_R_FULL, NULL).
 */
emgss_status emgss_ukf_update(emgss_ukf *k, const emgss_real *z, const emgss_real *R);

/**
 * Measurement update using the channels j with present[j] != 0 (all when present is NULL):
 * the used channels' z, h outputs and the matching rows/columns of R form the update, the
 * others are ignored (their z may be NaN, e.g. a dead EMG electrode).
 * @param[in] z       [m] measurements (used entries must be finite).
 * @param[in] R       measurement-noise covariance: [m*m] (EMGSS_UKF_R_FULL, lower triangle
 *                    read; EMGSS_UKF_R_SYM, exactly symmetric, upper triangle read) or [m]
 *                    diagonal (EMGSS_UKF_R_DIAG).
 * @param[in] present [m] mask or NULL.
 * @return EMGSS_OK (also when no channel is present: then nothing changes, m_used = 0,
 *           nis = 0);
 *         EMGSS_EMODEL: h returned a status other than EMGSS_OK;
 *         EMGSS_ENUMERIC: a used z is NaN/Inf, the innovation or the result is not finite,
 *           S or the updated P is not positive definite (e.g. R with a negative diagonal).
 *         On failure x, P, nis, m_used are unchanged.
 * After success: x, P posterior; nis = y^T S^-1 y (chi-square with m_used degrees of freedom
 * when the filter is consistent); zp, y, sigmas_fh (h), idx hold the step's internals
 * (scratch: a later refused update may overwrite them, a predict overwrites sigmas_fh;
 * emgss_ukf_get_S / get_gain say whether their S and gain are still the last successful
 * update's). The cross covariance is not kept: Pxz = K S (get_gain, get_S).
 * Cost (m' = used channels): (2n+1) calls of h (with h_part: 1 of h, 2n of h_part),
 * ~ (2n+1) m'^2/2 + m'^3/6 + n m'^2/2 + n^2 m' + n^3/6 multiply-adds, n + m' square roots.
 */
emgss_status emgss_ukf_update_masked(emgss_ukf *k, const emgss_real *z, const emgss_real *R,
                                     emgss_ukf_rform rform, const uint8_t *present);

/** Diagnostics: the innovation covariance S of the last successful update, [m_used*m_used]
 *  row-major into S_out, rebuilt from its Cholesky factor (S = Ls Ls^T: equal to the S that was
 *  factorised to rounding, exactly symmetric).
 *  @return the dimension written, m_used; 0 (S_out untouched) when there is no such S: before
 *  the first update, after reset, after an update with no channel present, or after an update
 *  that was refused once it had started forming its S (EMGSS_ENUMERIC from S or P+ not
 *  positive definite, a non-finite result): that update overwrote the factor, and the filter
 *  keeps no second copy (it would cost m^2 + n m elements, 1.5 kB at the firmware capacities
 *  6/16). An update refused earlier (a non-finite z or innovation, h failing) leaves the last
 *  successful update's S in place. Cost m_used^3/6 mul-adds (S is not kept, which saves its
 *  copy on every update). */
size_t emgss_ukf_get_S(const emgss_ukf *k, emgss_real *S_out);

/** Diagnostics: the Kalman gain K = Pxz S^-1 of the last successful update, [n*m_used]
 *  row-major into K_out (computed on demand by n back substitutions; the update itself never
 *  forms K). @return m_used, or 0 (K_out untouched) exactly when emgss_ukf_get_S returns 0.
 *  Cost n m_used^2/2 multiply-adds. */
size_t emgss_ukf_get_gain(const emgss_ukf *k, emgss_real *K_out);

#ifdef __cplusplus
}
#endif
#endif
