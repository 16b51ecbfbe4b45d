/* SPDX-License-Identifier: MIT */
/* estimator.c: raw sEMG to joint angles, frame by frame (see estimator.h). */
#include "emgss/estimator.h"

#include <string.h>

#include "emgss/irl.h"
#include "internal/check.h"
#include "internal/linalg.h"
#include "internal/math.h"
#include "internal/attr.h"
#include "internal/est_layout.h"

/* Fraction of a frame's samples at or beyond sat_abs that marks the frame saturated. */
#define SAT_FRACTION_NUM 1u
#define SAT_FRACTION_DEN 8u
/* Consecutive refused UKF steps after which P is reset to P0. */
#define FAIL_RESET_RUN 3u
/* 1 when the build has room for a kernel read-out (kread.h): at capacity 0 (a firmware built
 * for a model without one, the header's _CAPS) no kread code is linked, and a cfg with one is
 * refused as emgss_kread_check refuses it there (field kread.n_k). */
#define EST_KREAD (EMGSS_KREAD_MAX_K > 0 && EMGSS_KREAD_MAX_DIM > 0)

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
        if (c->n_pairs < EMGSS_EST_MAX_PAIRS) {
            emgss_dyn_pair *p = &c->pairs[c->n_pairs++];
            memset(p, 0, sizeof *p);
            p->muscle = (uint8_t)ch;
            p->joint = dc->joint[0];
        }
    }
    /* The matrices are n x n and m x m inside arrays of capacity MAX_N^2 and MAX_M^2: a
     * dimension beyond the capacity leaves them zero (the flat index i n + i would run past
     * the array into the next one), and emgss_est_cfg_check refuses such a cfg by name. */
    if (n <= EMGSS_UKF_MAX_N)
        for (size_t i = 0; i < n; i++) {
            c->Q[i * n + i] = (i % 3 == 0) ? EMGSS_R(1.0) : (i % 3 == 1 ? EMGSS_R(1e-2) : EMGSS_R(1e-4));
            c->P0[i * n + i] = (i % 3 == 0) ? EMGSS_R(1.0) : EMGSS_R(0.1);
        }
    const size_t m = emgss_est_meas_len(c);
    if (m <= EMGSS_UKF_MAX_M)
        for (size_t i = 0; i < m; i++) c->R[i * m + i] = EMGSS_R(0.01);
    for (unsigned j = 0; j < n_joints && j < EMGSS_EST_MAX_JOINTS; j++) {
        c->theta_min_rad[j] = EMGSS_R(-3.14159265);
        c->theta_max_rad[j] = EMGSS_R(3.14159265);
    }
}


/* ---- the WC feature (wavelet.h): W = wc_window, or the frame as the paper does ---- */
static size_t wc_window_of(const emgss_est_cfg *c, size_t frame_len)
{
    return c->wc_window ? c->wc_window : frame_len;
}

static size_t frame_len_of(const emgss_est_cfg *c);

/* The WC object's cfg for n_ch channels (the estimator's, or one for the design) */
static void wc_cfg_of(const emgss_est_cfg *c, uint16_t n_ch, emgss_wc_cfg *wcfg)
{
    const size_t fl = frame_len_of(c);
    emgss_wc_cfg_default(wcfg, n_ch, (uint32_t)fl);
    wcfg->window_len = (uint32_t)wc_window_of(c, fl);
}

static emgss_status check_structure(const emgss_est_cfg *c, emgss_est_cfg_error *err);

/* ---- layout of the caller buffer ---- */
typedef struct buf_layout {
    size_t bp, notch, rms, wc, act, ridge, kread, scratch, total;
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

/* 1 when the WC window is the frame (the paper's and calibration's default): the WC ring then
 * holds exactly the pending frame's samples, and the front end filters them straight into it
 * (emgss_wc_frame_ring) instead of into a scratch frame of its own. */
static int wc_shares_frame(const emgss_est_cfg *c)
{
    return c->input == EMGSS_EST_RAW && c->n_feat >= 2 && wc_window_of(c, frame_len_of(c)) == frame_len_of(c);
}

/* The WC object's part of the buffer: its window ring alone when it takes the exported
 * matrix (a build without the design code), else room to build the matrix. */
static size_t wc_buf_len_of(const emgss_est_cfg *c, int design)
{
    const size_t w = wc_window_of(c, frame_len_of(c));
    return !design && c->wc_table_len ? (size_t)c->n_ch * w : EMGSS_WC_BUF_LEN(c->n_ch, w);
}

/* design: the layout of a build with (1) or without (0) the design code */
static void layout_of(const emgss_est_cfg *c, buf_layout *L, int design)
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
        o += c->n_feat >= 2 ? wc_buf_len_of(c, design) : 0u;
        L->scratch = o;
        /* the frame of filtered samples: in the WC ring itself when the window is the frame */
        if (!wc_shares_frame(c)) o += frame_len_of(c) * n_ch;
    }
    L->act = o;
    if (c->input != EMGSS_EST_ACTIVATION) o += EMGSS_ACT_STATE_LEN(n_ch, c->act_delay_frames);
    L->ridge = o;
    o += emgss_ridge_buf_len(&c->ridge, c->n_joints, n_ch * c->n_feat);
    L->kread = o;
    o += EST_KREAD && c->ridge.n_lags ? emgss_kread_buf_len(&c->kread, n_ch * c->n_feat) : 0u;
    L->total = o;
}

static size_t buf_len_for(const emgss_est_cfg *cfg, int design)
{
    /* validate first: the layout converts fs_hz * frame_s to a size (fuzz finding F1) */
    if (!cfg || check_structure(cfg, NULL) != EMGSS_OK) return 0;
    buf_layout L;
    layout_of(cfg, &L, design);
    return L.total;
}

size_t emgss_est_buf_len(const emgss_est_cfg *cfg) { return buf_len_for(cfg, EMGSS_FILTER_DESIGN); }

size_t emgss__est_buf_len_no_design(const emgss_est_cfg *cfg) { return buf_len_for(cfg, 0); }

size_t emgss_est_frame_len(const emgss_est_cfg *cfg)
{
    if (!cfg || check_structure(cfg, NULL) != EMGSS_OK) return 0;
    return frame_len_of(cfg);
}

