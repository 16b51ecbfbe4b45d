/* SPDX-License-Identifier: MIT */
/* simdata.h: simulated sessions and calibrated models for estimator tests (test code only). */
#ifndef EMGSS_TEST_SIMDATA_H
#define EMGSS_TEST_SIMDATA_H

#include <stdlib.h>
#include "emgss/calib.h"
#include "emgss/sim.h"

typedef struct xt_session {
    emgss_sim_layout lay;
    emgss_real *emg;     /* [n_samples * n_ch] */
    double *angle;       /* [n_samples * n_joints] true angle */
    double *frame_angle; /* [n_frames * n_joints] */
} xt_session;

static inline int xt_session_make(xt_session *s, emgss_sim_motion mo, double load, unsigned seed, double dur_s)
{
    emgss_sim_cfg c;
    emgss_sim_cfg_default(&c, mo);
    c.load_kg = load;
    c.seed = seed;
    c.duration_s = dur_s;
    if (emgss_sim_layout_of(&c, &s->lay) != EMGSS_OK) return -1;
    size_t ns = s->lay.n_samples, nch = s->lay.n_ch, nj = s->lay.n_joints;
    double *e = malloc(ns * nch * sizeof *e);
    s->angle = malloc(ns * nj * sizeof *s->angle);
    s->emg = malloc(ns * nch * sizeof *s->emg);
    s->frame_angle = malloc(s->lay.n_frames * nj * sizeof *s->frame_angle);
    if (!e || !s->angle || !s->emg || !s->frame_angle) return -1;
    emgss_sim_out o = {e, s->angle, NULL, NULL, NULL};
    if (emgss_sim_run(&c, &o) != EMGSS_OK) return -1;
    for (size_t i = 0; i < ns * nch; i++) s->emg[i] = (emgss_real)e[i];
    free(e);
    emgss_calib_frame_angle(s->angle, s->lay.n_frames * s->lay.frame_len, (unsigned)nj, s->lay.frame_len, s->frame_angle);
    return 0;
}

static inline void xt_session_free(xt_session *s)
{
    free(s->emg);
    free(s->angle);
    free(s->frame_angle);
}

/* Base configuration for a session: channels on their joints (first half knee, second ankle). */
static inline void xt_base_cfg(const xt_session *s, emgss_est_cfg *base)
{
    emgss_est_cfg_default(base, (uint16_t)s->lay.n_ch, (uint8_t)s->lay.n_joints, 2000.0);
    for (unsigned ch = 0; ch < s->lay.n_ch; ch++)
        base->channels[ch].joint[0] = (uint8_t)(s->lay.n_joints > 1 ? ch * s->lay.n_joints / s->lay.n_ch : 0);
}

/* A simulated knee trial at 1 kHz for the evaluation tests (seed, load, duration): the EMG as
 * emgss_real, the angle (rad), n samples; *base its default configuration. emg and angle NULL
 * when the simulator refuses or memory runs out. Free emg and angle. */
typedef struct xt_knee_trial { emgss_real *emg; double *angle; size_t n; } xt_knee_trial;

static inline xt_knee_trial xt_knee_trial_make(uint64_t seed, double load_kg, double duration_s, emgss_est_cfg *base)
{
    emgss_sim_cfg c;
    emgss_sim_layout lay;
    xt_knee_trial t = {NULL, NULL, 0};
    emgss_sim_cfg_default(&c, EMGSS_SIM_KNEE);
    c.fs_hz = 1000;
    c.duration_s = duration_s;
    c.seed = seed;
    c.load_kg = load_kg;
    if (emgss_sim_layout_of(&c, &lay) != EMGSS_OK) return t;
    double *emg = malloc(lay.n_samples * lay.n_ch * sizeof *emg);
    t.emg = malloc(lay.n_samples * lay.n_ch * sizeof *t.emg);
    t.angle = malloc(lay.n_samples * sizeof *t.angle);
    t.n = lay.n_samples;
    emgss_sim_out o = {emg, t.angle, NULL, NULL, NULL};
    if (!emg || !t.emg || !t.angle || emgss_sim_run(&c, &o) != EMGSS_OK) {
        free(emg);
        free(t.emg);
        free(t.angle);
        t.emg = NULL;
        t.angle = NULL;
        return t;
    }
    for (size_t i = 0; i < lay.n_samples * lay.n_ch; i++) t.emg[i] = (emgss_real)emg[i];
    free(emg);
    emgss_est_cfg_default(base, (uint16_t)lay.n_ch, 1, c.fs_hz);
    return t;
}

static inline emgss_status xt_calibrate(const xt_session *s, size_t n, emgss_calib_model model, emgss_est_cfg *cfg,
                                        const double *loads)
{
    emgss_est_cfg base;
    xt_base_cfg(&s[0], &base);
    emgss_calib_trial tr[8];
    for (size_t i = 0; i < n && i < 8; i++) {
        tr[i].emg = s[i].emg;
        tr[i].n_samples = s[i].lay.n_samples;
        tr[i].angle_rad = s[i].angle;
        tr[i].load_kg = loads ? loads[i] : 0.0;
        tr[i].use_frame = NULL;
    }
    emgss_calib_opts opt;
    emgss_calib_opts_default(&opt, model);
    emgss_calib_report rep;
    return emgss_calib_run(&base, &opt, tr, n, cfg, &rep);
}

#endif
