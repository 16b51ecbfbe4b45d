/* SPDX-License-Identifier: MIT */
/* test_eval_batch.c: the protocol over units (eval_batch.h): each unit scores as run alone, the
 * unit and summary rules, a failed unit left out, the pooling check's range rule. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/eval_batch.h"
#include "emgss/sim.h"
#include "simdata.h"
#include "xt.h"

XT_MAIN_DEFS

/* The rule: overlap below half the narrower range (or disjoint) disagrees; NaN never does. */
static void test_ranges_disagree(void)
{
    XT_EQ_INT(emgss_eval_ranges_disagree(0, 10, 20, 30), 1);  /* disjoint */
    XT_EQ_INT(emgss_eval_ranges_disagree(0, 10, -10, 0), 1);  /* touching: overlap 0 */
    XT_EQ_INT(emgss_eval_ranges_disagree(0, 10, 4, 14), 0);   /* overlap 6 of 10 */
    XT_EQ_INT(emgss_eval_ranges_disagree(0, 10, 5, 15), 0);   /* exactly half: agrees */
    XT_EQ_INT(emgss_eval_ranges_disagree(0, 10, 6, 16), 1);   /* 4 of 10 */
    XT_EQ_INT(emgss_eval_ranges_disagree(0, 100, 40, 45), 0); /* the narrower one inside */
    XT_EQ_INT(emgss_eval_ranges_disagree(-90, -5, 5, 90), 1); /* a sign flip */
    XT_EQ_INT(emgss_eval_ranges_disagree((double)NAN, 1, 0, 1), 0);
    XT_EQ_INT(emgss_eval_ranges_disagree(2, 2, 2, 2), 0);     /* equal constants */
    XT_EQ_INT(emgss_eval_ranges_disagree(2, 2, 3, 3), 1);     /* different constants */
}

/* The 5th and 95th percentiles, nearest rank below, of the finite samples of one joint. */
static void test_angle_range(void)
{
    /* joint 1 holds 0..99 shuffled, with NaNs between; joint 0 is a decoy */
    enum { N = 140 };
    double ang[N * 2];
    size_t k = 0;
    for (size_t i = 0; i < N; i++) {
        ang[2 * i] = 1e6;
        ang[2 * i + 1] = (i % 4 == 3 || k >= 100) ? (double)NAN : (double)((k++ * 37) % 100);
    }
    XT_REQUIRE(k == 100);
    emgss_eval_trial t = {NULL, N, ang, 0};
    double lo, hi;
    XT_EQ_INT(emgss_eval_angle_range(&t, 2, 1, &lo, &hi), EMGSS_OK);
    XT_NEAR(lo, 4.0, 0, 0);  /* sorted[floor(0.05 * 99)] */
    XT_NEAR(hi, 94.0, 0, 0); /* sorted[floor(0.95 * 99)] */
    for (size_t i = 0; i < N; i++) ang[2 * i + 1] = (double)NAN;
    XT_EQ_INT(emgss_eval_angle_range(&t, 2, 1, &lo, &hi), EMGSS_OK);
    XT_CHECK(isnan(lo) && isnan(hi));
    XT_EQ_INT(emgss_eval_angle_range(&t, 2, 2, &lo, &hi), EMGSS_EINVAL);
    XT_EQ_INT(emgss_eval_angle_range(NULL, 2, 0, &lo, &hi), EMGSS_EINVAL);
}

static xt_knee_trial simulate(uint64_t seed, double load_kg, double duration_s, emgss_est_cfg *base)
{
    xt_knee_trial t = xt_knee_trial_make(seed, load_kg, duration_s, base);
    XT_REQUIRE(t.emg && t.angle);
    return t;
}

static size_t progress_calls, progress_last;
static void on_unit(void *user, size_t done, size_t n_units, emgss_status st)
{
    (void)st;
    XT_CHECK(user == &progress_calls && done == progress_last + 1 && done <= n_units);
    progress_calls++;
    progress_last = done;
}

/* Same scores, bit for bit, as emgss_eval_run on the unit's trials alone. */
static void check_unit_alone(const emgss_eval_result *got, const emgss_est_cfg *base, const emgss_eval_opts *o,
                             const emgss_eval_trial *tr, size_t n)
{
    emgss_eval_result want;
    XT_REQUIRE(emgss_eval_run(base, o, tr, n, &want) == EMGSS_OK);
    XT_EQ_INT(got->n_trials, n);
    for (size_t i = 0; i < n; i++)
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            XT_EQ_INT(got->ran[m], want.ran[m]);
            const emgss_eval_score a = got->trial[i].score[m][0], b = want.trial[i].score[m][0];
            XT_CHECK_MSG((isnan(a.rmse_rad) && isnan(b.rmse_rad)) || a.rmse_rad == b.rmse_rad, "trial %zu m %d", i, m);
            XT_CHECK((isnan(a.cc) && isnan(b.cc)) || a.cc == b.cc);
        }
    emgss_eval_free(&want);
}

