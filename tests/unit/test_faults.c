/* SPDX-License-Identifier: MIT */
/* test_faults.c: fault injection on the streaming estimator (issue 7, point 2; the lead's
 * test_estimator.c covers NaN, flat and saturated channels): a burst of mains hum, a motion-
 * artefact spike, lost samples (a gap, in three forms), a channel returning after a drop-out,
 * and the load changing mid-session. For each: the estimator keeps running (one row per
 * frame), the output says what it saw, the angle stays inside the joint limits, no output is
 * ever NaN/inf, and after the fault clears the angle rejoins the fault-free run within a
 * stated time (docs/robustness.md has the measured figures). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/estimator.h"
#include "simdata.h"
#include "xt.h"
XT_MAIN_DEFS

#define R2D 57.29577951308232
#define PI 3.14159265358979323846
/* Recovery: after a fault clears, the angle is back within REJOIN_DEG of the fault-free run
 * and stays there, no later than REJOIN_FRAMES frames (3.5 s, 1.4 movement cycles of 2.5 s)
 * after it. Measured 53-263 frames (docs/robustness.md): the UKF re-converges at the next
 * hold or reversal of the movement, so the time depends on the phase of the cycle. */
#define REJOIN_DEG 2.0
#define REJOIN_FRAMES 350u

static size_t run_est(const emgss_est_cfg *cfg, const emgss_real *emg, size_t n_samples, emgss_est_out *o,
                      size_t cap)
{
    emgss_est est;
    size_t bl = emgss_est_buf_len(cfg);
    emgss_real *buf = malloc(bl * sizeof *buf);
    XT_REQUIRE(buf && emgss_est_init(&est, cfg, buf, bl) == EMGSS_OK);
    size_t got = 0;
    for (size_t done = 0; done < n_samples;) { /* 7 ms blocks: not aligned with frames */
        size_t chunk = n_samples - done < 14 ? n_samples - done : 14;
        got += emgss_est_process(&est, emg + done * cfg->n_ch, chunk, o + got, cap - got);
        done += chunk;
    }
    free(buf);
    return got;
}

/* every row finite, inside the limits, variances >= 0 */
static int rows_sane(const emgss_est_cfg *c, const emgss_est_out *o, size_t n)
{
    int ok = 1;
    for (size_t k = 0; k < n; k++)
        for (unsigned j = 0; j < c->n_joints; j++) {
            const emgss_est_out *r = &o[k];
            int fin = isfinite((double)r->angle_rad[j]) && isfinite((double)r->vel_rad_s[j]) &&
                      isfinite((double)r->acc_rad_s2[j]) && isfinite((double)r->angle_var[j]) &&
                      isfinite((double)r->vel_var[j]) && isfinite((double)r->acc_var[j]) && isfinite((double)r->nis);
            int lim = r->angle_rad[j] >= c->theta_min_rad[j] && r->angle_rad[j] <= c->theta_max_rad[j];
            if (!fin || !lim || r->angle_var[j] < 0) {
                if (ok) fprintf(stderr, "row %zu joint %u: angle %g (limits %g..%g) fin %d\n", k, j,
                                (double)r->angle_rad[j], (double)c->theta_min_rad[j], (double)c->theta_max_rad[j], fin);
                ok = 0;
            }
        }
    return ok;
}

/* first frame >= from after which |a - b| stays below tol_deg until `to`; `to` if never */
static size_t rejoin_frame(const emgss_est_out *a, const emgss_est_out *b, size_t from, size_t to, double tol_deg)
{
    size_t last_bad = from;
    int any_bad = 0;
    for (size_t k = from; k < to; k++)
        if (fabs((double)a[k].angle_rad[0] - (double)b[k].angle_rad[0]) * R2D >= tol_deg) {
            last_bad = k;
            any_bad = 1;
        }
    return any_bad ? last_bad + 1 : from;
}

/* frames after `from` until the angle stays within tol of the clean run, for the report */
static void report_rejoin(const char *what, const emgss_est_out *a, const emgss_est_out *b, size_t from, size_t to)
{
    printf("  %s: rejoins the fault-free run within 1/2/5 deg after %zu/%zu/%zu frames\n", what,
           rejoin_frame(a, b, from, to, 1.0) - from, rejoin_frame(a, b, from, to, 2.0) - from,
           rejoin_frame(a, b, from, to, 5.0) - from);
}

static double rmse_deg(const emgss_est_out *o, const double *truth, size_t k0, size_t k1)
{
    double se = 0;
    for (size_t k = k0; k < k1; k++) {
        double d = (double)o[k].angle_rad[0] - truth[k];
        se += d * d;
    }
    return sqrt(se / (double)(k1 - k0)) * R2D;
}

