/* SPDX-License-Identifier: MIT */
/* model_file_keys.c: the one table of emgss_est_cfg fields (model_file_internal.h) and its helpers: counts, offsets, values, ranges, formatting. */
#include <float.h>
#include <math.h>
#include <stdio.h>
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
    SCALAR(n_pairs, T(U8), 1, EMGSS_EST_MAX_PAIRS, 0u, NULL, "muscle-joint pairs 1..32"),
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
    /* the kernel angle read-out (model-file version 8, kread.h) */
    {"kread_n_k", "kread.n_k", NOIDX, OFF(kread.n_k), {0, 0}, NULL, 0,
     {"kread_n_k", "", T(U8), 0, 0, 255, 0u, NULL}, D(NONE), 0, 8, NULL,
     "prototypes of the kernel angle read-out, 0 = off (files before version 8: 0); it replaces the "
     "ridge angle read-out (needs ridge_n_lags > 0)"},
    {"kread_n_lags", "kread.n_lags", NOIDX, OFF(kread.n_lags), {0, 0}, NULL, 0,
     {"kread_n_lags", "", T(U8), 0, 0, 255, 0u, NULL}, D(NONE), 0, 8, NULL,
     "lags of its input (>= 1 when kread_n_k > 0)"},
    {"kread_lag_step", "kread.lag_step", NOIDX, OFF(kread.lag_step), {0, 0}, NULL, 0,
     {"kread_lag_step", "", T(U8), 0, 0, 255, 0u, NULL}, D(NONE), 0, 8, NULL, "frames between its lags"},
    {"kread_wt", "kread.wt", {D(KLAG), D(NONE)}, OFF(kread.wt), {0, 0}, NULL, 0,
     {"wt", "", T(REAL), 0, 0, BIG, 0u, NULL}, D(KCH), 2, 8, NULL,
     "kread_wt.L = n_ch n_feat weights of lag L (only when kread_n_k > 0): d_k = sum_i wt_i "
     "(log(max(feature_i, 1e-6)) - c_k,i)^2, i lag-major over (lag, channel, feature)"},
    {"kread_b", "kread.b", {D(KONE), D(NONE)}, OFF(kread.b), {0, 0}, NULL, 0,
     {"b", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(KPROTO), 2, 8, NULL,
     "kread_b.0 = b_0 .. b_{K-1} (only when kread_n_k > 0): the prototypes' log prior weights"},
    {"kread_c", "kread.c[%u]", {D(KPROTO), D(NONE)}, OFF(kread.c), {sizeof(emgss_real) * EMGSS_KREAD_DIM_LEN, 0},
     NULL, 0, {"c", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(KIN), 2, 8, NULL,
     "kread_c.K = prototype K, kread_n_lags n_ch n_feat log-features, i as kread_wt"},
    {"kread_y", "kread.y[%u]", {D(KPROTO), D(NONE)}, OFF(kread.y), {sizeof(emgss_real) * EMGSS_MAX_JOINTS, 0},
     NULL, 0, {"y", "", T(REAL), 0, -BIG, BIG, 0u, NULL}, D(JOINT), 2, 8, NULL,
     "kread_y.K = n_joints angles (rad) of prototype K: theta_j = sum_k exp(b_k - d_k) y_k,j / "
     "sum_k exp(b_k - d_k)"},
    /* ---- joint limits ---- */
    VECTOR(theta_min_rad, T(REAL), D(JOINT), -BIG, BIG, 0u, "joint limits", "rad, n_joints values"),
    VECTOR(theta_max_rad, T(REAL), D(JOINT), -BIG, BIG, 0u, NULL, "rad, n_joints values (> theta_min_rad)"),
    /* ---- channel health ---- */
    SCALAR(flat_rms, T(REAL), 0, BIG, 0u, "channel health (raw input)",
           "input units: band-passed RMS below this = flat channel; 0 = off"),
    SCALAR(sat_abs, T(REAL), 0, BIG, 0u, NULL, "input units: |raw| at or above this = saturated; 0 = off"),
    SCALAR(fault_hold_frames, T(U16), 0, 65535, 0u, NULL, "frames a channel stays masked after a fault"),
    SCALAR(open_loop, T(U8), 0, 1, 0u, NULL, "1: predict only (the open-loop HMM baseline)"),
    /* ---- the calibrated angle sd (model-file version 6) ---- */
    {"var_scale", "var_scale", NOIDX, OFF(var_scale), {0, 0}, NULL, 0,
     {"var_scale", "", T(REAL), 0, 0, BIG, 0u, NULL}, D(JOINT), 2, 6, "the calibrated angle sd",
     "n_joints values >= 0: angle_var_j = var_scale_j P_jj + var_floor_rad2_j (P_jj the UKF's posterior "
     "angle variance); 0 is read as 1 (files before version 6: 0, the UKF's own variance)"},
    {"var_floor_rad2", "var_floor_rad2", NOIDX, OFF(var_floor_rad2), {0, 0}, NULL, 0,
     {"var_floor_rad2", "", T(REAL), 0, 0, BIG, 0u, NULL}, D(JOINT), 2, 6, NULL,
     "rad^2, n_joints values >= 0: the floor of the reported angle variance (files before version 6: 0)"},
    {"var_cap_rad2", "var_cap_rad2", NOIDX, OFF(var_cap_rad2), {0, 0}, NULL, 0,
     {"var_cap_rad2", "", T(REAL), 0, 0, BIG, 0u, NULL}, D(JOINT), 2, 9, NULL,
     "rad^2, n_joints values >= 0: the largest reported angle variance, 0 = no cap (calibration: the "
     "training angles' variance about their mean; files before version 9: 0)"},
    {"unsure_sd_rad", "unsure_sd_rad", NOIDX, OFF(unsure_sd_rad), {0, 0}, NULL, 0,
     {"unsure_sd_rad", "", T(REAL), 0, 0, BIG, 0u, NULL}, D(NONE), 2, 6, NULL,
     "rad, >= 0: the flag EMGSS_EST_FLAG_UNSURE is set in a frame whose sd sqrt(angle_var) of some joint "
     "exceeds it; 0 = off (files before version 6: 0)"},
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
    case EMGSS__MF_D_KONE: return c->kread.n_k ? 1u : 0u;
    case EMGSS__MF_D_KLAG: return c->kread.n_k ? c->kread.n_lags : 0u;
    case EMGSS__MF_D_KCH: return c->kread.n_k ? (size_t)c->n_ch * c->n_feat : 0u;
    case EMGSS__MF_D_KIN: return c->kread.n_k ? (size_t)c->kread.n_lags * c->n_ch * c->n_feat : 0u;
    case EMGSS__MF_D_KPROTO: return c->kread.n_k;
    }
    return 0;
}

