/* SPDX-License-Identifier: MIT */
/* soak.c: 24 simulated hours of streaming through the estimator (8 channels, 2 kHz, 2 joints):
 * per hour the covariance trace and condition number (min/max), max RSS, RMSE per joint and
 * the fault/limit flag counts. Not a ctest test: run build-x/tests/emgss_soak [HOURS] [SEED].
 * Memory: the estimator is static; one chunk of simulated data is reused, so RSS must not grow. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

#include "emgss/estimator.h"
#include "emgss/sim.h"
#include "simdata.h"

#define R2D 57.29577951308232
#define CHUNK_FRAMES 100u

/* eigenvalues of a symmetric n x n matrix (cyclic Jacobi), into ev[n] */
static void sym_eig(const emgss_real *P, size_t n, double *ev)
{
    double a[EMGSS_UKF_MAX_N][EMGSS_UKF_MAX_N];
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++) a[i][j] = (double)P[i * n + j];
    for (int sweep = 0; sweep < 60; sweep++) {
        double off = 0;
        for (size_t i = 0; i < n; i++)
            for (size_t j = i + 1; j < n; j++) off += a[i][j] * a[i][j];
        if (off < 1e-300) break;
        for (size_t p = 0; p < n; p++)
            for (size_t q = p + 1; q < n; q++) {
                if (a[p][q] == 0.0) continue;
                double th = (a[q][q] - a[p][p]) / (2 * a[p][q]);
                double t = (th >= 0 ? 1.0 : -1.0) / (fabs(th) + sqrt(th * th + 1));
                double c = 1 / sqrt(t * t + 1), s = t * c;
                for (size_t k = 0; k < n; k++) {
                    double akp = a[k][p], akq = a[k][q];
                    a[k][p] = c * akp - s * akq;
                    a[k][q] = s * akp + c * akq;
                }
                for (size_t k = 0; k < n; k++) {
                    double apk = a[p][k], aqk = a[q][k];
                    a[p][k] = c * apk - s * aqk;
                    a[q][k] = s * apk + c * aqk;
                }
            }
    }
    for (size_t i = 0; i < n; i++) ev[i] = a[i][i];
}

static long max_rss_kb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return ru.ru_maxrss;
}

