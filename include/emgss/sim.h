/* SPDX-License-Identifier: MIT */
/* sim.h: synthetic sEMG sessions with ground truth from the forward model (emgss_offline). */
#ifndef EMGSS_SIM_H
#define EMGSS_SIM_H

/**
 * @file
 * A session simulator for testing and benchmarking: scripted flexion-extension trajectories
 * (the paper's protocol: about 10 s of cycles of the knee, the ankle, or both at once), an
 * external load on the shank, inverse dynamics of the Hill-model joint dynamics (hill.h,
 * eq. 12 summed over muscles, dynamics.h) to agonist/antagonist activations, inversion of the
 * activation dynamics (activation.h, eq. 1 and the recursive filter) to neural excitation,
 * and raw sEMG at fs_hz:
 *
 *     x_c(t) = g_c e_c(t) n_c(t) + floor w_c(t) + hum sin(2 pi f_mains t + p_c) + artefact_c(t)
 *
 * with n_c band-limited (4th-order Butterworth 20-450 Hz) unit-variance Gaussian noise, w_c white
 * noise, and a motion artefact (a damped 4 Hz burst) at every movement onset. The angle is
 * also given as a motion-capture system records it: sampled at mocap_fs_hz with Gaussian noise.
 *
 * Conventions (docs/conventions.md): angles in rad inside, flexion positive (knee flexion,
 * ankle dorsiflexion), theta = 0 where gravity's torque vanishes (shank or foot hanging),
 * gravity term -s5 sin(theta). EMG in mV. One EMG channel per muscle.
 *
 * Truth: the scripted trajectory is the true angle. Activations are the exact inverse
 * dynamics of it, clipped to [0, 1]; excitations are the exact inverse of the activation
 * dynamics, clipped to [0, 1], and the activations reported are the forward activation
 * dynamics of the clipped excitations (so act[] and exc[] are consistent with each other,
 * and the angle equals the model's response wherever no clipping happened).
 *
 * Deterministic: the same cfg (seed included) gives bit-identical output on the same
 * platform. Computes in double; offline only (library emgss_offline, no heap, no stdio).
 */

#include "emgss/types.h"
#include "emgss/dynamics.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum emgss_sim_motion {
    EMGSS_SIM_KNEE = 1,   /**< knee flexion-extension; muscles RF, VM, BF, ST */
    EMGSS_SIM_ANKLE = 2,  /**< ankle dorsi-/plantarflexion; muscles TA, GA, SO, PL */
    EMGSS_SIM_BOTH = 3    /**< both joints at once; RF, VM, BF, ST, TA, GA, SO, PL (GA crosses both) */
} emgss_sim_motion;

#define EMGSS_SIM_MAX_MUSCLES 8u
#define EMGSS_SIM_MAX_JOINTS 2u

typedef struct emgss_sim_cfg {
    emgss_sim_motion motion;
    double duration_s;        /**< session length, 1..86400 s (default 10) */
    double fs_hz;             /**< EMG sampling rate, 500..4000 Hz (default 2000) */
    double frame_s;           /**< frame period of activations/excitations (default 0.01) */
    double mocap_fs_hz;       /**< angle recording rate, 10..fs_hz (default 100) */
    double load_kg;           /**< external load at the ankle, 0..20 kg (default 0) */
    uint64_t seed;            /**< PRNG seed (default 1) */
    double cycle_s;           /**< duration of one flexion-extension cycle incl. holds (default 2.5) */
    double knee_lo_deg, knee_hi_deg;    /**< knee range (default 5..80 deg flexion) */
    double ankle_lo_deg, ankle_hi_deg;  /**< ankle range (default -20..15 deg dorsiflexion) */
    double cocontraction;     /**< baseline activation of every muscle, 0..0.5 (default 0.05) */
    double emg_gain_mv;       /**< EMG RMS at full excitation (default 1.0 mV) */
    double noise_floor_mv;    /**< RMS of the white noise floor (default 0.005 mV) */
    double mains_hz;          /**< mains frequency (default 50; 0 = none) */
    double mains_mv;          /**< mains hum amplitude (default 0.01 mV) */
    double artefact_mv;       /**< motion artefact amplitude (default 0.05 mV) */
    double mocap_noise_deg;   /**< angle noise SD (default 0.2 deg) */
    double act_g1, act_g2;    /**< activation recursion at the frame rate (default -0.6, -0.6) */
    unsigned act_delay;       /**< electromechanical delay in frames (default 2) */
    double act_shape;         /**< A of eq. 1 (default -1.5) */
} emgss_sim_cfg;

