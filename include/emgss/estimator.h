/* SPDX-License-Identifier: MIT */
/* estimator.h: the streaming raw-sEMG-to-joint-angle estimator (the product). */
#ifndef EMGSS_ESTIMATOR_H
#define EMGSS_ESTIMATOR_H

/**
 * @file
 * One object takes raw sEMG (interleaved channels, any block size, fs 500..4000 Hz) and gives,
 * every frame (default 10 ms), each joint's angle, velocity and acceleration with their
 * variances. The chain (docs/estimator.md):
 *
 *   per sample and channel:  band-pass (Butterworth, default order 4, 20-450 Hz, the upper
 *                            edge pulled to 0.45 fs when fs requires it) -> optional notch
 *   per frame and channel:   RMS (eq. 15), WC = mean |cA4| of db3 (eq. 17), MAV = mean |x|
 *                            (rectification) -> normalisation (by a reference, or by the IRL
 *                            psi(load) of eqs. 22-23) -> activation dynamics (recursive filter
 *                            and eq. 1) at the frame rate
 *   per frame:               UKF predict with the previous frame's activations as input
 *                            (eq. 14, dynamics.h), update with the normalised features as
 *                            measurements (eq. 18), masked for faulty channels; optional fusion
 *                            of learned angle and velocity read-outs ("ridge sensor": linear in
 *                            lagged log-features, optionally with their squares), behind an
 *                            innovation gate; joint limits.
 *
 * Input modes: EMGSS_EST_RAW (samples at fs_hz), EMGSS_EST_ENVELOPE (one row per frame of
 * normalised envelopes, e.g. OpenSim .sto; they are both the activation-dynamics input and the
 * one measurement feature per channel), EMGSS_EST_ACTIVATION (one row per frame of muscle
 * activations in [0, 1]: the activation dynamics are skipped; activations are also the
 * measurement feature).
 *
 * Memory: the object (declared below, static or on the stack) plus one caller buffer of
 * emgss_est_buf_len(cfg) elements; no heap, ever. The configuration is borrowed (it may be a
 * const in flash, e.g. the header `emgss export-c` writes) and must outlive the object.
 * Work per frame is bounded: fixed loops over channels, sections, joints and sigma points;
 * no data-dependent iteration.
 *
 * Faults (docs/estimator.md, "Channel health"): a sample that is NaN or infinite is replaced by
 * 0 before the filters (their state stays finite) and marks its channel; a channel whose
 * band-passed RMS stays below flat_rms (electrode off), or with a fraction of samples at or
 * beyond sat_abs (ADC saturation), is masked: its features leave the UKF update and its
 * activation is replaced by act_rest. It returns to use fault_hold_frames frames after the
 * fault clears. The output says which channels are in use.
 *
 * Units: angles in rad, velocities rad/s, accelerations rad/s^2, time in frames; raw EMG in the
 * units the calibration used (mV for the CLI).
 *
 * Copying: the object holds pointers into itself (the joint model's joints, the filters'
 * coefficients, the UKF's model context) and into the caller buffer. Do not copy it (a copy
 * would run the original's model over the original's buffer): init another object with the
 * same cfg and its own buffer. Debug builds assert it (EMGSS_ASSERT(est->self == est) in
 * process, features, reset, set_state and set_load).
 *
 * Floating point: the filters, features and UKF match scipy, pywt and filterpy bit for bit
 * (double builds; the golden tests) only with FP contraction off: the library is compiled with
 * -ffp-contract=off (CMake pins it for gcc and clang). Never -ffast-math.
 */

#include "emgss/types.h"
#include "emgss/activation.h"
#include "emgss/dynamics.h"
#include "emgss/filter.h"
#include "emgss/ridge.h"
#include "emgss/kread.h"
#include "emgss/rms.h"
#include "emgss/ukf.h"
#include "emgss/wavelet.h"

