/* SPDX-License-Identifier: MIT */
/* calib_ridge.c: calibration step 6: the ridge read-outs, lambda and quadratic terms by blocked CV (calib_internal.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "calib_internal.h"

#define RIDGE_QOFF EMGSS__CALIB_RIDGE_QOFF
#define N_FOLD 4u
#define N_LAMBDA 5u
#define NQ_GRID 6u
static const double lambdas[N_LAMBDA] = {1e-4, 1e-3, 1e-2, 1e-1, 1.0};
static const unsigned nq_grid[NQ_GRID - 1] = {0, 2, 4, 8, 16};

/* Ridge sensor: standardised lagged log-features -> theta_j. */
static int ridge_row(const emgss__calib_td *t, size_t k, size_t nz, unsigned lags, unsigned step, double *row)
{
    size_t span = (size_t)(lags - 1u) * step;
    if (k < span) return 0;
    for (unsigned l = 0; l < lags; l++) {
        memcpy(row + (size_t)l * nz, t->lz + (k - (size_t)l * step) * nz, nz * sizeof *row);
    }
    return 1;
}

/* Row of the velocity read-out: differences of consecutive lags, d_l = x(k - l s) -
 * x(k - (l + 1) s), l = 0..L-2, so that the read-out's weights over the lags of every feature
 * sum to zero (a constant offset of a feature, e.g. a gain change, gives no velocity). */
static int ridge_row_diff(const emgss__calib_td *t, size_t k, size_t nz, unsigned lags, unsigned step, double *row)
{
    size_t span = (size_t)(lags - 1u) * step;
    if (k < span) return 0;
    for (unsigned l = 0; l + 1 < lags; l++) {
        const double *x0 = t->lz + (k - (size_t)l * step) * nz, *x1 = t->lz + (k - (size_t)(l + 1) * step) * nz;
        for (size_t i = 0; i < nz; i++) row[(size_t)l * nz + i] = x0[i] - x1[i];
    }
    return 1;
}

void emgss__calib_ridge_put(const emgss_real *src, emgss_real *w, emgss_real *wq)
{
    memcpy(w, src, RIDGE_QOFF * sizeof *w);
    if (wq) memcpy(wq, src + RIDGE_QOFF, EMGSS_EST_RIDGE_QMAX * sizeof *wq);
}

/* Lag weights of the solved ridge columns: as they are (angle) or from the lag differences
 * (velocity: sum_l c_l (x_l - x_{l+1}) = sum_l (c_l - c_{l-1}) x_l, c_{-1} = c_{L-1} = 0);
 * the angle's nq nz quadratic columns follow its L nz linear ones. */
static void ridge_store(const double *wj, int vel, unsigned lags, unsigned nq, size_t nz, emgss_real *dst)
{
    memset(dst, 0, sizeof(emgss__calib_wrow));
    dst[0] = (emgss_real)wj[0];
    for (size_t i = 0; !vel && i < (size_t)nq * nz; i++) dst[RIDGE_QOFF + i] = (emgss_real)wj[1 + (size_t)lags * nz + i];
    for (unsigned l = 0; l < lags; l++)
        for (size_t i = 0; i < nz; i++) {
            double v;
            if (!vel) v = wj[1 + (size_t)l * nz + i];
            else v = (l + 1 < lags ? wj[1 + (size_t)l * nz + i] : 0.0) - (l > 0 ? wj[1 + (size_t)(l - 1) * nz + i] : 0.0);
            dst[1 + (size_t)l * nz + i] = (emgss_real)v;
        }
}

/* One ridge problem: its shape, the rows' layout and the candidate models. */
typedef struct ridge_prob {
    const emgss__calib_td *td;
    size_t n_trials, nz, p1, ahead, span;
    unsigned nt, nj, lags, step, nq, lead;
    int vel;
    size_t n_sub, psub[NQ_GRID];  /* candidate models: the leading psub[u] columns */
    unsigned nqc[NQ_GRID];        /* their number of squared lags */
    int relax;                    /* the fallback: CV quarters without training rows left out */
    uint8_t skip[N_FOLD];         /* relax: quarter f left out of the CV (no training row) */
    size_t q_rows[N_FOLD];        /* rows in each quarter */
} ridge_prob;

