/* SPDX-License-Identifier: MIT */
/* bench_accuracy.c: accuracy on simulated sessions over many seeds (issue 4, point 4).
 * For each motion (knee, ankle, both) and seed s: calibrate on two 20 s trials (0 and 3 kg,
 * seeds s and s+1000) and test on two unseen 20 s trials (0 and 3 kg, seeds s+2000, s+3000),
 * started from the training prior. Prints one CSV row per (motion, seed, method, joint) with
 * RMSE (deg) and CC, and for the methods with a variance (ukf, ukf_irl, emgss) the sd's scores
 * against the ground truth (eval.h emgss_eval_var_score_of: the share of scored frames inside
 * +-1 sd and +-2 sd, the RMS sd in deg, the mean NLL per frame; empty for hmm), and a summary
 * per (motion, method, joint). Not a ctest test: run it as
 *     build/bench/bench_accuracy [n_seeds [dump_prefix]]      (default 10)
 * With dump_prefix, each emgss test run also writes PREFIX_motion_sSEED_jJOINT_LOADkg.csv
 * (frame, truth, estimate, ridge read-out, deg) for plotting. A `split` line per motion and
 * joint gives emgss's RMSE over the first cycle and after it (pooled over the runs).     */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/calib.h"
#include "emgss/estimator.h"
#include "emgss/eval.h"
#include "emgss/sim.h"
#include "simdata.h"

#define R2D 57.29577951308232
#define DUR_S 20.0
#define SKIP_FRAMES 110
/* the end of the first flexion-extension cycle: 0.5 s of rest + one 2.5 s cycle (sim.h) */
#define FIRST_CYCLE_END 300

/* emgss's squared error summed over the first cycle's scored frames and over the rest, and
 * their frame counts, over every test run of a motion and joint (the error split line) */
static double split_se[2][2];
static size_t split_n[2][2];

/* a test session (tests/common/simdata.h) and its load */
typedef struct sess { xt_session x; double load; } sess;

static int make(sess *s, emgss_sim_motion mo, double load, unsigned seed)
{
    s->load = load;
    return xt_session_make(&s->x, mo, load, seed, DUR_S);
}

/* optional per-frame dump (argv[2] = a file prefix): frame, truth, estimate, ridge read-out */
static const char *dump_prefix;
static char dump_name[512];

/* The sd's scores of one test run's joint j (frames from SKIP_FRAMES) into *vs. */
static void var_scores(const emgss_est_out *o, size_t got, const sess *s, unsigned j, emgss_eval_score *vs)
{
    const size_t nj = s->x.lay.n_joints;
    double *p = malloc((got ? got : 1) * sizeof *p), *v = malloc((got ? got : 1) * sizeof *v);
    double *r = malloc((got ? got : 1) * sizeof *r);
    uint8_t *sc = malloc(got ? got : 1);
    vs->n_var = 0;
    vs->coverage_1sd = vs->coverage_2sd = vs->rms_sd_rad = vs->nll = (double)NAN;
    if (p && v && r && sc) {
        for (size_t k = 0; k < got; k++) {
            p[k] = (double)o[k].angle_rad[j];
            v[k] = (double)o[k].angle_var[j];
            r[k] = s->x.frame_angle[k * nj + j];
            sc[k] = k >= SKIP_FRAMES;
        }
        emgss_eval_var_score_of(p, v, r, sc, got, 1, 0, vs);
    }
    free(p); free(v); free(r); free(sc);
}