/* Scale factors 1/ref or 1/psi(load) (irl.c's emgss_irl_scale) per channel and feature; on
 * failure *bad_ch / *bad_f say which. */
EMGSS_COLD static emgss_status compute_scales(const emgss_est_cfg *c, double load_kg,
                                   emgss_real inv[EMGSS_EST_MAX_CH][EMGSS_EST_NF],
                                   unsigned *bad_ch, unsigned *bad_f)
{
    if (!isfinite(load_kg) || load_kg < 0.0) return EMGSS_EINVAL;
    for (unsigned ch = 0; ch < c->n_ch; ch++)
        for (unsigned f = 0; f < EMGSS_EST_NF; f++) {
            emgss_status st = EMGSS_OK;
            if (c->irl_enabled) {
                st = emgss_irl_scale(c->irl_lambda[ch][f], load_kg, &inv[ch][f]);
            } else {
                const double s = (double)c->feat_ref[ch][f];
                if (isfinite(s) && s > 0.0) inv[ch][f] = (emgss_real)(1.0 / s);
                else st = EMGSS_EINVAL;
            }
            if (st != EMGSS_OK) {
                *bad_ch = ch;
                *bad_f = f;
                return st;
            }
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

/* The sub-modules' cfgs, built once for both validation and init. */
static void dyn_cfg_of(const emgss_est_cfg *c, const emgss_dyn_joint *joints, emgss_dyn_cfg *dc)
{
    memset(dc, 0, sizeof *dc);
    dc->n_joints = c->n_joints;
    dc->n_muscles = (uint8_t)c->n_ch;
    dc->n_pairs = c->n_pairs;
    dc->n_channels = (uint8_t)c->n_ch;
    dc->joints = joints;
    dc->pairs = c->pairs;
    dc->channels = c->channels;
    dc->integrator = c->integrator;
}

static void act_cfg_of(const emgss_est_cfg *c, emgss_act_cfg *ac)
{
    emgss_act_cfg_default(ac);
    ac->n_ch = c->n_ch;
    ac->ref = NULL;
    ac->g1 = c->act_g1;
    ac->g2 = c->act_g2;
    ac->delay_samples = c->act_delay_frames;
    ac->shape = c->act_shape;
}

/* est NULL: for validation only (user NULL, no structure tables). */
static void ukf_cfg_of(const emgss_est_cfg *c, emgss_est *est, emgss_ukf_cfg *uc)
{
    emgss_ukf_cfg_default(uc);
    uc->n = emgss_est_state_len(c);
    uc->m = emgss_est_meas_len(c);
    uc->alpha = (emgss_real)c->ukf_alpha;
    uc->beta = (emgss_real)c->ukf_beta;
    uc->kappa = (emgss_real)c->ukf_kappa;
    uc->f = est_f;
    uc->h = est_h;
    uc->user = est;
    uc->sigma_mode = c->sigma_mode;
}

/* ---- validation (emgss_est_cfg_check): each refusal names its field ---- */
/* The messages: in a build with EMGSS_FULL_CFG_CHECK OFF (firmware) the status and the field
 * name say what is wrong, and no message string is compiled in (about 1.5 KB of flash). */
#if EMGSS_FULL_CFG_CHECK
#define bad(err, st, field, index, col, msg) refuse(err, st, field, index, col, msg)
#define bad1(err, st, field, msg) refuse1(err, st, field, msg)
#else
#define bad(err, st, field, index, col, msg) refuse(err, st, field, index, col, "")
#define bad1(err, st, field, msg) refuse1(err, st, field, "")
#endif
EMGSS_COLD EMGSS_NOINLINE static emgss_status refuse(emgss_est_cfg_error *err, emgss_status st, const char *field, int index, int col,
                           const char *msg)
{
    if (err) {
        err->status = st;
        err->field = field;
        err->index = index;
        err->col = col;
        err->msg = msg;
    }
    return st;
}

/* refuse without index and column (-1): most refusals; four arguments travel in registers, so
 * each call site is smaller (init's structure check has about 30 of them) */
EMGSS_COLD EMGSS_NOINLINE static emgss_status refuse1(emgss_est_cfg_error *err, emgss_status st, const char *field, const char *msg)
{
    return refuse(err, st, field, -1, -1, msg);
}

/* The RAW fields that are values, not sizes: the band edges (part 0), the notch and health
 * thresholds (part 1). The full check runs them inside check_raw, in the field order; a
 * firmware build without it (EMGSS_FULL_CFG_CHECK OFF: init trusts the seal for values) leaves
 * them out of the structure check, and emgss_est_cfg_check runs them after it (the full check
 * is the same set; 0.7 KB less at init: soft-double compares). */
EMGSS_COLD static emgss_status check_raw_values(const emgss_est_cfg *c, emgss_est_cfg_error *err, int part)
{
    if (part == 0 && c->bp_order) {
        const double hi = c->bp_hi_hz < 0.45 * c->fs_hz ? c->bp_hi_hz : 0.45 * c->fs_hz;
        if (!(isfinite(c->bp_lo_hz) && c->bp_lo_hz > 0.0))
            return bad1(err, EMGSS_EINVAL, "bp_lo_hz", "not a finite frequency > 0");
        if (!(isfinite(c->bp_hi_hz) && hi > c->bp_lo_hz))
            return bad1(err, EMGSS_EINVAL, "bp_hi_hz", "not above bp_lo_hz (after the pull to 0.45 fs_hz)");
    }
    if (part == 0) return EMGSS_OK;
    if (c->notch_hz < 0.0 || !isfinite(c->notch_hz)) return bad1(err, EMGSS_EINVAL, "notch_hz", "negative or not finite");
    if (c->notch_hz > 0.0 && !(c->notch_hz < c->fs_hz / 2))
        return bad1(err, EMGSS_EINVAL, "notch_hz", "not below fs_hz / 2");
    if (c->notch_hz > 0.0 && !(c->notch_q > 0.0 && isfinite(c->notch_q)))
        return bad1(err, EMGSS_EINVAL, "notch_q", "not a finite value > 0");
    if (!(c->flat_rms >= 0)) return bad1(err, EMGSS_EINVAL, "flat_rms", "negative or NaN");
    if (!(c->sat_abs >= 0)) return bad1(err, EMGSS_EINVAL, "sat_abs", "negative or NaN");
    return EMGSS_OK;
}

/* RAW input: sampling, frame, filters, features, health. */
EMGSS_COLD static emgss_status check_raw(const emgss_est_cfg *c, emgss_est_cfg_error *err)
{
    emgss_status st = EMGSS_OK;   /* stays OK: the value parts return on refusal */
    if (!(c->fs_hz >= 500.0 && c->fs_hz <= 4000.0)) return bad1(err, EMGSS_EINVAL, "fs_hz", "not in 500..4000 Hz");
    double fl = c->fs_hz * c->frame_s;
    if (fl < 2.0 || emgss_fabs((emgss_real)(fl - (double)(size_t)(fl + 0.5))) > EMGSS_R(1e-6))
        return bad1(err, EMGSS_EINVAL, "frame_s", "fs_hz frame_s is not an integer >= 2");
    if (c->n_feat < 1 || c->n_feat > 2) return bad1(err, EMGSS_EINVAL, "n_feat", "not 1 or 2");
    if (c->bp_order > EMGSS_BUTTER_MAX_ORDER) return bad1(err, EMGSS_EINVAL, "bp_order", "above 8");
#if EMGSS_FULL_CFG_CHECK
    if ((st = check_raw_values(c, err, 0)) != EMGSS_OK) return st;
#endif
    if (c->bp_n_sec && c->bp_n_sec != EMGSS_BUTTER_N_SEC(c->bp_order, EMGSS_BAND_PASS))
        return bad1(err, EMGSS_EINVAL, "bp_n_sec", "not 0 or the sections of bp_order (EMGSS_BUTTER_N_SEC)");
    if (c->notch_designed > 1 || (c->notch_designed && !(c->notch_hz > 0.0)))
        return bad1(err, EMGSS_EINVAL, "notch_designed", "not 0 or 1 (1 needs notch_hz > 0)");
#if !EMGSS_FILTER_DESIGN
    if ((c->bp_order && !c->bp_n_sec) || (c->notch_hz > 0.0 && !c->notch_designed))
        return bad1(err, EMGSS_EINVAL, "bp_n_sec",
                   "filters not designed and this build has no design code (EMGSS_FILTER_DESIGN OFF): "
                   "export the model with emgss export-c");
    if (c->n_feat >= 2 && !c->wc_table_len)
        return bad1(err, EMGSS_EINVAL, "wc_table_len",
                   "no WC matrix and this build has no design code (EMGSS_FILTER_DESIGN OFF): "
                   "export the model with emgss export-c");
#endif
#if EMGSS_FULL_CFG_CHECK
    if ((st = check_raw_values(c, err, 1)) != EMGSS_OK) return st;
#endif
    if (c->wc_window > 65536u) return bad1(err, EMGSS_EINVAL, "wc_window", "above 65536");
    if (c->fault_hold_frames > 60000u) return bad1(err, EMGSS_EINVAL, "fault_hold_frames", "above 60000");
    return st;
}

/* A symmetric matrix A (n x n, row-major) of the cfg: finite, exactly symmetric, diagonal
 * >= 0, and positive definite (pd) or semi-definite: Cholesky of A (+ 1e-6 max A_ii I for
 * semi-definite) succeeds. */
/* Scratch for check_cov's factor (packed): n (n + 1)/2 elements for every checked n (n, m <=
 * the capacities). */
#define CHECK_SCRATCH_LEN EMGSS__PACKED_LEN(EMGSS_UKF_MAX_M > EMGSS_UKF_MAX_N ? EMGSS_UKF_MAX_M : EMGSS_UKF_MAX_N)

/* L: CHECK_SCRATCH_LEN elements of scratch (the caller's: emgss_est_init lends the object's
 * UKF storage, so that its path does not carry 1.6 KB of stack at m = 20). */
EMGSS_COLD static emgss_status check_cov(const emgss_real *A, size_t n, int pd, const char *name,
                                         emgss_est_cfg_error *err, emgss_real *L)
{
    emgss_real dmax = EMGSS_R(0.0);
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++)
            if (!emgss_isfinite(A[i * n + j])) return bad(err, EMGSS_ENUMERIC, name, (int)i, (int)j, "not finite");
    for (size_t i = 0; i < n; i++)
        for (size_t j = i + 1; j < n; j++)
            if (!(A[i * n + j] == A[j * n + i])) return bad(err, EMGSS_EINVAL, name, (int)i, (int)j, "not symmetric");
    for (size_t i = 0; i < n; i++) {
        const emgss_real d = A[i * n + i];
        if (pd ? !(d > 0) : !(d >= 0)) return bad(err, EMGSS_ENUMERIC, name, (int)i, (int)i, pd ? "diagonal <= 0" : "diagonal < 0");
        if (d > dmax) dmax = d;
    }
    const emgss_real eps = pd ? EMGSS_R(0.0) : EMGSS_R(1e-6) * dmax;
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j <= i; j++)
            L[emgss__row_off(j, n, EMGSS__PACKED) + i] = A[i * n + j] + (i == j ? eps : EMGSS_R(0.0));
    if (emgss__chol(L, n, EMGSS__PACKED, NULL) != EMGSS_OK)
        return bad1(err, EMGSS_ENUMERIC, name, pd ? "not positive definite" : "not positive semi-definite");
    return EMGSS_OK;
}