/* The regression row (after the constant) of frame k of trial t, 0 when k has no row: the
 * lags, then the squares of the nq most recent lags; or the lag differences (vel); and its
 * targets y[nj] (joint j % nt, (j / nt) lead frames ahead). */
static int ridge_row_at(const ridge_prob *r, size_t t, size_t k, double *row, double *y)
{
    const emgss__calib_td *d = &r->td[t];
    if (!d->use[k]) return 0;
    if (r->vel) {
        if (!ridge_row_diff(d, k, r->nz, r->lags, r->step, row)) return 0;
    } else {
        if (!ridge_row(d, k, r->nz, r->lags, r->step, row)) return 0;
        for (size_t i = 0; i < (size_t)r->nq * r->nz; i++) row[(size_t)r->lags * r->nz + i] = row[i] * row[i];
    }
    if (r->ahead && (k + r->ahead >= d->nf || !d->use[k + r->ahead])) return 0;
    const double *tgt = r->vel ? d->thd : d->th;
    for (unsigned j = 0; j < r->nj; j++) y[j] = tgt[(k + (j / r->nt) * r->lead) * r->nt + j % r->nt];
    return 1;
}

/* One pass. Every usable frame goes into the full sums (acc[N_FOLD]) and into the sums of the
 * quarter it lies in (acc[fk]); frames within a ridge span of a quarter's boundaries (whose
 * history could overlap it) also go into that quarter's margin sums (mrg[f]). The training
 * sums of fold f are then full - quarter f - margin f: two rank-1 updates per frame instead
 * of one per fold. All joints share X. Returns the rows used. */
static size_t ridge_accumulate(ridge_prob *r, double *row, emgss_lsq *acc, emgss_lsq *mrg)
{
    size_t n_used = 0;
    for (size_t t = 0; t < r->n_trials; t++) {
        const size_t nf = r->td[t].nf;
        for (size_t k = 0; k < nf; k++) {
            double y[EMGSS__CALIB_NJ];
            if (!ridge_row_at(r, t, k, row + 1, y)) continue;
            row[0] = 1.0;
            unsigned fk = (unsigned)(k * N_FOLD / nf);
            emgss__lsq_add(&acc[fk], row, y, 1.0);
            for (unsigned f = 0; f < N_FOLD; f++) {
                if (f == fk) continue;
                size_t lo = f * nf / N_FOLD, hi = (f + 1) * nf / N_FOLD;
                if (k + r->span >= lo && k < hi + r->span) emgss__lsq_add(&mrg[f], row, y, 1.0);
            }
            emgss__lsq_add(&acc[N_FOLD], row, y, 1.0);
            r->q_rows[fk]++;
            n_used++;
        }
    }
    for (unsigned f = 0; f < N_FOLD; f++) {
        emgss__lsq_train_of(&acc[N_FOLD], &acc[f], &mrg[f]);
        /* relax: a quarter whose training sums hold no row (on a short trial every row may
         * lie in the quarter or its margin) cannot be cross-validated; it is left out */
        r->skip[f] = (uint8_t)(r->relax && acc[f].n == 0);
        if (r->skip[f]) n_used -= r->q_rows[f];
    }
    return n_used;
}

/* Adds to err[u][j] the squared errors over quarter f of the candidate solutions w
 * ([n_sub][nj][p1]). */
static void ridge_fold_err(const ridge_prob *r, unsigned f, const double *w, double *row,
                           double (*err)[EMGSS__CALIB_NJ])
{
    for (size_t t = 0; t < r->n_trials; t++) {
        const size_t nf = r->td[t].nf;
        for (size_t k = f * nf / N_FOLD; k < (f + 1) * nf / N_FOLD; k++) {
            double y[EMGSS__CALIB_NJ];
            if (!ridge_row_at(r, t, k, row + 1, y)) continue;
            for (size_t u = 0; u < r->n_sub; u++)
                for (unsigned j = 0; j < r->nj; j++) {
                    const double *wj = w + (u * r->nj + j) * r->p1;
                    double yh = wj[0];
                    for (size_t i = 1; i < r->psub[u]; i++) yh += wj[i] * row[i];
                    double e = yh - y[j];
                    err[u][j] += e * e;
                }
        }
    }
}

