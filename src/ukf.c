/* SPDX-License-Identifier: MIT */
/* ukf.c: additive-noise unscented Kalman filter, scaled sigma points (filterpy's algorithm). */
#include "emgss/ukf.h"

#include <string.h>
#include "internal/check.h"
#include "internal/linalg.h"
#include "internal/math.h"
#include "internal/attr.h"

#if EMGSS_UKF_MAX_M > 65535
#error "EMGSS_UKF_MAX_M must fit the uint16_t channel index"
#endif
#if EMGSS_UKF_MAX_N > 255
#error "EMGSS_UKF_MAX_N must fit the uint8_t f_last_state / h_last_state entries"
#endif

void emgss_ukf_cfg_default(emgss_ukf_cfg *cfg)
{
    EMGSS_ASSERT(cfg != NULL);
    memset(cfg, 0, sizeof *cfg);
    cfg->alpha = EMGSS_R(0.5);
    cfg->beta = EMGSS_R(2.0);
    cfg->kappa = EMGSS_R(0.0);
    cfg->f = NULL;
    cfg->h = NULL;
    cfg->user = NULL;
    cfg->sigma_mode = EMGSS_UKF_SIGMA_REDRAW;
    cfg->f_last_state = NULL;
    cfg->f_part = NULL;
    cfg->h_last_state = NULL;
    cfg->h_part = NULL;
}

/* Model structure: order <- 0..len-1 sorted by last[] (stable), cnt[c] <- how many have
 * last < c (c < n): the outputs the sigma points of column c take from the mean point. */
static void struct_order(const uint8_t *last, size_t len, size_t n, emgss_ukf_index *order,
                         emgss_ukf_index *cnt)
{
    size_t t = 0;
    for (size_t c = 0; c < n; c++) {
        cnt[c] = (emgss_ukf_index)t;   /* those with last <= c - 1 */
        for (size_t j = 0; j < len; j++)
            if (last[j] == c) order[t++] = (emgss_ukf_index)j;
    }
}

/* ---- small helpers (n, m are at most the capacities; all loops run over n and m only) ---- */

static int all_finite(const emgss_real *v, size_t len)
{
    emgss_real chk = EMGSS_R(0.0);   /* v - v is 0 for a finite v, NaN otherwise */
    for (size_t i = 0; i < len; i++) chk += v[i] - v[i];
    return emgss_isfinite(chk) ? 1 : 0;
}

/* dst (n*n) <- the lower (upper = 0) or upper (upper = 1) triangle of src, mirrored: an
 * exactly symmetric copy. */
static void copy_sym(emgss_real *dst, const emgss_real *src, size_t n, int upper)
{
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j <= i; j++) {
            const emgss_real v = upper ? src[j * n + i] : src[i * n + j];
            dst[i * n + j] = v;
            dst[j * n + i] = v;
        }
}

/* Ln (row stride ld) <- the factor of the symmetric A (n*n compact) given by its lower
 * (upper = 0) or upper (upper = 1) triangle, transposed: U = L^T in Ln's upper triangle (the
 * strict lower one and the columns n..ld-1 are not written). */
static emgss_status factor_into(emgss_real *Ln, size_t ld, const emgss_real *A, size_t n, int upper)
{
    for (size_t i = 0; i < n; i++)
        for (size_t j = i; j < n; j++) Ln[i * ld + j] = upper ? A[i * n + j] : A[j * n + i];
    return emgss__chol(Ln, n, ld, NULL);
}

/* Row stride of k->L: EMGSS_UKF_WT_LD(n), rows padded with zeros (cross_cov's blocks of 4). */
#define L_LD(n) EMGSS_UKF_WT_LD(n)
/* The largest such stride at this build's capacity (4 for EMGSS_UKF_MAX_N <= 3, 8 for <= 7). */
#define LD_MAX EMGSS_UKF_WT_LD(EMGSS_UKF_MAX_N)

/* sigmas <- X_0 = x, X_{k+1} = x + gamma L[:,k], X_{n+k+1} = x - gamma L[:,k], every row
 * computed as filterpy does: column k of L is row k of U = L^T, whose strict lower triangle
 * is 0 (zeroed at init and reset, never written: factor_into writes the upper one), so for
 * r < k the point is x + 0 resp. x - 0. */
static void draw_sigmas(emgss_ukf *k)
{
    const size_t n = k->n;
    const emgss_real g = k->gamma;
    emgss_real *X = k->sigmas;
    for (size_t r = 0; r < n; r++) X[r] = k->x[r];
    for (size_t c = 0; c < n; c++) {
        const emgss_real *uc = k->L + c * L_LD(n);
        emgss_real *xp = X + (1 + c) * n, *xm = X + (1 + n + c) * n;
        for (size_t r = 0; r < n; r++) {
            const emgss_real d = g * uc[r];
            xp[r] = k->x[r] + d;
            xm[r] = k->x[r] - d;
        }
    }
}