#ifdef __cplusplus
extern "C" {
#endif

#define EMGSS_EST_CFG_VERSION 1u
/** Channels and joints: the build's capacities (emgss_config.h; host default 16 and 4). */
#define EMGSS_EST_MAX_CH EMGSS_MAX_CH
#define EMGSS_EST_MAX_JOINTS EMGSS_MAX_JOINTS
/** Ridge read-out: at most this many weights per joint (lags x channels x features). */
#define EMGSS_EST_RIDGE_MAX EMGSS_RIDGE_MAX
/** Ridge read-out: at most this many quadratic weights per joint (ridge_n_quad x channels x
 *  features). */
#define EMGSS_EST_RIDGE_QMAX EMGSS_RIDGE_QMAX
/** Muscle-joint pairs of the joint model: the build's capacity (emgss_config.h; host default
 *  32 = EMGSS_DYN_MAX_PAIRS, at most that). */
#define EMGSS_EST_MAX_PAIRS EMGSS_MAX_PAIRS
/** Values of the WC matrix a cfg can carry (wc_table): the build's capacity (emgss_config.h;
 *  host default 128: db3, 4 levels and a window of up to 20 samples, the 10 ms frame at 2 kHz
 *  needs 110, at 1 kHz 60). */
#define EMGSS_EST_WC_TABLE_MAX EMGSS_WC_TABLE_MAX

typedef enum emgss_est_input {
    EMGSS_EST_RAW = 0,        /**< raw sEMG samples at fs_hz */
    EMGSS_EST_ENVELOPE = 1,   /**< normalised envelopes, one row per frame */
    EMGSS_EST_ACTIVATION = 2  /**< muscle activations, one row per frame */
} emgss_est_input;

/** Feature indices of feat_ref / irl_lambda. */
enum { EMGSS_EST_F_RMS = 0, EMGSS_EST_F_WC = 1, EMGSS_EST_F_MAV = 2, EMGSS_EST_NF = 3 };

/** Everything a calibration produces. Plain data: it can be written as a C initialiser. */
typedef struct emgss_est_cfg {
    uint32_t version;          /**< EMGSS_EST_CFG_VERSION */
    emgss_est_input input;     /**< RAW (default), ENVELOPE or ACTIVATION */
    double fs_hz;              /**< RAW: 500..4000 Hz; others: ignored (rows are frames) */
    double frame_s;            /**< frame period, 0.001..0.1 s (default 0.01); RAW: fs_hz frame_s
                                    must be an integer >= 2 */
    uint16_t n_ch;             /**< EMG channels, 1..EMGSS_EST_MAX_CH (muscle m = channel m) */
    /* preprocessing (RAW) */
    uint8_t bp_order;          /**< band-pass order 1..8 (default 4); 0 = none */
    double bp_lo_hz, bp_hi_hz; /**< band edges (default 20, 450); hi is pulled to 0.45 fs if above */
    double notch_hz;           /**< mains notch (50 or 60), 0 = off (default) */
    double notch_q;            /**< notch quality factor (default 30) */
    uint32_t wc_window;        /**< WC trailing window in samples, 0 = the frame (the paper) */
    uint8_t n_feat;            /**< measurement features per channel: 1 (RMS) or 2 (RMS, WC);
                                    ENVELOPE/ACTIVATION: 1 */
    /* the filters designed ahead of init (`emgss export-c` writes them; a model file never
     * holds them): init then uses these coefficients instead of designing the band-pass and
     * notch above, so a firmware build needs no design code (EMGSS_FILTER_DESIGN OFF). A build
     * with the design code designs anyway and refuses coefficients that differ from its own
     * design by more than rounding (relative 1e-5 of each section's largest coefficient). */
    uint8_t bp_n_sec;          /**< sections in bp_sos: 0 = design at init, else
                                    EMGSS_BUTTER_N_SEC(bp_order, EMGSS_BAND_PASS) */
    emgss_real bp_sos[EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC)]; /**< bp_n_sec rows
                                    {b0 b1 b2 1 a1 a2} (emgss_butter_design) */
    uint8_t notch_designed;    /**< 1: notch_sos holds the notch (notch_hz > 0); 0 = design */
    emgss_real notch_sos[EMGSS_SOS_COEF_LEN(1)]; /**< {b0 b1 b2 1 a1 a2} (emgss_notch_design) */
    /* The WC feature's matrix designed ahead of init (n_feat 2; `emgss export-c` writes it):
     * emgss_wc_table's layout, cA_len pairs lo_k, len_k then the bands' values. A build without
     * the design code (EMGSS_FILTER_DESIGN OFF) needs it and uses it (no DWT code, no room in
     * the buffer to build it); a build with it builds its own and refuses a table that differs
     * from it by more than rounding (relative 1e-5 of the largest entry). */
    uint16_t wc_table_len;     /**< values in wc_table, 0..EMGSS_EST_WC_TABLE_MAX; 0 = none */
    emgss_real wc_table[EMGSS_EST_WC_TABLE_MAX];
    /* normalisation */
    emgss_real feat_ref[EMGSS_EST_MAX_CH][EMGSS_EST_NF]; /**< feature / ref (> 0), used when
                                    irl_enabled == 0 */
    uint8_t irl_enabled;       /**< 1: divide by psi(load_kg) of eq. 22 instead (eq. 23) */
    double irl_lambda[EMGSS_EST_MAX_CH][EMGSS_EST_NF][3]; /**< lambda0..2 per channel, feature */
    double load_kg;            /**< the session's external load, >= 0 (emgss_est_set_load) */
    /* activation dynamics at the frame rate */
    double act_g1, act_g2;     /**< |g| < 1 (default -0.5, -0.5) */
    uint16_t act_delay_frames; /**< electromechanical delay in frames (default 0) */
    double act_shape;          /**< A of eq. 1 in [-3, 0] (default -1) */
    emgss_real act_rest[EMGSS_EST_MAX_CH]; /**< activation used for a masked channel */
    /* model (dynamics.h): n_joints 1..4, pairs, joints; channels = the measurement model */
    uint8_t n_joints;
    uint8_t n_pairs;
    emgss_dyn_pair pairs[EMGSS_EST_MAX_PAIRS]; /**< n_pairs 1..EMGSS_EST_MAX_PAIRS of them */
    emgss_dyn_joint joints[EMGSS_EST_MAX_JOINTS];
    emgss_dyn_channel channels[EMGSS_EST_MAX_CH]; /**< n_ch of them, n_feat features each */
    /* load dependence of the joint model (calibration's EMGSS model, trials at >= 2 loads;
     * all 0 = none, as in the paper). At init and emgss_est_set_load, for the load L = load_kg: */
    emgss_real act_gain_per_kg[EMGSS_EST_MAX_CH]; /**< 1/kg: channel c's activation drives the
                                    joint model times 1 + act_gain_per_kg[c] L (must be > 0) */
    emgss_real s5_per_kg[EMGSS_EST_MAX_JOINTS];   /**< rad/s^2 per kg: joint j's gravity
                                    coefficient is joints[j].s5 + s5_per_kg[j] L */
    emgss_real damping_per_kg[EMGSS_EST_MAX_JOINTS]; /**< 1/s per kg: joint j's damping is
                                    joints[j].damping_per_s + damping_per_kg[j] L, floored at 0 */
    emgss_dyn_integrator integrator;
    /* UKF */
    double ukf_alpha, ukf_beta, ukf_kappa;  /**< default 1, 2, 0 */
    emgss_ukf_sigma_mode sigma_mode;        /**< default EMGSS_UKF_SIGMA_REDRAW (filterpy) */
    emgss_real Q[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N]; /**< n x n row-major, n = 3 n_joints */
    emgss_real R[EMGSS_UKF_MAX_M * EMGSS_UKF_MAX_M]; /**< m x m row-major, m = meas_len */
    emgss_real x0[EMGSS_UKF_MAX_N];
    emgss_real P0[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N];
    /* the learned angle and velocity read-outs ("ridge sensor", ridge.h): fused as measurements
     * of theta_j (and thd_j) after the channel features; ridge.n_lags = 0: off (the paper) */
    emgss_ridge_cfg ridge;
    /* joint limits */
    emgss_real theta_min_rad[EMGSS_EST_MAX_JOINTS];
    emgss_real theta_max_rad[EMGSS_EST_MAX_JOINTS];
    /* channel health (RAW) */
    emgss_real flat_rms;       /**< band-passed RMS below this = flat; 0 = off */
    emgss_real sat_abs;        /**< |raw| at or above this = saturated sample; 0 = off */
    uint16_t fault_hold_frames;/**< frames a channel stays masked after its fault clears,
                                    0..60000 */
    uint8_t open_loop;         /**< 1: predict only, never update (the open-loop Hill-model
                                    baseline, "HMM" in the paper's Fig. 6) */
    /* the calibrated angle variance (docs/estimator.md "The angle sd"; calibration's EMGSS model
     * fits it by its blocked inner CV, calib_var.c): emgss_est_out.angle_var of joint j is
     *     min(var_scale[j] P_jj + var_floor_rad2[j], var_cap_rad2[j])
     * with P_jj the UKF's own posterior angle variance; var_scale 0 is read as 1 and
     * var_cap_rad2 0 as no cap, so a cfg with all four 0 (the paper, files before model-file
     * version 6) reports the UKF's own. The state and the estimate do not depend on these. */
    emgss_real var_scale[EMGSS_EST_MAX_JOINTS];      /**< >= 0, dimensionless (0: 1) */
    emgss_real var_floor_rad2[EMGSS_EST_MAX_JOINTS]; /**< >= 0, rad^2 */
    emgss_real var_cap_rad2[EMGSS_EST_MAX_JOINTS];   /**< >= 0, rad^2: the largest angle_var
                                                          reported (0: no cap); calibration
                                                          sets the training angles' variance */
    emgss_real unsure_sd_rad;  /**< >= 0: EMGSS_EST_FLAG_UNSURE when some joint's reported sd
                                    (sqrt angle_var) exceeds it; 0 = off */
    /* the kernel angle read-out (kread.h; needs the ridge sensor, ridge.n_lags > 0): its
     * result replaces the ridge angle read-out, fused as the same measurement with the same R
     * entry (and reported as ridge_angle_rad); kread.n_k = 0: off */
    emgss_kread_cfg kread;
    /* the seal `emgss export-c` writes after emgss_est_cfg_check passed on the exported values:
     * emgss_est_cfg_fingerprint(cfg, EMGSS_REAL_IS_FLOAT of the target). 0 = not sealed (a cfg
     * built at run time, a model file). Init refuses a nonzero seal that is not the cfg's
     * fingerprint (field "seal": the constant was edited or corrupted after the export); a
     * firmware build with EMGSS_FULL_CFG_CHECK OFF (emgss_config.h) needs it: its init checks
     * the structure (counts, sizes, capacities) and the seal instead of every value. */
    uint32_t seal;
} emgss_est_cfg;

