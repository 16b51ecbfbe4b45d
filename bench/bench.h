/* SPDX-License-Identifier: MIT */
/* bench.h: timing, statistics, callgrind hooks and simulated inputs shared by the benchmarks. */
#ifndef EMGSS_BENCH_H
#define EMGSS_BENCH_H

#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 200809L /* clock_gettime */
#endif

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "emgss/calib.h"
#include "emgss/estimator.h"
#include "emgss/sim.h"

/* Callgrind client requests (valgrind's headers are optional: without them the benchmarks
 * still time, and run_bench.sh cannot count instructions). Outside valgrind they cost a few
 * instructions and do nothing. */
#if defined(__has_include)
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define BENCH_HAVE_CALLGRIND 1
#endif
#endif
#ifndef BENCH_HAVE_CALLGRIND
#define CALLGRIND_TOGGLE_COLLECT
#define CALLGRIND_DUMP_STATS_AT(s) ((void)(s))
#define RUNNING_ON_VALGRIND 0
#endif

/* One benchmark case: run() processes `frames` frames from a state set by reset(). */
typedef struct bench_case {
    const char *module, *name;
    size_t frames;
    void (*reset)(void *ctx);
    void (*run)(void *ctx);
    void *ctx;
    size_t sizeof_obj, buf_bytes;
} bench_case;

typedef struct bench_opts {
    int reps;        /* timed repetitions (each one full run over the frames) */
    int callgrind;   /* 1: one collected run per case, dumped by name (run_bench.sh) */
    const char *only; /* run only cases whose "module/name" contains this */
} bench_opts;

static inline double bench_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int bench_cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Percentile p in [0, 1] of sorted v[n] (linear interpolation). */
static inline double bench_pct(const double *v, size_t n, double p)
{
    double pos = p * (double)(n - 1);
    size_t i = (size_t)pos;
    if (i + 1 >= n) return v[n - 1];
    double f = pos - (double)i;
    return v[i] * (1.0 - f) + v[i + 1] * f;
}

static inline void bench_header(void)
{
    printf("module,case,ns_per_frame_median,ns_p10,ns_p90,instructions_per_frame,sizeof_obj,buf_bytes\n");
}

static inline bench_opts bench_parse(int argc, char **argv)
{
    bench_opts o = {31, 0, NULL};
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--reps") && i + 1 < argc) o.reps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--callgrind")) o.callgrind = 1;
        else if (!strcmp(argv[i], "--only") && i + 1 < argc) o.only = argv[++i];
        else {
            fprintf(stderr, "usage: %s [--reps N] [--only SUBSTRING] [--callgrind]\n", argv[0]);
            exit(2);
        }
    }
    if (o.reps < 3) o.reps = 3;
    return o;
}

/* Time (or, with --callgrind, collect) one case and print its row. instructions_per_frame is
 * -1 here: run_bench.sh fills it from the callgrind dump named "module/name/frames". */
static inline void bench_run(const bench_case *c, const bench_opts *o)
{
    char full[160];
    snprintf(full, sizeof full, "%s/%s", c->module, c->name);
    if (o->only && !strstr(full, o->only)) return;
    if (o->callgrind) {
        char tag[200];
        snprintf(tag, sizeof tag, "%s/%zu", full, c->frames);
        c->reset(c->ctx);
        CALLGRIND_TOGGLE_COLLECT;
        c->run(c->ctx);
        CALLGRIND_TOGGLE_COLLECT;
        CALLGRIND_DUMP_STATS_AT(tag);
        printf("%s,%s,0,0,0,-1,%zu,%zu\n", c->module, c->name, c->sizeof_obj, c->buf_bytes);
        fflush(stdout);
        return;
    }
    double *ns = malloc((size_t)o->reps * sizeof *ns);
    if (!ns) exit(1);
    c->reset(c->ctx); /* warm-up: caches, branch predictors, page faults */
    c->run(c->ctx);
    for (int r = 0; r < o->reps; r++) {
        c->reset(c->ctx);
        double t0 = bench_now_ns();
        c->run(c->ctx);
        double t1 = bench_now_ns();
        ns[r] = (t1 - t0) / (double)c->frames;
    }
    qsort(ns, (size_t)o->reps, sizeof *ns, bench_cmp_d);
    printf("%s,%s,%.1f,%.1f,%.1f,-1,%zu,%zu\n", c->module, c->name, bench_pct(ns, (size_t)o->reps, 0.5),
           bench_pct(ns, (size_t)o->reps, 0.1), bench_pct(ns, (size_t)o->reps, 0.9), c->sizeof_obj,
           c->buf_bytes);
    fflush(stdout);
    free(ns);
}

/* ---- simulated sessions (the same generator the tests use) ---- */

typedef struct bench_session {
    emgss_sim_layout lay;
    double fs_hz;
    emgss_real *emg;  /* [n_samples * n_ch] */
    double *angle;    /* [n_samples * n_joints] */
} bench_session;

static inline void bench_session_make(bench_session *s, emgss_sim_motion mo, double fs_hz, unsigned seed,
                                      double dur_s)
{
    emgss_sim_cfg c;
    emgss_sim_cfg_default(&c, mo);
    c.fs_hz = fs_hz;
    c.seed = seed;
    c.duration_s = dur_s;
    s->fs_hz = fs_hz;
    if (emgss_sim_layout_of(&c, &s->lay) != EMGSS_OK) { fprintf(stderr, "sim layout\n"); exit(1); }
    size_t ns = s->lay.n_samples, nch = s->lay.n_ch, nj = s->lay.n_joints;
    double *e = malloc(ns * nch * sizeof *e);
    s->angle = malloc(ns * nj * sizeof *s->angle);
    s->emg = malloc(ns * nch * sizeof *s->emg);
    if (!e || !s->angle || !s->emg) exit(1);
    emgss_sim_out o = {e, s->angle, NULL, NULL, NULL};
    if (emgss_sim_run(&c, &o) != EMGSS_OK) { fprintf(stderr, "sim run\n"); exit(1); }
    for (size_t i = 0; i < ns * nch; i++) s->emg[i] = (emgss_real)e[i];
    free(e);
}

static inline void bench_session_free(bench_session *s)
{
    free(s->emg);
    free(s->angle);
}

/* Base cfg: channels on their joints (first half knee, second half ankle), as the tests do. */
static inline void bench_base_cfg(const bench_session *s, emgss_est_cfg *base)
{
    emgss_est_cfg_default(base, (uint16_t)s->lay.n_ch, (uint8_t)s->lay.n_joints, s->fs_hz);
    for (unsigned ch = 0; ch < s->lay.n_ch; ch++)
        base->channels[ch].joint[0] = (uint8_t)(s->lay.n_joints > 1 ? ch * s->lay.n_joints / s->lay.n_ch : 0);
}

static inline emgss_status bench_calibrate(const bench_session *s, emgss_calib_model model, emgss_est_cfg *cfg)
{
    static emgss_est_cfg base;
    bench_base_cfg(s, &base);
    emgss_calib_trial tr = {s->emg, s->lay.n_samples, s->angle, 0.0, NULL};
    emgss_calib_opts opt;
    emgss_calib_opts_default(&opt, model);
    emgss_calib_report rep;
    return emgss_calib_run(&base, &opt, &tr, 1, cfg, &rep);
}

#endif