/* Weighted mean of ns rows of len: out = Wm_0 Y_0 + Wm_1 sum_{i>=1} Y_i (Wm_i equal, i >= 1). */
static void weighted_mean(const emgss_ukf *k, const emgss_real *Y, size_t ns, size_t len,
                          emgss_real *out)
{
    /* rows added one after the other (contiguous), each element summed in the order
     * i = 1, 2, ...: the same sums as a per-element loop */
    const emgss_real w0 = k->Wm[0], w1 = k->Wm[1];
    for (size_t r = 0; r < len; r++) out[r] = Y[len + r];
    for (size_t i = 2; i < ns; i++) {
        const emgss_real *restrict yi = Y + i * len;
        emgss_real *restrict o = out;
        for (size_t r = 0; r < len; r++) o[r] += yi[r];
    }
    for (size_t r = 0; r < len; r++) out[r] = w0 * Y[r] + w1 * out[r];
}

/* The last term of an entry of the weighted covariance (weighted_cov_upper): entry (r, c),
 * r <= c, is the lower triangle's (c, r): Wc_1 t + (Wc_0 d_0c) d_0r (Wc_0 weighs the larger
 * index's deviation, as there; d_0 = Y_0 - mean), plus A's lower (c, r). */
typedef struct cov_last {
    const emgss_real *y0, *mean;   /* Y_0 and the mean */
    emgss_real w0, w1;             /* Wc_0, Wc_1 */
    const emgss_real *A;           /* NULL, or lower triangle, stride lda */
    size_t lda;
    int a_sym;                     /* A exactly symmetric: its upper triangle read along rows */
} cov_last;

/* One pass of w (2 or 4, a constant after inlining) rank-1 terms over the upper triangle of C:
 * entry (r, c) <- prev + ((d_r d_c + e_r e_c) + (f_r f_c + g_r g_c)) (w = 4; d_r d_c + e_r e_c
 * for w = 2), prev = 0 on the first pass (0 + t == t: one loop body for both), else C's
 * entry; each product d_r d_c is d_c d_r: the same numbers as the lower triangle's. C's rows
 * at emgss__row_off(r, len, ld) (stride ld, or packed when ld == EMGSS__PACKED). last (the
 * last pass, or NULL): the entry's last term (cov_last) in the same pass, no further sweep
 * over C (each row's sweep costs a loop set-up: that, not the multiply-adds, is most of a
 * small matrix's cost). */
static EMGSS_INLINE void cov_pass(emgss_real *restrict C, size_t ld, size_t len,
                                  const emgss_real *restrict d, const emgss_real *restrict e,
                                  const emgss_real *restrict f, const emgss_real *restrict g,
                                  const unsigned w, int first, const cov_last *last)
{
#define COV_T(c) ((first ? EMGSS_R(0.0) : cr[c]) +                                              \
                  (w == 4 ? ((dr * d[c] + er * e[c]) + (fr * f[c] + gr * g[c])) : (dr * d[c] + er * e[c])))
    emgss_real *cr = C;   /* row r: emgss__row_off(r, len, ld), advanced row by row */
    for (size_t r = 0; r < len; cr += ld ? ld : len - r - 1u, r++) {
        const emgss_real dr = d[r], er = e[r];
        const emgss_real fr = w == 4 ? f[r] : EMGSS_R(0.0), gr = w == 4 ? g[r] : EMGSS_R(0.0);
        if (!last) {
            for (size_t c = r; c < len; c++) cr[c] = COV_T(c);
            continue;
        }
        const emgss_real *y0 = last->y0, *mn = last->mean, *A = last->A;
        const emgss_real w0 = last->w0, w1 = last->w1, d0r = y0[r] - mn[r];
        if (A && last->a_sym) {
            const emgss_real *ar = A + r * last->lda;
            for (size_t c = r; c < len; c++) cr[c] = (w1 * COV_T(c) + (w0 * (y0[c] - mn[c])) * d0r) + ar[c];
        } else if (A) {
            const size_t lda = last->lda;
            for (size_t c = r; c < len; c++)
                cr[c] = (w1 * COV_T(c) + (w0 * (y0[c] - mn[c])) * d0r) + A[c * lda + r];
        } else {
            for (size_t c = r; c < len; c++) cr[c] = w1 * COV_T(c) + (w0 * (y0[c] - mn[c])) * d0r;
        }
    }
#undef COV_T
}

/* Upper triangle of C (len x len, rows as in cov_pass: stride ld or packed) <- Wc_0 d_0 d_0^T + Wc_1 sum_{i>=1} d_i d_i^T + A
 * with d_i = Y_i - mean and A (lower triangle, stride lda; a_sym: A is exactly symmetric, its
 * upper triangle is read along rows) the noise covariance, or NULL.
 * Points 1..2n four at a time (a last pair when 2n % 4 == 2): one load/store of C per four
 * rank-1 terms; this is the UKF's largest loop (2n m^2/2 multiply-adds for S). The four
 * deviation rows live in dev (scratch, 4 rows of EMGSS_UKF_DEV_LD >= len: a constant stride,
 * so that the rows sit at fixed offsets from one pointer). The Wc_0 term and A are added in
 * the last pass, as the last terms of each entry (the same sums as adding them afterwards,
 * without another pass over C). ns >= 3. */