static void run(const emgss_est_cfg *cfg, const sess *s, unsigned j, double *rmse, double *cc, int split,
                emgss_eval_score *vs)
{
    static emgss_est est;
    size_t bl = emgss_est_buf_len(cfg), nf = s->x.lay.n_frames, nj = s->x.lay.n_joints;
    emgss_real *buf = malloc(bl * sizeof *buf);
    emgss_est_out *o = malloc(nf * sizeof *o);
    emgss_est_cfg c = *cfg;
    c.load_kg = s->load;
    *rmse = *cc = (double)NAN;
    if (buf && o && emgss_est_init(&est, &c, buf, bl) == EMGSS_OK) {
        size_t got = emgss_est_process(&est, s->x.emg, s->x.lay.n_samples, o, nf);
        double se = 0, sp = 0, sr = 0, spp = 0, srr = 0, spr = 0;
        size_t m = 0;
        for (size_t k = SKIP_FRAMES; k < got; k++) {
            double p = (double)o[k].angle_rad[j], r = s->x.frame_angle[k * nj + j];
            se += (p - r) * (p - r); sp += p; sr += r; spp += p * p; srr += r * r; spr += p * r; m++;
            if (split) { split_se[j][k >= FIRST_CYCLE_END] += (p - r) * (p - r); split_n[j][k >= FIRST_CYCLE_END]++; }
        }
        *rmse = sqrt(se / (double)m) * R2D;
        double vp = spp - sp * sp / (double)m, vr = srr - sr * sr / (double)m;
        *cc = vp > 0 && vr > 0 ? (spr - sp * sr / (double)m) / sqrt(vp * vr) : (double)NAN; /* undefined for a constant */
        var_scores(o, got, s, j, vs);
        FILE *df = dump_prefix && dump_name[0] ? fopen(dump_name, "w") : NULL;
        if (df) {
            fputs("frame,truth_deg,est_deg,sensor_deg\n", df);
            for (size_t k = 0; k < got; k++)
                fprintf(df, "%zu,%.4f,%.4f,%.4f\n", k, s->x.frame_angle[k * nj + j] * R2D, (double)o[k].angle_rad[j] * R2D,
                        (double)o[k].ridge_angle_rad[j] * R2D);
            fclose(df);
        }
    }
    free(o);
    free(buf);
}

