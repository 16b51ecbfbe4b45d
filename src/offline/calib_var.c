/* SPDX-License-Identifier: MIT */
/* calib_var.c: calibration step 9: the angle sd (cfg var_scale, var_floor_rad2, var_cap_rad2) fitted to the errors of the blocked inner CV (calib_internal.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "calib_internal.h"

/* The reported angle variance is v = a P + b (estimator.h), P the UKF's own posterior angle
 * variance. The UKF treats the read-outs' error as white, but it is slow and correlated, so P
 * is several times too small; (a, b) per joint are chosen to minimise the mean Gaussian
 * negative log-likelihood  ln v + e^2 / v  of the errors e of the same blocked-CV runs that
 * chose Q and the lead (every training quarter estimated causally by read-outs trained without
 * it, from the prior at its first frame), on the final cfg. b runs over a grid of shares of the
 * mean squared error (0 included), a by golden-section search on ln a for each, the floor then
 * refined. The errors have heavier tails than a Gaussian (a read-out that is off stays off for
 * a while), so the NLL fit alone leaves too few frames inside +-2 sd; both terms are then
 * scaled by c^2, c = the 95.45 % quantile of |e| / sqrt(a P + b) over 2, so that 95.45 % of a
 * new block's errors lie inside +-2 sd: the errors come in episodes, each CV block (a trial's
 * quarter) at its own level, and a test block's level is one more draw, so the quantile is
 * that of the CV frames with their log level spread by the variance the pooled frames lack
 * (level_sd: 2 tau^2 / K over K blocks, a normal spread, 5 Gauss-Hermite nodes). */

#define VAR_MIN_FRAMES 50u   /* fewer scored CV frames of a joint: its UKF variance is kept */
#define VAR_NB 25u           /* floor grid: 0 and mean(e^2) 10^(-3 + 3.5 i / (VAR_NB - 2)) */
#define VAR_GOLD_IT 60u
#define VAR_LNA_LO (-9.0)    /* ln a searched in [VAR_LNA_LO, VAR_LNA_HI] */
#define VAR_LNA_HI 12.0
#define VAR_COVER2 0.9545 /* the Gaussian share inside +-2 sd */
#define VAR_BLK_MIN 10u    /* fewer scored frames in a CV block: its level is not counted */
#define VAR_LVL_MIN_K 3u   /* fewer counted blocks: no level spread (level_sd) */

/* Mean of ln v + e^2 / v over the n (e^2, P) pairs rec[2 i], rec[2 i + 1] (stride 2 nj). */
static double mean_nll(const double *rec, size_t n, size_t stride, double a, double b)
{
    double s = 0;
    for (size_t i = 0; i < n; i++) {
        const double e2 = rec[i * stride], v = a * rec[i * stride + 1] + b;
        if (!(v > 0)) return HUGE_VAL;
        s += log(v) + e2 / v;
    }
    return s / (double)n;
}

/* The a minimising mean_nll for the floor b (golden section on ln a); its NLL into *nll. */
static double best_scale(const double *rec, size_t n, size_t stride, double b, double *nll)
{
    const double g = 0.6180339887498949;
    double lo = VAR_LNA_LO, hi = VAR_LNA_HI;
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = mean_nll(rec, n, stride, exp(x1), b), f2 = mean_nll(rec, n, stride, exp(x2), b);
    for (unsigned it = 0; it < VAR_GOLD_IT; it++) {
        if (f1 <= f2) { hi = x2; x2 = x1; f2 = f1; x1 = hi - g * (hi - lo); f1 = mean_nll(rec, n, stride, exp(x1), b); }
        else { lo = x1; x1 = x2; f1 = f2; x2 = lo + g * (hi - lo); f2 = mean_nll(rec, n, stride, exp(x2), b); }
    }
    *nll = f1 <= f2 ? f1 : f2;
    return exp(f1 <= f2 ? x1 : x2);
}

/* The floor of grid point i (0: none). */
static double grid_floor(double e2m, unsigned i)
{
    return i ? e2m * pow(10.0, -3.0 + 3.5 * (double)(i - 1) / (double)(VAR_NB - 2)) : 0.0;
}