EMGSS_NOINLINE static void weighted_cov_upper(const emgss_ukf *k, const emgss_real *Y, size_t ns, size_t len,
                               const emgss_real *mean, emgss_real *C, size_t ld,
                               const emgss_real *A, size_t lda, int a_sym, emgss_real *dev)
{
    const size_t cap = EMGSS_UKF_DEV_LD;
    emgss_real *d = dev, *e = d + cap, *f = e + cap, *g = f + cap;
    const cov_last fin = {Y, mean, k->Wc[0], k->Wc[1], A, lda, a_sym};
    /* The first block of points assigns C, later blocks add (0 + t == t: the same sums as
     * starting from a zeroed C, without the zeroing pass). */
    int first = 1;
    size_t i = 1;
    for (; i + 3 < ns; i += 4, first = 0) {
        const emgss_real *y0 = Y + i * len, *y1 = y0 + len, *y2 = y1 + len, *y3 = y2 + len;
        for (size_t r = 0; r < len; r++) {
            d[r] = y0[r] - mean[r];
            e[r] = y1[r] - mean[r];
            f[r] = y2[r] - mean[r];
            g[r] = y3[r] - mean[r];
        }
        if (i + 4 < ns) cov_pass(C, ld, len, d, e, f, g, 4, first, NULL);
        else cov_pass(C, ld, len, d, e, f, g, 4, first, &fin);   /* 2n % 4 == 0: the last */
    }
    if (i + 1 < ns) {   /* ns - 1 = 2n is even: at most one pair is left, the last */
        const emgss_real *y0 = Y + i * len, *y1 = y0 + len;
        for (size_t r = 0; r < len; r++) {
            d[r] = y0[r] - mean[r];
            e[r] = y1[r] - mean[r];
        }
        cov_pass(C, ld, len, d, e, NULL, NULL, 2, first, &fin);
    }
}

/* Factorise the candidate Pn (upper triangle) into L, which is dead by then (its strict
 * lower triangle is never written: factor_into writes the upper one, so it stays the zero of
 * init, as draw_sigmas needs). On failure L is partly overwritten: chol_ok = 0, and the next
 * step factorises the unchanged P again (ensure_factor). */
static emgss_status factor_candidate(emgss_ukf *k)
{
    k->chol_ok = 0;
    if (factor_into(k->L, L_LD(k->n), k->Pn, k->n, 1) != EMGSS_OK) return EMGSS_ENUMERIC;
    return EMGSS_OK;
}

/* Commit the candidate (xn, upper Pn; have_factor: L is its factor) as the new estimate. */
static void commit(emgss_ukf *k, int have_factor)
{
    const size_t n = k->n;
    memcpy(k->x, k->xn, n * sizeof k->x[0]);
    copy_sym(k->P, k->Pn, n, 1);
    k->chol_ok = (uint8_t)(have_factor ? 1 : 0);
}

/* Make L the factor of P if it is not already. */
static emgss_status ensure_factor(emgss_ukf *k)
{
    if (k->chol_ok) return EMGSS_OK;
    emgss_status st = factor_into(k->L, L_LD(k->n), k->P, k->n, 1);
    if (st != EMGSS_OK) return st;
    k->chol_ok = 1;
    return EMGSS_OK;
}

/* ---- public API ---- */

/* The weights with filterpy's exact expressions, in double at init (not on the step path):
 * lambda = alpha^2 (n + kappa) - n; c = .5/(n + lambda); Wm0 = lambda/(n + lambda);
 * Wc0 = Wm0 + (1 - alpha^2 + beta). n + lambda is formed as filterpy forms it, by adding n
 * back to lambda (this cancellation is what makes small alpha ill-conditioned). */
typedef struct ukf_weights { double lam, c, wm0, wc0, gam; } ukf_weights;