int main(int argc, char **argv)
{
    unsigned n_seeds = argc > 1 ? (unsigned)atoi(argv[1]) : 10u;
    dump_prefix = argc > 2 ? argv[2] : NULL;
    static const emgss_sim_motion motions[] = {EMGSS_SIM_KNEE, EMGSS_SIM_ANKLE, EMGSS_SIM_BOTH};
    static const char *mname[] = {"knee", "ankle", "both"};
    enum { HMM, UKF, UKF_IRL, EMG, NM };
    static const char *meth[NM] = {"hmm", "ukf", "ukf_irl", "emgss"};
    printf("motion,seed,method,joint,rmse_deg,cc,coverage_1sd,coverage_2sd,rms_sd_deg,nll\n");
    for (unsigned mi = 0; mi < 3; mi++) {
        double sum_r[NM][2] = {{0}}, sum_c[NM][2] = {{0}}, worst[NM][2] = {{0}};
        double sum_v[NM][2][4] = {{{0}}}; /* coverage 1 sd, 2 sd, RMS sd (deg), NLL */
        unsigned n_cc[NM][2] = {{0}}; /* seeds with a defined CC (a constant estimate has none) */
        unsigned nj = 0;
        memset(split_se, 0, sizeof split_se);
        memset(split_n, 0, sizeof split_n);
        for (unsigned sd = 1; sd <= n_seeds; sd++) {
            sess tr[2], te[2];
            if (make(&tr[0], motions[mi], 0, sd) || make(&tr[1], motions[mi], 3, sd + 1000) ||
                make(&te[0], motions[mi], 0, sd + 2000) || make(&te[1], motions[mi], 3, sd + 3000)) return 1;
            nj = tr[0].x.lay.n_joints;
            emgss_est_cfg base;
            emgss_est_cfg_default(&base, (uint16_t)tr[0].x.lay.n_ch, (uint8_t)nj, 2000.0);
            for (unsigned ch = 0; ch < tr[0].x.lay.n_ch; ch++)
                base.channels[ch].joint[0] = (uint8_t)(nj > 1 ? ch * nj / tr[0].x.lay.n_ch : 0);
            emgss_calib_trial ct[2];
            for (int i = 0; i < 2; i++) {
                ct[i].emg = tr[i].x.emg; ct[i].n_samples = tr[i].x.lay.n_samples; ct[i].angle_rad = tr[i].x.angle;
                ct[i].load_kg = tr[i].load; ct[i].use_frame = NULL;
            }
            static emgss_est_cfg cfg[NM];
            emgss_calib_opts opt;
            emgss_calib_report rep;
            emgss_calib_opts_default(&opt, EMGSS_CALIB_PAPER);
            opt.irl = 0;
            int bad = emgss_calib_run(&base, &opt, ct, 2, &cfg[UKF], &rep) != EMGSS_OK;
            cfg[HMM] = cfg[UKF];
            cfg[HMM].open_loop = 1;
            opt.irl = 1;
            bad |= emgss_calib_run(&base, &opt, ct, 2, &cfg[UKF_IRL], &rep) != EMGSS_OK;
            emgss_calib_opts_default(&opt, EMGSS_CALIB_EMGSS);
            bad |= emgss_calib_run(&base, &opt, ct, 2, &cfg[EMG], &rep) != EMGSS_OK;
            if (bad) { fprintf(stderr, "%s seed %u: calibration failed\n", mname[mi], sd); return 1; }
            for (int m = 0; m < NM; m++)
                for (unsigned j = 0; j < nj; j++) {
                    double r0, c0, r1, c1;
                    emgss_eval_score v0, v1;
                    dump_name[0] = 0;
                    if (dump_prefix && m == EMG)
                        snprintf(dump_name, sizeof dump_name, "%s_%s_s%u_j%u_0kg.csv", dump_prefix, mname[mi], sd, j);
                    run(&cfg[m], &te[0], j, &r0, &c0, m == EMG, &v0);
                    if (dump_prefix && m == EMG)
                        snprintf(dump_name, sizeof dump_name, "%s_%s_s%u_j%u_3kg.csv", dump_prefix, mname[mi], sd, j);
                    run(&cfg[m], &te[1], j, &r1, &c1, m == EMG, &v1);
                    double r = 0.5 * (r0 + r1), c = 0.5 * (c0 + c1);
                    const double v[4] = {0.5 * (v0.coverage_1sd + v1.coverage_1sd), 0.5 * (v0.coverage_2sd + v1.coverage_2sd),
                                         0.5 * (v0.rms_sd_rad + v1.rms_sd_rad) * R2D, 0.5 * (v0.nll + v1.nll)};
                    printf("%s,%u,%s,%u,%.3f,%.4f", mname[mi], sd, meth[m], j, r, c);
                    if (m == HMM) printf(",,,,\n");
                    else printf(",%.4f,%.4f,%.3f,%.3f\n", v[0], v[1], v[2], v[3]);
                    for (int q = 0; q < 4; q++) sum_v[m][j][q] += v[q];
                    sum_r[m][j] += r;
                    if (isfinite(c)) { sum_c[m][j] += c; n_cc[m][j]++; }
                    if (r > worst[m][j]) worst[m][j] = r;
                }
            for (int i = 0; i < 2; i++) { xt_session_free(&tr[i].x); xt_session_free(&te[i].x); }
        }
        for (int m = 0; m < NM; m++)
            for (unsigned j = 0; j < nj; j++)
                fprintf(stderr, "summary %s %-8s joint %u: mean RMSE %.2f deg (worst seed %.2f), mean CC %.3f over %u seeds%s\n",
                        mname[mi], meth[m], j, sum_r[m][j] / n_seeds, worst[m][j],
                        n_cc[m][j] ? sum_c[m][j] / n_cc[m][j] : (double)NAN, n_seeds,
                        n_cc[m][j] < n_seeds ? " (CC undefined on some seeds: a constant estimate)" : "");
        for (int m = UKF; m < NM; m++)
            for (unsigned j = 0; j < nj; j++)
                fprintf(stderr, "sd      %s %-8s joint %u: mean share inside +-1 sd %.0f %%, +-2 sd %.0f %%, RMS sd %.2f deg "
                                "(%.2f x the RMSE), NLL %.2f\n",
                        mname[mi], meth[m], j, 100.0 * sum_v[m][j][0] / n_seeds, 100.0 * sum_v[m][j][1] / n_seeds,
                        sum_v[m][j][2] / n_seeds, sum_v[m][j][2] / sum_r[m][j], sum_v[m][j][3] / n_seeds);
        /* where emgss's error is: the first cycle (its first movement after the rest, the
         * read-out's history just full) against the later cycles, pooled over every run */
        for (unsigned j = 0; j < nj; j++) {
            double a = split_se[j][0], b = split_se[j][1];
            if (split_n[j][0] == 0 || split_n[j][1] == 0) continue;
            fprintf(stderr, "split   %s emgss    joint %u: RMSE %.2f deg over the first cycle (frames %d-%d), %.2f deg "
                            "after it; the first cycle holds %.0f %% of the frames and %.0f %% of the squared error\n",
                    mname[mi], j, sqrt(a / (double)split_n[j][0]) * R2D, SKIP_FRAMES, FIRST_CYCLE_END - 1,
                    sqrt(b / (double)split_n[j][1]) * R2D,
                    100.0 * (double)split_n[j][0] / (double)(split_n[j][0] + split_n[j][1]), 100.0 * a / (a + b));
        }
    }
    return 0;
}
