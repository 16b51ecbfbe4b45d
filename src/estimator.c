/* SPDX-License-Identifier: MIT */
/* estimator.c: raw sEMG to joint angles, frame by frame (see estimator.h). */
#include "emgss/estimator.h"

#include <string.h>

#include "emgss/irl.h"
#include "internal/check.h"
#include "internal/math.h"
#include "internal/attr.h"

/* Fraction of a frame's samples at or beyond sat_abs that marks the frame saturated. */
#define SAT_FRACTION_NUM 1u
#define SAT_FRACTION_DEN 8u
#define RIDGE_FLOOR EMGSS_R(1e-6)
/* Consecutive refused UKF steps after which P is reset to P0. */
#define FAIL_RESET_RUN 3u

size_t emgss_est_state_len(const emgss_est_cfg *cfg) { return 3u * (size_t)cfg->n_joints; }

static size_t ridge_joints(const emgss_est_cfg *cfg) { return cfg->ridge.n_lags ? cfg->n_joints : 0u; }
/* velocity read-outs: one per joint when the ridge sensor and ridge_vel are on */
static size_t ridge_vel_joints(const emgss_est_cfg *cfg)
{
    return cfg->ridge.n_lags && cfg->ridge.vel ? cfg->n_joints : 0u;
}

size_t emgss_est_meas_len(const emgss_est_cfg *cfg)
{
    return (size_t)cfg->n_ch * cfg->n_feat + ridge_joints(cfg) + ridge_vel_joints(cfg);
}

void emgss_est_cfg_default(emgss_est_cfg *c, uint16_t n_ch, uint8_t n_joints, double fs_hz)
{
    memset(c, 0, sizeof *c);
    c->version = EMGSS_EST_CFG_VERSION;
    c->input = EMGSS_EST_RAW;
    c->fs_hz = fs_hz;
    c->frame_s = 0.01;
    c->n_ch = n_ch;
    c->bp_order = 4;
    c->bp_lo_hz = 20.0;
    c->bp_hi_hz = 450.0;
    c->notch_q = 30.0;
    c->n_feat = 2;
    c->act_g1 = -0.5;
    c->act_g2 = -0.5;
    c->act_shape = -1.0;
    c->n_joints = n_joints;
    c->integrator = EMGSS_DYN_EULER_PAPER;
    c->ukf_alpha = 1.0;
    c->ukf_beta = 2.0;
    c->ukf_kappa = 0.0;
    c->sigma_mode = EMGSS_UKF_SIGMA_REDRAW;
    c->fault_hold_frames = 20;
    const size_t n = 3u * n_joints;
    for (unsigned ch = 0; ch < n_ch && ch < EMGSS_EST_MAX_CH; ch++) {
        for (unsigned f = 0; f < EMGSS_EST_NF; f++) c->feat_ref[ch][f] = EMGSS_R(1.0);
        for (unsigned f = 0; f < EMGSS_EST_NF; f++) c->irl_lambda[ch][f][0] = 1.0;
        emgss_dyn_channel *dc = &c->channels[ch];
        dc->n_joints = 1;
        dc->joint[0] = (uint8_t)(n_joints ? ch % n_joints : 0);
        dc->n_feat = c->n_feat;
        /* a weak, placeholder measurement model: feature = 0.1 + 0.1 theta */
        for (unsigned f = 0; f < 2; f++) { dc->c[f][0] = EMGSS_R(0.1); dc->c[f][2] = EMGSS_R(0.1); }
        /* one pair per channel on its joint; zero gain until calibrated */
        if (c->n_pairs < EMGSS_DYN_MAX_PAIRS) {
            emgss_dyn_pair *p = &c->pairs[c->n_pairs++];
            memset(p, 0, sizeof *p);
            p->muscle = (uint8_t)ch;
            p->joint = dc->joint[0];
        }
    }
    for (size_t i = 0; i < n && i < EMGSS_UKF_MAX_N; i++) {
        c->Q[i * n + i] = (i % 3 == 0) ? EMGSS_R(1.0) : (i % 3 == 1 ? EMGSS_R(1e-2) : EMGSS_R(1e-4));
        c->P0[i * n + i] = (i % 3 == 0) ? EMGSS_R(1.0) : EMGSS_R(0.1);
    }
    const size_t m = emgss_est_meas_len(c);
    for (size_t i = 0; i < m && i < EMGSS_UKF_MAX_M; i++) c->R[i * m + i] = EMGSS_R(0.01);
    for (unsigned j = 0; j < n_joints && j < EMGSS_EST_MAX_JOINTS; j++) {
        c->theta_min_rad[j] = EMGSS_R(-3.14159265);
        c->theta_max_rad[j] = EMGSS_R(3.14159265);
    }
}

static emgss_status check_cfg(const emgss_est_cfg *c);

/* ---- the WC feature (wavelet.h): W = wc_window, or the frame as the paper does ---- */
static size_t wc_window_of(const emgss_est_cfg *c, size_t frame_len)
{
    return c->wc_window ? c->wc_window : frame_len;
}

/* ---- layout of the caller buffer ---- */
typedef struct buf_layout {
    size_t bp, notch, rms, wc, act, ridge, scratch, total;
} buf_layout;

static size_t frame_len_of(const emgss_est_cfg *c)
{
    if (c->input != EMGSS_EST_RAW) return 1;
    double fl = c->fs_hz * c->frame_s;
    return (size_t)(fl + 0.5);
}