static double mean_nis(const emgss_est_out *o, size_t k0, size_t k1)
{
    double s = 0;
    for (size_t k = k0; k < k1; k++) s += (double)o[k].nis;
    return s / (double)(k1 - k0);
}

static xt_session S;        /* knee, 4 channels, 2 kHz, 20 s */
static emgss_est_cfg CFG;   /* calibrated on another seed; flat/sat detection on */
static emgss_est_out *CLEAN, *F;
static size_t NF, FL, NCH;
static emgss_real *EMG;     /* a working copy of S.emg */

static void fresh_copy(void) { memcpy(EMG, S.emg, S.lay.n_samples * NCH * sizeof *EMG); }
static size_t frame_sample(size_t k) { return k * FL; }

/* 1. A burst of 50 Hz mains hum, 1 mV on every channel (the EMG is ~1 mV RMS at full
 *    excitation), frames 600-899 (3 s). Without a notch the hum passes the 20-450 Hz band-pass
 *    and inflates every feature: the estimator keeps running and its NIS (the output's
 *    consistency statistic) says the measurements disagree with the model; the angle rejoins
 *    the clean run (REJOIN_*) after the burst. With notch_hz = 50 the deviation during the
 *    burst is under a quarter of that without the notch. */
static void test_mains_hum(void)
{
    fresh_copy();
    for (size_t i = frame_sample(600); i < frame_sample(900); i++)
        for (size_t c = 0; c < NCH; c++)
            EMG[i * NCH + c] += (emgss_real)(1.0 * sin(2 * PI * 50.0 * (double)i / 2000.0 + 0.7 * (double)c));
    size_t got = run_est(&CFG, EMG, S.lay.n_samples, F, NF);
    XT_EQ_INT(got, NF);
    XT_CHECK(rows_sane(&CFG, F, got));
    double nis_clean = mean_nis(CLEAN, 600, 900), nis_hum = mean_nis(F, 600, 900);
    printf("hum, no notch: NIS during burst %.3g (clean %.3g); RMSE burst %.2f deg (clean %.2f)\n", nis_hum,
           nis_clean, rmse_deg(F, S.frame_angle, 600, 900), rmse_deg(CLEAN, S.frame_angle, 600, 900));
    XT_CHECK_MSG(nis_hum > 5.0 * nis_clean, "NIS %.3g vs clean %.3g", nis_hum, nis_clean);
    report_rejoin("hum", F, CLEAN, 900, NF);
    size_t back = rejoin_frame(F, CLEAN, 900, NF, REJOIN_DEG);
    XT_CHECK_MSG(back <= 900 + REJOIN_FRAMES, "rejoined after %zu frames", back - 900);
    double se0 = 0;
    for (size_t k = 600; k < 900; k++) {
        double d = ((double)F[k].angle_rad[0] - (double)CLEAN[k].angle_rad[0]) * R2D;
        se0 += d * d;
    }
    const double dev_no_notch = sqrt(se0 / 300);
    /* with the notch: calibrated the same way, the hum is (nearly) invisible */
    static emgss_est_cfg nc;
    nc = CFG;
    nc.notch_hz = 50.0;
    emgss_est_out *cn = malloc(NF * sizeof *cn);
    XT_REQUIRE(cn);
    run_est(&nc, S.emg, S.lay.n_samples, cn, NF); /* notch on, no hum */
    got = run_est(&nc, EMG, S.lay.n_samples, F, NF);
    XT_EQ_INT(got, NF);
    XT_CHECK(rows_sane(&nc, F, got));
    double maxd = 0, se = 0;
    for (size_t k = 600; k < 900; k++) {
        double d = ((double)F[k].angle_rad[0] - (double)cn[k].angle_rad[0]) * R2D;
        if (k >= 625) maxd = fmax(maxd, fabs(d));
        se += d * d;
    }
    const double dev_notch = sqrt(se / 300);
    printf("hum: RMS deviation from the hum-free run during the burst %.2f deg without notch, %.2f with\n",
           dev_no_notch, dev_notch);
    report_rejoin("hum+notch", F, cn, 900, NF);
    XT_CHECK_MSG(dev_notch < 0.25 * dev_no_notch, "notch %.2f vs %.2f deg", dev_notch, dev_no_notch);
    XT_CHECK(rejoin_frame(F, cn, 900, NF, REJOIN_DEG) <= 900 + REJOIN_FRAMES);
    printf("hum, notch 50 Hz: max |angle - angle without hum| from 0.25 s into the burst %.2f deg\n", maxd);
    free(cn);
}

