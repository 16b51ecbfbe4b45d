/* SPDX-License-Identifier: MIT */
/* test_calib_steps.c: the steps of emgss_calib_run (calib_internal.h) on constructed data with known answers. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "offline/calib_internal.h"
#include "rng.h"
#include "xt.h"
XT_MAIN_DEFS

static double *dalloc(size_t n) { double *p = calloc(n ? n : 1, sizeof *p); XT_REQUIRE(p != NULL); return p; }

/* A trial of nf frames, one joint, n_ch channels, every frame usable. */
static void td_make(emgss__calib_td *d, size_t nf, unsigned n_ch, size_t nz)
{
    memset(d, 0, sizeof *d);
    d->nf = nf;
    d->feat = calloc(nf, sizeof *d->feat);
    d->th = dalloc(nf); d->thd = dalloc(nf); d->thdd = dalloc(nf);
    d->use = malloc(nf);
    d->z = dalloc(nf * nz); d->e = dalloc(nf * n_ch); d->a = dalloc(nf * n_ch); d->lz = dalloc(nf * nz);
    XT_REQUIRE(d->feat && d->use);
    memset(d->use, 1, nf);
}

static void td_free(emgss__calib_td *d)
{
    free(d->feat); free(d->th); free(d->thd); free(d->thdd); free(d->use);
    free(d->z); free(d->e); free(d->a); free(d->lz);
}

/* The least squares of the dynamics recovers the coefficients that made the accelerations:
 * thdd[k+1] = sum_pair (s0 a + s1 a th + s2 a th^2 + s3 exp(s4 th)) - s5 sin th - d thd. */
static void test_fit_dynamics(void)
{
    const size_t nf = 600;
    emgss_est_cfg base;
    emgss_est_cfg_default(&base, 2, 1, 2000.0);
    emgss__calib_pairs pm;
    emgss__calib_make_pairs(&base, &pm);
    XT_EQ_INT(pm.n, 2);
    emgss__calib_td d;
    td_make(&d, nf, 2, 2);
    const double s4 = 3.0;
    const double w[10] = {4.0, -1.5, 0.7, 0.2, -3.0, 2.0, -0.4, -0.1, 9.0, 1.3}; /* 2 pairs, s5, damping */
    for (size_t k = 0; k < nf; k++) {
        d.th[k] = 0.8 * sin(0.031 * (double)k) + 0.2 * sin(0.17 * (double)k);
        d.thd[k] = cos(0.05 * (double)k);
        d.a[k * 2] = 0.5 + 0.4 * sin(0.013 * (double)k + 1.0);
        d.a[k * 2 + 1] = 0.5 + 0.4 * cos(0.021 * (double)k);
    }
    for (size_t k = 0; k + 1 < nf; k++) {
        double th = d.th[k], y = 0.0;
        for (unsigned i = 0; i < 2; i++) {
            double a = d.a[k * 2 + i];
            y += w[4 * i] * a + w[4 * i + 1] * a * th + w[4 * i + 2] * a * th * th + w[4 * i + 3] * exp(s4 * th);
        }
        d.thdd[k + 1] = y - w[8] * sin(th) - w[9] * d.thd[k];
    }
    emgss_lsq acc;
    XT_REQUIRE(emgss__lsq_init(&acc, EMGSS_LSQ_MAX_P, 1) == EMGSS_OK);
    emgss__calib_dyn_fit *fit = malloc(sizeof *fit);
    XT_REQUIRE(fit != NULL);
    XT_EQ_INT(emgss__calib_fit_dynamics(&pm, &d, 1, 2, 1, s4, 1, NULL, 0, -1, &acc, fit), EMGSS_OK);
    XT_EQ_INT(fit->p[0], 10);
    XT_EQ_INT(fit->n, nf - 1);
    /* the pairs of one joint share the passive column exp(s4 th): only the sum of their s3
     * is determined (the minimum-norm split: equal halves) */
    for (int i = 0; i < 10; i++)
        if (i != 3 && i != 7) XT_NEAR(fit->w[0][i], w[i], 1e-4, 1e-4);
    XT_NEAR(fit->w[0][3] + fit->w[0][7], w[3] + w[7], 1e-4, 1e-4);
    XT_NEAR(fit->w[0][3], fit->w[0][7], 1e-6, 0);
    XT_CHECK(fit->rss[0] < 1e-6 * fit->tss[0]);
    /* too few rows for the columns: refused as numeric, not solved */
    memset(d.use + 15, 0, nf - 15);
    XT_EQ_INT(emgss__calib_fit_dynamics(&pm, &d, 1, 2, 1, s4, 1, NULL, 0, -1, &acc, fit), EMGSS_ENUMERIC);
    free(fit);
    emgss__lsq_free(&acc);
    td_free(&d);
}

