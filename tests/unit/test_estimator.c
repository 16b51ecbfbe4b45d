/* SPDX-License-Identifier: MIT */
/* test_estimator.c: the streaming estimator end to end on simulated sessions: accuracy after
 * calibration, the six stateful-module tests (STYLE.md 7), channel faults and joint limits. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/estimator.h"
#include "rng.h"
#include "simdata.h"
#include "xt.h"
#include "tol.h"
XT_MAIN_DEFS

#define R2D 57.29577951308232

static double rmse_deg(const emgss_est_out *o, size_t n, const xt_session *s, unsigned j, size_t skip)
{
    double se = 0;
    size_t m = 0;
    for (size_t k = skip; k < n; k++) {
        double d = (double)o[k].angle_rad[j] - s->frame_angle[k * s->lay.n_joints + j];
        se += d * d;
        m++;
    }
    return sqrt(se / (double)m) * R2D;
}

static size_t run(const emgss_est_cfg *cfg, const xt_session *s, emgss_est_out *o, size_t chunk_seed)
{
    emgss_est est;
    size_t bl = emgss_est_buf_len(cfg);
    emgss_real *buf = malloc(bl * sizeof *buf);
    XT_REQUIRE(buf && emgss_est_init(&est, cfg, buf, bl) == EMGSS_OK);
    size_t done = 0, got = 0;
    xt_rng r = {chunk_seed};
    while (done < s->lay.n_samples) {
        size_t chunk = chunk_seed ? (size_t)xt_rng_int(&r, 1, 97) : s->lay.n_samples;
        if (done + chunk > s->lay.n_samples) chunk = s->lay.n_samples - done;
        got += emgss_est_process(&est, s->emg + done * s->lay.n_ch, chunk, o + got, s->lay.n_frames - got);
        done += chunk;
    }
    free(buf);
    return got;
}

static void test_accuracy_and_blocks(void)
{
    xt_session s[2];
    XT_REQUIRE(xt_session_make(&s[0], EMGSS_SIM_KNEE, 0.0, 1, 20.0) == 0);
    XT_REQUIRE(xt_session_make(&s[1], EMGSS_SIM_KNEE, 0.0, 2, 20.0) == 0);
    static emgss_est_cfg paper, ours;
    XT_REQUIRE(xt_calibrate(&s[0], 1, EMGSS_CALIB_PAPER, &paper, NULL) == EMGSS_OK);
    XT_REQUIRE(xt_calibrate(&s[0], 1, EMGSS_CALIB_EMGSS, &ours, NULL) == EMGSS_OK);
    size_t nf = s[1].lay.n_frames;
    emgss_est_out *o1 = malloc(nf * sizeof *o1), *o2 = malloc(nf * sizeof *o2);
    XT_REQUIRE(o1 && o2);
    /* calibrated on one session, tested on another seed: the paper's UKF tracks the knee
     * (measured 4.2 deg), the open-loop Hill model does not (measured 26 deg) */
    size_t got = run(&paper, &s[1], o1, 0);
    XT_EQ_INT(got, nf);
    double e_paper = rmse_deg(o1, got, &s[1], 0, 50);
    XT_CHECK_MSG(e_paper < 8.0, "paper UKF RMSE %.2f deg", e_paper);
    emgss_est_cfg hmm = paper;
    hmm.open_loop = 1;
    run(&hmm, &s[1], o2, 0);
    double e_hmm = rmse_deg(o2, got, &s[1], 0, 50);
    XT_CHECK_MSG(e_hmm > 2.0 * e_paper, "open loop %.2f vs UKF %.2f deg", e_hmm, e_paper);
    run(&ours, &s[1], o2, 0);
    double e_ours = rmse_deg(o2, got, &s[1], 0, 50);
    XT_CHECK_MSG(e_ours < 8.0, "emgss RMSE %.2f deg", e_ours);
    /* the EMGSS model's velocity read-out: on, one more measurement per joint, weights that
     * sum to zero over the lags of every feature (a constant feature offset gives no
     * velocity), and a read-out that follows the true velocity; the paper's model has none */
    XT_EQ_INT(ours.ridge.vel, 1);
    XT_EQ_INT(paper.ridge.vel, 0);
    /* the quadratic terms and the gate: the paper's model has neither; the EMGSS model's gate
     * is the fixed 5 sd, its quadratic lags chosen from the CV grid */
    XT_EQ_INT(paper.ridge.n_quad, 0);
    XT_CHECK(paper.ridge.gate == 0);
    XT_CHECK(ours.ridge.gate == EMGSS_R(5.0));
    XT_CHECK(ours.ridge.n_quad == 0 || ours.ridge.n_quad == 2 || ours.ridge.n_quad == 4 || ours.ridge.n_quad == 8 ||
             ours.ridge.n_quad == 16);
    printf("emgss: %u quadratic lags, RMSE %.2f deg\n", (unsigned)ours.ridge.n_quad, e_ours);
    {
        /* zero quadratic weights with ridge_n_quad > 0 give the rows of ridge_n_quad = 0 bit
         * for bit (the terms add exactly 0) */
        static emgss_est_cfg a, b;
        a = ours;
        memset(a.ridge.wq, 0, sizeof a.ridge.wq);
        a.ridge.n_quad = a.ridge.n_lags;
        while ((size_t)a.ridge.n_quad * a.n_ch * a.n_feat > EMGSS_EST_RIDGE_QMAX) a.ridge.n_quad--;
        b = a;
        b.ridge.n_quad = 0;
        emgss_est_out *qa = malloc(nf * sizeof *qa), *qb = malloc(nf * sizeof *qb);
        XT_REQUIRE(qa && qb);
        size_t ga = run(&a, &s[1], qa, 0), gb = run(&b, &s[1], qb, 0);
        XT_EQ_INT(ga, gb);
        int same = 1;
        for (size_t k = 0; k < ga && same; k++) same = memcmp(qa[k].angle_rad, qb[k].angle_rad, sizeof qa[k].angle_rad) == 0;
        XT_CHECK(same);
        free(qa);
        free(qb);
    }
    XT_EQ_INT(emgss_est_meas_len(&ours), 4u * ours.n_feat + 2u);
    XT_CHECK(ours.ridge.vel_var[0] > 0);
    {
        const size_t nz = (size_t)ours.n_ch * ours.n_feat;
        double worst = 0, wmax = 0;
        for (size_t i = 0; i < nz; i++) {
            double sum = 0;
            for (size_t l = 0; l < ours.ridge.n_lags; l++) {
                double w = (double)ours.ridge.wv[0][1 + l * nz + i];
                sum += w;
                wmax = fmax(wmax, fabs(w));
            }
            worst = fmax(worst, fabs(sum));
        }
        XT_CHECK_MSG(wmax > 0 && worst <= 1e-5 * wmax, "velocity weights sum %.3g (max weight %.3g)", worst, wmax);
        double se = 0, sv = 0, sm = 0;
        size_t m = 0;
        for (size_t k = 100; k + 1 < got; k++) {
            if (!(o2[k].flags & EMGSS_EST_FLAG_RIDGE_VALID)) continue;
            double v = (s[1].frame_angle[k + 1] - s[1].frame_angle[k - 1]) / (2 * (double)ours.frame_s);
            double d = (double)o2[k].ridge_vel_rad_s[0] - v;
            se += d * d; sv += v * v; sm += v; m++;
        }
        double var_v = sv / (double)m - (sm / (double)m) * (sm / (double)m);
        printf("velocity read-out: RMSE %.3f rad/s, velocity sd %.3f rad/s\n", sqrt(se / (double)m), sqrt(var_v));
        XT_CHECK_MSG(m > 1000 && se / (double)m < 0.7 * var_v, "velocity read-out explains < 30%% of the variance (measured 53%%)");
    }
    /* every output finite, the angle inside the joint limits, all channels in use */
    for (size_t k = 0; k < got; k++) {
        XT_CHECK(isfinite((double)o1[k].angle_rad[0]) && isfinite((double)o1[k].angle_var[0]));
        XT_CHECK(o1[k].angle_rad[0] >= paper.theta_min_rad[0] && o1[k].angle_rad[0] <= paper.theta_max_rad[0]);
        XT_CHECK(o1[k].ch_in_use == 0xFu);
        XT_CHECK(o1[k].angle_var[0] > 0);
    }
    /* split-block equality: random chunks give bit-identical rows */
    size_t got2 = run(&ours, &s[1], o1, 12345);
    XT_EQ_INT(got2, got);
    XT_CHECK(memcmp(o1, o2, got * sizeof *o1) == 0);
    /* reset determinism: after reset, the same input gives the same rows as a fresh object */
    {
        emgss_est est;
        size_t bl = emgss_est_buf_len(&ours);
        emgss_real *buf = malloc(bl * sizeof *buf);
        XT_REQUIRE(emgss_est_init(&est, &ours, buf, bl) == EMGSS_OK);
        emgss_est_process(&est, s[0].emg, 7777, o1, nf);
        emgss_est_reset(&est);
        size_t g = emgss_est_process(&est, s[1].emg, s[1].lay.n_samples, o1, nf);
        XT_EQ_INT(g, got);
        XT_CHECK(memcmp(o1, o2, got * sizeof *o1) == 0);
        free(buf);
    }
    /* guard canaries: nothing past buf_len changes */
    {
        emgss_est est;
        size_t bl = emgss_est_buf_len(&ours);
        emgss_real *buf = malloc((bl + 8) * sizeof *buf);
        for (size_t i = 0; i < bl + 8; i++) buf[i] = EMGSS_R(-12345.0);
        XT_REQUIRE(emgss_est_init(&est, &ours, buf, bl) == EMGSS_OK);
        emgss_est_process(&est, s[1].emg, s[1].lay.n_samples, o1, nf);
        for (size_t i = bl; i < bl + 8; i++) XT_CHECK(buf[i] == EMGSS_R(-12345.0));
        free(buf);
    }
    free(o1);
    free(o2);
    xt_session_free(&s[0]);
    xt_session_free(&s[1]);
}