EMGSS_COLD static emgss_status check_cfg(const emgss_ukf_cfg *cfg, ukf_weights *w)
{
    if (!cfg) return EMGSS_EINVAL;
    const size_t n = cfg->n, m = cfg->m;
    if (n == 0 || n > EMGSS_UKF_MAX_N || m == 0 || m > EMGSS_UKF_MAX_M) return EMGSS_EINVAL;
    if (!cfg->f || !cfg->h) return EMGSS_EINVAL;
    if (cfg->sigma_mode != EMGSS_UKF_SIGMA_REDRAW && cfg->sigma_mode != EMGSS_UKF_SIGMA_REUSE)
        return EMGSS_EINVAL;
    if ((cfg->f_part && !cfg->f_last_state) || (cfg->h_part && !cfg->h_last_state))
        return EMGSS_EINVAL;
    for (size_t i = 0; cfg->f_last_state && i < n; i++)
        if (cfg->f_last_state[i] >= n) return EMGSS_EINVAL;
    for (size_t j = 0; cfg->h_last_state && j < m; j++)
        if (cfg->h_last_state[j] >= n) return EMGSS_EINVAL;
    if (!emgss_isfinite(cfg->alpha) || !(cfg->alpha > EMGSS_R(0.0)) ||
        !emgss_isfinite(cfg->beta) || !emgss_isfinite(cfg->kappa))
        return EMGSS_EINVAL;
    const double a = (double)cfg->alpha, nn = (double)n;
    w->lam = a * a * (nn + (double)cfg->kappa) - nn;
    const double nl = nn + w->lam;
    if (!(nl > 0.0) || !isfinite(nl)) return EMGSS_EINVAL;
    w->c = 0.5 / nl;
    w->wm0 = w->lam / nl;
    w->wc0 = w->wm0 + (1.0 - a * a + (double)cfg->beta);
    w->gam = sqrt(nl);
    if (!isfinite(w->c) || !isfinite(w->wm0) || !isfinite(w->wc0) || !isfinite(w->gam) ||
        !emgss_isfinite((emgss_real)w->c) || !emgss_isfinite((emgss_real)w->wm0) ||
        !emgss_isfinite((emgss_real)w->wc0))
        return EMGSS_EINVAL;
    return EMGSS_OK;
}

EMGSS_COLD emgss_status emgss_ukf_cfg_check(const emgss_ukf_cfg *cfg)
{
    ukf_weights w;
    return check_cfg(cfg, &w);
}

EMGSS_COLD emgss_status emgss_ukf_init(emgss_ukf *k, const emgss_ukf_cfg *cfg, const emgss_real *x0,
                            const emgss_real *P0)
{
    if (!k || !cfg || !x0 || !P0) return EMGSS_EINVAL;
    ukf_weights wt;
    emgss_status cst = check_cfg(cfg, &wt);
    if (cst != EMGSS_OK) return cst;
    const size_t n = cfg->n, m = cfg->m;
    const double lam = wt.lam, c = wt.c, wm0 = wt.wm0, wc0 = wt.wc0, gam = wt.gam;

    if (!all_finite(x0, n)) return EMGSS_ENUMERIC;
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j <= i; j++)
            if (!emgss_isfinite(P0[i * n + j])) return EMGSS_ENUMERIC;

    /* Factorise P0 before touching k, so that a rejected P0 leaves k alone. */
    emgss_real Ltmp[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N];
    if (factor_into(Ltmp, n, P0, n, 0) != EMGSS_OK) return EMGSS_ENUMERIC;

    memset(k, 0, sizeof *k);
    k->n = n;
    k->m = m;
    k->f = cfg->f;
    k->h = cfg->h;
    k->user = cfg->user;
    k->sigma_mode = cfg->sigma_mode;
    /* a structure in which every output depends on the last state lets no point skip
     * anything: then f_part / h_part are not used (no cost for e.g. one joint) */
    for (int w = 0; w < 2; w++) {   /* w = 0: f, w = 1: h */
        const uint8_t *last = w ? (cfg->h_part ? cfg->h_last_state : NULL)
                                : (cfg->f_part ? cfg->f_last_state : NULL);
        if (!last) continue;
        emgss_ukf_index *order = w ? k->h_order : k->f_order, *cnt = w ? k->h_cnt : k->f_cnt;
        struct_order(last, w ? m : n, n, order, cnt);
        if (cnt[n - 1] == 0) continue;
        if (w) k->h_part = cfg->h_part;
        else k->f_part = cfg->f_part;
    }
    k->lambda = (emgss_real)lam;
    k->gamma = (emgss_real)gam;
    for (size_t i = 0; i < 2 * n + 1; i++) {
        k->Wm[i] = (emgss_real)c;
        k->Wc[i] = (emgss_real)c;
    }
    k->Wm[0] = (emgss_real)wm0;
    k->Wc[0] = (emgss_real)wc0;
    k->cg = (emgss_real)(c * gam);
    memcpy(k->x0, x0, n * sizeof k->x0[0]);
    copy_sym(k->P0, P0, n, 0);
    emgss_ukf_reset(k);
    return EMGSS_OK;
}

void emgss_ukf_reset(emgss_ukf *k)
{
    EMGSS_ASSERT(k != NULL);
    const size_t n = k->n;
    memcpy(k->x, k->x0, n * sizeof k->x[0]);
    memcpy(k->P, k->P0, n * n * sizeof k->P[0]);
    k->nis = EMGSS_R(0.0);
    k->m_used = 0;
    k->diag_ok = 0;
    k->sigf_ok = 0;
    /* Cannot fail: P0 was factorised at init; the same operations give the same factor. */
    memset(k->L, 0, sizeof k->L);
    k->chol_ok = (uint8_t)(factor_into(k->L, L_LD(n), k->P, n, 1) == EMGSS_OK);
}