/* 2. A motion-artefact spike: 8 mV, a 20 ms half-sine on every channel at frame 700, beyond
 *    sat_abs (2.5 mV): every channel is flagged saturated and masked for that frame and
 *    fault_hold_frames after; the UKF predicts through it; the angle rejoins the clean run
 *    (REJOIN_*). A smaller artefact (2 mV, below sat_abs, 4 Hz damped) is filtered by the
 *    band-pass: nothing is masked and the angle stays within 3 deg of the clean run. */
static void test_artefact_spike(void)
{
    fresh_copy();
    const size_t i0 = frame_sample(700), len = 40;
    for (size_t i = 0; i < len; i++)
        for (size_t c = 0; c < NCH; c++) EMG[(i0 + i) * NCH + c] += (emgss_real)(8.0 * sin(PI * (double)i / (double)len));
    size_t got = run_est(&CFG, EMG, S.lay.n_samples, F, NF);
    XT_EQ_INT(got, NF);
    XT_CHECK(rows_sane(&CFG, F, got));
    XT_CHECK(F[700].ch_saturated == 0xFu);
    XT_CHECK(F[700].ch_in_use == 0);
    XT_CHECK(F[700 + (size_t)CFG.fault_hold_frames / 2].ch_in_use == 0);
    XT_CHECK(F[702 + (size_t)CFG.fault_hold_frames].ch_in_use == 0xFu);
    report_rejoin("spike", F, CLEAN, 702 + (size_t)CFG.fault_hold_frames, NF);
    size_t back = rejoin_frame(F, CLEAN, 702 + (size_t)CFG.fault_hold_frames, NF, REJOIN_DEG);
    printf("spike 8 mV: all channels masked for %zu frames\n", (size_t)CFG.fault_hold_frames + 1);
    XT_CHECK(back <= 702 + (size_t)CFG.fault_hold_frames + REJOIN_FRAMES);
    /* the slow artefact below the saturation threshold */
    fresh_copy();
    for (size_t i = 0; i < 1000; i++) {
        double t = (double)i / 2000.0;
        for (size_t c = 0; c < NCH; c++)
            EMG[(i0 + i) * NCH + c] += (emgss_real)(2.0 * exp(-t / 0.1) * sin(2 * PI * 4.0 * t));
    }
    got = run_est(&CFG, EMG, S.lay.n_samples, F, NF);
    XT_CHECK(rows_sane(&CFG, F, got));
    double maxd = 0;
    unsigned masked = 0;
    for (size_t k = 690; k < 800; k++) {
        maxd = fmax(maxd, fabs((double)F[k].angle_rad[0] - (double)CLEAN[k].angle_rad[0]) * R2D);
        masked |= ~F[k].ch_in_use & 0xFu;
    }
    printf("4 Hz artefact 2 mV: max deviation %.3f deg, channels masked 0x%x\n", maxd, masked);
    XT_CHECK(maxd < 3.0);
    XT_CHECK(masked == 0);
}

/* 3. Lost samples: 0.5 s (frames 800-849) never delivered, in three forms:
 *    (a) filled with NaN by the driver (the recommended way to signal a gap): every channel
 *        flagged non-finite and masked, the UKF predicts open loop, rejoin (REJOIN_*);
 *    (b) filled with zeros: flagged flat (flat_rms) and masked, the same recovery;
 *    (c) simply missing (the stream jumps 0.5 s ahead): the estimator cannot see it, keeps
 *        running, and re-converges on the (jumped) truth: RMSE over 2-3 s after the jump
 *        within 1 deg of the clean run's. */
