/* SPDX-License-Identifier: MIT */
/* eval.c: the k-fold evaluation protocol (eval.h): per fold the masks, calibrations and runs. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/baselines.h"
#include "emgss/eval.h"

#define EVAL_NAN ((double)NAN)

/* Everything one run of the protocol shares between its steps. */
typedef struct eval_ctx {
    const emgss_est_cfg *base;
    const emgss_eval_opts *opt;
    const emgss_eval_trial *t;
    size_t n;
    unsigned nj, K;
    size_t fl;
    size_t step, n_steps;      /* progress: (fold, method) steps done, and in all */
    emgss_eval_result *res;
    size_t *lo, *hi;           /* [n] this fold's test blocks */
    uint8_t **use;             /* [n][n_frames] this fold's training masks */
    double **masked;           /* [n][n_samples * nj] the angles with the test blocks NaN */
    emgss_calib_trial *trn;    /* [n] the trials with training frames in this fold */
    size_t n_trn;
    emgss_est_cfg *cfg;        /* the current calibration */
    emgss_est_out *out;        /* [max n_frames] one run's output */
    uint8_t *trains;           /* [n] 1: the trial is among this fold's training trials */
    unsigned n_x;              /* the baselines' features per frame */
    double **feat;             /* [n][n_frames * n_x] the baselines' features (NULL: not run) */
    uint8_t **clean;           /* [n][n_frames] 1: the front end flagged nothing */
    uint8_t **buse;            /* [n][n_frames] the baselines' training frames in this fold */
    double **yb;               /* [n][n_frames * nj] this fold's masked frame angle */
} eval_ctx;

emgss_status emgss_eval_frame_len(const emgss_est_cfg *cfg, size_t *frame_len)
{
    const size_t fl = emgss_est_frame_len(cfg);
    if (!frame_len || fl == 0) return EMGSS_EINVAL;
    *frame_len = fl;
    return EMGSS_OK;
}

void emgss_eval_free(emgss_eval_result *res)
{
    if (!res) return;
    for (size_t i = 0; res->trial && i < res->n_trials; i++) {
        emgss_eval_trial_result *tr = &res->trial[i];
        free(tr->angle_rad);
        free(tr->scored);
        free(tr->sensor_rad);
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) { free(tr->pred_rad[m]); free(tr->var_rad2[m]); }
    }
    free(res->trial);
    free(res->train_range_rad);
    free(res->fold_info);
    res->trial = NULL;
    res->train_range_rad = NULL;
    res->fold_info = NULL;
    res->n_trials = 0;
}

static double *nan_array(size_t n)
{
    double *v = malloc((n ? n : 1) * sizeof *v);
    if (v) for (size_t k = 0; k < n; k++) v[k] = EVAL_NAN;
    return v;
}

/* The per-trial arrays: the reference angle, the scored frames, NaN estimates. */
static emgss_status alloc_trials(eval_ctx *c)
{
    emgss_eval_result *res = c->res;
    res->trial = calloc(c->n, sizeof *res->trial);
    res->train_range_rad = malloc((size_t)c->K * c->nj * 2 * sizeof *res->train_range_rad);
    res->fold_info = calloc((size_t)c->K * EMGSS_EVAL_N_METHODS, sizeof *res->fold_info);
    if (!res->trial || !res->train_range_rad || !res->fold_info) return EMGSS_ENOMEM;
    for (size_t i = 0; i < (size_t)c->K * EMGSS_EVAL_N_METHODS; i++) res->fold_info[i].why_index = -1;
    res->n_trials = c->n;
    for (size_t i = 0; i < c->n; i++) {
        emgss_eval_trial_result *tr = &res->trial[i];
        const size_t nf = c->t[i].n_samples / c->fl, len = nf * c->nj;
        tr->n_frames = nf;
        tr->angle_rad = malloc((len ? len : 1) * sizeof *tr->angle_rad);
        tr->scored = malloc(nf ? nf : 1);
        tr->sensor_rad = nan_array(len);
        if (!tr->angle_rad || !tr->scored || !tr->sensor_rad) return EMGSS_ENOMEM;
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            if (!(tr->pred_rad[m] = nan_array(len))) return EMGSS_ENOMEM;
            if (emgss_eval_has_var((emgss_eval_method)m) && !(tr->var_rad2[m] = nan_array(len))) return EMGSS_ENOMEM;
        }
        emgss_calib_frame_angle(c->t[i].angle_rad, nf * c->fl, c->nj, c->fl, tr->angle_rad);
        for (size_t k = 0; k < nf; k++) tr->scored[k] = k >= res->guard.skip_start;
    }
    return EMGSS_OK;
}

