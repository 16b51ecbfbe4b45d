/* SPDX-License-Identifier: MIT */
/* dynamics.h: multi-joint, multi-muscle sEMG state-space model f, h (Xi 2021, eqs. 12, 14, 18-21). */
#ifndef EMGSS_DYNAMICS_H
#define EMGSS_DYNAMICS_H

/**
 * @file
 * The paper's one-joint model (Xi et al. 2021, eqs. 12, 14, 18-21), generalised to
 * n_joints = 1..4 joints, n_muscles = 1..16 muscles and n_channels = 0..16 EMG channels.
 *
 * State (3 per joint, joint-major): x = [thdd_0, thd_0, th_0, thdd_1, thd_1, th_1, ...]
 * in rad/s^2, rad/s, rad. Input u = [a_0 .. a_{n_muscles-1}], muscle activations (0..1).
 *
 * Acceleration of joint j (continuous time, eq. 12 summed over the muscle-joint pairs p
 * that act on j; m = muscle of p, o = its other joint if p is coupled):
 *
 *     A_j(th, thd, a) = sum_p [ (s0 + s1 th_j + s2 th_j^2 + sx1 th_o + sx2 th_o^2 + sx3 th_j th_o) a_m
 *                             + s3 exp(s4 th_j + s4x th_o) ]
 *                       - s5_j sin(th_j) - d_j thd_j
 *
 * (the sx and s4x terms only for coupled pairs; d_j = 0 by default). Discrete step of length
 * T = dt_s, integrator EMGSS_DYN_EULER_PAPER (eq. 14, default; right-hand sides use x_k):
 *
 *     thdd_{k+1} = A(th_k, thd_k, a_k),  thd_{k+1} = thd_k + thdd_k T,  th_{k+1} = th_k + thd_k T
 *
 * or EMGSS_DYN_SEMI_IMPLICIT (symplectic Euler):
 *
 *     thdd_{k+1} = A(th_k, thd_k, a_k),  thd_{k+1} = thd_k + thdd_{k+1} T,  th_{k+1} = th_k + thd_{k+1} T
 *
 * Measurement (eq. 18 per feature): channel c gives n_feat (1 or 2, e.g. RMS then WC) values,
 * z stacked channel-major: z = [ch0 f0, ch0 f1, ch1 f0, ...]. With coefficient row k = c[f]:
 *   one joint a:   z = k0 + k1 thd_a + k2 th_a + k3 thd_a^2 + k4 th_a^2 + k5 thd_a th_a    (eq. 18)
 *   two joints a,b: z = (the above) + k6 thd_b + k7 th_b + k8 thd_b^2 + k9 th_b^2 + k10 thd_b th_b
 *                       + k11 th_a th_b
 * where a = joint[0], b = joint[1].
 *
 * Signs: positive theta, torque and acceleration point the same way (flexion positive,
 * docs/model.md); a pair's coefficients carry the sign of its action, so a flexor's s0 > 0
 * and an extensor's s0 < 0 under that convention; gravity is -s5 sin(theta), s5 >= 0 pulls
 * theta back to 0.
 *
 * The model object holds the counts and borrows the cfg's joints, pairs and channels (they
 * must outlive it; no heap); after a successful init, f, h and the regressors only read it,
 * so one model may serve many filters and threads.
 */

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define EMGSS_DYN_MAX_JOINTS   4u
#define EMGSS_DYN_MAX_MUSCLES  16u
#define EMGSS_DYN_MAX_PAIRS    32u  /**< muscle-joint pairs (e.g. 16 two-joint muscles) */
#define EMGSS_DYN_MAX_CHANNELS 16u
#define EMGSS_DYN_MAX_FEAT     2u   /**< features per channel */
#define EMGSS_DYN_CH_NCOEF     12u  /**< coefficients per feature (two-joint layout) */
#define EMGSS_DYN_MAX_STATE    (3u * EMGSS_DYN_MAX_JOINTS)
#define EMGSS_DYN_MAX_MEAS     (EMGSS_DYN_MAX_FEAT * EMGSS_DYN_MAX_CHANNELS)
/** Accel-regressor columns for one joint: 7 per pair (coupled) + 1 gravity column. */
#define EMGSS_DYN_MAX_REG      (7u * EMGSS_DYN_MAX_PAIRS + 1u)
/** Length of the eq.-18 regressor for a channel on 1 or 2 joints (6 or 12). */
#define EMGSS_DYN_MEAS_REG_LEN(n_joints) ((n_joints) == 2u ? 12u : 6u)