/* The UKF's matrices and numbers: Q (semi-definite), R and P0 (definite), x0, alpha/beta/kappa. */
EMGSS_COLD static emgss_status check_ukf(const emgss_est_cfg *c, emgss_est_cfg_error *err, emgss_real *L)
{
    const size_t n = emgss_est_state_len(c), m = emgss_est_meas_len(c);
    emgss_status st;
    for (size_t i = 0; i < n; i++)
        if (!emgss_isfinite(c->x0[i])) return bad(err, EMGSS_ENUMERIC, "x0", (int)i, -1, "not finite");
    if ((st = check_cov(c->Q, n, 0, "Q", err, L)) != EMGSS_OK) return st;
    /* R: only when updates run (open_loop = 1 never reads it: calibration's front end runs
     * such a cfg before it has an R) */
    if (!c->open_loop && (st = check_cov(c->R, m, 1, "R", err, L)) != EMGSS_OK) return st;
    if ((st = check_cov(c->P0, n, 1, "P0", err, L)) != EMGSS_OK) return st;
    emgss_ukf_cfg uc;
    ukf_cfg_of(c, NULL, &uc);
    if (emgss_ukf_cfg_check(&uc) != EMGSS_OK)
        return bad1(err, EMGSS_EINVAL, "ukf_alpha",
                   "ukf_alpha, ukf_beta, ukf_kappa or sigma_mode outside ukf.h's ranges");
    return EMGSS_OK;
}