/* R := 0.01 I for the cfg's current measurement length (after a change of n_feat or the
 * read-outs, the default R no longer has the right stride). */
static void diag_R(emgss_est_cfg *c)
{
    const size_t m = emgss_est_meas_len(c);
    memset(c->R, 0, sizeof c->R);
    if (m > EMGSS_UKF_MAX_M) return;  /* no layout fits R[]: init refuses the cfg on "n_ch" */
    for (size_t i = 0; i < m; i++) c->R[i * m + i] = EMGSS_R(0.01);
}

/* The largest emgss_est_cfg_default (two features per channel) the capacities allow: 16 channels
 * and 4 joints at the default ones, 8 and 2 at the firmware ones (EMGSS_UKF_MAX_N = 6,
 * EMGSS_UKF_MAX_M = 16). */
#define NCH_FIT (2u * EMGSS_EST_MAX_CH <= EMGSS_UKF_MAX_M ? EMGSS_EST_MAX_CH : EMGSS_UKF_MAX_M / 2u)
#define NJ_FIT (3u * EMGSS_EST_MAX_JOINTS <= EMGSS_UKF_MAX_N ? EMGSS_EST_MAX_JOINTS : EMGSS_UKF_MAX_N / 3u)

/* A cfg whose other fields are valid, judged by its sizes at this build's capacities: the state
 * 3 n_joints past EMGSS_UKF_MAX_N is refused on "n_joints", else the measurement length
 * n_ch n_feat (+ n_joints (1 + ridge.vel) with the read-out) past EMGSS_UKF_MAX_M on "n_ch",
 * else init accepts it. init and emgss_est_cfg_check must both say so. */
static void check_fits(const emgss_est_cfg *c, emgss_real *buf, size_t len, const char *what)
{
    static emgss_est est;
    const size_t n = 3u * (size_t)c->n_joints;
    const size_t m = (size_t)c->n_ch * c->n_feat + (c->ridge.n_lags ? (size_t)c->n_joints * (1u + c->ridge.vel) : 0u);
    const char *field = n > EMGSS_UKF_MAX_N ? "n_joints" : m > EMGSS_UKF_MAX_M ? "n_ch" : NULL;
    const emgss_status want = field ? EMGSS_EINVAL : EMGSS_OK;
    emgss_est_cfg_error err;
    const emgss_status st_init = emgss_est_init(&est, c, buf, len);
    const emgss_status st_check = emgss_est_cfg_check(c, &err);
    XT_CHECK_MSG(st_init == want && st_check == want, "%s (n %zu, m %zu): init %d, cfg_check %d, expected %d", what,
                 n, m, (int)st_init, (int)st_check, (int)want);
    if (field)
        XT_CHECK_MSG(err.field && strcmp(err.field, field) == 0, "%s: refused on %s, expected %s", what,
                     err.field ? err.field : "(null)", field);
}