typedef enum emgss_dyn_integrator {
    EMGSS_DYN_EULER_PAPER = 0,   /**< eq. 14 exactly (default) */
    EMGSS_DYN_SEMI_IMPLICIT = 1  /**< symplectic Euler: velocity first, then angle with the new velocity */
} emgss_dyn_integrator;

/** One muscle acting on one joint. Zero-initialised optional fields give the paper's term. */
typedef struct emgss_dyn_pair {
    uint8_t muscle;      /**< 0..n_muscles-1 (its activation is u[muscle]) */
    uint8_t joint;       /**< 0..n_joints-1 */
    emgss_real s0;       /**< rad/s^2 per unit activation (eq. 12) */
    emgss_real s1;       /**< rad/s^2 per rad */
    emgss_real s2;       /**< rad/s^2 per rad^2 */
    emgss_real s3;       /**< rad/s^2, passive amplitude */
    emgss_real s4;       /**< 1/rad, passive exponent */
    /* Optional coupling to a second joint (two-joint muscles whose l_mt depends on both
     * angles); ignored unless coupled != 0. */
    uint8_t coupled;     /**< 0 (paper) or 1 */
    uint8_t other_joint; /**< 0..n_joints-1, != joint; used when coupled */
    emgss_real sx1;      /**< per rad of th_other, times a_m */
    emgss_real sx2;      /**< per rad^2 of th_other, times a_m */
    emgss_real sx3;      /**< per rad^2 of th_joint*th_other, times a_m */
    emgss_real s4x;      /**< 1/rad, passive exponent in th_other */
} emgss_dyn_pair;

/** Per-joint terms. */
typedef struct emgss_dyn_joint {
    emgss_real s5;            /**< gravity coefficient tau_egm/I_e, rad/s^2; finite (>= 0 usual) */
    emgss_real damping_per_s; /**< viscous damping d_j in 1/s, >= 0; 0 = paper (default) */
} emgss_dyn_joint;

/** One EMG channel of the measurement model. */
typedef struct emgss_dyn_channel {
    uint8_t n_joints;   /**< 1 (eq. 18) or 2 (eq. 18 of each plus a cross term) */
    uint8_t joint[2];   /**< joint[0] (a), and joint[1] (b) when n_joints == 2; a != b */
    uint8_t n_feat;     /**< 1..EMGSS_DYN_MAX_FEAT values this channel contributes to z */
    emgss_real c[EMGSS_DYN_MAX_FEAT][EMGSS_DYN_CH_NCOEF]; /**< row f: layout in the file comment;
                                           entries 6..11 unused (not read) for one joint */
} emgss_dyn_channel;

typedef struct emgss_dyn_cfg {
    uint8_t n_joints;                  /**< 1..EMGSS_DYN_MAX_JOINTS */
    uint8_t n_muscles;                 /**< 1..EMGSS_DYN_MAX_MUSCLES; each must appear in a pair */
    uint8_t n_pairs;                   /**< 1..EMGSS_DYN_MAX_PAIRS */
    uint8_t n_channels;                /**< 0..EMGSS_DYN_MAX_CHANNELS (0: no measurement model) */
    const emgss_dyn_joint *joints;     /**< [n_joints], borrowed */
    const emgss_dyn_pair *pairs;       /**< [n_pairs], borrowed; at most one pair per (muscle, joint) */
    const emgss_dyn_channel *channels; /**< [n_channels], borrowed; may be NULL if n_channels == 0 */
    emgss_dyn_integrator integrator;   /**< default EMGSS_DYN_EULER_PAPER (0) */
} emgss_dyn_cfg;

/** The model (private fields; read it only through the functions below). */
typedef struct emgss_dyn_model {
    uint8_t n_joints, n_muscles, n_pairs, n_channels;
    uint8_t n_state, n_meas;
    emgss_dyn_integrator integrator;
    const emgss_dyn_joint *joints;     /* borrowed from the cfg (see emgss_dyn_init) */
    const emgss_dyn_pair *pairs;
    const emgss_dyn_channel *channels;
    uint8_t joint_last[EMGSS_DYN_MAX_JOINTS];   /* last state each joint's f outputs read */
} emgss_dyn_model;

