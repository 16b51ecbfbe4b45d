/* SPDX-License-Identifier: MIT */
/* bench_estimator.c: the whole streaming estimator per 10 ms frame, fed one frame per call as
 * firmware does, in the two configurations (ridge off) and with the ridge sensor. */
#include "bench.h"

typedef struct est_ctx {
    emgss_est est;
    emgss_est_cfg cfg;
    emgss_real *buf;
    size_t buf_len;
    const bench_session *s;
    size_t frames;
    emgss_est_out out;
    volatile emgss_real sink;
} est_ctx;

static void est_reset(void *p)
{
    est_ctx *c = p;
    emgss_est_reset(&c->est);
}

static void est_run(void *p)
{
    est_ctx *c = p;
    const size_t fl = c->est.frame_len, nch = c->s->lay.n_ch;
    emgss_real acc = 0;
    for (size_t k = 0; k < c->frames; k++) {
        emgss_est_process(&c->est, c->s->emg + k * fl * nch, fl, &c->out, 1);
        acc += c->out.angle_rad[0];
    }
    c->sink = acc;
}

static est_ctx *make_ctx(const bench_session *train, const bench_session *test, emgss_calib_model model)
{
    est_ctx *c = calloc(1, sizeof *c);
    if (!c) exit(1);
    emgss_status cst = bench_calibrate(train, model, &c->cfg);
    if (cst != EMGSS_OK && model == EMGSS_CALIB_EMGSS) {
        /* Fallback so that the ridge-on cost is still measured: the paper's calibration plus a
         * ridge sensor of the EMGSS model's default shape (10 lags, step 2). The work per frame
         * does not depend on the weights' values. */
        fprintf(stderr, "# EMGSS calibration failed (%s): paper calibration + a 10-lag ridge sensor\n",
                emgss_status_str(cst));
        cst = bench_calibrate(train, EMGSS_CALIB_PAPER, &c->cfg);
        if (cst == EMGSS_OK) {
            c->cfg.ridge.n_lags = 10;
            c->cfg.ridge.lag_step = 2;
            const size_t nw = (size_t)c->cfg.ridge.n_lags * c->cfg.n_ch * c->cfg.n_feat;
            const size_t m0 = (size_t)c->cfg.n_ch * c->cfg.n_feat, m1 = m0 + c->cfg.n_joints;
            emgss_real R[EMGSS_UKF_MAX_M * EMGSS_UKF_MAX_M] = {0};
            for (size_t a = 0; a < m0; a++)
                for (size_t b = 0; b < m0; b++) R[a * m1 + b] = c->cfg.R[a * m0 + b];
            for (unsigned j = 0; j < c->cfg.n_joints; j++) {
                c->cfg.ridge.w[j][0] = EMGSS_R(0.5);
                for (size_t i = 1; i <= nw; i++) c->cfg.ridge.w[j][i] = EMGSS_R(1e-3) * (emgss_real)(i % 7);
                c->cfg.ridge.var_rad2[j] = EMGSS_R(0.05);
                R[(m0 + j) * m1 + m0 + j] = c->cfg.ridge.var_rad2[j];
            }
            memcpy(c->cfg.R, R, sizeof R);
        }
    }
    if (cst != EMGSS_OK) { fprintf(stderr, "calibration failed: %s\n", emgss_status_str(cst)); exit(1); }
    c->buf_len = emgss_est_buf_len(&c->cfg);
    c->buf = malloc(c->buf_len * sizeof *c->buf);
    if (!c->buf || emgss_est_init(&c->est, &c->cfg, c->buf, c->buf_len) != EMGSS_OK) {
        fprintf(stderr, "estimator init failed\n");
        exit(1);
    }
    c->s = test;
    c->frames = test->lay.n_frames;
    return c;
}

/* FNV-1a over the bytes of every frame's estimate (state, variances, NIS, flags): equal digests
 * mean bit-identical outputs (used to check that a speed-up changes no result). */
static unsigned long long est_digest(est_ctx *c)
{
    const size_t fl = c->est.frame_len, nch = c->s->lay.n_ch;
    unsigned long long h = 1469598103934665603ull;
    emgss_est_reset(&c->est);
    for (size_t k = 0; k < c->frames; k++) {
        emgss_est_process(&c->est, c->s->emg + k * fl * nch, fl, &c->out, 1);
        const emgss_real v[] = {c->out.angle_rad[0], c->out.angle_rad[1], c->out.vel_rad_s[0],
                                c->out.vel_rad_s[1], c->out.acc_rad_s2[0], c->out.acc_rad_s2[1],
                                c->out.angle_var[0], c->out.angle_var[1], c->out.vel_var[0],
                                c->out.vel_var[1], c->out.acc_var[0], c->out.acc_var[1], c->out.nis,
                                (emgss_real)c->out.flags};
        const unsigned char *b = (const unsigned char *)v;
        for (size_t i = 0; i < sizeof v; i++) h = (h ^ b[i]) * 1099511628211ull;
    }
    return h;
}

int main(int argc, char **argv)
{
    /* --digest: print one digest per case instead of timing (bench/run_bench.sh never uses it) */
    int digest = 0;
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--digest")) {
            digest = 1;
            for (int j = i; j + 1 < argc; j++) argv[j] = argv[j + 1];
            argc--;
            break;
        }
    bench_opts o = bench_parse(argc, argv);
    /* 2 kHz 8 ch both joints, 1 kHz 4 ch knee; calibrated on seed 1 (10 s), run on seed 2 (30 s) */
    static bench_session tr8, te8, tr4, te4;
    bench_session_make(&tr8, EMGSS_SIM_BOTH, 2000.0, 1, 10.0);
    bench_session_make(&te8, EMGSS_SIM_BOTH, 2000.0, 2, 30.0);
    bench_session_make(&tr4, EMGSS_SIM_KNEE, 1000.0, 1, 10.0);
    bench_session_make(&te4, EMGSS_SIM_KNEE, 1000.0, 2, 30.0);
    struct { const char *name; const bench_session *tr, *te; emgss_calib_model model; } cases[] = {
        {"8ch_2j_2khz_n6_m16", &tr8, &te8, EMGSS_CALIB_PAPER},
        {"4ch_1j_1khz_n3_m8", &tr4, &te4, EMGSS_CALIB_PAPER},
        {"8ch_2j_2khz_ridge_n6_m18", &tr8, &te8, EMGSS_CALIB_EMGSS},
        {"4ch_1j_1khz_ridge_n3_m9", &tr4, &te4, EMGSS_CALIB_EMGSS},
    };
    if (!digest) bench_header();
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char full[128];
        snprintf(full, sizeof full, "estimator/%s", cases[i].name);
        if (o.only && !strstr(full, o.only)) continue;
        est_ctx *c = make_ctx(cases[i].tr, cases[i].te, cases[i].model);
        if (c->est.n_meas == 0) exit(1);
        bench_case bc = {"estimator", cases[i].name, c->frames, est_reset, est_run, c,
                         sizeof(emgss_est), c->buf_len * sizeof(emgss_real)};
        if (digest) printf("%s,%016llx\n", full, est_digest(c));
        else bench_run(&bc, &o);
        fprintf(stderr, "# %s: n=%zu m=%zu frame_len=%zu buf_len=%zu act_delay=%u\n", cases[i].name,
                c->est.n_state, c->est.n_meas, c->est.frame_len, c->buf_len, (unsigned)c->cfg.act_delay_frames);
        free(c->buf);
        free(c);
    }
    bench_session_free(&tr8);
    bench_session_free(&te8);
    bench_session_free(&tr4);
    bench_session_free(&te4);
    return 0;
}