static void test_rejection(void)
{
    static emgss_est_cfg c;
    emgss_est est;
    emgss_real buf[4096];
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    XT_REQUIRE(emgss_est_buf_len(&c) <= EMGSS_ARRAY_LEN(buf));
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_OK);
    XT_EQ_INT(emgss_est_init(&est, &c, buf, emgss_est_buf_len(&c) - 1), EMGSS_ESIZE);
    c.version = 99;
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    emgss_est_cfg_default(&c, 0, 1, 2000.0);
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    emgss_est_cfg_default(&c, 4, 1, 300.0);
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    emgss_est_cfg_default(&c, 4, 1, 1024.0); /* 10.24 samples per frame */
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.bp_lo_hz = 500.0; /* lo above the (pulled-down) upper edge */
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.theta_min_rad[0] = c.theta_max_rad[0];
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.P0[0] = -1;
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_ENUMERIC);
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.act_g1 = -1.0;
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.irl_enabled = 1;
    c.irl_lambda[0][0][0] = -1.0; /* psi(0) <= 0 */
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    /* 16 channels, 4 joints: 12 states, 32 features fit the default capacities (refused on
     * "n_joints" at the firmware ones); + 4 ridge measurements: 36 > 32, refused on "n_ch" */
    emgss_est_cfg_default(&c, 16, 4, 2000.0);
    check_fits(&c, buf, EMGSS_ARRAY_LEN(buf), "16 ch, 4 joints");
    c.ridge.n_lags = 1;
    for (unsigned j = 0; j < 4; j++) c.ridge.var_rad2[j] = EMGSS_R(0.01);
    diag_R(&c);
    check_fits(&c, buf, EMGSS_ARRAY_LEN(buf), "16 ch, 4 joints, read-out");
    /* the same at the largest default cfg that fits this build (the one above at the default
     * capacities; 8 channels, 2 joints at the firmware ones: 16 + 2 read-out > 16) */
    emgss_est_cfg_default(&c, (uint16_t)NCH_FIT, (uint8_t)NJ_FIT, 2000.0);
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_OK);
    c.ridge.n_lags = 1;
    for (unsigned j = 0; j < NJ_FIT; j++) c.ridge.var_rad2[j] = EMGSS_R(0.01);
    diag_R(&c);
    check_fits(&c, buf, EMGSS_ARRAY_LEN(buf), "largest fitting cfg, read-out");
    /* quadratic read-out terms: at most ridge_n_lags lags and EMGSS_EST_RIDGE_QMAX weights;
     * the gate >= 0 */
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.ridge.n_lags = 4;
    c.ridge.lag_step = 2;
    c.ridge.n_quad = 4;
    diag_R(&c);   /* m grew by the read-out: R laid out for the new m (init checks R) */
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_OK);
    c.ridge.n_quad = 5;
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    c.ridge.n_quad = 0;
    c.ridge.gate = EMGSS_R(-1.0);
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    c.ridge.gate = EMGSS_R(NAN);
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    /* both read-out capacities need 16 features, so m = 16 + 1: accepted at the default
     * capacities, refused on "n_ch" at the firmware ones (EMGSS_UKF_MAX_M = 16) */
    emgss_est_cfg_default(&c, 8, 1, 2000.0);
    c.ridge.n_lags = 16; /* 16 x 8 x 2 = 256 linear weights */
    c.ridge.n_quad = 16; /* and 256 quadratic ones: both capacities */
    diag_R(&c);
    check_fits(&c, buf, EMGSS_ARRAY_LEN(buf), "256 + 256 read-out weights");
}

/* Faults: a channel NaN, flat, saturated; the estimate stays finite and in range, the status
 * says what happened, and the channel is used again after the fault clears. */
static void test_faults(void)
{
    xt_session s;
    XT_REQUIRE(xt_session_make(&s, EMGSS_SIM_KNEE, 0.0, 3, 12.0) == 0);
    static emgss_est_cfg cfg;
    XT_REQUIRE(xt_calibrate(&s, 1, EMGSS_CALIB_EMGSS, &cfg, NULL) == EMGSS_OK);
    cfg.flat_rms = EMGSS_R(1e-4);
    cfg.sat_abs = EMGSS_R(2.5);
    const size_t fl = s.lay.frame_len, nch = s.lay.n_ch, nf = s.lay.n_frames;
    /* frames 300-349: ch0 NaN; 500-549: ch1 flat (0); 700-749: ch2 saturated at the ADC rail */
    for (size_t k = 300; k < 350; k++) for (size_t i = 0; i < fl; i++) s.emg[(k * fl + i) * nch + 0] = (emgss_real)NAN;
    for (size_t k = 500; k < 550; k++) for (size_t i = 0; i < fl; i++) s.emg[(k * fl + i) * nch + 1] = 0;
    for (size_t k = 700; k < 750; k++) for (size_t i = 0; i < fl; i++) s.emg[(k * fl + i) * nch + 2] = EMGSS_R(2.5);
    emgss_est_out *o = malloc(nf * sizeof *o);
    size_t got = run(&cfg, &s, o, 99);
    XT_EQ_INT(got, nf);
    for (size_t k = 0; k < got; k++) {
        XT_CHECK(isfinite((double)o[k].angle_rad[0]) && isfinite((double)o[k].vel_rad_s[0]) &&
                 isfinite((double)o[k].angle_var[0]));
        XT_CHECK(o[k].angle_rad[0] >= cfg.theta_min_rad[0] && o[k].angle_rad[0] <= cfg.theta_max_rad[0]);
    }
    XT_CHECK(o[320].ch_nonfinite & 1u);
    XT_CHECK(!(o[320].ch_in_use & 1u));
    XT_CHECK(o[520].ch_flat & 2u);
    XT_CHECK(!(o[520].ch_in_use & 2u));
    XT_CHECK(o[720].ch_saturated & 4u);
    XT_CHECK(!(o[720].ch_in_use & 4u));
    /* back in use fault_hold_frames after each fault clears */
    size_t back = 350 + cfg.fault_hold_frames + 1;
    XT_CHECK(o[back].ch_in_use & 1u);
    XT_CHECK(o[550 + cfg.fault_hold_frames + 1].ch_in_use & 2u);
    XT_CHECK(o[750 + cfg.fault_hold_frames + 1].ch_in_use & 4u);
    XT_CHECK(o[200].ch_in_use == 0xFu && o[200].ch_nonfinite == 0 && o[200].ch_flat == 0);
    free(o);
    xt_session_free(&s);
}

/* Frame-rate inputs: ENVELOPE (e.g. OpenSim .sto envelopes) and ACTIVATION rows. A model
 * calibrated on RMS alone (n_feat = 1) is fed the per-frame RMS envelopes that the RAW front
 * end computes: the estimate tracks, splits are bit-identical, and a NaN envelope is masked. */
