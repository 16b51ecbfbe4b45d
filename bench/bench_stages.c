/* SPDX-License-Identifier: MIT */
/* bench_stages.c: each stage of the estimator alone, per 10 ms frame: band-pass, RMS, WC,
 * activation, UKF predict+update (the estimator's own calibrated model), for 8 ch @ 2 kHz /
 * 2 joints and 4 ch @ 1 kHz / 1 joint. */
#include "bench.h"

typedef struct stage_ctx {
    const bench_session *s;
    size_t frames, fl, nch;
    emgss_est est;           /* calibrated estimator: its filters' cfg, its UKF and model */
    emgss_est_cfg cfg;
    emgss_real *est_buf;
    emgss_sos sos;
    emgss_real sos_state[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, EMGSS_EST_MAX_CH)];
    emgss_rms_win rms;
    emgss_real rms_state[EMGSS_EST_MAX_CH];
    emgss_wc wc;
    emgss_real *wc_buf;
    size_t wc_len;
    emgss_act act;
    emgss_real act_state[EMGSS_ACT_STATE_LEN(EMGSS_EST_MAX_CH, 8)];
    emgss_real *filt;        /* band-passed session */
    emgss_real *env, *z, *u; /* per frame: normalised MAV, measurements, activations */
    emgss_real tmp[40 * EMGSS_EST_MAX_CH];
    volatile emgss_real sink;
} stage_ctx;

static void r_sos(void *p) { emgss_sos_reset(&((stage_ctx *)p)->sos); }
static void run_sos(void *p)
{
    stage_ctx *c = p;
    for (size_t k = 0; k < c->frames; k++)
        emgss_sos_process(&c->sos, c->s->emg + k * c->fl * c->nch, c->tmp, c->fl);
    c->sink = c->tmp[0];
}
static void r_rms(void *p) { emgss_rms_reset(&((stage_ctx *)p)->rms); }
static void run_rms(void *p)
{
    stage_ctx *c = p;
    emgss_real row[EMGSS_EST_MAX_CH];
    for (size_t k = 0; k < c->frames; k++) emgss_rms_process(&c->rms, c->filt + k * c->fl * c->nch, c->fl, row, 1);
    c->sink = row[0];
}
static void r_wc(void *p) { emgss_wc_reset(&((stage_ctx *)p)->wc); }
static void run_wc(void *p)
{
    stage_ctx *c = p;
    emgss_real row[EMGSS_EST_MAX_CH];
    for (size_t k = 0; k < c->frames; k++) emgss_wc_process(&c->wc, c->filt + k * c->fl * c->nch, c->fl, row, 1);
    c->sink = row[0];
}
static void r_act(void *p) { emgss_act_reset(&((stage_ctx *)p)->act); }
static void run_act(void *p)
{
    stage_ctx *c = p;
    emgss_real a[EMGSS_EST_MAX_CH];
    for (size_t k = 0; k < c->frames; k++) emgss_act_process(&c->act, c->env + k * c->nch, a, NULL, 1);
    c->sink = a[0];
}
static void r_ukf(void *p) { emgss_ukf_reset(&((stage_ctx *)p)->est.ukf); }
static void run_ukf(void *p)
{
    stage_ctx *c = p;
    const size_t m = c->est.n_meas;
    for (size_t k = 0; k < c->frames; k++) {
        (void)emgss_ukf_predict(&c->est.ukf, c->u + (k ? k - 1 : 0) * c->nch, c->cfg.Q, (emgss_real)c->cfg.frame_s);
        (void)emgss_ukf_update_masked(&c->est.ukf, c->z + k * m, c->cfg.R, EMGSS_UKF_R_FULL, NULL);
    }
    c->sink = c->est.ukf.x[0];
}