/** Sizes of a simulated session. */
typedef struct emgss_sim_layout {
    size_t n_samples;   /**< EMG samples per channel = round(duration_s fs_hz) */
    size_t n_frames;    /**< frames = n_samples / frame_len */
    size_t frame_len;   /**< samples per frame = round(frame_s fs_hz) */
    size_t n_mocap;     /**< angle samples = floor(duration_s mocap_fs_hz) */
    unsigned n_ch;      /**< EMG channels (= muscles) */
    unsigned n_joints;  /**< 1 or 2 */
    const char *ch_name[EMGSS_SIM_MAX_MUSCLES];
    const char *joint_name[EMGSS_SIM_MAX_JOINTS]; /**< "knee", "ankle" */
} emgss_sim_layout;

/** Output arrays, caller-owned, sized from the layout; any may be NULL (not produced). */
typedef struct emgss_sim_out {
    double *emg_mv;        /**< [n_samples * n_ch] interleaved raw EMG */
    double *angle_rad;     /**< [n_samples * n_joints] true angle at fs */
    double *mocap_rad;     /**< [n_mocap * n_joints] recorded angle at mocap_fs_hz (with noise) */
    double *act;           /**< [n_frames * n_ch] activations a(k) */
    double *exc;           /**< [n_frames * n_ch] neural excitations e(k) */
} emgss_sim_out;

/** Defaults above for the given motion. */
void emgss_sim_cfg_default(emgss_sim_cfg *cfg, emgss_sim_motion motion);

/** Validate cfg and give the sizes.
 *  @return EMGSS_OK; EMGSS_EINVAL (a field out of its documented range, e.g. fs_hz = 100,
 *          motion = 0, a range with lo >= hi, frame_s fs_hz not an integer). */
emgss_status emgss_sim_layout_of(const emgss_sim_cfg *cfg, emgss_sim_layout *lay);

/** The true model of the session (muscle-joint pairs from hill.h parameters at this load,
 *  gravity, channel-free): a dynamics.h cfg whose arrays point into *storage. */
typedef struct emgss_sim_model {
    emgss_dyn_pair pairs[EMGSS_SIM_MAX_MUSCLES + 1];
    emgss_dyn_joint joints[EMGSS_SIM_MAX_JOINTS];
    emgss_dyn_cfg cfg;
} emgss_sim_model;
emgss_status emgss_sim_true_model(const emgss_sim_cfg *cfg, emgss_sim_model *model);

/** Generator state: produces a session frame by frame with memory independent of its
 *  duration (an hour-long file is written in chunks). Private fields. */
typedef struct emgss_sim {
    emgss_sim_cfg cfg;
    emgss_sim_layout lay;
    emgss_sim_model model;
    uint64_t rng;
    double noise_sos[12];           /* 2 sections: band-limiting of the EMG carrier */
    double noise_state[EMGSS_SIM_MAX_MUSCLES][4];
    double noise_gain;              /* 1 / RMS of the filtered unit white noise */
    double ch_gain[EMGSS_SIM_MAX_MUSCLES];
    double mains_phase[EMGSS_SIM_MAX_MUSCLES];
    double u_hist[EMGSS_SIM_MAX_MUSCLES][2];   /* forward activation recursion, clipped e */
    double ui_hist[EMGSS_SIM_MAX_MUSCLES][2];  /* inverse recursion: u(k-1), u(k-2) of the target */
    double e_prev[EMGSS_SIM_MAX_MUSCLES];      /* excitation of the frame before */
    double e_line[EMGSS_SIM_MAX_MUSCLES][64];  /* forward delay line of e (act_delay <= 63) */
    size_t frame;                   /* next frame to produce */
    size_t mocap_next;              /* next mocap sample index */
} emgss_sim;

/** Start a generator. @return EMGSS_OK; EMGSS_EINVAL (cfg invalid; act_delay > 63). */
emgss_status emgss_sim_init(emgss_sim *sim, const emgss_sim_cfg *cfg);

/** Produce the next n_frames frames (n_frames * frame_len samples). Arrays of out are
 *  relative to this chunk: emg_mv [n_frames frame_len n_ch], angle_rad [n_frames frame_len
 *  n_joints], act/exc [n_frames n_ch]; mocap_rad receives the mocap samples whose time falls
 *  in the chunk ([count n_joints], count returned in *n_mocap, at most
 *  n_frames frame_len mocap_fs_hz / fs_hz + 1), with their indices from mocap_index (may be NULL).
 *  Frames past the session's end are produced too (the protocol repeats).
 *  Chunking does not change the output (bit-identical). Cost O(n_frames frame_len n_ch). */
void emgss_sim_generate(emgss_sim *sim, size_t n_frames, const emgss_sim_out *out,
                        size_t *n_mocap, size_t *mocap_index);

/** Whole session in one call (init + generate all frames).
 *  @return EMGSS_OK; EMGSS_EINVAL (cfg invalid, out NULL). */
emgss_status emgss_sim_run(const emgss_sim_cfg *cfg, const emgss_sim_out *out);

#ifdef __cplusplus
}
#endif
#endif