EMGSS_COLD emgss_status emgss_ukf_set_state(emgss_ukf *k, const emgss_real *x, const emgss_real *P)
{
    EMGSS_ASSERT(k != NULL);
    const size_t n = k->n;
    if (x && !all_finite(x, n)) return EMGSS_ENUMERIC;
    if (P) {
        for (size_t i = 0; i < n; i++)
            for (size_t j = 0; j <= i; j++)
                if (!emgss_isfinite(P[i * n + j])) return EMGSS_ENUMERIC;
        /* into L (a refused P leaves chol_ok = 0: the next step factorises P again) */
        k->chol_ok = 0;
        if (factor_into(k->L, L_LD(n), P, n, 0) != EMGSS_OK) return EMGSS_ENUMERIC;
        copy_sym(k->P, P, n, 0);
        k->chol_ok = 1;
    }
    if (x) memcpy(k->x, x, n * sizeof k->x[0]);
    k->sigf_ok = 0;
    return EMGSS_OK;
}

emgss_status emgss_ukf_predict(emgss_ukf *k, const emgss_real *u, const emgss_real *Q,
                               emgss_real dt_s)
{
    EMGSS_ASSERT(k != NULL);
    const size_t n = k->n, ns = 2 * n + 1;
    emgss_status st = ensure_factor(k);
    if (st != EMGSS_OK) return st;

    /* Sigma points of (x, P) and Y_i = f(X_i, u, dt). */
    draw_sigmas(k);
    k->sigf_ok = 0;
    for (size_t i = 0; i < ns; i++) {
        const emgss_real *xi = k->sigmas + i * n;
        emgss_real *yi = k->sigmas_fh + i * n;
        if (i > 0 && k->f_part) {
            /* point i moves the states c.. only: the outputs that depend on earlier states
             * are f(X_0)'s (row 0, computed first), the rest comes from f_part */
            const size_t c = i <= n ? i - 1 : i - 1 - n;
            if (k->f_part(k->user, xi, u, dt_s, c, yi) != EMGSS_OK) return EMGSS_EMODEL;
            for (size_t t = 0; t < k->f_cnt[c]; t++) yi[k->f_order[t]] = k->sigmas_fh[k->f_order[t]];
        } else if (k->f(k->user, xi, u, dt_s, yi) != EMGSS_OK) {
            return EMGSS_EMODEL;
        }
    }

    /* x- = sum Wm_i Y_i; P- = sum Wc_i (Y_i - x-)(Y_i - x-)^T + Q (upper triangle). */
    weighted_mean(k, k->sigmas_fh, ns, n, k->xn);
    if (!all_finite(k->xn, n)) return EMGSS_ENUMERIC;
    /* the deviation rows: the scratch after the propagated points (EMGSS_UKF_FH_LEN) */
    weighted_cov_upper(k, k->sigmas_fh, ns, n, k->xn, k->Pn, n, Q, n, 0,
                       k->sigmas_fh + EMGSS_UKF_MAX_SIGMA * EMGSS_UKF_MAX_N);

    if (k->sigma_mode == EMGSS_UKF_SIGMA_REDRAW) {
        /* The update re-draws from (x-, P-): factorise P- now (this also validates it). */
        if (factor_candidate(k) != EMGSS_OK) return EMGSS_ENUMERIC;
        commit(k, 1);
    } else {
        for (size_t i = 0; i < n; i++) {
            if (!(k->Pn[i * n + i] > EMGSS_R(0.0))) return EMGSS_ENUMERIC;
            for (size_t j = i; j < n; j++)
                if (!emgss_isfinite(k->Pn[i * n + j])) return EMGSS_ENUMERIC;
        }
        commit(k, 0);
        k->sigf_ok = 1;
    }
    return EMGSS_OK;
}

emgss_status emgss_ukf_update(emgss_ukf *k, const emgss_real *z, const emgss_real *R)
{
    return emgss_ukf_update_masked(k, z, R, EMGSS_UKF_R_FULL, NULL);
}

/* Update step 1: the used channels into k->idx; their measurements must be finite (checked
 * before any work). Returns m_used, or (size_t)-1 for a non-finite used z. */
static size_t used_channels(emgss_ukf *k, const emgss_real *z, const uint8_t *present)
{
    size_t mu = 0;
    for (size_t j = 0; j < k->m; j++) {
        if (present && !present[j]) continue;
        if (!emgss_isfinite(z[j])) return (size_t)-1;
        k->idx[mu++] = (emgss_ukf_index)j;
    }
    return mu;
}

/* Update step 2: Z_i = h(X_i) into k->sigmas_fh. h writes all m channels into row i (stride
 * m), then the used channels are packed to stride mu. Packing in place is safe: destinations
 * never pass their sources. part: use h_part (the re-drawn points have the structure). */