int main(int argc, char **argv)
{
    char *end = NULL;
    const double hours = argc > 1 ? strtod(argv[1], &end) : 24.0;
    int bad = argc > 1 && *end != '\0';
    const unsigned seed = argc > 2 ? (unsigned)strtoul(argv[2], &end, 10) : 7u;
    bad |= argc > 2 && *end != '\0';
    if (bad || !(hours > 0 && hours <= 24)) {
        fprintf(stderr, "usage: %s [HOURS 0..24] [SEED]\n", argv[0]);
        return 2;
    }
    /* calibrate on a separate 60 s session of both joints (8 muscles) */
    xt_session cal;
    if (xt_session_make(&cal, EMGSS_SIM_BOTH, 0.0, seed + 1000u, 60.0) != 0) return 1;
    static emgss_est_cfg cfg;
    emgss_status st = xt_calibrate(&cal, 1, EMGSS_CALIB_EMGSS, &cfg, NULL);
    xt_session_free(&cal);
    if (st != EMGSS_OK) {
        fprintf(stderr, "calibration failed: %s\n", emgss_status_str(st));
        return 1;
    }
    cfg.flat_rms = EMGSS_R(0.002);
    cfg.sat_abs = EMGSS_R(10.0);
    static emgss_est est;
    size_t bl = emgss_est_buf_len(&cfg);
    emgss_real *buf = malloc(bl * sizeof *buf);
    if (!buf || emgss_est_init(&est, &cfg, buf, bl) != EMGSS_OK) return 1;

    emgss_sim_cfg sc;
    emgss_sim_cfg_default(&sc, EMGSS_SIM_BOTH);
    sc.duration_s = 86400.0;
    sc.seed = seed;
    static emgss_sim sim;
    if (emgss_sim_init(&sim, &sc) != EMGSS_OK) return 1;
    const size_t fl = sim.lay.frame_len, nch = sim.lay.n_ch, nj = sim.lay.n_joints, n = est.n_state;
    const size_t ns = CHUNK_FRAMES * fl;
    double *emg_d = malloc(ns * nch * sizeof *emg_d), *ang = malloc(ns * nj * sizeof *ang);
    emgss_real *emg = malloc(ns * nch * sizeof *emg);
    emgss_est_out *out = malloc((CHUNK_FRAMES + 1) * sizeof *out);
    if (!emg_d || !ang || !emg || !out) return 1;
    const emgss_sim_out so = {emg_d, ang, NULL, NULL, NULL};

    printf("# emgss soak: %.3g h, %zu channels at %.0f Hz, %zu joints, n_state %zu, n_meas %zu, seed %u\n", hours,
           nch, sc.fs_hz, nj, n, est.n_meas, seed);
    printf("# hour  rmse_deg[j]...  trace_min trace_max  cond_min cond_max  eig_min  rss_kb  upd_fail cov_reset limited  nonfinite  s_wall\n");
    const size_t frames_per_hour = (size_t)(3600.0 / cfg.frame_s + 0.5);
    const size_t total = (size_t)(hours * (double)frames_per_hour + 0.5);
    size_t done = 0, hour = 0;
    double se[EMGSS_EST_MAX_JOINTS] = {0};
    size_t n_se = 0, upd_fail = 0, cov_reset = 0, limited = 0, nonfin = 0;
    double tr_min = (double)INFINITY, tr_max = 0, c_min = (double)INFINITY, c_max = 0, e_min = (double)INFINITY;
    double first_rmse[EMGSS_EST_MAX_JOINTS] = {0}, last_rmse[EMGSS_EST_MAX_JOINTS] = {0};
    double worst_cond = 0, worst_tr = 0;
    long rss_first = 0, rss_last = 0;
    clock_t t0 = clock();
    while (done < total) {
        emgss_sim_generate(&sim, CHUNK_FRAMES, &so, NULL, NULL);
        for (size_t i = 0; i < ns * nch; i++) emg[i] = (emgss_real)emg_d[i];
        size_t got = emgss_est_process(&est, emg, ns, out, CHUNK_FRAMES + 1);
        for (size_t k = 0; k < got; k++) {
            const emgss_est_out *o = &out[k];
            for (size_t j = 0; j < nj; j++) {
                double tm = 0;
                for (size_t i = 0; i < fl; i++) tm += ang[(k * fl + i) * nj + j];
                tm /= (double)fl;
                double d = (double)o->angle_rad[j] - tm;
                if (!isfinite(d)) nonfin++;
                se[j] += d * d;
            }
            n_se++;
            upd_fail += (o->flags & EMGSS_EST_FLAG_UPDATE_FAILED) != 0;
            cov_reset += (o->flags & EMGSS_EST_FLAG_COV_RESET) != 0;
            limited += (o->flags & EMGSS_EST_FLAG_LIMITED) != 0;
        }
        /* covariance after this chunk */
        double tr = 0, ev[EMGSS_UKF_MAX_N];
        for (size_t i = 0; i < n; i++) tr += (double)est.ukf.P[i * n + i];
        sym_eig(est.ukf.P, n, ev);
        double lo = (double)INFINITY, hi = 0;
        for (size_t i = 0; i < n; i++) {
            lo = fmin(lo, ev[i]);
            hi = fmax(hi, ev[i]);
        }
        if (!isfinite(tr)) nonfin++;
        tr_min = fmin(tr_min, tr);
        tr_max = fmax(tr_max, tr);
        c_min = fmin(c_min, hi / lo);
        c_max = fmax(c_max, hi / lo);
        e_min = fmin(e_min, lo);
        done += got;
        if (done / frames_per_hour > hour || done >= total) {
            hour++;
            long rss = max_rss_kb();
            if (hour == 1) rss_first = rss;
            rss_last = rss;
            printf("%5zu ", hour);
            for (size_t j = 0; j < nj; j++) {
                last_rmse[j] = sqrt(se[j] / (double)n_se) * R2D;
                if (hour == 1) first_rmse[j] = last_rmse[j];
                printf(" %7.3f", last_rmse[j]);
            }
            printf("  %9.4g %9.4g  %8.4g %8.4g  %8.3g  %6ld  %8zu %9zu %7zu  %9zu  %6.0f\n", tr_min, tr_max, c_min,
                   c_max, e_min, rss, upd_fail, cov_reset, limited, nonfin, (double)(clock() - t0) / CLOCKS_PER_SEC);
            fflush(stdout);
            worst_cond = fmax(worst_cond, c_max);
            worst_tr = fmax(worst_tr, tr_max);
            memset(se, 0, sizeof se);
            n_se = upd_fail = cov_reset = limited = 0;
            tr_min = (double)INFINITY, tr_max = 0, c_min = (double)INFINITY, c_max = 0, e_min = (double)INFINITY;
        }
    }
    printf("# summary: hours %zu, RMSE first hour", hour);
    for (size_t j = 0; j < nj; j++) printf(" %.3f", first_rmse[j]);
    printf(" deg, last hour");
    for (size_t j = 0; j < nj; j++) printf(" %.3f", last_rmse[j]);
    printf(" deg; max trace %.4g, max cond %.4g; max RSS %ld kB after hour 1, %ld kB at the end; non-finite %zu\n",
           worst_tr, worst_cond, rss_first, rss_last, nonfin);
    free(emg_d);
    free(ang);
    free(emg);
    free(out);
    free(buf);
    return nonfin ? 1 : 0;
}