/* Smoothing: a constant angle with missing frames stays constant with zero derivatives; a
 * ramp keeps its slope away from the ends; a joint with no finite angle is refused. */
static void test_smooth_angle(void)
{
    const size_t nf = 400;
    double *ang = dalloc(nf), *th = dalloc(nf), *thd = dalloc(nf), *thdd = dalloc(nf);
    for (size_t k = 0; k < nf; k++) ang[k] = (k % 7 == 3) ? (double)NAN : 0.5;
    XT_EQ_INT(emgss__calib_smooth_angle(ang, nf, 1, 0.01, 8.0, th, thd, thdd), EMGSS_OK);
    for (size_t k = 0; k < nf; k++) { XT_NEAR(th[k], 0.5, 1e-9, 0); XT_NEAR(thd[k], 0.0, 1e-6, 0); }
    for (size_t k = 0; k < nf; k++) ang[k] = 0.1 + 0.02 * (double)k; /* 2 rad/s at 100 frames/s */
    XT_EQ_INT(emgss__calib_smooth_angle(ang, nf, 1, 0.01, 8.0, th, thd, thdd), EMGSS_OK);
    for (size_t k = 50; k < nf - 50; k++) {
        XT_NEAR(th[k], ang[k], 1e-6, 0);
        XT_NEAR(thd[k], 2.0, 1e-4, 0);
        XT_NEAR(thdd[k], 0.0, 1e-2, 0);
    }
    for (size_t k = 0; k < nf; k++) ang[k] = (double)NAN;
    XT_EQ_INT(emgss__calib_smooth_angle(ang, nf, 1, 0.01, 8.0, th, thd, thdd), EMGSS_ENUMERIC);
    free(ang); free(th); free(thd); free(thdd);
}

/* The ridge read-out fit on a linear relation th = 0.3 + 0.5 lz0 - 0.2 lz1 (one lag): the
 * weights come back, the CV error is near zero and the smallest lambda wins. */
static void test_fit_ridge(void)
{
    const size_t nf = 800;
    emgss_est_cfg b;
    emgss_est_cfg_default(&b, 2, 1, 2000.0);
    b.n_feat = 1;
    emgss__calib_td d;
    td_make(&d, nf, 2, 2);
    for (size_t k = 0; k < nf; k++) {
        d.lz[2 * k] = sin(0.037 * (double)k);
        d.lz[2 * k + 1] = cos(0.011 * (double)k) + 0.3 * sin(0.2 * (double)k);
        d.th[k] = 0.3 + 0.5 * d.lz[2 * k] - 0.2 * d.lz[2 * k + 1];
    }
    emgss__calib_wrow w[1];
    double var[1], lambda = 0;
    unsigned nq = 9;
    XT_EQ_INT(emgss__calib_fit_ridge(&b, &d, 1, 1, 1, 1, 0, 0, 0, 1, w, var, &lambda, &nq, NULL), EMGSS_OK);
    XT_NEAR(w[0][0], 0.3, 2e-3, 0);
    XT_NEAR(w[0][1], 0.5, 2e-3, 0);
    XT_NEAR(w[0][2], -0.2, 2e-3, 0);
    XT_CHECK(var[0] < 1e-5);
    XT_NEAR(lambda, 1e-4, 0, 1e-12);
    XT_EQ_INT(nq, 0);
    /* no usable row */
    memset(d.use, 0, nf);
    XT_EQ_INT(emgss__calib_fit_ridge(&b, &d, 1, 1, 1, 1, 0, 0, 0, 1, w, var, &lambda, &nq, NULL), EMGSS_ENUMERIC);
    td_free(&d);
}

