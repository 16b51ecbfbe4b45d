/* SPDX-License-Identifier: MIT */
/* test_eval.c: the evaluation protocol (eval.h): folds, guards, scoring, init modes, a run. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/eval.h"
#include "emgss/sim.h"
#include "simdata.h"
#include "xt.h"

XT_MAIN_DEFS

/* Blocks: for every n and K the K blocks are contiguous, in order, and cover [0, n) once. */
static void test_fold_bounds_blocks(void)
{
    static const size_t ns[] = {0, 1, 4, 7, 100, 1001, 123457};
    static const unsigned ks[] = {2, 3, 5, 7, 100};
    for (size_t a = 0; a < sizeof ns / sizeof *ns; a++)
        for (size_t b = 0; b < sizeof ks / sizeof *ks; b++) {
            const size_t n = ns[a];
            const unsigned K = ks[b];
            unsigned char *hits = calloc(n ? n : 1, 1);
            XT_REQUIRE(hits);
            size_t expect_lo = 0;
            for (unsigned f = 0; f < K; f++) {
                size_t lo, hi;
                emgss_eval_fold_bounds(EMGSS_EVAL_SPLIT_BLOCKS, K, 3, f, n, &lo, &hi);
                XT_EQ_INT(lo, expect_lo);
                XT_CHECK(lo <= hi && hi <= n);
                /* blocks differ in length by at most one frame */
                XT_CHECK(hi - lo == n / K || hi - lo == n / K + 1);
                for (size_t k = lo; k < hi; k++) hits[k]++;
                expect_lo = hi;
            }
            XT_EQ_INT(expect_lo, n);
            int once = 1;
            for (size_t k = 0; k < n; k++) once &= hits[k] == 1;
            XT_CHECK_MSG(once, "n %zu K %u", n, K);
            free(hits);
        }
}

/* Trials: each of 1100 trials (more than the old fixed 1024) is tested whole in exactly one
 * fold, i mod K, and not at all in the others. */
static void test_fold_bounds_trials(void)
{
    const size_t n_trials = 1100;
    static const unsigned ks[] = {2, 5, 100};
    for (size_t b = 0; b < sizeof ks / sizeof *ks; b++) {
        const unsigned K = ks[b];
        int ok = 1;
        for (size_t i = 0; i < n_trials; i++) {
            const size_t nf = 50 + i % 13;
            unsigned tested = 0;
            for (unsigned f = 0; f < K; f++) {
                size_t lo, hi;
                emgss_eval_fold_bounds(EMGSS_EVAL_SPLIT_TRIALS, K, i, f, nf, &lo, &hi);
                if (lo < hi) {
                    tested++;
                    ok &= lo == 0 && hi == nf && f == i % K;
                } else {
                    ok &= lo == nf && hi == nf;
                }
            }
            ok &= tested == 1;
        }
        XT_CHECK_MSG(ok, "K %u", K);
    }
}

/* The guard rule, stated independently of the code: a training frame k before a test block
 * [lo, hi) must have its smoothed angle (k +- EMGSS_EVAL_SMOOTH_GUARD) clear of the block; one
 * after it must have its whole feature history (the read-out's span, the WC window, the
 * calibration's largest activation delay, 4 frames) and that history's smoothed angle clear of
 * it. And a frame of the block is never a training frame. */
/* The frame-length rule (estimator.h's emgss_est_frame_len): samples for RAW input, 1 for
 * frame-rate input, refused (0 / EINVAL) when fs_hz frame_s is not a whole number. An
 * envelope base whose R is still cfg_default's (sized for two features) has a frame length. */
static void test_frame_len(void)
{
    emgss_est_cfg c;
    size_t fl = 99;
    emgss_est_cfg_default(&c, 4, 1, 1000.0);
    XT_EQ_INT((long)emgss_est_frame_len(&c), 10);
    c.input = EMGSS_EST_ENVELOPE;
    c.n_feat = 1;
    XT_EQ_INT((long)emgss_est_frame_len(&c), 1);
    XT_EQ_INT(emgss_eval_frame_len(&c, &fl), EMGSS_OK);
    XT_EQ_INT((long)fl, 1);
    emgss_est_cfg_default(&c, 4, 1, 1000.5);
    XT_EQ_INT((long)emgss_est_frame_len(&c), 0);
    XT_EQ_INT(emgss_eval_frame_len(&c, &fl), EMGSS_EINVAL);
}

