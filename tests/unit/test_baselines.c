/* SPDX-License-Identifier: MIT */
/* test_baselines.c: the Table IV baselines (baselines.h): learning, determinism, spread choice, closed loop. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/baselines.h"
#include "rng.h"
#include "xt.h"

XT_MAIN_DEFS

#define NF 2000u

/* Two features uniform in [-1, 1] per frame, target y = sin(2 x1) + x2^2 - 1/3 (+ noise). */
static void make_seq(uint64_t seed, double noise, double *x, double *y)
{
    xt_rng r = {seed};
    for (size_t k = 0; k < NF; k++) {
        x[2 * k] = xt_rng_range(&r, -1.0, 1.0);
        x[2 * k + 1] = xt_rng_range(&r, -1.0, 1.0);
        y[k] = sin(2.0 * x[2 * k]) + x[2 * k + 1] * x[2 * k + 1] - 1.0 / 3.0 + noise * xt_rng_normal(&r);
    }
}

static double rmse_of(const double *a, const double *b, size_t n)
{
    double s = 0.0;
    size_t c = 0;
    for (size_t i = 0; i < n; i++) if (isfinite(a[i])) { s += (a[i] - b[i]) * (a[i] - b[i]); c++; }
    return c ? sqrt(s / (double)c) : (double)INFINITY;
}

/* Each method learns y = sin(2 x1) + x2^2 from 2000 noisy frames (noise SD 0.05; y's SD is
 * 0.6): the RMSE on 2000 fresh noise-free frames is below 0.12 (GRNN, BPNN) and 0.15 (NARX,
 * closed loop, its feedback carrying nothing). */
static void test_learns(emgss_bl_kind kind, double tol)
{
    double *x = malloc(2 * NF * sizeof *x), *y = malloc(NF * sizeof *y);
    double *xt = malloc(2 * NF * sizeof *xt), *yt = malloc(NF * sizeof *yt), *p = malloc(NF * sizeof *p);
    XT_REQUIRE(x && y && xt && yt && p);
    make_seq(11, 0.05, x, y);
    make_seq(12, 0.0, xt, yt);
    emgss_bl_cfg cfg;
    emgss_bl_cfg_default(&cfg, kind);
    cfg.n_lags = 1;
    emgss_bl_seq tr = {x, y, NULL, NF}, te = {xt, NULL, NULL, NF};
    emgss_bl_model m;
    XT_REQUIRE(emgss_bl_fit(&cfg, &tr, 1, 2, 1, &m) == EMGSS_OK);
    XT_CHECK(m.n_rows >= 1000);
    const double y0 = 0.0;
    XT_REQUIRE(emgss_bl_predict(&m, &te, 0, NF, &y0, p) == EMGSS_OK);
    double e = rmse_of(p, yt, NF);
    XT_CHECK_MSG(e < tol, "kind %d: rmse %.4f >= %.2f", (int)kind, e, tol);
    emgss_bl_free(&m);
    free(x); free(y); free(xt); free(yt); free(p);
}

/* Same seed: the same bits; another seed: other weights (BPNN, NARX). */
static void test_deterministic(emgss_bl_kind kind)
{
    double *x = malloc(2 * NF * sizeof *x), *y = malloc(NF * sizeof *y);
    double *p1 = malloc(NF * sizeof *p1), *p2 = malloc(NF * sizeof *p2), *p3 = malloc(NF * sizeof *p3);
    XT_REQUIRE(x && y && p1 && p2 && p3);
    make_seq(21, 0.1, x, y);
    emgss_bl_cfg cfg;
    emgss_bl_cfg_default(&cfg, kind);
    cfg.max_epochs = 20;
    emgss_bl_seq s = {x, y, NULL, NF};
    emgss_bl_model a, b, c;
    XT_REQUIRE(emgss_bl_fit(&cfg, &s, 1, 2, 1, &a) == EMGSS_OK);
    XT_REQUIRE(emgss_bl_fit(&cfg, &s, 1, 2, 1, &b) == EMGSS_OK);
    cfg.seed = 99;
    XT_REQUIRE(emgss_bl_fit(&cfg, &s, 1, 2, 1, &c) == EMGSS_OK);
    XT_REQUIRE(emgss_bl_predict(&a, &s, 0, NF, NULL, p1) == EMGSS_OK);
    XT_REQUIRE(emgss_bl_predict(&b, &s, 0, NF, NULL, p2) == EMGSS_OK);
    XT_REQUIRE(emgss_bl_predict(&c, &s, 0, NF, NULL, p3) == EMGSS_OK);
    XT_CHECK(memcmp(p1, p2, NF * sizeof *p1) == 0);
    if (kind != EMGSS_BL_GRNN) XT_CHECK(memcmp(p1, p3, NF * sizeof *p1) != 0);
    emgss_bl_free(&a); emgss_bl_free(&b); emgss_bl_free(&c);
    free(x); free(y); free(p1); free(p2); free(p3);
}