/* The working arrays of the fold loop. */
static emgss_status alloc_work(eval_ctx *c)
{
    size_t max_nf = 1;
    c->lo = calloc(c->n, sizeof *c->lo);
    c->hi = calloc(c->n, sizeof *c->hi);
    c->use = calloc(c->n, sizeof *c->use);
    c->masked = calloc(c->n, sizeof *c->masked);
    c->trn = calloc(c->n, sizeof *c->trn);
    c->cfg = malloc(sizeof *c->cfg);
    c->trains = calloc(c->n, 1);
    if (!c->lo || !c->hi || !c->use || !c->masked || !c->trn || !c->cfg || !c->trains) return EMGSS_ENOMEM;
    for (size_t i = 0; i < c->n; i++) {
        const size_t nf = c->res->trial[i].n_frames, ns = c->t[i].n_samples * c->nj;
        if (nf > max_nf) max_nf = nf;
        c->use[i] = malloc(nf ? nf : 1);
        c->masked[i] = malloc((ns ? ns : 1) * sizeof *c->masked[i]);
        if (!c->use[i] || !c->masked[i]) return EMGSS_ENOMEM;
    }
    c->out = malloc(max_nf * sizeof *c->out);
    return c->out ? EMGSS_OK : EMGSS_ENOMEM;
}

static void free_work(eval_ctx *c)
{
    for (size_t i = 0; i < c->n; i++) {
        if (c->use) free(c->use[i]);
        if (c->masked) free(c->masked[i]);
        if (c->feat) free(c->feat[i]);
        if (c->clean) free(c->clean[i]);
        if (c->buse) free(c->buse[i]);
        if (c->yb) free(c->yb[i]);
    }
    free(c->lo); free(c->hi); free(c->use); free(c->masked); free(c->trn); free(c->cfg); free(c->out);
    free(c->trains); free(c->feat); free(c->clean); free(c->buse); free(c->yb);
}

/* Fold f: the test blocks, the training masks, the masked angles and the trials that train
 * (those with at least 2 s of training frames). */
static void fold_setup(eval_ctx *c, unsigned f)
{
    c->n_trn = 0;
    for (size_t i = 0; i < c->n; i++) {
        const size_t nf = c->res->trial[i].n_frames, ns = c->t[i].n_samples;
        emgss_eval_fold_bounds(c->opt->split, c->K, i, f, nf, &c->lo[i], &c->hi[i]);
        memcpy(c->masked[i], c->t[i].angle_rad, ns * c->nj * sizeof *c->masked[i]);
        for (size_t s = c->lo[i] * c->fl; s < c->hi[i] * c->fl && s < ns; s++)
            for (unsigned j = 0; j < c->nj; j++) c->masked[i][s * c->nj + j] = EVAL_NAN;
        emgss_eval_train_mask(nf, c->lo[i], c->hi[i], &c->res->guard, c->use[i]);
        size_t cnt = 0;
        for (size_t k = 0; k < nf; k++) cnt += c->use[i][k];
        c->trains[i] = (double)cnt * c->base->frame_s >= 2.0;
        if (!c->trains[i]) continue;
        emgss_calib_trial *ct = &c->trn[c->n_trn++];
        ct->emg = c->t[i].emg;
        ct->n_samples = ns;
        ct->angle_rad = c->masked[i];
        ct->load_kg = c->t[i].load_kg;
        ct->use_frame = c->use[i];
    }
}

/* The mean baseline of fold f (over every trial's training frames outside its block, with
 * every joint's angle finite) and the fold's training range. */