/* The calibrated angle variance's terms (angle_var_of). */
EMGSS_COLD static emgss_status check_var(const emgss_est_cfg *c, emgss_est_cfg_error *err)
{
    for (unsigned j = 0; j < c->n_joints; j++) {
        if (!(c->var_scale[j] >= 0) || !emgss_isfinite(c->var_scale[j]))
            return bad(err, EMGSS_EINVAL, "var_scale", (int)j, -1, "negative or not finite");
        if (!(c->var_floor_rad2[j] >= 0) || !emgss_isfinite(c->var_floor_rad2[j]))
            return bad(err, EMGSS_EINVAL, "var_floor_rad2", (int)j, -1, "negative or not finite");
        if (!(c->var_cap_rad2[j] >= 0) || !emgss_isfinite(c->var_cap_rad2[j]))
            return bad(err, EMGSS_EINVAL, "var_cap_rad2", (int)j, -1, "negative or not finite");
    }
    if (!(c->unsure_sd_rad >= 0) || !emgss_isfinite(c->unsure_sd_rad))
        return bad1(err, EMGSS_EINVAL, "unsure_sd_rad", "negative or not finite");
    return EMGSS_OK;
}

/* Normalisation, load terms, activation, limits, channels. */
/* not inlined: its scales (per channel) would add to the frame above check_cov's */
EMGSS_COLD EMGSS_NOINLINE static emgss_status check_model(const emgss_est_cfg *c, emgss_est_cfg_error *err)
{
    emgss_status vst = check_var(c, err);
    if (vst != EMGSS_OK) return vst;
    for (unsigned j = 0; j < c->n_joints; j++) {
        if (!(c->theta_min_rad[j] < c->theta_max_rad[j]))
            return bad(err, EMGSS_EINVAL, "theta_max_rad", (int)j, -1, "not above theta_min_rad (or NaN)");
    }
    for (unsigned ch = 0; ch < c->n_ch; ch++) {
        if (c->channels[ch].n_feat != c->n_feat)
            return bad(err, EMGSS_EINVAL, "channels.n_feat", (int)ch, -1, "differs from n_feat");
        if (!(c->act_rest[ch] >= 0 && c->act_rest[ch] <= 1)) return bad(err, EMGSS_EINVAL, "act_rest", (int)ch, -1, "not in [0, 1]");
    }
    if (c->irl_enabled > 1) return bad1(err, EMGSS_EINVAL, "irl_enabled", "not 0 or 1");
    if (!isfinite(c->load_kg) || c->load_kg < 0.0) return bad1(err, EMGSS_EINVAL, "load_kg", "negative or not finite");
    emgss_real inv[EMGSS_EST_MAX_CH][EMGSS_EST_NF], gain[EMGSS_EST_MAX_CH];
    unsigned bc = 0, bf = 0;
    emgss_status st = compute_scales(c, c->load_kg, inv, &bc, &bf);
    if (st != EMGSS_OK)
        return bad(err, st, c->irl_enabled ? "irl_lambda" : "feat_ref", (int)bc, (int)bf,
                   c->irl_enabled ? "psi(load_kg) not finite and > 0" : "not finite and > 0");
    for (unsigned ch = 0; ch < c->n_ch; ch++)
        if (!emgss_isfinite(c->act_gain_per_kg[ch])) return bad(err, EMGSS_ENUMERIC, "act_gain_per_kg", (int)ch, -1, "not finite");
    for (unsigned j = 0; j < c->n_joints; j++) {
        if (!emgss_isfinite(c->s5_per_kg[j])) return bad(err, EMGSS_ENUMERIC, "s5_per_kg", (int)j, -1, "not finite");
        if (!emgss_isfinite(c->damping_per_kg[j])) return bad(err, EMGSS_ENUMERIC, "damping_per_kg", (int)j, -1, "not finite");
    }
    emgss_dyn_joint joints[EMGSS_EST_MAX_JOINTS];
    st = load_model(c, c->load_kg, gain, joints);
    if (st != EMGSS_OK) return bad1(err, st, "act_gain_per_kg", "1 + act_gain_per_kg load_kg <= 0, or a load term not finite");
    emgss_dyn_cfg dc;
    emgss_dyn_model dm;
    dyn_cfg_of(c, joints, &dc);
    st = emgss_dyn_init(&dm, &dc);
    if (st != EMGSS_OK)
        return bad1(err, st, "pairs", "the joint model (pairs, joints, channels) is refused by emgss_dyn_init (dynamics.h)");
    if (c->input != EMGSS_EST_ACTIVATION) {
        emgss_act_cfg ac;
        act_cfg_of(c, &ac);
        if (emgss_act_cfg_check(&ac) != EMGSS_OK)
            return bad1(err, EMGSS_EINVAL, "act_g1", "act_g1, act_g2, act_delay_frames or act_shape outside activation.h's ranges");
    }
    return EMGSS_OK;
}

/* Stage 1, the structure: the fields that size the buffer and the counts (emgss_est_buf_len
 * needs only this stage; the ridge weights' finiteness waits for stage 2). */