/* The CV selections pick the least error; ties keep scale 1 with the Hill model, and lead 0. */
static void test_cv_picks(void)
{
    double err[2][EMGSS__CALIB_QSEL_N][EMGSS__CALIB_NJ];
    for (unsigned h = 0; h < 2; h++)
        for (unsigned q = 0; q < EMGSS__CALIB_QSEL_N; q++)
            for (unsigned j = 0; j < EMGSS__CALIB_NJ; j++) err[h][q][j] = 10.0;
    err[1][3][0] = 9.0;              /* joint 0: without Hill, scale index 3 */
    err[0][0][1] = 9.5;              /* joint 1: with Hill, scale index 0 ... */
    err[1][0][1] = 9.5;              /* ... not the tie without Hill */
    unsigned hb[EMGSS__CALIB_NJ], qb[EMGSS__CALIB_NJ];
    emgss__calib_pick_q((const double (*)[EMGSS__CALIB_QSEL_N][EMGSS__CALIB_NJ])err, 2, 3, hb, qb);
    XT_EQ_INT(hb[0], 1); XT_EQ_INT(qb[0], 3);
    XT_EQ_INT(hb[1], 0); XT_EQ_INT(qb[1], 0);
    XT_EQ_INT(hb[2], 0); XT_EQ_INT(qb[2], 1);   /* all equal: scale 1.0, Hill on */
    XT_NEAR(emgss__calib_qsel_grid[0][1], 1.0, 0, 0);
    /* without hill_select only row 0 counts */
    emgss__calib_pick_q((const double (*)[EMGSS__CALIB_QSEL_N][EMGSS__CALIB_NJ])err, 1, 1, hb, qb);
    XT_EQ_INT(hb[0], 0); XT_EQ_INT(qb[0], 1);
    double el[3][EMGSS__CALIB_NJ] = {{5, 5, 5, 5}, {4, 5, 6, 5}, {4.5, 5, 3, 5}};
    unsigned lb[EMGSS__CALIB_NJ];
    emgss__calib_pick_lead((const double (*)[EMGSS__CALIB_NJ])el, 3, 3, lb);
    XT_EQ_INT(lb[0], 1); XT_EQ_INT(lb[1], 0); XT_EQ_INT(lb[2], 2);
    emgss__calib_pick_lead((const double (*)[EMGSS__CALIB_NJ])el, 2, 3, lb);
    XT_EQ_INT(lb[2], 0);
    /* the eq. 18 scale: the least total over the quarters, not the most quarters won */
    const double qe[3][4] = {{4, 4, 4, 4}, {3, 3, 3, 8}, {1, 5, 5, 4.5}};
    XT_EQ_INT(emgss__calib_pick_meas(qe, 3), 2);
    XT_EQ_INT(emgss__calib_pick_meas(qe, 2), 0);   /* 17 against 16: as fitted */
    const double qt[2][4] = {{1, 2, 3, 4}, {4, 3, 2, 1}};
    XT_EQ_INT(emgss__calib_pick_meas(qt, 2), 0);   /* a tie: as fitted */
    XT_NEAR(emgss__calib_msel_grid[0], 1.0, 0, 0);
}