/**
 * The fingerprint of a cfg: a CRC-32 (IEEE 802.3) of every value `emgss export-c` writes (the
 * fields above up to the seal, arrays over the counts the cfg uses: n_ch, n_joints, n_pairs,
 * n = 3 n_joints, m = emgss_est_meas_len, the read-outs' weights; the designed filters),
 * integers as 32-bit words and reals by their IEEE bits, least significant byte first: the same
 * number in every build of any capacities, layout and byte order that holds the same values.
 * @param as_float 1: emgss_real values are hashed as float (what a float build holds; a double
 *        build rounds each to float first, as export-c --real float does), 0: as double.
 * @return the fingerprint, never 0; 0 when cfg is NULL, its structure is invalid
 *         (emgss_est_buf_len's first stage: counts beyond the capacities), or as_float is 0 in a
 *         float build. The seal field itself is not hashed. Cost: O(values), init time.
 */
uint32_t emgss_est_cfg_fingerprint(const emgss_est_cfg *cfg, int as_float);

#if EMGSS_FILTER_DESIGN
/** Design the cfg's band-pass and notch now (bp_n_sec / bp_sos, notch_designed / notch_sos,
 *  emgss_butter_design and emgss_notch_design in this build's emgss_real), and the WC matrix
 *  (wc_table_len / wc_table, emgss_wc_table of the WC init builds; none when it has more than
 *  EMGSS_EST_WC_TABLE_MAX values), as init would: init then uses them, so a firmware build
 *  given this cfg needs no design code. Only in builds with EMGSS_FILTER_DESIGN (`emgss
 *  export-c` calls it).
 *  @return EMGSS_OK (nothing to design for ENVELOPE / ACTIVATION input); the codes of
 *          emgss_est_cfg_check's first stage (structure, sampling and filter fields); the
 *          design's codes (EMGSS_EUNSTABLE, ...). c is changed only in these fields. */