EMGSS_COLD EMGSS_NOINLINE static emgss_status check_structure(const emgss_est_cfg *c, emgss_est_cfg_error *err)
{
    (void)bad1(err, EMGSS_OK, NULL, "ok");
    if (!c) return bad1(err, EMGSS_EINVAL, "cfg", "NULL");
    if (c->version != EMGSS_EST_CFG_VERSION) return bad1(err, EMGSS_EINVAL, "version", "not EMGSS_EST_CFG_VERSION");
    if (c->input != EMGSS_EST_RAW && c->input != EMGSS_EST_ENVELOPE && c->input != EMGSS_EST_ACTIVATION)
        return bad1(err, EMGSS_EINVAL, "input", "not RAW, ENVELOPE or ACTIVATION");
    if (c->n_ch == 0 || c->n_ch > EMGSS_EST_MAX_CH) return bad1(err, EMGSS_EINVAL, "n_ch", "not in 1..EMGSS_EST_MAX_CH");
    if (!(c->frame_s >= 0.001 && c->frame_s <= 0.1)) return bad1(err, EMGSS_EINVAL, "frame_s", "not in 0.001..0.1 s");
    emgss_status st;
    if (c->input == EMGSS_EST_RAW) {
        if ((st = check_raw(c, err)) != EMGSS_OK) return st;
    } else if (c->n_feat != 1) {
        return bad1(err, EMGSS_EINVAL, "n_feat", "not 1 for ENVELOPE or ACTIVATION input");
    }
    if (c->wc_table_len > EMGSS_EST_WC_TABLE_MAX)
        return bad1(err, EMGSS_EINVAL, "wc_table_len", "above EMGSS_EST_WC_TABLE_MAX");
    if (c->n_joints == 0 || c->n_joints > EMGSS_EST_MAX_JOINTS)
        return bad1(err, EMGSS_EINVAL, "n_joints", "not in 1..EMGSS_EST_MAX_JOINTS");
    if (emgss_est_state_len(c) > EMGSS_UKF_MAX_N)
        return bad1(err, EMGSS_EINVAL, "n_joints", "3 n_joints exceeds EMGSS_UKF_MAX_N");
    if (c->n_pairs > EMGSS_EST_MAX_PAIRS)   /* the cfg holds no more (0: emgss_dyn_init, "pairs") */
        return bad1(err, EMGSS_EINVAL, "n_pairs", "more than EMGSS_EST_MAX_PAIRS");
    emgss_ridge_error re;
    if ((st = emgss_ridge_check(&c->ridge, c->n_joints, (size_t)c->n_ch * c->n_feat, &re)) == EMGSS_EINVAL)
        return bad(err, st, re.field, re.index, re.entry, "outside ridge.h's ranges");
#if EST_KREAD
    emgss_kread_error ke;
    if ((st = emgss_kread_check(&c->kread, c->n_joints, (size_t)c->n_ch * c->n_feat, &ke)) == EMGSS_EINVAL)
        return bad(err, st, ke.field, ke.index, ke.entry, "outside kread.h's ranges");
#else
    if (c->kread.n_k) return bad1(err, EMGSS_EINVAL, "kread.n_k", "outside kread.h's ranges");
#endif
    if (c->kread.n_k && !c->ridge.n_lags) return bad1(err, EMGSS_EINVAL, "kread.n_k", "needs the ridge sensor");
    if (emgss_est_meas_len(c) > EMGSS_UKF_MAX_M)
        return bad1(err, EMGSS_EINVAL, "n_ch", "the measurement length n_ch n_feat (+ read-outs) exceeds EMGSS_UKF_MAX_M");
    return EMGSS_OK;
}

/* The seal (cfg->seal, export-c): 0, or the fingerprint of the values; required = 1 refuses 0.
 * Run after check_structure (the fingerprint reads the arrays over the cfg's counts). */
EMGSS_COLD static emgss_status check_seal(const emgss_est_cfg *c, emgss_est_cfg_error *err, int required)
{
    if (!c->seal && !required) return EMGSS_OK;
    if (!c->seal)
        return bad1(err, EMGSS_EINVAL, "seal",
                   "0: this build (EMGSS_FULL_CFG_CHECK OFF) needs a cfg sealed by emgss export-c");
    if (c->seal != emgss_est_cfg_fingerprint(c, EMGSS_REAL_IS_FLOAT))
        return bad1(err, EMGSS_EINVAL, "seal",
                   "not the fingerprint of the values: changed after emgss export-c checked and sealed them");
    return EMGSS_OK;
}

/* emgss_est_cfg_check with the covariance checks' scratch (CHECK_SCRATCH_LEN elements). */
EMGSS_COLD EMGSS_NOINLINE static emgss_status check_all(const emgss_est_cfg *c, emgss_est_cfg_error *err,
                                                        emgss_real *scratch)
{
    emgss_status st = check_structure(c, err);
    if (st != EMGSS_OK) return st;
#if !EMGSS_FULL_CFG_CHECK   /* the values check_structure leaves out at this level */
    if (c->input == EMGSS_EST_RAW &&
        ((st = check_raw_values(c, err, 0)) != EMGSS_OK || (st = check_raw_values(c, err, 1)) != EMGSS_OK))
        return st;
#endif
    if ((st = check_seal(c, err, 0)) != EMGSS_OK) return st;
    emgss_ridge_error re;
    if ((st = emgss_ridge_check(&c->ridge, c->n_joints, (size_t)c->n_ch * c->n_feat, &re)) != EMGSS_OK)
        return bad(err, st, re.field, re.index, re.entry, "not finite");
#if EST_KREAD
    emgss_kread_error ke;
    if ((st = emgss_kread_check(&c->kread, c->n_joints, (size_t)c->n_ch * c->n_feat, &ke)) != EMGSS_OK)
        return bad(err, st, ke.field, ke.index, ke.entry, "not finite, or a negative weight");
#endif
    if ((st = check_model(c, err)) != EMGSS_OK) return st;
    return check_ukf(c, err, scratch);
}

EMGSS_COLD emgss_status emgss_est_cfg_check(const emgss_est_cfg *c, emgss_est_cfg_error *err)
{
    emgss_real scratch[CHECK_SCRATCH_LEN];
    return check_all(c, err, scratch);
}

/* The object's storage init lends check_all: CHECK_SCRATCH_LEN elements of the UKF's. */
#if EMGSS_UKF_MAX_M >= EMGSS_UKF_MAX_N
#define INIT_SCRATCH(est) ((est)->ukf.S)            /* MAX_M (MAX_M + 1)/2 */
#else
#define INIT_SCRATCH(est) ((est)->ukf.sigmas)       /* (2 MAX_N + 1) MAX_N >= MAX_N (MAX_N + 1)/2 */
#endif

