/* SPDX-License-Identifier: MIT */
/* test_calib_walk.c: calibration on a short walking-like segment never gives up (issue 15). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/calib.h"
#include "emgss/sim.h"
#include "xt.h"

XT_MAIN_DEFS

/* A simulated trial (sc, 1 kHz: 10-sample frames) for one calibration of which only frames
 * [first, first + len) are usable: the angle elsewhere missing (NaN), use[] 1 on the segment. */
typedef struct segment {
    size_t ns, nch, nf;
    double *emg, *ang;
    emgss_real *emg_r;
    uint8_t *use;
    emgss_sim_out so;
    emgss_est_cfg base;
    emgss_calib_trial t;
} segment;

static void segment_make(segment *g, const emgss_sim_cfg *sc, size_t first, size_t len)
{
    emgss_sim_layout lay;
    const size_t fl = 10;
    XT_REQUIRE(emgss_sim_layout_of(sc, &lay) == EMGSS_OK);
    g->ns = lay.n_samples;
    g->nch = lay.n_ch;
    g->nf = g->ns / fl;
    g->emg = malloc(g->ns * g->nch * sizeof *g->emg);
    g->ang = malloc(g->ns * sizeof *g->ang);
    g->emg_r = malloc(g->ns * g->nch * sizeof *g->emg_r);
    g->use = calloc(g->nf, 1);
    XT_REQUIRE(g->emg && g->ang && g->emg_r && g->use);
    g->so = (emgss_sim_out){g->emg, g->ang, NULL, NULL, NULL};
    XT_REQUIRE(emgss_sim_run(sc, &g->so) == EMGSS_OK);
    for (size_t i = 0; i < g->ns * g->nch; i++) g->emg_r[i] = (emgss_real)g->emg[i];
    for (size_t i = 0; i < g->ns; i++)
        if (i / fl < first || i / fl >= first + len) g->ang[i] = (double)NAN;
    memset(g->use + first, 1, len);
    emgss_est_cfg_default(&g->base, (uint16_t)g->nch, 1, sc->fs_hz);
    g->t = (emgss_calib_trial){g->emg_r, g->ns, g->ang, 0.0, g->use};
}

/* 1 when the estimator accepts the calibrated cfg c. */
static int inits(const emgss_est_cfg *c)
{
    size_t bl = emgss_est_buf_len(c);
    emgss_real *buf = malloc(bl * sizeof *buf);
    emgss_est *est = malloc(sizeof *est);
    XT_REQUIRE(buf && est);
    const int ok = emgss_est_init(est, c, buf, bl) == EMGSS_OK;
    free(buf);
    free(est);
    return ok;
}

/* Calibrate the segment's trial with the EMGSS defaults. */
static emgss_status segment_calibrate(const segment *g, emgss_est_cfg *out, emgss_calib_report *rep)
{
    emgss_calib_opts o;
    emgss_calib_opts_default(&o, EMGSS_CALIB_EMGSS);
    return emgss_calib_run(&g->base, &o, &g->t, 1, out, rep);
}

static void segment_free(segment *g)
{
    free(g->emg); free(g->ang); free(g->emg_r); free(g->use);
}

/* 10 s of simulated knee motion at a stride of 1.1 s (about 20 to 65 deg), of which only the 4 s
 * segment of frames [first, first + 400) is a training segment: the angle elsewhere is missing
 * and its frames are not usable, as in one fold of `emgss evaluate` on a short walking trial.
 * The segment lies within one of the read-out CV's quarters (250 frames) and a read-out span
 * (91 frames) either side of it, so that quarter has no training row: before issue 15 the
 * angle read-out fit failed ("read-outs: the angle read-out fit (no usable row, or
 * singular)", EMGSS_ENUMERIC) and the whole trial was lost. */