static void test_frame_rate_inputs(void)
{
    xt_session s[2];
    XT_REQUIRE(xt_session_make(&s[0], EMGSS_SIM_KNEE, 0.0, 11, 20.0) == 0);
    XT_REQUIRE(xt_session_make(&s[1], EMGSS_SIM_KNEE, 0.0, 12, 20.0) == 0);
    static emgss_est_cfg base, cfg, env;
    xt_base_cfg(&s[0], &base);
    base.n_feat = 1;
    for (unsigned ch = 0; ch < s[0].lay.n_ch; ch++) base.channels[ch].n_feat = 1;
    emgss_calib_trial tr = {s[0].emg, s[0].lay.n_samples, s[0].angle, 0.0, NULL};
    emgss_calib_opts opt;
    emgss_calib_opts_default(&opt, EMGSS_CALIB_PAPER);
    emgss_calib_report rep;
    XT_REQUIRE(emgss_calib_run(&base, &opt, &tr, 1, &cfg, &rep) == EMGSS_OK);
    /* the envelopes: RMS per frame from the RAW front end of the test session */
    const size_t nf = s[1].lay.n_frames, nch = s[1].lay.n_ch;
    emgss_est fe;
    size_t bl = emgss_est_buf_len(&cfg);
    emgss_real *buf = malloc(bl * sizeof *buf), *envs = malloc(nf * nch * sizeof *envs);
    emgss_est_feat *fr = malloc(nf * sizeof *fr);
    XT_REQUIRE(buf && envs && fr && emgss_est_init(&fe, &cfg, buf, bl) == EMGSS_OK);
    XT_EQ_INT(emgss_est_features(&fe, s[1].emg, s[1].lay.n_samples, fr, nf), nf);
    for (size_t k = 0; k < nf; k++)
        for (size_t ch = 0; ch < nch; ch++) envs[k * nch + ch] = fr[k].rms[ch];
    free(buf);
    env = cfg;
    env.input = EMGSS_EST_ENVELOPE;
    /* the activation dynamics read the envelope scaled like the RMS feature */
    for (size_t ch = 0; ch < nch; ch++) env.feat_ref[ch][EMGSS_EST_F_MAV] = cfg.feat_ref[ch][EMGSS_EST_F_RMS];
    emgss_est est;
    bl = emgss_est_buf_len(&env);
    buf = malloc((bl ? bl : 1) * sizeof *buf);
    emgss_est_out *o1 = malloc(nf * sizeof *o1), *o2 = malloc(nf * sizeof *o2);
    XT_REQUIRE(buf && o1 && o2);
    XT_REQUIRE(emgss_est_init(&est, &env, buf, bl) == EMGSS_OK);
    XT_EQ_INT(emgss_est_rows_for(&est, 5), 5); /* one row per input row */
    size_t got = emgss_est_process(&est, envs, nf, o1, nf);
    XT_EQ_INT(got, nf);
    double e_env = rmse_deg(o1, got, &s[1], 0, 50);
    XT_CHECK_MSG(e_env < 15.0, "envelope-mode RMSE %.2f deg", e_env);
    /* split rows: bit-identical */
    emgss_est_reset(&est);
    size_t done = 0, g2 = 0;
    while (done < nf) {
        size_t c = (done * 7 + 3) % 13 + 1;
        if (done + c > nf) c = nf - done;
        g2 += emgss_est_process(&est, envs + done * nch, c, o2 + g2, nf - g2);
        done += c;
    }
    XT_EQ_INT(g2, nf);
    XT_CHECK(memcmp(o1, o2, nf * sizeof *o1) == 0);
    /* a NaN envelope: masked, reported, the estimate stays finite and inside the limits */
    for (size_t k = 400; k < 420; k++) envs[k * nch + 1] = (emgss_real)NAN;
    emgss_est_reset(&est);
    got = emgss_est_process(&est, envs, nf, o2, nf);
    XT_CHECK(o2[410].ch_nonfinite & 2u);
    XT_CHECK(!(o2[410].ch_in_use & 2u));
    for (size_t k = 0; k < got; k++)
        XT_CHECK(isfinite((double)o2[k].angle_rad[0]) && o2[k].angle_rad[0] >= env.theta_min_rad[0] &&
                 o2[k].angle_rad[0] <= env.theta_max_rad[0]);
    /* ACTIVATION rows (here the same envelopes, clipped to [0, 1] by the estimator): the
     * activation dynamics are skipped; the output stays finite */
    env.input = EMGSS_EST_ACTIVATION;
    XT_REQUIRE(emgss_est_init(&est, &env, buf, bl) == EMGSS_OK);
    got = emgss_est_process(&est, envs, nf, o2, nf);
    XT_EQ_INT(got, nf);
    for (size_t k = 0; k < got; k++) XT_CHECK(isfinite((double)o2[k].angle_rad[0]));
    free(o1); free(o2); free(buf); free(envs); free(fr);
    xt_session_free(&s[0]);
    xt_session_free(&s[1]);
}

/* Calibration with trials at 0 and 3 kg for the load-term tests (opts: load_dyn as given). */
static emgss_status calib_loads(const xt_session *s, const double *loads, size_t n, int load_dyn, emgss_est_cfg *out,
                                emgss_calib_report *rep)
{
    emgss_est_cfg base;
    xt_base_cfg(&s[0], &base);
    emgss_calib_trial tr[4];
    for (size_t i = 0; i < n; i++) {
        tr[i].emg = s[i].emg;
        tr[i].n_samples = s[i].lay.n_samples;
        tr[i].angle_rad = s[i].angle;
        tr[i].load_kg = loads[i];
        tr[i].use_frame = NULL;
    }
    emgss_calib_opts opt;
    emgss_calib_opts_default(&opt, EMGSS_CALIB_EMGSS);
    opt.load_dyn = load_dyn;
    return emgss_calib_run(&base, &opt, tr, n, out, rep);
}

/* The joint model's load terms (act_gain_per_kg, s5_per_kg, damping_per_kg): fitted only from
 * trials at two loads, equal to the same model with the terms folded into the coefficients,
 * moved by set_load, and better than no load terms on unseen trials at both loads. */