#if EMGSS_FILTER_DESIGN
/* 1 when the cfg's designed sections a equal this build's design d up to rounding: relative
 * 1e-5 of each section's largest |coefficient| (a model exported elsewhere, e.g. a float
 * header from a double build, or another libm, may differ in the last bits; other band edges
 * differ by far more). */
EMGSS_COLD static emgss_status design_bp(const emgss_est_cfg *c, emgss_real *coef, uint16_t *n_sec)
{
    double hi = c->bp_hi_hz, lim = 0.45 * c->fs_hz;
    if (hi > lim) hi = lim;  /* the upper edge pulled below Nyquist (estimator.h) */
    return emgss_butter_design(c->bp_order, EMGSS_BAND_PASS, c->bp_lo_hz, hi, c->fs_hz, coef,
                               EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC), n_sec);
}

/* 1 when the cfg's WC table is the matrix wc built (the same bands, values equal up to
 * rounding: relative 1e-5 of the largest |entry|, as same_design) */
EMGSS_COLD static int same_table(const emgss_est_cfg *c, const emgss_wc *wc)
{
    size_t len = 0;
    const emgss_real *d = emgss_wc_table(wc, &len);
    const size_t ca = emgss_wc_ca_len(wc);
    emgss_real big = EMGSS_R(0.0);
    if (!d || len != c->wc_table_len) return 0;
    for (size_t i = 2u * ca; i < len; i++)
        if (emgss_fabs(d[i]) > big) big = emgss_fabs(d[i]);
    for (size_t i = 0; i < len; i++)
        if (!(emgss_fabs(c->wc_table[i] - d[i]) <= (i < 2u * ca ? EMGSS_R(0.0) : EMGSS_R(1e-5) * big))) return 0;
    return 1;
}

/* The WC matrix into c->wc_table (none when it does not fit): built as init builds it, for
 * one channel (the matrix does not depend on the channels), in scratch of its own. */
#define WC_DESIGN_SCRATCH 1024u
EMGSS_COLD static void design_wc(emgss_est_cfg *c)
{
    emgss_real scratch[WC_DESIGN_SCRATCH];
    emgss_wc_cfg wcfg;
    emgss_wc wc;
    size_t len = 0;
    const emgss_real *t = NULL;
    c->wc_table_len = 0;
    if (c->input != EMGSS_EST_RAW || c->n_feat < 2) return;
    wc_cfg_of(c, 1, &wcfg);
    const size_t need = emgss_wc_buf_len(&wcfg);
    if (need == 0 || need > WC_DESIGN_SCRATCH || emgss_wc_init(&wc, &wcfg, scratch, need) != EMGSS_OK) return;
    t = emgss_wc_table(&wc, &len);
    if (!t || len > EMGSS_EST_WC_TABLE_MAX) return;
    memcpy(c->wc_table, t, len * sizeof *t);
    c->wc_table_len = (uint16_t)len;
}

EMGSS_COLD emgss_status emgss_est_cfg_design_filters(emgss_est_cfg *c)
{
    emgss_status st = check_structure(c, NULL);
    if (st != EMGSS_OK) return st;
    c->bp_n_sec = 0;   /* designed from scratch (and nothing for frame-rate inputs) */
    c->notch_designed = 0;
    design_wc(c);
    if (c->input != EMGSS_EST_RAW) return EMGSS_OK;
    if (c->bp_order) {
        uint16_t n_sec = 0;
        if ((st = design_bp(c, c->bp_sos, &n_sec)) != EMGSS_OK) return st;
        c->bp_n_sec = (uint8_t)n_sec;
    }
    if (c->notch_hz > 0.0) {
        st = emgss_notch_design(c->notch_hz, c->notch_q, c->fs_hz, c->notch_sos, EMGSS_SOS_COEF_LEN(1));
        if (st != EMGSS_OK) return st;
        c->notch_designed = 1;
    }
    return EMGSS_OK;
}

EMGSS_COLD static int same_design(const emgss_real *a, const emgss_real *d, size_t n_sec)
{
    for (size_t k = 0; k < n_sec; k++) {
        emgss_real big = EMGSS_R(0.0);
        for (size_t i = 0; i < 6; i++)
            if (emgss_fabs(d[6 * k + i]) > big) big = emgss_fabs(d[6 * k + i]);
        for (size_t i = 0; i < 6; i++)
            if (!(emgss_fabs(a[6 * k + i] - d[6 * k + i]) <= EMGSS_R(1e-5) * big)) return 0;
    }
    return 1;
}
#endif

/* The RAW front end: band-pass, notch, RMS and WC over buf. */
EMGSS_COLD static emgss_status init_frontend(emgss_est *est, const emgss_est_cfg *c, emgss_real *buf,
                                             const buf_layout *L)
{
    emgss_status st;
    if (c->bp_order) {
        const emgss_real *coef = c->bp_sos;
        uint16_t n_sec = c->bp_n_sec;
#if EMGSS_FILTER_DESIGN
        if ((st = design_bp(c, est->bp_coef, &n_sec)) != EMGSS_OK) return st;
        if (!c->bp_n_sec) coef = est->bp_coef;
        else if (!same_design(c->bp_sos, est->bp_coef, n_sec)) return EMGSS_EINVAL;
#endif
        emgss_sos_cfg sc = {coef, n_sec, c->n_ch};
        st = emgss_sos_init(&est->bp, &sc, buf + L->bp, EMGSS_SOS_STATE_LEN(n_sec, c->n_ch));
        if (st != EMGSS_OK) return st;
    }
    if (c->notch_hz > 0.0) {
        const emgss_real *coef = c->notch_sos;
#if EMGSS_FILTER_DESIGN
        st = emgss_notch_design(c->notch_hz, c->notch_q, c->fs_hz, est->notch_coef,
                                EMGSS_ARRAY_LEN(est->notch_coef));
        if (st != EMGSS_OK) return st;
        if (!c->notch_designed) coef = est->notch_coef;
        else if (!same_design(c->notch_sos, est->notch_coef, 1)) return EMGSS_EINVAL;
#endif
        emgss_sos_cfg sc = {coef, 1, c->n_ch};
        st = emgss_sos_init(&est->notch, &sc, buf + L->notch, EMGSS_SOS_STATE_LEN(1, c->n_ch));
        if (st != EMGSS_OK) return st;
    }
    emgss_rms_cfg rc;
    emgss_rms_cfg_default(&rc);
    rc.n_ch = c->n_ch;
    rc.frame_len = est->frame_len;
    st = emgss_rms_init(&est->rms, &rc, buf + L->rms, EMGSS_RMS_STATE_LEN(c->n_ch));
    if (st != EMGSS_OK) return st;
    if (c->n_feat >= 2) {
        emgss_wc_cfg wcfg;
        wc_cfg_of(c, c->n_ch, &wcfg);
#if EMGSS_FILTER_DESIGN
        st = emgss_wc_init(&est->wc, &wcfg, buf + L->wc, wc_buf_len_of(c, 1));
        if (st == EMGSS_OK && c->wc_table_len && !same_table(c, &est->wc)) st = EMGSS_EINVAL;
#else
        st = emgss_wc_init_table(&est->wc, &wcfg, c->wc_table, c->wc_table_len, buf + L->wc, wc_buf_len_of(c, 0));
#endif
        if (st != EMGSS_OK) return st;
    }
    est->scratch = wc_shares_frame(c) ? emgss_wc_frame_ring(&est->wc) : buf + L->scratch;
    return est->scratch ? EMGSS_OK : EMGSS_EINVAL;
}