static void test_guards(void)
{
    emgss_est_cfg base;
    emgss_calib_opts dopt;
    emgss_calib_opts_default(&dopt, EMGSS_CALIB_EMGSS);
    static const unsigned wcs[] = {0, 20, 50, 400};
    for (size_t w = 0; w < sizeof wcs / sizeof *wcs; w++) {
        emgss_est_cfg_default(&base, 4, 1, 2000.0);
        base.wc_window = wcs[w];
        const size_t fl = 20;
        size_t got_fl = 0;
        XT_EQ_INT(emgss_eval_frame_len(&base, &got_fl), EMGSS_OK);
        XT_EQ_INT((long)got_fl, (long)fl);
        const emgss_eval_guard g = emgss_eval_guard_of(&base, fl);
        const size_t history = (size_t)(dopt.ridge_lags - 1) * dopt.ridge_lag_step + (wcs[w] + fl - 1) / fl + 4u;
        XT_CHECK(g.before >= EMGSS_EVAL_SMOOTH_GUARD);
        XT_CHECK(g.skip_start >= history - 4u);
        const size_t n = 2000;
        uint8_t *use = malloc(n);
        XT_REQUIRE(use);
        static const size_t los[] = {0, 10, 400, 1500, 1990, 2000};
        static const size_t lens[] = {0, 1, 100, 400};
        int ok = 1;
        for (size_t a = 0; a < sizeof los / sizeof *los; a++)
            for (size_t b = 0; b < sizeof lens / sizeof *lens; b++) {
                size_t lo = los[a], hi = lo + lens[b] > n ? n : lo + lens[b];
                emgss_eval_train_mask(n, lo, hi, &g, use);
                size_t n_use = 0;
                for (size_t k = 0; k < n; k++) {
                    if (!use[k]) continue;
                    n_use++;
                    if (lo == hi) continue;
                    ok &= !(k >= lo && k < hi);
                    if (k < lo) ok &= k + EMGSS_EVAL_SMOOTH_GUARD < lo;
                    else ok &= k >= history + EMGSS_EVAL_SMOOTH_GUARD && k - history - EMGSS_EVAL_SMOOTH_GUARD >= hi;
                }
                if (lo == hi) ok &= n_use == n; /* nothing tested: everything trains */
                /* exactly the documented mask: [lo - before, hi + after) left out */
                if (lo != hi && lo >= g.before + 1) ok &= use[lo - g.before - 1] == 1 && use[lo - g.before] == 0;
                if (lo != hi && hi + g.after < n) ok &= use[hi + g.after] == 1 && use[hi + g.after - 1] == 0;
            }
        XT_CHECK_MSG(ok, "wc_window %u", wcs[w]);
        free(use);
    }
}