emgss_status emgss_est_cfg_design_filters(emgss_est_cfg *c);
#endif

/** Measurement and input dimensions of a cfg. */
size_t emgss_est_state_len(const emgss_est_cfg *cfg);
size_t emgss_est_meas_len(const emgss_est_cfg *cfg);

/** Per-frame result. */
typedef struct emgss_est_out {
    uint64_t frame;                              /**< frame index since init/reset */
    emgss_real angle_rad[EMGSS_EST_MAX_JOINTS];
    emgss_real vel_rad_s[EMGSS_EST_MAX_JOINTS];
    emgss_real acc_rad_s2[EMGSS_EST_MAX_JOINTS];
    emgss_real angle_var[EMGSS_EST_MAX_JOINTS];  /**< rad^2: the calibrated variance of the
                                                   angle (cfg var_scale, var_floor_rad2,
                                                   var_cap_rad2) */
    emgss_real vel_var[EMGSS_EST_MAX_JOINTS];    /**< (rad/s)^2 */
    emgss_real acc_var[EMGSS_EST_MAX_JOINTS];    /**< (rad/s^2)^2 */
    emgss_real ridge_angle_rad[EMGSS_EST_MAX_JOINTS]; /**< the ridge sensor's own read-out
                                                   (valid when flags has RIDGE_VALID) */
    emgss_real ridge_vel_rad_s[EMGSS_EST_MAX_JOINTS]; /**< its velocity read-out (ridge_vel;
                                                   valid with RIDGE_VALID, else 0) */
    emgss_real nis;                              /**< NIS of this frame's update (0 if none) */
    uint32_t ch_in_use;      /**< bit c: channel c's features were used */
    uint32_t ch_flat;        /**< bit c: channel c flat this frame */
    uint32_t ch_saturated;   /**< bit c: channel c saturated this frame */
    uint32_t ch_nonfinite;   /**< bit c: channel c had a NaN/Inf sample this frame */
    uint16_t flags;          /**< EMGSS_EST_FLAG_* */
} emgss_est_out;

