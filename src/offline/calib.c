/* SPDX-License-Identifier: MIT */
/* calib.c: offline calibration of an estimator configuration (see calib.h). */
#include "emgss/calib.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/filter.h"
#include "emgss/irl.h"
#include "lsq.h"

#define NJ_MAX EMGSS_EST_MAX_JOINTS
#define NCH_MAX EMGSS_EST_MAX_CH
/* Frames at each trial's start left out of every fit (filter and feature transients). */
#define WARMUP_FRAMES 20u
#define DNAN ((double)NAN)
#define DINF ((double)INFINITY)

typedef struct tdata {
    size_t nf;
    double load;
    emgss_est_feat *feat;   /* [nf] raw features */
    double *th, *thd, *thdd;/* [nf * nj] smoothed angle and derivatives */
    uint8_t *use;           /* [nf] usable for fitting */
    double *z;              /* [nf * nz] normalised measurement features */
    double *e;              /* [nf * n_ch] normalised MAV (activation-dynamics input) */
    double *a;              /* [nf * n_ch] activations at the current grid point */
    double *lz;             /* [nf * nz] log of the normalised features (ridge sensor) */
} tdata;

void emgss_calib_opts_default(emgss_calib_opts *o, emgss_calib_model model)
{
    memset(o, 0, sizeof *o);
    o->model = model;
    o->smooth_hz = 8.0;
    o->irl = -1;
    o->ridge_lags = 16;
    o->ridge_lag_step = 6;
    o->ridge_vel = 1;
    o->ridge_quad = 16;
    o->hill_select = 1;
    o->ridge_lead = 3;
    o->q_select = 1;
    o->limit_margin = 0.02;
    o->load_dyn = 1;
    o->ridge_pad = 1;
}