static unsigned bp_sections(const emgss_est_cfg *c)
{
    return c->bp_order ? (unsigned)EMGSS_BUTTER_N_SEC(c->bp_order, EMGSS_BAND_PASS) : 0u;
}

static size_t ridge_span_of(const emgss_est_cfg *c)
{
    return c->ridge.n_lags ? (size_t)(c->ridge.n_lags - 1u) * (c->ridge.lag_step ? c->ridge.lag_step : 1u) + 1u : 0u;
}

static void layout_of(const emgss_est_cfg *c, buf_layout *L)
{
    memset(L, 0, sizeof *L);
    size_t o = 0;
    const size_t n_ch = c->n_ch;
    if (c->input == EMGSS_EST_RAW) {
        L->bp = o;
        o += EMGSS_SOS_STATE_LEN(bp_sections(c), n_ch);
        L->notch = o;
        o += c->notch_hz > 0.0 ? EMGSS_SOS_STATE_LEN(1, n_ch) : 0u;
        L->rms = o;
        o += EMGSS_RMS_STATE_LEN(n_ch);
        L->wc = o;
        o += c->n_feat >= 2 ? EMGSS_WC_BUF_LEN(n_ch, wc_window_of(c, frame_len_of(c))) : 0u;
        L->scratch = o;
        o += frame_len_of(c) * n_ch;
    }
    L->act = o;
    if (c->input != EMGSS_EST_ACTIVATION) o += EMGSS_ACT_STATE_LEN(n_ch, c->act_delay_frames);
    L->ridge = o;
    o += ridge_span_of(c) * n_ch * c->n_feat;
    L->total = o;
}

size_t emgss_est_buf_len(const emgss_est_cfg *cfg)
{
    /* validate first: the layout converts fs_hz * frame_s to a size (fuzz finding F1) */
    if (!cfg || check_cfg(cfg) != EMGSS_OK) return 0;
    buf_layout L;
    layout_of(cfg, &L);
    return L.total;
}

static int finite_pos(double v) { return isfinite(v) && v > 0.0; }

/* Scale factors 1/ref or 1/psi(load) per channel and feature. */
EMGSS_COLD static emgss_status compute_scales(const emgss_est_cfg *c, double load_kg,
                                   emgss_real inv[EMGSS_EST_MAX_CH][EMGSS_EST_NF])
{
    if (!isfinite(load_kg) || load_kg < 0.0) return EMGSS_EINVAL;
    for (unsigned ch = 0; ch < c->n_ch; ch++)
        for (unsigned f = 0; f < EMGSS_EST_NF; f++) {
            double s;
            if (c->irl_enabled) s = emgss_irl_psi(c->irl_lambda[ch][f], load_kg);
            else s = (double)c->feat_ref[ch][f];
            if (!finite_pos(s)) return EMGSS_EINVAL;
            inv[ch][f] = (emgss_real)(1.0 / s);
        }
    return EMGSS_OK;
}

EMGSS_COLD static emgss_status check_cfg(const emgss_est_cfg *c)
{
    if (c->version != EMGSS_EST_CFG_VERSION) return EMGSS_EINVAL;
    if (c->input != EMGSS_EST_RAW && c->input != EMGSS_EST_ENVELOPE && c->input != EMGSS_EST_ACTIVATION)
        return EMGSS_EINVAL;
    if (c->n_ch == 0 || c->n_ch > EMGSS_EST_MAX_CH) return EMGSS_EINVAL;
    if (!(c->frame_s >= 0.001 && c->frame_s <= 0.1)) return EMGSS_EINVAL;
    if (c->input == EMGSS_EST_RAW) {
        if (!(c->fs_hz >= 500.0 && c->fs_hz <= 4000.0)) return EMGSS_EINVAL;
        double fl = c->fs_hz * c->frame_s;
        if (fl < 2.0 || emgss_fabs((emgss_real)(fl - (double)(size_t)(fl + 0.5))) > EMGSS_R(1e-6)) return EMGSS_EINVAL;
        if (c->n_feat < 1 || c->n_feat > 2) return EMGSS_EINVAL;
        if (c->bp_order > EMGSS_BUTTER_MAX_ORDER) return EMGSS_EINVAL;
        if (c->notch_hz < 0.0 || !isfinite(c->notch_hz)) return EMGSS_EINVAL;
        if (c->notch_hz > 0.0 && !(c->notch_q > 0.0 && c->notch_hz < c->fs_hz / 2)) return EMGSS_EINVAL;
        if (!(c->flat_rms >= 0) || !(c->sat_abs >= 0)) return EMGSS_EINVAL;
        if (c->wc_window > 65536u) return EMGSS_EINVAL;
        if (c->fault_hold_frames > 60000u) return EMGSS_EINVAL;
    } else if (c->n_feat != 1) {
        return EMGSS_EINVAL;
    }
    if (c->n_joints == 0 || c->n_joints > EMGSS_EST_MAX_JOINTS) return EMGSS_EINVAL;
    if (emgss_est_state_len(c) > EMGSS_UKF_MAX_N || emgss_est_meas_len(c) > EMGSS_UKF_MAX_M) return EMGSS_EINVAL;
    if (c->ridge.n_lags && (size_t)c->ridge.n_lags * c->n_ch * c->n_feat > EMGSS_EST_RIDGE_MAX) return EMGSS_EINVAL;
    if (c->ridge.vel > 1 || c->ridge.pad > 1) return EMGSS_EINVAL;
    if (!(c->ridge.gate >= 0)) return EMGSS_EINVAL;
    if (c->ridge.n_quad > c->ridge.n_lags || (size_t)c->ridge.n_quad * c->n_ch * c->n_feat > EMGSS_EST_RIDGE_QMAX)
        return EMGSS_EINVAL;
    for (unsigned j = 0; j < c->n_joints; j++) {
        if (!(c->theta_min_rad[j] < c->theta_max_rad[j])) return EMGSS_EINVAL;
    }
    for (unsigned ch = 0; ch < c->n_ch; ch++) {
        if (c->channels[ch].n_feat != c->n_feat) return EMGSS_EINVAL;
        if (!(c->act_rest[ch] >= 0 && c->act_rest[ch] <= 1)) return EMGSS_EINVAL;
    }
    return EMGSS_OK;
}