#define EMGSS_EST_FLAG_PREDICT_FAILED 0x01u /**< predict refused; state held */
#define EMGSS_EST_FLAG_UPDATE_FAILED  0x02u /**< update refused; prior kept */
#define EMGSS_EST_FLAG_LIMITED        0x04u /**< a joint limit clamped the state */
#define EMGSS_EST_FLAG_COV_RESET      0x08u /**< repeated failures: P reset to P0 */
#define EMGSS_EST_FLAG_RIDGE_USED     0x10u /**< the ridge sensor was fused (for at least one
                                                 joint, after the ridge_gate) */
#define EMGSS_EST_FLAG_RIDGE_VALID    0x20u /**< ridge_angle_rad holds a read-out of a history
                                                 of real frames (not the ridge_pad fill) */
#define EMGSS_EST_FLAG_UNSURE         0x40u /**< some joint's sd sqrt(angle_var) is above the
                                                 cfg's unsure_sd_rad (> 0): too unsure to use */

/** The estimator (fields private unless marked). */
typedef struct emgss_est {
    const struct emgss_est *self;  /* this object's address (set by init): a copy has another */
    const emgss_est_cfg *cfg;
    emgss_dyn_model dyn;
    emgss_ukf ukf;
    emgss_sos bp, notch;
    emgss_rms_win rms;
    emgss_wc wc;
    emgss_act act;
#if EMGSS_FILTER_DESIGN
    emgss_real bp_coef[EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC)]; /* the designs (cfg->bp_sos when given) */
    emgss_real notch_coef[EMGSS_SOS_COEF_LEN(1)];
#endif
    emgss_real inv_scale[EMGSS_EST_MAX_CH][EMGSS_EST_NF];
    emgss_real mav_acc[EMGSS_EST_MAX_CH];
    emgss_real a_prev[EMGSS_EST_MAX_CH];
    emgss_real act_gain[EMGSS_EST_MAX_CH];      /* 1 + act_gain_per_kg load_kg */
    emgss_dyn_joint joints_at_load[EMGSS_EST_MAX_JOINTS]; /* joints[] at load_kg: the model's */
    emgss_ridge ridge;       /* the read-outs' history (ridge.h), in buf */
    emgss_kread kread;       /* the kernel read-out's history (kread.h), in buf */
    uint16_t sat_count[EMGSS_EST_MAX_CH];
    uint16_t hold[EMGSS_EST_MAX_CH];
    uint32_t nonfinite_mask;
    size_t pos;              /* samples of the pending frame */
    size_t frame_len;        /**< read-only: samples per frame (1 for frame-rate inputs) */
    size_t n_state, n_meas;  /**< read-only */
    uint64_t frame;
    uint16_t fail_run;
    emgss_real dt_s;         /* frame_s in emgss_real */
    uint8_t has_notch;
    emgss_real *scratch;     /* in buf: one frame of filtered samples (the WC ring when the
                                WC window is the frame) */
} emgss_est;