/* The UKF, with the measurement structure: each feature depends on its channel's joints'
 * states only, the ridge angle / velocity of joint j on th_j / thd_j. */
EMGSS_COLD static emgss_status init_ukf(emgss_est *est, const emgss_est_cfg *c)
{
    emgss_ukf_cfg uc;
    ukf_cfg_of(c, est, &uc);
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
    return emgss_ukf_init(&est->ukf, &uc, c->x0, c->P0);
}

EMGSS_COLD emgss_status emgss_est_init(emgss_est *est, const emgss_est_cfg *c, emgss_real *buf, size_t buf_len)
{
    if (!est || !c) return EMGSS_EINVAL;
#if EMGSS_FULL_CFG_CHECK
    /* validated with the object's UKF storage as scratch (overwritten below anyway) */
    emgss_status st = check_all(c, NULL, INIT_SCRATCH(est));
#else
    /* firmware: the structure (what keeps every index inside its array), and the seal that
     * says emgss export-c ran emgss_est_cfg_check on exactly these values (estimator.h) */
    emgss_status st = check_structure(c, NULL);
    if (st == EMGSS_OK) st = check_seal(c, NULL, 1);
#endif
    if (st != EMGSS_OK) return st;
    buf_layout L;
    layout_of(c, &L, EMGSS_FILTER_DESIGN);
    if (L.total > 0 && (!buf || buf_len < L.total)) return EMGSS_ESIZE;
    memset(est, 0, sizeof *est);
    est->self = est;
    est->cfg = c;
    est->frame_len = frame_len_of(c);
    est->n_state = emgss_est_state_len(c);
    est->n_meas = emgss_est_meas_len(c);
    est->dt_s = (emgss_real)c->frame_s;   /* converted once: no double on the frame path */
    est->has_notch = (uint8_t)(c->input == EMGSS_EST_RAW && c->notch_hz > 0.0);
    unsigned bc, bf;
    st = compute_scales(c, c->load_kg, est->inv_scale, &bc, &bf);
    if (st != EMGSS_OK) return st;
    st = load_model(c, c->load_kg, est->act_gain, est->joints_at_load);
    if (st != EMGSS_OK) return st;

    emgss_dyn_cfg dc;
    dyn_cfg_of(c, est->joints_at_load, &dc);  /* the model borrows them: set_load rewrites them in place */
    st = emgss_dyn_init(&est->dyn, &dc);
    if (st != EMGSS_OK) return st;
    if (c->input == EMGSS_EST_RAW && (st = init_frontend(est, c, buf, &L)) != EMGSS_OK) return st;
    if (c->input != EMGSS_EST_ACTIVATION) {
        emgss_act_cfg ac;
        act_cfg_of(c, &ac);
        st = emgss_act_init(&est->act, &ac, buf + L.act, EMGSS_ACT_STATE_LEN(c->n_ch, c->act_delay_frames));
        if (st != EMGSS_OK) return st;
    }
    st = emgss_ridge_init(&est->ridge, &c->ridge, c->n_joints, (size_t)c->n_ch * c->n_feat,
                          c->ridge.n_lags ? buf + L.ridge : NULL, c->ridge.n_lags ? L.kread - L.ridge : 0u);
    if (st != EMGSS_OK) return st;
#if EST_KREAD
    st = emgss_kread_init(&est->kread, &c->kread, c->n_joints, (size_t)c->n_ch * c->n_feat, c->ridge.pad,
                          L.total > L.kread ? buf + L.kread : NULL, L.total - L.kread);
    if (st != EMGSS_OK) return st;
#endif
    if ((st = init_ukf(est, c)) != EMGSS_OK) return st;
    emgss_est_reset(est);
    return EMGSS_OK;
}

/* The model's input before the first frame: each channel's rest activation at the current gain. */
EMGSS_COLD static void rest_input(emgss_est *est)
{
    const emgss_est_cfg *c = est->cfg;
    for (unsigned ch = 0; ch < EMGSS_EST_MAX_CH; ch++)
        est->a_prev[ch] = ch < c->n_ch ? c->act_rest[ch] * est->act_gain[ch] : 0;
}

EMGSS_COLD void emgss_est_reset(emgss_est *est)
{
    EMGSS_ASSERT(est->self == est);   /* a struct copy: init another object (estimator.h) */
    const emgss_est_cfg *c = est->cfg;
    if (c->input == EMGSS_EST_RAW) {
        if (c->bp_order) emgss_sos_reset(&est->bp);
        if (est->has_notch) emgss_sos_reset(&est->notch);
        emgss_rms_reset(&est->rms);
        if (c->n_feat >= 2) emgss_wc_reset(&est->wc);
    }
    if (c->input != EMGSS_EST_ACTIVATION) emgss_act_reset(&est->act);
    emgss_ukf_reset(&est->ukf);
    emgss_ridge_reset(&est->ridge);
    if (EST_KREAD) emgss_kread_reset(&est->kread);
    for (unsigned ch = 0; ch < EMGSS_EST_MAX_CH; ch++) {
        est->mav_acc[ch] = 0;
        est->sat_count[ch] = 0;
        est->hold[ch] = 0;
    }
    rest_input(est);
    est->nonfinite_mask = 0;
    est->pos = 0;
    est->frame = 0;
    est->fail_run = 0;
}