void emgss_calib_frame_angle(const double *angle_rad, size_t n_samples, unsigned nj, size_t fl,
                             double *out)
{
    size_t nf = n_samples / fl;
    for (size_t k = 0; k < nf; k++)
        for (unsigned j = 0; j < nj; j++) {
            double s = 0.0;
            size_t n = 0;
            for (size_t i = 0; i < fl; i++) {
                double v = angle_rad[(k * fl + i) * nj + j];
                if (isfinite(v)) { s += v; n++; }
            }
            out[k * nj + j] = n ? s / (double)n : DNAN;
        }
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* q-quantile of v[0..n) (copies; n > 0). */
static double quantile(const double *v, size_t n, double q, double *tmp)
{
    memcpy(tmp, v, n * sizeof *tmp);
    qsort(tmp, n, sizeof *tmp, cmp_double);
    size_t i = (size_t)(q * (double)(n - 1) + 0.5);
    return tmp[i];
}

static void free_tdata(tdata *t, size_t n)
{
    if (!t) return;
    for (size_t i = 0; i < n; i++) {
        free(t[i].feat); free(t[i].th); free(t[i].thd); free(t[i].thdd);
        free(t[i].use); free(t[i].z); free(t[i].e); free(t[i].a); free(t[i].lz);
    }
    free(t);
}

/* Smooth (zero-phase low-pass, with NaN gaps filled by the previous value) and differentiate
 * the frame angle. */
static int smooth_angle(const double *ang, size_t nf, unsigned nj, double frame_s, double fc,
                        double *th, double *thd, double *thdd)
{
    double sos[6 * 2];
    uint16_t n_sec = 0;
    double fs = 1.0 / frame_s;
    if (!(fc < 0.45 * fs)) fc = 0.45 * fs;
    if (emgss_butter_design_f64(2, EMGSS_BAND_LOW, fc, 0.0, fs, sos, 12, &n_sec) != EMGSS_OK) return -1;
    double *x = malloc(nf * sizeof *x), *y = malloc(nf * sizeof *y);
    double *scr = malloc(EMGSS_SOSFILTFILT_SCRATCH_LEN(nf, n_sec) * sizeof *scr);
    if (!x || !y || !scr) { free(x); free(y); free(scr); return -1; }
    int rc = 0;
    for (unsigned j = 0; j < nj; j++) {
        double last = DNAN;
        for (size_t k = 0; k < nf; k++) if (isfinite(ang[k * nj + j])) { last = ang[k * nj + j]; break; }
        if (!isfinite(last)) { rc = -1; break; }
        for (size_t k = 0; k < nf; k++) {
            if (isfinite(ang[k * nj + j])) last = ang[k * nj + j];
            x[k] = last;
        }
        if (emgss_sosfiltfilt(sos, n_sec, x, 1, nf, y, 1, scr, EMGSS_SOSFILTFILT_SCRATCH_LEN(nf, n_sec)) != EMGSS_OK) {
            rc = -1;
            break;
        }
        for (size_t k = 0; k < nf; k++) {
            size_t km = k ? k - 1 : 0, kp = k + 1 < nf ? k + 1 : nf - 1;
            th[k * nj + j] = y[k];
            thd[k * nj + j] = (y[kp] - y[km]) / ((double)(kp - km) * frame_s);
        }
        for (size_t k = 0; k < nf; k++) {
            size_t km = k ? k - 1 : 0, kp = k + 1 < nf ? k + 1 : nf - 1;
            thdd[k * nj + j] = (thd[kp * nj + j] - thd[km * nj + j]) / ((double)(kp - km) * frame_s);
        }
    }
    free(x); free(y); free(scr);
    return rc;
}

static double feat_of(const emgss_est_feat *f, unsigned ch, unsigned which)
{
    return which == EMGSS_EST_F_RMS ? (double)f->rms[ch] : which == EMGSS_EST_F_WC ? (double)f->wc[ch] : (double)f->mav[ch];
}

/* Activations for (A, g, d) from the normalised MAV, through the library's own activation
 * object (the estimator's arithmetic). */
static int compute_activation(const tdata *t, unsigned n_ch, double A, double g, unsigned d, double *a)
{
    emgss_act act;
    emgss_act_cfg ac;
    emgss_act_cfg_default(&ac);
    ac.n_ch = (uint16_t)n_ch;
    ac.g1 = g;
    ac.g2 = g;
    ac.delay_samples = d;
    ac.shape = A;
    size_t sl = EMGSS_ACT_STATE_LEN(n_ch, d);
    emgss_real *state = malloc(sl * sizeof *state);
    if (!state) return -1;
    if (emgss_act_init(&act, &ac, state, sl) != EMGSS_OK) { free(state); return -1; }
    for (size_t k = 0; k < t->nf; k++) {
        emgss_real e[NCH_MAX], out[NCH_MAX];
        for (unsigned ch = 0; ch < n_ch; ch++) e[ch] = (emgss_real)t->e[k * n_ch + ch];
        emgss_act_process(&act, e, out, NULL, 1);
        for (unsigned ch = 0; ch < n_ch; ch++) a[k * n_ch + ch] = (double)out[ch];
    }
    free(state);
    return 0;
}

/* ACTIVATION input: the (normalised) rows are the activations; the estimator only clips them. */
static int direct_activation(const tdata *t, unsigned n_ch, double *a)
{
    for (size_t i = 0; i < t->nf * n_ch; i++) a[i] = t->e[i] < 0 ? 0 : (t->e[i] > 1 ? 1 : t->e[i]);
    return 0;
}

static int activation_of(const emgss_est_cfg *base, const tdata *t, unsigned n_ch, double A, double g, unsigned d,
                         double *a)
{
    return base->input == EMGSS_EST_ACTIVATION ? direct_activation(t, n_ch, a) : compute_activation(t, n_ch, A, g, d, a);
}

/* Pairs of the model: one per (channel, joint it is assigned to). */
typedef struct pair_map { unsigned n; unsigned ch[EMGSS_DYN_MAX_PAIRS], joint[EMGSS_DYN_MAX_PAIRS]; } pair_map;

static void make_pairs(const emgss_est_cfg *b, pair_map *pm)
{
    pm->n = 0;
    for (unsigned ch = 0; ch < b->n_ch; ch++) {
        const emgss_dyn_channel *dc = &b->channels[ch];
        unsigned nj = dc->n_joints == 2 ? 2u : 1u;
        for (unsigned i = 0; i < nj && pm->n < EMGSS_DYN_MAX_PAIRS; i++) {
            pm->ch[pm->n] = ch;
            pm->joint[pm->n] = dc->joint[i] < b->n_joints ? dc->joint[i] : 0u;
            pm->n++;
        }
    }
}

/* Acceleration regressor of joint j at frame k (predicting frame k+1):
 * per pair on j: a, a th, a th^2, exp(s4 th); then -sin(th); then -thd (emgss: damping);
 * with load terms (load_cols): then -L sin(th) and -L thd, L the trial's load. The
 * activation a of channel c is taken times 1 + gam[c] L (gam NULL: times 1). */
static size_t dyn_row(const pair_map *pm, unsigned j, const tdata *t, size_t k, unsigned n_ch,
                      unsigned nj, double s4, int damping, const double *gam, int load_cols, double *row)
{
    size_t p = 0;
    double th = t->th[k * nj + j];
    for (unsigned i = 0; i < pm->n; i++) {
        if (pm->joint[i] != j) continue;
        double a = t->a[k * n_ch + pm->ch[i]];
        if (gam) a *= 1.0 + gam[pm->ch[i]] * t->load;
        row[p++] = a;
        row[p++] = a * th;
        row[p++] = a * th * th;
        row[p++] = exp(s4 * th);
    }
    row[p++] = -sin(th);
    if (damping) row[p++] = -t->thd[k * nj + j];
    if (load_cols) {
        row[p++] = -t->load * sin(th);
        if (damping) row[p++] = -t->load * t->thd[k * nj + j];
    }
    return p;
}

typedef struct dyn_fit {
    double w[NJ_MAX][EMGSS_LSQ_MAX_P];
    size_t p[NJ_MAX];
    double rss[NJ_MAX], tss[NJ_MAX];
    size_t n;
    double score;
} dyn_fit;

/* Least squares of every joint's acceleration regressor (dyn_row) over the usable frame pairs;
 * only >= 0: that joint alone (the other joints' entries of out are left as they were, and
 * score sums that joint only). */
static int fit_dynamics(const pair_map *pm, const tdata *td, size_t n_trials, unsigned n_ch, unsigned nj,
                        double s4, int damping, const double *gam, int load_cols, int only, emgss_lsq *acc,
                        dyn_fit *out)
{
    double row[EMGSS_LSQ_MAX_P];
    out->score = 0.0;
    out->n = 0;
    for (unsigned j = 0; j < nj; j++) {
        if (only >= 0 && j != (unsigned)only) continue;   /* one joint's fit only */
        size_t p = 0;
        for (unsigned i = 0; i < pm->n; i++) if (pm->joint[i] == j) p += 4;
        p += (1u + (damping ? 1u : 0u)) * (load_cols ? 2u : 1u);
        if (p > EMGSS_LSQ_MAX_P) return -1;
        emgss__lsq_clear(&acc[j], p);
        double sy = 0.0, syy = 0.0;
        size_t n = 0;
        for (size_t t = 0; t < n_trials; t++)
            for (size_t k = 0; k + 1 < td[t].nf; k++) {
                if (!td[t].use[k] || !td[t].use[k + 1]) continue;
                dyn_row(pm, j, &td[t], k, n_ch, nj, s4, damping, gam, load_cols, row);
                double y = td[t].thdd[(k + 1) * nj + j];
                emgss__lsq_add(&acc[j], row, &y, 1.0);
                sy += y;
                syy += y * y;
                n++;
            }
        if (n < p + 10) return -1;
        if (emgss__lsq_solve(&acc[j], 1e-6, out->w[j], &out->rss[j]) != 0) return -1;
        out->p[j] = p;
        out->tss[j] = syy - sy * sy / (double)n;
        out->score += out->rss[j] / (out->tss[j] > 0 ? out->tss[j] : 1.0);
        out->n = n;
    }
    return 0;
}

/* Ridge sensor: standardised lagged log-features -> theta_j, lambda by blocked CV. */
static size_t ridge_cols(const emgss_est_cfg *b, unsigned lags) { return (size_t)lags * b->n_ch * b->n_feat; }

static int ridge_row(const tdata *t, size_t k, size_t nz, unsigned lags, unsigned step, double *row)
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
static int ridge_row_diff(const tdata *t, size_t k, size_t nz, unsigned lags, unsigned step, double *row)
{
    size_t span = (size_t)(lags - 1u) * step;
    if (k < span) return 0;
    for (unsigned l = 0; l + 1 < lags; l++) {
        const double *x0 = t->lz + (k - (size_t)l * step) * nz, *x1 = t->lz + (k - (size_t)(l + 1) * step) * nz;
        for (size_t i = 0; i < nz; i++) row[(size_t)l * nz + i] = x0[i] - x1[i];
    }
    return 1;
}

/* One read-out's weights: ridge_w's layout (1 + EMGSS_EST_RIDGE_MAX), then the quadratic
 * weights (ridge_wq's layout, EMGSS_EST_RIDGE_QMAX). */
#define RIDGE_QOFF (1u + EMGSS_EST_RIDGE_MAX)
typedef emgss_real ridge_wrow[RIDGE_QOFF + EMGSS_EST_RIDGE_QMAX];

/* Copy one read-out into the cfg's arrays (wq may be NULL: the velocity read-out). */
static void ridge_put(const emgss_real *src, emgss_real *w, emgss_real *wq)
{
    memcpy(w, src, RIDGE_QOFF * sizeof *w);
    if (wq) memcpy(wq, src + RIDGE_QOFF, EMGSS_EST_RIDGE_QMAX * sizeof *wq);
}

/* Lag weights of the solved ridge columns: as they are (angle) or from the lag differences
 * (velocity: sum_l c_l (x_l - x_{l+1}) = sum_l (c_l - c_{l-1}) x_l, c_{-1} = c_{L-1} = 0);
 * the angle's nq nz quadratic columns follow its L nz linear ones. */
static void ridge_store(const double *wj, int vel, unsigned lags, unsigned nq, size_t nz, emgss_real *dst)
{
    memset(dst, 0, sizeof(ridge_wrow));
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

/* The regression row of frame k for the angle (vel = 0: the lags, then the squares of the nq
 * most recent lags) or the velocity read-out. */
static int ridge_row_for(int vel, unsigned nq, const tdata *t, size_t k, size_t nz, unsigned lags, unsigned step,
                         double *row)
{
    if (vel) return ridge_row_diff(t, k, nz, lags, step, row);
    if (!ridge_row(t, k, nz, lags, step, row)) return 0;
    for (size_t i = 0; i < (size_t)nq * nz; i++) row[(size_t)lags * nz + i] = row[i] * row[i];
    return 1;
}

/* One ridge read-out per joint from the lagged log-features, lambda by blocked 4-fold CV.
 * vel = 0: theta_j from the lags (L nz columns) and the squares of the nq' most recent lags
 * (nq' nz columns), nq' chosen with lambda by the same CV from {0, 2, 4, 8, 16} up to nq (and
 * nq itself); vel = 1: thd_j from the lag differences ((L - 1) nz columns), mapped back to lag
 * weights. Writes w[j] (emgss_real, ridge_wrow layout), var[j] (the CV mean squared error),
 * *lambda, *nq_out (the chosen nq'; 0 for vel).
 * nc > 1: nc read-outs per joint of the target c lead frames ahead (c = 0..nc-1), fitted on the
 * same rows and at the same lambda and nq' (chosen on the lead-0 read-outs): w, var and fold_w
 * then hold nc nt entries, [c nt + j] the read-out of joint j at lead c lead (nc nt <= 4). */
#define NQ_GRID 6
static int fit_ridge(const emgss_est_cfg *b, const tdata *td, size_t n_trials, unsigned nt, unsigned lags,
                     unsigned step, int vel, unsigned nq, unsigned lead, unsigned nc, ridge_wrow *w_out,
                     double *var_out, double *lambda_out, unsigned *nq_out, ridge_wrow (*fold_w)[NJ_MAX])
{
    if (nc < 1 || lead == 0) nc = 1;
    const unsigned nj = nc * nt;                 /* right-hand sides */
    const size_t ahead = (size_t)(nc - 1u) * lead; /* the farthest target */
    const size_t nz = (size_t)b->n_ch * b->n_feat, pl = ridge_cols(b, lags);
    if (vel) nq = 0;
    const size_t p = (vel ? pl - nz : pl) + (size_t)nq * nz, p1 = p + 1;
    if (p1 > EMGSS_LSQ_MAX_P || pl > EMGSS_EST_RIDGE_MAX || nj > EMGSS_LSQ_MAX_RHS || (vel && lags < 2) ||
        nq > lags || (size_t)nq * nz > EMGSS_EST_RIDGE_QMAX)
        return -1;
    static const double lambdas[] = {1e-4, 1e-3, 1e-2, 1e-1, 1.0};
    static const unsigned nq_grid[NQ_GRID - 1] = {0, 2, 4, 8, 16};
    enum { N_FOLD = 4, N_LAMBDA = 5 };
    /* the candidate models: the leading 1 + p - (nq - nq') nz columns */
    unsigned nqc[NQ_GRID];
    size_t psub[NQ_GRID], n_sub = 0;
    for (unsigned g = 0; g < NQ_GRID - 1; g++)
        if (nq_grid[g] < nq) { nqc[n_sub] = nq_grid[g]; psub[n_sub++] = p1 - (size_t)(nq - nq_grid[g]) * nz; }
    nqc[n_sub] = nq;
    psub[n_sub++] = p1;
    /* w: the solutions of every (lambda, fold) (the folds' read-outs at the chosen point are
     * among them), then the final one */
    const size_t wsz = n_sub * nj * p1;
    double *row = malloc(p1 * sizeof *row), *wall = malloc((N_LAMBDA * N_FOLD + 1) * wsz * sizeof *wall);
    double *w = NULL;   /* points into wall: one (lambda, fold) solution at a time */
    emgss_lsq acc[N_FOLD + 1], mrg[N_FOLD];
    double cv_err[N_LAMBDA][NQ_GRID][NJ_MAX];
    int rc = -1;
    memset(cv_err, 0, sizeof cv_err);
    memset(acc, 0, sizeof acc);
    memset(mrg, 0, sizeof mrg);
    if (!row || !wall) goto out;
    for (unsigned f = 0; f <= N_FOLD; f++) {
        if (emgss__lsq_init(&acc[f], p1, nj) != 0) goto out;
        emgss__lsq_clear(&acc[f], p1);
        if (f < N_FOLD) {
            if (emgss__lsq_init(&mrg[f], p1, nj) != 0) goto out;
            emgss__lsq_clear(&mrg[f], p1);
        }
    }
    /* One pass. Every usable frame goes into the full sums (acc[N_FOLD]) and into the sums of
     * the quarter it lies in (acc[fk]); frames within a ridge span of a quarter's boundaries
     * (whose history could overlap it) also go into that quarter's margin sums (mrg[f]). The
     * training sums of fold f are then full - quarter f - margin f: two rank-1 updates per
     * frame instead of one per fold. All joints share X. */
    const size_t span = (size_t)(lags - 1u) * step + 1u;
    const double *tgt;
    size_t n_used = 0;
    for (size_t t = 0; t < n_trials; t++) {
        const size_t nf = td[t].nf;
        tgt = vel ? td[t].thd : td[t].th;
        for (size_t k = 0; k < nf; k++) {
            if (!td[t].use[k] || !ridge_row_for(vel, nq, &td[t], k, nz, lags, step, row + 1)) continue;
            if (ahead && (k + ahead >= nf || !td[t].use[k + ahead])) continue;
            row[0] = 1.0;
            double y[NJ_MAX];
            for (unsigned j = 0; j < nj; j++) y[j] = tgt[(k + (j / nt) * lead) * nt + j % nt];
            unsigned fk = (unsigned)(k * N_FOLD / nf);
            emgss__lsq_add(&acc[fk], row, y, 1.0);
            for (unsigned f = 0; f < N_FOLD; f++) {
                if (f == fk) continue;
                size_t lo = f * nf / N_FOLD, hi = (f + 1) * nf / N_FOLD;
                if (k + span >= lo && k < hi + span) emgss__lsq_add(&mrg[f], row, y, 1.0);
            }
            emgss__lsq_add(&acc[N_FOLD], row, y, 1.0);
            n_used++;
        }
    }
    for (unsigned f = 0; f < N_FOLD; f++) emgss__lsq_train_of(&acc[N_FOLD], &acc[f], &mrg[f]);
    if (n_used == 0) goto out;
    for (unsigned li = 0; li < N_LAMBDA; li++)
        for (unsigned f = 0; f < N_FOLD; f++) {
            w = wall + (li * N_FOLD + f) * wsz;
            if (emgss__lsq_solve_nested(&acc[f], lambdas[li], n_sub, psub, w) != 0) {
                for (size_t u = 0; u < n_sub; u++)
                    for (unsigned j = 0; j < nj; j++) cv_err[li][u][j] = DINF;
                continue;
            }
            for (size_t t = 0; t < n_trials; t++) {
                const size_t nf = td[t].nf;
                tgt = vel ? td[t].thd : td[t].th;
                for (size_t k = f * nf / N_FOLD; k < (f + 1) * nf / N_FOLD; k++) {
                    if (!td[t].use[k] || !ridge_row_for(vel, nq, &td[t], k, nz, lags, step, row + 1)) continue;
                    if (ahead && (k + ahead >= nf || !td[t].use[k + ahead])) continue;
                    for (size_t u = 0; u < n_sub; u++)
                        for (unsigned j = 0; j < nj; j++) {
                            const double *wj = w + (u * nj + j) * p1;
                            double yh = wj[0];
                            for (size_t i = 1; i < psub[u]; i++) yh += wj[i] * row[i];
                            double e = yh - tgt[(k + (j / nt) * lead) * nt + j % nt];
                            cv_err[li][u][j] += e * e;
                        }
                }
            }
        }
    /* one lambda and one nq' for all joints: the least total CV error (ties: the smaller
     * lambda, then the fewer quadratic terms) */
    unsigned best = 0, bu = 0;
    double best_err = DINF;
    for (unsigned li = 0; li < N_LAMBDA; li++)
        for (unsigned u = 0; u < n_sub; u++) {
            double s = 0.0;
            for (unsigned j = 0; j < nt; j++) s += cv_err[li][u][j];
            if (s < best_err) { best_err = s; best = li; bu = u; }
        }
    if (!isfinite(best_err)) goto out;
    w = wall + N_LAMBDA * N_FOLD * wsz;
    if (emgss__lsq_solve_nested(&acc[N_FOLD], lambdas[best], 1, &psub[bu], w) != 0) goto out;
    for (unsigned j = 0; j < nj; j++) {
        ridge_store(w + j * p1, vel, lags, nqc[bu], nz, w_out[j]);
        var_out[j] = cv_err[best][bu][j] / (double)n_used;
    }
    *lambda_out = lambdas[best];
    *nq_out = nqc[bu];
    /* the read-outs of the CV folds at the chosen lambda and nq' (for the Q selection) */
    if (fold_w)
        for (unsigned f = 0; f < N_FOLD; f++) {
            w = wall + (best * N_FOLD + f) * wsz + (size_t)bu * nj * p1;
            for (unsigned j = 0; j < nj; j++) ridge_store(w + j * p1, vel, lags, nqc[bu], nz, fold_w[f][j]);
        }
    rc = 0;
out:
    for (unsigned f = 0; f <= N_FOLD; f++) {
        if (acc[f].xtx) emgss__lsq_free(&acc[f]);
        if (f < N_FOLD && mrg[f].xtx) emgss__lsq_free(&mrg[f]);
    }
    free(row);
    free(wall);
    return rc;
}

/* Process-noise scale per joint, chosen by the blocked CV of the ridge sensor: for each
 * scale c of the grid, the calibrated estimator with Q's block of every joint times c and the
 * ridge read-outs of fold f (trained without quarter f) runs causally over every trial,
 * restarting from the prior at quarter f's first frame, as a device would; the squared angle
 * error against the smoothed training angle over the quarter's usable frames is summed per
 * joint. Each joint keeps the scale with its least error (joints scored separately, all
 * scaled together: a fixed grid of runs). */
#define QSEL_N 5
static const double qsel_grid2[2][QSEL_N] = {{0.5, 1.0, 2.0, 4.0, 8.0}, {2.0, 4.0, 8.0, 16.0, 32.0}};

/* The Hill model's terms of every joint zeroed (muscle gains s0..s3 of every pair, gravity s5;
 * damping kept): the prediction is then a damped random walk driven by Q alone. */
static void zero_hill(emgss_est_cfg *c, unsigned j)
{
    for (unsigned i = 0; i < c->n_pairs; i++)
        if (c->pairs[i].joint == j) c->pairs[i].s0 = c->pairs[i].s1 = c->pairs[i].s2 = c->pairs[i].s3 = 0;
    c->joints[j].s5 = 0;
    c->s5_per_kg[j] = 0;
}

/* The causal estimator runs of the blocked CV (select_q, select_lead, select_rscale): for each
 * quarter f, the cfg with the fold read-outs of column `col` (fw[f][col nj + j]) runs over every
 * trial from a warm-up before the quarter, restarts from the prior at its first frame, as a
 * device would, and adds the squared angle error against the smoothed training angle over the
 * quarter's usable frames with a read-out to err[j]. */
typedef struct cv_ctx {
    const emgss_calib_trial *trials;
    const tdata *td;
    size_t n_trials, nmax, fl, bl, warm;
    emgss_est_cfg *c;
    emgss_est *est;
    emgss_real *buf;
    emgss_est_out *o;
} cv_ctx;

static void cv_free(cv_ctx *x)
{
    free(x->o);
    free(x->buf);
    free(x->est);
    free(x->c);
}

static int cv_open(cv_ctx *x, const emgss_calib_trial *trials, const tdata *td, size_t n_trials,
                   const emgss_est_cfg *out)
{
    memset(x, 0, sizeof *x);
    x->trials = trials;
    x->td = td;
    x->n_trials = n_trials;
    x->bl = emgss_est_buf_len(out);
    x->fl = out->input != EMGSS_EST_RAW ? 1u : (size_t)(out->fs_hz * out->frame_s + 0.5);
    for (size_t t = 0; t < n_trials; t++) if (td[t].nf > x->nmax) x->nmax = td[t].nf;
    const size_t span = (size_t)(out->ridge.n_lags - 1u) * (out->ridge.lag_step ? out->ridge.lag_step : 1u) + 1u;
    x->warm = span + WARMUP_FRAMES + out->act_delay_frames;
    x->c = malloc(sizeof *x->c);
    x->est = malloc(sizeof *x->est);
    x->buf = malloc((x->bl ? x->bl : 1) * sizeof *x->buf);
    x->o = malloc((x->nmax ? x->nmax : 1) * sizeof *x->o);
    if (!x->c || !x->est || !x->buf || !x->o || x->bl == 0) { cv_free(x); return -1; }
    return 0;
}

/* x->c holds the cfg to score (its read-outs are replaced per fold). */
static int cv_run(cv_ctx *x, ridge_wrow (*fw_a)[NJ_MAX], ridge_wrow (*fw_v)[NJ_MAX], unsigned col, double *err)
{
    emgss_est_cfg *c = x->c;
    const unsigned nj = c->n_joints;
    /* every quarter is scored on a history of real frames: the other quarters have their
     * warm-up, quarter 0 (from the trial's first frame) waits for its history instead of
     * starting from the ridge_pad fill, which would put the power-on transient of one quarter
     * into the choice of Q, Hill model and lead */
    c->ridge.pad = 0;
    for (unsigned f = 0; f < 4; f++) {
        for (unsigned j = 0; j < nj; j++) {
            ridge_put(fw_a[f][col * nj + j], c->ridge.w[j], c->ridge.wq[j]);
            if (c->ridge.vel) ridge_put(fw_v[f][col * nj + j], c->ridge.wv[j], NULL);
        }
        for (size_t t = 0; t < x->n_trials; t++) {
            const tdata *d = &x->td[t];
            const size_t nf = d->nf, lo = f * nf / 4, hi = (f + 1) * nf / 4;
            const size_t k0 = lo > x->warm ? lo - x->warm : 0;
            const emgss_real *emg = x->trials[t].emg;
            c->load_kg = x->trials[t].load_kg;   /* before init: the cfg is borrowed */
            if (emgss_est_init(x->est, c, x->buf, x->bl) != EMGSS_OK) return -1;
            size_t got = emgss_est_process(x->est, emg + k0 * x->fl * c->n_ch, (lo - k0) * x->fl, x->o, x->nmax);
            (void)emgss_est_set_state(x->est, NULL, NULL);
            got += emgss_est_process(x->est, emg + lo * x->fl * c->n_ch, (hi - lo) * x->fl, x->o + got, x->nmax - got);
            for (size_t k = lo; k < hi && k - k0 < got; k++) {
                const emgss_est_out *ok = &x->o[k - k0];
                if (!d->use[k] || !(ok->flags & EMGSS_EST_FLAG_RIDGE_VALID)) continue;
                for (unsigned j = 0; j < nj; j++) {
                    double e = (double)ok->angle_rad[j] - d->th[k * nj + j];
                    err[j] += e * e;
                }
            }
        }
    }
    return 0;
}

static int select_q(cv_ctx *x, emgss_est_cfg *out, ridge_wrow (*fw_a)[NJ_MAX], ridge_wrow (*fw_v)[NJ_MAX],
                    int hill_select, double *scale_out, int *hill_out)
{
    const unsigned nj = out->n_joints;
    const size_t n = 3u * nj;
    double err[2][QSEL_N][NJ_MAX];
    memset(err, 0, sizeof err);
    for (unsigned h = 0; h < (hill_select ? 2u : 1u); h++)
        for (unsigned qi = 0; qi < QSEL_N; qi++) {
            *x->c = *out;
            if (h) for (unsigned j = 0; j < nj; j++) zero_hill(x->c, j);
            for (size_t i = 0; i < n * n; i++) x->c->Q[i] = (emgss_real)((double)out->Q[i] * qsel_grid2[h][qi]);
            if (cv_run(x, fw_a, fw_v, 0, err[h][qi]) != 0) return -1;
        }
    /* Q is diagonal here (step 5 writes only its diagonal), so scaling a joint's three
     * diagonal entries is what the runs above evaluated */
    for (unsigned j = 0; j < nj; j++) {
        unsigned best = 1, bh = 0; /* 1.0 with the Hill model on ties */
        for (unsigned h = 0; h < (hill_select ? 2u : 1u); h++)
            for (unsigned qi = 0; qi < QSEL_N; qi++) if (err[h][qi][j] < err[bh][best][j]) { best = qi; bh = h; }
        scale_out[j] = qsel_grid2[bh][best];
        hill_out[j] = !bh;
        if (bh) zero_hill(out, j);
        for (unsigned a = 0; a < 3; a++)
            out->Q[(3 * j + a) * n + 3 * j + a] = (emgss_real)((double)out->Q[(3 * j + a) * n + 3 * j + a] * qsel_grid2[bh][best]);
    }
    return 0;
}

/* Whether each joint's read-outs should be the ones fitted `lead` frames ahead (the estimate
 * lags the read-out by the filter's smoothing; a read-out of the angle a little ahead makes up
 * for it): with everything else calibrated (the Q scale and Hill choice in out), the same
 * blocked-CV runs as select_q with the fold read-outs of lead 0 and of lead `lead` for every
 * joint; each joint keeps the one with less error (lead 0 on ties), with its variances. */
static int select_lead(cv_ctx *x, emgss_est_cfg *out, ridge_wrow (*fw_a)[NJ_MAX], ridge_wrow (*fw_v)[NJ_MAX],
                       ridge_wrow *lead_a, ridge_wrow *lead_v, const double *var_a, const double *var_v,
                       unsigned lead, unsigned nc, unsigned *lead_out)
{
    const unsigned nj = out->n_joints;
    double err[3][NJ_MAX];
    const size_t m = emgss_est_meas_len(out), nzm = (size_t)out->n_ch * out->n_feat;
    memset(err, 0, sizeof err);
    if (nc > 3) nc = 3;
    for (unsigned h = 0; h < nc; h++) {
        *x->c = *out;
        for (unsigned j = 0; j < nj && h; j++) {
            x->c->R[(nzm + j) * m + nzm + j] = (emgss_real)var_a[(h - 1) * nj + j];
            if (x->c->ridge.vel) x->c->R[(nzm + nj + j) * m + nzm + nj + j] = (emgss_real)var_v[(h - 1) * nj + j];
        }
        if (cv_run(x, fw_a, fw_v, h, err[h]) != 0) return -1;
    }
    for (unsigned j = 0; j < nj; j++) {
        unsigned bh = 0; /* lead 0 on ties */
        for (unsigned h = 1; h < nc; h++) if (err[h][j] < err[bh][j]) bh = h;
        lead_out[j] = bh * lead;
        if (!bh) continue;
        const size_t i = (size_t)(bh - 1u) * nj + j;
        ridge_put(lead_a[i], out->ridge.w[j], out->ridge.wq[j]);
        out->ridge.var_rad2[j] = (emgss_real)var_a[i];
        out->R[(nzm + j) * m + nzm + j] = (emgss_real)var_a[i];
        if (out->ridge.vel) {
            ridge_put(lead_v[i], out->ridge.wv[j], NULL);
            out->ridge.vel_var[j] = (emgss_real)var_v[i];
            out->R[(nzm + nj + j) * m + nzm + nj + j] = (emgss_real)var_v[i];
        }
    }
    return 0;
}

emgss_status emgss_calib_run(const emgss_est_cfg *base, const emgss_calib_opts *opt_in,
                             const emgss_calib_trial *trials, size_t n_trials, emgss_est_cfg *out,
                             emgss_calib_report *rep)
{
    emgss_calib_opts opt;
    emgss_calib_report rep_local;
    if (!base || !trials || n_trials == 0 || !out) return EMGSS_EINVAL;
    if (opt_in) opt = *opt_in; else emgss_calib_opts_default(&opt, EMGSS_CALIB_EMGSS);
    if (!rep) rep = &rep_local;
    memset(rep, 0, sizeof *rep);
    if (base->input != EMGSS_EST_RAW && base->n_feat != 1) return EMGSS_EINVAL;
    const unsigned n_ch = base->n_ch, nj = base->n_joints, nfe = base->n_feat;
    const size_t nz = (size_t)n_ch * nfe;
    /* a model-free copy of base runs the front end */
    emgss_est_cfg *fe_cfg = malloc(sizeof *fe_cfg);
    emgss_est *fe = malloc(sizeof *fe);
    ridge_wrow (*fold_a)[NJ_MAX] = NULL, (*fold_v)[NJ_MAX] = NULL; /* ridge read-outs of the 4 CV folds */
    /* the read-outs of a target `lead` frames ahead (full fit) and their CV variances */
    ridge_wrow lead_a[NJ_MAX], lead_v[NJ_MAX];
    double lead_var_a[NJ_MAX] = {0}, lead_var_v[NJ_MAX] = {0};
    unsigned lead = 0, n_lc = 1;
    tdata *td = calloc(n_trials, sizeof *td);
    emgss_lsq acc[NJ_MAX];
    double *tmp = NULL;
    emgss_real *buf = NULL;
    emgss_status st = EMGSS_OK;
    int have_acc = 0;
    if (!fe_cfg || !fe || !td) { st = EMGSS_EIO; goto out; }
    *fe_cfg = *base;
    fe_cfg->ridge.n_lags = 0;
    fe_cfg->open_loop = 1;
    {
        size_t bl = emgss_est_buf_len(fe_cfg);
        buf = malloc((bl ? bl : 1) * sizeof *buf);
        if (!buf) { st = EMGSS_EIO; goto out; }
        st = emgss_est_init(fe, fe_cfg, buf, bl);
        if (st != EMGSS_OK) goto out;
    }
    const size_t fl = fe->frame_len;
    const double frame_s = base->frame_s;

    /* 1-2. features and angle per trial */
    size_t total_frames = 0;
    for (size_t t = 0; t < n_trials; t++) {
        const emgss_calib_trial *tr = &trials[t];
        if (!tr->emg || !tr->angle_rad || !isfinite(tr->load_kg) || tr->load_kg < 0.0) { st = EMGSS_EINVAL; goto out; }
        size_t nf = tr->n_samples / fl;
        if ((double)nf * frame_s < 2.0) { st = EMGSS_EINVAL; goto out; }
        tdata *d = &td[t];
        d->nf = nf;
        d->load = tr->load_kg;
        d->feat = malloc(nf * sizeof *d->feat);
        d->th = malloc(nf * nj * sizeof *d->th);
        d->thd = malloc(nf * nj * sizeof *d->thd);
        d->thdd = malloc(nf * nj * sizeof *d->thdd);
        d->use = malloc(nf);
        d->z = malloc(nf * nz * sizeof *d->z);
        d->e = malloc(nf * n_ch * sizeof *d->e);
        d->a = malloc(nf * n_ch * sizeof *d->a);
        double *ang = calloc(nf * nj, sizeof *ang);
        if (!d->feat || !d->th || !d->thd || !d->thdd || !d->use || !d->z || !d->e || !d->a || !ang) {
            free(ang);
            st = EMGSS_EIO;
            goto out;
        }
        size_t got = nf;
        if (base->input == EMGSS_EST_RAW) {
            emgss_est_reset(fe);
            got = emgss_est_features(fe, tr->emg, nf * fl, d->feat, nf);
        } else {
            /* frame-rate inputs (envelopes or activations): each row is a frame, and its value
             * is both the feature and the activation-dynamics input, as the estimator reads it */
            for (size_t k = 0; k < nf; k++) {
                memset(&d->feat[k], 0, sizeof d->feat[k]);
                for (unsigned ch = 0; ch < n_ch; ch++) {
                    emgss_real v = tr->emg[k * n_ch + ch];
                    if (!isfinite(v)) { d->feat[k].nonfinite |= 1u << ch; v = 0; }
                    v = v < 0 ? -v : v;
                    d->feat[k].rms[ch] = d->feat[k].mav[ch] = v;
                }
            }
        }
        emgss_calib_frame_angle(tr->angle_rad, nf * fl, nj, fl, ang);
        int bad = got != nf || smooth_angle(ang, nf, nj, frame_s, opt.smooth_hz, d->th, d->thd, d->thdd) != 0;
        for (size_t k = 0; k < nf; k++) {
            int u = k >= WARMUP_FRAMES && (!tr->use_frame || tr->use_frame[k]);
            for (unsigned j = 0; j < nj; j++) if (!isfinite(ang[k * nj + j])) u = 0;
            if (d->feat[k].flat | d->feat[k].saturated | d->feat[k].nonfinite) u = 0;
            d->use[k] = (uint8_t)u;
            total_frames += (size_t)u;
        }
        free(ang);
        if (bad) { st = EMGSS_ENUMERIC; goto out; }
    }
    if (total_frames < 100) { st = EMGSS_ENUMERIC; goto out; }
    rep->n_frames = total_frames;

    /* 3. normalisation: per trial peaks (99th percentile), IRL or fixed reference */
    *out = *base;
    size_t n_loads = 0;  /* distinct loads among the trials */
    double max_load = 0.0;
    {
        size_t maxnf = 0; /* sum of the trials' frames: tmp serves pooled quantiles too */
        for (size_t t = 0; t < n_trials; t++) maxnf += td[t].nf;
        tmp = malloc(2 * maxnf * sizeof *tmp + 1);
        double *peaks = malloc(n_trials * EMGSS_EST_NF * n_ch * sizeof *peaks);
        double *loads = malloc(n_trials * sizeof *loads);
        if (!tmp || !peaks || !loads) { free(peaks); free(loads); st = EMGSS_EIO; goto out; }
        size_t n_distinct = 0;
        for (size_t t = 0; t < n_trials; t++) {
            loads[t] = td[t].load;
            int seen = 0;
            for (size_t u = 0; u < t; u++) if (fabs(td[u].load - td[t].load) < 1e-9) seen = 1;
            if (!seen) n_distinct++;
            for (unsigned ch = 0; ch < n_ch; ch++)
                for (unsigned f = 0; f < EMGSS_EST_NF; f++) {
                    size_t n = 0;
                    for (size_t k = 0; k < td[t].nf; k++) if (td[t].use[k]) tmp[n++] = feat_of(&td[t].feat[k], ch, f);
                    double q = n ? quantile(tmp, n, 0.99, tmp + maxnf) : 0.0;
                    peaks[(t * n_ch + ch) * EMGSS_EST_NF + f] = q;
                }
        }
        n_loads = n_distinct;
        for (size_t t = 0; t < n_trials; t++) if (loads[t] > max_load) max_load = loads[t];
        int irl = opt.irl < 0 ? n_distinct >= 2 : opt.irl;
        out->irl_enabled = (uint8_t)(irl != 0);
        rep->irl_used = irl != 0;
        for (unsigned ch = 0; ch < n_ch; ch++)
            for (unsigned f = 0; f < EMGSS_EST_NF; f++) {
                double mean = 0.0, pk[1024], ld[1024];
                size_t np = 0;
                for (size_t t = 0; t < n_trials && np < 1024; t++) {
                    double v = peaks[(t * n_ch + ch) * EMGSS_EST_NF + f];
                    mean += v;
                    pk[np] = v;
                    ld[np++] = loads[t];
                }
                mean /= (double)n_trials;
                if (f == EMGSS_EST_F_WC && nfe < 2) mean = mean > 0 ? mean : 1.0;
                if (!(mean > 0.0)) { free(peaks); free(loads); st = EMGSS_EINVAL; goto out; }
                out->feat_ref[ch][f] = (emgss_real)mean;
                out->irl_lambda[ch][f][0] = mean;
                out->irl_lambda[ch][f][1] = out->irl_lambda[ch][f][2] = 0.0;
                if (irl) {
                    double lam[3];
                    emgss_status s2 = emgss_irl_fit(ld, pk, np, 3, lam, NULL);
                    if (s2 == EMGSS_OK || s2 == EMGSS_WREDUCED) {
                        /* keep psi > 0 over the loads seen; else fall back to the mean */
                        int okp = 1;
                        for (size_t i = 0; i < np; i++) if (!(emgss_irl_psi(lam, ld[i]) > 0.0)) okp = 0;
                        if (okp) memcpy(out->irl_lambda[ch][f], lam, sizeof lam);
                    }
                }
            }
        free(peaks);
        free(loads);
    }
    for (size_t t = 0; t < n_trials; t++)
        for (size_t k = 0; k < td[t].nf; k++)
            for (unsigned ch = 0; ch < n_ch; ch++) {
                double sc[EMGSS_EST_NF];
                for (unsigned f = 0; f < EMGSS_EST_NF; f++)
                    sc[f] = out->irl_enabled ? emgss_irl_psi(out->irl_lambda[ch][f], td[t].load) : (double)out->feat_ref[ch][f];
                td[t].z[k * nz + ch * nfe] = feat_of(&td[t].feat[k], ch, EMGSS_EST_F_RMS) / sc[EMGSS_EST_F_RMS];
                if (nfe > 1) td[t].z[k * nz + ch * nfe + 1] = feat_of(&td[t].feat[k], ch, EMGSS_EST_F_WC) / sc[EMGSS_EST_F_WC];
                td[t].e[k * n_ch + ch] = feat_of(&td[t].feat[k], ch, EMGSS_EST_F_MAV) / sc[EMGSS_EST_F_MAV];
            }

    for (size_t t = 0; t < n_trials; t++) {
        td[t].lz = malloc(td[t].nf * nz * sizeof *td[t].lz);
        if (!td[t].lz) { st = EMGSS_EIO; goto out; }
        for (size_t i = 0; i < td[t].nf * nz; i++) td[t].lz[i] = log(td[t].z[i] > 1e-6 ? td[t].z[i] : 1e-6);
    }

    /* 4. dynamics: grid over (A, g, d, s4), least squares for the rest */
    pair_map pm;
    make_pairs(base, &pm);
    for (unsigned j = 0; j < nj; j++) {
        if (emgss__lsq_init(&acc[j], EMGSS_LSQ_MAX_P, 1) != 0) { for (unsigned i = 0; i < j; i++) emgss__lsq_free(&acc[i]); st = EMGSS_EIO; goto out; }
    }
    have_acc = 1;
    {
        static const double A_grid[] = {-3.0, -2.0, -1.0, -0.3, 0.0};
        static const double g_grid[] = {-0.3, -0.6, -0.8, -0.9};
        static const unsigned d_grid[] = {0, 2, 4};
        static const double s4_grid[] = {-3.0, 0.0, 3.0};
        const int damping = opt.model == EMGSS_CALIB_EMGSS;
        /* load terms (EMGSS model, >= 2 loads): -L sin(th), -L thd with the grid; then per joint
         * the activation gain per kg by a 1-D search at the chosen grid point */
        const int load_terms = damping && opt.load_dyn && n_loads >= 2 && max_load > 0.0;
        double gam[NCH_MAX] = {0};
        dyn_fit *best = malloc(sizeof *best), *cur = malloc(sizeof *cur);
        if (!best || !cur) { free(best); free(cur); st = EMGSS_EIO; goto out; }
        double bA = 0, bg = 0, bs4 = 0;
        unsigned bd = 0;
        best->score = DINF;
        for (size_t ia = 0; ia < sizeof A_grid / sizeof *A_grid; ia++)
            for (size_t ig = 0; ig < sizeof g_grid / sizeof *g_grid; ig++)
                for (size_t id = 0; id < sizeof d_grid / sizeof *d_grid; id++) {
                    int ok = 1;
                    for (size_t t = 0; t < n_trials && ok; t++)
                        ok = activation_of(base, &td[t], n_ch, A_grid[ia], g_grid[ig], d_grid[id], td[t].a) == 0;
                    if (!ok) { free(best); free(cur); st = EMGSS_EIO; goto out; }
                    for (size_t is = 0; is < sizeof s4_grid / sizeof *s4_grid; is++) {
                        if (fit_dynamics(&pm, td, n_trials, n_ch, nj, s4_grid[is], damping, NULL, load_terms, -1, acc, cur) != 0)
                            continue;
                        if (cur->score < best->score) {
                            *best = *cur;
                            bA = A_grid[ia]; bg = g_grid[ig]; bd = d_grid[id]; bs4 = s4_grid[is];
                        }
                    }
                }
        if (!isfinite(best->score)) { free(best); free(cur); st = EMGSS_ENUMERIC; goto out; }
        /* activations at the chosen point, for the gain search and the rest of the fit */
        for (size_t t = 0; t < n_trials; t++) activation_of(base, &td[t], n_ch, bA, bg, bd, td[t].a);
        if (load_terms) {
            /* gain 1 + gam L of the activations of the channels on joint j (their first joint):
             * gam max_load over -0.6 .. 0.6 in steps of 0.05, the least residual of joint j */
            for (unsigned j = 0; j < nj; j++) {
                double bgam = 0.0, bsc = DINF;
                for (int r = -12; r <= 12; r++) {
                    double gcand = 0.05 * r / max_load;
                    for (unsigned ch = 0; ch < n_ch; ch++) if (base->channels[ch].joint[0] == j) gam[ch] = gcand;
                    if (fit_dynamics(&pm, td, n_trials, n_ch, nj, bs4, damping, gam, 1, (int)j, acc, cur) != 0) continue;
                    double sc = cur->rss[j] / (cur->tss[j] > 0 ? cur->tss[j] : 1.0);
                    if (sc < bsc) { bsc = sc; bgam = gcand; }
                }
                for (unsigned ch = 0; ch < n_ch; ch++) if (base->channels[ch].joint[0] == j) gam[ch] = bgam;
                rep->act_gain_per_kg[j] = bgam;
                /* then each of those channels in turn, around the joint's gain: +-0.2 / max_load
                 * in steps of 0.05 / max_load (a muscle's IRL scale moves with the load in its
                 * own way), the least residual of joint j */
                for (unsigned ch = 0; ch < n_ch; ch++) {
                    if (base->channels[ch].joint[0] != j) continue;
                    const double g0 = gam[ch];
                    double bgc = g0, bsc2 = DINF;
                    for (int r = -4; r <= 4; r++) {
                        gam[ch] = g0 + 0.05 * r / max_load;
                        if (1.0 + gam[ch] * max_load < 0.2) continue;   /* keep the gain well above 0 */
                        if (fit_dynamics(&pm, td, n_trials, n_ch, nj, bs4, damping, gam, 1, (int)j, acc, cur) != 0) continue;
                        double sc = cur->rss[j] / (cur->tss[j] > 0 ? cur->tss[j] : 1.0);
                        if (sc < bsc2) { bsc2 = sc; bgc = gam[ch]; }
                    }
                    gam[ch] = bgc;
                }
            }
        }
        if (load_terms && fit_dynamics(&pm, td, n_trials, n_ch, nj, bs4, damping, gam, 1, -1, acc, best) != 0) {
            free(best); free(cur); st = EMGSS_ENUMERIC; goto out;
        }
        for (unsigned ch = 0; ch < n_ch; ch++) out->act_gain_per_kg[ch] = (emgss_real)gam[ch];
        out->act_shape = bA;
        out->act_g1 = out->act_g2 = bg;
        out->act_delay_frames = (uint16_t)bd;
        rep->act_shape = bA; rep->act_g = bg; rep->act_delay_frames = bd; rep->s4 = bs4;
        out->n_pairs = (uint8_t)pm.n;
        for (unsigned j = 0; j < nj; j++) {
            size_t c = 0;
            for (unsigned i = 0; i < pm.n; i++) {
                if (pm.joint[i] != j) continue;
                emgss_dyn_pair *p = &out->pairs[i];
                memset(p, 0, sizeof *p);
                p->muscle = (uint8_t)pm.ch[i];
                p->joint = (uint8_t)j;
                p->s0 = (emgss_real)best->w[j][c];
                p->s1 = (emgss_real)best->w[j][c + 1];
                p->s2 = (emgss_real)best->w[j][c + 2];
                p->s3 = (emgss_real)best->w[j][c + 3];
                p->s4 = (emgss_real)bs4;
                c += 4;
            }
            out->joints[j].s5 = (emgss_real)best->w[j][c];
            double dmp = damping ? best->w[j][c + 1] : 0.0;
            out->joints[j].damping_per_s = (emgss_real)(dmp > 0.0 ? dmp : 0.0);
            out->s5_per_kg[j] = (emgss_real)(load_terms ? best->w[j][c + 2] : 0.0);
            out->damping_per_kg[j] = (emgss_real)(load_terms ? best->w[j][c + 3] : 0.0);
            double n = (double)best->n;
            rep->dyn_rmse_rad_s2[j] = sqrt(best->rss[j] / n);
            rep->dyn_r2[j] = best->tss[j] > 0 ? 1.0 - best->rss[j] / best->tss[j] : 0.0;
        }
        free(best);
        free(cur);
    }
    out->integrator = EMGSS_DYN_EULER_PAPER;

    /* 5. measurement model (eq. 18) and R; Q */
    {
        const size_t m_meas = nz;
        double *res_sum = calloc(m_meas, sizeof *res_sum), *res_cross = calloc(m_meas * m_meas, sizeof *res_cross);
        double (*cw)[12] = calloc(m_meas, sizeof *cw);
        emgss_lsq ma;
        if (!res_sum || !res_cross || !cw || emgss__lsq_init(&ma, 12, 1) != 0) {
            free(res_sum); free(res_cross); free(cw); st = EMGSS_EIO; goto out;
        }
        for (unsigned ch = 0; ch < n_ch; ch++) {
            emgss_dyn_channel *dc = &out->channels[ch];
            const unsigned two = dc->n_joints == 2;
            const size_t p = two ? 12u : 6u;
            dc->n_feat = (uint8_t)nfe;
            for (unsigned f = 0; f < nfe; f++) {
                emgss__lsq_clear(&ma, p);
                double sy = 0, syy = 0;
                size_t n = 0;
                for (size_t t = 0; t < n_trials; t++)
                    for (size_t k = 0; k < td[t].nf; k++) {
                        if (!td[t].use[k]) continue;
                        double row[12];
                        unsigned ja = dc->joint[0], jb = two ? dc->joint[1] : 0;
                        if (two) emgss_dyn_meas_regressor2(td[t].thd[k * nj + ja], td[t].th[k * nj + ja],
                                                           td[t].thd[k * nj + jb], td[t].th[k * nj + jb], row);
                        else emgss_dyn_meas_regressor(td[t].thd[k * nj + ja], td[t].th[k * nj + ja], row);
                        double y = td[t].z[k * nz + ch * nfe + f];
                        emgss__lsq_add(&ma, row, &y, 1.0);
                        sy += y; syy += y * y; n++;
                    }
                double rss = 0;
                if (emgss__lsq_solve(&ma, 1e-8, cw[ch * nfe + f], &rss) != 0) {
                    emgss__lsq_free(&ma); free(res_sum); free(res_cross); free(cw); st = EMGSS_ENUMERIC; goto out;
                }
                for (size_t i = 0; i < 12; i++) dc->c[f][i] = i < p ? (emgss_real)cw[ch * nfe + f][i] : EMGSS_R(0.0);
                double tss = syy - sy * sy / (double)n;
                rep->meas_r2[ch][f] = tss > 0 ? 1.0 - rss / tss : 0.0;
            }
        }
        emgss__lsq_free(&ma);
        /* residual covariance */
        size_t n = 0;
        for (size_t t = 0; t < n_trials; t++)
            for (size_t k = 0; k < td[t].nf; k++) {
                if (!td[t].use[k]) continue;
                double r[2 * NCH_MAX] = {0};
                for (unsigned ch = 0; ch < n_ch; ch++) {
                    const emgss_dyn_channel *dc = &out->channels[ch];
                    double row[12];
                    unsigned ja = dc->joint[0], jb = dc->n_joints == 2 ? dc->joint[1] : 0;
                    size_t p = dc->n_joints == 2 ? 12u : 6u;
                    if (dc->n_joints == 2) emgss_dyn_meas_regressor2(td[t].thd[k * nj + ja], td[t].th[k * nj + ja],
                                                                   td[t].thd[k * nj + jb], td[t].th[k * nj + jb], row);
                    else emgss_dyn_meas_regressor(td[t].thd[k * nj + ja], td[t].th[k * nj + ja], row);
                    for (unsigned f = 0; f < nfe; f++) {
                        double zh = 0;
                        for (size_t i = 0; i < p; i++) zh += cw[ch * nfe + f][i] * row[i];
                        r[ch * nfe + f] = td[t].z[k * nz + ch * nfe + f] - zh;
                    }
                }
                for (size_t i = 0; i < m_meas; i++) {
                    res_sum[i] += r[i];
                    for (size_t j2 = 0; j2 < m_meas; j2++) res_cross[i * m_meas + j2] += r[i] * r[j2];
                }
                n++;
            }
        const size_t m = nz + ((opt.model == EMGSS_CALIB_EMGSS && opt.ridge_lags > 0) ? nj * (opt.ridge_vel && opt.ridge_lags >= 2 ? 2u : 1u) : 0u);
        memset(out->R, 0, sizeof out->R);
        for (size_t i = 0; i < m_meas; i++)
            for (size_t j2 = 0; j2 < m_meas; j2++) {
                double cov = (res_cross[i * m_meas + j2] - res_sum[i] * res_sum[j2] / (double)n) / (double)(n - 1);
                if (i == j2) cov = cov > 1e-8 ? cov : 1e-8;
                out->R[i * m + j2] = (emgss_real)cov;
            }
        free(res_sum); free(res_cross); free(cw);
    }
    /* Q: acceleration residual variance; integration residuals for velocity and angle */
    {
        const size_t n = 3u * nj;
        memset(out->Q, 0, sizeof out->Q);
        for (unsigned j = 0; j < nj; j++) {
            double sv = 0, st2 = 0;
            size_t cnt = 0;
            for (size_t t = 0; t < n_trials; t++)
                for (size_t k = 0; k + 1 < td[t].nf; k++) {
                    if (!td[t].use[k] || !td[t].use[k + 1]) continue;
                    double rv = td[t].thd[(k + 1) * nj + j] - td[t].thd[k * nj + j] - td[t].thdd[k * nj + j] * frame_s;
                    double rt = td[t].th[(k + 1) * nj + j] - td[t].th[k * nj + j] - td[t].thd[k * nj + j] * frame_s;
                    sv += rv * rv; st2 += rt * rt; cnt++;
                }
            double qa = rep->dyn_rmse_rad_s2[j] * rep->dyn_rmse_rad_s2[j];
            double qv = cnt ? sv / (double)cnt : 1e-6, qt = cnt ? st2 / (double)cnt : 1e-8;
            out->Q[(3 * j) * n + 3 * j] = (emgss_real)(qa > 1e-6 ? qa : 1e-6);
            out->Q[(3 * j + 1) * n + 3 * j + 1] = (emgss_real)(qv > 1e-8 ? qv : 1e-8);
            out->Q[(3 * j + 2) * n + 3 * j + 2] = (emgss_real)(qt > 1e-10 ? qt : 1e-10);
        }
    }

    /* 6. ridge sensor */
    out->ridge.n_lags = 0;
    out->ridge.vel = 0;
    out->ridge.n_quad = 0;
    if (opt.model == EMGSS_CALIB_EMGSS && opt.ridge_lags > 0) {
        /* fewer lags when channels x features x lags would exceed the estimator's capacity */
        if ((size_t)opt.ridge_lags * nz > EMGSS_EST_RIDGE_MAX) opt.ridge_lags = (unsigned)(EMGSS_EST_RIDGE_MAX / nz);
        const unsigned step = opt.ridge_lag_step ? opt.ridge_lag_step : 1u;
        double var[NJ_MAX];
        ridge_wrow wr[NJ_MAX];
        fold_a = malloc(4 * sizeof *fold_a);
        fold_v = malloc(4 * sizeof *fold_v);
        if (!fold_a || !fold_v) { st = EMGSS_EIO; goto out; }
        /* the lead candidate read-outs: 2 nj right-hand sides must fit */
        lead = opt.ridge_lead && 2u * nj <= EMGSS_LSQ_MAX_RHS ? opt.ridge_lead : 0u;
        n_lc = lead ? (3u * nj <= EMGSS_LSQ_MAX_RHS ? 3u : 2u) : 1u; /* leads 0, lead (, 2 lead) */
        /* quadratic terms on at most the lags that fit the estimator's capacity */
        unsigned nq = opt.ridge_quad < opt.ridge_lags ? opt.ridge_quad : opt.ridge_lags;
        if ((size_t)nq * nz > EMGSS_EST_RIDGE_QMAX) nq = (unsigned)(EMGSS_EST_RIDGE_QMAX / nz);
        if (fit_ridge(base, td, n_trials, nj, opt.ridge_lags, step, 0, nq, lead, n_lc, wr, var, &rep->ridge_lambda, &nq,
                      fold_a) != 0) {
            st = EMGSS_ENUMERIC;
            goto out;
        }
        out->ridge.n_quad = (uint8_t)nq;
        for (unsigned j = 0; j < nj; j++) ridge_put(wr[j], out->ridge.w[j], out->ridge.wq[j]);
        if (lead) {
            memcpy(lead_a, wr + nj, (n_lc - 1u) * nj * sizeof *wr);
            for (unsigned j = 0; j < (n_lc - 1u) * nj; j++) lead_var_a[j] = var[nj + j] > 1e-8 ? var[nj + j] : 1e-8;
        }
        for (unsigned j = 0; j < nj; j++) {
            out->ridge.var_rad2[j] = (emgss_real)(var[j] > 1e-8 ? var[j] : 1e-8);
            rep->ridge_cv_rmse_rad[j] = sqrt(var[j]);
        }
        out->ridge.n_lags = (uint8_t)opt.ridge_lags;
        out->ridge.lag_step = (uint8_t)step;
        if (opt.ridge_vel && opt.ridge_lags >= 2) {
            unsigned nq_v = 0;
            if (fit_ridge(base, td, n_trials, nj, opt.ridge_lags, step, 1, 0, lead, n_lc, wr, var,
                          &rep->ridge_vel_lambda, &nq_v, fold_v) != 0) {
                st = EMGSS_ENUMERIC;
                goto out;
            }
            for (unsigned j = 0; j < nj; j++) ridge_put(wr[j], out->ridge.wv[j], NULL);
            if (lead) {
                memcpy(lead_v, wr + nj, (n_lc - 1u) * nj * sizeof *wr);
                for (unsigned j = 0; j < (n_lc - 1u) * nj; j++) lead_var_v[j] = var[nj + j] > 1e-6 ? var[nj + j] : 1e-6;
            }
            for (unsigned j = 0; j < nj; j++) {
                out->ridge.vel_var[j] = (emgss_real)(var[j] > 1e-6 ? var[j] : 1e-6);
                rep->ridge_vel_cv_rmse_rad_s[j] = sqrt(var[j]);
            }
            out->ridge.vel = 1;
        }
        const size_t m = emgss_est_meas_len(out);
        for (unsigned j = 0; j < nj; j++) {
            size_t i = nz + j;
            out->R[i * m + i] = out->ridge.var_rad2[j];
            if (out->ridge.vel) {
                i = nz + nj + j;
                out->R[i * m + i] = out->ridge.vel_var[j];
            }
        }
    }

    /* 7. initial state, P0, limits, rest activations */
    {
        const size_t n = 3u * nj;
        memset(out->x0, 0, sizeof out->x0);
        memset(out->P0, 0, sizeof out->P0);
        for (unsigned j = 0; j < nj; j++) {
            double s = 0, s2 = 0, lo = DINF, hi = -DINF;
            size_t cnt = 0;
            for (size_t t = 0; t < n_trials; t++)
                for (size_t k = 0; k < td[t].nf; k++) {
                    if (!td[t].use[k]) continue;
                    double v = td[t].th[k * nj + j];
                    s += v; s2 += v * v; cnt++;
                    if (v < lo) lo = v;
                    if (v > hi) hi = v;
                }
            double mean = s / (double)cnt, var = s2 / (double)cnt - mean * mean;
            out->x0[3 * j + 2] = (emgss_real)mean;
            out->P0[(3 * j) * n + 3 * j] = EMGSS_R(1.0);
            out->P0[(3 * j + 1) * n + 3 * j + 1] = EMGSS_R(0.25);
            out->P0[(3 * j + 2) * n + 3 * j + 2] = (emgss_real)(var > 1e-4 ? var : 1e-4);
            double mg = opt.limit_margin * (hi - lo);
            out->theta_min_rad[j] = (emgss_real)(lo - mg);
            out->theta_max_rad[j] = (emgss_real)(hi + mg);
        }
        for (unsigned ch = 0; ch < n_ch; ch++) {
            size_t cnt = 0;
            for (size_t t = 0; t < n_trials; t++)
                for (size_t k = 0; k < td[t].nf; k++) if (td[t].use[k]) tmp[cnt++] = td[t].a[k * n_ch + ch];
            double q = cnt ? quantile(tmp, cnt, 0.05, tmp + cnt) : 0.0;
            out->act_rest[ch] = (emgss_real)(q < 0 ? 0 : (q > 1 ? 1 : q));
        }
    }
    out->open_loop = 0;
    out->load_kg = trials[0].load_kg;
    /* the read-outs' innovation gate (EMGSS model): a fixed 5 standard deviations, a guard
     * against read-outs thrown far off by interference (docs/calibration.md 2.10) */
    out->ridge.gate = out->ridge.n_lags ? EMGSS_R(5.0) : EMGSS_R(0.0);
    /* the read-outs' power-on history (docs/calibration.md 2.11) */
    out->ridge.pad = (uint8_t)(out->ridge.n_lags && opt.ridge_pad ? 1 : 0);
    /* 8. the process-noise scale per joint by blocked CV (EMGSS model with the ridge sensor) */
    for (unsigned j = 0; j < nj; j++) { rep->q_scale[j] = 1.0; rep->hill[j] = 1; rep->ridge_lead[j] = 0; }
    if (out->ridge.n_lags && opt.q_select && fold_a && fold_v) {
        cv_ctx cx;
        if (cv_open(&cx, trials, td, n_trials, out) != 0) { st = EMGSS_EIO; goto out; }
        int bad = select_q(&cx, out, fold_a, fold_v, opt.hill_select, rep->q_scale, rep->hill) != 0 ||
                  (lead && select_lead(&cx, out, fold_a, fold_v, lead_a, lead_v, lead_var_a, lead_var_v, lead, n_lc,
                                       rep->ridge_lead) != 0);
        cv_free(&cx);
        if (bad) { st = EMGSS_EIO; goto out; }
    }
out:
    free(fold_a);
    free(fold_v);
    if (have_acc) for (unsigned j = 0; j < nj; j++) emgss__lsq_free(&acc[j]);
    free_tdata(td, n_trials);
    free(tmp);
    free(buf);
    free(fe);
    free(fe_cfg);
    return st;
}
