/* SPDX-License-Identifier: MIT */
/* eval_score.c: the evaluation protocol's folds, guards and scores (eval.h). */
#include <math.h>

#include "emgss/eval.h"

/* NAN is a float constant: spelled as a double to keep -Wdouble-promotion quiet */
#define EVAL_NAN ((double)NAN)

void emgss_eval_opts_default(emgss_eval_opts *opt)
{
    opt->n_folds = 5;
    opt->split = EMGSS_EVAL_SPLIT_BLOCKS;
    opt->init = EMGSS_EVAL_INIT_PRIOR;
    opt->irl = -1;
    opt->baselines = 1;
    opt->progress = NULL;
    opt->progress_user = NULL;
}

const char *emgss_eval_method_name(emgss_eval_method m)
{
    static const char *const name[EMGSS_EVAL_N_METHODS] = {"mean", "hmm", "ukf", "ukf_irl", "ridge", "emgss",
                                                                  "grnn", "bpnn", "narx"};
    return (unsigned)m < EMGSS_EVAL_N_METHODS ? name[m] : "?";
}

emgss_eval_guard emgss_eval_guard_of(const emgss_est_cfg *base, size_t frame_len)
{
    /* the longest feature history of a training frame: emgss's read-out span (calib.h
     * defaults), the WC window and the activation delay; then the smoothing's reach */
    emgss_calib_opts dopt;
    emgss_calib_opts_default(&dopt, EMGSS_CALIB_EMGSS);
    const size_t fl = frame_len ? frame_len : 1u;
    const size_t wc_frames = (base->wc_window + fl - 1) / fl;
    const size_t span = (size_t)(dopt.ridge_lags - 1) * dopt.ridge_lag_step;
    emgss_eval_guard g;
    g.before = EMGSS_EVAL_SMOOTH_GUARD;
    g.after = span + wc_frames + EMGSS_EVAL_DELAY_GUARD + EMGSS_EVAL_SMOOTH_GUARD;
    g.skip_start = span + wc_frames + EMGSS_EVAL_SKIP_EXTRA;
    return g;
}

void emgss_eval_fold_bounds(emgss_eval_split split, unsigned n_folds, size_t trial, unsigned fold,
                            size_t n_frames, size_t *lo, size_t *hi)
{
    if (split == EMGSS_EVAL_SPLIT_TRIALS) {
        int test = (unsigned)(trial % n_folds) == fold;
        *lo = test ? 0 : n_frames; /* an empty [n, n) block: not tested in this fold */
        *hi = n_frames;
    } else {
        *lo = fold * n_frames / n_folds;
        *hi = (fold + 1) * n_frames / n_folds;
    }
}

void emgss_eval_train_mask(size_t n_frames, size_t lo, size_t hi, const emgss_eval_guard *guard, uint8_t *use)
{
    const size_t a = lo > guard->before ? lo - guard->before : 0;
    for (size_t k = 0; k < n_frames; k++) use[k] = (uint8_t)(!(k >= a && k < hi + guard->after) || lo == hi);
}

void emgss_eval_score_add(emgss_eval_score_acc *a, double p, double r)
{
    if (!isfinite(p) || !isfinite(r)) return;
    a->se += (p - r) * (p - r);
    a->sp += p; a->sr += r; a->spp += p * p; a->srr += r * r; a->spr += p * r;
    a->n++;
}

emgss_eval_score emgss_eval_score_done(const emgss_eval_score_acc *a)
{
    const size_t m = a->n;
    emgss_eval_score out = {EVAL_NAN, EVAL_NAN, m, EVAL_NAN, EVAL_NAN, EVAL_NAN, EVAL_NAN, 0};
    if (m < 2) return out;
    out.rmse_rad = sqrt(a->se / (double)m);
    /* Pearson CC from the centred sums */
    double cp = a->spp - a->sp * a->sp / (double)m, cr = a->srr - a->sr * a->sr / (double)m;
    double c = a->spr - a->sp * a->sr / (double)m;
    out.cc = (cp > 0 && cr > 0) ? c / sqrt(cp * cr) : EVAL_NAN;
    return out;
}

emgss_eval_score emgss_eval_score_of(const double *pred, const double *ref, const uint8_t *scored, size_t n_frames,
                                     unsigned n_joints, unsigned joint)
{
    emgss_eval_score_acc acc = {0, 0, 0, 0, 0, 0, 0};
    for (size_t k = 0; k < n_frames; k++)
        if (scored[k]) emgss_eval_score_add(&acc, pred[k * n_joints + joint], ref[k * n_joints + joint]);
    return emgss_eval_score_done(&acc);
}

int emgss_eval_has_var(emgss_eval_method m)
{
    return m == EMGSS_EVAL_UKF || m == EMGSS_EVAL_UKF_IRL || m == EMGSS_EVAL_EMGSS;
}