/** Validate cfg and make m a view of it. The arrays cfg->joints, cfg->pairs and cfg->channels
 *  are borrowed, not copied (CMSIS-style coefficient borrowing: a firmware's const model stays
 *  in flash and costs no RAM): they must outlive m and stay unchanged while m is used; the
 *  cfg struct itself is not kept. Fields the model does not read (a non-coupled pair's sx*,
 *  s4x and other_joint; a one-joint channel's joint[1] and c[f][6..11]; rows f >= n_feat)
 *  may hold anything, NaN included.
 *  @return EMGSS_OK;
 *          EMGSS_EINVAL: m or cfg NULL; a count out of range (n_joints = 0 or 5, n_muscles = 17,
 *            n_pairs = 0 or 33, n_channels = 17); a needed array NULL; a pair's muscle or joint
 *            out of range; a duplicate (muscle, joint) pair; a muscle in no pair; a coupled pair
 *            whose other_joint is out of range or equals joint; coupled not 0/1; a channel's
 *            n_joints not 1/2, joint out of range, joint[0] == joint[1], n_feat not 1..2;
 *            damping_per_s < 0; an unknown integrator;
 *          EMGSS_ENUMERIC: any coefficient that is read (s0..s4, used sx/s4x, s5, damping,
 *            used channel coefficients) is NaN or infinite.
 *  m is left untouched on failure. Cost O(n_pairs^2 + n_channels). */
emgss_status emgss_dyn_init(emgss_dyn_model *m, const emgss_dyn_cfg *cfg);

/** State length 3 n_joints. */
size_t emgss_dyn_state_len(const emgss_dyn_model *m);
/** Input length n_muscles. */
size_t emgss_dyn_input_len(const emgss_dyn_model *m);
/** Measurement length: the sum of the channels' n_feat. */
size_t emgss_dyn_meas_len(const emgss_dyn_model *m);

/** Continuous-time joint accelerations A_j (file comment) for given angles, velocities and
 *  activations. For simulation and inverse dynamics.
 *  @param[in]  m valid model
 *  @param[in]  theta_rad [n_joints], theta_dot_rad_s [n_joints], act [n_muscles]
 *  @param[out] thdd_rad_s2 [n_joints], written only on success; may alias neither input.
 *  @return EMGSS_OK; EMGSS_EMODEL (a result is NaN or infinite).
 *  Cost: per pair 1 exp (skipped when s3 == 0), per joint 1 sin (skipped when s5 == 0). */
emgss_status emgss_dyn_accel(const emgss_dyn_model *m, const emgss_real *theta_rad,
                             const emgss_real *theta_dot_rad_s, const emgss_real *act,
                             emgss_real *thdd_rad_s2);

/** Process model f, one step of the selected integrator (file comment); the signature is the
 *  UKF's `f` callback.
 *  @param[in]  user   const emgss_dyn_model *, valid
 *  @param[in]  x      [state_len] state at k
 *  @param[in]  u      [n_muscles] activations a_k
 *  @param[in]  dt_s   step T in s (the paper: 0.01)
 *  @param[out] x_next [state_len] state at k+1; may alias x (x == x_next); written only on success.
 *  @return EMGSS_OK; EMGSS_EMODEL (a value of x_next would be NaN or infinite; x_next untouched).
 *  Cost: emgss_dyn_accel plus 4 mul-add per joint. */
emgss_status emgss_dyn_f(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt_s,
                         emgss_real *x_next);

/** Partial process model, the UKF's `f_part` callback (emgss_ukf_cfg.f_last_state): the
 *  values of emgss_dyn_f, bit for bit, for the joints whose outputs depend on a state >=
 *  first_state (emgss_dyn_f_last_state); the other joints' entries of x_next are not written.
 *  With first_state = 0 it is emgss_dyn_f.
 *  @param[in]  first_state 0..state_len-1; other parameters as emgss_dyn_f.
 *  @return EMGSS_OK; EMGSS_EMODEL (a computed value would be NaN or infinite; x_next untouched).
 *  Cost: emgss_dyn_f's for the joints computed. */
emgss_status emgss_dyn_f_part(void *user, const emgss_real *x, const emgss_real *u,
                              emgss_real dt_s, size_t first_state, emgss_real *x_next);

/** Per state of x_next (the layout of x), the largest state index of x it depends on through
 *  f: for joint j's three outputs, 3 j + 2 or, when a coupled pair acts on j, 3 o + 2 for its
 *  other joint o if larger. For emgss_ukf_cfg.f_last_state.
 *  @param[out] last [state_len] */
void emgss_dyn_f_last_state(const emgss_dyn_model *m, uint8_t *last);

/** Measurement model h (eq. 18 per channel and feature, file comment); the UKF's `h` callback.
 *  @param[in]  user const emgss_dyn_model *, valid
 *  @param[in]  x    [state_len]
 *  @param[out] z    [meas_len]; must not overlap x; written only on success.
 *  @return EMGSS_OK; EMGSS_EMODEL (a value would be NaN or infinite; z untouched).
 *  Cost: 11 mul-add per one-joint feature, 23 per two-joint feature, no libm. */
