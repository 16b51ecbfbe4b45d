/* SPDX-License-Identifier: MIT */
/* calib_kread.c: calibration step 6b: the kernel angle read-out (kread.h), its prototypes, spread and use by the read-out's blocked CV (calib_internal.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "calib_internal.h"

#define N_FOLD 4u
#define N_KGRID 3u
#define N_SGRID 7u
#define KM_ITER 12u         /* Lloyd iterations of the prototypes' k-means */
#define KM_ROWS 3000u       /* rows the k-means sees at most (evenly strided) */
#define KR_LAGS 10u         /* lags of the kernel read-out at most */
static const unsigned k_grid[N_KGRID] = {16, 32, 64};
/* the spread sigma = s_grid[g] sqrt(dim) in standardised units (the GRNN baseline's scale) */
static const double s_grid[N_SGRID] = {0.05, 0.07, 0.1, 0.14, 0.2, 0.3, 0.5};

/* The rows: every frame with a history for both read-outs. */
typedef struct kr_rows {
    size_t n, dim, nz;  /* rows, inputs per row (lags nz), measurement features per frame */
    unsigned nj, lags, step;
    double *x;          /* [n dim] lagged log-features, lag-major, each over its sd (standardised) */
    double *y;          /* [n nj] smoothed angle, rad */
    double *rp;         /* [N_FOLD n nj] ridge angle of fold f's read-out */
    uint8_t *q;         /* [n] CV quarter of the row */
    uint8_t *mrg;       /* [n] bit f: within a read-out span of quarter f (not in its training) */
    double sd[EMGSS_KREAD_DIM_LEN]; /* per input: the log-feature's sd over the rows */
} kr_rows;

/* The ridge angle read-out w (wrow layout, n_quad squared lags) of the history ending at k. */
static double ridge_at(const emgss_real *w, const emgss__calib_td *d, size_t k, size_t nz, unsigned lags,
                       unsigned step, unsigned nq)
{
    double s = (double)w[0];
    for (unsigned l = 0; l < lags; l++) {
        const double *x = d->lz + (k - (size_t)l * step) * nz;
        for (size_t i = 0; i < nz; i++) {
            s += (double)w[1 + (size_t)l * nz + i] * x[i];
            if (l < nq) s += (double)w[EMGSS__CALIB_RIDGE_QOFF + (size_t)l * nz + i] * x[i] * x[i];
        }
    }
    return s;
}

static void rows_free(kr_rows *r)
{
    free(r->x); free(r->y); free(r->rp); free(r->q); free(r->mrg);
    memset(r, 0, sizeof *r);
}

