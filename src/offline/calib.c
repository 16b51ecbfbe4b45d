/* SPDX-License-Identifier: MIT */
/* calib.c: offline calibration of an estimator configuration, the steps in order (see calib.h). */
#include "emgss/calib.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "calib_internal.h"

void emgss_calib_opts_default(emgss_calib_opts *o, emgss_calib_model model)
{
    memset(o, 0, sizeof *o);
    o->model = model;
    o->smooth_hz = 8.0;
    o->irl = -1;
    o->ridge_lags = 16;
    o->ridge_lag_step = 6;
    o->ridge_vel = 1;
    o->ridge_quad = 16;
    o->hill_select = 1;
    o->ridge_lead = 3;
    o->q_select = 1;
    o->limit_margin = 0.02;
    o->load_dyn = 1;
    o->ridge_pad = 1;
    o->meas_select = 0;
    o->kread = 1;
}

void emgss_calib_frame_angle(const double *angle_rad, size_t n_samples, unsigned nj, size_t fl,
                             double *out)
{
    size_t nf = n_samples / fl;
    for (size_t k = 0; k < nf; k++)
        for (unsigned j = 0; j < nj; j++) {
            double s = 0.0;
            size_t n = 0;
            for (size_t i = 0; i < fl; i++) {
                double v = angle_rad[(k * fl + i) * nj + j];
                if (isfinite(v)) { s += v; n++; }
            }
            out[k * nj + j] = n ? s / (double)n : (double)NAN;
        }
}

emgss_status emgss__calib_fail(emgss__calib_ctx *c, emgss_status st, const char *why, long index)
{
    if (st != EMGSS_OK && c->rep->why == NULL) {
        c->rep->why = why;
        c->rep->why_index = index;
    }
    return st;
}

void emgss__calib_unfail(emgss__calib_ctx *c)
{
    c->rep->why = NULL;
    c->rep->why_index = -1;
}

void emgss__calib_note(emgss__calib_ctx *c, const char *note)
{
    if (c->rep->n_fallback < EMGSS_CALIB_MAX_FALLBACK) c->rep->fallback[c->rep->n_fallback++] = note;
}

static void free_td(emgss__calib_td *t, size_t n)
{
    if (!t) return;
    for (size_t i = 0; i < n; i++) {
        free(t[i].feat); free(t[i].th); free(t[i].thd); free(t[i].thdd);
        free(t[i].use); free(t[i].z); free(t[i].e); free(t[i].a); free(t[i].lz);
    }
    free(t);
}

/* The front end: a model-free, open-loop copy of base (its init validates base). */
static emgss_status open_front_end(emgss__calib_ctx *c, emgss_est_cfg *fe_cfg, emgss_est *fe, emgss_real **buf)
{
    *fe_cfg = *c->base;
    fe_cfg->ridge.n_lags = 0;
    fe_cfg->open_loop = 1;
    size_t bl = emgss_est_buf_len(fe_cfg);
    *buf = emgss__calib_malloc(bl ? bl : 1, sizeof **buf);
    if (!*buf) return emgss__calib_fail(c, EMGSS_ENOMEM, "features: out of memory (front-end buffer)", -1);
    emgss_status st = emgss_est_init(fe, fe_cfg, *buf, bl);
    if (st != EMGSS_OK) return emgss__calib_fail(c, st, "features: the base cfg is refused by emgss_est_init", -1);
    c->fl = fe->frame_len;
    return EMGSS_OK;
}