static void fold_mean(eval_ctx *c, unsigned f)
{
    const unsigned nj = c->nj;
    double sm[EMGSS_EST_MAX_JOINTS] = {0}, *range = c->res->train_range_rad + (size_t)f * nj * 2;
    size_t cnt = 0;
    for (size_t i = 0; i < c->n; i++) {
        const emgss_eval_trial_result *tr = &c->res->trial[i];
        for (size_t k = 0; k < tr->n_frames; k++) {
            if (!c->use[i][k] || (k >= c->lo[i] && k < c->hi[i])) continue;
            int ok = 1;
            for (unsigned j = 0; j < nj; j++) if (!isfinite(tr->angle_rad[k * nj + j])) ok = 0;
            if (!ok) continue;
            for (unsigned j = 0; j < nj; j++) {
                double v = tr->angle_rad[k * nj + j];
                sm[j] += v;
                if (!cnt || v < range[2 * j]) range[2 * j] = v;
                if (!cnt || v > range[2 * j + 1]) range[2 * j + 1] = v;
            }
            cnt++;
        }
    }
    if (!cnt) for (unsigned j = 0; j < nj; j++) range[2 * j] = range[2 * j + 1] = EVAL_NAN;
    for (size_t i = 0; i < c->n; i++)
        for (size_t k = c->lo[i]; k < c->hi[i]; k++)
            for (unsigned j = 0; j < nj; j++)
                c->res->trial[i].pred_rad[EMGSS_EVAL_MEAN][k * nj + j] = cnt ? sm[j] / (double)cnt : EVAL_NAN;
}

/* The calibration of a method on this fold's training trials into c->cfg (hmm runs the
 * paper's model calibrated for ukf, so it calibrates nothing). */
static emgss_status calibrate(eval_ctx *c, emgss_eval_method m, emgss_eval_fold_info *info)
{
    emgss_calib_opts o;
    if (m == EMGSS_EVAL_HMM) return EMGSS_OK;
    emgss_calib_opts_default(&o, m == EMGSS_EVAL_UKF || m == EMGSS_EVAL_UKF_IRL ? EMGSS_CALIB_PAPER : EMGSS_CALIB_EMGSS);
    o.irl = m == EMGSS_EVAL_UKF ? 0 : m == EMGSS_EVAL_UKF_IRL ? 1 : c->opt->irl;
    if (m == EMGSS_EVAL_RIDGE) {
        /* the plain ridge regression of log-features: linear, of the current angle */
        o.ridge_lags = EMGSS_EVAL_RIDGE_LAGS;
        o.ridge_lag_step = EMGSS_EVAL_RIDGE_STEP;
        o.ridge_quad = 0;
        o.ridge_lead = 0;
        o.kread = 0;   /* the plain ridge regression: no kernel read-out */
    }
    if (m == EMGSS_EVAL_EMGSS) o.meas_select = c->opt->meas_select;
    emgss_calib_report rep;
    emgss_status st = emgss_calib_run(c->base, &o, c->trn, c->n_trn, c->cfg, &rep);
    info->why = rep.why;
    info->why_index = rep.why_index;
    info->n_fallback = rep.n_fallback;
    memcpy(info->fallback, rep.fallback, sizeof info->fallback);
    return st;
}

/* Method m's estimates in this fold's test blocks back to NaN (after a failed run). */
static void clear_method(eval_ctx *c, emgss_eval_method m)
{
    for (size_t i = 0; i < c->n; i++)
        for (size_t k = c->lo[i]; k < c->hi[i]; k++)
            for (unsigned j = 0; j < c->nj; j++) {
                c->res->trial[i].pred_rad[m][k * c->nj + j] = EVAL_NAN;
                if (c->res->trial[i].var_rad2[m]) c->res->trial[i].var_rad2[m][k * c->nj + j] = EVAL_NAN;
                if (m == EMGSS_EVAL_EMGSS) c->res->trial[i].sensor_rad[k * c->nj + j] = EVAL_NAN;
            }
}

/* Trial i through the estimator, causally, the state restarting at frame `start`; frames
 * into c->out, their number into *got. */