/* The held-out eq. 18 fits of the CV (calib_meas.c): z = 0.3 + 0.2 th except in quarter 2,
 * where z = 0.9 + 0.2 th. Fold 2's fit (without quarter 2 and the frames within span of it)
 * recovers the line exactly and its R is the floor; the other folds and the full fit see the
 * shift. On a trial too short for a fold's training frames, that fold takes the full fit. */
static void test_meas_folds(void)
{
    const size_t nf = 400, span = 10;
    emgss__calib_td d;
    td_make(&d, nf, 1, 1);
    for (size_t k = 0; k < nf; k++) {
        d.th[k] = 0.2 + 1.2 * sin(0.05 * (double)k);
        d.thd[k] = 0.06 * cos(0.05 * (double)k);
        d.z[k] = (k >= 200 && k < 300 ? 0.9 : 0.3) + 0.2 * d.th[k];
    }
    emgss_est_cfg out;
    emgss_est_cfg_default(&out, 1, 1, 2000.0);
    out.n_feat = 1;
    out.channels[0].n_feat = 1;
    out.ridge.n_lags = 0;
    emgss_calib_report rep;
    memset(&rep, 0, sizeof rep);
    emgss__calib_ctx c;
    memset(&c, 0, sizeof c);
    c.base = &out;
    emgss_calib_opts_default(&c.opt, EMGSS_CALIB_EMGSS);
    c.td = &d; c.n_trials = 1;
    c.n_ch = 1; c.nj = 1; c.nfe = 1; c.nz = 1; c.frame_s = 0.01;
    c.rep = &rep;
    XT_REQUIRE(emgss__calib_meas(&c, &out) == EMGSS_OK);
    emgss__calib_meas_cv *mf = calloc(1, sizeof *mf);
    XT_REQUIRE(mf != NULL);
    XT_REQUIRE(emgss__calib_meas_folds(&c, &out, span, mf) == EMGSS_OK);
    double row[12];
    emgss_dyn_meas_regressor(d.thd[10], d.th[10], row);   /* a training frame of fold 2 */
    double zh[4], zfull = 0;
    for (unsigned f = 0; f < 4; f++) {
        XT_EQ_INT(mf->ok[f], 1);
        zh[f] = 0;
        for (unsigned i = 0; i < 6; i++) zh[f] += (double)mf->c[f][0][0][i] * row[i];
    }
    for (unsigned i = 0; i < 6; i++) zfull += (double)out.channels[0].c[0][i] * row[i];
    XT_NEAR(zh[2], 0.3 + 0.2 * d.th[10], 1e-5, 0);
    XT_NEAR((double)mf->R[2][0][0], 1e-8, 1e-9, 0);
    for (unsigned f = 0; f < 4; f++)
        if (f != 2) XT_CHECK_MSG(zh[f] > 0.3 + 0.2 * d.th[10] + 0.05 && (double)mf->R[f][0][0] > 0.01, "fold %u: %g, R %g", f, zh[f], (double)mf->R[f][0][0]);
    XT_CHECK(zfull > 0.3 + 0.2 * d.th[10] + 0.05 && (double)out.R[0] > 0.01);
    /* 40 frames, span 15: fold 1 (frames 10-19) keeps only frames 35-39, too few for 6 columns */
    d.nf = 40;
    XT_REQUIRE(emgss__calib_meas(&c, &out) == EMGSS_OK);
    XT_REQUIRE(emgss__calib_meas_folds(&c, &out, 15, mf) == EMGSS_OK);
    XT_EQ_INT(mf->ok[1], 0);
    XT_CHECK(memcmp(mf->c[1][0], out.channels[0].c, sizeof mf->c[1][0]) == 0);
    XT_CHECK(mf->R[1][0][0] == out.R[0]);
    d.nf = nf;
    free(mf);
    td_free(&d);
}

/* Normalisation over more than 1,024 trials: the reference is the mean peak of every trial
 * (it was the sum of the first 1,024 divided by all of them). */