/* The UKF's measurement function: eq. 18 per channel and feature, then theta_j per joint for
 * the ridge sensor. */
/* With first_state > 0 (the UKF's h_part, for the sigma points equal to x in the states
 * 0..first_state-1), only the channels that depend on a later state are computed. */
static emgss_status est_h_part(void *user, const emgss_real *x, size_t first_state, emgss_real *z)
{
    const emgss_est *est = (const emgss_est *)user;
    emgss_status st = emgss_dyn_h_part((void *)&est->dyn, x, first_state, z);
    if (st != EMGSS_OK) return st;
    const size_t base = (size_t)est->cfg->n_ch * est->cfg->n_feat;
    const size_t nr = ridge_joints(est->cfg);
    for (size_t j = 0; j < nr; j++) z[base + j] = x[3 * j + 2];
    for (size_t j = 0; j < ridge_vel_joints(est->cfg); j++) z[base + nr + j] = x[3 * j + 1];
    return EMGSS_OK;
}

static emgss_status est_h(void *user, const emgss_real *x, emgss_real *z)
{
    return est_h_part(user, x, 0, z);
}

static emgss_status est_f(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt_s,
                          emgss_real *x_next)
{
    const emgss_est *est = (const emgss_est *)user;
    return emgss_dyn_f_part((void *)&est->dyn, x, u, dt_s, 0, x_next);
}

static emgss_status est_f_part(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt_s,
                               size_t first_state, emgss_real *x_next)
{
    const emgss_est *est = (const emgss_est *)user;
    return emgss_dyn_f_part((void *)&est->dyn, x, u, dt_s, first_state, x_next);
}

/* The joint model at load_kg: activation gains per channel and the joints' s5 and damping
 * (in emgss_real: init-time work, kept small for firmware). */
EMGSS_COLD static emgss_status load_model(const emgss_est_cfg *c, double load_kg,
                                          emgss_real gain[EMGSS_EST_MAX_CH],
                                          emgss_dyn_joint joints[EMGSS_EST_MAX_JOINTS])
{
    if (!isfinite(load_kg) || load_kg < 0.0) return EMGSS_EINVAL;
    const emgss_real L = (emgss_real)load_kg;
    for (unsigned ch = 0; ch < c->n_ch; ch++) {
        const emgss_real g = EMGSS_R(1.0) + c->act_gain_per_kg[ch] * L;
        if (!(emgss_isfinite(g) && g > 0)) return EMGSS_EINVAL;
        gain[ch] = g;
    }
    for (unsigned j = 0; j < c->n_joints; j++) {
        const emgss_real s5 = c->joints[j].s5 + c->s5_per_kg[j] * L;
        const emgss_real d = c->joints[j].damping_per_s + c->damping_per_kg[j] * L;
        if (!emgss_isfinite(s5) || !emgss_isfinite(d)) return EMGSS_EINVAL;
        joints[j].s5 = s5;
        joints[j].damping_per_s = d > 0 ? d : EMGSS_R(0.0);
    }
    return EMGSS_OK;
}