/* Scoring on constructed predictions with known RMSE and CC. */
static void test_score(void)
{
    /* two joints interleaved; joint 0: p = [0 1 2 4], r = [0 1 2 3]: RMSE 0.5,
     * CC = 6.5 / sqrt(8.75 * 5); joint 1: p = r + 0.25: RMSE 0.25, CC 1 */
    const double r[] = {0, 10, 1, 11, 2, 12, 3, 13};
    const double p[] = {0, 10.25, 1, 11.25, 2, 12.25, 4, 13.25};
    const uint8_t all[] = {1, 1, 1, 1};
    emgss_eval_score s = emgss_eval_score_of(p, r, all, 4, 2, 0);
    XT_EQ_INT(s.n, 4);
    XT_NEAR(s.rmse_rad, 0.5, 1e-15, 0);
    XT_NEAR(s.cc, 6.5 / sqrt(8.75 * 5.0), 1e-14, 0);
    s = emgss_eval_score_of(p, r, all, 4, 2, 1);
    XT_NEAR(s.rmse_rad, 0.25, 1e-13, 0);
    XT_NEAR(s.cc, 1.0, 1e-12, 0);
    /* unscored and non-finite frames are skipped: frames 0..2 of joint 0 match exactly */
    const uint8_t first3[] = {1, 1, 1, 0};
    s = emgss_eval_score_of(p, r, first3, 4, 2, 0);
    XT_EQ_INT(s.n, 3);
    XT_NEAR(s.rmse_rad, 0.0, 1e-15, 0);
    XT_NEAR(s.cc, 1.0, 1e-12, 0);
    const double pn[] = {(double)NAN, 0, 1, 0, 2, 0, 4, 0};
    s = emgss_eval_score_of(pn, r, all, 4, 2, 0);
    XT_EQ_INT(s.n, 3);
    XT_NEAR(s.rmse_rad, sqrt(1.0 / 3.0), 1e-15, 0);
    /* anti-correlated; a constant prediction has no CC; fewer than 2 frames: NaN */
    const double pa[] = {3, 0, 2, 0, 1, 0, 0, 0};
    s = emgss_eval_score_of(pa, r, all, 4, 2, 0);
    XT_NEAR(s.cc, -1.0, 1e-12, 0);
    XT_NEAR(s.rmse_rad, sqrt((9.0 + 1.0 + 1.0 + 9.0) / 4.0), 1e-15, 0);
    const double pc[] = {1, 0, 1, 0, 1, 0, 1, 0};
    s = emgss_eval_score_of(pc, r, all, 4, 2, 0);
    XT_CHECK(isnan(s.cc));
    XT_NEAR(s.rmse_rad, sqrt((1.0 + 0.0 + 1.0 + 4.0) / 4.0), 1e-15, 0);
    const uint8_t one[] = {1, 0, 0, 0};
    s = emgss_eval_score_of(p, r, one, 4, 2, 0);
    XT_CHECK(isnan(s.rmse_rad) && isnan(s.cc) && s.n == 1);
    /* mean and sample SD over the finite values */
    const double v[] = {1, (double)NAN, 2, 3, (double)INFINITY};
    double m, sd;
    emgss_eval_mean_sd(v, 5, &m, &sd);
    XT_NEAR(m, 2.0, 1e-15, 0);
    XT_NEAR(sd, 1.0, 1e-15, 0);
    emgss_eval_mean_sd(v, 1, &m, &sd);
    XT_NEAR(m, 1.0, 0, 0);
    XT_NEAR(sd, 0.0, 0, 0);
    XT_CHECK(strcmp(emgss_eval_method_name(EMGSS_EVAL_UKF_IRL), "ukf_irl") == 0);
    XT_CHECK(strcmp(emgss_eval_method_name(EMGSS_EVAL_N_METHODS), "?") == 0);
}

/* A deterministic N(0, 1) draw (Box-Muller of a 64-bit LCG). */
static double gauss(uint64_t *st)
{
    *st = *st * 6364136223846793005ull + 1442695040888963407ull;
    const double u1 = ((double)(*st >> 11) + 0.5) / 9007199254740992.0;
    *st = *st * 6364136223846793005ull + 1442695040888963407ull;
    const double u2 = (double)(*st >> 11) / 9007199254740992.0;
    return sqrt(-2.0 * log(u1)) * cos(6.283185307179586 * u2);
}

/* The sd's scores on constructed errors: a Gaussian error of the stated sd is inside +-1 sd in
 * about 68 % and +-2 sd in about 95 % of the frames, with the RMS sd the stated one and the NLL
 * the Gaussian entropy; a stated sd half the true one covers far less; exact counts on a small
 * case; no variance gives NaN. */