void emgss__calib_var_model(const double *rec, size_t n, size_t stride, double *a_out, double *b_out)
{
    const double g = 0.6180339887498949;
    double e2m = 0;
    for (size_t i = 0; i < n; i++) e2m += rec[i * stride];
    e2m /= (double)(n ? n : 1);
    double best = HUGE_VAL, nll;
    unsigned bi = 0;
    *a_out = 1.0;
    *b_out = 0.0;
    for (unsigned i = 0; i < VAR_NB; i++) {
        const double b = grid_floor(e2m, i), a = best_scale(rec, n, stride, b, &nll);
        if (nll < best) { best = nll; bi = i; *a_out = a; *b_out = b; }
    }
    if (bi == 0) return;
    /* refine the floor between the grid's neighbours of the best (golden section) */
    double lo = grid_floor(e2m, bi - 1), hi = grid_floor(e2m, bi + 1 < VAR_NB ? bi + 1 : bi);
    for (unsigned it = 0; it < VAR_GOLD_IT / 2; it++) {
        const double b1 = hi - g * (hi - lo), b2 = lo + g * (hi - lo);
        double n1, n2;
        const double a1 = best_scale(rec, n, stride, b1, &n1), a2 = best_scale(rec, n, stride, b2, &n2);
        if (n1 <= n2) hi = b2; else lo = b1;
        if (n1 < best) { best = n1; *a_out = a1; *b_out = b1; }
        if (n2 < best) { best = n2; *a_out = a2; *b_out = b2; }
    }
}

