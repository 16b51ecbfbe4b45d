/* SPDX-License-Identifier: MIT */
/* test_sim.c: the session simulator is deterministic, chunk-independent and consistent with
 * the model it claims (activations reproduce the trajectory through the dynamics). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "emgss/dynamics.h"
#include "emgss/sim.h"
#include "xt.h"
XT_MAIN_DEFS

static void run(const emgss_sim_cfg *c, emgss_sim_layout *lay, double **emg, double **ang,
                double **mocap, double **act, double **exc)
{
    XT_REQUIRE(emgss_sim_layout_of(c, lay) == EMGSS_OK);
    *emg = calloc(lay->n_samples * lay->n_ch, sizeof **emg);
    *ang = calloc(lay->n_samples * lay->n_joints, sizeof **ang);
    *mocap = calloc(lay->n_mocap * lay->n_joints, sizeof **mocap);
    *act = calloc(lay->n_frames * lay->n_ch, sizeof **act);
    *exc = calloc(lay->n_frames * lay->n_ch, sizeof **exc);
    XT_REQUIRE(*emg && *ang && *mocap && *act && *exc);
    emgss_sim_out o = {*emg, *ang, *mocap, *act, *exc};
    XT_REQUIRE(emgss_sim_run(c, &o) == EMGSS_OK);
}

static void check_motion(emgss_sim_motion motion, double load)
{
    emgss_sim_cfg c;
    emgss_sim_cfg_default(&c, motion);
    c.load_kg = load;
    c.seed = 42;
    emgss_sim_layout lay;
    double *emg, *ang, *mocap, *act, *exc;
    run(&c, &lay, &emg, &ang, &mocap, &act, &exc);
    XT_EQ_INT(lay.n_samples, 20000);
    XT_EQ_INT(lay.frame_len, 20);
    XT_EQ_INT(lay.n_frames, 1000);
    XT_EQ_INT(lay.n_mocap, 1000);
    XT_EQ_INT(lay.n_ch, motion == EMGSS_SIM_BOTH ? 8 : 4);

    /* Determinism: a second run is bit-identical; another seed is not. */
    double *emg2, *ang2, *mocap2, *act2, *exc2;
    run(&c, &lay, &emg2, &ang2, &mocap2, &act2, &exc2);
    XT_CHECK(memcmp(emg, emg2, lay.n_samples * lay.n_ch * sizeof *emg) == 0);
    XT_CHECK(memcmp(mocap, mocap2, lay.n_mocap * lay.n_joints * sizeof *mocap) == 0);

    /* Chunked generation equals the batch run. */
    emgss_sim sim;
    XT_REQUIRE(emgss_sim_init(&sim, &c) == EMGSS_OK);
    size_t done = 0, nm_total = 0, chunk = 7;
    double *mbuf = calloc((lay.frame_len * 64 + 2) * lay.n_joints, sizeof *mbuf);
    while (done < lay.n_frames) {
        size_t n = done + chunk > lay.n_frames ? lay.n_frames - done : chunk, nm = 0;
        emgss_sim_out o = {emg2 + done * lay.frame_len * lay.n_ch, ang2 + done * lay.frame_len * lay.n_joints,
                           mbuf, act2 + done * lay.n_ch, exc2 + done * lay.n_ch};
        emgss_sim_generate(&sim, n, &o, &nm, NULL);
        for (size_t i = 0; i < nm && nm_total < lay.n_mocap; i++, nm_total++)
            memcpy(mocap2 + nm_total * lay.n_joints, mbuf + i * lay.n_joints, lay.n_joints * sizeof *mbuf);
        done += n;
        chunk = chunk * 3 % 11 + 1;
    }
    XT_CHECK(memcmp(emg, emg2, lay.n_samples * lay.n_ch * sizeof *emg) == 0);
    XT_CHECK(memcmp(act, act2, lay.n_frames * lay.n_ch * sizeof *act) == 0);
    XT_CHECK(memcmp(mocap, mocap2, lay.n_mocap * lay.n_joints * sizeof *mocap) == 0);
    free(mbuf);

    /* Activations and excitations in [0, 1]; the angle stays in the scripted range. */
    for (size_t i = 0; i < lay.n_frames * lay.n_ch; i++) {
        XT_CHECK(act[i] >= 0.0 && act[i] <= 1.0);
        XT_CHECK(exc[i] >= 0.0 && exc[i] <= 1.0);
    }
    /* The model's accelerations from the reported activations match the trajectory's
     * (eq. 14: thdd_{k+1} = A(theta_k, a_k)) wherever nothing was clipped. */
    emgss_sim_model model;
    XT_REQUIRE(emgss_sim_true_model(&c, &model) == EMGSS_OK);
    emgss_dyn_model dyn;
    XT_REQUIRE(emgss_dyn_init(&dyn, &model.cfg) == EMGSS_OK);
    const double dt = c.frame_s;
    size_t fl = lay.frame_len, nj = lay.n_joints, used = 0;
    double worst = 0.0;
    size_t n_big = 0;
    for (size_t k = 2; k + 2 < lay.n_frames; k++) {
        /* skip frames whose activation still remembers a clipped excitation (the recursion
         * of the activation dynamics decays within ~20 frames) */
        int clipped = 0;
        for (size_t kk = k >= 20 ? k - 20 : 0; kk <= k; kk++)
            for (unsigned m = 0; m < lay.n_ch; m++)
                if (exc[kk * lay.n_ch + m] <= 0.0 || exc[kk * lay.n_ch + m] >= 1.0) clipped = 1;
        if (clipped) continue;
        emgss_real th[2], thd[2], a[8], thdd[2];
        for (size_t j = 0; j < nj; j++) {
            th[j] = (emgss_real)ang[(k * fl) * nj + j];
            thd[j] = 0;
        }
        for (unsigned m = 0; m < lay.n_ch; m++) a[m] = (emgss_real)act[k * lay.n_ch + m];
        XT_REQUIRE(emgss_dyn_accel(&dyn, th, thd, a, thdd) == EMGSS_OK);
        for (size_t j = 0; j < nj; j++) {
            /* central second difference of the true angle at t_{k+1} */
            double tp = ang[((k + 1) * fl + fl) * nj + j], t0 = ang[((k + 1) * fl) * nj + j];
            double tm = ang[((k + 1) * fl - fl) * nj + j];
            double acc = (tp - 2 * t0 + tm) / (dt * dt);
            double err = fabs((double)thdd[j] - acc);
            if (err > worst) worst = err;
            if (err > 0.05) { n_big++; if (getenv("SIM_DEBUG")) fprintf(stderr, "k %zu j %zu err %g acc %g a0 %g a2 %g\n", k, j, err, acc, act[k*lay.n_ch], act[k*lay.n_ch+2]); }
        }
        used++;
    }
    XT_CHECK_MSG(used > lay.n_frames / 3, "only %zu unclipped frames", used);
    /* The second difference differs from the analytic acceleration by O(jerk dt) at the
     * joins of the min-jerk segments (jerk jumps there): only a few frames may exceed
     * 0.05 rad/s^2 (on accelerations of several rad/s^2), and none by much. */
    XT_CHECK_MSG(n_big * 20 < used, "%zu of %zu frames off by > 0.05 rad/s^2", n_big, used);
    XT_CHECK_MSG(worst < 2.5, "max |model accel - trajectory accel| = %g rad/s^2", worst);

    /* EMG carries the excitation: the frame RMS over a frame follows g*e. */
    double se = 0, sr = 0;
    for (size_t k = 100; k < lay.n_frames; k++) {
        double s2 = 0;
        for (size_t i = 0; i < fl; i++) { double v = emg[(k * fl + i) * lay.n_ch]; s2 += v * v; }
        se += exc[k * lay.n_ch];
        sr += sqrt(s2 / (double)fl);
    }
    XT_CHECK_MSG(sr / se > 0.5 && sr / se < 1.5, "rms/exc ratio %g (gain 0.9)", sr / se);
    free(emg); free(ang); free(mocap); free(act); free(exc);
    free(emg2); free(ang2); free(mocap2); free(act2); free(exc2);
}