/* Rows of every trial (pass 0 counts, pass 1 fills). */
static emgss_status rows_make(const emgss__calib_ctx *c, const emgss_est_cfg *out,
                              const emgss__calib_readout_fits *rf, kr_rows *r)
{
    const size_t nz = c->nz, rspan = EMGSS_RIDGE_SPAN(out->ridge.n_lags, out->ridge.lag_step);
    const size_t kspan = ((size_t)r->lags - 1u) * r->step + 1u, span = rspan > kspan ? rspan : kspan;
    const unsigned nj = c->nj, rstep = out->ridge.lag_step ? out->ridge.lag_step : 1u;
    r->nz = nz; r->nj = nj;
    r->dim = (size_t)r->lags * nz;
    for (int pass = 0; pass < 2; pass++) {
        size_t n = 0;
        for (size_t t = 0; t < c->n_trials; t++) {
            const emgss__calib_td *d = &c->td[t];
            for (size_t k = span - 1u; k < d->nf; k++) {
                if (!d->use[k]) continue;
                if (pass) {
                    const unsigned fk = (unsigned)(k * N_FOLD / d->nf);
                    r->q[n] = (uint8_t)fk;
                    r->mrg[n] = 0;
                    for (unsigned f = 0; f < N_FOLD; f++) {
                        const size_t lo = f * d->nf / N_FOLD, hi = (f + 1) * d->nf / N_FOLD;
                        if (f != fk && k + span >= lo && k < hi + span) r->mrg[n] |= (uint8_t)(1u << f);
                    }
                    for (unsigned l = 0; l < r->lags; l++)
                        memcpy(r->x + n * r->dim + l * nz, d->lz + (k - (size_t)l * r->step) * nz, nz * sizeof *r->x);
                    for (unsigned j = 0; j < nj; j++) {
                        r->y[n * nj + j] = d->th[k * nj + j];
                        for (unsigned f = 0; f < N_FOLD; f++)
                            r->rp[(f * r->n + n) * nj + j] =
                                ridge_at(rf->fold_a[f][j], d, k, nz, out->ridge.n_lags, rstep, out->ridge.n_quad);
                    }
                }
                n++;
            }
        }
        if (!pass) {
            r->n = n;
            if (n == 0) return EMGSS_ENUMERIC;
            r->x = emgss__calib_malloc(n * r->dim, sizeof *r->x);
            r->y = emgss__calib_malloc(n * nj, sizeof *r->y);
            r->rp = emgss__calib_malloc(N_FOLD * n * nj, sizeof *r->rp);
            r->q = emgss__calib_malloc(n, 1);
            r->mrg = emgss__calib_malloc(n, 1);
            if (!r->x || !r->y || !r->rp || !r->q || !r->mrg) return EMGSS_ENOMEM;
        }
    }
    for (size_t i = 0; i < r->dim; i++) {
        double m = 0.0, v = 0.0;
        for (size_t n = 0; n < r->n; n++) m += r->x[n * r->dim + i];
        m /= (double)r->n;
        for (size_t n = 0; n < r->n; n++) v += (r->x[n * r->dim + i] - m) * (r->x[n * r->dim + i] - m);
        r->sd[i] = sqrt(v / (double)r->n) > 1e-6 ? sqrt(v / (double)r->n) : 1e-6;
        for (size_t n = 0; n < r->n; n++) r->x[n * r->dim + i] /= r->sd[i];   /* standardised */
    }
    return EMGSS_OK;
}

/* Whether row n trains fold f (f = N_FOLD: every row). */
static int trains(const kr_rows *r, size_t n, unsigned f)
{
    return f == N_FOLD || (r->q[n] != f && !(r->mrg[n] & (1u << f)));
}

/* Squared distance between row x and prototype p, both standardised (no division per input),
 * in four interleaved partial sums (vectorisable): the k-means was most of a calibration. */
static double sdist(const kr_rows *r, const double *x, const double *p)
{
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    size_t i = 0;
    for (; i + 4u <= r->dim; i += 4u)
        for (size_t k = 0; k < 4u; k++) {
            const double e = x[i + k] - p[i + k];
            s[k] += e * e;
        }
    for (; i < r->dim; i++) {
        const double e = x[i] - p[i];
        s[0] += e * e;
    }
    return (s[0] + s[1]) + (s[2] + s[3]);
}

/* k-means of fold f's training rows (f = N_FOLD: every row) into at most K prototypes (C
 * [K dim], standardised like the rows; S [K dim] scratch; at most half the rows); per prototype the row count
 * cnt and the mean angle ym [K nj]; asg [n] scratch. Returns the prototypes kept (the
 * non-empty ones, in front). */