static void test_walk_segment(void)
{
    emgss_sim_cfg sc;
    emgss_sim_cfg_default(&sc, EMGSS_SIM_KNEE);
    sc.fs_hz = 1000;
    sc.duration_s = 10;
    sc.cycle_s = 1.1;
    sc.knee_lo_deg = 20;
    sc.knee_hi_deg = 65;
    sc.seed = 15;
    segment g;
    segment_make(&g, &sc, 170, 400);
    const size_t ns = g.ns, nf = g.nf;
    emgss_est_cfg out;
    emgss_calib_report rep;
    emgss_status st = segment_calibrate(&g, &out, &rep);
    XT_CHECK_MSG(st == EMGSS_OK, "status %d: %s", (int)st, rep.why ? rep.why : "-");
    XT_CHECK(rep.why == NULL && rep.why_index == -1);
    /* the read-outs are kept (all 16 lags): only the empty CV quarter is left out, and said */
    XT_EQ_INT(rep.ridge_lags, 16);
    XT_EQ_INT(out.ridge.n_lags, 16);
    XT_EQ_INT(rep.n_fallback, 1);
    XT_CHECK(rep.n_fallback >= 1 && strstr(rep.fallback[0], "CV quarters") != NULL);
    XT_CHECK(isfinite(rep.ridge_cv_rmse_rad[0]) && rep.ridge_cv_rmse_rad[0] > 0.0);
    /* the model runs: a finite estimate on every frame of the trial */
    size_t bl = emgss_est_buf_len(&out);
    emgss_real *buf = malloc(bl * sizeof *buf);
    emgss_est *est = malloc(sizeof *est);
    emgss_est_out *eo = malloc(nf * sizeof *eo);
    XT_REQUIRE(buf && est && eo);
    XT_REQUIRE(emgss_est_init(est, &out, buf, bl) == EMGSS_OK);
    size_t got = emgss_est_process(est, g.emg_r, ns, eo, nf);
    XT_EQ_INT(got, nf);
    int finite = 1;
    for (size_t k = 0; k < got; k++) finite &= isfinite((double)eo[k].angle_rad[0]);
    XT_CHECK(finite);
    free(buf); free(est); free(eo);
    /* a trial that calibrates without a fallback reports none */
    memset(g.use, 1, nf);
    XT_REQUIRE(emgss_sim_run(&sc, &g.so) == EMGSS_OK);
    XT_REQUIRE(segment_calibrate(&g, &out, &rep) == EMGSS_OK);
    XT_EQ_INT(rep.n_fallback, 0);
    XT_EQ_INT(rep.ridge_lags, 16);
    segment_free(&g);
}

/* Two channels with the same EMG: their eq. 18 residuals are the same, so R's block of them
 * is singular; calibration shrinks R towards its diagonal and says so. */
static void test_duplicate_channel(void)
{
    emgss_sim_cfg sc;
    emgss_sim_layout lay;
    emgss_sim_cfg_default(&sc, EMGSS_SIM_KNEE);
    sc.fs_hz = 1000;
    sc.duration_s = 8;
    sc.seed = 16;
    XT_REQUIRE(emgss_sim_layout_of(&sc, &lay) == EMGSS_OK);
    const size_t ns = lay.n_samples, nch = lay.n_ch;
    double *emg = malloc(ns * nch * sizeof *emg), *ang = malloc(ns * sizeof *ang);
    emgss_real *emg_r = malloc(ns * nch * sizeof *emg_r);
    XT_REQUIRE(emg && ang && emg_r);
    emgss_sim_out so = {emg, ang, NULL, NULL, NULL};
    XT_REQUIRE(emgss_sim_run(&sc, &so) == EMGSS_OK);
    for (size_t i = 0; i < ns; i++)
        for (size_t ch = 0; ch < nch; ch++) emg_r[i * nch + ch] = (emgss_real)emg[i * nch + (ch == 1 ? 0 : ch)];
    emgss_est_cfg base, out;
    emgss_est_cfg_default(&base, (uint16_t)nch, 1, sc.fs_hz);
    emgss_calib_trial t = {emg_r, ns, ang, 0.0, NULL};
    for (int model = 0; model < 2; model++) {
        emgss_calib_opts o;
        emgss_calib_opts_default(&o, model ? EMGSS_CALIB_EMGSS : EMGSS_CALIB_PAPER);
        emgss_calib_report rep;
        emgss_status st = emgss_calib_run(&base, &o, &t, 1, &out, &rep);
        XT_CHECK_MSG(st == EMGSS_OK, "model %d status %d: %s", model, (int)st, rep.why ? rep.why : "-");
        XT_CHECK(rep.n_fallback >= 1 && strstr(rep.fallback[0], "R not positive definite") != NULL);
        XT_CHECK(inits(&out));
    }
    free(emg); free(ang); free(emg_r);
}

/* Calibrate (EMGSS defaults) a simulated 8 s trial of which only frames [first, first + len)
 * are usable (the angle elsewhere missing); rep and the cfg's read-out lags out. */