static void test_gap(void)
{
    const size_t g0 = frame_sample(800), g1 = frame_sample(850);
    for (int form = 0; form < 2; form++) {
        fresh_copy();
        for (size_t i = g0; i < g1; i++)
            for (size_t c = 0; c < NCH; c++) EMG[i * NCH + c] = form == 0 ? (emgss_real)NAN : 0;
        size_t got = run_est(&CFG, EMG, S.lay.n_samples, F, NF);
        XT_EQ_INT(got, NF);
        XT_CHECK(rows_sane(&CFG, F, got));
        if (form == 0) XT_CHECK(F[820].ch_nonfinite == 0xFu);
        else XT_CHECK(F[820].ch_flat == 0xFu);
        XT_CHECK(F[820].ch_in_use == 0);
        size_t ret = 0;
        for (size_t k = 850; k < NF && !ret; k++)
            if (F[k].ch_in_use == 0xFu) ret = k;
        XT_CHECK_MSG(ret && ret <= 852 + (size_t)CFG.fault_hold_frames, "channels back at %zu", ret);
        report_rejoin("gap", F, CLEAN, ret, NF);
        size_t back = rejoin_frame(F, CLEAN, ret, NF, REJOIN_DEG);
        printf("gap filled with %s: channels back in use %zu frames after it\n", form == 0 ? "NaN" : "zeros", ret - 850);
        XT_CHECK(back <= ret + REJOIN_FRAMES);
    }
    /* (c) the samples are missing */
    const size_t n_drop = g1 - g0, ns = S.lay.n_samples - n_drop;
    memcpy(EMG, S.emg, g0 * NCH * sizeof *EMG);
    memcpy(EMG + g0 * NCH, S.emg + g1 * NCH, (S.lay.n_samples - g1) * NCH * sizeof *EMG);
    size_t got = run_est(&CFG, EMG, ns, F, NF);
    XT_EQ_INT(got, NF - 50);
    XT_CHECK(rows_sane(&CFG, F, got));
    /* truth after the jump: frame k of F is frame k + 50 of the session */
    double se = 0, se_c = 0;
    for (size_t k = 1000; k < 1100; k++) {
        double d = (double)F[k].angle_rad[0] - S.frame_angle[k + 50];
        double dc = (double)CLEAN[k + 50].angle_rad[0] - S.frame_angle[k + 50];
        se += d * d;
        se_c += dc * dc;
    }
    double e = sqrt(se / 100) * R2D, ec = sqrt(se_c / 100) * R2D;
    printf("gap of missing samples: RMSE 2-3 s after the jump %.2f deg (clean %.2f)\n", e, ec);
    XT_CHECK(e < ec + 1.0);
}

/* 4. A channel returning after a drop-out: channel 1's electrode off (a 0.002 mV noise floor
 *    only) for 2 s, frames 500-699, then back with a 0.5 mV DC step (a new contact potential):
 *    flagged flat and masked during the drop-out, in use again within fault_hold_frames + 2
 *    frames of its return, the angle rejoins the clean run (REJOIN_*) after that. */
static void test_channel_return(void)
{
    fresh_copy();
    uint64_t s = 12345;
    for (size_t i = frame_sample(500); i < frame_sample(700); i++) {
        s ^= s << 13, s ^= s >> 7, s ^= s << 17;
        EMG[i * NCH + 1] = (emgss_real)(0.002 * ((double)(s % 2001) / 1000.0 - 1.0));
    }
    for (size_t i = frame_sample(700); i < S.lay.n_samples; i++) EMG[i * NCH + 1] += EMGSS_R(0.5);
    size_t got = run_est(&CFG, EMG, S.lay.n_samples, F, NF);
    XT_EQ_INT(got, NF);
    XT_CHECK(rows_sane(&CFG, F, got));
    XT_CHECK(F[550].ch_flat & 2u);
    XT_CHECK(!(F[550].ch_in_use & 2u));
    XT_CHECK(F[550].ch_in_use == 0xDu);
    size_t ret = 0;
    for (size_t k = 700; k < NF && !ret; k++)
        if (F[k].ch_in_use & 2u) ret = k;
    XT_CHECK_MSG(ret && ret <= 702 + (size_t)CFG.fault_hold_frames, "channel back at frame %zu", ret);
    report_rejoin("drop-out", F, CLEAN, ret, NF);
    size_t back = rejoin_frame(F, CLEAN, ret, NF, REJOIN_DEG);
    printf("drop-out: channel 1 back in use %zu frames after it returns\n", ret - 700);
    XT_CHECK(back <= ret + REJOIN_FRAMES);
}

/* 5. The load changes mid-session: an IRL model calibrated on 0 kg and 3 kg trials; the
 *    session runs 0 kg for 20 s, then 3 kg for 20 s, and emgss_est_set_load(3) is called at
 *    the switch. The output stays sane; the error in the loaded half with set_load is no worse
 *    than (within 0.5 deg of) a fresh estimator started at 3 kg, and set_load with an invalid
 *    load is refused and changes nothing. */