static void test_var_score(void)
{
    enum { N = 20000 };
    double *p = malloc(N * sizeof *p), *r = malloc(N * sizeof *r), *v = malloc(N * sizeof *v);
    uint8_t *sc = malloc(N);
    XT_REQUIRE(p && r && v && sc);
    uint64_t st = 12345;
    for (size_t k = 0; k < N; k++) {
        const double sd = 0.02 + 0.08 * (double)(k % 7) / 6.0; /* the sd varies frame to frame */
        r[k] = 0.3 * sin(0.01 * (double)k);
        p[k] = r[k] + sd * gauss(&st);
        v[k] = sd * sd;
        sc[k] = 1;
    }
    emgss_eval_score s = emgss_eval_score_of(p, r, sc, N, 1, 0);
    emgss_eval_var_score_of(p, v, r, sc, N, 1, 0, &s);
    XT_EQ_INT(s.n_var, N);
    XT_NEAR(s.coverage_1sd, 0.6827, 0.01, 0);
    XT_NEAR(s.coverage_2sd, 0.9545, 0.005, 0);
    double sv = 0, slog = 0;
    for (size_t k = 0; k < N; k++) { sv += v[k]; slog += 0.5 * log(6.283185307179586 * v[k]); }
    XT_NEAR(s.rms_sd_rad, sqrt(sv / N), 1e-12, 0);
    XT_NEAR(s.nll, slog / N + 0.5, 0.02, 0);   /* E[e^2 / var] = 1 */
    /* an sd half the truth: P(|x| < 0.5) = 38 %, P(|x| < 1) = 68 %, a larger NLL */
    const double nll_true = s.nll;
    for (size_t k = 0; k < N; k++) v[k] *= 0.25;
    emgss_eval_var_score_of(p, v, r, sc, N, 1, 0, &s);
    XT_NEAR(s.coverage_1sd, 0.383, 0.01, 0);
    XT_NEAR(s.coverage_2sd, 0.6827, 0.01, 0);
    XT_CHECK(s.nll > nll_true + 0.5);
    /* exact: errors 0, 1, 1.5, 3, an unscored frame, a NaN variance; sd 1 everywhere */
    const double pe[] = {0, 1, 1.5, 3, 0, 0}, re[] = {0, 0, 0, 0, 5, 0}, ve[] = {1, 1, 1, 1, 1, (double)NAN};
    const uint8_t se[] = {1, 1, 1, 1, 0, 1};
    emgss_eval_var_score_of(pe, ve, re, se, 6, 1, 0, &s);
    XT_EQ_INT(s.n_var, 4);
    XT_NEAR(s.coverage_1sd, 0.5, 0, 0);
    XT_NEAR(s.coverage_2sd, 0.75, 0, 0);
    XT_NEAR(s.rms_sd_rad, 1.0, 1e-15, 0);
    XT_NEAR(s.nll, 0.5 * log(6.283185307179586) + 0.5 * (0 + 1 + 2.25 + 9) / 4.0, 1e-12, 0);
    /* no variance at all */
    emgss_eval_var_score_of(pe, NULL, re, se, 6, 1, 0, &s);
    XT_CHECK(s.n_var == 0 && isnan(s.coverage_1sd) && isnan(s.coverage_2sd) && isnan(s.rms_sd_rad) && isnan(s.nll));
    XT_CHECK(emgss_eval_has_var(EMGSS_EVAL_EMGSS) && emgss_eval_has_var(EMGSS_EVAL_UKF) &&
             !emgss_eval_has_var(EMGSS_EVAL_RIDGE) && !emgss_eval_has_var(EMGSS_EVAL_MEAN));
    free(p); free(r); free(v); free(sc);
}

/* 12 s (of 1 kHz knee motion: xt_knee_trial_make) */
static xt_knee_trial simulate(uint64_t seed, double load_kg, emgss_est_cfg *base)
{
    xt_knee_trial t = xt_knee_trial_make(seed, load_kg, 12, base);
    XT_REQUIRE(t.emg && t.angle);
    return t;
}

/* Argument checks: each refused with EMGSS_EINVAL and nothing to free. */
static void test_rejects(const emgss_est_cfg *base, const emgss_eval_trial *tr)
{
    emgss_eval_opts o;
    emgss_eval_result res;
    emgss_eval_opts_default(&o);
    o.n_folds = 1;
    XT_EQ_INT(emgss_eval_run(base, &o, tr, 2, &res), EMGSS_EINVAL);
    o.n_folds = 101;
    XT_EQ_INT(emgss_eval_run(base, &o, tr, 2, &res), EMGSS_EINVAL);
    emgss_eval_opts_default(&o);
    o.split = EMGSS_EVAL_SPLIT_TRIALS;
    XT_EQ_INT(emgss_eval_run(base, &o, tr, 1, &res), EMGSS_EINVAL);
    emgss_eval_opts_default(&o);
    XT_EQ_INT(emgss_eval_run(base, &o, tr, 0, &res), EMGSS_EINVAL);
    emgss_eval_trial bad = tr[0];
    bad.angle_rad = NULL;
    XT_EQ_INT(emgss_eval_run(base, &o, &bad, 1, &res), EMGSS_EINVAL);
    emgss_est_cfg b2 = *base;
    b2.fs_hz = 1024; /* 10.24 samples per 10 ms frame */
    XT_EQ_INT(emgss_eval_run(&b2, &o, tr, 2, &res), EMGSS_EINVAL);
    XT_CHECK(res.trial == NULL);
    emgss_eval_free(&res);
}