/* One lambda and one nq' for all joints: the least total CV error over the lead-0 read-outs
 * (ties: the smaller lambda, then the fewer quadratic terms). Returns the least error. */
static double ridge_pick(const double (*cv_err)[NQ_GRID][EMGSS__CALIB_NJ], size_t n_sub, unsigned nt, unsigned *best,
                         unsigned *bu)
{
    double best_err = (double)INFINITY;
    *best = *bu = 0;
    for (unsigned li = 0; li < N_LAMBDA; li++)
        for (unsigned u = 0; u < n_sub; u++) {
            double s = 0.0;
            for (unsigned j = 0; j < nt; j++) s += cv_err[li][u][j];
            if (s < best_err) { best_err = s; *best = li; *bu = u; }
        }
    return best_err;
}

/* The CV errors of every (lambda, candidate) into cv_err, the solutions into wall. */
static emgss_status ridge_cv(const ridge_prob *r, emgss_lsq *acc, double *wall, double *row,
                             double (*cv_err)[NQ_GRID][EMGSS__CALIB_NJ])
{
    const size_t wsz = r->n_sub * r->nj * r->p1;
    for (unsigned li = 0; li < N_LAMBDA; li++)
        for (unsigned f = 0; f < N_FOLD; f++) {
            double *w = wall + (li * N_FOLD + f) * wsz;
            if (r->skip[f]) continue;
            emgss_status st = emgss__lsq_solve_nested(&acc[f], lambdas[li], r->n_sub, r->psub, w);
            if (st == EMGSS_ENOMEM) return st;   /* a singular lambda only drops out */
            if (st != EMGSS_OK) {
                for (size_t u = 0; u < r->n_sub; u++)
                    for (unsigned j = 0; j < r->nj; j++) cv_err[li][u][j] = (double)INFINITY;
                continue;
            }
            ridge_fold_err(r, f, w, row, cv_err[li]);
        }
    return EMGSS_OK;
}

/* The fit with the problem's accumulators (allocated by the caller). */
static emgss_status ridge_solve(ridge_prob *r, emgss_lsq *acc, emgss_lsq *mrg, double *row, double *wall,
                                emgss__calib_wrow *w_out, double *var_out, double *lambda_out, unsigned *nq_out,
                                emgss__calib_wrow (*fold_w)[EMGSS__CALIB_NJ])
{
    double cv_err[N_LAMBDA][NQ_GRID][EMGSS__CALIB_NJ];
    memset(cv_err, 0, sizeof cv_err);
    const size_t wsz = r->n_sub * r->nj * r->p1, p1 = r->p1;
    size_t n_used = ridge_accumulate(r, row, acc, mrg);
    if (n_used == 0) return EMGSS_ENUMERIC;
    emgss_status st = ridge_cv(r, acc, wall, row, cv_err);
    if (st != EMGSS_OK) return st;
    unsigned best, bu;
    if (!isfinite(ridge_pick((const double (*)[NQ_GRID][EMGSS__CALIB_NJ])cv_err, r->n_sub, r->nt, &best, &bu)))
        return EMGSS_ENUMERIC;
    double *w = wall + N_LAMBDA * N_FOLD * wsz;
    st = emgss__lsq_solve_nested(&acc[N_FOLD], lambdas[best], 1, &r->psub[bu], w);
    if (st != EMGSS_OK) return st;
    for (unsigned j = 0; j < r->nj; j++) {
        ridge_store(w + j * p1, r->vel, r->lags, r->nqc[bu], r->nz, w_out[j]);
        var_out[j] = cv_err[best][bu][j] / (double)n_used;
    }
    *lambda_out = lambdas[best];
    *nq_out = r->nqc[bu];
    /* the read-outs of the CV folds at the chosen lambda and nq' (for the Q selection) */
    if (fold_w)
        for (unsigned f = 0; f < N_FOLD; f++) {
            /* a quarter left out of the CV: the full read-out stands in (its scoring is
             * skipped by the estimator CV, emgss__calib_readout_fits.skip) */
            w = r->skip[f] ? wall + N_LAMBDA * N_FOLD * wsz : wall + (best * N_FOLD + f) * wsz + (size_t)bu * r->nj * p1;
            for (unsigned j = 0; j < r->nj; j++) ridge_store(w + j * p1, r->vel, r->lags, r->nqc[bu], r->nz, fold_w[f][j]);
        }
    return EMGSS_OK;
}