static void setup(stage_ctx *c, const bench_session *train, const bench_session *test)
{
    c->s = test;
    c->frames = test->lay.n_frames;
    c->nch = test->lay.n_ch;
    if (bench_calibrate(train, EMGSS_CALIB_PAPER, &c->cfg) != EMGSS_OK) { fprintf(stderr, "calibration\n"); exit(1); }
    size_t bl = emgss_est_buf_len(&c->cfg);
    c->est_buf = malloc(bl * sizeof *c->est_buf);
    if (!c->est_buf || emgss_est_init(&c->est, &c->cfg, c->est_buf, bl) != EMGSS_OK) exit(1);
    c->fl = c->est.frame_len;
    emgss_sos_cfg sc = {c->est.bp.coef, c->est.bp.n_sec, (uint16_t)c->nch};
    if (emgss_sos_init(&c->sos, &sc, c->sos_state, EMGSS_ARRAY_LEN(c->sos_state)) != EMGSS_OK) exit(1);
    emgss_rms_cfg rc;
    emgss_rms_cfg_default(&rc);
    rc.n_ch = (uint16_t)c->nch;
    rc.frame_len = c->fl;
    if (emgss_rms_init(&c->rms, &rc, c->rms_state, EMGSS_ARRAY_LEN(c->rms_state)) != EMGSS_OK) exit(1);
    emgss_wc_cfg wcfg;
    emgss_wc_cfg_default(&wcfg, (uint16_t)c->nch, (uint32_t)c->fl);
    c->wc_len = EMGSS_WC_BUF_LEN(c->nch, c->fl);
    c->wc_buf = malloc(c->wc_len * sizeof *c->wc_buf);
    if (!c->wc_buf || emgss_wc_init(&c->wc, &wcfg, c->wc_buf, c->wc_len) != EMGSS_OK) exit(1);
    emgss_act_cfg ac;
    emgss_act_cfg_default(&ac);
    ac.n_ch = (uint16_t)c->nch;
    ac.g1 = c->cfg.act_g1;
    ac.g2 = c->cfg.act_g2;
    ac.delay_samples = c->cfg.act_delay_frames;
    ac.shape = c->cfg.act_shape;
    if (emgss_act_init(&c->act, &ac, c->act_state, EMGSS_ARRAY_LEN(c->act_state)) != EMGSS_OK) exit(1);
    /* inputs of the later stages, from the front end as the estimator computes them */
    const size_t ns = c->frames * c->fl, m = c->est.n_meas;
    c->filt = malloc(ns * c->nch * sizeof *c->filt);
    c->env = malloc(c->frames * c->nch * sizeof *c->env);
    c->u = malloc(c->frames * c->nch * sizeof *c->u);
    c->z = malloc(c->frames * m * sizeof *c->z);
    emgss_est_feat *feat = malloc(c->frames * sizeof *feat);
    if (!c->filt || !c->env || !c->u || !c->z || !feat) exit(1);
    emgss_sos_process(&c->sos, test->emg, c->filt, ns);
    emgss_sos_reset(&c->sos);
    emgss_est_reset(&c->est);
    size_t got = emgss_est_features(&c->est, test->emg, ns, feat, c->frames);
    if (got != c->frames) exit(1);
    for (size_t k = 0; k < c->frames; k++)
        for (size_t ch = 0; ch < c->nch; ch++) {
            c->env[k * c->nch + ch] = feat[k].mav[ch] * c->est.inv_scale[ch][EMGSS_EST_F_MAV];
            c->z[k * m + ch * c->cfg.n_feat] = feat[k].rms[ch] * c->est.inv_scale[ch][EMGSS_EST_F_RMS];
            if (c->cfg.n_feat > 1)
                c->z[k * m + ch * c->cfg.n_feat + 1] = feat[k].wc[ch] * c->est.inv_scale[ch][EMGSS_EST_F_WC];
        }
    emgss_act_process(&c->act, c->env, c->u, NULL, c->frames);
    for (size_t i = 0; i < c->frames * c->nch; i++) c->u[i] = c->u[i] < 0 ? 0 : (c->u[i] > 1 ? 1 : c->u[i]);
    emgss_act_reset(&c->act);
    emgss_est_reset(&c->est);
    free(feat);
}

int main(int argc, char **argv)
{
    bench_opts o = bench_parse(argc, argv);
    static bench_session tr8, te8, tr4, te4;
    bench_session_make(&tr8, EMGSS_SIM_BOTH, 2000.0, 1, 10.0);
    bench_session_make(&te8, EMGSS_SIM_BOTH, 2000.0, 2, 30.0);
    bench_session_make(&tr4, EMGSS_SIM_KNEE, 1000.0, 1, 10.0);
    bench_session_make(&te4, EMGSS_SIM_KNEE, 1000.0, 2, 30.0);
    struct { const char *tag; const bench_session *tr, *te; } cfgs[] = {
        {"8ch_2khz", &tr8, &te8}, {"4ch_1khz", &tr4, &te4}};
    bench_header();
    for (size_t i = 0; i < 2; i++) {
        static stage_ctx ctx[2];
        stage_ctx *c = &ctx[i];
        setup(c, cfgs[i].tr, cfgs[i].te);
        char name[5][64];
        snprintf(name[0], 64, "%s_order%u_%usec", cfgs[i].tag, (unsigned)c->cfg.bp_order, (unsigned)c->sos.n_sec);
        snprintf(name[1], 64, "%s_N%zu", cfgs[i].tag, c->fl);
        snprintf(name[2], 64, "%s_db3_J4_W%zu", cfgs[i].tag, c->fl);
        snprintf(name[3], 64, "%s_delay%u", cfgs[i].tag, (unsigned)c->cfg.act_delay_frames);
        snprintf(name[4], 64, "%s_n%zu_m%zu", cfgs[i].tag, c->est.n_state, c->est.n_meas);
        const size_t R = sizeof(emgss_real);
        bench_case cs[5] = {
            {"bandpass", name[0], c->frames, r_sos, run_sos, c, sizeof(emgss_sos),
             EMGSS_SOS_STATE_LEN(c->sos.n_sec, c->nch) * R},
            {"rms", name[1], c->frames, r_rms, run_rms, c, sizeof(emgss_rms_win), EMGSS_RMS_STATE_LEN(c->nch) * R},
            {"wc", name[2], c->frames, r_wc, run_wc, c, sizeof(emgss_wc), c->wc_len * R},
            {"activation", name[3], c->frames, r_act, run_act, c, sizeof(emgss_act),
             EMGSS_ACT_STATE_LEN(c->nch, c->cfg.act_delay_frames) * R},
            {"ukf_predict_update", name[4], c->frames, r_ukf, run_ukf, c, sizeof(emgss_ukf), 0},
        };
        for (size_t k = 0; k < 5; k++) bench_run(&cs[k], &o);
    }
    return 0;
}