static void test_load_terms(void)
{
    xt_session tr[2], te[2];
    const double loads[2] = {0.0, 3.0}, same[2] = {0.0, 0.0};
    XT_REQUIRE(xt_session_make(&tr[0], EMGSS_SIM_KNEE, 0.0, 21, 20.0) == 0);
    XT_REQUIRE(xt_session_make(&tr[1], EMGSS_SIM_KNEE, 3.0, 22, 20.0) == 0);
    XT_REQUIRE(xt_session_make(&te[0], EMGSS_SIM_KNEE, 0.0, 23, 20.0) == 0);
    XT_REQUIRE(xt_session_make(&te[1], EMGSS_SIM_KNEE, 3.0, 24, 20.0) == 0);
    static emgss_est_cfg with, without, one;
    emgss_calib_report rep;
    XT_REQUIRE(calib_loads(tr, loads, 2, 1, &with, &rep) == EMGSS_OK);
    /* the joint's gain found, and each knee channel's refined within +-0.2 / 3 kg of it */
    XT_CHECK(rep.act_gain_per_kg[0] != 0 && with.s5_per_kg[0] != 0);
    for (unsigned ch = 0; ch < with.n_ch; ch++)
        XT_CHECK_MSG(fabs((double)with.act_gain_per_kg[ch] - rep.act_gain_per_kg[0]) <= 0.2 / 3.0 + 1e-6,
                     "channel %u gain %g, joint %g", ch, (double)with.act_gain_per_kg[ch], rep.act_gain_per_kg[0]);
    XT_REQUIRE(calib_loads(tr, loads, 2, 0, &without, &rep) == EMGSS_OK);
    XT_REQUIRE(calib_loads(tr, same, 2, 1, &one, &rep) == EMGSS_OK);
    for (unsigned ch = 0; ch < with.n_ch; ch++) XT_CHECK(without.act_gain_per_kg[ch] == 0 && one.act_gain_per_kg[ch] == 0);
    XT_CHECK(without.s5_per_kg[0] == 0 && without.damping_per_kg[0] == 0 && one.s5_per_kg[0] == 0 &&
             one.damping_per_kg[0] == 0);

    size_t nf = te[1].lay.n_frames;
    emgss_est_out *oa = malloc(nf * sizeof *oa), *ob = malloc(nf * sizeof *ob);
    XT_REQUIRE(oa && ob);
    /* folded: the gains into the pairs' activation terms, the slopes into s5 and damping */
    static emgss_est_cfg a, b;
    a = with;
    a.load_kg = 3.0;
    b = a;
    for (unsigned i = 0; i < b.n_pairs; i++) {
        emgss_dyn_pair *p = &b.pairs[i];
        emgss_real g = EMGSS_R(1.0) + b.act_gain_per_kg[p->muscle] * EMGSS_R(3.0);
        p->s0 *= g; p->s1 *= g; p->s2 *= g;
    }
    for (unsigned j = 0; j < b.n_joints; j++) {
        b.joints[j].s5 += b.s5_per_kg[j] * EMGSS_R(3.0);
        emgss_real d = b.joints[j].damping_per_s + b.damping_per_kg[j] * EMGSS_R(3.0);
        b.joints[j].damping_per_s = d > 0 ? d : EMGSS_R(0.0);
        b.s5_per_kg[j] = b.damping_per_kg[j] = 0;
    }
    memset(b.act_gain_per_kg, 0, sizeof b.act_gain_per_kg);
    size_t ga = run(&a, &te[1], oa, 0), gb = run(&b, &te[1], ob, 0);
    XT_EQ_INT(ga, gb);
    double worst = 0;
    for (size_t k = 0; k < ga; k++) worst = fmax(worst, fabs((double)oa[k].angle_rad[0] - (double)ob[k].angle_rad[0]));
    XT_CHECK_MSG(worst <= XT_TOL(1e-9, 2e-3), "folded load terms differ by %.3g rad", worst);

    /* set_load(3) on an estimator initialised at 0 kg = initialised at 3 kg, bit for bit; a
     * load that makes a gain non-positive is refused and changes nothing */
    {
        emgss_est est;
        static emgss_est_cfg z;
        z = with;
        z.load_kg = 0.0;
        size_t bl = emgss_est_buf_len(&z);
        emgss_real *buf = malloc(bl * sizeof *buf);
        XT_REQUIRE(buf && emgss_est_init(&est, &z, buf, bl) == EMGSS_OK);
        XT_EQ_INT(emgss_est_set_load(&est, 3.0), EMGSS_OK);
        if (with.act_gain_per_kg[0] < 0)
            XT_EQ_INT(emgss_est_set_load(&est, -1.5 / (double)with.act_gain_per_kg[0]), EMGSS_EINVAL);
        /* straight after init, before any frame: no reset needed (the rest input at the new gain) */
        size_t got = emgss_est_process(&est, te[1].emg, te[1].lay.n_samples, ob, nf);
        XT_EQ_INT(got, ga);
        int bit = 1;
        for (size_t k = 0; k < got && bit; k++) bit = memcmp(oa[k].angle_rad, ob[k].angle_rad, sizeof oa[k].angle_rad) == 0;
        XT_CHECK_MSG(bit, "set_load right after init differs from init at the load");
        emgss_est_reset(&est);
        got = emgss_est_process(&est, te[1].emg, te[1].lay.n_samples, ob, nf);
        XT_EQ_INT(got, ga);
        bit = 1;
        for (size_t k = 0; k < got && bit; k++) bit = memcmp(oa[k].angle_rad, ob[k].angle_rad, sizeof oa[k].angle_rad) == 0;
        XT_CHECK(bit);
        free(buf);
    }

    /* unseen trials at both loads: the load terms lower the error (measured 5.14 -> 3.38 deg, double) */
    double e_with = 0, e_without = 0;
    for (int i = 0; i < 2; i++) {
        a = with;
        a.load_kg = loads[i];
        b = without;
        b.load_kg = loads[i];
        size_t g1 = run(&a, &te[i], oa, 0), g2 = run(&b, &te[i], ob, 0);
        e_with += 0.5 * rmse_deg(oa, g1, &te[i], 0, 110);
        e_without += 0.5 * rmse_deg(ob, g2, &te[i], 0, 110);
    }
    printf("load terms: RMSE %.2f deg with, %.2f without (gain %.3f /kg, s5 %.3f /kg)\n", e_with, e_without,
           (double)with.act_gain_per_kg[0], (double)with.s5_per_kg[0]);
    XT_CHECK_MSG(e_with < e_without, "with load terms %.2f deg, without %.2f", e_with, e_without);
    free(oa);
    free(ob);
    for (int i = 0; i < 2; i++) { xt_session_free(&tr[i]); xt_session_free(&te[i]); }
}

/* ridge_pad: the read-outs run from the first frame (RIDGE_USED) and again after a reset,
 * RIDGE_VALID waits for a history of real frames, from which on the read-outs equal those
 * without the fill bit for bit; a channel out of use on the first frame holds them back for a
 * span of clean frames; calibration sets it; values other than 0 and 1 are refused. */
static void test_ridge_pad(void)
{
    xt_session s;
    XT_REQUIRE(xt_session_make(&s, EMGSS_SIM_KNEE, 0.0, 3, 6.0) == 0);
    static emgss_est_cfg pad, nopad;
    XT_REQUIRE(xt_calibrate(&s, 1, EMGSS_CALIB_EMGSS, &pad, NULL) == EMGSS_OK);
    XT_CHECK(pad.ridge.n_lags > 0 && pad.ridge.pad == 1);
    nopad = pad;
    nopad.ridge.pad = 0;
    const size_t span = (size_t)(pad.ridge.n_lags - 1u) * pad.ridge.lag_step + 1u, nf = s.lay.n_frames;
    XT_REQUIRE(nf > 2 * span);
    emgss_est_out *a = malloc(nf * sizeof *a), *b = malloc(nf * sizeof *b);
    XT_REQUIRE(a && b);
    XT_EQ_INT((long)run(&pad, &s, a, 5), (long)nf);
    XT_EQ_INT((long)run(&nopad, &s, b, 0), (long)nf);
    size_t used_early = 0, valid_early = 0, differ = 0;
    for (size_t k = 0; k + 1 < span; k++) {
        used_early += (a[k].flags & EMGSS_EST_FLAG_RIDGE_USED) != 0;
        valid_early += (a[k].flags & EMGSS_EST_FLAG_RIDGE_VALID) != 0;
        XT_CHECK(!(b[k].flags & (EMGSS_EST_FLAG_RIDGE_USED | EMGSS_EST_FLAG_RIDGE_VALID)));
        differ += a[k].angle_rad[0] != b[k].angle_rad[0];
    }
    XT_CHECK(a[0].flags & EMGSS_EST_FLAG_RIDGE_USED);
    XT_CHECK_MSG(used_early > (span - 1) / 2, "read-outs fused in %zu of the first %zu frames", used_early, span - 1);
    XT_EQ_INT((long)valid_early, 0);
    XT_CHECK(differ > 0);
    for (size_t k = span - 1; k < nf; k++) {
        XT_CHECK(a[k].flags & EMGSS_EST_FLAG_RIDGE_VALID);
        XT_CHECK(a[k].ridge_angle_rad[0] == b[k].ridge_angle_rad[0] && a[k].ridge_vel_rad_s[0] == b[k].ridge_vel_rad_s[0]);
    }
    /* after a reset the fill repeats; a NaN in channel 0 at the first frame holds the read-outs
     * back until span frames after the channel is back in use */
    {
        emgss_est est;
        size_t bl = emgss_est_buf_len(&pad), fl = s.lay.frame_len, nc = s.lay.n_ch;
        emgss_real *buf = malloc(bl * sizeof *buf), *emg = malloc(s.lay.n_samples * nc * sizeof *emg);
        XT_REQUIRE(buf && emg && emgss_est_init(&est, &pad, buf, bl) == EMGSS_OK);
        XT_EQ_INT((long)emgss_est_process(&est, s.emg, 3 * fl, a, nf), 3);
        emgss_est_reset(&est);
        XT_EQ_INT((long)emgss_est_process(&est, s.emg, fl, a, nf), 1);
        XT_CHECK((a[0].flags & EMGSS_EST_FLAG_RIDGE_USED) && a[0].frame == 0);
        emgss_est_reset(&est);
        memcpy(emg, s.emg, s.lay.n_samples * nc * sizeof *emg);
        emg[0] = (emgss_real)NAN;
        size_t got = emgss_est_process(&est, emg, s.lay.n_samples, a, nf), first_used = nf;
        for (size_t k = 0; k < got; k++)
            if (a[k].flags & EMGSS_EST_FLAG_RIDGE_USED) { first_used = k; break; }
        XT_CHECK_MSG(first_used >= span && first_used < nf, "first fused read-out at frame %zu (span %zu)", first_used, span);
        free(buf);
        free(emg);
    }
    nopad.ridge.pad = 2;
    {
        emgss_est est;
        size_t bl = emgss_est_buf_len(&nopad);
        emgss_real *buf = malloc(bl * sizeof *buf);
        XT_REQUIRE(buf);
        XT_EQ_INT(emgss_est_init(&est, &nopad, buf, bl), EMGSS_EINVAL);
        free(buf);
    }
    free(a);
    free(b);
    xt_session_free(&s);
}