EMGSS_COLD emgss_status emgss_est_init(emgss_est *est, const emgss_est_cfg *c, emgss_real *buf, size_t buf_len)
{
    if (!est || !c) return EMGSS_EINVAL;
    emgss_status st = check_cfg(c);
    if (st != EMGSS_OK) return st;
    buf_layout L;
    layout_of(c, &L);
    if (L.total > 0 && (!buf || buf_len < L.total)) return EMGSS_ESIZE;
    memset(est, 0, sizeof *est);
    est->cfg = c;
    est->frame_len = frame_len_of(c);
    est->n_state = emgss_est_state_len(c);
    est->n_meas = emgss_est_meas_len(c);
    est->dt_s = (emgss_real)c->frame_s;   /* converted once: no double on the frame path */
    est->has_notch = (uint8_t)(c->input == EMGSS_EST_RAW && c->notch_hz > 0.0);
    st = compute_scales(c, c->load_kg, est->inv_scale);
    if (st != EMGSS_OK) return st;
    st = load_model(c, c->load_kg, est->act_gain, est->joints_at_load);
    if (st != EMGSS_OK) return st;

    emgss_dyn_cfg dc;
    memset(&dc, 0, sizeof dc);
    dc.n_joints = c->n_joints;
    dc.n_muscles = (uint8_t)c->n_ch;
    dc.n_pairs = c->n_pairs;
    dc.n_channels = (uint8_t)c->n_ch;
    dc.joints = est->joints_at_load;  /* the model borrows them: set_load rewrites them in place */
    dc.pairs = c->pairs;
    dc.channels = c->channels;
    dc.integrator = c->integrator;
    st = emgss_dyn_init(&est->dyn, &dc);
    if (st != EMGSS_OK) return st;

    if (c->input == EMGSS_EST_RAW) {
        uint16_t n_sec = 0;
        if (c->bp_order) {
            double hi = c->bp_hi_hz, lim = 0.45 * c->fs_hz;
            if (hi > lim) hi = lim;  /* the upper edge pulled below Nyquist (estimator.h) */
            st = emgss_butter_design(c->bp_order, EMGSS_BAND_PASS, c->bp_lo_hz, hi, c->fs_hz,
                                     est->bp_coef, EMGSS_ARRAY_LEN(est->bp_coef), &n_sec);
            if (st != EMGSS_OK) return st;
            emgss_sos_cfg sc = {est->bp_coef, n_sec, c->n_ch};
            st = emgss_sos_init(&est->bp, &sc, buf + L.bp, EMGSS_SOS_STATE_LEN(n_sec, c->n_ch));
            if (st != EMGSS_OK) return st;
        }
        if (c->notch_hz > 0.0) {
            st = emgss_notch_design(c->notch_hz, c->notch_q, c->fs_hz, est->notch_coef,
                                    EMGSS_ARRAY_LEN(est->notch_coef));
            if (st != EMGSS_OK) return st;
            emgss_sos_cfg sc = {est->notch_coef, 1, c->n_ch};
            st = emgss_sos_init(&est->notch, &sc, buf + L.notch, EMGSS_SOS_STATE_LEN(1, c->n_ch));
            if (st != EMGSS_OK) return st;
        }
        emgss_rms_cfg rc;
        emgss_rms_cfg_default(&rc);
        rc.n_ch = c->n_ch;
        rc.frame_len = est->frame_len;
        st = emgss_rms_init(&est->rms, &rc, buf + L.rms, EMGSS_RMS_STATE_LEN(c->n_ch));
        if (st != EMGSS_OK) return st;
        if (c->n_feat >= 2) {
            emgss_wc_cfg wcfg;
            emgss_wc_cfg_default(&wcfg, c->n_ch, (uint32_t)est->frame_len);
            wcfg.window_len = (uint32_t)wc_window_of(c, est->frame_len);
            st = emgss_wc_init(&est->wc, &wcfg, buf + L.wc, EMGSS_WC_BUF_LEN(c->n_ch, wcfg.window_len));
            if (st != EMGSS_OK) return st;
        }
        est->scratch = buf + L.scratch;
    }
    if (c->input != EMGSS_EST_ACTIVATION) {
        emgss_act_cfg ac;
        emgss_act_cfg_default(&ac);
        ac.n_ch = c->n_ch;
        ac.ref = NULL;
        ac.g1 = c->act_g1;
        ac.g2 = c->act_g2;
        ac.delay_samples = c->act_delay_frames;
        ac.shape = c->act_shape;
        st = emgss_act_init(&est->act, &ac, buf + L.act, EMGSS_ACT_STATE_LEN(c->n_ch, c->act_delay_frames));
        if (st != EMGSS_OK) return st;
    }
    est->ridge_span = ridge_span_of(c);
    est->ridge_hist = est->ridge_span ? buf + L.ridge : NULL;

    emgss_ukf_cfg uc;
    emgss_ukf_cfg_default(&uc);
    uc.n = est->n_state;
    uc.m = est->n_meas;
    uc.alpha = (emgss_real)c->ukf_alpha;
    uc.beta = (emgss_real)c->ukf_beta;
    uc.kappa = (emgss_real)c->ukf_kappa;
    uc.f = est_f;
    uc.h = est_h;
    uc.user = est;
    uc.sigma_mode = c->sigma_mode;
    /* measurement structure: each feature depends on its channel's joints' states only, the
     * ridge angle / velocity of joint j on th_j / thd_j */
    uint8_t f_last[EMGSS_UKF_MAX_N], h_last[EMGSS_UKF_MAX_M];
    emgss_dyn_f_last_state(&est->dyn, f_last);
    uc.f_last_state = f_last;
    uc.f_part = est_f_part;
    emgss_dyn_meas_last_state(&est->dyn, h_last);
    for (size_t j = 0; j < ridge_joints(c); j++) h_last[(size_t)c->n_ch * c->n_feat + j] = (uint8_t)(3 * j + 2);
    for (size_t j = 0; j < ridge_vel_joints(c); j++)
        h_last[(size_t)c->n_ch * c->n_feat + ridge_joints(c) + j] = (uint8_t)(3 * j + 1);
    uc.h_last_state = h_last;
    uc.h_part = est_h_part;
    st = emgss_ukf_init(&est->ukf, &uc, c->x0, c->P0);
    if (st != EMGSS_OK) return st;
    emgss_est_reset(est);
    return EMGSS_OK;
}