static void test_load_change(void)
{
    xt_session cal[2], run[2];
    XT_REQUIRE(xt_session_make(&cal[0], EMGSS_SIM_KNEE, 0.0, 41, 20.0) == 0);
    XT_REQUIRE(xt_session_make(&cal[1], EMGSS_SIM_KNEE, 3.0, 42, 20.0) == 0);
    XT_REQUIRE(xt_session_make(&run[0], EMGSS_SIM_KNEE, 0.0, 43, 20.0) == 0);
    XT_REQUIRE(xt_session_make(&run[1], EMGSS_SIM_KNEE, 3.0, 44, 20.0) == 0);
    static emgss_est_cfg c;
    const double loads[2] = {0.0, 3.0};
    XT_REQUIRE(xt_calibrate(cal, 2, EMGSS_CALIB_EMGSS, &c, loads) == EMGSS_OK);
    XT_CHECK(c.irl_enabled == 1);
    c.load_kg = 0.0;
    const size_t ns = run[0].lay.n_samples, nf = run[0].lay.n_frames;
    emgss_est est;
    size_t bl = emgss_est_buf_len(&c);
    emgss_real *buf = malloc(bl * sizeof *buf);
    emgss_est_out *o = malloc(2 * nf * sizeof *o), *o3 = malloc(nf * sizeof *o3);
    XT_REQUIRE(buf && o && o3);
    XT_REQUIRE(emgss_est_init(&est, &c, buf, bl) == EMGSS_OK);
    size_t got = emgss_est_process(&est, run[0].emg, ns, o, 2 * nf);
    XT_CHECK(emgss_est_set_load(&est, -1.0) == EMGSS_EINVAL);
    XT_CHECK(emgss_est_set_load(&est, (double)NAN) == EMGSS_EINVAL);
    XT_CHECK(emgss_est_set_load(&est, 3.0) == EMGSS_OK);
    got += emgss_est_process(&est, run[1].emg, ns, o + got, 2 * nf - got);
    XT_EQ_INT(got, 2 * nf);
    XT_CHECK(rows_sane(&c, o, got));
    /* reference: a fresh estimator configured for 3 kg */
    static emgss_est_cfg c3;
    c3 = c;
    c3.load_kg = 3.0;
    run_est(&c3, run[1].emg, ns, o3, nf);
    double e_switch = rmse_deg(o + nf, run[1].frame_angle, 100, nf);
    double e_fresh = rmse_deg(o3, run[1].frame_angle, 100, nf);
    /* and the same switch without telling the estimator */
    static emgss_est_cfg c0;
    c0 = c;
    XT_REQUIRE(emgss_est_init(&est, &c0, buf, bl) == EMGSS_OK);
    emgss_est_process(&est, run[0].emg, ns, o, 2 * nf);
    emgss_est_process(&est, run[1].emg, ns, o + nf, nf);
    double e_stale = rmse_deg(o + nf, run[1].frame_angle, 100, nf);
    printf("load 0 -> 3 kg: RMSE loaded half with set_load %.2f deg, fresh 3 kg estimator %.2f, "
           "without set_load %.2f\n", e_switch, e_fresh, e_stale);
    XT_CHECK(e_switch < e_fresh + 0.5);
    free(buf);
    free(o);
    free(o3);
    for (int i = 0; i < 2; i++) {
        xt_session_free(&cal[i]);
        xt_session_free(&run[i]);
    }
}

int main(void)
{
    xt_session cal;
    XT_REQUIRE(xt_session_make(&cal, EMGSS_SIM_KNEE, 0.0, 31, 20.0) == 0);
    XT_REQUIRE(xt_calibrate(&cal, 1, EMGSS_CALIB_EMGSS, &CFG, NULL) == EMGSS_OK);
    xt_session_free(&cal);
    CFG.flat_rms = EMGSS_R(0.005);
    CFG.sat_abs = EMGSS_R(2.5);
    XT_REQUIRE(xt_session_make(&S, EMGSS_SIM_KNEE, 0.0, 32, 20.0) == 0);
    NF = S.lay.n_frames;
    FL = S.lay.frame_len;
    NCH = S.lay.n_ch;
    CLEAN = malloc(NF * sizeof *CLEAN);
    F = malloc(NF * sizeof *F);
    EMG = malloc(S.lay.n_samples * NCH * sizeof *EMG);
    XT_REQUIRE(CLEAN && F && EMG);
    XT_EQ_INT(run_est(&CFG, S.emg, S.lay.n_samples, CLEAN, NF), NF);
    XT_CHECK(rows_sane(&CFG, CLEAN, NF));
    for (size_t k = 0; k < NF; k++) XT_CHECK(CLEAN[k].ch_in_use == 0xFu);
    printf("clean: RMSE %.2f deg, fault_hold_frames %zu\n", rmse_deg(CLEAN, S.frame_angle, 50, NF),
           (size_t)CFG.fault_hold_frames);
    test_mains_hum();
    test_artefact_spike();
    test_gap();
    test_channel_return();
    test_load_change();
    free(CLEAN);
    free(F);
    free(EMG);
    xt_session_free(&S);
    return XT_DONE();
}