static emgss_status run_trial(eval_ctx *c, const emgss_est_cfg *cfg, size_t i, size_t start, size_t *got)
{
    const emgss_eval_trial *t = &c->t[i];
    const emgss_eval_trial_result *tr = &c->res->trial[i];
    emgss_est *est = malloc(sizeof *est);
    size_t bl = emgss_est_buf_len(cfg), nf = tr->n_frames, done = 0;
    emgss_real *buf = malloc((bl ? bl : 1) * sizeof *buf);
    emgss_status st = EMGSS_ENOMEM;
    if (!est || !buf) goto out;
    if ((st = emgss_est_init(est, cfg, buf, bl)) != EMGSS_OK) goto out;
    st = EMGSS_EINVAL;
    if (est->frame_len != c->fl) goto out;
    st = EMGSS_OK;
    if (start > 0) done = emgss_est_process(est, t->emg, start * c->fl, c->out, nf);
    if (done == start) {
        /* restart from the prior, or with the measured angle (velocity, acceleration 0) */
        emgss_real x[EMGSS_UKF_MAX_N];
        memcpy(x, cfg->x0, sizeof x);
        if (c->opt->init == EMGSS_EVAL_INIT_MEASURED)
            for (unsigned j = 0; j < cfg->n_joints && j < c->nj; j++) {
                double a = tr->angle_rad[start * c->nj + j];
                if (isfinite(a)) x[3 * j + 2] = (emgss_real)a;
                x[3 * j] = x[3 * j + 1] = 0;
            }
        (void)emgss_est_set_state(est, x, NULL);
        if (start < nf)
            done += emgss_est_process(est, t->emg + start * c->fl * cfg->n_ch, (nf - start) * c->fl, c->out + start,
                                      nf - start);
    }
    *got = done;
out:
    free(buf);
    free(est);
    return st;
}

/* Method m's estimates in this fold's test blocks from c->cfg. */
static emgss_status run_method(eval_ctx *c, emgss_eval_method m)
{
    emgss_est_cfg run_cfg = *c->cfg;
    run_cfg.open_loop = (uint8_t)(m == EMGSS_EVAL_HMM);
    const unsigned nj = c->nj;
    for (size_t i = 0; i < c->n; i++) {
        if (c->lo[i] == c->hi[i]) continue;
        emgss_eval_trial_result *tr = &c->res->trial[i];
        size_t got = 0;
        run_cfg.load_kg = c->t[i].load_kg;
        emgss_status st = run_trial(c, &run_cfg, i, c->lo[i], &got);
        if (st != EMGSS_OK) return st;
        for (size_t k = c->lo[i]; k < c->hi[i] && k < got; k++) {
            const emgss_est_out *o = &c->out[k];
            const int ridge_ok = (o->flags & EMGSS_EST_FLAG_RIDGE_VALID) != 0;
            for (unsigned j = 0; j < nj; j++) {
                if (m == EMGSS_EVAL_RIDGE)
                    tr->pred_rad[m][k * nj + j] = ridge_ok ? (double)o->ridge_angle_rad[j] : EVAL_NAN;
                else
                    tr->pred_rad[m][k * nj + j] = (double)o->angle_rad[j];
                if (tr->var_rad2[m]) tr->var_rad2[m][k * nj + j] = (double)o->angle_var[j];
                if (m == EMGSS_EVAL_EMGSS && ridge_ok) tr->sensor_rad[k * nj + j] = (double)o->ridge_angle_rad[j];
            }
        }
    }
    return EMGSS_OK;
}

/* The baselines' features (baselines.h) of every trial, once per run: the front end's log
 * RMS, WC (n_feat 2) and MAV per channel (raw input), or the log of |row| (frame-rate input);
 * clean[i][k] = 0 where the front end flagged the frame. */