/* One ridge read-out per joint from the lagged log-features, lambda by blocked 4-fold CV.
 * vel = 0: theta_j from the lags (L nz columns) and the squares of the nq' most recent lags
 * (nq' nz columns), nq' chosen with lambda by the same CV from {0, 2, 4, 8, 16} up to nq (and
 * nq itself); vel = 1: thd_j from the lag differences ((L - 1) nz columns), mapped back to lag
 * weights. Writes w[j] (emgss_real, wrow layout), var[j] (the CV mean squared error),
 * *lambda, *nq_out (the chosen nq'; 0 for vel).
 * nc > 1: nc read-outs per joint of the target c lead frames ahead (c = 0..nc-1), fitted on the
 * same rows and at the same lambda and nq' (chosen on the lead-0 read-outs): w, var and fold_w
 * then hold nc nt entries, [c nt + j] the read-out of joint j at lead c lead (nc nt <= 4). */
emgss_status emgss__calib_fit_ridge(const emgss_est_cfg *b, const emgss__calib_td *td, size_t n_trials, unsigned nt,
                                    unsigned lags, unsigned step, int vel, unsigned nq, unsigned lead, unsigned nc,
                                    emgss__calib_wrow *w_out, double *var_out, double *lambda_out, unsigned *nq_out,
                                    emgss__calib_wrow (*fold_w)[EMGSS__CALIB_NJ])
{
    return emgss__calib_fit_ridge_ex(b, td, n_trials, nt, lags, step, vel, nq, lead, nc, 0, w_out, var_out, lambda_out,
                                     nq_out, fold_w, NULL);
}

emgss_status emgss__calib_fit_ridge_ex(const emgss_est_cfg *b, const emgss__calib_td *td, size_t n_trials,
                                       unsigned nt, unsigned lags, unsigned step, int vel, unsigned nq, unsigned lead,
                                       unsigned nc, int relax, emgss__calib_wrow *w_out, double *var_out,
                                       double *lambda_out, unsigned *nq_out,
                                       emgss__calib_wrow (*fold_w)[EMGSS__CALIB_NJ], uint8_t *skip_out)
{
    ridge_prob r;
    memset(&r, 0, sizeof r);
    r.relax = relax;
    if (nc < 1 || lead == 0) nc = 1;
    r.td = td; r.n_trials = n_trials; r.nt = nt; r.lags = lags; r.step = step; r.vel = vel; r.lead = lead;
    r.nj = nc * nt;                                /* right-hand sides */
    r.ahead = (size_t)(nc - 1u) * lead;            /* the farthest target */
    r.nz = (size_t)b->n_ch * b->n_feat;
    const size_t pl = (size_t)lags * r.nz;
    if (vel) nq = 0;
    r.nq = nq;
    const size_t p = (vel ? pl - r.nz : pl) + (size_t)nq * r.nz;
    r.p1 = p + 1;
    if (r.p1 > EMGSS_LSQ_MAX_P || pl > EMGSS_EST_RIDGE_MAX || r.nj > EMGSS_LSQ_MAX_RHS || (vel && lags < 2) ||
        nq > lags || (size_t)nq * r.nz > EMGSS_EST_RIDGE_QMAX)
        return EMGSS_EINVAL;
    r.span = (size_t)(lags - 1u) * step + 1u;
    /* the candidate models: the leading 1 + p - (nq - nq') nz columns */
    for (unsigned g = 0; g < NQ_GRID - 1; g++)
        if (nq_grid[g] < nq) { r.nqc[r.n_sub] = nq_grid[g]; r.psub[r.n_sub++] = r.p1 - (size_t)(nq - nq_grid[g]) * r.nz; }
    r.nqc[r.n_sub] = nq;
    r.psub[r.n_sub++] = r.p1;
    /* wall: the solutions of every (lambda, fold) (the folds' read-outs at the chosen point
     * are among them), then the final one */
    const size_t wsz = r.n_sub * r.nj * r.p1;
    double *row = emgss__calib_malloc(r.p1, sizeof *row);
    double *wall = emgss__calib_malloc((N_LAMBDA * N_FOLD + 1) * wsz, sizeof *wall);
    emgss_lsq acc[N_FOLD + 1], mrg[N_FOLD];
    memset(acc, 0, sizeof acc);
    memset(mrg, 0, sizeof mrg);
    emgss_status st = row && wall ? EMGSS_OK : EMGSS_ENOMEM;
    for (unsigned f = 0; f <= N_FOLD && st == EMGSS_OK; f++) {
        st = emgss__lsq_init(&acc[f], r.p1, r.nj);
        if (st == EMGSS_OK) emgss__lsq_clear(&acc[f], r.p1);
        if (st == EMGSS_OK && f < N_FOLD) st = emgss__lsq_init(&mrg[f], r.p1, r.nj);
        if (st == EMGSS_OK && f < N_FOLD) emgss__lsq_clear(&mrg[f], r.p1);
    }
    if (st == EMGSS_OK) st = ridge_solve(&r, acc, mrg, row, wall, w_out, var_out, lambda_out, nq_out, fold_w);
    if (st == EMGSS_OK && skip_out)
        for (unsigned f = 0; f < N_FOLD; f++) skip_out[f] = (uint8_t)(skip_out[f] | r.skip[f]);
    for (unsigned f = 0; f <= N_FOLD; f++) {
        if (acc[f].xtx) emgss__lsq_free(&acc[f]);
        if (f < N_FOLD && mrg[f].xtx) emgss__lsq_free(&mrg[f]);
    }
    free(row);
    free(wall);
    return st;
}