/** A default configuration for n_ch channels and n_joints joints at fs_hz (RAW): paper
 *  preprocessing, identity-like model (no muscles' effect: calibrate before use), all
 *  channels on joint 0 (spread round-robin over joints when n_joints > 1). Q, P0 (n = 3
 *  n_joints) and R (m = emgss_est_meas_len) get diagonals only when n <= EMGSS_UKF_MAX_N and
 *  m <= EMGSS_UKF_MAX_M: beyond the capacity nothing is written past any array, and
 *  emgss_est_cfg_check / init refuse the cfg (field "n_joints" or "n_ch"). */
void emgss_est_cfg_default(emgss_est_cfg *cfg, uint16_t n_ch, uint8_t n_joints, double fs_hz);

/** Where emgss_est_cfg_check found a cfg invalid. Strings are static (never freed). */
typedef struct emgss_est_cfg_error {
    emgss_status status;  /**< what init returns for it (EMGSS_OK when valid) */
    const char *field;    /**< the cfg field's name as in emgss_est_cfg, e.g. "Q", "R",
                               "fs_hz", "ridge.n_quad", "irl_lambda"; NULL when valid */
    int index;            /**< row (matrices), channel, joint or first index; -1 if none */
    int col;              /**< column (matrices), feature or weight index; -1 if none */
    const char *msg;      /**< what is wrong, e.g. "not finite", "not positive definite" */
} emgss_est_cfg_error;

/**
 * Validate every field init reads, stopping at the first invalid one (the order of the
 * emgss_est_cfg fields, roughly: structure before numbers). Init calls it, so a refused init
 * can be explained by calling it again with err. Rules beyond the field comments above:
 *   - Q (n x n): finite, exactly symmetric, diagonal >= 0, positive semi-definite (its Cholesky
 *     factorisation with 1e-6 max(Q_ii) added to the diagonal succeeds);
 *   - R (m x m; not read, so not checked, when open_loop = 1) and P0 (n x n): finite,
 *     exactly symmetric, positive definite; x0 finite;
 *   - the ridge read-outs: emgss_ridge_check (ridge.h), weights finite;
 *   - the joint model: emgss_dyn_init (dynamics.h), reported as field "pairs" (its joints,
 *     pairs and channels together); activation and UKF parameters: activation.h / ukf.h
 *     ranges, reported as "act_g1" resp. "ukf_alpha" with the group named in msg.
 * Filter designs (EMGSS_EUNSTABLE) are not run here: init can still refuse those.
 * @param[out] err may be NULL; always written when not NULL.
 * @return EMGSS_OK; EMGSS_EINVAL (a field out of range, e.g. "n_ch" 0, "Q" not symmetric);
 *         EMGSS_ENUMERIC (a non-finite number, a matrix not (semi-)definite, e.g. "R" with a
 *         negative diagonal, "Q" with a NaN). Cost: Choleskys of Q, R, P0; init time only.
 */
emgss_status emgss_est_cfg_check(const emgss_est_cfg *cfg, emgss_est_cfg_error *err);

/** Buffer length in elements that init needs for cfg in this build; 0 if cfg's structure is
 *  invalid (the first stage of emgss_est_cfg_check: version, input, counts, fs_hz, frame_s,
 *  filters, the read-outs' sizes, capacities). Numbers (matrices, weights, model coefficients)
 *  are not checked here: init checks them. A cfg with a WC matrix (wc_table) needs less in a
 *  build without the design code (the window ring only: the header export-c writes gives
 *  both). */
size_t emgss_est_buf_len(const emgss_est_cfg *cfg);

/** Input rows per frame for cfg: round(fs_hz frame_s) samples for RAW input, 1 for frame-rate
 *  input (the est.frame_len that init sets; the one implementation of the rule). 0 if the
 *  structure is invalid (as emgss_est_buf_len). */
size_t emgss_est_frame_len(const emgss_est_cfg *cfg);

/**
 * Validate cfg (emgss_est_cfg_check: call it with an error struct to learn which field is
 * wrong), design the filters, and set up every stage over buf.
 * @return EMGSS_OK; EMGSS_EINVAL / EMGSS_ENUMERIC (emgss_est_cfg_check's); EMGSS_ESIZE (buf
 *         NULL or buf_len < emgss_est_buf_len(cfg)); EMGSS_EUNSTABLE (a filter design).
 *         Cost: filter design and a few Choleskys; call it once, not per frame.
 */