void emgss_eval_var_score_of(const double *pred, const double *var, const double *ref, const uint8_t *scored,
                             size_t n_frames, unsigned n_joints, unsigned joint, emgss_eval_score *s)
{
    const double ln_2pi = 1.8378770664093453;
    double in1 = 0, in2 = 0, sv = 0, snll = 0;
    size_t m = 0;
    s->coverage_1sd = s->coverage_2sd = s->rms_sd_rad = s->nll = EVAL_NAN;
    s->n_var = 0;
    if (!var) return;
    for (size_t k = 0; k < n_frames; k++) {
        const size_t at = k * n_joints + joint;
        const double p = pred[at], r = ref[at], v = var[at];
        if (!scored[k] || !isfinite(p) || !isfinite(r) || !isfinite(v) || v < 0) continue;
        const double e2 = (p - r) * (p - r);
        in1 += e2 <= v;
        in2 += e2 <= 4.0 * v;
        sv += v;
        snll += v > 0 ? 0.5 * (ln_2pi + log(v) + e2 / v) : HUGE_VAL;
        m++;
    }
    if (!m) return;
    s->coverage_1sd = in1 / (double)m;
    s->coverage_2sd = in2 / (double)m;
    s->rms_sd_rad = sqrt(sv / (double)m);
    s->nll = snll / (double)m;
    s->n_var = m;
}

void emgss_eval_mean_sd(const double *v, size_t n, double *mean, double *sd)
{
    double s = 0, s2 = 0;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) if (isfinite(v[i])) { s += v[i]; s2 += v[i] * v[i]; m++; }
    *mean = m ? s / (double)m : EVAL_NAN;
    *sd = m > 1 ? sqrt(fmax(0.0, (s2 - s * s / (double)m) / (double)(m - 1))) : 0.0;
}

emgss_status emgss_eval_block_of(const emgss_eval_result *res, size_t trial, unsigned fold, unsigned joint,
                                 emgss_eval_block *out)
{
    if (!res || !out || trial >= res->n_trials || fold >= res->n_folds || joint >= res->n_joints) return EMGSS_EINVAL;
    const emgss_eval_trial_result *tr = &res->trial[trial];
    const unsigned nj = res->n_joints;
    size_t lo, hi;
    emgss_eval_fold_bounds(res->split, res->n_folds, trial, fold, tr->n_frames, &lo, &hi);
    const double tmin = res->train_range_rad[(fold * nj + joint) * 2], tmax = res->train_range_rad[(fold * nj + joint) * 2 + 1];
    emgss_eval_block b = {lo, hi - lo, 0, EVAL_NAN, EVAL_NAN, EVAL_NAN, EVAL_NAN, tmin, tmax, EVAL_NAN, EVAL_NAN};
    *out = b;
    if (lo >= hi) { out->len = 0; return EMGSS_OK; }
    const double *pred = tr->pred_rad[EMGSS_EVAL_EMGSS], *sens = tr->sensor_rad, *ref = tr->angle_rad;
    double se = 0, sb = 0, ss = 0, mn = HUGE_VAL, mx = -HUGE_VAL;
    size_t n_out = 0, ns = 0;
    for (size_t k = lo; k < hi; k++) {
        double p = pred[k * nj + joint], r = ref[k * nj + joint], q = sens[k * nj + joint];
        if (!tr->scored[k] || !isfinite(p) || !isfinite(r)) continue;
        se += (p - r) * (p - r);
        sb += p - r;
        if (r < mn) mn = r;
        if (r > mx) mx = r;
        n_out += r < tmin || r > tmax;
        if (isfinite(q)) { ss += (q - r) * (q - r); ns++; }
        out->n++;
    }
    if (!out->n) return EMGSS_OK;
    out->rmse_rad = sqrt(se / (double)out->n);
    out->bias_rad = sb / (double)out->n;
    out->lo_rad = mn;
    out->hi_rad = mx;
    out->outside = (double)n_out / (double)out->n;
    if (ns) out->sensor_rmse_rad = sqrt(ss / (double)ns);
    return EMGSS_OK;
}

double emgss_eval_angle_sd(const emgss_eval_result *res, size_t trial, unsigned joint)
{
    if (!res || trial >= res->n_trials || joint >= res->n_joints) return EVAL_NAN;
    const emgss_eval_trial_result *tr = &res->trial[trial];
    const unsigned nj = res->n_joints;
    double s = 0, s2 = 0;
    size_t m = 0;
    for (size_t k = 0; k < tr->n_frames; k++) {
        double r = tr->angle_rad[k * nj + joint];
        if (!tr->scored[k] || !isfinite(r)) continue;
        s += r; s2 += r * r; m++;
    }
    return m > 1 ? sqrt(fmax(0.0, (s2 - s * s / (double)m) / (double)(m - 1))) : EVAL_NAN;
}