/* y = sin(w x) + noise, x uniform: the CV spread is within one grid step of the spread with
 * the least error on fresh data (each grid spread fitted with cfg.sigma), and the wiggly
 * function (w = 12) gets a smaller spread than the smooth one (w = 2). */
static double spread_case(double w, unsigned *g_cv, unsigned *g_best)
{
    double *x = malloc(NF * sizeof *x), *y = malloc(NF * sizeof *y), *xt = malloc(NF * sizeof *xt);
    double *yt = malloc(NF * sizeof *yt), *p = malloc(NF * sizeof *p);
    XT_REQUIRE(x && y && xt && yt && p);
    xt_rng r = {31};
    for (size_t k = 0; k < NF; k++) {
        x[k] = xt_rng_range(&r, -1.7, 1.7);   /* ~ unit SD, so standardisation barely moves it */
        y[k] = sin(w * x[k]) + 0.3 * xt_rng_normal(&r);
        xt[k] = xt_rng_range(&r, -1.7, 1.7);
        yt[k] = sin(w * xt[k]);
    }
    emgss_bl_cfg cfg;
    emgss_bl_cfg_default(&cfg, EMGSS_BL_GRNN);
    cfg.n_lags = 1;
    emgss_bl_seq s = {x, y, NULL, NF}, te = {xt, NULL, NULL, NF};
    emgss_bl_model m;
    XT_REQUIRE(emgss_bl_fit(&cfg, &s, 1, 1, 1, &m) == EMGSS_OK);
    const double chosen = m.sigma;
    *g_cv = EMGSS_BL_GRNN_N_SIGMA;
    for (unsigned g = 0; g < EMGSS_BL_GRNN_N_SIGMA; g++) if (fabs(emgss_bl_grnn_sigma[g] - chosen) < 1e-12) *g_cv = g;
    emgss_bl_free(&m);
    double best = (double)INFINITY;
    for (unsigned g = 0; g < EMGSS_BL_GRNN_N_SIGMA; g++) {
        cfg.sigma = emgss_bl_grnn_sigma[g];   /* n_in = 1: the grid's sqrt(n_in) is 1 */
        XT_REQUIRE(emgss_bl_fit(&cfg, &s, 1, 1, 1, &m) == EMGSS_OK);
        XT_REQUIRE(emgss_bl_predict(&m, &te, 0, NF, NULL, p) == EMGSS_OK);
        double e = rmse_of(p, yt, NF);
        if (e < best) { best = e; *g_best = g; }
        emgss_bl_free(&m);
    }
    free(x); free(y); free(xt); free(yt); free(p);
    return chosen;
}

static void test_spread(void)
{
    unsigned cv1, b1, cv2, b2;
    double s_smooth = spread_case(2.0, &cv1, &b1), s_wiggly = spread_case(12.0, &cv2, &b2);
    XT_CHECK_MSG(cv1 < EMGSS_BL_GRNN_N_SIGMA && (cv1 > b1 ? cv1 - b1 : b1 - cv1) <= 1, "smooth: cv %u best %u", cv1, b1);
    XT_CHECK_MSG(cv2 < EMGSS_BL_GRNN_N_SIGMA && (cv2 > b2 ? cv2 - b2 : b2 - cv2) <= 1, "wiggly: cv %u best %u", cv2, b2);
    XT_CHECK_MSG(s_wiggly < s_smooth, "wiggly %.3f smooth %.3f", s_wiggly, s_smooth);
}

/* NARX never reads the measured angle of the frames it predicts: the test sequence's y (true,
 * corrupted or absent) gives the same bits; its start y0 is used. */