/* emgss_est_cfg_default beyond the UKF capacities: n = 3 n_joints > EMGSS_UKF_MAX_N or m >
 * EMGSS_UKF_MAX_M. Regression: the diagonal loops bounded i by the capacity but not the flat
 * index i n + i, and wrote past Q into R and past R into x0 / P0. Now nothing is written past
 * any array and cfg_check / init refuse the cfg by name. */
/* The kernel read-out replaces the ridge angle read-out: a one-prototype read-out (the constant
 * 0.3 rad) is what ridge_angle_rad reports and pulls the fused angle towards it; a cfg with a
 * kernel read-out but no ridge sensor is refused. */
static void test_kread_fused(void)
{
    xt_session s;
    XT_REQUIRE(xt_session_make(&s, EMGSS_SIM_KNEE, 0.0, 3, 6.0) == 0);
    static emgss_est_cfg a, k;
    XT_REQUIRE(xt_calibrate(&s, 1, EMGSS_CALIB_EMGSS, &a, NULL) == EMGSS_OK);
    XT_REQUIRE(a.ridge.n_lags > 0);
    memset(&a.kread, 0, sizeof a.kread);
    /* the angle read-out trusted (R entry 1e-4 rad^2, no gate), so the fused angle follows it */
    const size_t m = emgss_est_meas_len(&a), ir = (size_t)a.n_ch * a.n_feat;
    a.R[ir * m + ir] = EMGSS_R(1e-4);
    a.ridge.gate = 0;
    k = a;
    k.kread.n_k = 1;
    k.kread.n_lags = 2;
    k.kread.lag_step = 5;
    k.kread.y[0][0] = EMGSS_R(0.3);
    XT_REQUIRE(emgss_est_cfg_check(&k, NULL) == EMGSS_OK);
    XT_CHECK(emgss_est_buf_len(&k) == emgss_est_buf_len(&a) + 6u * (size_t)a.n_ch * a.n_feat);
    const size_t nf = s.lay.n_frames, span = (size_t)(a.ridge.n_lags - 1u) * a.ridge.lag_step + 1u;
    emgss_est_out *oa = malloc(nf * sizeof *oa), *ok = malloc(nf * sizeof *ok);
    XT_REQUIRE(oa && ok);
    XT_EQ_INT((long)run(&a, &s, oa, 0), (long)nf);
    XT_EQ_INT((long)run(&k, &s, ok, 7), (long)nf);
    double ea = 0, ek = 0;
    for (size_t f = span; f < nf; f++) {
        XT_CHECK(ok[f].flags & EMGSS_EST_FLAG_RIDGE_VALID);
        XT_CHECK(ok[f].ridge_angle_rad[0] == EMGSS_R(0.3));
        XT_CHECK(oa[f].ridge_angle_rad[0] != EMGSS_R(0.3));
        ea += fabs((double)oa[f].angle_rad[0] - 0.3);
        ek += fabs((double)ok[f].angle_rad[0] - 0.3);
    }
    XT_CHECK_MSG(ek < 0.25 * ea, "mean |angle - 0.3| with the kernel read-out %g, without %g", ek, ea);
    free(oa);
    free(ok);
    k.ridge.n_lags = 0;
    emgss_est_cfg_error e;
    XT_EQ_INT(emgss_est_cfg_check(&k, &e), EMGSS_EINVAL);
    XT_CHECK(e.field && strcmp(e.field, "kread.n_k") == 0);
    xt_session_free(&s);
}

static void test_cfg_default_capacity(void)
{
    static emgss_est_cfg c;
    emgss_est est;
    static emgss_real buf[8];
    emgss_est_cfg_error err;
    /* m too large: n_ch n_feat = 2 n_ch > EMGSS_UKF_MAX_M (17 channels at the default 32, 9
     * at the firmware's 16) */
    const uint16_t n_ch = (uint16_t)(EMGSS_UKF_MAX_M / 2u + 1u);
    emgss_est_cfg_default(&c, n_ch, 1, 2000.0);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(c.x0); i++) XT_CHECK(c.x0[i] == 0);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(c.P0); i++) {
        const emgss_real want = i == 0 ? EMGSS_R(1.0) : (i == 4 || i == 8) ? EMGSS_R(0.1) : EMGSS_R(0.0);
        XT_CHECK(c.P0[i] == want);
    }
    XT_EQ_INT(emgss_est_cfg_check(&c, &err), EMGSS_EINVAL);
    XT_CHECK(err.field != NULL && strcmp(err.field, "n_ch") == 0);
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
    /* n too large: 3 n_joints > EMGSS_UKF_MAX_N (5 joints at 12, 3 at 6) */
    const uint8_t nj = (uint8_t)(EMGSS_UKF_MAX_N / 3u + 1u);
    emgss_est_cfg_default(&c, 4, nj, 2000.0);
    const size_t m = emgss_est_meas_len(&c);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(c.R); i++) {
        const int diag = i < m * m && i % (m + 1) == 0;
        XT_CHECK(c.R[i] == (diag ? EMGSS_R(0.01) : EMGSS_R(0.0)));
    }
    XT_EQ_INT(emgss_est_cfg_check(&c, &err), EMGSS_EINVAL);
    XT_CHECK(err.field != NULL && strcmp(err.field, "n_joints") == 0);
    XT_EQ_INT(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
}

/* Every matrix is validated at init, and cfg_check names the field. Regression: a NaN in Q or
 * a negative R diagonal passed init, then every frame's predict or update failed. */
static int refused_as(const emgss_est_cfg *c, emgss_status st, const char *field, int index, int col)
{
    emgss_est_cfg_error err;
    emgss_est est;
    static emgss_real buf[4096];
    int ok = emgss_est_cfg_check(c, &err) == st && err.status == st && err.field != NULL &&
             strcmp(err.field, field) == 0 && err.msg != NULL && err.index == index && err.col == col;
    ok &= emgss_est_init(&est, c, buf, EMGSS_ARRAY_LEN(buf)) == st;
    return ok;
}

/* The cap on the reported variance (var_cap_rad2): the EMGSS calibration sets it to the
 * training angles' variance; with the cap at the median of the uncapped angle_var, the frames
 * above it report the cap exactly, the others the uncapped value bit for bit, the estimate and
 * every other output unchanged; 0 is no cap. a: the uncapped run of ours over s (ga frames). */