/* The steps after the features (c->td filled): everything of out. */
static emgss_status fit_all(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits **rf)
{
    const emgss_calib_opts *opt = &c->opt;
    emgss_calib_report *rep = c->rep;
    *out = *c->base;
    emgss_status st = emgss__calib_normalise(c, out);
    if (st == EMGSS_OK) st = emgss__calib_dynamics(c, out);
    if (st != EMGSS_OK) return st;
    out->integrator = EMGSS_DYN_EULER_PAPER;
    emgss__calib_readout_layout(c, out);
    st = emgss__calib_meas(c, out);
    if (st != EMGSS_OK) return st;
    emgss__calib_noise(c, out);
    if (out->ridge.n_lags) {
        *rf = emgss__calib_malloc(1, sizeof **rf);
        if (!*rf) return emgss__calib_fail(c, EMGSS_ENOMEM, "read-outs: out of memory (fold read-outs)", -1);
        (*rf)->fold_k = NULL;
        st = emgss__calib_readouts(c, out, *rf);
        if (st == EMGSS_ENUMERIC) {
            /* the last fallback: the model without read-outs (R re-laid without their rows) */
            emgss__calib_unfail(c);
            out->ridge.n_lags = 0;
            out->ridge.vel = 0;
            out->ridge.n_quad = 0;
            c->rep->ridge_lags = 0;
            st = emgss__calib_meas(c, out);
            if (st == EMGSS_OK) emgss__calib_note(c, "read-outs: not identifiable at any number of lags: dropped");
        }
        if (st != EMGSS_OK) return st;
        if (out->ridge.n_lags && (st = emgss__calib_kread(c, out, *rf)) != EMGSS_OK) return st;
    }
    rep->ridge_lags = out->ridge.n_lags;
    emgss__calib_init_state(c, out);
    out->open_loop = 0;
    out->load_kg = c->trials[0].load_kg;
    /* the read-outs' innovation gate (EMGSS model): a fixed 5 standard deviations, a guard
     * against read-outs thrown far off by interference (docs/calibration.md 2.10) */
    out->ridge.gate = out->ridge.n_lags ? EMGSS_R(5.0) : EMGSS_R(0.0);
    /* the read-outs' power-on history (docs/calibration.md 2.11) */
    out->ridge.pad = (uint8_t)(out->ridge.n_lags && opt->ridge_pad ? 1 : 0);
    rep->meas_scale = 1.0;
    for (unsigned j = 0; j < c->nj; j++) { rep->q_scale[j] = 1.0; rep->hill[j] = 1; rep->ridge_lead[j] = 0; }
    if (out->ridge.n_lags && opt->q_select) return emgss__calib_cv_select(c, out, *rf);
    return EMGSS_OK;
}

emgss_status emgss_calib_run(const emgss_est_cfg *base, const emgss_calib_opts *opt_in,
                             const emgss_calib_trial *trials, size_t n_trials, emgss_est_cfg *out,
                             emgss_calib_report *rep)
{
    emgss_calib_report rep_local;
    emgss__calib_ctx c;
    memset(&c, 0, sizeof c);
    if (!rep) rep = &rep_local;
    memset(rep, 0, sizeof *rep);
    rep->why_index = -1;
    c.rep = rep;
    if (!base || !trials || n_trials == 0 || !out)
        return emgss__calib_fail(&c, EMGSS_EINVAL, "arguments: base, trials or out NULL, or no trial", -1);
    if (opt_in) c.opt = *opt_in; else emgss_calib_opts_default(&c.opt, EMGSS_CALIB_EMGSS);
    if (base->input != EMGSS_EST_RAW && base->n_feat != 1)
        return emgss__calib_fail(&c, EMGSS_EINVAL, "arguments: frame-rate input needs n_feat = 1", -1);
    c.base = base;
    c.trials = trials;
    c.n_trials = n_trials;
    c.n_ch = base->n_ch;
    c.nj = base->n_joints;
    c.nfe = base->n_feat;
    c.nz = (size_t)c.n_ch * c.nfe;
    c.frame_s = base->frame_s;
    emgss_est_cfg *fe_cfg = emgss__calib_malloc(1, sizeof *fe_cfg);
    emgss_est *fe = emgss__calib_malloc(1, sizeof *fe);
    emgss__calib_readout_fits *rf = NULL;
    emgss_real *buf = NULL;
    emgss_status st;
    c.td = emgss__calib_calloc(n_trials, sizeof *c.td);
    if (!fe_cfg || !fe || !c.td) st = emgss__calib_fail(&c, EMGSS_ENOMEM, "features: out of memory (trial data)", -1);
    else st = open_front_end(&c, fe_cfg, fe, &buf);
    if (st == EMGSS_OK) st = emgss__calib_features(&c, fe);
    if (st == EMGSS_OK) st = fit_all(&c, out, &rf);
    if (rf) free(rf->fold_k);
    free(rf);
    free_td(c.td, n_trials);
    free(c.tmp);
    free(buf);
    free(fe);
    free(fe_cfg);
    return st;
}