static void test_narx_closed_loop(void)
{
    double *x = malloc(2 * NF * sizeof *x), *y = malloc(NF * sizeof *y), *bad = malloc(NF * sizeof *bad);
    double *p1 = malloc(NF * sizeof *p1), *p2 = malloc(NF * sizeof *p2), *p3 = malloc(NF * sizeof *p3);
    XT_REQUIRE(x && y && bad && p1 && p2 && p3);
    make_seq(41, 0.05, x, y);
    /* a target with memory that the feedback (5 frames apart) can carry: y(k) = 0.7 y(k - 5)
     * + 0.3 f(x(k)) */
    for (size_t k = 5; k < NF; k++) y[k] = 0.7 * y[k - 5] + 0.3 * y[k];
    for (size_t k = 0; k < NF; k++) bad[k] = 1e3 * (double)(k % 7);
    emgss_bl_cfg cfg;
    emgss_bl_cfg_default(&cfg, EMGSS_BL_NARX);
    cfg.max_epochs = 40;
    cfg.n_lags = 1;   /* the target needs the current frame and the feedback only */
    emgss_bl_seq tr = {x, y, NULL, NF / 2};
    emgss_bl_model m;
    XT_REQUIRE(emgss_bl_fit(&cfg, &tr, 1, 2, 1, &m) == EMGSS_OK);
    emgss_bl_seq t1 = {x, y, NULL, NF}, t2 = {x, bad, NULL, NF}, t3 = {x, NULL, NULL, NF};
    const double y0 = 0.2, y0b = 5.0;
    XT_REQUIRE(emgss_bl_predict(&m, &t1, NF / 2, NF, &y0, p1) == EMGSS_OK);
    XT_REQUIRE(emgss_bl_predict(&m, &t2, NF / 2, NF, &y0, p2) == EMGSS_OK);
    XT_REQUIRE(emgss_bl_predict(&m, &t3, NF / 2, NF, &y0, p3) == EMGSS_OK);
    XT_CHECK(memcmp(p1, p2, NF / 2 * sizeof *p1) == 0);
    XT_CHECK(memcmp(p1, p3, NF / 2 * sizeof *p1) == 0);
    XT_REQUIRE(emgss_bl_predict(&m, &t3, NF / 2, NF, &y0b, p2) == EMGSS_OK);
    XT_CHECK(p2[0] != p1[0]);   /* the start is fed back */
    const double e = rmse_of(p1, y + NF / 2, NF / 2);
    XT_CHECK_MSG(e < 0.1, "narx closed loop rmse %.4f (y's SD about 0.3)", e);
    emgss_bl_free(&m);
    free(x); free(y); free(bad); free(p1); free(p2); free(p3);
}

/* Refused cfgs and data: EINVAL for each bad field, ENUMERIC for too few training rows. */
static void test_reject(void)
{
    double *x = malloc(2 * NF * sizeof *x), *y = malloc(NF * sizeof *y), p[4];
    uint8_t *use = calloc(NF, 1);
    XT_REQUIRE(x && y && use);
    make_seq(51, 0.0, x, y);
    emgss_bl_seq s = {x, y, NULL, NF};
    emgss_bl_model m;
    emgss_bl_cfg c;
    emgss_bl_cfg_default(&c, EMGSS_BL_BPNN);
    XT_EQ_INT(emgss_bl_fit(&c, &s, 1, 0, 1, &m), EMGSS_EINVAL);
    XT_EQ_INT(emgss_bl_fit(&c, &s, 1, 2, EMGSS_BL_MAX_Y + 1, &m), EMGSS_EINVAL);
    XT_EQ_INT(emgss_bl_fit(NULL, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    emgss_bl_cfg b = c; b.n_lags = 0; XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    b = c; b.lag_step = 0; XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    b = c; b.n_hidden = EMGSS_BL_MAX_HIDDEN + 1; XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    b = c; b.lr = 0.0; XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    b = c; b.l2 = (double)NAN; XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    b = c; b.n_lags = 300; XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    emgss_bl_cfg_default(&b, EMGSS_BL_NARX); b.n_fb = 0; XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    emgss_bl_cfg_default(&b, EMGSS_BL_GRNN); b.max_rows = 3; XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    b.max_rows = 100; b.sigma = -1.0; XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_EINVAL);
    for (size_t k = 0; k < 19; k++) use[100 + k] = 1;   /* 19 training rows: too few */
    s.use = use;
    XT_EQ_INT(emgss_bl_fit(&c, &s, 1, 2, 1, &m), EMGSS_ENUMERIC);
    emgss_bl_cfg_default(&b, EMGSS_BL_GRNN);
    XT_EQ_INT(emgss_bl_fit(&b, &s, 1, 2, 1, &m), EMGSS_ENUMERIC);
    XT_EQ_INT(emgss_bl_predict(&m, &s, 0, 1, NULL, p), EMGSS_EINVAL);   /* a failed fit holds nothing */
    emgss_bl_free(&m);
    free(x); free(y); free(use);
}

int main(void)
{
    test_learns(EMGSS_BL_GRNN, 0.12);
    test_learns(EMGSS_BL_BPNN, 0.12);
    test_learns(EMGSS_BL_NARX, 0.15);
    test_deterministic(EMGSS_BL_GRNN);
    test_deterministic(EMGSS_BL_BPNN);
    test_deterministic(EMGSS_BL_NARX);
    test_spread();
    test_narx_closed_loop();
    test_reject();
    return XT_DONE();
}