/* Capacity of a dimension: indices beyond it can never be valid. */
size_t emgss__mf_dim_cap(emgss__mf_dim d)
{
    switch (d) {
    case EMGSS__MF_D_NONE: return 1;
    case EMGSS__MF_D_CH: return EMGSS_EST_MAX_CH;
    case EMGSS__MF_D_JOINT: return EMGSS_EST_MAX_JOINTS;
    case EMGSS__MF_D_PAIR: return EMGSS_EST_MAX_PAIRS;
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
    case EMGSS__MF_D_KONE: return 1;
    case EMGSS__MF_D_KLAG: return EMGSS_KREAD_DIM_LEN;
    case EMGSS__MF_D_KCH: return EMGSS_KREAD_DIM_LEN;
    case EMGSS__MF_D_KIN: return EMGSS_KREAD_DIM_LEN;
    case EMGSS__MF_D_KPROTO: return EMGSS_KREAD_K_LEN;
    }
    return 0;
}

/* What a dimension counts, for messages. */
const char *emgss__mf_dim_what(emgss__mf_dim d)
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
    case EMGSS__MF_D_KONE: return "1 with kread_n_k > 0, else 0";
    case EMGSS__MF_D_KLAG: return "kread_n_lags with kread_n_k > 0, else 0";
    case EMGSS__MF_D_KCH: return "n_ch n_feat with kread_n_k > 0, else 0";
    case EMGSS__MF_D_KIN: return "kread_n_lags n_ch n_feat with kread_n_k > 0, else 0";
    case EMGSS__MF_D_KPROTO: return "kread_n_k";
    case EMGSS__MF_D_NONE: break;
    }
    return "";
}

const char *const emgss__mf_feat_names[EMGSS_EST_NF] = {"rms", "wc", "mav"};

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
void emgss__mf_set(emgss__mf_vt t, void *p, double v)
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

size_t emgss__mf_enum_count(emgss__mf_vt t)
{
    const char *const *n = enum_table(t, 0);
    size_t i = 0;
    while (n && n[i]) i++;
    return i;
}

const char *emgss__mf_enum_name(emgss__mf_vt t, size_t i)
{
    return i < emgss__mf_enum_count(t) ? enum_table(t, 0)[i] : NULL;
}

const char *emgss__mf_enum_cname(emgss__mf_vt t, size_t i)
{
    return i < emgss__mf_enum_count(t) ? enum_table(t, 1)[i] : NULL;
}

int emgss__mf_is_enum(emgss__mf_vt t) { return t == EMGSS__MF_INPUT || t == EMGSS__MF_INTEG || t == EMGSS__MF_SIGMA; }
int emgss__mf_is_int(emgss__mf_vt t) { return t == EMGSS__MF_U8 || t == EMGSS__MF_U16 || t == EMGSS__MF_U32; }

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
int emgss__mf_parse_num(const char *s, const char *e, double *out)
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
        if (!emgss__mf_parse_num(buf, buf + n, &r)) continue;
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
    if (emgss__mf_is_enum(t)) {
        const char *nm = emgss__mf_enum_name(t, (size_t)v);
        snprintf(buf, 48, "%s", nm ? nm : "?");
    } else if (emgss__mf_is_int(t)) {
        snprintf(buf, 48, "%lu", (unsigned long)v);
    } else {
        fmt_real(buf, v, t == EMGSS__MF_REAL && EMGSS_REAL_IS_FLOAT);
    }
}

/* ======================================================================= checking a value */

/* Range as text: "1..16", "(-1, 1)", ">= 0", "> 0", "any finite value". */
void emgss__mf_range_text(const emgss__mf_col *col, const emgss_est_cfg *c, char *buf, size_t cap)
{
    double lo = col->lo, hi = col->hi;
    char a[32], b[32];
    if (col->flags & EMGSS__MF_HI_CH) hi = (double)c->n_ch - 1.0;
    if (col->flags & EMGSS__MF_HI_JOINT) hi = (double)c->n_joints - 1.0;
    if (emgss__mf_is_int(col->t)) {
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
int emgss__mf_in_range(const emgss__mf_col *col, const emgss_est_cfg *c, double v)
{
    double lo = col->lo, hi = col->hi;
    if (!isfinite(v)) return 0;
    if (col->flags & EMGSS__MF_HI_CH) hi = (double)c->n_ch - 1.0;
    if (col->flags & EMGSS__MF_HI_JOINT) hi = (double)c->n_joints - 1.0;
    if ((col->flags & EMGSS__MF_LO_OPEN) ? !(v > lo) : !(v >= lo)) return 0;
    if ((col->flags & EMGSS__MF_HI_OPEN) ? !(v < hi) : !(v <= hi)) return 0;
    return 1;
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

