/* SPDX-License-Identifier: MIT */
/* model_file.c: the versioned text model file of an emgss_est_cfg: field table, writer, reader, checks. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "io_internal.h"
#include "model_file_internal.h"

/* ====================================================================== the table of fields */

#define OFF(f) offsetof(emgss_est_cfg, f)
#define BIG DBL_MAX /* "unbounded": the value must still be finite */
#define D(x) EMGSS__MF_D_##x
#define T(x) EMGSS__MF_##x
#define NOIDX {D(NONE), D(NONE)}
#define NOCOL {NULL, NULL, T(U8), 0, 0, 0, 0u, NULL}

/* A one-value key whose name is the C field name. */
#define SCALAR(f, vt, lo, hi, fl, sec, help) SCALAR_K(#f, f, vt, lo, hi, fl, sec, help)
/* The same, for a key whose name is not the C field's (a field of a nested struct). */
#define SCALAR_K(k, f, vt, lo, hi, fl, sec, help) \
    {k, #f, NOIDX, OFF(f), {0, 0}, NULL, 0, {k, "", vt, 0, lo, hi, fl, NULL}, D(NONE), 0, 1, sec, help}
/* One line of `rep` values of the C array f (first index only, if any). */
#define VECTOR(f, vt, rep, lo, hi, fl, sec, help) VECTOR_K(#f, f, vt, rep, lo, hi, fl, sec, help)
#define VECTOR_K(k, f, vt, rep, lo, hi, fl, sec, help) \
    {k, #f, NOIDX, OFF(f), {0, 0}, NULL, 0, {k, "", vt, 0, lo, hi, fl, NULL}, rep, 2, 1, sec, help}
/* Rows of a compact row-major matrix: key.I = row I, rep values each. */
#define MATRIX(f, rep, sec, help) \
    {#f, #f, {rep, D(NONE)}, OFF(f), {0, 0}, NULL, 0, {#f, "", T(REAL), 0, -BIG, BIG, 0u, NULL}, rep, 2, 1, sec, help}

static const emgss__mf_col pair_cols[] = {
    {"muscle", ".muscle", T(U8), offsetof(emgss_dyn_pair, muscle), 0, 0, EMGSS__MF_HI_CH,
     "muscle index 0..n_ch-1 (activation u[muscle], muscle m = channel m)"},
    {"joint", ".joint", T(U8), offsetof(emgss_dyn_pair, joint), 0, 0, EMGSS__MF_HI_JOINT,
     "joint index 0..n_joints-1"},
    {"s0", ".s0", T(REAL), offsetof(emgss_dyn_pair, s0), -BIG, BIG, 0u, "rad/s^2 per unit activation"},
    {"s1", ".s1", T(REAL), offsetof(emgss_dyn_pair, s1), -BIG, BIG, 0u, "rad/s^2 per rad, times activation"},
    {"s2", ".s2", T(REAL), offsetof(emgss_dyn_pair, s2), -BIG, BIG, 0u, "rad/s^2 per rad^2, times activation"},
    {"s3", ".s3", T(REAL), offsetof(emgss_dyn_pair, s3), -BIG, BIG, 0u, "rad/s^2, passive amplitude"},
    {"s4", ".s4", T(REAL), offsetof(emgss_dyn_pair, s4), -BIG, BIG, 0u, "1/rad, passive exponent"},
    {"coupled", ".coupled", T(U8), offsetof(emgss_dyn_pair, coupled), 0, 1, 0u,
     "0 (the paper) or 1: two-joint muscle, the sx and s4x terms are used"},
    {"other_joint", ".other_joint", T(U8), offsetof(emgss_dyn_pair, other_joint), 0, 0, EMGSS__MF_HI_JOINT,
     "joint index 0..n_joints-1 of the second joint (coupled pairs)"},
    {"sx1", ".sx1", T(REAL), offsetof(emgss_dyn_pair, sx1), -BIG, BIG, 0u, "rad/s^2 per rad of th_other, times activation"},
    {"sx2", ".sx2", T(REAL), offsetof(emgss_dyn_pair, sx2), -BIG, BIG, 0u, "rad/s^2 per rad^2 of th_other, times activation"},
    {"sx3", ".sx3", T(REAL), offsetof(emgss_dyn_pair, sx3), -BIG, BIG, 0u, "rad/s^2 per rad^2 of th_joint th_other, times activation"},
    {"s4x", ".s4x", T(REAL), offsetof(emgss_dyn_pair, s4x), -BIG, BIG, 0u, "1/rad, passive exponent in th_other"},
};

static const emgss__mf_col joint_cols[] = {
    {"s5", ".s5", T(REAL), offsetof(emgss_dyn_joint, s5), -BIG, BIG, 0u,
     "rad/s^2, gravity coefficient (the term is -s5 sin(theta))"},
    {"damping_per_s", ".damping_per_s", T(REAL), offsetof(emgss_dyn_joint, damping_per_s), 0, BIG, 0u,
     "1/s, viscous damping d_j >= 0 (0: the paper)"},
};

static const emgss__mf_col channel_cols[] = {
    {"n_joints", ".n_joints", T(U8), offsetof(emgss_dyn_channel, n_joints), 1, 2, 0u,
     "1 (eq. 18) or 2 (eq. 18 of both joints plus a cross term)"},
    {"joint_a", ".joint[0]", T(U8), offsetof(emgss_dyn_channel, joint), 0, 0, EMGSS__MF_HI_JOINT,
     "joint index of a"},
    {"joint_b", ".joint[1]", T(U8), offsetof(emgss_dyn_channel, joint) + 1u, 0, 0, EMGSS__MF_HI_JOINT,
     "joint index of b (used when n_joints = 2)"},
    {"n_feat", ".n_feat", T(U8), offsetof(emgss_dyn_channel, n_feat), 1, EMGSS_DYN_MAX_FEAT, 0u,
     "features of this channel in z (= n_feat)"},
};

const emgss__mf_key emgss__mf_keys[] = {
    /* ---- input and framing ---- */
    SCALAR(version, T(U32), 1, EMGSS_EST_CFG_VERSION, 0u, "input and framing",
           "estimator cfg version (EMGSS_EST_CFG_VERSION)"),
    SCALAR(input, T(INPUT), 0, 2, 0u, NULL, "raw | envelope | activation"),
    SCALAR(fs_hz, T(F64), 0, 1e6, 0u, NULL, "Hz, raw sEMG sample rate, 500..4000 (raw input; else ignored)"),
    SCALAR(frame_s, T(F64), 0.001, 0.1, 0u, NULL, "s, frame period 0.001..0.1 (fs_hz frame_s integer >= 2)"),
    SCALAR(n_ch, T(U16), 1, EMGSS_EST_MAX_CH, 0u, NULL, "EMG channels 1..16 (muscle m = channel m)"),
    /* ---- preprocessing ---- */
    SCALAR(bp_order, T(U8), 0, EMGSS_BUTTER_MAX_ORDER, 0u, "preprocessing (raw input)",
           "band-pass Butterworth order 1..8, 0 = none"),
    SCALAR(bp_lo_hz, T(F64), 0, BIG, 0u, NULL, "Hz, band-pass lower edge"),
    SCALAR(bp_hi_hz, T(F64), 0, BIG, 0u, NULL, "Hz, band-pass upper edge (pulled to 0.45 fs if above)"),
    SCALAR(notch_hz, T(F64), 0, BIG, 0u, NULL, "Hz, mains notch (50 or 60), 0 = off"),
    SCALAR(notch_q, T(F64), 0, BIG, 0u, NULL, "notch quality factor"),
    SCALAR(wc_window, T(U32), 0, 65536, 0u, NULL, "samples, WC trailing window, 0 = the frame"),
    SCALAR(n_feat, T(U8), 1, EMGSS_DYN_MAX_FEAT, 0u, NULL,
           "measurement features per channel: 1 (RMS) or 2 (RMS, WC)"),
    /* ---- normalisation ---- */
    SCALAR(irl_enabled, T(U8), 0, 1, 0u, "normalisation (eqs. 22-23)",
           "0: feature / feat_ref; 1: feature / psi(load_kg)"),
    SCALAR(load_kg, T(F64), 0, BIG, 0u, NULL, "kg, the session's external load"),
    {"feat_ref", "feat_ref[%u]", {D(CH), D(NONE)}, OFF(feat_ref), {sizeof(emgss_real) * EMGSS_EST_NF, 0},
     NULL, 0, {"ref", "", T(REAL), 0, 0, BIG, 0u, NULL}, D(NF), 2, 1, NULL,
     "feat_ref.C = rms wc mav: reference of each feature of channel C, in input units (mV), > 0 "
     "when irl_enabled = 0"},
    {"irl_lambda", "irl_lambda[%u][%u]", {D(CH), D(NF)}, OFF(irl_lambda),
     {sizeof(double) * EMGSS_EST_NF * 3u, sizeof(double) * 3u}, NULL, 0,
     {"lambda", "", T(F64), 0, -BIG, BIG, 0u, NULL}, D(PSI), 2, 1, NULL,
     "irl_lambda.C.FEAT = l0 l1 l2: psi(m) = l0 + l1 m + l2 m^2 (m in kg) of channel C, FEAT "
     "= rms | wc | mav"},
    /* ---- activation dynamics ---- */
    SCALAR(act_g1, T(F64), -1, 1, EMGSS__MF_LO_OPEN | EMGSS__MF_HI_OPEN, "activation dynamics (frame rate)",
           "recursive-filter coefficient, |g| < 1"),
    SCALAR(act_g2, T(F64), -1, 1, EMGSS__MF_LO_OPEN | EMGSS__MF_HI_OPEN, NULL,
           "recursive-filter coefficient, |g| < 1"),
    SCALAR(act_delay_frames, T(U16), 0, 65535, 0u, NULL, "frames, electromechanical delay"),
    SCALAR(act_shape, T(F64), -3, 0, 0u, NULL, "A of eq. 1, -3..0"),
    VECTOR(act_rest, T(REAL), D(CH), 0, 1, 0u, NULL,
           "n_ch values 0..1: activation used for a masked channel"),
    /* ---- joint model ---- */
    SCALAR(n_joints, T(U8), 1, EMGSS_EST_MAX_JOINTS, 0u, "joint model (dynamics.h, eqs. 12, 14)",
           "joints 1..4; the state is 3 n_joints long"),
    SCALAR(n_pairs, T(U8), 1, EMGSS_DYN_MAX_PAIRS, 0u, NULL, "muscle-joint pairs 1..32"),
    SCALAR(integrator, T(INTEG), 0, 1, 0u, NULL, "euler_paper (eq. 14) | semi_implicit"),
    {"pair", "pairs[%u]", {D(PAIR), D(NONE)}, OFF(pairs), {sizeof(emgss_dyn_pair), 0}, pair_cols,
     (unsigned)EMGSS_ARRAY_LEN(pair_cols), NOCOL, D(NONE), 2, 1, NULL,
     "pair.K = muscle joint s0 s1 s2 s3 s4 coupled other_joint sx1 sx2 sx3 s4x, K = 0..n_pairs-1:\n"
     "A_j += (s0 + s1 th_j + s2 th_j^2 + sx1 th_o + sx2 th_o^2 + sx3 th_j th_o) a_m + s3 exp(s4 th_j + s4x th_o)"},
    {"joint", "joints[%u]", {D(JOINT), D(NONE)}, OFF(joints), {sizeof(emgss_dyn_joint), 0}, joint_cols,
     (unsigned)EMGSS_ARRAY_LEN(joint_cols), NOCOL, D(NONE), 2, 1, NULL,
     "joint.J = s5 damping_per_s, J = 0..n_joints-1: A_j += -s5 sin(th_j) - d_j thd_j"},
    /* load terms of the joint model (model-file version 4) */
    {"act_gain_per_kg", "act_gain_per_kg", NOIDX, OFF(act_gain_per_kg), {0, 0}, NULL, 0,
     {"act_gain_per_kg", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(CH), 2, 4, NULL,
     "1/kg, n_ch values: channel c's activation drives the joint model times 1 + act_gain_per_kg load_kg (> 0)"},
    {"s5_per_kg", "s5_per_kg", NOIDX, OFF(s5_per_kg), {0, 0}, NULL, 0,
     {"s5_per_kg", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(JOINT), 2, 4, NULL,
     "rad/s^2 per kg, n_joints values: s5 at the session's load is s5 + s5_per_kg load_kg"},
    {"damping_per_kg", "damping_per_kg", NOIDX, OFF(damping_per_kg), {0, 0}, NULL, 0,
     {"damping_per_kg", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(JOINT), 2, 4, NULL,
     "1/s per kg, n_joints values: damping at the session's load is damping_per_s + damping_per_kg load_kg, floored at 0"},
    /* ---- measurement model ---- */
    {"channel", "channels[%u]", {D(CH), D(NONE)}, OFF(channels), {sizeof(emgss_dyn_channel), 0},
     channel_cols, (unsigned)EMGSS_ARRAY_LEN(channel_cols), NOCOL, D(NONE), 1, 1,
     "measurement model (eq. 18)",
     "channel.C = n_joints joint_a joint_b n_feat, C = 0..n_ch-1"},
    {"channel", "channels[%u].c[%u]", {D(CH), D(CHFEAT)}, OFF(channels) + offsetof(emgss_dyn_channel, c),
     {sizeof(emgss_dyn_channel), sizeof(emgss_real) * EMGSS_DYN_CH_NCOEF}, NULL, 0,
     {"c", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(CHCOEF), 2, 1, NULL,
     "channel.C.F = k0 .. k5 (one joint) or k0 .. k11 (two joints), feature F = 0..n_feat-1 of "
     "channel C (feature units):\n"
     "z = k0 + k1 thd_a + k2 th_a + k3 thd_a^2 + k4 th_a^2 + k5 thd_a th_a\n"
     "  [+ k6 thd_b + k7 th_b + k8 thd_b^2 + k9 th_b^2 + k10 thd_b th_b + k11 th_a th_b]"},
    /* ---- UKF ---- */
    SCALAR(ukf_alpha, T(F64), 0, BIG, EMGSS__MF_LO_OPEN, "UKF (state x = [thdd, thd, th] per joint: rad/s^2, rad/s, rad)",
           "sigma-point spread, > 0"),
    SCALAR(ukf_beta, T(F64), -BIG, BIG, 0u, NULL, "prior knowledge (2: Gaussian)"),
    SCALAR(ukf_kappa, T(F64), -BIG, BIG, 0u, NULL, "secondary scaling"),
    SCALAR(sigma_mode, T(SIGMA), 0, 1, 0u, NULL, "redraw (filterpy) | reuse"),
    VECTOR(x0, T(REAL), D(STATE), -BIG, BIG, 0u, NULL, "n = 3 n_joints values: initial state"),
    MATRIX(P0, D(STATE), NULL, "P0.I = row I of the initial covariance, n x n (n = 3 n_joints), units of x_i x_j"),
    MATRIX(Q, D(STATE), NULL, "Q.I = row I of the process noise, n x n, per frame"),
    MATRIX(R, D(MEAS), NULL,
           "R.I = row I of the measurement noise, m x m, m = n_ch n_feat + (ridge_n_lags ? n_joints (1 + "
           "ridge_vel) : 0); z = [ch0 f0, ch0 f1, ch1 f0, ..., then theta_j of the ridge sensor, then its "
           "thd_j when ridge_vel = 1]"),
    /* ---- ridge sensor ---- */
    SCALAR_K("ridge_n_lags", ridge.n_lags, T(U8), 0, 255, 0u, "ridge sensor (learned linear angle read-out)",
           "lags, 0 = off; ridge_n_lags n_ch n_feat <= 256"),
    SCALAR_K("ridge_lag_step", ridge.lag_step, T(U8), 0, 255, 0u, NULL, "frames between lags"),
    VECTOR_K("ridge_var_rad2", ridge.var_rad2, T(REAL), D(JOINT), 0, BIG, 0u, NULL,
           "rad^2, n_joints values: variance of the fused read-out (> 0 when used)"),
    {"ridge_w", "ridge.w[%u]", {D(JOINT), D(NONE)}, OFF(ridge.w), {sizeof(emgss_real) * (1u + EMGSS_EST_RIDGE_MAX), 0},
     NULL, 0, {"w", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(RIDGE), 2, 1, NULL,
     "ridge_w.J = w0 w1 .. : theta_j (rad) = w0 + sum_i w_i log(max(feature_i, 1e-6)), 1 + "
     "ridge_n_lags n_ch n_feat values, i lag-major over (lag, channel, feature)"},
    /* velocity read-out (model-file version 2) */
    {"ridge_vel", "ridge.vel", NOIDX, OFF(ridge.vel), {0, 0}, NULL, 0,
     {"ridge_vel", "", T(U8), 0, 0, 1, 0u, NULL}, D(NONE), 0, 2, NULL,
     "1: also fuse a velocity read-out ridge_wv from the same features (needs ridge_n_lags > 0)"},
    {"ridge_vel_var", "ridge.vel_var", NOIDX, OFF(ridge.vel_var), {0, 0}, NULL, 0,
     {"ridge_vel_var", "", T(REAL), 0, 0, BIG, 0u, NULL}, D(JOINT), 2, 2, NULL,
     "(rad/s)^2, n_joints values: variance of the fused velocity read-out (> 0 when used)"},
    {"ridge_wv", "ridge.wv[%u]", {D(VJOINT), D(NONE)}, OFF(ridge.wv), {sizeof(emgss_real) * (1u + EMGSS_EST_RIDGE_MAX), 0},
     NULL, 0, {"w", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(RIDGE), 2, 2, NULL,
     "ridge_wv.J = w0 w1 .. (only when ridge_vel = 1): thd_j (rad/s) = w0 + sum_i w_i "
     "log(max(feature_i, 1e-6)), the same features as ridge_w"},
    /* quadratic terms of the angle read-out (model-file version 3) */
    {"ridge_n_quad", "ridge.n_quad", NOIDX, OFF(ridge.n_quad), {0, 0}, NULL, 0,
     {"ridge_n_quad", "", T(U8), 0, 0, 255, 0u, NULL}, D(NONE), 0, 3, NULL,
     "most recent lags whose squared log-features enter theta_j, 0 = off; <= ridge_n_lags, "
     "ridge_n_quad n_ch n_feat <= 256"},
    {"ridge_wq", "ridge.wq[%u]", {D(QJOINT), D(NONE)}, OFF(ridge.wq), {sizeof(emgss_real) * EMGSS_EST_RIDGE_QMAX, 0},
     NULL, 0, {"w", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(QUAD), 2, 3, NULL,
     "ridge_wq.J = q0 q1 .. (only when ridge_n_quad > 0): theta_j (rad) += sum_i q_i "
     "log(max(feature_i, 1e-6))^2, ridge_n_quad n_ch n_feat values, i lag-major over the most recent lags"},
    {"ridge_gate", "ridge.gate", NOIDX, OFF(ridge.gate), {0, 0}, NULL, 0,
     {"ridge_gate", "", T(REAL), 0, 0, BIG, 0u, NULL}, D(NONE), 2, 3, NULL,
     "innovation gate of the read-outs in standard deviations, 0 = off: joint j's read-outs leave a "
     "frame's update when (theta_j - prior angle)^2 > ridge_gate^2 (prior variance + R)"},
    /* power-on history of the read-outs (model-file version 5) */
    {"ridge_pad", "ridge.pad", NOIDX, OFF(ridge.pad), {0, 0}, NULL, 0,
     {"ridge_pad", "", T(U8), 0, 0, 1, 0u, NULL}, D(NONE), 0, 5, NULL,
     "1: at init and reset the read-outs' history starts filled with the first frame, so they are "
     "fused from the first frame; 0: they wait for a full history (files before version 5: 0)"},
    /* ---- joint limits ---- */
    VECTOR(theta_min_rad, T(REAL), D(JOINT), -BIG, BIG, 0u, "joint limits", "rad, n_joints values"),
    VECTOR(theta_max_rad, T(REAL), D(JOINT), -BIG, BIG, 0u, NULL, "rad, n_joints values (> theta_min_rad)"),
    /* ---- channel health ---- */
    SCALAR(flat_rms, T(REAL), 0, BIG, 0u, "channel health (raw input)",
           "input units: band-passed RMS below this = flat channel; 0 = off"),
    SCALAR(sat_abs, T(REAL), 0, BIG, 0u, NULL, "input units: |raw| at or above this = saturated; 0 = off"),
    SCALAR(fault_hold_frames, T(U16), 0, 65535, 0u, NULL, "frames a channel stays masked after a fault"),
    SCALAR(open_loop, T(U8), 0, 1, 0u, NULL, "1: predict only (the open-loop HMM baseline)"),
};
const size_t emgss__mf_n_keys = EMGSS_ARRAY_LEN(emgss__mf_keys);

/* =================================================================== table helpers (shared) */

static size_t vel_joints(const emgss_est_cfg *c)
{
    return c->ridge.n_lags && c->ridge.vel ? (size_t)c->n_joints : 0u;
}

static size_t meas_len(const emgss_est_cfg *c)
{
    return (size_t)c->n_ch * c->n_feat + (c->ridge.n_lags ? (size_t)c->n_joints : 0u) + vel_joints(c);
}

static size_t ridge_n(const emgss_est_cfg *c) { return (size_t)c->ridge.n_lags * c->n_ch * c->n_feat; }

static size_t quad_n(const emgss_est_cfg *c) { return (size_t)c->ridge.n_quad * c->n_ch * c->n_feat; }

static size_t quad_joints(const emgss_est_cfg *c)
{
    return c->ridge.n_lags && c->ridge.n_quad ? (size_t)c->n_joints : 0u;
}

size_t emgss__mf_dim_count(emgss__mf_dim d, const emgss_est_cfg *c, size_t i0)
{
    switch (d) {
    case EMGSS__MF_D_NONE: return 1;
    case EMGSS__MF_D_CH: return c->n_ch;
    case EMGSS__MF_D_JOINT: return c->n_joints;
    case EMGSS__MF_D_PAIR: return c->n_pairs;
    case EMGSS__MF_D_STATE: return 3u * (size_t)c->n_joints;
    case EMGSS__MF_D_MEAS: return meas_len(c);
    case EMGSS__MF_D_NF: return EMGSS_EST_NF;
    case EMGSS__MF_D_PSI: return 3;
    case EMGSS__MF_D_CHFEAT: return i0 < EMGSS_EST_MAX_CH ? c->channels[i0].n_feat : 0u;
    case EMGSS__MF_D_CHCOEF:
        return i0 < EMGSS_EST_MAX_CH ? (size_t)EMGSS_DYN_MEAS_REG_LEN(c->channels[i0].n_joints) : 0u;
    case EMGSS__MF_D_RIDGE: return 1u + ridge_n(c);
    case EMGSS__MF_D_VJOINT: return vel_joints(c);
    case EMGSS__MF_D_QUAD: return quad_n(c);
    case EMGSS__MF_D_QJOINT: return quad_joints(c);
    }
    return 0;
}

/* Capacity of a dimension: indices beyond it can never be valid. */
static size_t dim_cap(emgss__mf_dim d)
{
    switch (d) {
    case EMGSS__MF_D_NONE: return 1;
    case EMGSS__MF_D_CH: return EMGSS_EST_MAX_CH;
    case EMGSS__MF_D_JOINT: return EMGSS_EST_MAX_JOINTS;
    case EMGSS__MF_D_PAIR: return EMGSS_DYN_MAX_PAIRS;
    case EMGSS__MF_D_STATE: return EMGSS_UKF_MAX_N;
    case EMGSS__MF_D_MEAS: return EMGSS_UKF_MAX_M;
    case EMGSS__MF_D_NF: return EMGSS_EST_NF;
    case EMGSS__MF_D_PSI: return 3;
    case EMGSS__MF_D_CHFEAT: return EMGSS_DYN_MAX_FEAT;
    case EMGSS__MF_D_CHCOEF: return EMGSS_DYN_CH_NCOEF;
    case EMGSS__MF_D_RIDGE: return 1u + EMGSS_EST_RIDGE_MAX;
    case EMGSS__MF_D_VJOINT: return EMGSS_EST_MAX_JOINTS;
    case EMGSS__MF_D_QUAD: return EMGSS_EST_RIDGE_QMAX;
    case EMGSS__MF_D_QJOINT: return EMGSS_EST_MAX_JOINTS;
    }
    return 0;
}

/* What a dimension counts, for messages. */
static const char *dim_what(emgss__mf_dim d)
{
    switch (d) {
    case EMGSS__MF_D_CH: return "n_ch";
    case EMGSS__MF_D_JOINT: return "n_joints";
    case EMGSS__MF_D_PAIR: return "n_pairs";
    case EMGSS__MF_D_STATE: return "n = 3 n_joints";
    case EMGSS__MF_D_MEAS: return "m = n_ch n_feat + (ridge_n_lags ? n_joints (1 + ridge_vel) : 0)";
    case EMGSS__MF_D_NF: return "features rms, wc, mav";
    case EMGSS__MF_D_PSI: return "psi coefficients l0 l1 l2";
    case EMGSS__MF_D_CHFEAT: return "the channel's n_feat";
    case EMGSS__MF_D_CHCOEF: return "6 for a one-joint channel, 12 for two joints";
    case EMGSS__MF_D_RIDGE: return "1 + ridge_n_lags n_ch n_feat";
    case EMGSS__MF_D_VJOINT: return "n_joints with ridge_vel = 1 and ridge_n_lags > 0, else 0";
    case EMGSS__MF_D_QUAD: return "ridge_n_quad n_ch n_feat";
    case EMGSS__MF_D_QJOINT: return "n_joints with ridge_n_quad > 0 and ridge_n_lags > 0, else 0";
    case EMGSS__MF_D_NONE: break;
    }
    return "";
}

static const char *const feat_names[EMGSS_EST_NF] = {"rms", "wc", "mav"};

size_t emgss__mf_n_values(const emgss__mf_key *k, const emgss_est_cfg *c, size_t i0)
{
    return k->cols ? k->n_cols : emgss__mf_dim_count(k->rep, c, i0);
}

const emgss__mf_col *emgss__mf_col_of(const emgss__mf_key *k, size_t v)
{
    return k->cols ? &k->cols[v] : &k->one;
}

size_t emgss__mf_size(emgss__mf_vt t)
{
    switch (t) {
    case EMGSS__MF_U8: return sizeof(uint8_t);
    case EMGSS__MF_U16: return sizeof(uint16_t);
    case EMGSS__MF_U32: return sizeof(uint32_t);
    case EMGSS__MF_REAL: return sizeof(emgss_real);
    case EMGSS__MF_F64: return sizeof(double);
    case EMGSS__MF_INPUT: return sizeof(emgss_est_input);
    case EMGSS__MF_INTEG: return sizeof(emgss_dyn_integrator);
    case EMGSS__MF_SIGMA: return sizeof(emgss_ukf_sigma_mode);
    }
    return 0;
}

size_t emgss__mf_offset(const emgss__mf_key *k, const emgss_est_cfg *c, size_t i0, size_t i1, size_t v)
{
    size_t off = k->off;
    if (k->idx[0] != EMGSS__MF_D_NONE) {
        /* stride 0: compact row-major matrix, row i0 holds `rep` values */
        off += i0 * (k->stride[0] ? k->stride[0] : emgss__mf_dim_count(k->rep, c, 0) * emgss__mf_size(k->one.t));
    }
    if (k->idx[1] != EMGSS__MF_D_NONE) off += i1 * k->stride[1];
    if (k->cols) off += k->cols[v].off;
    else off += v * emgss__mf_size(k->one.t);
    return off;
}

double emgss__mf_get(emgss__mf_vt t, const void *p)
{
    switch (t) {
    case EMGSS__MF_U8: { uint8_t x; memcpy(&x, p, sizeof x); return (double)x; }
    case EMGSS__MF_U16: { uint16_t x; memcpy(&x, p, sizeof x); return (double)x; }
    case EMGSS__MF_U32: { uint32_t x; memcpy(&x, p, sizeof x); return (double)x; }
    case EMGSS__MF_REAL: { emgss_real x; memcpy(&x, p, sizeof x); return (double)x; }
    case EMGSS__MF_F64: { double x; memcpy(&x, p, sizeof x); return x; }
    case EMGSS__MF_INPUT: { emgss_est_input x; memcpy(&x, p, sizeof x); return (double)(int)x; }
    case EMGSS__MF_INTEG: { emgss_dyn_integrator x; memcpy(&x, p, sizeof x); return (double)(int)x; }
    case EMGSS__MF_SIGMA: { emgss_ukf_sigma_mode x; memcpy(&x, p, sizeof x); return (double)(int)x; }
    }
    return 0.0;
}

/* Stores v (already checked to fit) at p. */
static void set_value(emgss__mf_vt t, void *p, double v)
{
    switch (t) {
    case EMGSS__MF_U8: { uint8_t x = (uint8_t)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_U16: { uint16_t x = (uint16_t)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_U32: { uint32_t x = (uint32_t)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_REAL: { emgss_real x = (emgss_real)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_F64: memcpy(p, &v, sizeof v); break;
    case EMGSS__MF_INPUT: { emgss_est_input x = (emgss_est_input)(int)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_INTEG: { emgss_dyn_integrator x = (emgss_dyn_integrator)(int)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_SIGMA: { emgss_ukf_sigma_mode x = (emgss_ukf_sigma_mode)(int)v; memcpy(p, &x, sizeof x); break; }
    }
}

static const char *const input_names[] = {"raw", "envelope", "activation", NULL};
static const char *const input_cnames[] = {"EMGSS_EST_RAW", "EMGSS_EST_ENVELOPE", "EMGSS_EST_ACTIVATION", NULL};
static const char *const integ_names[] = {"euler_paper", "semi_implicit", NULL};
static const char *const integ_cnames[] = {"EMGSS_DYN_EULER_PAPER", "EMGSS_DYN_SEMI_IMPLICIT", NULL};
static const char *const sigma_names[] = {"redraw", "reuse", NULL};
static const char *const sigma_cnames[] = {"EMGSS_UKF_SIGMA_REDRAW", "EMGSS_UKF_SIGMA_REUSE", NULL};

static const char *const *enum_table(emgss__mf_vt t, int c_names)
{
    switch (t) {
    case EMGSS__MF_INPUT: return c_names ? input_cnames : input_names;
    case EMGSS__MF_INTEG: return c_names ? integ_cnames : integ_names;
    case EMGSS__MF_SIGMA: return c_names ? sigma_cnames : sigma_names;
    default: return NULL;
    }
}

static size_t enum_count(emgss__mf_vt t)
{
    const char *const *n = enum_table(t, 0);
    size_t i = 0;
    while (n && n[i]) i++;
    return i;
}

const char *emgss__mf_enum_name(emgss__mf_vt t, size_t i)
{
    return i < enum_count(t) ? enum_table(t, 0)[i] : NULL;
}

const char *emgss__mf_enum_cname(emgss__mf_vt t, size_t i)
{
    return i < enum_count(t) ? enum_table(t, 1)[i] : NULL;
}

static int is_enum(emgss__mf_vt t) { return t == EMGSS__MF_INPUT || t == EMGSS__MF_INTEG || t == EMGSS__MF_SIGMA; }
static int is_int(emgss__mf_vt t) { return t == EMGSS__MF_U8 || t == EMGSS__MF_U16 || t == EMGSS__MF_U32; }

void emgss__mf_cpath(const emgss__mf_key *k, const emgss_est_cfg *c, size_t i0, size_t i1, size_t v,
                     char *buf, size_t cap)
{
    int n;
    if (k->idx[0] != EMGSS__MF_D_NONE && k->stride[0] == 0) {
        /* compact matrix: one flat index */
        n = snprintf(buf, cap, ".%s[%zu]", k->cname, i0 * emgss__mf_dim_count(k->rep, c, 0) + v);
        (void)n;
        return;
    }
    n = snprintf(buf, cap, ".");
    if (n < 0 || (size_t)n >= cap) return;
    snprintf(buf + n, cap - (size_t)n, k->cname, (unsigned)i0, (unsigned)i1);
    n = (int)strlen(buf);
    if (k->cols) snprintf(buf + n, cap - (size_t)n, "%s", k->cols[v].cname);
    else if (k->rep != EMGSS__MF_D_NONE) snprintf(buf + n, cap - (size_t)n, "[%zu]", v);
}

/* ======================================================================= number formatting */

/* Parses exactly [s, e) as a decimal number (no inf/nan). */
static int parse_num(const char *s, const char *e, double *out)
{
    const char *q = emgss__io_parse_double(s, e, out);
    return q == e;
}

/* The shortest of %.{p_lo..p_hi}g that reads back to the same value of type t. */
static void fmt_real(char *buf, double v, int is_float)
{
    int p_lo = is_float ? 6 : 15, p_hi = is_float ? 9 : 17;
    for (int p = p_lo; p < p_hi; p++) {
        double r;
        int n = emgss_io_fmt_g(buf, v, p);
        if (!parse_num(buf, buf + n, &r)) continue;
        if (is_float) {
            float a = (float)r, b = (float)v;
            if (memcmp(&a, &b, sizeof a) == 0) return;
        } else if (memcmp(&r, &v, sizeof r) == 0) {
            return;
        }
    }
    emgss_io_fmt_g(buf, v, p_hi); /* %.17g (%.9g for float) always round-trips */
}

void emgss__mf_format(emgss__mf_vt t, double v, char *buf)
{
    if (is_enum(t)) {
        const char *nm = emgss__mf_enum_name(t, (size_t)v);
        snprintf(buf, 48, "%s", nm ? nm : "?");
    } else if (is_int(t)) {
        snprintf(buf, 48, "%lu", (unsigned long)v);
    } else {
        fmt_real(buf, v, t == EMGSS__MF_REAL && EMGSS_REAL_IS_FLOAT);
    }
}

/* ======================================================================= checking a value */

/* Range as text: "1..16", "(-1, 1)", ">= 0", "> 0", "any finite value". */
static void range_text(const emgss__mf_col *col, const emgss_est_cfg *c, char *buf, size_t cap)
{
    double lo = col->lo, hi = col->hi;
    char a[32], b[32];
    if (col->flags & EMGSS__MF_HI_CH) hi = (double)c->n_ch - 1.0;
    if (col->flags & EMGSS__MF_HI_JOINT) hi = (double)c->n_joints - 1.0;
    if (is_int(col->t)) {
        snprintf(buf, cap, "%.0f..%.0f", lo, hi);
        if (col->flags & EMGSS__MF_HI_CH) snprintf(buf + strlen(buf), cap - strlen(buf), " (n_ch = %u)", (unsigned)c->n_ch);
        if (col->flags & EMGSS__MF_HI_JOINT) snprintf(buf + strlen(buf), cap - strlen(buf), " (n_joints = %u)", (unsigned)c->n_joints);
        return;
    }
    emgss_io_fmt_g(a, lo, 9);
    emgss_io_fmt_g(b, hi, 9);
    if (lo <= -BIG && hi >= BIG) snprintf(buf, cap, "any finite number");
    else if (hi >= BIG) snprintf(buf, cap, "%s %s", (col->flags & EMGSS__MF_LO_OPEN) ? ">" : ">=", a);
    else if (lo <= -BIG) snprintf(buf, cap, "%s %s", (col->flags & EMGSS__MF_HI_OPEN) ? "<" : "<=", b);
    else snprintf(buf, cap, "%s%s, %s%s", (col->flags & EMGSS__MF_LO_OPEN) ? "(" : "[", a, b,
                  (col->flags & EMGSS__MF_HI_OPEN) ? ")" : "]");
}

/* 1 when v (as stored in type col->t) is inside col's range for cfg c. */
static int in_range(const emgss__mf_col *col, const emgss_est_cfg *c, double v)
{
    double lo = col->lo, hi = col->hi;
    if (!isfinite(v)) return 0;
    if (col->flags & EMGSS__MF_HI_CH) hi = (double)c->n_ch - 1.0;
    if (col->flags & EMGSS__MF_HI_JOINT) hi = (double)c->n_joints - 1.0;
    if ((col->flags & EMGSS__MF_LO_OPEN) ? !(v > lo) : !(v >= lo)) return 0;
    if ((col->flags & EMGSS__MF_HI_OPEN) ? !(v < hi) : !(v <= hi)) return 0;
    return 1;
}

/* The phrase for "the value of field X". */
static void value_name(const emgss__mf_key *k, const emgss__mf_col *col, char *buf, size_t cap)
{
    if (k->cols) snprintf(buf, cap, "%s", col->name);
    else snprintf(buf, cap, "%s", k->key);
}

/* ====================================================================== visiting the stored cfg */

int emgss__mf_visit(const emgss_est_cfg *c, int phase, emgss__mf_visit_fn fn, void *ctx)
{
    for (size_t ki = 0; ki < emgss__mf_n_keys; ki++) {
        const emgss__mf_key *k = &emgss__mf_keys[ki];
        size_t n0, n1;
        if (phase >= 0 && k->phase != (unsigned)phase) continue;
        n0 = k->idx[0] == EMGSS__MF_D_NONE ? 1 : emgss__mf_dim_count(k->idx[0], c, 0);
        for (size_t i0 = 0; i0 < n0; i0++) {
            n1 = k->idx[1] == EMGSS__MF_D_NONE ? 1 : emgss__mf_dim_count(k->idx[1], c, i0);
            for (size_t i1 = 0; i1 < n1; i1++) {
                int r = fn(ctx, k, i0, i1);
                if (r) return r;
            }
        }
    }
    return 0;
}

/* Cross-field checks that guard the array sizes (also made by the reader after the scalars).
 * Returns a message or NULL; *key_name gets the key to blame. */
static const char *check_dims(const emgss_est_cfg *c, char *msg, size_t cap, const char **key_name)
{
    if (3u * (size_t)c->n_joints > EMGSS_UKF_MAX_N) {
        *key_name = "n_joints";
        snprintf(msg, cap, "state length 3 n_joints = %u exceeds EMGSS_UKF_MAX_N = %u",
                 3u * c->n_joints, (unsigned)EMGSS_UKF_MAX_N);
        return msg;
    }
    if (meas_len(c) > EMGSS_UKF_MAX_M) {
        *key_name = c->ridge.n_lags ? "ridge_n_lags" : "n_feat";
        snprintf(msg, cap, "measurement length n_ch n_feat + (ridge_n_lags ? n_joints (1 + ridge_vel) : 0) = %zu exceeds "
                 "EMGSS_UKF_MAX_M = %u", meas_len(c), (unsigned)EMGSS_UKF_MAX_M);
        return msg;
    }
    if (ridge_n(c) > EMGSS_EST_RIDGE_MAX) {
        *key_name = "ridge_n_lags";
        snprintf(msg, cap, "ridge_n_lags n_ch n_feat = %zu exceeds EMGSS_EST_RIDGE_MAX = %u", ridge_n(c),
                 (unsigned)EMGSS_EST_RIDGE_MAX);
        return msg;
    }
    if (c->ridge.n_quad > c->ridge.n_lags || quad_n(c) > EMGSS_EST_RIDGE_QMAX) {
        *key_name = "ridge_n_quad";
        snprintf(msg, cap, "ridge_n_quad = %u must be <= ridge_n_lags = %u and ridge_n_quad n_ch n_feat = %zu <= "
                 "EMGSS_EST_RIDGE_QMAX = %u", (unsigned)c->ridge.n_quad, (unsigned)c->ridge.n_lags, quad_n(c),
                 (unsigned)EMGSS_EST_RIDGE_QMAX);
        return msg;
    }
    if (c->input == EMGSS_EST_RAW && !(c->fs_hz >= 500.0 && c->fs_hz <= 4000.0)) {
        *key_name = "fs_hz";
        snprintf(msg, cap, "fs_hz = %.17g out of range [500, 4000] for raw input", c->fs_hz);
        return msg;
    }
    return NULL;
}

typedef struct check_ctx {
    const emgss_est_cfg *c;
    emgss_io_err *err;
} check_ctx;

static int check_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    check_ctx *x = vctx;
    size_t nv = emgss__mf_n_values(k, x->c, i0);
    for (size_t v = 0; v < nv; v++) {
        const emgss__mf_col *col = emgss__mf_col_of(k, v);
        const char *p = (const char *)x->c + emgss__mf_offset(k, x->c, i0, i1, v);
        double val = emgss__mf_get(col->t, p);
        char path[96], num[48], rng[96];
        int ok;
        if (is_enum(col->t)) ok = val >= 0 && (size_t)val < enum_count(col->t);
        else ok = in_range(col, x->c, val);
        if (ok) continue;
        emgss__mf_cpath(k, x->c, i0, i1, v, path, sizeof path);
        if (is_enum(col->t)) {
            emgss__io_errf(x->err, "", 0, 0, "cfg field %s = %d: not a valid enum value", path + 1, (int)val);
        } else if (!isfinite(val)) {
            emgss_io_fmt_g(num, val, 17);
            emgss__io_errf(x->err, "", 0, 0, "cfg field %s = %s: not a finite number", path + 1, num);
        } else {
            emgss_io_fmt_g(num, val, 17);
            range_text(col, x->c, rng, sizeof rng);
            emgss__io_errf(x->err, "", 0, 0, "cfg field %s = %s: out of range %s", path + 1, num, rng);
        }
        return 1;
    }
    return 0;
}

emgss_status emgss_model_check(const emgss_est_cfg *cfg, emgss_io_err *err)
{
    check_ctx x;
    char msg[256];
    const char *kn = NULL;
    if (!cfg) {
        emgss__io_errf(err, "", 0, 0, "no configuration given");
        return EMGSS_EINVAL;
    }
    x.c = cfg;
    x.err = err;
    /* the counts first: they size everything else */
    if (emgss__mf_visit(cfg, 0, check_line, &x)) return EMGSS_EINVAL;
    if (check_dims(cfg, msg, sizeof msg, &kn)) {
        emgss__io_errf(err, "", 0, 0, "cfg: %s", msg);
        return EMGSS_EINVAL;
    }
    if (emgss__mf_visit(cfg, 1, check_line, &x)) return EMGSS_EINVAL;
    for (unsigned ch = 0; ch < cfg->n_ch; ch++) {
        if (cfg->channels[ch].n_feat != cfg->n_feat) {
            emgss__io_errf(err, "", 0, 0, "cfg field channels[%u].n_feat = %u: must equal n_feat = %u", ch,
                           (unsigned)cfg->channels[ch].n_feat, (unsigned)cfg->n_feat);
            return EMGSS_EINVAL;
        }
    }
    if (emgss__mf_visit(cfg, 2, check_line, &x)) return EMGSS_EINVAL;
    return EMGSS_OK;
}

typedef struct copy_ctx {
    const emgss_est_cfg *src;
    emgss_est_cfg *dst;
} copy_ctx;

static int copy_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    copy_ctx *x = vctx;
    size_t nv = emgss__mf_n_values(k, x->src, i0);
    for (size_t v = 0; v < nv; v++) {
        size_t off = emgss__mf_offset(k, x->src, i0, i1, v);
        memcpy((char *)x->dst + off, (const char *)x->src + off, emgss__mf_size(emgss__mf_col_of(k, v)->t));
    }
    return 0;
}

emgss_status emgss_model_canonical(emgss_est_cfg *dst, const emgss_est_cfg *src)
{
    emgss_est_cfg *tmp;
    copy_ctx x;
    if (!dst || !src) return EMGSS_EINVAL;
    if (emgss_model_check(src, NULL) != EMGSS_OK) {
        memset(dst, 0, sizeof *dst);
        return EMGSS_EINVAL;
    }
    tmp = calloc(1, sizeof *tmp); /* ~30 kB: not on the stack of small threads */
    if (!tmp) return EMGSS_EIO;
    x.src = src;
    x.dst = tmp;
    emgss__mf_visit(src, -1, copy_line, &x);
    memcpy(dst, tmp, sizeof *tmp);
    free(tmp);
    return EMGSS_OK;
}

/* ================================================================================== writer */

#define COMMENT_COL 40u

typedef struct write_ctx {
    const emgss_est_cfg *c;
    emgss_io_writer *w;
} write_ctx;

/* Writes text as comment lines, each prefixed with prefix. */
static void put_comment_lines(emgss_io_writer *w, const char *prefix, const char *text)
{
    const char *p = text;
    while (*p) {
        const char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n && p[n - 1] == '\r') n--;
        if (n == 0) emgss_io_writer_puts(w, "#");
        else if (p[0] != '#') emgss_io_writer_puts(w, prefix);
        emgss_io_writer_write(w, p, n);
        emgss_io_writer_puts(w, "\n");
        if (!e) break;
        p = e + 1;
    }
}

static size_t put_index(emgss_io_writer *w, emgss__mf_dim d, size_t i)
{
    char b[32];
    int n;
    if (d == EMGSS__MF_D_NF) n = snprintf(b, sizeof b, ".%s", feat_names[i]);
    else n = snprintf(b, sizeof b, ".%zu", i);
    emgss_io_writer_write(w, b, (size_t)n);
    return (size_t)n;
}

static int write_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    write_ctx *x = vctx;
    emgss_io_writer *w = x->w;
    size_t nv = emgss__mf_n_values(k, x->c, i0), len;
    int single = k->idx[0] == EMGSS__MF_D_NONE; /* scalars and vectors: comment on the line */
    if (i0 == 0 && i1 == 0) {
        if (k->section) {
            emgss_io_writer_puts(w, "\n# ---- ");
            emgss_io_writer_puts(w, k->section);
            emgss_io_writer_puts(w, " ----\n");
        }
        if (!single) {
            put_comment_lines(w, "# ", k->help);
            if (k->cols) {
                for (unsigned ci = 0; ci < k->n_cols; ci++) {
                    emgss_io_writer_puts(w, "#   ");
                    emgss_io_writer_puts(w, k->cols[ci].name);
                    emgss_io_writer_puts(w, ": ");
                    emgss_io_writer_puts(w, k->cols[ci].unit);
                    emgss_io_writer_puts(w, "\n");
                }
            }
        }
    }
    emgss_io_writer_puts(w, k->key);
    len = strlen(k->key);
    if (k->idx[0] != EMGSS__MF_D_NONE) len += put_index(w, k->idx[0], i0);
    if (k->idx[1] != EMGSS__MF_D_NONE) len += put_index(w, k->idx[1], i1);
    emgss_io_writer_puts(w, " =");
    len += 2;
    for (size_t v = 0; v < nv; v++) {
        const emgss__mf_col *col = emgss__mf_col_of(k, v);
        char b[48];
        emgss__mf_format(col->t, emgss__mf_get(col->t, (const char *)x->c + emgss__mf_offset(k, x->c, i0, i1, v)), b);
        emgss_io_writer_puts(w, " ");
        emgss_io_writer_puts(w, b);
        len += 1 + strlen(b);
    }
    if (single) {
        char pad[COMMENT_COL];
        memset(pad, ' ', sizeof pad);
        emgss_io_writer_write(w, pad, len < COMMENT_COL ? COMMENT_COL - len : 1u);
        emgss_io_writer_puts(w, "# ");
        emgss_io_writer_puts(w, k->help);
    }
    emgss_io_writer_puts(w, "\n");
    return 0;
}

emgss_status emgss_model_write(const char *path, const emgss_est_cfg *cfg, const char *provenance,
                               emgss_io_err *err)
{
    emgss_io_writer w;
    write_ctx x;
    char head[256];
    emgss_status st;
    if (!path || !*path) {
        emgss__io_errf(err, "", 0, 0, "no output file name given");
        return EMGSS_EINVAL;
    }
    st = emgss_model_check(cfg, err);
    if (st != EMGSS_OK) {
        if (err) snprintf(err->path, sizeof err->path, "%s", path);
        return st;
    }
    st = emgss_io_writer_open(&w, path, err);
    if (st != EMGSS_OK) return st;
    snprintf(head, sizeof head,
             "emgss-model %u\n"
             "# emgss %s model file (format: docs/model-file.md); written with emgss_real = %s.\n"
             "# Units: SI; angles rad, velocities rad/s; EMG in the units of the calibration (mV for the CLI).\n",
             (unsigned)EMGSS_MODEL_FILE_VERSION, EMGSS_VERSION, EMGSS_REAL_IS_FLOAT ? "float" : "double");
    emgss_io_writer_puts(&w, head);
    if (provenance && *provenance) {
        emgss_io_writer_puts(&w, "#\n# provenance:\n");
        put_comment_lines(&w, "# ", provenance);
    }
    x.c = cfg;
    x.w = &w;
    emgss__mf_visit(cfg, -1, write_line, &x);
    emgss_io_writer_puts(&w, "\nend\n");
    return emgss_io_writer_close(&w, err);
}

/* ================================================================================== reader */

typedef struct mline {
    size_t line;            /* 1-based line number */
    const char *s;          /* start of the line */
    const char *e;          /* end of its content (comment and trailing blanks removed) */
    const char *key_s;      /* first character of the key */
    const char *idx_s[2];   /* first character of each index */
    const char *vals;       /* after '=' */
    size_t ki;              /* index into emgss__mf_keys */
    size_t i[2];
} mline;

typedef struct parser {
    const char *name;
    emgss_io_err *err;
    mline *lines;
    size_t n_lines;         /* key lines */
    size_t end_line;        /* line of `end` */
    size_t *seen;           /* [n_keys][cap0][cap1]: 1 + index into lines, 0 = not seen */
    size_t cap0, cap1;
    unsigned version;
    emgss_est_cfg *c;
} parser;

static int is_blank(int ch) { return ch == ' ' || ch == '\t'; }
static int is_digit(int ch) { return ch >= '0' && ch <= '9'; }
static int is_key_start(int ch) { return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_'; }
static int is_key_char(int ch) { return is_key_start(ch) || is_digit(ch); }

static size_t col_of(const mline *l, const char *p) { return (size_t)(p - l->s) + 1u; }

static emgss_status perr(parser *P, size_t line, size_t col, const char *fmt, ...) EMGSS__PRINTF(4, 5);
static emgss_status perr(parser *P, size_t line, size_t col, const char *fmt, ...)
{
    va_list ap;
    if (!P->err) return EMGSS_EPARSE;
    snprintf(P->err->path, sizeof P->err->path, "%s", P->name);
    P->err->line = line;
    P->err->column = col;
    va_start(ap, fmt);
    vsnprintf(P->err->message, sizeof P->err->message, fmt, ap);
    va_end(ap);
    return EMGSS_EPARSE;
}

/* The printed name of a line's key ("pair.3", "irl_lambda.0.wc") into buf. */
static void line_key(const mline *l, char *buf, size_t cap)
{
    const emgss__mf_key *k = &emgss__mf_keys[l->ki];
    size_t n = (size_t)snprintf(buf, cap, "%s", k->key);
    for (int j = 0; j < 2 && n < cap; j++) {
        if (k->idx[j] == EMGSS__MF_D_NONE) break;
        if (k->idx[j] == EMGSS__MF_D_NF) n += (size_t)snprintf(buf + n, cap - n, ".%s", feat_names[l->i[j]]);
        else n += (size_t)snprintf(buf + n, cap - n, ".%zu", l->i[j]);
    }
}

/* Index syntax of a key, for messages: "pair.K", "irl_lambda.C.FEAT". */
static void key_shape(const emgss__mf_key *k, char *buf, size_t cap)
{
    size_t n = (size_t)snprintf(buf, cap, "%s", k->key);
    for (int j = 0; j < 2 && n < cap; j++) {
        const char *nm;
        switch (k->idx[j]) {
        case EMGSS__MF_D_NONE: return;
        case EMGSS__MF_D_CH: nm = "C"; break;
        case EMGSS__MF_D_JOINT: nm = "J"; break;
        case EMGSS__MF_D_VJOINT: nm = "J"; break;
        case EMGSS__MF_D_PAIR: nm = "K"; break;
        case EMGSS__MF_D_NF: nm = "FEAT"; break;
        case EMGSS__MF_D_CHFEAT: nm = "F"; break;
        default: nm = "I"; break;
        }
        n += (size_t)snprintf(buf + n, cap - n, ".%s", nm);
    }
}

/* Finds the table entry for a base name with a given number of indices. */
static int find_key(const char *s, size_t n, size_t n_idx, size_t *ki, int *name_known)
{
    *name_known = 0;
    for (size_t i = 0; i < emgss__mf_n_keys; i++) {
        const emgss__mf_key *k = &emgss__mf_keys[i];
        size_t rank = (k->idx[0] != EMGSS__MF_D_NONE) + (k->idx[1] != EMGSS__MF_D_NONE);
        if (strlen(k->key) != n || memcmp(k->key, s, n) != 0) continue;
        *name_known = 1;
        if (rank == n_idx) { *ki = i; return 1; }
    }
    return 0;
}

/* Parses "key[.idx[.idx]] =" of line l. */
static emgss_status parse_key(parser *P, mline *l, const char *p)
{
    const char *ks = p, *seg[3];
    size_t seg_len[3], n_seg = 0, ki = 0;
    int known = 0;
    char shape[64];
    l->key_s = p;
    if (!is_key_start((unsigned char)*p))
        return perr(P, l->line, col_of(l, p), "expected a key (a name such as fs_hz or pair.0), found '%c'", *p);
    for (;;) {
        const char *s = p;
        while (p < l->e && is_key_char((unsigned char)*p)) p++;
        if (n_seg < 3) { seg[n_seg] = s; seg_len[n_seg] = (size_t)(p - s); }
        n_seg++;
        if (p < l->e && *p == '.') { p++; continue; }
        break;
    }
    if (!find_key(seg[0], seg_len[0], n_seg - 1, &ki, &known) || n_seg > 3) {
        if (!known) return perr(P, l->line, col_of(l, ks), "unknown key '%.*s'", (int)seg_len[0], seg[0]);
        /* the name exists with another number of indices: say which */
        {
            size_t msg = 0;
            char shapes[160];
            shapes[0] = '\0';
            for (size_t i = 0; i < emgss__mf_n_keys; i++)
                if (strlen(emgss__mf_keys[i].key) == seg_len[0] && memcmp(emgss__mf_keys[i].key, seg[0], seg_len[0]) == 0) {
                    key_shape(&emgss__mf_keys[i], shape, sizeof shape);
                    msg += (size_t)snprintf(shapes + msg, sizeof shapes - msg, "%s%s", msg ? " or " : "", shape);
                    if (msg >= sizeof shapes) break;
                }
            return perr(P, l->line, col_of(l, ks), "unknown key '%.*s': expected %s", (int)(p - ks), ks, shapes);
        }
    }
    l->ki = ki;
    {
        const emgss__mf_key *k = &emgss__mf_keys[ki];
        key_shape(k, shape, sizeof shape);
        for (size_t j = 0; j + 1 < n_seg; j++) {
            const char *s = seg[j + 1];
            size_t n = seg_len[j + 1], v = 0;
            l->idx_s[j] = s;
            if (k->idx[j] == EMGSS__MF_D_NF) {
                size_t f;
                for (f = 0; f < EMGSS_EST_NF; f++)
                    if (strlen(feat_names[f]) == n && memcmp(feat_names[f], s, n) == 0) break;
                if (f == EMGSS_EST_NF)
                    return perr(P, l->line, col_of(l, s), "bad index '%.*s' in %s: FEAT is rms, wc or mav",
                                (int)n, s, shape);
                v = f;
            } else {
                size_t i;
                if (n == 0) return perr(P, l->line, col_of(l, s), "missing index in %s", shape);
                for (i = 0; i < n; i++) {
                    if (!is_digit((unsigned char)s[i]))
                        return perr(P, l->line, col_of(l, s), "bad index '%.*s' in %s: expected a number",
                                    (int)n, s, shape);
                    if (v < 100000u) v = v * 10u + (size_t)(s[i] - '0');
                }
                if (v >= dim_cap(k->idx[j]))
                    return perr(P, l->line, col_of(l, s), "index %zu out of range in %s: at most %zu", v,
                                shape, dim_cap(k->idx[j]) - 1u);
            }
            l->i[j] = v;
        }
    }
    {
        const char *key_end = p;
        while (p < l->e && is_blank((unsigned char)*p)) p++;
        if (p >= l->e || *p != '=')
            return perr(P, l->line, col_of(l, p), "expected '=' after the key '%.*s'", (int)(key_end - ks), ks);
    }
    l->vals = p + 1;
    return EMGSS_OK;
}

/* Dynamic index bounds: indices that fit the capacity but not this model's counts. */
static emgss_status check_index(parser *P, const mline *l)
{
    const emgss__mf_key *k = &emgss__mf_keys[l->ki];
    char shape[64];
    for (int j = 0; j < 2; j++) {
        size_t n;
        if (k->idx[j] == EMGSS__MF_D_NONE) break;
        n = emgss__mf_dim_count(k->idx[j], P->c, l->i[0]);
        if (l->i[j] >= n) {
            key_shape(k, shape, sizeof shape);
            if (n == 0)
                return perr(P, l->line, col_of(l, l->idx_s[j]), "index %zu out of range in %s: there are none (%s = 0)",
                            l->i[j], shape, dim_what(k->idx[j]));
            return perr(P, l->line, col_of(l, l->idx_s[j]), "index %zu out of range in %s: 0..%zu (%s = %zu)",
                        l->i[j], shape, n - 1u, dim_what(k->idx[j]), n);
        }
    }
    return EMGSS_OK;
}

/* v rounded to emgss_real (and back), +-inf when it does not fit (no undefined conversion). */
static double round_to_real(double v)
{
#if EMGSS_REAL_IS_FLOAT
    if (fabs(v) > (double)FLT_MAX) return v > 0 ? HUGE_VAL : -HUGE_VAL;
#endif
    return (double)(emgss_real)v;
}

/* First value of a line (after '=' and blanks). */
static const char *first_value(const mline *l)
{
    const char *q = l->vals;
    while (q < l->e && is_blank((unsigned char)*q)) q++;
    return q;
}

/* Parses and stores the values of line l into P->c. */
static emgss_status parse_values(parser *P, const mline *l)
{
    const emgss__mf_key *k = &emgss__mf_keys[l->ki];
    size_t nv = emgss__mf_n_values(k, P->c, l->i[0]), got = 0;
    const char *p = l->vals;
    char kname[64];
    line_key(l, kname, sizeof kname);
    for (;;) {
        const char *s, *e;
        const emgss__mf_col *col;
        char vname[48], rng[96];
        double v;
        while (p < l->e && is_blank((unsigned char)*p)) p++;
        if (p >= l->e) break;
        s = p;
        while (p < l->e && !is_blank((unsigned char)*p)) p++;
        e = p;
        if (got >= nv) {
            if (k->rep != EMGSS__MF_D_NONE)
                return perr(P, l->line, col_of(l, s), "too many values for '%s': expected %zu (%s)", kname, nv,
                            dim_what(k->rep));
            return perr(P, l->line, col_of(l, s), "too many values for '%s': expected %zu", kname, nv);
        }
        col = emgss__mf_col_of(k, got);
        value_name(k, col, vname, sizeof vname);
        if (is_enum(col->t)) {
            size_t i, ne = enum_count(col->t);
            for (i = 0; i < ne; i++) {
                const char *nm = emgss__mf_enum_name(col->t, i);
                if (strlen(nm) == (size_t)(e - s) && memcmp(nm, s, (size_t)(e - s)) == 0) break;
            }
            if (i == ne) {
                char opts[128];
                size_t o = 0;
                opts[0] = '\0';
                for (size_t j = 0; j < ne; j++)
                    o += (size_t)snprintf(opts + o, sizeof opts - o, "%s%s", j ? ", " : "", emgss__mf_enum_name(col->t, j));
                return perr(P, l->line, col_of(l, s), "bad value '%.*s' for %s: expected one of %s", (int)(e - s), s,
                            vname, opts);
            }
            v = (double)i;
        } else {
            if (!parse_num(s, e, &v))
                return perr(P, l->line, col_of(l, s), "non-numeric value '%.*s' for %s%s%s", (int)(e - s), s, vname,
                            k->cols ? " of " : "", k->cols ? kname : "");
            if (is_int(col->t) && v != floor(v))
                return perr(P, l->line, col_of(l, s), "%s = %.*s: expected an integer", vname, (int)(e - s), s);
            if (col->t == EMGSS__MF_REAL) v = round_to_real(v); /* the stored value is what is checked */
            if (!in_range(col, P->c, v)) {
                range_text(col, P->c, rng, sizeof rng);
                if (!isfinite(v))
                    return perr(P, l->line, col_of(l, s), "%s = %.*s out of range: not a finite %s", vname,
                                (int)(e - s), s, col->t == EMGSS__MF_REAL && EMGSS_REAL_IS_FLOAT ? "float" : "double");
                return perr(P, l->line, col_of(l, s), "%s = %.*s out of range %s", vname, (int)(e - s), s, rng);
            }
        }
        set_value(col->t, (char *)P->c + emgss__mf_offset(k, P->c, l->i[0], l->i[1], got), v);
        got++;
    }
    if (got < nv) {
        if (k->rep != EMGSS__MF_D_NONE)
            return perr(P, l->line, col_of(l, l->e), "too few values for '%s': %zu of %zu (%s)", kname, got, nv,
                        dim_what(k->rep));
        {
            const emgss__mf_col *col = emgss__mf_col_of(k, got);
            return perr(P, l->line, col_of(l, l->e), "too few values for '%s': %zu of %zu (missing %s)", kname, got,
                        nv, col->name);
        }
    }
    return EMGSS_OK;
}

static size_t *seen_at(parser *P, size_t ki, size_t i0, size_t i1)
{
    return &P->seen[(ki * P->cap0 + i0) * P->cap1 + i1];
}

/* Missing keys of a phase (after its lines are read). */
static emgss_status check_missing(parser *P, unsigned phase)
{
    for (size_t ki = 0; ki < emgss__mf_n_keys; ki++) {
        const emgss__mf_key *k = &emgss__mf_keys[ki];
        size_t n0, n1;
        if (k->phase != phase || k->since > P->version) continue;
        n0 = k->idx[0] == EMGSS__MF_D_NONE ? 1 : emgss__mf_dim_count(k->idx[0], P->c, 0);
        for (size_t i0 = 0; i0 < n0; i0++) {
            n1 = k->idx[1] == EMGSS__MF_D_NONE ? 1 : emgss__mf_dim_count(k->idx[1], P->c, i0);
            for (size_t i1 = 0; i1 < n1; i1++) {
                if (*seen_at(P, ki, i0, i1)) continue;
                {
                    mline tmp;
                    char kname[64], why[96];
                    memset(&tmp, 0, sizeof tmp);
                    tmp.ki = ki;
                    tmp.i[0] = i0;
                    tmp.i[1] = i1;
                    line_key(&tmp, kname, sizeof kname);
                    why[0] = '\0';
                    if (k->idx[1] == EMGSS__MF_D_CHFEAT)
                        snprintf(why, sizeof why, " (the channel's n_feat = %zu)", n1);
                    else if (k->idx[1] == EMGSS__MF_D_NF)
                        snprintf(why, sizeof why, " (one line per channel C < n_ch = %zu and feature rms, wc, mav)", n0);
                    else if (k->idx[0] != EMGSS__MF_D_NONE)
                        snprintf(why, sizeof why, " (%s = %zu)", dim_what(k->idx[0]), n0);
                    return perr(P, P->end_line, 1, "missing key '%s'%s", kname, why);
                }
            }
        }
    }
    return EMGSS_OK;
}

static emgss_status run_phase(parser *P, unsigned phase)
{
    emgss_status st;
    for (size_t i = 0; i < P->n_lines; i++) {
        const mline *l = &P->lines[i];
        if (emgss__mf_keys[l->ki].phase != phase) continue;
        if ((st = check_index(P, l)) != EMGSS_OK) return st;
        if ((st = parse_values(P, l)) != EMGSS_OK) return st;
    }
    return check_missing(P, phase);
}

/* Line of the (first) key line with base name `key` and no index, for cross-field messages. */
static const mline *find_line(const parser *P, const char *key)
{
    for (size_t i = 0; i < P->n_lines; i++)
        if (strcmp(emgss__mf_keys[P->lines[i].ki].key, key) == 0) return &P->lines[i];
    return NULL;
}

/* Content end of a line: before a '#' comment, without trailing blanks. */
static const char *content_end(const char *s, const char *e)
{
    const char *h;
    if (e <= s) return s;
    h = memchr(s, '#', (size_t)(e - s));
    if (h) e = h;
    while (e > s && is_blank((unsigned char)e[-1])) e--;
    return e;
}

/* Is there an `end` line after line 1? (Checked before the keys, so that a cut-off file is
 * reported as truncated rather than by whatever its last partial line looks like.) */
static int has_end_line(const char *p, const char *end)
{
    const char *nl = memchr(p, '\n', (size_t)(end - p));
    while (nl) {
        const char *q = nl + 1, *le, *ce;
        nl = memchr(q, '\n', (size_t)(end - q));
        le = nl ? nl : end;
        if (le > q && le[-1] == '\r') le--;
        ce = content_end(q, le);
        while (q < ce && is_blank((unsigned char)*q)) q++;
        if (ce - q == 3 && memcmp(q, "end", 3) == 0) return 1;
    }
    return 0;
}

static emgss_status parse_text(parser *P, const char *text, size_t len)
{
    const char *p = text, *end = text + len;
    size_t line_no = 0, n_alloc = 0;
    int have_magic = 0, have_end = 0;
    emgss_status st;
    const char *nul;

    if (len == 0) return perr(P, 0, 0, "empty file: not an emgss model file (expected 'emgss-model %u')",
                              (unsigned)EMGSS_MODEL_FILE_VERSION);
    nul = memchr(text, '\0', len);
    if (nul) {
        size_t ln = 1, cl = 1;
        for (const char *q = text; q < nul; q++) {
            if (*q == '\n') { ln++; cl = 1; } else cl++;
        }
        return perr(P, ln, cl, "NUL byte: not a text file");
    }
    if (len >= 3 && memcmp(p, "\xEF\xBB\xBF", 3) == 0) p += 3; /* UTF-8 BOM */

    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        const char *le = nl ? nl : end, *ce, *q;
        mline l;
        line_no++;
        if (le > p && le[-1] == '\r') le--;
        memset(&l, 0, sizeof l);
        l.line = line_no;
        l.s = (line_no == 1 && p != text) ? text : p; /* columns count the BOM bytes */
        ce = content_end(p, le);
        l.e = ce;
        q = p;
        while (q < ce && is_blank((unsigned char)*q)) q++;
        if (!have_magic) {
            /* line 1: "emgss-model N" exactly (a comment may follow) */
            static const char magic[] = "emgss-model";
            const char *v;
            unsigned long ver = 0;
            if (line_no != 1 || (size_t)(ce - q) < sizeof magic - 1 || memcmp(q, magic, sizeof magic - 1) != 0 ||
                (q + sizeof magic - 1 < ce && !is_blank((unsigned char)q[sizeof magic - 1])))
                return perr(P, 1, 1, "not an emgss model file: expected 'emgss-model %u' as the first line",
                            (unsigned)EMGSS_MODEL_FILE_VERSION);
            v = q + sizeof magic - 1;
            while (v < ce && is_blank((unsigned char)*v)) v++;
            if (v == ce) return perr(P, 1, col_of(&l, v), "missing model-file version after 'emgss-model'");
            {
                const char *d = v;
                while (d < ce && is_digit((unsigned char)*d)) {
                    if (ver < 100000ul) ver = ver * 10ul + (unsigned long)(*d - '0');
                    d++;
                }
                if (d == v || d != ce)
                    return perr(P, 1, col_of(&l, v), "bad model-file version '%.*s': expected a whole number",
                                (int)(ce - v), v);
            }
            if (ver == 0 || ver > EMGSS_MODEL_FILE_VERSION)
                return perr(P, 1, col_of(&l, v), "unsupported model-file version %lu: this emgss reads versions 1..%u%s",
                            ver, (unsigned)EMGSS_MODEL_FILE_VERSION, ver > EMGSS_MODEL_FILE_VERSION ? " (a newer emgss wrote it)" : "");
            P->version = (unsigned)ver;
            have_magic = 1;
            if (!has_end_line(p, end)) {
                /* the position just past the last byte */
                size_t ln = 1, cl = 1;
                for (const char *q2 = p; q2 < end; q2++) {
                    if (*q2 == '\n') { ln++; cl = 1; } else cl++;
                }
                return perr(P, ln, cl, "truncated file: no closing 'end' line (the file ends at line %zu)",
                            cl == 1 && ln > 1 ? ln - 1 : ln);
            }
        } else if (q == ce) {
            /* blank or comment line */
        } else if (have_end) {
            return perr(P, line_no, col_of(&l, q), "text after 'end' (the model ends at line %zu)", P->end_line);
        } else if ((size_t)(ce - q) == 3 && memcmp(q, "end", 3) == 0) {
            have_end = 1;
            P->end_line = line_no;
        } else {
            if (P->n_lines == n_alloc) {
                size_t nn = n_alloc ? 2 * n_alloc : 256;
                mline *nl2 = realloc(P->lines, nn * sizeof *nl2);
                if (!nl2) return perr(P, 0, 0, "out of memory");
                P->lines = nl2;
                n_alloc = nn;
            }
            if ((st = parse_key(P, &l, q)) != EMGSS_OK) return st;
            {
                size_t *s = seen_at(P, l.ki, l.i[0], l.i[1]);
                if (*s) {
                    char kname[64];
                    line_key(&l, kname, sizeof kname);
                    return perr(P, line_no, col_of(&l, q), "duplicate key '%s' (first given on line %zu)", kname,
                                P->lines[*s - 1].line);
                }
                *s = P->n_lines + 1;
            }
            P->lines[P->n_lines++] = l;
        }
        if (!nl) break;
        p = nl + 1;
    }
    if (!have_end) return perr(P, line_no, 1, "truncated file: no closing 'end' line"); /* not reached */

    /* phase 0: the scalars, which give every count */
    if ((st = run_phase(P, 0)) != EMGSS_OK) return st;
    {
        char msg[256];
        const char *kn = NULL;
        if (check_dims(P->c, msg, sizeof msg, &kn)) {
            const mline *l = find_line(P, kn);
            return perr(P, l ? l->line : P->end_line, l ? col_of(l, first_value(l)) : 1u, "%s", msg);
        }
    }
    /* phase 1: channel headers (they size the channels' coefficient rows) */
    if ((st = run_phase(P, 1)) != EMGSS_OK) return st;
    for (size_t i = 0; i < P->n_lines; i++) {
        const mline *l = &P->lines[i];
        const emgss__mf_key *k = &emgss__mf_keys[l->ki];
        if (k->phase == 1 && P->c->channels[l->i[0]].n_feat != P->c->n_feat) {
            /* column of the 4th value (n_feat) */
            const char *q = l->vals;
            for (int t = 0; t < 4; t++) {
                while (q < l->e && is_blank((unsigned char)*q)) q++;
                if (t < 3) while (q < l->e && !is_blank((unsigned char)*q)) q++;
            }
            return perr(P, l->line, col_of(l, q), "n_feat = %u of channel.%zu must equal n_feat = %u",
                        (unsigned)P->c->channels[l->i[0]].n_feat, l->i[0], (unsigned)P->c->n_feat);
        }
    }
    /* phase 2: everything else */
    return run_phase(P, 2);
}

emgss_status emgss_model_parse(const char *text, size_t len, const char *name, emgss_est_cfg *cfg,
                               emgss_io_err *err)
{
    parser P;
    emgss_status st;
    memset(&P, 0, sizeof P);
    P.name = name ? name : "<memory>";
    P.err = err;
    if (!cfg || (!text && len)) {
        emgss__io_errf(err, P.name, 0, 0, "no configuration or text given");
        return EMGSS_EINVAL;
    }
    P.cap0 = EMGSS_UKF_MAX_M > EMGSS_DYN_MAX_PAIRS ? EMGSS_UKF_MAX_M : EMGSS_DYN_MAX_PAIRS;
    if (P.cap0 < EMGSS_UKF_MAX_N) P.cap0 = EMGSS_UKF_MAX_N;
    if (P.cap0 < EMGSS_EST_MAX_CH) P.cap0 = EMGSS_EST_MAX_CH;
    P.cap1 = EMGSS_EST_NF > EMGSS_DYN_MAX_FEAT ? EMGSS_EST_NF : EMGSS_DYN_MAX_FEAT;
    P.seen = calloc(emgss__mf_n_keys * P.cap0 * P.cap1, sizeof *P.seen);
    P.c = calloc(1, sizeof *P.c);
    if (!P.seen || !P.c) {
        st = perr(&P, 0, 0, "out of memory");
    } else {
        st = parse_text(&P, text, len);
        if (st == EMGSS_OK) memcpy(cfg, P.c, sizeof *cfg);
    }
    free(P.seen);
    free(P.c);
    free(P.lines);
    return st;
}

emgss_status emgss_model_read(const char *path, emgss_est_cfg *cfg, emgss_io_err *err)
{
    FILE *fp;
    char *buf = NULL;
    size_t len = 0, cap = 0;
    emgss_status st;
    int is_stdin;
    if (!path || !*path || !cfg) {
        emgss__io_errf(err, path ? path : "", 0, 0, "no model file name or configuration given");
        return EMGSS_EINVAL;
    }
    is_stdin = strcmp(path, "-") == 0;
    fp = is_stdin ? stdin : fopen(path, "rb");
    if (!fp) {
        emgss__io_errf(err, path, 0, 0, "cannot open: %s", strerror(errno));
        return EMGSS_EIO;
    }
    for (;;) {
        size_t n;
        if (len == cap) {
            size_t nc = cap ? 2 * cap : 65536;
            char *nb;
            if (cap >= EMGSS_MODEL_FILE_MAX_BYTES) {
                emgss__io_errf(err, path, 0, 0, "file larger than %u bytes: not a model file",
                               (unsigned)EMGSS_MODEL_FILE_MAX_BYTES);
                free(buf);
                if (!is_stdin) fclose(fp);
                return EMGSS_EPARSE;
            }
            nb = realloc(buf, nc);
            if (!nb) {
                emgss__io_errf(err, path, 0, 0, "out of memory");
                free(buf);
                if (!is_stdin) fclose(fp);
                return EMGSS_EIO;
            }
            buf = nb;
            cap = nc;
        }
        n = fread(buf + len, 1, cap - len, fp);
        len += n;
        if (n == 0) break;
    }
    if (ferror(fp)) {
        emgss__io_errf(err, path, 0, 0, "read error: %s", strerror(errno));
        free(buf);
        if (!is_stdin) fclose(fp);
        return EMGSS_EIO;
    }
    if (!is_stdin) fclose(fp);
    st = emgss_model_parse(buf, len, path, cfg, err);
    free(buf);
    return st;
}