static emgss_status eval_h(emgss_ukf *k, const emgss_real *X, size_t mu, int part)
{
    const size_t n = k->n, m = k->m, ns = 2 * n + 1;
    emgss_real *Z = k->sigmas_fh;
    for (size_t i = 0; i < ns; i++) {
        emgss_real *zi = Z + i * m;
        if (i > 0 && part) {   /* as in predict: the skipped outputs are h(X_0)'s */
            const size_t c = i <= n ? i - 1 : i - 1 - n;
            if (k->h_part(k->user, X + i * n, c, zi) != EMGSS_OK) return EMGSS_EMODEL;
            for (size_t t = 0; t < k->h_cnt[c]; t++) zi[k->h_order[t]] = Z[k->h_order[t]];
        } else if (k->h(k->user, X + i * n, zi) != EMGSS_OK) {
            return EMGSS_EMODEL;
        }
    }
    if (mu < m) {
        for (size_t i = 0; i < ns; i++)
            for (size_t jj = 0; jj < mu; jj++) Z[i * mu + jj] = Z[i * m + k->idx[jj]];
    }
    return EMGSS_OK;
}

/* Update step 3: S = sum Wc_i (Z_i - zp)(Z_i - zp)^T + R, upper triangle of k->S (packed,
 * mu rows), factorised in place (S itself is not kept: emgss_ukf_get_S rebuilds it from the
 * factor). The deviation rows live in k->Wt (not yet in use; EMGSS_UKF_WT_LEN). */
static emgss_status innovation_cov(emgss_ukf *k, size_t mu, const emgss_real *R, emgss_ukf_rform rform)
{
    const size_t m = k->m, ns = 2 * k->n + 1;
    emgss_real *S = k->S;
    /* + R: the full R of all channels in the covariance's last pass, else afterwards */
    const int r_in = (rform != EMGSS_UKF_R_DIAG) && mu == m;
    weighted_cov_upper(k, k->sigmas_fh, ns, mu, k->zp, S, EMGSS__PACKED, r_in ? R : NULL, m,
                       rform == EMGSS_UKF_R_SYM, k->Wt);
    if (rform == EMGSS_UKF_R_DIAG) {
        for (size_t a = 0; a < mu; a++) S[emgss__row_off(a, mu, EMGSS__PACKED) + a] += R[k->idx[a]];
    } else if (!r_in) {
        for (size_t a = 0; a < mu; a++) {   /* S's (b, a) is the lower (a, b) */
            const emgss_real *Ra = R + (size_t)k->idx[a] * m;
            for (size_t b = 0; b <= a; b++) S[emgss__row_off(b, mu, EMGSS__PACKED) + a] += Ra[k->idx[b]];
        }
    }
    return emgss__chol(S, mu, EMGSS__PACKED, k->S_inv_diag) != EMGSS_OK ? EMGSS_ENUMERIC : EMGSS_OK;
}

/* Rows jj of B (stride w = EMGSS_UKF_WT_LD(n)) <- cg sum_c dz_c[jj] L[:,c] with
 * dz_c = Z_{c+1} - Z_{n+c+1}: Pxz's column jj, then zeros. The w accumulators of a row stay in
 * registers (w is a constant after inlining for w = 4 and 8). L's row c (U = L^T) is zero in
 * the elements r < c and r >= n: adding their +-0 products changes no bit (an accumulator
 * starts at +0 and only sums, so it is never -0; dz is finite, as y is), so every element is
 * the exact sum over c in order, times cg. For the same reason a dz of exactly 0 (an output
 * both points copied from the mean point: the model structure's zeros) is skipped. */
static EMGSS_INLINE void pxz_rows(emgss_real *restrict B, const emgss_real *restrict U,
                                  const emgss_real *restrict Z, size_t n, size_t mu, emgss_real cg,
                                  const size_t w)
{
    for (size_t jj = 0; jj < mu; jj++) {
        emgss_real acc[EMGSS_UKF_WT_LD(EMGSS_UKF_MAX_N)];
        for (size_t t = 0; t < w; t++) acc[t] = EMGSS_R(0.0);
        for (size_t c = 0; c < n; c++) {
            const emgss_real dz = Z[(1 + c) * mu + jj] - Z[(1 + n + c) * mu + jj];
            if (dz == EMGSS_R(0.0)) continue;
            /* from the block of four holding c (the elements before it are zero) */
            const emgss_real *uc = U + c * w;
            for (size_t t = c & ~(size_t)3u; t + 3 < w; t += 4) {   /* w is a multiple of 4 */
                acc[t] += uc[t] * dz;
                acc[t + 1] += uc[t + 1] * dz;
                acc[t + 2] += uc[t + 2] * dz;
                acc[t + 3] += uc[t + 3] * dz;
            }
        }
        for (size_t t = 0; t < w; t++) B[jj * w + t] = acc[t] * cg;
    }
}

/* Update step 4: Pxz = sum Wc_i (X_i - x-)(Z_i - zp)^T, transposed, into k->Wt: row jj
 * (stride EMGSS_UKF_WT_LD(n)) holds Pxz's column jj in its elements 0..n-1, then zeros (the
 * columns up to the stride, for solve_gain; element n is set there). */