static void test_angle_cap(const emgss_est_cfg *ours, const xt_session *s, const emgss_est_out *a, emgss_est_out *b,
                           size_t ga)
{
    static emgss_est_cfg capped;
    double m = 0, s2 = 0, n = 0;
    for (size_t k = 0; k < s->lay.n_frames; k++) { m += s->frame_angle[k]; s2 += s->frame_angle[k] * s->frame_angle[k]; n++; }
    const double av = (s2 - m * m / n) / n; /* this unseen session's angle variance: near the training one */
    XT_CHECK_MSG((double)ours->var_cap_rad2[0] > 0.3 * av && (double)ours->var_cap_rad2[0] < 3.0 * av, "cap %g rad^2, angle variance %g",
                 (double)ours->var_cap_rad2[0], av);
    capped = *ours;
    capped.var_cap_rad2[0] = a[ga / 2].angle_var[0];
    XT_EQ_INT(run(&capped, s, b, 0), ga);
    size_t n_cap = 0;
    int ok = 1;
    for (size_t k = 0; k < ga; k++) {
        const int over = a[k].angle_var[0] > capped.var_cap_rad2[0];
        n_cap += (size_t)over;
        ok &= b[k].angle_var[0] == (over ? capped.var_cap_rad2[0] : a[k].angle_var[0]);
        ok &= memcmp(b[k].angle_rad, a[k].angle_rad, sizeof a[k].angle_rad) == 0 && b[k].flags == a[k].flags &&
              b[k].vel_var[0] == a[k].vel_var[0];
    }
    printf("angle cap: %zu of %zu frames capped\n", n_cap, ga);
    XT_CHECK(ok && n_cap > 0 && n_cap < ga);
}

/* The calibrated angle sd: the EMGSS calibration fits var_scale > 1 (the UKF's own variance is
 * too small for the correlated read-out error); angle_var = min(var_scale P + var_floor_rad2,
 * var_cap_rad2) with
 * the estimate bit for bit that of the uncalibrated cfg; UNSURE set exactly where the sd exceeds
 * unsure_sd_rad; negative or NaN terms refused by name. */
static void test_angle_sd(void)
{
    xt_session s[2];
    XT_REQUIRE(xt_session_make(&s[0], EMGSS_SIM_KNEE, 0.0, 1, 20.0) == 0);
    XT_REQUIRE(xt_session_make(&s[1], EMGSS_SIM_KNEE, 0.0, 2, 20.0) == 0);
    static emgss_est_cfg ours, raw, paper;
    XT_REQUIRE(xt_calibrate(&s[0], 1, EMGSS_CALIB_EMGSS, &ours, NULL) == EMGSS_OK);
    XT_REQUIRE(xt_calibrate(&s[0], 1, EMGSS_CALIB_PAPER, &paper, NULL) == EMGSS_OK);
    XT_CHECK_MSG(ours.var_scale[0] > EMGSS_R(1.0) && ours.var_floor_rad2[0] >= 0, "var_scale %g floor %g",
                 (double)ours.var_scale[0], (double)ours.var_floor_rad2[0]);
    XT_CHECK(paper.var_scale[0] == 0 && paper.var_floor_rad2[0] == 0 && paper.var_cap_rad2[0] == 0 && ours.unsure_sd_rad == 0);
    raw = ours;
    raw.var_scale[0] = 0;
    raw.var_floor_rad2[0] = 0;
    const size_t nf = s[1].lay.n_frames;
    emgss_est_out *a = malloc(nf * sizeof *a), *b = malloc(nf * sizeof *b);
    XT_REQUIRE(a && b);
    size_t ga = run(&ours, &s[1], a, 0), gb = run(&raw, &s[1], b, 0);
    XT_EQ_INT(ga, gb);
    int same = 1, affine = 1;
    double sv = 0, se = 0;
    for (size_t k = 0; k < ga; k++) {
        same &= memcmp(a[k].angle_rad, b[k].angle_rad, sizeof a[k].angle_rad) == 0 && a[k].flags == b[k].flags;
        double want = (double)ours.var_scale[0] * (double)b[k].angle_var[0] + (double)ours.var_floor_rad2[0];
        if (ours.var_cap_rad2[0] > 0 && want > (double)ours.var_cap_rad2[0]) want = (double)ours.var_cap_rad2[0];
        affine &= fabs((double)a[k].angle_var[0] - want) <= 1e-5 * want;
        if (k >= 110) {
            const double e = (double)a[k].angle_rad[0] - s[1].frame_angle[k];
            se += e * e;
            sv += (double)a[k].angle_var[0];
        }
    }
    XT_CHECK(same);
    XT_CHECK(affine);
    /* on an unseen session the RMS sd is of the order of the error (measured 1.2x) */
    const double ratio = sqrt(sv / se);
    printf("angle sd: var_scale %.3g, floor %.3g rad^2, RMS sd / RMSE %.2f\n", (double)ours.var_scale[0],
           (double)ours.var_floor_rad2[0], ratio);
    XT_CHECK_MSG(ratio > 0.6 && ratio < 2.0, "RMS sd / RMSE %.2f", ratio);
    /* the unsure flag at the median sd */
    raw = ours;
    raw.unsure_sd_rad = (emgss_real)sqrt((double)a[ga / 2].angle_var[0]);
    run(&raw, &s[1], b, 0);
    size_t n_unsure = 0;
    int flag_ok = 1;
    for (size_t k = 0; k < ga; k++) {
        const int over = b[k].angle_var[0] > raw.unsure_sd_rad * raw.unsure_sd_rad;
        flag_ok &= over == ((b[k].flags & EMGSS_EST_FLAG_UNSURE) != 0);
        flag_ok &= (b[k].flags & (uint16_t)~EMGSS_EST_FLAG_UNSURE) == a[k].flags;
        n_unsure += (size_t)over;
    }
    XT_CHECK(flag_ok && n_unsure > 0 && n_unsure < ga);
    /* refused terms */
    emgss_est_cfg_error err;
    raw = ours;
    raw.var_scale[0] = EMGSS_R(-1.0);
    XT_CHECK(emgss_est_cfg_check(&raw, &err) == EMGSS_EINVAL && strcmp(err.field, "var_scale") == 0);
    raw = ours;
    raw.var_floor_rad2[0] = (emgss_real)NAN;
    XT_CHECK(emgss_est_cfg_check(&raw, &err) == EMGSS_EINVAL && strcmp(err.field, "var_floor_rad2") == 0);
    raw = ours;
    raw.unsure_sd_rad = EMGSS_R(-0.1);
    XT_CHECK(emgss_est_cfg_check(&raw, &err) == EMGSS_EINVAL && strcmp(err.field, "unsure_sd_rad") == 0);
    raw = ours;
    raw.var_cap_rad2[0] = EMGSS_R(-1e-3);
    XT_CHECK(emgss_est_cfg_check(&raw, &err) == EMGSS_EINVAL && strcmp(err.field, "var_cap_rad2") == 0 &&
             err.index == 0);
    raw.var_cap_rad2[0] = (emgss_real)INFINITY;
    XT_CHECK(emgss_est_cfg_check(&raw, &err) == EMGSS_EINVAL && strcmp(err.field, "var_cap_rad2") == 0);
    test_angle_cap(&ours, &s[1], a, b, ga);
    free(a);
    free(b);
    xt_session_free(&s[0]);
    xt_session_free(&s[1]);
}