EMGSS_COLD void emgss_est_reset(emgss_est *est)
{
    const emgss_est_cfg *c = est->cfg;
    if (c->input == EMGSS_EST_RAW) {
        if (c->bp_order) emgss_sos_reset(&est->bp);
        if (est->has_notch) emgss_sos_reset(&est->notch);
        emgss_rms_reset(&est->rms);
        if (c->n_feat >= 2) emgss_wc_reset(&est->wc);
    }
    if (c->input != EMGSS_EST_ACTIVATION) emgss_act_reset(&est->act);
    emgss_ukf_reset(&est->ukf);
    if (est->ridge_hist) memset(est->ridge_hist, 0, est->ridge_span * c->n_ch * c->n_feat * sizeof *est->ridge_hist);
    est->ridge_pos = est->ridge_filled = 0;
    est->ridge_clean = 0;
    for (unsigned ch = 0; ch < EMGSS_EST_MAX_CH; ch++) {
        est->mav_acc[ch] = 0;
        est->a_prev[ch] = ch < c->n_ch ? c->act_rest[ch] * est->act_gain[ch] : 0;
        est->sat_count[ch] = 0;
        est->hold[ch] = 0;
    }
    est->nonfinite_mask = 0;
    est->pos = 0;
    est->frame = 0;
    est->fail_run = 0;
}

emgss_status emgss_est_set_state(emgss_est *est, const emgss_real *x, const emgss_real *P)
{
    return emgss_ukf_set_state(&est->ukf, x ? x : est->cfg->x0, P ? P : est->cfg->P0);
}

EMGSS_COLD emgss_status emgss_est_set_load(emgss_est *est, double load_kg)
{
    emgss_real inv[EMGSS_EST_MAX_CH][EMGSS_EST_NF], gain[EMGSS_EST_MAX_CH];
    emgss_dyn_joint joints[EMGSS_EST_MAX_JOINTS];
    emgss_status st = compute_scales(est->cfg, load_kg, inv);
    if (st == EMGSS_OK) st = load_model(est->cfg, load_kg, gain, joints);
    if (st != EMGSS_OK) return st;
    memcpy(est->inv_scale, inv, sizeof inv);
    memcpy(est->act_gain, gain, sizeof gain);
    memcpy(est->joints_at_load, joints, est->cfg->n_joints * sizeof *joints);
    return EMGSS_OK;
}

size_t emgss_est_rows_for(const emgss_est *est, size_t n_rows)
{
    return (est->pos + n_rows) / est->frame_len;
}

static emgss_real clip01(emgss_real v) { return v < 0 ? EMGSS_R(0.0) : (v > 1 ? EMGSS_R(1.0) : v); }

/* Limits: the angle is held inside [min, max]; only the outward velocity and acceleration are
 * removed, so the state leaves the limit as soon as the dynamics pull it back. */
static int apply_limits(emgss_est *est)
{
    const emgss_est_cfg *c = est->cfg;
    emgss_real x[EMGSS_UKF_MAX_N];
    int hit = 0;
    memcpy(x, est->ukf.x, est->n_state * sizeof *x);
    for (unsigned j = 0; j < c->n_joints; j++) {
        emgss_real *acc = &x[3 * j], *vel = &x[3 * j + 1], *th = &x[3 * j + 2];
        if (*th < c->theta_min_rad[j]) {
            *th = c->theta_min_rad[j];
            if (*vel < 0) *vel = 0;
            if (*acc < 0) *acc = 0;
            hit = 1;
        } else if (*th > c->theta_max_rad[j]) {
            *th = c->theta_max_rad[j];
            if (*vel > 0) *vel = 0;
            if (*acc > 0) *acc = 0;
            hit = 1;
        }
    }
    if (hit) (void)emgss_ukf_set_state(&est->ukf, x, NULL);
    return hit;
}

/* One read-out: w[0] + sum over lags and features of w[1 + l nf + i] hist(l)[i]. */
static emgss_real ridge_dot(const emgss_est *est, const emgss_real *w, size_t newest, size_t nf, size_t step)
{
    emgss_real acc = w[0];
    for (size_t l = 0; l < est->cfg->ridge.n_lags; l++) {
        size_t slot = (newest + est->ridge_span - l * step) % est->ridge_span;
        const emgss_real *r = est->ridge_hist + slot * nf, *wl = w + 1 + l * nf;
        for (size_t i = 0; i < nf; i++) acc += wl[i] * r[i];
    }
    return acc;
}

/* The quadratic part of an angle read-out: sum of wq[l nf + i] hist(l)[i]^2 over the
 * ridge_n_quad most recent lags. */
static emgss_real ridge_quad(const emgss_est *est, const emgss_real *wq, size_t newest, size_t nf, size_t step)
{
    emgss_real acc = EMGSS_R(0.0);
    for (size_t l = 0; l < est->cfg->ridge.n_quad; l++) {
        size_t slot = (newest + est->ridge_span - l * step) % est->ridge_span;
        const emgss_real *r = est->ridge_hist + slot * nf, *wl = wq + l * nf;
        for (size_t i = 0; i < nf; i++) acc += wl[i] * r[i] * r[i];
    }
    return acc;
}

/* ridge_pad: the first frame after init or reset fills every other slot of the history with
 * its log-features (once: span n_f copies) and counts the history as clean, so the read-outs
 * run from this frame (end_of_frame still clears ridge_clean when a channel is out). */
EMGSS_COLD static void ridge_pad_history(emgss_est *est, const emgss_real *row, size_t nf)
{
    for (size_t s = 0; s < est->ridge_span; s++)
        if (s != est->ridge_pos) memcpy(est->ridge_hist + s * nf, row, nf * sizeof *row);
    est->ridge_clean = est->ridge_span - 1u;
}

/* The ridge sensor: push this frame's log-features and evaluate theta_j (and thd_j when
 * ridge_vel is on, into vel[]). Returns 0 when the history is not full yet (nothing
 * computed), 1 when the read-outs were computed from real frames, 2 when from a history that
 * still holds the ridge_pad fill. */