emgss_status emgss_est_init(emgss_est *est, const emgss_est_cfg *cfg, emgss_real *buf, size_t buf_len);

/** Back to just-initialised (filters, features, activations, UKF at x0/P0). */
void emgss_est_reset(emgss_est *est);

/** Restart the state estimate from x (NULL: the prior x0) and P (NULL: P0), e.g. at the start
 *  of a test block; filters and features keep running.
 *  @return EMGSS_OK; EMGSS_ENUMERIC (x not finite or P not positive definite: unchanged). */
emgss_status emgss_est_set_state(emgss_est *est, const emgss_real *x, const emgss_real *P);

/** Change the session's external load (IRL normalisation, and the joint model's load terms
 *  act_gain_per_kg, s5_per_kg, damping_per_kg); takes effect from the next frame.
 *  @return EMGSS_OK; EMGSS_EINVAL (load < 0 or not finite, psi(load) <= 0 for a feature, or
 *  an activation gain 1 + act_gain_per_kg load <= 0); EMGSS_ENUMERIC (psi(load) not
 *  representable, emgss_irl_scale); nothing changed on failure. */
emgss_status emgss_est_set_load(emgss_est *est, double load_kg);

/** The number of output rows the next process call over n_rows input rows gives. */
size_t emgss_est_rows_for(const emgss_est *est, size_t n_rows);

/**
 * Feed n_rows input rows (n_ch values each, interleaved): samples in RAW mode, frames
 * otherwise. Writes one emgss_est_out per completed frame.
 * @param out_cap capacity of out in rows, >= emgss_est_rows_for(est, n_rows) (EMGSS_ASSERT;
 *        in Release extra rows are computed but not written).
 * @return rows written. Never fails: faults are reported in the rows. Bit-identical whatever
 *         the block split.
 * Cost per sample: n_ch (5 n_sec + WC) mul-add; per frame: one UKF predict and update.
 */
size_t emgss_est_process(emgss_est *est, const emgss_real *in, size_t n_rows, emgss_est_out *out,
                         size_t out_cap);

/** The factor the estimator multiplies channel ch's raw feature feat (EMGSS_EST_F_RMS, _WC,
 *  _MAV) by: 1/feat_ref[ch][feat], or 1/psi(load_kg) with IRL (emgss_irl_scale), at the
 *  current load. MAV times it is the activation dynamics' input e (RAW mode).
 *  @param ch < n_ch, feat < EMGSS_EST_NF (EMGSS_ASSERT). O(1). */
emgss_real emgss_est_feat_scale(const emgss_est *est, unsigned ch, unsigned feat);

/** The gain 1 + act_gain_per_kg[ch] load_kg the joint model's input is multiplied by: the
 *  dynamics receive u_ch = clip01(a_ch) act_gain (a_ch the activation, or act_rest when the
 *  channel is masked), 1 when the cfg has no load terms. @param ch < n_ch. O(1). */
emgss_real emgss_est_act_gain(const emgss_est *est, unsigned ch);

/** Raw (unnormalised) features of one frame, from the front end alone. */
typedef struct emgss_est_feat {
    emgss_real rms[EMGSS_EST_MAX_CH];   /**< band-passed RMS (eq. 15), input units */
    emgss_real wc[EMGSS_EST_MAX_CH];    /**< WC = mean |cA4| (0 when n_feat == 1) */
    emgss_real mav[EMGSS_EST_MAX_CH];   /**< mean |x| of the band-passed frame */
    uint32_t flat, saturated, nonfinite; /**< fault bits as in emgss_est_out */
} emgss_est_feat;

/** RAW mode only: run the front end (sanitising, filters, RMS, WC, MAV, channel health)
 *  without the model, for calibration and inspection (`emgss features`): exactly the numbers
 *  the estimator normalises. Same capacity contract as emgss_est_process. Do not mix with
 *  emgss_est_process on one object without a reset. @return rows written. */
size_t emgss_est_features(emgss_est *est, const emgss_real *in, size_t n_rows, emgss_est_feat *feat,
                          size_t out_cap);

#ifdef __cplusplus
}
#endif
#endif