/* The progress hook's calls (eval.h emgss_eval_step_fn): done 1, 2, ... with the same
 * n_steps, folds in order, each fold's steps together, never the mean (it calibrates nothing). */
typedef struct step_log {
    size_t calls, n_steps, per_fold[8];
    int ok;
} step_log;

static void on_step(void *user, size_t done, size_t n_steps, unsigned fold, emgss_eval_method m)
{
    step_log *l = user;
    if (l->calls == 0) l->n_steps = n_steps;
    l->ok &= done == l->calls + 1 && n_steps == l->n_steps && fold < 8 && m != EMGSS_EVAL_MEAN && m < EMGSS_EVAL_N_METHODS;
    for (unsigned f = fold + 1; f < 8 && fold < 8; f++) l->ok &= l->per_fold[f] == 0;   /* no later fold yet */
    if (fold < 8) l->per_fold[fold]++;
    l->calls++;
}

/* Two results the same, bit for bit: every trial's arrays and scores. */
static int same_result(const emgss_eval_result *a, const emgss_eval_result *b)
{
    int same = a->n_trials == b->n_trials && a->n_folds == b->n_folds && a->n_failed == b->n_failed;
    for (size_t i = 0; same && i < a->n_trials; i++) {
        const emgss_eval_trial_result *x = &a->trial[i], *y = &b->trial[i];
        const size_t len = x->n_frames * a->n_joints * sizeof(double);
        same = x->n_frames == y->n_frames && !memcmp(x->angle_rad, y->angle_rad, len) &&
               !memcmp(x->sensor_rad, y->sensor_rad, len) && !memcmp(x->score, y->score, sizeof x->score);
        for (int m = 0; same && m < EMGSS_EVAL_N_METHODS; m++)
            same = !memcmp(x->pred_rad[m], y->pred_rad[m], len) &&
                   (!x->var_rad2[m] || !memcmp(x->var_rad2[m], y->var_rad2[m], len));
    }
    return same;
}

/* The progress hook (2 short trials at different loads, 3 folds, no Table IV baselines): called
 * once per fold and method run, 3 x 5 (hmm, ukf, ukf_irl: the loads differ, ridge, emgss), in
 * order; the result the same, bit for bit, as without it. */
static void test_progress(void)
{
    emgss_est_cfg base;
    xt_knee_trial s[2] = {xt_knee_trial_make(41, 0, 7, &base), xt_knee_trial_make(42, 3, 7, &base)};
    XT_REQUIRE(s[0].emg && s[0].angle && s[1].emg && s[1].angle);
    emgss_eval_trial tr[2] = {{s[0].emg, s[0].n, s[0].angle, 0.0}, {s[1].emg, s[1].n, s[1].angle, 3.0}};
    emgss_eval_opts o;
    emgss_eval_opts_default(&o);
    XT_CHECK(o.progress == NULL && o.progress_user == NULL);
    o.n_folds = 3;
    o.baselines = 0;
    emgss_eval_result plain, hooked;
    XT_REQUIRE(emgss_eval_run(&base, &o, tr, 2, &plain) == EMGSS_OK);
    step_log log = {0, 0, {0}, 1};
    o.progress = on_step;
    o.progress_user = &log;
    XT_REQUIRE(emgss_eval_run(&base, &o, tr, 2, &hooked) == EMGSS_OK);
    XT_EQ_INT(log.calls, 15);
    XT_EQ_INT(log.n_steps, 15);
    XT_CHECK(log.ok && log.per_fold[0] == 5 && log.per_fold[1] == 5 && log.per_fold[2] == 5);
    XT_CHECK(same_result(&plain, &hooked));
    emgss_eval_free(&plain);
    emgss_eval_free(&hooked);
    for (int i = 0; i < 2; i++) { free(s[i].emg); free(s[i].angle); }
}