static int ridge_step(emgss_est *est, const emgss_real *feat, emgss_real *th, emgss_real *vel)
{
    const emgss_est_cfg *c = est->cfg;
    const size_t nf = (size_t)c->n_ch * c->n_feat, step = c->ridge.lag_step ? c->ridge.lag_step : 1u;
    emgss_real *row = est->ridge_hist + est->ridge_pos * nf;
    for (size_t i = 0; i < nf; i++) row[i] = emgss_log(feat[i] > RIDGE_FLOOR ? feat[i] : RIDGE_FLOOR);
    if (est->ridge_filled == 0 && c->ridge.pad) ridge_pad_history(est, row, nf);
    if (est->ridge_filled < est->ridge_span) est->ridge_filled++;
    size_t newest = est->ridge_pos;
    est->ridge_pos = (est->ridge_pos + 1u) % est->ridge_span;
    const int real = est->ridge_filled >= est->ridge_span;
    if (!real && !c->ridge.pad) return 0;
    for (unsigned j = 0; j < c->n_joints; j++) {
        th[j] = ridge_dot(est, c->ridge.w[j], newest, nf, step);
        if (c->ridge.n_quad) th[j] += ridge_quad(est, c->ridge.wq[j], newest, nf, step);
        vel[j] = c->ridge.vel ? ridge_dot(est, c->ridge.wv[j], newest, nf, step) : EMGSS_R(0.0);
    }
    return real ? 1 : 2;
}

/* The read-outs' innovation gate: after the predict, joint j's angle read-out z[M + j] is
 * compared with the prior angle; beyond ridge_gate standard deviations of the innovation
 * (prior variance plus the read-out's R entry) both of the joint's read-outs leave this
 * frame's update. Returns the number of joints whose read-outs are still present. */
static unsigned gate_ridge(const emgss_est *est, const emgss_real *z, uint8_t *present)
{
    unsigned kept = 0;
    const emgss_est_cfg *c = est->cfg;
    const size_t base = (size_t)c->n_ch * c->n_feat, nr = ridge_joints(c), m = est->n_meas, n = est->n_state;
    const emgss_real g2 = c->ridge.gate * c->ridge.gate;
    for (size_t j = 0; j < nr; j++) {
        if (!present[base + j]) continue;
        const emgss_real nu = z[base + j] - est->ukf.x[3 * j + 2];
        const emgss_real s = est->ukf.P[(3 * j + 2) * n + 3 * j + 2] + c->R[(base + j) * m + base + j];
        if (nu * nu > g2 * s) {
            present[base + j] = 0;
            if (ridge_vel_joints(c)) present[base + nr + j] = 0;
        } else {
            kept++;
        }
    }
    return kept;
}