static void test_normalise_many_trials(void)
{
    const size_t n_trials = 1100, nf = 10;
    emgss_est_cfg base, out;
    emgss_est_cfg_default(&base, 1, 1, 2000.0);
    emgss_calib_report rep;
    memset(&rep, 0, sizeof rep);
    emgss__calib_ctx c;
    memset(&c, 0, sizeof c);
    c.base = &base;
    emgss_calib_opts_default(&c.opt, EMGSS_CALIB_PAPER);
    c.opt.irl = 0;
    c.n_trials = n_trials;
    c.n_ch = 1; c.nj = 1; c.nfe = 2; c.nz = 2;
    c.rep = &rep;
    c.td = calloc(n_trials, sizeof *c.td);
    XT_REQUIRE(c.td != NULL);
    for (size_t t = 0; t < n_trials; t++) {
        td_make(&c.td[t], nf, 1, 2);
        free(c.td[t].lz);
        c.td[t].lz = NULL;
        for (size_t k = 0; k < nf; k++) {
            c.td[t].feat[k].rms[0] = EMGSS_R(2.0);
            c.td[t].feat[k].wc[0] = EMGSS_R(3.0);
            c.td[t].feat[k].mav[0] = EMGSS_R(4.0);
        }
    }
    out = base;
    XT_EQ_INT(emgss__calib_normalise(&c, &out), EMGSS_OK);
    XT_NEAR(out.feat_ref[0][EMGSS_EST_F_RMS], 2.0, 1e-12, 0);
    XT_NEAR(out.feat_ref[0][EMGSS_EST_F_WC], 3.0, 1e-12, 0);
    XT_NEAR(out.feat_ref[0][EMGSS_EST_F_MAV], 4.0, 1e-12, 0);
    XT_NEAR(c.td[n_trials - 1].z[0], 1.0, 1e-12, 0);
    XT_EQ_INT(c.n_loads, 1);
    for (size_t t = 0; t < n_trials; t++) td_free(&c.td[t]);
    free(c.td);
    free(c.tmp);
}

/* A CV run that emgss_est_init refuses: the CV step returns that status (it returned EIO)
 * and names itself. */
static void test_cv_refused(void)
{
    const size_t nf = 300, fl = 20;
    emgss_est_cfg out, probe;
    emgss_est_cfg_default(&out, 1, 1, 2000.0);
    out.n_feat = 1;
    out.channels[0].n_feat = 1;
    out.ridge.n_lags = 1;
    out.ridge.lag_step = 1;
    const size_t m = emgss_est_meas_len(&out);
    for (size_t i = 0; i < m; i++) out.R[i * m + i] = EMGSS_R(0.01);
    out.pairs[0].s0 = (emgss_real)NAN;   /* what init must refuse */
    probe = out;
    probe.ridge.pad = 0;
    const size_t bl = emgss_est_buf_len(&probe);
    emgss_real *buf = malloc((bl ? bl : 1) * sizeof *buf);
    emgss_est *est = malloc(sizeof *est);
    XT_REQUIRE(buf && est);
    const emgss_status expect = emgss_est_init(est, &probe, buf, bl);
    XT_CHECK(expect != EMGSS_OK && expect != EMGSS_EIO);
    emgss_real *emg = calloc(nf * fl, sizeof *emg);
    double *ang = dalloc(nf * fl);
    XT_REQUIRE(emg != NULL);
    emgss_calib_trial tr = {emg, nf * fl, ang, 0.0, NULL};
    emgss__calib_td d;
    td_make(&d, nf, 1, 1);
    emgss_calib_report rep;
    memset(&rep, 0, sizeof rep);
    emgss__calib_ctx c;
    memset(&c, 0, sizeof c);
    c.base = &out;
    emgss_calib_opts_default(&c.opt, EMGSS_CALIB_EMGSS);
    c.trials = &tr; c.n_trials = 1; c.td = &d;
    c.n_ch = 1; c.nj = 1; c.nfe = 1; c.nz = 1; c.fl = fl; c.frame_s = 0.01;
    c.rep = &rep;
    emgss__calib_readout_fits *rf = calloc(1, sizeof *rf);
    XT_REQUIRE(rf != NULL);
    rf->n_lc = 1;
    XT_EQ_INT(emgss__calib_cv_select(&c, &out, rf), expect);
    XT_CHECK(rep.why != NULL && strncmp(rep.why, "cv selection", 12) == 0);
    free(rf); free(emg); free(ang); free(buf); free(est);
    td_free(&d);
}