static emgss_status bl_features(eval_ctx *c)
{
    const emgss_est_cfg *b = c->base;
    const int raw = b->input == EMGSS_EST_RAW;
    const unsigned per = raw ? (b->n_feat > 1 ? 3u : 2u) : 1u;
    c->n_x = b->n_ch * per;
    c->feat = calloc(c->n, sizeof *c->feat);
    c->clean = calloc(c->n, sizeof *c->clean);
    c->buse = calloc(c->n, sizeof *c->buse);
    c->yb = calloc(c->n, sizeof *c->yb);
    emgss_est_cfg *fc = malloc(sizeof *fc);
    emgss_est *fe = malloc(sizeof *fe);
    emgss_est_feat *ft = NULL;
    emgss_real *buf = NULL;
    emgss_status st = EMGSS_ENOMEM;
    size_t max_nf = 1;
    for (size_t i = 0; i < c->n; i++) if (c->res->trial[i].n_frames > max_nf) max_nf = c->res->trial[i].n_frames;
    if (!c->feat || !c->clean || !c->buse || !c->yb || !fc || !fe) goto out;
    *fc = *b;   /* a model-free, open-loop front end, as calibration's */
    fc->ridge.n_lags = 0;
    fc->open_loop = 1;
    const size_t bl = emgss_est_buf_len(fc);
    buf = malloc((bl ? bl : 1) * sizeof *buf);
    ft = malloc(max_nf * sizeof *ft);
    if (!buf || !ft) goto out;
    if ((st = emgss_est_init(fe, fc, buf, bl)) != EMGSS_OK) goto out;
    for (size_t i = 0; i < c->n && st == EMGSS_OK; i++) {
        const size_t nf = c->res->trial[i].n_frames;
        c->feat[i] = malloc((nf ? nf : 1) * c->n_x * sizeof *c->feat[i]);
        c->clean[i] = malloc(nf ? nf : 1);
        c->buse[i] = malloc(nf ? nf : 1);
        c->yb[i] = malloc((nf ? nf : 1) * c->nj * sizeof *c->yb[i]);
        if (!c->feat[i] || !c->clean[i] || !c->buse[i] || !c->yb[i]) { st = EMGSS_ENOMEM; break; }
        size_t got = nf;
        if (raw) {
            emgss_est_reset(fe);
            got = emgss_est_features(fe, c->t[i].emg, nf * c->fl, ft, nf);
        }
        for (size_t k = 0; k < nf; k++) {
            double *x = c->feat[i] + k * c->n_x;
            c->clean[i][k] = (uint8_t)(k < got && (!raw || !(ft[k].flat | ft[k].saturated | ft[k].nonfinite)));
            for (unsigned ch = 0; ch < b->n_ch; ch++) {
                double v[3] = {EVAL_NAN, EVAL_NAN, EVAL_NAN};   /* a frame the front end did not give */
                if (raw && k < got) {
                    v[0] = (double)ft[k].rms[ch];
                    v[1] = per == 3 ? (double)ft[k].wc[ch] : (double)ft[k].mav[ch];
                    v[2] = (double)ft[k].mav[ch];
                } else if (!raw) {
                    v[0] = fabs((double)c->t[i].emg[k * b->n_ch + ch]);
                }
                for (unsigned f = 0; f < per; f++) {
                    x[ch * per + f] = isfinite(v[f]) ? log(v[f] > 1e-6 ? v[f] : 1e-6) : EVAL_NAN;
                    if (!isfinite(v[f])) c->clean[i][k] = 0;
                }
            }
        }
    }
out:
    free(ft);
    free(buf);
    free(fe);
    free(fc);
    return st;
}

/* This fold's baseline data: the masked frame angle and the training frames (the mask and
 * clean). */
static void bl_fold(eval_ctx *c)
{
    for (size_t i = 0; i < c->n; i++) {
        const size_t nf = c->res->trial[i].n_frames;
        emgss_calib_frame_angle(c->masked[i], nf * c->fl, c->nj, c->fl, c->yb[i]);
        for (size_t k = 0; k < nf; k++) c->buse[i][k] = (uint8_t)(c->use[i][k] && c->clean[i][k]);
    }
}

/* A Table IV baseline in fold f: trained on the fold's training trials, run on its test
 * blocks (NARX closed loop from the prior or the measured first angle). */
