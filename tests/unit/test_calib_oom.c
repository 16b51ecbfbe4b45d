/* SPDX-License-Identifier: MIT */
/* test_calib_oom.c: emgss_calib_run when an allocation fails: EMGSS_ENOMEM, the step named, no leak (ASan). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "offline/calib_internal.h"
#include "simdata.h"
#include "xt.h"
XT_MAIN_DEFS

/* The calibration's allocator, replaced (calib_internal.h): allocation number fail_at (0-based,
 * counted from the last reset) returns NULL, every other one succeeds. */
static long n_alloc, fail_at = -1;

static int fail_now(void) { return n_alloc++ == fail_at; }

void *emgss__calib_malloc(size_t n, size_t size)
{
    if (fail_now() || (size && n > SIZE_MAX / size)) return NULL;
    return malloc(n && size ? n * size : 1);
}

void *emgss__calib_calloc(size_t n, size_t size)
{
    if (fail_now() || (size && n > SIZE_MAX / size)) return NULL;
    return calloc(n ? n : 1, size ? size : 1);
}

static emgss_status calib_at(const xt_session *s, emgss_calib_model model, long at, emgss_est_cfg *out,
                             emgss_calib_report *rep)
{
    static const double loads[2] = {0.0, 3.0};
    emgss_est_cfg base;
    xt_base_cfg(&s[0], &base);
    emgss_calib_trial tr[2];
    for (size_t i = 0; i < 2; i++) {
        tr[i].emg = s[i].emg;
        tr[i].n_samples = s[i].lay.n_samples;
        tr[i].angle_rad = s[i].angle;
        tr[i].load_kg = loads[i];
        tr[i].use_frame = NULL;
    }
    emgss_calib_opts opt;
    emgss_calib_opts_default(&opt, model);
    opt.ridge_lags = 4;   /* small read-outs for 3 s trials (and a fast test) */
    opt.ridge_lag_step = 3;
    opt.ridge_quad = 2;
    n_alloc = 0;
    fail_at = at;
    emgss_status st = emgss_calib_run(&base, &opt, tr, 2, out, rep);
    fail_at = -1;
    return st;
}

/* Every allocation of a whole calibration fails in turn: each such run returns EMGSS_ENOMEM
 * (not EIO, not OK with a silently different model) and names its step. */
static void every_allocation(const xt_session *s, emgss_calib_model model, long stride)
{
    emgss_est_cfg ref, out;
    emgss_calib_report rep;
    emgss_status st0 = calib_at(s, model, -1, &ref, &rep);
    if (st0 != EMGSS_OK) fprintf(stderr, "model %d: status %d: %s\n", (int)model, (int)st0, rep.why ? rep.why : "");
    XT_REQUIRE(st0 == EMGSS_OK);
    XT_CHECK(rep.why == NULL);
    const long total = n_alloc;
    XT_CHECK(total > 10);
    long n_checked = 0;
    for (long at = 0; at < total; at += (at + 60 >= total ? 1 : stride)) {
        emgss_status st = calib_at(s, model, at, &out, &rep);
        XT_CHECK_MSG(st == EMGSS_ENOMEM, "model %d: allocation %ld of %ld failed: status %d (%s)", (int)model, at,
                     total, (int)st, rep.why ? rep.why : "no why");
        XT_CHECK_MSG(rep.why != NULL && strstr(rep.why, "out of memory") != NULL, "allocation %ld: why %s", at,
                     rep.why ? rep.why : "NULL");
        n_checked++;
    }
    printf("model %d: %ld allocations, %ld failures checked\n", (int)model, total, n_checked);
}

int main(void)
{
    xt_session s[2];
    XT_REQUIRE(xt_session_make(&s[0], EMGSS_SIM_KNEE, 0.0, 31, 3.0) == 0);
    XT_REQUIRE(xt_session_make(&s[1], EMGSS_SIM_KNEE, 3.0, 32, 3.0) == 0);
    every_allocation(s, EMGSS_CALIB_PAPER, 1);
    /* the EMGSS model: its grid search is the paper's (checked one by one above); every 7th
     * allocation, and each of the last 60 (read-outs, CV selection) */
    every_allocation(s, EMGSS_CALIB_EMGSS, 7);
    xt_session_free(&s[0]);
    xt_session_free(&s[1]);
    return XT_DONE();
}