static void cross_cov(emgss_ukf *k, const emgss_real *X, size_t mu, int reuse)
{
    const size_t n = k->n, ns = 2 * n + 1, ld = EMGSS_UKF_WT_LD(n);
    const emgss_real *Z = k->sigmas_fh;
    emgss_real *B = k->Wt;
    if (!reuse) {
        /* Re-drawn points: X_0 - x- = 0 and X_{c+1} - x- = -(X_{n+c+1} - x-) = gamma L[:,c], so
         * Pxz = Wc_1 gamma sum_c L[:,c] (Z_{c+1} - Z_{n+c+1})^T (zp cancels): n^2 m/2 MACs
         * instead of (2n+1) n m. Each element sums over c in order, then is scaled. */
        const emgss_real cg = k->cg;
        /* ld <= LD_MAX: the widths a build's capacity cannot reach are not compiled in */
        if (ld == 4 || LD_MAX == 4) pxz_rows(B, k->L, Z, n, mu, cg, 4);
        else if (ld == 8 || LD_MAX == 8) pxz_rows(B, k->L, Z, n, mu, cg, 8);
        else pxz_rows(B, k->L, Z, n, mu, cg, ld);
    } else {
        for (size_t t = 0; t < mu * ld; t++) B[t] = EMGSS_R(0.0);
        emgss_real *dx = k->xn;   /* scratch until posterior writes x+ */
        for (size_t i = 0; i < ns; i++) {
            const emgss_real w = k->Wc[i];
            for (size_t r = 0; r < n; r++) dx[r] = w * (X[i * n + r] - k->x[r]);
            const emgss_real *zi = Z + i * mu;
            for (size_t jj = 0; jj < mu; jj++) {
                const emgss_real dzj = zi[jj] - k->zp[jj];
                emgss_real *bj = B + jj * ld;
                for (size_t r = 0; r < n; r++) bj[r] += dx[r] * dzj;
            }
        }
    }
}

/* Update step 5: W = Pxz Ls^-T (row r: Ls w = Pxz_r), v = Ls^-1 y. Then K y = W v,
 * K S K^T = W W^T. The n + 1 right-hand sides are solved together, four per sweep over Ls:
 * B = [Pxz^T | y | 0] in k->Wt (cross_cov wrote all of it but y) becomes [W^T | v | 0]. Each
 * column sees the operations of a single solve, in the same order (bit-identical). The zero
 * columns stay +0 (0 - l*0 = +0, 0 * 1/Ls_ii = +0). Returns NIS = v^T v. */
static emgss_real solve_gain(emgss_ukf *k, size_t mu)
{
    const size_t n = k->n, ld = EMGSS_UKF_WT_LD(n);
    emgss_real *B = k->Wt;
    for (size_t jj = 0; jj < mu; jj++) B[jj * ld + n] = k->y[jj];
    size_t cb = 0;
    for (; LD_MAX >= 8 && cb + 8 <= ld; cb += 8) emgss__solve_fwd8(k->S, mu, EMGSS__PACKED, k->S_inv_diag, B + cb, ld);
    for (; cb < ld; cb += 4) emgss__solve_fwd4(k->S, mu, EMGSS__PACKED, k->S_inv_diag, B + cb, ld);
    emgss_real nis = EMGSS_R(0.0);
    for (size_t jj = 0; jj < mu; jj++) nis += B[jj * ld + n] * B[jj * ld + n];
    return nis;
}

/* Update step 6: the candidate posterior x+ = x- + W v into k->xn and the upper triangle of
 * P+ = P- - W W^T into k->Pn. Returns EMGSS_ENUMERIC when x+ or nis is not finite. */
static emgss_status posterior(emgss_ukf *k, size_t mu, emgss_real nis)
{
    const size_t n = k->n, ld = EMGSS_UKF_WT_LD(n);
    const emgss_real *B = k->Wt;
    /* x+ = x- + W v: s_r = sum_jj W_r,jj v_jj summed over jj in order, for all r at once. */
    emgss_real *s = k->xn;
    for (size_t r = 0; r < n; r++) s[r] = EMGSS_R(0.0);
    for (size_t jj = 0; jj < mu; jj++) {
        const emgss_real *bj = B + jj * ld;
        const emgss_real vj = bj[n];
        for (size_t r = 0; r < n; r++) s[r] += bj[r] * vj;
    }
    for (size_t r = 0; r < n; r++) s[r] = k->x[r] + s[r];
    if (!all_finite(k->xn, n) || !emgss_isfinite(nis)) return EMGSS_ENUMERIC;
    /* P+ = P- - W W^T (element (r, c), c <= r, stored at (c, r) in the upper triangle, then
     * mirrored: exactly symmetric). (W W^T)_rc is summed
     * over jj in order, four columns c at a time (a block may reach past r or into the zero
     * columns: computed, not stored). */
    for (size_t r = 0; r < n; r++) {
        for (size_t c0 = 0; c0 <= r; c0 += 4) {
            emgss_real t0 = EMGSS_R(0.0), t1 = EMGSS_R(0.0), t2 = EMGSS_R(0.0), t3 = EMGSS_R(0.0);
            for (size_t jj = 0; jj < mu; jj++) {
                const emgss_real *bj = B + jj * ld;
                const emgss_real wr = bj[r];
                t0 += wr * bj[c0];
                t1 += wr * bj[c0 + 1];
                t2 += wr * bj[c0 + 2];
                t3 += wr * bj[c0 + 3];
            }
            const emgss_real t[4] = {t0, t1, t2, t3};
            const size_t ce = (r + 1 < c0 + 4) ? r + 1 : c0 + 4;
            for (size_t c = c0; c < ce; c++) k->Pn[c * n + r] = k->P[r * n + c] - t[c - c0];
        }
    }
    return EMGSS_OK;
}