static emgss_status run_baseline(eval_ctx *c, emgss_eval_method m, unsigned f, emgss_eval_fold_info *info)
{
    const emgss_bl_kind kind = m == EMGSS_EVAL_GRNN ? EMGSS_BL_GRNN : m == EMGSS_EVAL_BPNN ? EMGSS_BL_BPNN : EMGSS_BL_NARX;
    const unsigned nj = c->nj;
    emgss_bl_cfg cfg;
    emgss_bl_cfg_default(&cfg, kind);
    cfg.seed = 1u + f;
    emgss_bl_seq *sq = malloc(c->n * sizeof *sq);
    if (!sq) return EMGSS_ENOMEM;
    size_t ns = 0;
    for (size_t i = 0; i < c->n; i++) {
        if (!c->trains[i]) continue;
        sq[ns].x = c->feat[i];
        sq[ns].y = c->yb[i];
        sq[ns].use = c->buse[i];
        sq[ns++].n_frames = c->res->trial[i].n_frames;
    }
    emgss_bl_model mod;
    emgss_status st = emgss_bl_fit(&cfg, sq, ns, c->n_x, nj, &mod);
    if (st != EMGSS_OK && st != EMGSS_ENOMEM)
        info->why = kind == EMGSS_BL_GRNN ? "grnn: fewer than 20 training rows, or no inner CV block with references"
                                          : "bpnn/narx: fewer than 20 training rows, or non-finite weights";
    for (size_t i = 0; i < c->n && st == EMGSS_OK; i++) {
        if (c->lo[i] == c->hi[i]) continue;
        emgss_eval_trial_result *tr = &c->res->trial[i];
        double y0[EMGSS_EST_MAX_JOINTS];
        for (unsigned j = 0; j < nj; j++) {
            const double a = tr->angle_rad[c->lo[i] * nj + j];
            y0[j] = tr->pred_rad[EMGSS_EVAL_MEAN][c->lo[i] * nj + j];   /* the training prior */
            if (c->opt->init == EMGSS_EVAL_INIT_MEASURED && isfinite(a)) y0[j] = a;
        }
        emgss_bl_seq s = {c->feat[i], NULL, NULL, tr->n_frames};
        st = emgss_bl_predict(&mod, &s, c->lo[i], c->hi[i], y0, tr->pred_rad[m] + c->lo[i] * nj);
    }
    if (st == EMGSS_OK || st == EMGSS_ENOMEM) emgss_bl_free(&mod);
    free(sq);
    return st;
}

/* One fold: masks, mean, then every calibrated method in order (ukf before hmm, which runs
 * ukf's model open loop). A method that fails is recorded in fold_info and loses only this
 * fold (its estimates here NaN); out of memory ends the run. *n_ok counts the methods run. */
static emgss_status run_fold(eval_ctx *c, unsigned f, size_t *n_ok, emgss_status *first)
{
    static const emgss_eval_method order[] = {EMGSS_EVAL_UKF,   EMGSS_EVAL_HMM,  EMGSS_EVAL_UKF_IRL,
                                              EMGSS_EVAL_RIDGE, EMGSS_EVAL_EMGSS, EMGSS_EVAL_GRNN,
                                              EMGSS_EVAL_BPNN,  EMGSS_EVAL_NARX};
    emgss_status st_ukf = EMGSS_OK;
    fold_setup(c, f);
    fold_mean(c, f);
    if (c->feat) bl_fold(c);
    for (size_t r = 0; r < sizeof order / sizeof order[0]; r++) {
        const emgss_eval_method m = order[r];
        if (!c->res->ran[m]) continue;
        emgss_eval_fold_info *info = &c->res->fold_info[(size_t)f * EMGSS_EVAL_N_METHODS + m];
        emgss_status st;
        if (c->n_trn == 0) {
            st = EMGSS_ESIZE;
            info->why = "no trial with 2 s of training frames";
        } else if (m == EMGSS_EVAL_HMM && st_ukf != EMGSS_OK) {
            st = st_ukf;
            info->why = "hmm: ukf's calibration failed";
        } else if (m >= EMGSS_EVAL_GRNN) {
            st = run_baseline(c, m, f, info);
        } else {
            st = calibrate(c, m, info);
            if (m == EMGSS_EVAL_UKF) st_ukf = st;
            if (st == EMGSS_OK) {
                st = run_method(c, m);
                if (st != EMGSS_OK && st != EMGSS_ENOMEM) info->why = "the run of the calibrated cfg failed";
            }
        }
        info->status = st;
        if (st == EMGSS_ENOMEM) return st;
        if (c->opt->progress) c->opt->progress(c->opt->progress_user, ++c->step, c->n_steps, f, m);
        if (st == EMGSS_OK) { (*n_ok)++; continue; }
        clear_method(c, m);
        if (!c->res->failed_fold) {
            c->res->failed_fold = f + 1;
            c->res->failed_method = m;
            *first = st;
        }
        c->res->n_failed++;
    }
    return EMGSS_OK;
}

