/* SPDX-License-Identifier: MIT */
/* eval_batch.c: the evaluation protocol over many units, each on its own, and the pooling check (eval_batch.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/eval_batch.h"

/* NAN is a float constant: spelled as a double to keep -Wdouble-promotion quiet */
#define BATCH_NAN ((double)NAN)

/* mean and sample SD of the finite v[0..n) (NaN when none; SD NaN for fewer than 2); *m: how many */
static void mean_sd_of(const double *v, size_t n, size_t stride, double *mean, double *sd, size_t *m)
{
    double s = 0, s2 = 0;
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        const double x = v[i * stride];
        if (isfinite(x)) { s += x; s2 += x * x; k++; }
    }
    *m = k;
    *mean = k ? s / (double)k : BATCH_NAN;
    *sd = k > 1 ? sqrt(fmax(0.0, (s2 - s * s / (double)k) / (double)(k - 1))) : BATCH_NAN;
}

/* unit u's score: the mean over its trials of each method's RMSE and CC (NaN where not run) */
static void unit_scores(emgss_eval_batch *b, size_t u, double *tmp)
{
    const emgss_eval_result *r = &b->unit[u];
    const unsigned nj = b->n_joints;
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
        for (unsigned j = 0; j < nj; j++) {
            double *rm = &b->rmse_rad[(u * EMGSS_EVAL_N_METHODS + (size_t)m) * nj + j];
            double *cc = &b->cc[(u * EMGSS_EVAL_N_METHODS + (size_t)m) * nj + j];
            *rm = *cc = BATCH_NAN;
            if (b->status[u] != EMGSS_OK || !r->ran[m]) continue;
            double sd;
            for (size_t i = 0; i < r->n_trials; i++) tmp[i] = r->trial[i].score[m][j].rmse_rad;
            emgss_eval_mean_sd(tmp, r->n_trials, rm, &sd);
            for (size_t i = 0; i < r->n_trials; i++) tmp[i] = r->trial[i].score[m][j].cc;
            emgss_eval_mean_sd(tmp, r->n_trials, cc, &sd);
        }
}

static void summarise(emgss_eval_batch *b)
{
    const unsigned nj = b->n_joints;
    const size_t stride = (size_t)EMGSS_EVAL_N_METHODS * nj;
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
        for (unsigned j = 0; j < nj; j++) {
            emgss_eval_summary *s = &b->summary[m][j];
            const size_t at = (size_t)m * nj + j;
            mean_sd_of(b->rmse_rad + at, b->n_units, stride, &s->rmse_mean_rad, &s->rmse_sd_rad, &s->n);
            mean_sd_of(b->cc + at, b->n_units, stride, &s->cc_mean, &s->cc_sd, &s->n_cc);
        }
}

static int units_ok(const emgss_eval_unit *units, size_t n_units)
{
    if (!units || n_units == 0) return 0;
    for (size_t u = 0; u < n_units; u++) {
        if (!units[u].base || !units[u].trials || units[u].n_trials == 0) return 0;
        if (units[u].base->n_joints != units[0].base->n_joints) return 0;
    }
    return units[0].base->n_joints >= 1 && units[0].base->n_joints <= EMGSS_EST_MAX_JOINTS;
}

emgss_status emgss_eval_batch_run(const emgss_eval_unit *units, size_t n_units, const emgss_eval_opts *opt,
                                  emgss_eval_progress_fn progress, void *user, emgss_eval_batch *out)
{
    if (!out) return EMGSS_EINVAL;
    memset(out, 0, sizeof *out);
    if (!opt || !units_ok(units, n_units)) return EMGSS_EINVAL;
    const unsigned nj = units[0].base->n_joints;
    size_t max_trials = 0;
    for (size_t u = 0; u < n_units; u++) if (units[u].n_trials > max_trials) max_trials = units[u].n_trials;
    emgss_eval_batch b;
    memset(&b, 0, sizeof b);
    b.n_units = n_units;
    b.n_joints = nj;
    b.unit = calloc(n_units, sizeof *b.unit);
    b.status = calloc(n_units, sizeof *b.status);
    b.rmse_rad = calloc(n_units * EMGSS_EVAL_N_METHODS * nj, sizeof *b.rmse_rad);
    b.cc = calloc(n_units * EMGSS_EVAL_N_METHODS * nj, sizeof *b.cc);
    double *tmp = malloc(max_trials * sizeof *tmp);
    emgss_status first_fail = EMGSS_OK;
    if (!b.unit || !b.status || !b.rmse_rad || !b.cc || !tmp) { free(tmp); emgss_eval_batch_free(&b); return EMGSS_ENOMEM; }
    for (size_t u = 0; u < n_units; u++) {
        b.status[u] = emgss_eval_run(units[u].base, opt, units[u].trials, units[u].n_trials, &b.unit[u]);
        if (b.status[u] == EMGSS_ENOMEM) { free(tmp); emgss_eval_batch_free(&b); return EMGSS_ENOMEM; }
        if (b.status[u] != EMGSS_OK) {
            b.n_failed++;
            if (first_fail == EMGSS_OK) first_fail = b.status[u];
        }
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) b.ran[m] |= b.status[u] == EMGSS_OK && b.unit[u].ran[m];
        unit_scores(&b, u, tmp);
        if (progress) progress(user, u + 1, n_units, b.status[u]);
    }
    free(tmp);
    if (b.n_failed == n_units) { emgss_eval_batch_free(&b); return first_fail; }
    summarise(&b);
    *out = b;
    return EMGSS_OK;
}

void emgss_eval_batch_free(emgss_eval_batch *b)
{
    if (!b) return;
    for (size_t u = 0; b->unit && u < b->n_units; u++) emgss_eval_free(&b->unit[u]);
    free(b->unit);
    free(b->status);
    free(b->rmse_rad);
    free(b->cc);
    memset(b, 0, sizeof *b);
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

emgss_status emgss_eval_angle_range(const emgss_eval_trial *t, unsigned n_joints, unsigned joint, double *lo_rad,
                                    double *hi_rad)
{
    if (!t || !lo_rad || !hi_rad || joint >= n_joints || (!t->angle_rad && t->n_samples)) return EMGSS_EINVAL;
    *lo_rad = *hi_rad = BATCH_NAN;
    double *v = malloc((t->n_samples ? t->n_samples : 1) * sizeof *v);
    if (!v) return EMGSS_ENOMEM;
    size_t n = 0;
    for (size_t k = 0; k < t->n_samples; k++) {
        const double a = t->angle_rad[k * n_joints + joint];
        if (isfinite(a)) v[n++] = a;
    }
    if (n) {
        qsort(v, n, sizeof *v, cmp_double);
        const double p = EMGSS_EVAL_RANGE_PCT / 100.0;
        *lo_rad = v[(size_t)floor(p * (double)(n - 1))];
        *hi_rad = v[(size_t)floor((1.0 - p) * (double)(n - 1))];
    }
    free(v);
    return EMGSS_OK;
}

int emgss_eval_ranges_disagree(double lo_a, double hi_a, double lo_b, double hi_b)
{
    if (!isfinite(lo_a) || !isfinite(hi_a) || !isfinite(lo_b) || !isfinite(hi_b)) return 0;
    const double overlap = fmin(hi_a, hi_b) - fmax(lo_a, lo_b);
    const double narrower = fmin(hi_a - lo_a, hi_b - lo_b);
    return overlap < EMGSS_EVAL_RANGE_OVERLAP * narrower || overlap < 0;
}