static unsigned kmeans(const kr_rows *r, unsigned f, unsigned K, double *C, double *S, double *cnt, double *ym,
                       size_t *asg)
{
    const size_t dim = r->dim, nj = r->nj;
    size_t nt = 0;
    for (size_t n = 0; n < r->n; n++) nt += (size_t)trains(r, n, f);
    if (nt < 2u * K) K = (unsigned)(nt / 2u);
    if (K == 0) return 0;
    const size_t stride = (nt + KM_ROWS - 1u) / KM_ROWS;
    /* start: K training rows evenly spread over the training rows (deterministic) */
    for (size_t n = 0, i = 0, p = 0; n < r->n && p < K; n++) {
        if (!trains(r, n, f)) continue;
        if (i * K / nt == p) { memcpy(C + p * dim, r->x + n * dim, dim * sizeof *C); p++; }
        i++;
    }
    for (unsigned it = 0; it <= KM_ITER; it++) {
        memset(S, 0, (size_t)K * dim * sizeof *S);
        memset(cnt, 0, K * sizeof *cnt);
        for (size_t n = 0, i = 0; n < r->n; n++) {
            if (!trains(r, n, f)) continue;
            /* the iterations see every stride-th training row; the last pass every row */
            if (it < KM_ITER && i++ % stride) continue;
            double best = (double)INFINITY;
            asg[n] = 0;
            for (unsigned p = 0; p < K; p++) {
                const double d = sdist(r, r->x + n * dim, C + p * dim);
                if (d < best) { best = d; asg[n] = p; }
            }
            cnt[asg[n]] += 1.0;
            for (size_t i2 = 0; i2 < dim; i2++) S[asg[n] * dim + i2] += r->x[n * dim + i2];
        }
        if (it == KM_ITER) break;
        for (unsigned p = 0; p < K; p++)   /* an empty prototype keeps its place */
            if (cnt[p] > 0.0)
                for (size_t i2 = 0; i2 < dim; i2++) C[p * dim + i2] = S[p * dim + i2] / cnt[p];
    }
    /* mean targets over every training row (the last assignment, cnt from it) */
    memset(ym, 0, (size_t)K * nj * sizeof *ym);
    for (size_t n = 0; n < r->n; n++)
        for (size_t j = 0; j < nj && trains(r, n, f); j++) ym[asg[n] * nj + j] += r->y[n * nj + j];
    unsigned kept = 0;   /* compact: drop empty prototypes */
    for (unsigned p = 0; p < K; p++) {
        if (cnt[p] <= 0.0) continue;
        memmove(C + kept * dim, C + p * dim, dim * sizeof *C);
        for (size_t j = 0; j < nj; j++) ym[kept * nj + j] = ym[p * nj + j] / cnt[p];
        cnt[kept++] = cnt[p];
    }
    return kept;
}

/* The candidates' scratch: prototypes, their sums, counts, mean targets, assignments. */
typedef struct kr_fit {
    double C[EMGSS_KREAD_K_LEN * EMGSS_KREAD_DIM_LEN], S[EMGSS_KREAD_K_LEN * EMGSS_KREAD_DIM_LEN];
    double cnt[EMGSS_KREAD_K_LEN], lcnt[EMGSS_KREAD_K_LEN], ym[EMGSS_KREAD_K_LEN * EMGSS__CALIB_NJ];
    unsigned kept;
} kr_fit;

/* m's prototypes from fold f's k-means at K (kmeans()), with the logs of their counts. */
static void fit_protos(const kr_rows *r, unsigned f, unsigned K, kr_fit *m, size_t *asg)
{
    m->kept = kmeans(r, f, K, m->C, m->S, m->cnt, m->ym, asg);
    for (unsigned p = 0; p < m->kept; p++) m->lcnt[p] = log(m->cnt[p]);
}

/* The kernel prediction out[nj] of a row with squared standardised distances d2[kept] to the
 * prototypes, at spread grid point g (kread.h's rule, in double). */
static void nw_predict(const kr_rows *r, const kr_fit *m, const double *d2, unsigned g, double *out)
{
    const double inv = 1.0 / (2.0 * s_grid[g] * s_grid[g] * (double)r->dim);
    double dmin = (double)INFINITY;
    for (unsigned p = 0; p < m->kept; p++) {
        const double e = d2[p] * inv - m->lcnt[p];
        if (e < dmin) dmin = e;
    }
    double den = 0.0, num[EMGSS__CALIB_NJ] = {0};
    for (unsigned p = 0; p < m->kept; p++) {
        const double e = d2[p] * inv - m->lcnt[p] - dmin;
        if (e > 40.0) continue;
        const double w = exp(-e);
        den += w;
        for (unsigned j = 0; j < r->nj; j++) num[j] += w * m->ym[p * r->nj + j];
    }
    for (unsigned j = 0; j < r->nj; j++) out[j] = num[j] / den;
}

/* The CV errors: err[kg][g][j] of the kernel candidates and rerr[j] of the ridge read-out,
 * over the rows of every quarter not skipped, each scored by fold f's fits. */