static emgss_status check_args(const emgss_est_cfg *base, const emgss_eval_opts *opt, const emgss_eval_trial *trials,
                               size_t n_trials)
{
    if (!base || !opt || !trials || n_trials == 0) return EMGSS_EINVAL;
    if (opt->n_folds < 2 || opt->n_folds > 100) return EMGSS_EINVAL;
    if (opt->split != EMGSS_EVAL_SPLIT_BLOCKS && opt->split != EMGSS_EVAL_SPLIT_TRIALS) return EMGSS_EINVAL;
    if (opt->init != EMGSS_EVAL_INIT_PRIOR && opt->init != EMGSS_EVAL_INIT_MEASURED) return EMGSS_EINVAL;
    if (opt->split == EMGSS_EVAL_SPLIT_TRIALS && n_trials < 2) return EMGSS_EINVAL;
    if (base->n_joints == 0 || base->n_joints > EMGSS_EST_MAX_JOINTS) return EMGSS_EINVAL;
    for (size_t i = 0; i < n_trials; i++)
        if (!trials[i].emg || !trials[i].angle_rad || !(trials[i].load_kg >= 0)) return EMGSS_EINVAL;
    return EMGSS_OK;
}

emgss_status emgss_eval_run(const emgss_est_cfg *base, const emgss_eval_opts *opt, const emgss_eval_trial *trials,
                            size_t n_trials, emgss_eval_result *res)
{
    eval_ctx c;
    memset(&c, 0, sizeof c);
    if (!res) return EMGSS_EINVAL;
    memset(res, 0, sizeof *res);
    emgss_status st = check_args(base, opt, trials, n_trials);
    if (st != EMGSS_OK) return st;
    c.base = base;
    c.opt = opt;
    c.t = trials;
    c.n = n_trials;
    c.nj = base->n_joints;
    c.K = opt->n_folds;
    if (opt->split == EMGSS_EVAL_SPLIT_TRIALS && c.K > n_trials) c.K = (unsigned)n_trials;
    c.res = res;
    if ((st = emgss_eval_frame_len(base, &c.fl)) != EMGSS_OK) return st;
    res->n_joints = c.nj;
    res->n_folds = c.K;
    res->split = opt->split;
    res->init = opt->init;
    res->frame_len = c.fl;
    res->guard = emgss_eval_guard_of(base, c.fl);
    for (size_t i = 1; i < n_trials; i++)
        if (fabs(trials[i].load_kg - trials[0].load_kg) > 1e-9) res->loads_differ = 1;
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) res->ran[m] = m != EMGSS_EVAL_UKF_IRL || res->loads_differ;
    for (int m = EMGSS_EVAL_GRNN; m < EMGSS_EVAL_N_METHODS; m++) res->ran[m] = opt->baselines != 0;
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) c.n_steps += (size_t)(m != EMGSS_EVAL_MEAN && res->ran[m]) * c.K;
    st = alloc_trials(&c);
    if (st == EMGSS_OK) st = alloc_work(&c);
    if (st == EMGSS_OK && opt->baselines) st = bl_features(&c);
    size_t n_ok = 0;
    emgss_status first = EMGSS_OK;
    for (unsigned f = 0; f < c.K && st == EMGSS_OK; f++) st = run_fold(&c, f, &n_ok, &first);
    free_work(&c);
    if (st != EMGSS_OK) {
        emgss_eval_free(res);
        return st;
    }
    if (n_ok == 0) return first;   /* every calibrated method failed in every fold: fold_info says why */
    for (size_t i = 0; i < n_trials; i++) {
        emgss_eval_trial_result *tr = &res->trial[i];
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
            for (unsigned j = 0; j < c.nj; j++) {
                tr->score[m][j] = emgss_eval_score_of(tr->pred_rad[m], tr->angle_rad, tr->scored, tr->n_frames, c.nj, j);
                emgss_eval_var_score_of(tr->pred_rad[m], tr->var_rad2[m], tr->angle_rad, tr->scored, tr->n_frames, c.nj,
                                        j, &tr->score[m][j]);
            }
    }
    return EMGSS_OK;
}