emgss_status emgss_ukf_update_masked(emgss_ukf *k, const emgss_real *z, const emgss_real *R,
                                     emgss_ukf_rform rform, const uint8_t *present)
{
    EMGSS_ASSERT(k != NULL && z != NULL && R != NULL);
    const size_t n = k->n, ns = 2 * n + 1;
    const size_t mu = used_channels(k, z, present);
    if (mu == (size_t)-1) return EMGSS_ENUMERIC;
    if (mu == 0) {
        k->m_used = 0;
        k->nis = EMGSS_R(0.0);
        k->diag_ok = 0;   /* no S, no gain: get_S / get_gain write nothing */
        return EMGSS_OK;
    }

    /* Sigma points for h: re-drawn from (x-, P-) (default, filterpy), or the propagated ones. */
    const int reuse = (k->sigma_mode == EMGSS_UKF_SIGMA_REUSE) && k->sigf_ok;
    const emgss_real *X;
    if (reuse) {
        /* the propagated points move to sigmas first: h's outputs overwrite them */
        if (k->sigf_ok == 1) memcpy(k->sigmas, k->sigmas_fh, ns * n * sizeof k->sigmas[0]);
        k->sigf_ok = 2;
        X = k->sigmas;
    } else {
        emgss_status st = ensure_factor(k);
        if (st != EMGSS_OK) return st;
        draw_sigmas(k);
        X = k->sigmas;
    }
    emgss_status st = eval_h(k, X, mu, k->h_part && !reuse);
    if (st != EMGSS_OK) return st;

    /* zp, y = z - zp. */
    weighted_mean(k, k->sigmas_fh, ns, mu, k->zp);
    for (size_t jj = 0; jj < mu; jj++) k->y[jj] = z[k->idx[jj]] - k->zp[jj];
    if (!all_finite(k->y, mu)) return EMGSS_ENUMERIC;

    /* From here on S and [W^T | v] are overwritten: the last successful update's S and gain
     * are gone until this update succeeds (emgss_ukf_get_S returns 0 meanwhile). */
    k->diag_ok = 0;
    if (innovation_cov(k, mu, R, rform) != EMGSS_OK) return EMGSS_ENUMERIC;
    cross_cov(k, X, mu, reuse);
    const emgss_real nis = solve_gain(k, mu);
    if (posterior(k, mu, nis) != EMGSS_OK) return EMGSS_ENUMERIC;
    /* Factorise P+ now: validates it and is the factor the next predict needs. */
    if (factor_candidate(k) != EMGSS_OK) return EMGSS_ENUMERIC;
    commit(k, 1);
    k->sigf_ok = 0;
    k->m_used = mu;
    k->nis = nis;
    k->diag_ok = 1;
    return EMGSS_OK;
}

size_t emgss_ukf_get_S(const emgss_ukf *k, emgss_real *S_out)
{
    EMGSS_ASSERT(k != NULL && S_out != NULL);
    if (!k->diag_ok) return 0;
    const size_t mu = k->m_used;
    const emgss_real *U = k->S;   /* U = L^T in the upper triangle, packed */
    for (size_t a = 0; a < mu; a++)
        for (size_t b = 0; b <= a; b++) {
            emgss_real s = EMGSS_R(0.0);
            for (size_t c = 0; c <= b; c++) {
                const emgss_real *uc = U + emgss__row_off(c, mu, EMGSS__PACKED);
                s += uc[a] * uc[b];
            }
            S_out[a * mu + b] = s;
            S_out[b * mu + a] = s;
        }
    return mu;
}

size_t emgss_ukf_get_gain(const emgss_ukf *k, emgss_real *K_out)
{
    EMGSS_ASSERT(k != NULL && K_out != NULL);
    if (!k->diag_ok) return 0;
    const size_t n = k->n, mu = k->m_used;
    /* K = W Ls^-1: row r solves Ls^T k_r = w_r (w_r is column r of k->Wt; Ls^T = U). */
    const size_t ld = EMGSS_UKF_WT_LD(n);
    for (size_t r = 0; r < n; r++) {
        for (size_t jj = 0; jj < mu; jj++) K_out[r * mu + jj] = k->Wt[jj * ld + r];
        emgss__solve_bwd(k->S, mu, EMGSS__PACKED, k->S_inv_diag, K_out + r * mu);
    }
    return mu;
}