static void test_cfg_check_fields(void)
{
    static emgss_est_cfg c;
    emgss_est_cfg_error err;
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    XT_EQ_INT(emgss_est_cfg_check(&c, &err), EMGSS_OK);
    XT_CHECK(err.field == NULL && err.status == EMGSS_OK);
    XT_EQ_INT(emgss_est_cfg_check(&c, NULL), EMGSS_OK);
    const size_t n = emgss_est_state_len(&c), m = emgss_est_meas_len(&c);
    c.Q[1 * n + 1] = (emgss_real)NAN;
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "Q", 1, 1));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.Q[2 * n + 0] = EMGSS_R(1e-3);   /* lower only: not symmetric */
    XT_CHECK(refused_as(&c, EMGSS_EINVAL, "Q", 0, 2));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.Q[2 * n + 2] = EMGSS_R(-1e-4);
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "Q", 2, 2));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.Q[0 * n + 1] = c.Q[1 * n + 0] = EMGSS_R(0.5);   /* |q01| > sqrt(q00 q11) = 0.1 */
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "Q", -1, -1));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.Q[2 * n + 2] = EMGSS_R(0.0);   /* semi-definite: accepted */
    XT_EQ_INT(emgss_est_cfg_check(&c, NULL), EMGSS_OK);
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.R[3 * m + 3] = EMGSS_R(-0.01);
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "R", 3, 3));
    c.open_loop = 1;   /* R is not read open loop */
    XT_EQ_INT(emgss_est_cfg_check(&c, NULL), EMGSS_OK);
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.R[5 * m + 6] = c.R[6 * m + 5] = EMGSS_R(0.02);   /* not positive definite */
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "R", -1, -1));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.R[7 * m + 0] = (emgss_real)INFINITY;
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "R", 7, 0));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.P0[0] = EMGSS_R(-1.0);
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "P0", 0, 0));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.x0[1] = (emgss_real)NAN;
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "x0", 1, -1));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.feat_ref[2][1] = EMGSS_R(0.0);
    XT_CHECK(refused_as(&c, EMGSS_EINVAL, "feat_ref", 2, 1));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.irl_enabled = 1;
    c.irl_lambda[1][0][2] = (double)NAN;
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "irl_lambda", 1, 0));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.act_gain_per_kg[3] = (emgss_real)NAN;
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "act_gain_per_kg", 3, -1));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.fs_hz = 300.0;
    XT_CHECK(refused_as(&c, EMGSS_EINVAL, "fs_hz", -1, -1));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.ukf_alpha = 0.0;
    XT_CHECK(refused_as(&c, EMGSS_EINVAL, "ukf_alpha", -1, -1));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.act_shape = 0.5;
    XT_CHECK(refused_as(&c, EMGSS_EINVAL, "act_g1", -1, -1));
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.pairs[0].joint = 3;
    XT_CHECK(refused_as(&c, EMGSS_EINVAL, "pairs", -1, -1));
    /* more pairs than the cfg holds (EMGSS_EST_MAX_PAIRS): refused before any is read, and the
     * structure is invalid (no buffer length) */
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.n_pairs = (uint8_t)(EMGSS_EST_MAX_PAIRS + 1u);
    XT_CHECK(refused_as(&c, EMGSS_EINVAL, "n_pairs", -1, -1));
    XT_EQ_INT(emgss_est_buf_len(&c), 0);
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.ridge.n_lags = 2;
    c.ridge.n_quad = 3;
    XT_CHECK(refused_as(&c, EMGSS_EINVAL, "ridge.n_quad", -1, -1));
    c.ridge.n_quad = 0;
    diag_R(&c);
    c.ridge.w[0][5] = (emgss_real)NAN;
    XT_CHECK(refused_as(&c, EMGSS_ENUMERIC, "ridge.w", 0, 5));
    XT_EQ_INT(emgss_est_cfg_check(NULL, &err), EMGSS_EINVAL);
}

/* The object is not copyable (pointers into itself): init records its address, and the
 * documented rule is testable as est.self == &est for an initialised object and != for a
 * struct copy (the debug-build assertion in process checks exactly this). The scale and gain
 * accessors return what the estimator multiplies by. */
static void test_self_and_accessors(void)
{
    static emgss_est_cfg c;
    static emgss_est est, copy;
    static emgss_real buf[4096];
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    c.feat_ref[1][EMGSS_EST_F_MAV] = EMGSS_R(4.0);
    c.act_gain_per_kg[2] = EMGSS_R(0.25);
    c.load_kg = 2.0;
    XT_REQUIRE(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)) == EMGSS_OK);
    XT_CHECK(est.self == &est);
    copy = est;
    XT_CHECK(copy.self != &copy);
    XT_CHECK(emgss_est_feat_scale(&est, 1, EMGSS_EST_F_MAV) == EMGSS_R(0.25));
    XT_CHECK(emgss_est_feat_scale(&est, 0, EMGSS_EST_F_RMS) == EMGSS_R(1.0));
    XT_CHECK(emgss_est_act_gain(&est, 2) == EMGSS_R(1.5));
    XT_CHECK(emgss_est_act_gain(&est, 0) == EMGSS_R(1.0));
    XT_REQUIRE(emgss_est_set_load(&est, 4.0) == EMGSS_OK);
    XT_CHECK(emgss_est_act_gain(&est, 2) == EMGSS_R(2.0));
    c.irl_enabled = 1;
    c.irl_lambda[3][EMGSS_EST_F_WC][0] = 2.0;
    c.irl_lambda[3][EMGSS_EST_F_WC][1] = 1.0;   /* psi(2 kg) = 4 */
    XT_REQUIRE(emgss_est_init(&est, &c, buf, EMGSS_ARRAY_LEN(buf)) == EMGSS_OK);
    XT_CHECK(emgss_est_feat_scale(&est, 3, EMGSS_EST_F_WC) == EMGSS_R(0.25));
}

/* The frame of filtered samples lives in the WC ring when the WC window is the frame (the
 * default): the buffer has no scratch frame of its own then, and one otherwise. */
static void test_buf_shares_wc_frame(void)
{
    static emgss_est_cfg c;
    emgss_est_cfg_default(&c, 8, 2, 2000.0);   /* 20 samples per frame */
    const size_t base = emgss_est_buf_len(&c), frame = 20u * 8u;
    c.wc_window = 20;                          /* the frame, given explicitly */
    XT_EQ_INT(emgss_est_buf_len(&c), base);
    c.wc_window = 40;                          /* a longer window: its ring plus a scratch frame */
    XT_EQ_INT(emgss_est_buf_len(&c), base + EMGSS_WC_BUF_LEN(8, 40) - EMGSS_WC_BUF_LEN(8, 20) + frame);
    c.wc_window = 0;
    c.n_feat = 1;                              /* no WC: a scratch frame */
    for (unsigned ch = 0; ch < 8; ch++) c.channels[ch].n_feat = 1;
    XT_EQ_INT(emgss_est_buf_len(&c), base - EMGSS_WC_BUF_LEN(8, 20) + frame);
}

int main(void)
{
    test_buf_shares_wc_frame();
    test_cfg_default_capacity();
    test_cfg_check_fields();
    test_angle_sd();
    test_self_and_accessors();
    test_ridge_pad();
    test_kread_fused();
    test_load_terms();
    test_frame_rate_inputs();
    test_rejection();
    test_accuracy_and_blocks();
    test_faults();
    return XT_DONE();
}