/* Everything that happens once per frame, given the frame's raw features. */
static void end_of_frame(emgss_est *est, const emgss_real *rms, const emgss_real *wc,
                         const emgss_real *env, uint32_t flat, uint32_t sat, uint32_t nonfinite,
                         emgss_est_out *o)
{
    const emgss_est_cfg *c = est->cfg;
    const unsigned n_ch = c->n_ch;
    emgss_real e[EMGSS_EST_MAX_CH] = {0}, a[EMGSS_EST_MAX_CH] = {0}, z[EMGSS_UKF_MAX_M] = {0};
    emgss_real ridge_out[EMGSS_EST_MAX_JOINTS] = {0}, ridge_vout[EMGSS_EST_MAX_JOINTS] = {0};
    uint8_t present[EMGSS_UKF_MAX_M];
    uint32_t in_use = 0;
    uint16_t flags = 0;
    for (unsigned ch = 0; ch < n_ch; ch++) {
        const uint32_t bit = 1u << ch;
        if ((flat | sat | nonfinite) & bit) est->hold[ch] = (uint16_t)(c->fault_hold_frames + 1u);
        if (est->hold[ch]) est->hold[ch]--;
        if (!((flat | sat | nonfinite) & bit) && est->hold[ch] == 0) in_use |= bit;
        if (c->input == EMGSS_EST_RAW) {
            z[ch * c->n_feat] = rms[ch] * est->inv_scale[ch][EMGSS_EST_F_RMS];
            if (c->n_feat > 1) z[ch * c->n_feat + 1] = wc[ch] * est->inv_scale[ch][EMGSS_EST_F_WC];
            e[ch] = env[ch] * est->inv_scale[ch][EMGSS_EST_F_MAV];
        } else {
            z[ch] = env[ch] * est->inv_scale[ch][EMGSS_EST_F_RMS];
            e[ch] = env[ch] * est->inv_scale[ch][EMGSS_EST_F_MAV];
        }
        for (unsigned f = 0; f < c->n_feat; f++) present[ch * c->n_feat + f] = (uint8_t)((in_use & bit) != 0);
    }
    if (c->input == EMGSS_EST_ACTIVATION) {
        for (unsigned ch = 0; ch < n_ch; ch++) a[ch] = clip01(e[ch]);
    } else {
        emgss_act_process(&est->act, e, a, NULL, 1);
    }
    for (unsigned ch = 0; ch < n_ch; ch++) {
        if (!(in_use & (1u << ch))) a[ch] = c->act_rest[ch];
        a[ch] = clip01(a[ch]);
    }
    if (est->ridge_span) {
        emgss_real th[EMGSS_EST_MAX_JOINTS] = {0}, vel[EMGSS_EST_MAX_JOINTS] = {0};
        int valid = ridge_step(est, z, th, vel);
        /* a read-out that is not finite (absurd weights or features) is neither reported nor
         * fused (fuzz finding F3) */
        for (unsigned j = 0; j < c->n_joints && valid; j++)
            if (!emgss_isfinite(th[j]) || !emgss_isfinite(vel[j])) valid = 0;
        /* fused only when every channel is in use and has been for the whole history, so no
         * fault-time feature (sanitised to 0) is in the read-out */
        const uint32_t all = (n_ch >= 32u) ? 0xFFFFFFFFu : ((1u << n_ch) - 1u);
        if (in_use != all) est->ridge_clean = 0;
        else if (est->ridge_clean < est->ridge_span) est->ridge_clean++;
        int ok = valid && in_use == all && est->ridge_clean >= est->ridge_span;
        if (valid == 1) {
            flags |= EMGSS_EST_FLAG_RIDGE_VALID;
            memcpy(ridge_out, th, c->n_joints * sizeof *th);
            memcpy(ridge_vout, vel, c->n_joints * sizeof *vel);
        }
        const size_t base = (size_t)n_ch * c->n_feat, nr = ridge_joints(c);
        for (unsigned j = 0; j < c->n_joints; j++) {
            z[base + j] = ok ? th[j] : EMGSS_R(0.0);
            present[base + j] = (uint8_t)ok;
        }
        for (unsigned j = 0; j < ridge_vel_joints(c); j++) {
            z[base + nr + j] = ok ? vel[j] : EMGSS_R(0.0);
            present[base + nr + j] = (uint8_t)ok;
        }
        if (ok && !c->open_loop) flags |= EMGSS_EST_FLAG_RIDGE_USED;
    }
    emgss_status st = emgss_ukf_predict(&est->ukf, est->a_prev, c->Q, est->dt_s);
    int failed = 0;
    if (st != EMGSS_OK) { flags |= EMGSS_EST_FLAG_PREDICT_FAILED; failed = 1; }
    /* RIDGE_USED only while some joint's read-outs pass the gate */
    if (c->ridge.gate > 0 && est->ridge_span && gate_ridge(est, z, present) == 0) flags &= (uint16_t)~EMGSS_EST_FLAG_RIDGE_USED;
    if (!c->open_loop) {
        st = emgss_ukf_update_masked(&est->ukf, z, c->R, EMGSS_UKF_R_FULL, present);
        if (st != EMGSS_OK) { flags |= EMGSS_EST_FLAG_UPDATE_FAILED; failed = 1; }
    }
    if (failed) {
        if (++est->fail_run >= FAIL_RESET_RUN) {
            if (emgss_ukf_set_state(&est->ukf, NULL, c->P0) == EMGSS_OK) flags |= EMGSS_EST_FLAG_COV_RESET;
            est->fail_run = 0;
        }
    } else {
        est->fail_run = 0;
    }
    if (apply_limits(est)) flags |= EMGSS_EST_FLAG_LIMITED;
    for (unsigned ch = 0; ch < n_ch; ch++) est->a_prev[ch] = a[ch] * est->act_gain[ch]; /* the model's input */

    memset(o, 0, sizeof *o);
    o->frame = est->frame++;
    const size_t n = est->n_state;
    for (unsigned j = 0; j < c->n_joints; j++) {
        o->acc_rad_s2[j] = est->ukf.x[3 * j];
        o->vel_rad_s[j] = est->ukf.x[3 * j + 1];
        o->angle_rad[j] = est->ukf.x[3 * j + 2];
        o->acc_var[j] = est->ukf.P[(3 * j) * n + 3 * j];
        o->vel_var[j] = est->ukf.P[(3 * j + 1) * n + 3 * j + 1];
        o->angle_var[j] = est->ukf.P[(3 * j + 2) * n + 3 * j + 2];
    }
    memcpy(o->ridge_angle_rad, ridge_out, sizeof ridge_out);
    memcpy(o->ridge_vel_rad_s, ridge_vout, sizeof ridge_vout);
    o->nis = (flags & EMGSS_EST_FLAG_UPDATE_FAILED) || c->open_loop ? EMGSS_R(0.0) : est->ukf.nis;
    o->ch_in_use = in_use;
    o->ch_flat = flat;
    o->ch_saturated = sat;
    o->ch_nonfinite = nonfinite;
    o->flags = flags;
}

static void process_frame_rows(emgss_est *est, const emgss_real *in, size_t n_rows,
                               emgss_est_out *out, size_t out_cap, size_t *n_out)
{
    const emgss_est_cfg *c = est->cfg;
    for (size_t r = 0; r < n_rows; r++) {
        emgss_real env[EMGSS_EST_MAX_CH] = {0};
        uint32_t nonfinite = 0;
        for (unsigned ch = 0; ch < c->n_ch; ch++) {
            emgss_real v = in[r * c->n_ch + ch];
            if (!emgss_isfinite(v)) { nonfinite |= 1u << ch; v = 0; }
            env[ch] = v < 0 ? -v : v;
        }
        emgss_est_out tmp, *o = &tmp;
        if (*n_out < out_cap) o = &out[*n_out];
        else memset(&tmp, 0, sizeof tmp);
        end_of_frame(est, env, env, env, 0, 0, nonfinite, o);
        if (*n_out < out_cap) (*n_out)++;
    }
}