static emgss_status cv_errors(const kr_rows *r, const uint8_t *skip, kr_fit *m, size_t *asg,
                              double (*err)[N_SGRID][EMGSS__CALIB_NJ], double *rerr)
{
    const size_t nj = r->nj;
    for (unsigned f = 0; f < N_FOLD; f++) {
        if (skip[f]) continue;
        for (size_t n = 0; n < r->n; n++)
            for (size_t j = 0; j < nj && r->q[n] == f; j++) {
                const double e = r->rp[(f * r->n + n) * nj + j] - r->y[n * nj + j];
                rerr[j] += e * e;
            }
        for (unsigned kg = 0; kg < N_KGRID; kg++) {
            if (k_grid[kg] > EMGSS_KREAD_MAX_K) continue;
            fit_protos(r, f, k_grid[kg], m, asg);
            if (m->kept == 0) return EMGSS_ENUMERIC;
            for (size_t n = 0; n < r->n; n++) {
                if (r->q[n] != f) continue;
                double d2[EMGSS_KREAD_K_LEN], pr[EMGSS__CALIB_NJ];
                for (unsigned p = 0; p < m->kept; p++) d2[p] = sdist(r, r->x + n * r->dim, m->C + p * r->dim);
                for (unsigned g = 0; g < N_SGRID; g++) {
                    nw_predict(r, m, d2, g, pr);
                    for (size_t j = 0; j < nj; j++) {
                        const double e = pr[j] - r->y[n * nj + j];
                        err[kg][g][j] += e * e;
                    }
                }
            }
        }
    }
    return EMGSS_OK;
}

/* The fit of fold f (N_FOLD: all rows) at (K, spread g) into cfg. */
static emgss_status put_cfg(const kr_rows *r, unsigned f, unsigned K, unsigned g, kr_fit *m, size_t *asg,
                            emgss_kread_cfg *cfg)
{
    fit_protos(r, f, K, m, asg);
    if (m->kept == 0) return EMGSS_ENUMERIC;
    memset(cfg, 0, sizeof *cfg);
    cfg->n_k = (uint8_t)m->kept;
    cfg->n_lags = (uint8_t)r->lags;
    cfg->lag_step = (uint8_t)r->step;
    const double s2 = 2.0 * s_grid[g] * s_grid[g] * (double)r->dim;
    for (size_t i = 0; i < r->dim; i++) cfg->wt[i] = (emgss_real)(1.0 / (s2 * r->sd[i] * r->sd[i]));
    for (unsigned p = 0; p < m->kept; p++) {
        cfg->b[p] = (emgss_real)m->lcnt[p];
        for (size_t i = 0; i < r->dim; i++) cfg->c[p][i] = (emgss_real)(m->C[p * r->dim + i] * r->sd[i]);
        for (unsigned j = 0; j < r->nj; j++) cfg->y[p][j] = (emgss_real)m->ym[p * r->nj + j];
    }
    return EMGSS_OK;
}

/* The kernel read-out's lags: as many as fit EMGSS_KREAD_MAX_DIM, at most KR_LAGS, spread
 * evenly over the ridge read-out's span (the default 16 lags 6 frames apart: 10 lags 10
 * apart, 0.9 s). */
static void kr_layout(const emgss__calib_ctx *c, const emgss_est_cfg *out, kr_rows *r)
{
    unsigned lags = (unsigned)(EMGSS_KREAD_MAX_DIM / c->nz);
    if (lags > KR_LAGS) lags = KR_LAGS;
    const size_t rspan = EMGSS_RIDGE_SPAN(out->ridge.n_lags, out->ridge.lag_step);
    if (lags > rspan) lags = (unsigned)rspan;
    r->lags = lags;
    r->step = lags > 1 ? (unsigned)((rspan - 1u) / (lags - 1u)) : 1u;
    if (r->step == 0 || r->step > 255u) r->step = r->step ? 255u : 1u;
}

/* The kernel candidate (K grid kg, spread g) with the least read-out CV error summed over the
 * joints when it is below the ridge angle read-out's (rerr), into *kg, *g. @return 1 when one is. */
static int kr_choose(const double (*err)[N_SGRID][EMGSS__CALIB_NJ], const double *rerr, unsigned nj, unsigned *bk,
                     unsigned *bg)
{
    double best = 0.0;
    int use = 0;
    for (unsigned j = 0; j < nj; j++) best += rerr[j];
    for (unsigned kg = 0; kg < N_KGRID && k_grid[kg] <= EMGSS_KREAD_MAX_K; kg++)
        for (unsigned g = 0; g < N_SGRID; g++) {
            double s = 0.0;
            for (unsigned j = 0; j < nj; j++) s += err[kg][g][j];
            if (s < best) { best = s; *bk = kg; *bg = g; use = 1; }   /* ties: the ridge, then the first */
        }
    return use;
}