void emgss__calib_readout_layout(emgss__calib_ctx *c, emgss_est_cfg *out)
{
    out->ridge.n_lags = 0;
    out->ridge.vel = 0;
    out->ridge.n_quad = 0;
    if (c->opt.model != EMGSS_CALIB_EMGSS || c->opt.ridge_lags == 0) return;
    /* fewer lags when channels x features x lags would exceed the estimator's capacity */
    if ((size_t)c->opt.ridge_lags * c->nz > EMGSS_EST_RIDGE_MAX) c->opt.ridge_lags = (unsigned)(EMGSS_EST_RIDGE_MAX / c->nz);
    out->ridge.n_lags = (uint8_t)c->opt.ridge_lags;
    out->ridge.lag_step = (uint8_t)(c->opt.ridge_lag_step ? c->opt.ridge_lag_step : 1u);
    out->ridge.vel = (uint8_t)(c->opt.ridge_vel && c->opt.ridge_lags >= 2);
}

/* The velocity read-outs (and their lead candidates) into out and rf. */
static emgss_status velocity_readouts(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits *rf,
                                      emgss__calib_wrow *wr, double *var, int relax)
{
    const unsigned nj = c->nj, step = out->ridge.lag_step;
    unsigned nq_v = 0;
    emgss_status st = emgss__calib_fit_ridge_ex(c->base, c->td, c->n_trials, nj, c->opt.ridge_lags, step, 1, 0,
                                                rf->lead, rf->n_lc, relax, wr, var, &c->rep->ridge_vel_lambda, &nq_v,
                                                rf->fold_v, rf->skip);
    if (st == EMGSS_ENOMEM) return emgss__calib_fail(c, st, "read-outs: out of memory (velocity read-out)", -1);
    if (st != EMGSS_OK) return emgss__calib_fail(c, st, "read-outs: the velocity read-out fit (no usable row, or singular)", -1);
    for (unsigned j = 0; j < nj; j++) emgss__calib_ridge_put(wr[j], out->ridge.wv[j], NULL);
    if (rf->lead) {
        memcpy(rf->lead_v, wr + nj, (rf->n_lc - 1u) * nj * sizeof *wr);
        for (unsigned j = 0; j < (rf->n_lc - 1u) * nj; j++) rf->lead_var_v[j] = var[nj + j] > 1e-6 ? var[nj + j] : 1e-6;
    }
    for (unsigned j = 0; j < nj; j++) {
        out->ridge.vel_var[j] = (emgss_real)(var[j] > 1e-6 ? var[j] : 1e-6);
        c->rep->ridge_vel_cv_rmse_rad_s[j] = sqrt(var[j]);
    }
    return EMGSS_OK;
}