/* The angle sd's model (calib_var.c): errors drawn with variance a P + b for a known (a, b)
 * and P varying frame to frame are fitted back to about (a, b); a constant-variance error
 * gives a floor near it; the pairs are read with the caller's stride (joint 1 of 2). */
static void test_var_model(void)
{
    enum { N = 20000 };
    double *rec = malloc(N * 4 * sizeof *rec);
    XT_REQUIRE(rec);
    xt_rng r = {77};
    for (size_t i = 0; i < N; i++) {
        const double p = 1e-4 * (1.0 + 20.0 * (double)(i % 50) / 49.0); /* rad^2 */
        const double v1 = 6.0 * p + 4e-3, v0 = 2.5e-3;
        const double e1 = sqrt(v1) * xt_rng_normal(&r), e0 = sqrt(v0) * xt_rng_normal(&r);
        rec[4 * i] = e0 * e0;
        rec[4 * i + 1] = p;
        rec[4 * i + 2] = e1 * e1;
        rec[4 * i + 3] = p;
    }
    double a, b;
    emgss__calib_var_model(rec + 2, N, 4, &a, &b);
    XT_CHECK_MSG(fabs(a / 6.0 - 1.0) < 0.15 && fabs(b / 4e-3 - 1.0) < 0.25, "a %g b %g (drawn 6, 4e-3)", a, b);
    emgss__calib_var_model(rec, N, 4, &a, &b);
    const double pm = 1e-4 * 11.0; /* mean P */
    XT_CHECK_MSG(fabs((a * pm + b) / 2.5e-3 - 1.0) < 0.05, "a %g b %g: mean variance %g (drawn 2.5e-3)", a, b, a * pm + b);
    free(rec);
}

/* The 2-sd scale for a new CV block (calib_var.c emgss__calib_var_cover): errors whose level
 * varies from block to block (log variance N(0, 1) per block, 4 blocks of 200 frames, a = 1,
 * b = 0, P = 1) give a c^2 with which, over many draws, a fifth block's errors lie inside
 * +-2 sd nearer 95.45 % than with the pooled quantile. Without the blocks (blk NULL: the pooled quantile, as before issue 16 point
 * 3) the fifth block holds fewer: the pooled frames understate the spread of a new block's level. */