/* The chosen candidate's fits (all rows into out->kread and rf->fold_k[N_FOLD], fold f's into
 * rf->fold_k[f]) and its CV error per joint as the angle read-out's variance (R, var_rad2,
 * the report). */
static emgss_status kr_store(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits *rf, const kr_rows *r,
                             kr_fit *m, size_t *asg, unsigned bk, unsigned bg, const double *err, size_t n_sc)
{
    rf->fold_k = emgss__calib_malloc(N_FOLD + 1u, sizeof *rf->fold_k);
    emgss_status st = rf->fold_k ? put_cfg(r, N_FOLD, k_grid[bk], bg, m, asg, &rf->fold_k[N_FOLD]) : EMGSS_ENOMEM;
    for (unsigned f = 0; f < N_FOLD && st == EMGSS_OK; f++) {
        /* a quarter left out of the CV: the full fit stands in (never scored) */
        if (rf->skip[f]) rf->fold_k[f] = rf->fold_k[N_FOLD];
        else st = put_cfg(r, f, k_grid[bk], bg, m, asg, &rf->fold_k[f]);
    }
    if (st != EMGSS_OK) {
        free(rf->fold_k);
        rf->fold_k = NULL;
        return st;
    }
    out->kread = rf->fold_k[N_FOLD];
    const size_t mm = emgss_est_meas_len(out);
    for (unsigned j = 0; j < c->nj; j++) {
        const double v = err[j] / (double)n_sc;
        out->ridge.var_rad2[j] = (emgss_real)(v > 1e-8 ? v : 1e-8);
        out->R[(c->nz + j) * mm + c->nz + j] = out->ridge.var_rad2[j];
        c->rep->ridge_cv_rmse_rad[j] = sqrt(v);
    }
    c->rep->kread_k = out->kread.n_k;
    c->rep->kread_sigma = s_grid[bg];
    /* the lead candidates are ridge angle read-outs: not with the kernel one */
    rf->lead = 0;
    rf->n_lc = 1;
    return EMGSS_OK;
}

emgss_status emgss__calib_kread(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits *rf)
{
    memset(&out->kread, 0, sizeof out->kread);
    rf->fold_k = NULL;
    c->rep->kread_k = 0;
    c->rep->kread_sigma = 0.0;
    if (EMGSS_KREAD_MAX_K == 0 || !c->opt.kread || !out->ridge.n_lags || c->opt.model != EMGSS_CALIB_EMGSS)
        return EMGSS_OK;
    kr_rows r;
    memset(&r, 0, sizeof r);
    kr_layout(c, out, &r);
    if (r.lags == 0) return EMGSS_OK;
    double err[N_KGRID][N_SGRID][EMGSS__CALIB_NJ], rerr[EMGSS__CALIB_NJ] = {0};
    memset(err, 0, sizeof err);
    kr_fit *m = emgss__calib_malloc(1, sizeof *m);
    size_t *asg = NULL;
    emgss_status st = m ? rows_make(c, out, rf, &r) : EMGSS_ENOMEM;
    if (st == EMGSS_OK) {
        asg = emgss__calib_malloc(r.n, sizeof *asg);
        st = asg ? cv_errors(&r, rf->skip, m, asg, err, rerr) : EMGSS_ENOMEM;
    }
    size_t n_sc = 0;   /* rows scored by the CV */
    for (size_t n = 0; st == EMGSS_OK && n < r.n; n++) n_sc += (size_t)!rf->skip[r.q[n]];
    unsigned bk = 0, bg = 0;
    if (st == EMGSS_OK && n_sc > 0 && kr_choose((const double (*)[N_SGRID][EMGSS__CALIB_NJ])err, rerr, c->nj, &bk, &bg))
        st = kr_store(c, out, rf, &r, m, asg, bk, bg, err[bk][bg], n_sc);
    rows_free(&r);
    free(asg);
    free(m);
    if (st == EMGSS_ENOMEM) return emgss__calib_fail(c, st, "kernel read-out: out of memory", -1);
    return EMGSS_OK;   /* EMGSS_ENUMERIC: too few rows for any prototype: no candidate */
}