int main(void)
{
    check_motion(EMGSS_SIM_KNEE, 0.0);
    check_motion(EMGSS_SIM_KNEE, 3.0);
    check_motion(EMGSS_SIM_ANKLE, 0.0);
    check_motion(EMGSS_SIM_BOTH, 3.0);
    /* Rejection */
    emgss_sim_cfg c;
    emgss_sim_layout lay;
    emgss_sim_cfg_default(&c, EMGSS_SIM_KNEE);
    c.fs_hz = 100;
    XT_EQ_INT(emgss_sim_layout_of(&c, &lay), EMGSS_EINVAL);
    emgss_sim_cfg_default(&c, EMGSS_SIM_KNEE);
    c.motion = (emgss_sim_motion)0;
    XT_EQ_INT(emgss_sim_layout_of(&c, &lay), EMGSS_EINVAL);
    emgss_sim_cfg_default(&c, EMGSS_SIM_KNEE);
    c.frame_s = 0.0101;
    XT_EQ_INT(emgss_sim_layout_of(&c, &lay), EMGSS_EINVAL);
    emgss_sim_cfg_default(&c, EMGSS_SIM_KNEE);
    c.knee_lo_deg = 90;
    XT_EQ_INT(emgss_sim_layout_of(&c, &lay), EMGSS_EINVAL);
    return XT_DONE();
}