static emgss_status calib_segment(size_t first, size_t len, emgss_calib_report *rep, unsigned *n_lags)
{
    emgss_sim_cfg sc;
    emgss_sim_cfg_default(&sc, EMGSS_SIM_KNEE);
    sc.fs_hz = 1000;
    sc.duration_s = 8;
    sc.cycle_s = 1.1;
    sc.seed = 17;
    segment g;
    segment_make(&g, &sc, first, len);
    emgss_est_cfg out;
    emgss_status st = segment_calibrate(&g, &out, rep);
    *n_lags = st == EMGSS_OK ? out.ridge.n_lags : 99u;
    if (st == EMGSS_OK) {
        XT_CHECK(inits(&out));
    }
    segment_free(&g);
    return st;
}

/* A shorter segment than the contract's 3 s still calibrates, with fewer lags: 1.8 s across
 * the boundary of two CV quarters (200 frames each) leaves both quarters' training sums
 * empty at 16 lags (span 91 frames) but not at 8 (span 43). Before issue 15 it failed in the
 * angle read-out fit. */
static void test_simpler_readouts(void)
{
    emgss_calib_report rep;
    unsigned n_lags = 0;
    emgss_status st = calib_segment(310, 180, &rep, &n_lags);
    XT_CHECK_MSG(st == EMGSS_OK, "status %d: %s", (int)st, rep.why ? rep.why : "-");
    XT_EQ_INT(n_lags, 8);
    XT_EQ_INT(rep.ridge_lags, 8);
    XT_CHECK(rep.n_fallback >= 1 && strstr(rep.fallback[rep.n_fallback - 1], "fewer lags") != NULL);
}

/* meas_select (docs/calibration.md 2.9): off by default (scale 1, the cfg as before); on, the
 * scale is one of the grid's and the cfg differs from the default only by R's eq. 18 block
 * times it (and what the lead and variance steps then choose: checked to run). */
static void test_meas_select(void)
{
    emgss_sim_cfg sc;
    emgss_sim_cfg_default(&sc, EMGSS_SIM_KNEE);
    sc.fs_hz = 1000;
    sc.duration_s = 8;
    sc.cycle_s = 1.1;
    sc.seed = 16;
    segment g;
    segment_make(&g, &sc, 0, 800);   /* every frame of the 8 s usable */
    const size_t nch = g.nch;
    emgss_est_cfg *cf = malloc(2 * sizeof *cf);
    XT_REQUIRE(cf);
    emgss_calib_opts o;
    emgss_calib_opts_default(&o, EMGSS_CALIB_EMGSS);
    XT_EQ_INT(o.meas_select, 0);
    emgss_calib_report rep[2];
    XT_REQUIRE(emgss_calib_run(&g.base, &o, &g.t, 1, &cf[0], &rep[0]) == EMGSS_OK);
    XT_NEAR(rep[0].meas_scale, 1.0, 0, 0);
    o.meas_select = 1;
    emgss_status st = emgss_calib_run(&g.base, &o, &g.t, 1, &cf[1], &rep[1]);
    XT_CHECK_MSG(st == EMGSS_OK, "%s", rep[1].why ? rep[1].why : "-");
    const double s = rep[1].meas_scale;
    XT_CHECK_MSG(s == 1.0 || s == 10.0 || s == 1e4, "scale %g", s);
    const size_t m = emgss_est_meas_len(&cf[0]), nz = nch * cf[0].n_feat;
    XT_EQ_INT(emgss_est_meas_len(&cf[1]), m);
    double worst = 0;
    for (size_t i = 0; i < nz; i++)
        for (size_t j = 0; j < nz; j++) {
            const double a = (double)cf[0].R[i * m + j] * s, b = (double)cf[1].R[i * m + j];
            const double d = fabs(a - b) / (fabs(a) + 1e-30);
            if (d > worst) worst = d;
        }
    XT_CHECK_MSG(worst < 1e-6, "R's eq. 18 block: relative difference %g from the default's times %g", worst, s);
    XT_CHECK(memcmp(cf[0].channels, cf[1].channels, sizeof cf[0].channels) == 0);
    XT_CHECK(memcmp(cf[0].Q, cf[1].Q, sizeof cf[0].Q) == 0);   /* chosen before the scale */
    XT_CHECK(inits(&cf[1]));
    free(cf);
    segment_free(&g);
}

int main(void)
{
    test_walk_segment();
    test_duplicate_channel();
    test_simpler_readouts();
    test_meas_select();
    return XT_DONE();
}