emgss_status emgss_dyn_h(void *user, const emgss_real *x, emgss_real *z);

/** Partial measurement model, the UKF's `h_part` callback (emgss_ukf_cfg.h_last_state): the
 *  values of emgss_dyn_h, bit for bit, for the channels whose last state (below) is >=
 *  first_state; the other channels' entries of z are left untouched (not written). With
 *  first_state = 0 it is emgss_dyn_h.
 *  @param[in]  user const emgss_dyn_model *, valid
 *  @param[in]  x    [state_len]
 *  @param[in]  first_state 0..state_len-1
 *  @param[out] z    [meas_len]; must not overlap x. first_state = 0: written only on
 *                   success; otherwise the computed entries are written as they are
 *                   computed (on failure some may have been written).
 *  @return EMGSS_OK; EMGSS_EMODEL (a computed value would be NaN or infinite).
 *  Cost: emgss_dyn_h's for the channels computed. */
emgss_status emgss_dyn_h_part(void *user, const emgss_real *x, size_t first_state, emgss_real *z);

/** Per measurement (the layout of z), the largest state index it depends on: 3 j + 2 (th_j)
 *  with j the channel's highest joint. For emgss_ukf_cfg.h_last_state.
 *  @param[out] last [meas_len] */
void emgss_dyn_meas_last_state(const emgss_dyn_model *m, uint8_t *last);

/** Run n_steps of f from x with inputs u (frames of n_muscles, interleaved), for simulation.
 *  @param[in,out] x      [state_len]: start state in, last computed state out
 *  @param[in]     u      [n_steps * n_muscles]
 *  @param[out]    x_traj [n_steps * state_len] the state after each step, or NULL
 *  @return EMGSS_OK; EMGSS_EMODEL (step k failed: x and x_traj rows 0..k-1 hold the states
 *          before it, later rows untouched). Splitting a run into consecutive calls gives
 *          bit-identical results. */
emgss_status emgss_dyn_process(const emgss_dyn_model *m, emgss_real *x, const emgss_real *u,
                               size_t n_steps, emgss_real dt_s, emgss_real *x_traj);

/* ---- Regressors (double): in emgss_offline (src/offline/dyn_regressor.c), for calibration;
 *      the firmware library emgss_core does not contain them. ---- */

/** Number of regressor columns of joint j: for each pair acting on j (in cfg order) 4 columns
 *  (7 if coupled), then 1 gravity column. 0 if j >= n_joints. */
size_t emgss_dyn_accel_reg_len(const emgss_dyn_model *m, size_t joint);

/** Regressor of joint j's acceleration, in double (for calibration): with row from here and
 *  p = [per pair acting on j: s0, s1, s2, s3 (, sx1, sx2, sx3 if coupled)] ..., s5_j],
 *      A_j + d_j thd_j = row . p     (exactly linear in p for the fixed exponents s4, s4x).
 *  Columns per pair: a_m, th_j a_m, th_j^2 a_m, exp(s4 th_j + s4x th_o) (, th_o a_m,
 *  th_o^2 a_m, th_j th_o a_m); last column -sin(th_j). Products are formed left to right from
 *  a_m ((a_m th_j) th_j, ...) and an uncoupled pair's exponent is s4 th_j alone, so a caller
 *  that forms the same columns by hand gets the same bits.
 *  @param[in] theta_rad [n_joints], act [n_muscles]
 *  @param[out] row [row_len], the first emgss_dyn_accel_reg_len() entries are written
 *  @param[out] n_cols the number written (may be NULL)
 *  @return EMGSS_OK; EMGSS_EINVAL (joint >= n_joints); EMGSS_ESIZE (row_len too short). */
emgss_status emgss_dyn_accel_regressor(const emgss_dyn_model *m, size_t joint,
                                       const double *theta_rad, const double *act,
                                       double *row, size_t row_len, size_t *n_cols);

/** Eq.-18 regressor row [1, thd, th, thd^2, th^2, thd th] (one-joint channel) in double:
 *  z = row . [c0..c5]. */
void emgss_dyn_meas_regressor(double theta_dot_rad_s, double theta_rad, double row[6]);

/** Two-joint channel regressor (12 entries, the c[f] layout): [1, thd_a, th_a, thd_a^2, th_a^2,
 *  thd_a th_a, thd_b, th_b, thd_b^2, th_b^2, thd_b th_b, th_a th_b]. */
void emgss_dyn_meas_regressor2(double thd_a, double th_a, double thd_b, double th_b, double row[12]);

#ifdef __cplusplus
}
#endif
#endif