/* Units: {0 kg, 3 kg} pooled, {a third trial} alone, {a 1.5 s trial} that cannot train. */
static void test_batch(void)
{
    emgss_est_cfg base;
    xt_knee_trial s[4] = {simulate(31, 0, 8, &base), simulate(32, 3, 8, &base), simulate(33, 0, 8, &base),
                      simulate(34, 0, 1.5, &base)};
    emgss_eval_trial tr[4];
    for (int i = 0; i < 4; i++) {
        tr[i].emg = s[i].emg;
        tr[i].n_samples = s[i].n;
        tr[i].angle_rad = s[i].angle;
        tr[i].load_kg = i == 1 ? 3.0 : 0.0;
    }
    emgss_eval_opts o;
    emgss_eval_opts_default(&o);
    o.n_folds = 2;
    emgss_eval_unit u[3] = {{&base, &tr[0], 2}, {&base, &tr[2], 1}, {&base, &tr[3], 1}};
    emgss_eval_batch b;
    XT_EQ_INT(emgss_eval_batch_run(u, 0, &o, NULL, NULL, &b), EMGSS_EINVAL);
    XT_EQ_INT(emgss_eval_batch_run(NULL, 1, &o, NULL, NULL, &b), EMGSS_EINVAL);
    XT_EQ_INT(emgss_eval_batch_run(&u[2], 1, &o, NULL, NULL, &b), EMGSS_ESIZE); /* every unit failed */
    progress_calls = progress_last = 0;
    XT_REQUIRE(emgss_eval_batch_run(u, 3, &o, on_unit, &progress_calls, &b) == EMGSS_OK);
    XT_EQ_INT(progress_calls, 3);
    XT_EQ_INT(b.n_units, 3);
    XT_EQ_INT(b.n_failed, 1);
    XT_EQ_INT(b.status[0], EMGSS_OK);
    XT_EQ_INT(b.status[1], EMGSS_OK);
    XT_CHECK(b.status[2] != EMGSS_OK);
    check_unit_alone(&b.unit[0], &base, &o, &tr[0], 2);
    check_unit_alone(&b.unit[1], &base, &o, &tr[2], 1);
    XT_EQ_INT(b.ran[EMGSS_EVAL_UKF_IRL], 1); /* the pooled unit's loads differ */
    XT_EQ_INT(b.unit[1].ran[EMGSS_EVAL_UKF_IRL], 0);
    const size_t NM = EMGSS_EVAL_N_METHODS;
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
        /* unit 0: the mean of its two trials; unit 1: its trial's score; unit 2: none */
        const double r0 = 0.5 * (b.unit[0].trial[0].score[m][0].rmse_rad + b.unit[0].trial[1].score[m][0].rmse_rad);
        XT_NEAR(b.rmse_rad[0 * NM + (size_t)m], r0, 1e-15, 1e-12);
        if (m == EMGSS_EVAL_UKF_IRL) XT_CHECK(isnan(b.rmse_rad[1 * NM + (size_t)m]));
        else XT_CHECK(b.rmse_rad[1 * NM + (size_t)m] == b.unit[1].trial[0].score[m][0].rmse_rad);
        XT_CHECK(isnan(b.rmse_rad[2 * NM + (size_t)m]) && isnan(b.cc[2 * NM + (size_t)m]));
        /* the summary over the units where it ran: two (sd of two values), or one (sd NaN) */
        const emgss_eval_summary *sm = &b.summary[m][0];
        if (m == EMGSS_EVAL_UKF_IRL) {
            XT_EQ_INT(sm->n, 1);
            XT_CHECK(sm->rmse_mean_rad == b.rmse_rad[(size_t)m] && isnan(sm->rmse_sd_rad));
        } else {
            const double r1 = b.rmse_rad[1 * NM + (size_t)m];
            XT_EQ_INT(sm->n, 2);
            XT_NEAR(sm->rmse_mean_rad, 0.5 * (r0 + r1), 1e-15, 1e-12);
            XT_NEAR(sm->rmse_sd_rad, fabs(r0 - r1) / sqrt(2.0), 1e-12, 1e-9);
        }
    }
    emgss_eval_batch_free(&b);
    emgss_eval_batch_free(&b); /* safe twice */
    for (int i = 0; i < 4; i++) { free(s[i].emg); free(s[i].angle); }
}

int main(void)
{
    test_ranges_disagree();
    test_angle_range();
    test_batch();
    return XT_DONE();
}