/* The RAW front end: sanitise, filter, accumulate, and at each frame's end either run the
 * model (out != NULL) or hand back the raw features (feat != NULL). */
static size_t frontend(emgss_est *est, const emgss_real *in, size_t n_rows, emgss_est_out *out,
                       emgss_est_feat *feat, size_t out_cap)
{
    const emgss_est_cfg *c = est->cfg;
    const unsigned n_ch = c->n_ch;
    size_t n_out = 0;
    while (n_rows > 0) {
        /* a chunk up to the end of the pending frame: sanitise, filter, accumulate */
        size_t chunk = est->frame_len - est->pos;
        if (chunk > n_rows) chunk = n_rows;
        emgss_real *x = est->scratch;
        const size_t nv = chunk * n_ch;
        /* one finiteness test for the whole chunk (v - v is 0 for a finite v, NaN otherwise);
         * only a chunk with a non-finite sample is copied with those samples set to 0, and the
         * band-pass then reads that copy instead of the input */
        const emgss_real *src = in;
        emgss_real chk = EMGSS_R(0.0);
        for (size_t i = 0; i < nv; i++) chk += in[i] - in[i];
        if (!emgss_isfinite(chk)) {
            for (size_t i = 0; i < chunk; i++)
                for (unsigned ch = 0; ch < n_ch; ch++) {
                    emgss_real v = in[i * n_ch + ch];
                    if (!emgss_isfinite(v)) { est->nonfinite_mask |= 1u << ch; v = 0; }
                    x[i * n_ch + ch] = v;
                }
            src = x;
        }
        const emgss_real sat_abs = c->sat_abs;
        if (sat_abs > 0)
            for (size_t i = 0; i < chunk; i++)
                for (unsigned ch = 0; ch < n_ch; ch++)
                    est->sat_count[ch] = (uint16_t)(est->sat_count[ch] + (emgss_fabs(src[i * n_ch + ch]) >= sat_abs));
        if (c->bp_order) emgss_sos_process(&est->bp, src, x, chunk);
        else if (src != x) memcpy(x, src, nv * sizeof *x);
        if (est->has_notch) emgss_sos_process(&est->notch, x, x, chunk);
        for (size_t i = 0; i < chunk; i++)
            for (unsigned ch = 0; ch < n_ch; ch++) est->mav_acc[ch] += emgss_fabs(x[i * n_ch + ch]);
        emgss_real rms[EMGSS_EST_MAX_CH] = {0}, wc[EMGSS_EST_MAX_CH] = {0};
        size_t got = emgss_rms_process(&est->rms, x, chunk, rms, 1);
        if (c->n_feat >= 2) (void)emgss_wc_process(&est->wc, x, chunk, wc, 1);
        else for (unsigned ch = 0; ch < n_ch; ch++) wc[ch] = 0;
        est->pos += chunk;
        in += chunk * n_ch;
        n_rows -= chunk;
        if (!got) continue;
        emgss_real mav[EMGSS_EST_MAX_CH];
        uint32_t flat = 0, sat = 0;
        for (unsigned ch = 0; ch < n_ch; ch++) {
            mav[ch] = est->mav_acc[ch] / (emgss_real)est->frame_len;
            est->mav_acc[ch] = 0;
            if (c->flat_rms > 0 && rms[ch] < c->flat_rms) flat |= 1u << ch;
            if (c->sat_abs > 0 && est->sat_count[ch] * SAT_FRACTION_DEN >= est->frame_len * SAT_FRACTION_NUM)
                sat |= 1u << ch;
            est->sat_count[ch] = 0;
        }
        if (out) {
            emgss_est_out tmp, *o = &tmp;
            if (n_out < out_cap) o = &out[n_out];
            else memset(&tmp, 0, sizeof tmp);
            end_of_frame(est, rms, wc, mav, flat, sat, est->nonfinite_mask, o);
        } else if (n_out < out_cap) {
            emgss_est_feat *fr = &feat[n_out];
            memcpy(fr->rms, rms, n_ch * sizeof *rms);
            memcpy(fr->wc, wc, n_ch * sizeof *wc);
            memcpy(fr->mav, mav, n_ch * sizeof *mav);
            fr->flat = flat;
            fr->saturated = sat;
            fr->nonfinite = est->nonfinite_mask;
            est->frame++;
        }
        if (n_out < out_cap) n_out++;
        est->nonfinite_mask = 0;
        est->pos = 0;
    }
    return n_out;
}

size_t emgss_est_process(emgss_est *est, const emgss_real *in, size_t n_rows, emgss_est_out *out,
                         size_t out_cap)
{
    size_t n_out = 0;
    EMGSS_ASSERT(out_cap >= emgss_est_rows_for(est, n_rows));
    if (est->cfg->input != EMGSS_EST_RAW) {
        process_frame_rows(est, in, n_rows, out, out_cap, &n_out);
        return n_out;
    }
    return frontend(est, in, n_rows, out, NULL, out_cap);
}

size_t emgss_est_features(emgss_est *est, const emgss_real *in, size_t n_rows, emgss_est_feat *feat,
                          size_t out_cap)
{
    EMGSS_ASSERT(est->cfg->input == EMGSS_EST_RAW);
    EMGSS_ASSERT(out_cap >= emgss_est_rows_for(est, n_rows));
    return frontend(est, in, n_rows, NULL, feat, out_cap);
}