static void test_var_cover_blocks(void)
{
    enum { K = 4, NB = 200, REPS = 400 };
    double *rec = malloc((K + 1) * NB * 2 * sizeof *rec);
    double *tmp = malloc(K * NB * 2 * EMGSS__CALIB_VAR_NODES * sizeof *tmp);
    unsigned blk[K * NB];
    XT_REQUIRE(rec && tmp);
    for (unsigned i = 0; i < K * NB; i++) blk[i] = i / NB;
    xt_rng r = {4242};
    double cov[2] = {0, 0};
    for (unsigned it = 0; it < REPS; it++) {
        for (unsigned k = 0; k <= K; k++) {
            const double sd = exp(0.5 * xt_rng_normal(&r));
            for (unsigned i = 0; i < NB; i++) {
                const double e = sd * xt_rng_normal(&r);
                rec[2 * (k * NB + i)] = e * e;
                rec[2 * (k * NB + i) + 1] = 1.0;
            }
        }
        for (int w = 0; w < 2; w++) {
            const double c2 = emgss__calib_var_cover(rec, K * NB, 2, w ? blk : NULL, 1.0, 0.0, tmp);
            unsigned in = 0;
            for (unsigned i = 0; i < NB; i++) in += rec[2 * (K * NB + i)] <= 4.0 * c2;
            cov[w] += (double)in / NB / REPS;
        }
    }
    printf("new block inside +-2 sd: pooled %.4f, with the level spread %.4f\n", cov[0], cov[1]);
    /* the normal level model with the unbiased tau^2 from 4 levels recovers most, not all,
     * of the shortfall (0.943 here): at least half of it, and never beyond the Gaussian share */
    XT_CHECK_MSG(cov[0] < 0.9545 - 0.015, "pooled quantile, new block inside +-2 sd: %.4f (expected short)", cov[0]);
    XT_CHECK_MSG(cov[1] - cov[0] >= 0.5 * (0.9545 - cov[0]) && cov[1] < 0.9545 + 0.01,
                 "with the level spread, new block inside +-2 sd: %.4f (pooled %.4f, Gaussian 0.9545)", cov[1], cov[0]);
    free(rec);
    free(tmp);
}

/* Two CV blocks (a short trial's inner CV) at levels far apart, 31 and 1.4 deg RMS as in a
 * 1Nmar fold: the level spread from two levels (one degree of freedom) is not used, the c^2 is
 * the pooled frames' quantile (blk NULL), and the 2-sd band no wider than the larger block's
 * errors need. Before, the spread from the two levels gave c^2 285 there: a band of 410 deg. With
 * three blocks the spread is used (c^2 above the pooled one). */
static void test_var_cover_two_blocks(void)
{
    enum { NB = 60, K3 = 3 };
    double rec[K3 * NB * 2], tmp[K3 * NB * 2 * EMGSS__CALIB_VAR_NODES];
    unsigned blk[K3 * NB];
    const double sd[K3] = {0.54, 0.024, 0.2}; /* rad: 31, 1.4 and 11 deg */
    xt_rng r = {99};
    for (unsigned i = 0; i < K3 * NB; i++) {
        blk[i] = i / NB;
        const double e = sd[i / NB] * xt_rng_normal(&r);
        rec[2 * i] = e * e;
        rec[2 * i + 1] = 1.0;
    }
    const double v = 0.5 * (sd[0] * sd[0] + sd[1] * sd[1]); /* b: the two blocks' mean square */
    const double c2 = emgss__calib_var_cover(rec, 2 * NB, 2, blk, 0.0, v, tmp);
    const double pooled = emgss__calib_var_cover(rec, 2 * NB, 2, NULL, 0.0, v, tmp);
    printf("two blocks: c^2 %.4g (pooled %.4g), 2-sd band %.1f deg\n", c2, pooled, 2.0 * sqrt(c2 * v) * 57.29578);
    XT_CHECK_MSG(c2 == pooled, "two blocks: c^2 %g, the pooled quantile %g", c2, pooled);
    XT_CHECK_MSG(sqrt(c2 * v) < 3.0 * sd[0], "two blocks: sd %.1f deg, the larger block's errors %.1f deg RMS",
                 sqrt(c2 * v) * 57.29578, sd[0] * 57.29578);
    const double c3 = emgss__calib_var_cover(rec, K3 * NB, 2, blk, 0.0, v, tmp);
    const double p3 = emgss__calib_var_cover(rec, K3 * NB, 2, NULL, 0.0, v, tmp);
    XT_CHECK_MSG(c3 > p3, "three blocks: c^2 %g not above the pooled %g", c3, p3);
}

int main(void)
{
    test_var_cover_two_blocks();
    test_var_cover_blocks();
    test_var_model();
    test_normalise_many_trials();
    test_cv_refused();
    test_fit_dynamics();
    test_smooth_angle();
    test_fit_ridge();
    test_cv_picks();
    test_meas_folds();
    return XT_DONE();
}