emgss_status emgss_est_set_state(emgss_est *est, const emgss_real *x, const emgss_real *P)
{
    EMGSS_ASSERT(est->self == est);
    return emgss_ukf_set_state(&est->ukf, x ? x : est->cfg->x0, P ? P : est->cfg->P0);
}

EMGSS_COLD emgss_status emgss_est_set_load(emgss_est *est, double load_kg)
{
    emgss_real inv[EMGSS_EST_MAX_CH][EMGSS_EST_NF], gain[EMGSS_EST_MAX_CH];
    emgss_dyn_joint joints[EMGSS_EST_MAX_JOINTS];
    unsigned bc, bf;
    EMGSS_ASSERT(est->self == est);
    emgss_status st = compute_scales(est->cfg, load_kg, inv, &bc, &bf);
    if (st == EMGSS_OK) st = load_model(est->cfg, load_kg, gain, joints);
    if (st != EMGSS_OK) return st;
    memcpy(est->inv_scale, inv, sizeof inv);
    memcpy(est->act_gain, gain, sizeof gain);
    memcpy(est->joints_at_load, joints, est->cfg->n_joints * sizeof *joints);
    /* before the first frame the model's previous input is still the rest input, now at the new
     * gain: set_load right after init = init at the load */
    if (est->frame == 0) rest_input(est);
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

/* The kernel read-out's angle in th (replacing the ridge one): the read-out bits are those
 * both read-outs have (the ridge read-out still gives the velocity). A build at kernel
 * capacity 0 (EMGSS_KREAD_MAX_K, the firmware's for a ridge-only model) links none of it:
 * its check refuses kread.n_k > 0, so rb is kept as it is. */
static unsigned kread_angle(emgss_est *est, const emgss_real *z, int clean, unsigned rb, emgss_real *th)
{
#if EMGSS_KREAD_MAX_K
    emgss_kread_push(&est->kread, z, clean);
    return rb & emgss_kread_read(&est->kread, th);
#else
    (void)est, (void)z, (void)clean, (void)th;
    return rb;
#endif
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
    if (c->ridge.n_lags) {
        emgss_real th[EMGSS_EST_MAX_JOINTS] = {0}, vel[EMGSS_EST_MAX_JOINTS] = {0};
        /* fused only when every channel is in use and has been for the whole history, so no
         * fault-time feature (sanitised to 0) is in the read-out */
        const uint32_t all = (n_ch >= 32u) ? 0xFFFFFFFFu : ((1u << n_ch) - 1u);
        emgss_ridge_push(&est->ridge, z, in_use == all);
        unsigned rb = emgss_ridge_read(&est->ridge, th, vel);
        if (EST_KREAD && c->kread.n_k) rb = kread_angle(est, z, in_use == all, rb, th);
        const int ok = (rb & EMGSS_RIDGE_FUSE) != 0;
        if (rb & EMGSS_RIDGE_VALID) {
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
    if (c->ridge.gate > 0 && c->ridge.n_lags && gate_ridge(est, z, present) == 0) flags &= (uint16_t)~EMGSS_EST_FLAG_RIDGE_USED;
    if (!c->open_loop) {
        /* R_SYM: init checked R exactly symmetric (check_cov) */
        st = emgss_ukf_update_masked(&est->ukf, z, c->R, EMGSS_UKF_R_SYM, present);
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
        /* the calibrated variance (cfg var_scale, var_floor_rad2, var_cap_rad2): reported, never fed back */
        const emgss_real p = est->ukf.P[(3 * j + 2) * n + 3 * j + 2];
        emgss_real v = (c->var_scale[j] > 0 ? c->var_scale[j] : EMGSS_R(1.0)) * p + c->var_floor_rad2[j];
        if (c->var_cap_rad2[j] > 0 && v > c->var_cap_rad2[j]) v = c->var_cap_rad2[j];
        o->angle_var[j] = v;
        if (c->unsure_sd_rad > 0 && v > c->unsure_sd_rad * c->unsure_sd_rad) flags |= EMGSS_EST_FLAG_UNSURE;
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
        /* the chunk's filtered samples go to their place in the frame (in the WC ring when
         * shared: emgss_wc_process then copies nothing) */
        emgss_real *x = est->scratch + est->pos * n_ch;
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
        {   /* the sums in registers (est->mav_acc may alias x for the compiler): same order */
            emgss_real acc[EMGSS_EST_MAX_CH];
            memcpy(acc, est->mav_acc, n_ch * sizeof *acc);
            for (size_t i = 0; i < chunk; i++)
                for (unsigned ch = 0; ch < n_ch; ch++) acc[ch] += emgss_fabs(x[i * n_ch + ch]);
            memcpy(est->mav_acc, acc, n_ch * sizeof *acc);
        }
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
    EMGSS_ASSERT(est->self == est);   /* a struct copy runs the original's model: init another */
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
    EMGSS_ASSERT(est->self == est);
    EMGSS_ASSERT(est->cfg->input == EMGSS_EST_RAW);
    EMGSS_ASSERT(out_cap >= emgss_est_rows_for(est, n_rows));
    return frontend(est, in, n_rows, NULL, feat, out_cap);
}

emgss_real emgss_est_feat_scale(const emgss_est *est, unsigned ch, unsigned feat)
{
    EMGSS_ASSERT(est != NULL && ch < est->cfg->n_ch && feat < EMGSS_EST_NF);
    return est->inv_scale[ch][feat];
}

emgss_real emgss_est_act_gain(const emgss_est *est, unsigned ch)
{
    EMGSS_ASSERT(est != NULL && ch < est->cfg->n_ch);
    return est->act_gain[ch];
}