/* A small run: 2 simulated trials at different loads, 3 folds. */
static void test_run(void)
{
    emgss_est_cfg base;
    xt_knee_trial s[2] = {simulate(11, 0, &base), simulate(12, 3, &base)};
    emgss_eval_trial tr[2];
    for (int i = 0; i < 2; i++) {
        tr[i].emg = s[i].emg;
        tr[i].n_samples = s[i].n;
        tr[i].angle_rad = s[i].angle;
        tr[i].load_kg = i ? 3.0 : 0.0;
    }
    test_rejects(&base, tr);
    emgss_eval_opts o;
    emgss_eval_opts_default(&o);
    o.n_folds = 3;
    emgss_eval_result res, rm;
    XT_REQUIRE(emgss_eval_run(&base, &o, tr, 2, &res) == EMGSS_OK);
    o.init = EMGSS_EVAL_INIT_MEASURED;
    XT_REQUIRE(emgss_eval_run(&base, &o, tr, 2, &rm) == EMGSS_OK);
    XT_EQ_INT(res.n_trials, 2);
    XT_EQ_INT(res.n_folds, 3);
    XT_EQ_INT(res.frame_len, 10);
    XT_CHECK(res.loads_differ);
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) XT_CHECK(res.ran[m]);
    double gap_prior = 0, gap_measured = 0;
    for (size_t i = 0; i < 2; i++) {
        const emgss_eval_trial_result *t = &res.trial[i];
        XT_EQ_INT(t->n_frames, 1200);
        /* every frame has a finite estimate (each tested once), the scored ones counted */
        int finite = 1;
        size_t n_scored = 0;
        for (size_t k = 0; k < t->n_frames; k++) {
            finite &= isfinite(t->pred_rad[EMGSS_EVAL_EMGSS][k]) && isfinite(t->pred_rad[EMGSS_EVAL_MEAN][k]) &&
                      isfinite(t->pred_rad[EMGSS_EVAL_HMM][k]);
            n_scored += t->scored[k];
        }
        XT_CHECK(finite);
        XT_EQ_INT(n_scored, t->n_frames - res.guard.skip_start);
        XT_EQ_INT(t->score[EMGSS_EVAL_EMGSS][0].n, n_scored);
        /* the headline ordering on simulated data: emgss beats the mean and the paper's UKF */
        XT_CHECK(t->score[EMGSS_EVAL_EMGSS][0].rmse_rad < t->score[EMGSS_EVAL_MEAN][0].rmse_rad);
        XT_CHECK(t->score[EMGSS_EVAL_EMGSS][0].rmse_rad < t->score[EMGSS_EVAL_UKF][0].rmse_rad);
        XT_CHECK(t->score[EMGSS_EVAL_EMGSS][0].cc > 0.8);
        /* the variance scores: the methods with a variance over every scored frame, the
         * others none; the stored variance is the estimator's angle_var */
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            const emgss_eval_score *sc = &t->score[m][0];
            if (emgss_eval_has_var((emgss_eval_method)m)) {
                XT_CHECK(t->var_rad2[m] != NULL);
                XT_EQ_INT(sc->n_var, n_scored);
                XT_CHECK(sc->coverage_1sd >= 0 && sc->coverage_1sd <= sc->coverage_2sd && sc->coverage_2sd <= 1);
                XT_CHECK(sc->rms_sd_rad > 0 && isfinite(sc->nll));
            } else {
                XT_CHECK(t->var_rad2[m] == NULL && sc->n_var == 0 && isnan(sc->coverage_2sd));
            }
        }
        /* init modes: open loop, the first frame of a block starts near the measured angle
         * only with INIT_MEASURED; the blocks of --blocks tile the trial */
        size_t covered = 0;
        for (unsigned f = 0; f < res.n_folds; f++) {
            emgss_eval_block b;
            XT_REQUIRE(emgss_eval_block_of(&res, i, f, 0, &b) == EMGSS_OK);
            XT_EQ_INT(b.first, covered);
            covered += b.len;
            const size_t k = b.first;
            gap_prior += fabs(t->pred_rad[EMGSS_EVAL_HMM][k] - t->angle_rad[k]);
            gap_measured += fabs(rm.trial[i].pred_rad[EMGSS_EVAL_HMM][k] - t->angle_rad[k]);
        }
        XT_EQ_INT(covered, t->n_frames);
        XT_CHECK(emgss_eval_angle_sd(&res, i, 0) > 0.1);
    }
    XT_CHECK_MSG(gap_measured < 0.5 * gap_prior, "first-frame gap measured %g, prior %g rad", gap_measured, gap_prior);
    emgss_eval_block b;
    XT_EQ_INT(emgss_eval_block_of(&res, 2, 0, 0, &b), EMGSS_EINVAL);
    emgss_eval_free(&res);
    emgss_eval_free(&rm);
    emgss_eval_free(&rm); /* idempotent */
    for (int i = 0; i < 2; i++) { free(s[i].emg); free(s[i].angle); }
}