/* Pairs (value, weight) by value. */
static int cmp_pair(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The spread sd of a new block's log level about the pooled frames': the levels u_k (log mean
 * of z = e^2 / v over each run of frames of one block with at least VAR_BLK_MIN) vary with
 * variance tau^2 (unbiased over the K blocks); a new block's u - mean(u) has variance
 * tau^2 (1 + 1/K), the pooled frames' blocks (K - 1)/K tau^2 about their mean: 2 tau^2 / K is
 * missing. 0 with fewer than VAR_LVL_MIN_K blocks: from 2 levels tau^2 is one squared
 * difference (1 degree of freedom; a new level's predictive is then a Cauchy, with no 2-sd
 * quantile), and exp() of that noise is no spread: two CV blocks of a short walking trial at
 * 31 and 1.4 deg RMS gave c^2 = 285, an sd of 410 deg; the pooled quantile is used instead.
 * z in tmp[0..n). */
static double level_sd(const double *z, size_t n, const unsigned *blk)
{
    double su = 0, su2 = 0;
    unsigned k = 0;
    for (size_t i = 0; blk && i < n;) {
        size_t e = i;
        double s = 0;
        while (e < n && blk[e] == blk[i]) s += z[e++];
        if (e - i >= VAR_BLK_MIN && s > 0) {
            const double u = log(s / (double)(e - i));
            su += u; su2 += u * u; k++;
        }
        i = e;
    }
    if (k < VAR_LVL_MIN_K) return 0.0;
    const double tau2 = fmax(0.0, (su2 - su * su / k) / (k - 1));
    return sqrt(2.0 * tau2 / k);
}

double emgss__calib_var_cover(const double *rec, size_t n, size_t stride, const unsigned *blk, double a, double b,
                              double *tmp)
{
    /* Gauss-Hermite nodes and weights of int f(x) exp(-x^2) dx: the level's normal spread */
    static const double gx[EMGSS__CALIB_VAR_NODES] = {-2.0201828704560856, -0.9585724646138185, 0.0,
                                                      0.9585724646138185, 2.0201828704560856};
    static const double gw[EMGSS__CALIB_VAR_NODES] = {0.019953242059045913, 0.3936193231522412, 0.9453087204829419,
                                                      0.3936193231522412, 0.019953242059045913};
    if (n == 0) return 1.0;
    for (size_t i = 0; i < n; i++) tmp[i] = rec[i * stride] / (a * rec[i * stride + 1] + b);
    const double sd = level_sd(tmp, n, blk);
    /* in place from the end: tmp[i] is read before pairs (2 NODES i ...) overwrite it */
    double wsum = 0;
    for (unsigned g = 0; g < EMGSS__CALIB_VAR_NODES; g++) wsum += gw[g];
    for (size_t i = n; i-- > 0;) {
        const double z = tmp[i];
        for (unsigned g = 0; g < EMGSS__CALIB_VAR_NODES; g++) {
            tmp[2 * (EMGSS__CALIB_VAR_NODES * i + g)] = z * exp(1.4142135623730951 * gx[g] * sd);
            tmp[2 * (EMGSS__CALIB_VAR_NODES * i + g) + 1] = gw[g] / wsum;
        }
    }
    const size_t m = EMGSS__CALIB_VAR_NODES * n;
    qsort(tmp, m, 2 * sizeof *tmp, cmp_pair);
    double acc = 0, q = tmp[2 * (m - 1)];
    for (size_t i = 0; i < m; i++) {
        acc += tmp[2 * i + 1];
        if (acc >= VAR_COVER2 * (double)n - 1e-9 * (double)n) { q = tmp[2 * i]; break; }
    }
    const double c2 = q / 4.0;
    return c2 > 0 && isfinite(c2) ? c2 : 1.0;
}

/* The cap of joint j's reported variance: the variance of the training angles (the usable
 * frames of every trial) about their mean, the mean squared error of the training mean as a
 * predictor; 0 (no cap) with fewer than 2 usable frames. */
static double angle_var_cap(const emgss__calib_cv *x, unsigned j, unsigned nj)
{
    double s = 0, s2 = 0, n = 0;
    for (size_t t = 0; t < x->n_trials; t++) {
        const emgss__calib_td *d = &x->td[t];
        for (size_t k = 0; k < d->nf; k++) {
            if (!d->use[k]) continue;
            const double th = d->th[k * nj + j];
            s += th; s2 += th * th; n += 1;
        }
    }
    if (n < 2) return 0.0;
    const double v = (s2 - s * s / n) / n;
    return v > 0 && isfinite(v) ? v : 0.0;
}

emgss_status emgss__calib_var_fit(emgss__calib_cv *x, emgss_est_cfg *out, emgss__calib_readout_fits *rf,
                                  const unsigned *jcol, emgss__calib_ctx *c)
{
    const unsigned nj = out->n_joints;
    size_t cap = 0;
    for (size_t t = 0; t < x->n_trials; t++) cap += x->td[t].nf;
    double *rec = emgss__calib_malloc((cap ? cap : 1) * nj * 2, sizeof *rec);
    double *tmp = emgss__calib_malloc((cap ? cap : 1) * 2 * EMGSS__CALIB_VAR_NODES, sizeof *tmp);
    unsigned *blk = emgss__calib_malloc(cap ? cap : 1, sizeof *blk);
    if (!rec || !tmp || !blk) { free(rec); free(tmp); free(blk); return EMGSS_ENOMEM; }
    double err[EMGSS__CALIB_NJ] = {0};
    *x->c = *out;
    for (unsigned j = 0; j < nj; j++) x->c->var_scale[j] = x->c->var_floor_rad2[j] = x->c->var_cap_rad2[j] = 0;
    x->c->unsure_sd_rad = 0;
    x->rec = rec;
    x->rec_blk = blk;
    x->rec_cap = cap;
    x->rec_n = 0;
    x->jcol = jcol;
    emgss_status st = emgss__calib_cv_run(x, rf->fold_a, rf->fold_v, 0, err);
    x->rec = NULL;
    x->rec_blk = NULL;
    x->jcol = NULL;
    if (st == EMGSS_OK) {
        for (unsigned j = 0; j < nj; j++) {
            if (x->rec_n < VAR_MIN_FRAMES) {
                emgss__calib_note(c, "angle sd: too few inner-CV frames: the UKF's own variance is reported");
                break;
            }
            double a, b;
            emgss__calib_var_model(rec + 2 * j, x->rec_n, 2u * nj, &a, &b);
            const double c2 = emgss__calib_var_cover(rec + 2 * j, x->rec_n, 2u * nj, blk, a, b, tmp);
            out->var_scale[j] = (emgss_real)(c2 * a);
            out->var_floor_rad2[j] = (emgss_real)(c2 * b);
            out->var_cap_rad2[j] = (emgss_real)angle_var_cap(x, j, nj);
        }
    }
    free(rec);
    free(tmp);
    free(blk);
    return st;
}