/* The read-outs with c->opt.ridge_lags lags; relax: CV quarters without training rows left out. */
static emgss_status readouts_with(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits *rf, int relax)
{
    const unsigned nj = c->nj, lags = c->opt.ridge_lags, step = out->ridge.lag_step;
    double var[EMGSS__CALIB_NJ];
    emgss__calib_wrow wr[EMGSS__CALIB_NJ];
    /* the lead candidate read-outs: 2 nj right-hand sides must fit */
    rf->lead = c->opt.ridge_lead && 2u * nj <= EMGSS_LSQ_MAX_RHS ? c->opt.ridge_lead : 0u;
    rf->n_lc = rf->lead ? (3u * nj <= EMGSS_LSQ_MAX_RHS ? 3u : 2u) : 1u; /* leads 0, lead (, 2 lead) */
    /* quadratic terms on at most the lags that fit the estimator's capacity */
    unsigned nq = c->opt.ridge_quad < lags ? c->opt.ridge_quad : lags;
    if ((size_t)nq * c->nz > EMGSS_EST_RIDGE_QMAX) nq = (unsigned)(EMGSS_EST_RIDGE_QMAX / c->nz);
    memset(rf->skip, 0, sizeof rf->skip);
    emgss_status st = emgss__calib_fit_ridge_ex(c->base, c->td, c->n_trials, nj, lags, step, 0, nq, rf->lead, rf->n_lc,
                                                relax, wr, var, &c->rep->ridge_lambda, &nq, rf->fold_a, rf->skip);
    if (st == EMGSS_ENOMEM) return emgss__calib_fail(c, st, "read-outs: out of memory (angle read-out)", -1);
    if (st != EMGSS_OK) return emgss__calib_fail(c, st, "read-outs: the angle read-out fit (no usable row, or singular)", -1);
    out->ridge.n_quad = (uint8_t)nq;
    for (unsigned j = 0; j < nj; j++) emgss__calib_ridge_put(wr[j], out->ridge.w[j], out->ridge.wq[j]);
    if (rf->lead) {
        memcpy(rf->lead_a, wr + nj, (rf->n_lc - 1u) * nj * sizeof *wr);
        for (unsigned j = 0; j < (rf->n_lc - 1u) * nj; j++) rf->lead_var_a[j] = var[nj + j] > 1e-8 ? var[nj + j] : 1e-8;
    }
    for (unsigned j = 0; j < nj; j++) {
        out->ridge.var_rad2[j] = (emgss_real)(var[j] > 1e-8 ? var[j] : 1e-8);
        c->rep->ridge_cv_rmse_rad[j] = sqrt(var[j]);
    }
    if (out->ridge.vel && (st = velocity_readouts(c, out, rf, wr, var, relax)) != EMGSS_OK) return st;
    const size_t m = emgss_est_meas_len(out);
    for (unsigned j = 0; j < nj; j++) {
        size_t i = c->nz + j;
        out->R[i * m + i] = out->ridge.var_rad2[j];
        if (out->ridge.vel) {
            i = c->nz + nj + j;
            out->R[i * m + i] = out->ridge.vel_var[j];
        }
    }
    return EMGSS_OK;
}

emgss_status emgss__calib_readouts(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits *rf)
{
    emgss_status st = readouts_with(c, out, rf, 0);
    if (st != EMGSS_ENUMERIC) return st;
    /* the fallbacks, only where the fit above failed (docs/calibration.md 2.12): first the
     * CV quarters that have no training row (a short trial: every row lies in the quarter or
     * within a read-out span of it) are left out of the CV; then half the lags, down to 2 */
    emgss__calib_unfail(c);
    st = readouts_with(c, out, rf, 1);
    if (st == EMGSS_OK) {
        emgss__calib_note(c, "read-outs: CV quarters without training rows left out of the lambda choice");
        return st;
    }
    while (st == EMGSS_ENUMERIC && c->opt.ridge_lags > 2) {
        emgss__calib_unfail(c);
        c->opt.ridge_lags /= 2;
        out->ridge.n_lags = (uint8_t)c->opt.ridge_lags;
        st = readouts_with(c, out, rf, 1);
        if (st == EMGSS_OK)
            emgss__calib_note(c, "read-outs: too few rows for the read-out's lags: fewer lags (report ridge_lags)");
    }
    return st;
}