/* A fold whose calibration fails loses only that fold: 3 trials held out in turn, channel 0
 * silent in trials 1 and 2, so fold 1 (training on trials 1 and 2) is refused ("a channel's
 * feature is zero in every trial"); folds 2 and 3 are scored, the failure reported. Before
 * issue 15 emgss_eval_run returned EMGSS_EINVAL and no trial was scored. */
static void test_fold_failure(void)
{
    emgss_est_cfg base;
    xt_knee_trial s[3] = {simulate(21, 0, &base), simulate(22, 0, &base), simulate(23, 0, &base)};
    emgss_eval_trial tr[3];
    for (int i = 0; i < 3; i++) {
        if (i > 0)
            for (size_t k = 0; k < s[i].n; k++) s[i].emg[k * base.n_ch] = 0;
        tr[i].emg = s[i].emg;
        tr[i].n_samples = s[i].n;
        tr[i].angle_rad = s[i].angle;
        tr[i].load_kg = 0.0;
    }
    emgss_eval_opts o;
    emgss_eval_opts_default(&o);
    o.split = EMGSS_EVAL_SPLIT_TRIALS;
    o.n_folds = 3;
    emgss_eval_result res;
    step_log log = {0, 0, {0}, 1};
    o.progress = on_step;
    o.progress_user = &log;
    XT_REQUIRE(emgss_eval_run(&base, &o, tr, 3, &res) == EMGSS_OK);
    /* failed steps are steps: 3 folds x 7 methods (no ukf_irl: one load) */
    XT_EQ_INT(log.calls, 21);
    XT_CHECK(log.ok && log.n_steps == 21 && log.per_fold[0] == 7 && log.per_fold[2] == 7);
    XT_EQ_INT(res.failed_fold, 1);
    XT_EQ_INT(res.failed_method, EMGSS_EVAL_UKF);
    XT_EQ_INT(res.n_failed, 4); /* ukf, hmm, ridge, emgss (no ukf_irl: one load) */
    for (int m = EMGSS_EVAL_HMM; m <= EMGSS_EVAL_EMGSS; m++) {   /* the calibrated methods */
        if (!res.ran[m]) continue;
        const emgss_eval_fold_info *f0 = &res.fold_info[m], *f1 = &res.fold_info[EMGSS_EVAL_N_METHODS + m];
        XT_CHECK(f0->status != EMGSS_OK && f0->why != NULL);
        XT_CHECK(f1->status == EMGSS_OK && f1->why == NULL);
        /* trial 0 (fold 1) has no estimate of the method, trials 1 and 2 are scored */
        XT_EQ_INT(res.trial[0].score[m][0].n, 0);
        XT_CHECK(res.trial[1].score[m][0].n > 100 && isfinite(res.trial[1].score[m][0].rmse_rad));
        XT_CHECK(res.trial[2].score[m][0].n > 100 && isfinite(res.trial[2].score[m][0].rmse_rad));
    }
    XT_EQ_INT(res.fold_info[EMGSS_EVAL_UKF].status, EMGSS_EINVAL);
    XT_CHECK(strstr(res.fold_info[EMGSS_EVAL_EMGSS].why, "zero in every trial") != NULL);
    XT_EQ_INT(res.fold_info[EMGSS_EVAL_EMGSS].why_index, 0);
    /* the mean baseline does not calibrate: scored everywhere; nor do the Table IV baselines
     * (a silent channel is a constant feature, standardised away) */
    XT_CHECK(res.trial[0].score[EMGSS_EVAL_MEAN][0].n > 100);
    for (int m = EMGSS_EVAL_GRNN; m < EMGSS_EVAL_N_METHODS; m++) {
        XT_CHECK(res.ran[m] && res.fold_info[m].status == EMGSS_OK);
        XT_CHECK(res.trial[0].score[m][0].n > 100 && isfinite(res.trial[0].score[m][0].rmse_rad));
    }
    emgss_eval_free(&res);
    for (int i = 0; i < 3; i++) { free(s[i].emg); free(s[i].angle); }
}

int main(void)
{
    test_fold_bounds_blocks();
    test_fold_bounds_trials();
    test_frame_len();
    test_guards();
    test_score();
    test_var_score();
    test_run();
    test_progress();
    test_fold_failure();
    return XT_DONE();
}
