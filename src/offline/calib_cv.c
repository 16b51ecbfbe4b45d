/* SPDX-License-Identifier: MIT */
/* calib_cv.c: calibration step 8: Q scale, Hill terms and read-out lead by the blocked CV of the whole estimator (calib_internal.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "calib_internal.h"

/* Process-noise scale per joint, chosen by the blocked CV of the ridge sensor: for each
 * scale c of the grid, the calibrated estimator with Q's block of every joint times c and the
 * ridge read-outs of fold f (trained without quarter f) runs causally over every trial,
 * restarting from the prior at quarter f's first frame, as a device would; the squared angle
 * error against the smoothed training angle over the quarter's usable frames is summed per
 * joint. Each joint keeps the scale with its least error (joints scored separately, all
 * scaled together: a fixed grid of runs). */
const double emgss__calib_qsel_grid[2][EMGSS__CALIB_QSEL_N] = {{0.5, 1.0, 2.0, 4.0, 8.0}, {2.0, 4.0, 8.0, 16.0, 32.0}};

/* The Hill model's terms of joint j zeroed (muscle gains s0..s3 of its pairs, gravity s5;
 * damping kept): the prediction is then a damped random walk driven by Q alone. */
static void zero_hill(emgss_est_cfg *c, unsigned j)
{
    for (unsigned i = 0; i < c->n_pairs; i++)
        if (c->pairs[i].joint == j) c->pairs[i].s0 = c->pairs[i].s1 = c->pairs[i].s2 = c->pairs[i].s3 = 0;
    c->joints[j].s5 = 0;
    c->s5_per_kg[j] = 0;
}

/* Fold f's eq. 18 coefficients and R's eq. 18 block (times x->meas_scale) into x->c. */
static void meas_put(emgss__calib_cv *x, unsigned f)
{
    emgss_est_cfg *c = x->c;
    const size_t nz = (size_t)c->n_ch * c->n_feat, m = emgss_est_meas_len(c);
    for (unsigned ch = 0; ch < c->n_ch; ch++) memcpy(c->channels[ch].c, x->mf->c[f][ch], sizeof c->channels[ch].c);
    for (size_t i = 0; i < nz; i++)
        for (size_t j = 0; j < nz; j++) c->R[i * m + j] = (emgss_real)((double)x->mf->R[f][i][j] * x->meas_scale);
}

void emgss__calib_cv_free(emgss__calib_cv *x)
{
    free(x->o);
    free(x->buf);
    free(x->est);
    free(x->c);
}

emgss_status emgss__calib_cv_open(emgss__calib_cv *x, const emgss__calib_ctx *c, const emgss_est_cfg *out)
{
    memset(x, 0, sizeof *x);
    x->trials = c->trials;
    x->td = c->td;
    x->n_trials = c->n_trials;
    x->bl = emgss_est_buf_len(out);
    x->fl = c->fl;   /* the front end's frame_len: out has base's input, fs_hz and frame_s */
    for (size_t t = 0; t < c->n_trials; t++) if (c->td[t].nf > x->nmax) x->nmax = c->td[t].nf;
    const size_t span = (size_t)(out->ridge.n_lags - 1u) * (out->ridge.lag_step ? out->ridge.lag_step : 1u) + 1u;
    x->warm = span + EMGSS__CALIB_WARMUP + out->act_delay_frames;
    x->c = emgss__calib_malloc(1, sizeof *x->c);
    x->est = emgss__calib_malloc(1, sizeof *x->est);
    x->buf = emgss__calib_malloc(x->bl ? x->bl : 1, sizeof *x->buf);
    x->o = emgss__calib_malloc(x->nmax ? x->nmax : 1, sizeof *x->o);
    if (!x->c || !x->est || !x->buf || !x->o || x->bl == 0) { emgss__calib_cv_free(x); return EMGSS_ENOMEM; }
    return EMGSS_OK;
}

emgss_status emgss__calib_cv_run(emgss__calib_cv *x, emgss__calib_wrow (*fw_a)[EMGSS__CALIB_NJ],
                                 emgss__calib_wrow (*fw_v)[EMGSS__CALIB_NJ], unsigned col, double *err)
{
    const uint8_t *skip = x->skip;
    emgss_est_cfg *c = x->c;
    const unsigned nj = c->n_joints;
    /* every quarter is scored on a history of real frames: the other quarters have their
     * warm-up, quarter 0 (from the trial's first frame) waits for its history instead of
     * starting from the ridge_pad fill, which would put the power-on transient of one quarter
     * into the choice of Q, Hill model and lead */
    c->ridge.pad = 0;
    for (unsigned f = 0; f < 4; f++) {
        if (skip && skip[f]) continue;   /* a quarter without training rows (fallback) */
        for (unsigned j = 0; j < nj; j++) {
            const unsigned cj = x->jcol ? x->jcol[j] : col;
            emgss__calib_ridge_put(fw_a[f][cj * nj + j], c->ridge.w[j], c->ridge.wq[j]);
            if (c->ridge.vel) emgss__calib_ridge_put(fw_v[f][cj * nj + j], c->ridge.wv[j], NULL);
        }
        if (x->fold_k) c->kread = x->fold_k[f];
        if (x->mf) meas_put(x, f);
        for (size_t t = 0; t < x->n_trials; t++) {
            const emgss__calib_td *d = &x->td[t];
            const size_t nf = d->nf, lo = f * nf / 4, hi = (f + 1) * nf / 4;
            const size_t k0 = lo > x->warm ? lo - x->warm : 0;
            const emgss_real *emg = x->trials[t].emg;
            c->load_kg = x->trials[t].load_kg;   /* before init: the cfg is borrowed */
            emgss_status st = emgss_est_init(x->est, c, x->buf, x->bl);
            if (st != EMGSS_OK) return st;
            size_t got = emgss_est_process(x->est, emg + k0 * x->fl * c->n_ch, (lo - k0) * x->fl, x->o, x->nmax);
            (void)emgss_est_set_state(x->est, NULL, NULL);
            got += emgss_est_process(x->est, emg + lo * x->fl * c->n_ch, (hi - lo) * x->fl, x->o + got, x->nmax - got);
            for (size_t k = lo; k < hi && k - k0 < got; k++) {
                const emgss_est_out *ok = &x->o[k - k0];
                if (!d->use[k] || !(ok->flags & EMGSS_EST_FLAG_RIDGE_VALID)) continue;
                const int rec = x->rec && x->rec_n < x->rec_cap;
                for (unsigned j = 0; j < nj; j++) {
                    double e = (double)ok->angle_rad[j] - d->th[k * nj + j];
                    err[j] += e * e;
                    if (x->qerr) x->qerr[f] += e * e;
                    if (rec) {
                        x->rec[(x->rec_n * nj + j) * 2] = e * e;
                        x->rec[(x->rec_n * nj + j) * 2 + 1] = (double)ok->angle_var[j];
                    }
                }
                if (rec && x->rec_blk) x->rec_blk[x->rec_n] = (unsigned)(4 * t + f);
                x->rec_n += (size_t)rec;
            }
        }
    }
    return EMGSS_OK;
}

void emgss__calib_pick_q(const double (*err)[EMGSS__CALIB_QSEL_N][EMGSS__CALIB_NJ], unsigned n_h, unsigned nj,
                         unsigned *h_out, unsigned *qi_out)
{
    for (unsigned j = 0; j < nj; j++) {
        unsigned best = 1, bh = 0; /* 1.0 with the Hill model on ties */
        for (unsigned h = 0; h < n_h; h++)
            for (unsigned qi = 0; qi < EMGSS__CALIB_QSEL_N; qi++)
                if (err[h][qi][j] < err[bh][best][j]) { best = qi; bh = h; }
        h_out[j] = bh;
        qi_out[j] = best;
    }
}

emgss_status emgss__calib_select_q(emgss__calib_cv *x, emgss_est_cfg *out, emgss__calib_readout_fits *rf,
                                   int hill_select, double *scale_out, int *hill_out)
{
    const unsigned nj = out->n_joints, n_h = hill_select ? 2u : 1u;
    const size_t n = 3u * nj;
    double err[2][EMGSS__CALIB_QSEL_N][EMGSS__CALIB_NJ];
    memset(err, 0, sizeof err);
    for (unsigned h = 0; h < n_h; h++)
        for (unsigned qi = 0; qi < EMGSS__CALIB_QSEL_N; qi++) {
            *x->c = *out;
            if (h) for (unsigned j = 0; j < nj; j++) zero_hill(x->c, j);
            for (size_t i = 0; i < n * n; i++) x->c->Q[i] = (emgss_real)((double)out->Q[i] * emgss__calib_qsel_grid[h][qi]);
            emgss_status st = emgss__calib_cv_run(x, rf->fold_a, rf->fold_v, 0, err[h][qi]);
            if (st != EMGSS_OK) return st;
        }
    /* Q is diagonal here (step 5 writes only its diagonal), so scaling a joint's three
     * diagonal entries is what the runs above evaluated */
    unsigned bh[EMGSS__CALIB_NJ], best[EMGSS__CALIB_NJ];
    emgss__calib_pick_q((const double (*)[EMGSS__CALIB_QSEL_N][EMGSS__CALIB_NJ])err, n_h, nj, bh, best);
    for (unsigned j = 0; j < nj; j++) {
        const double s = emgss__calib_qsel_grid[bh[j]][best[j]];
        scale_out[j] = s;
        hill_out[j] = !bh[j];
        if (bh[j]) zero_hill(out, j);
        for (unsigned a = 0; a < 3; a++)
            out->Q[(3 * j + a) * n + 3 * j + a] = (emgss_real)((double)out->Q[(3 * j + a) * n + 3 * j + a] * s);
    }
    return EMGSS_OK;
}

/* The scales of R's eq. 18 block the measurement choice scores: as fitted, 10 times (the
 * features trusted less than their frame-to-frame scatter says: their residuals are slow), and
 * 10^4 times (the joint model and read-outs alone). */
const double emgss__calib_msel_grid[EMGSS__CALIB_MSEL_N] = {1.0, 10.0, 1e4};

unsigned emgss__calib_pick_meas(const double (*qerr)[4], unsigned nc)
{
    unsigned bh = 0; /* as fitted on ties */
    double best = qerr[0][0] + qerr[0][1] + qerr[0][2] + qerr[0][3];
    for (unsigned h = 1; h < nc; h++) {
        const double e = qerr[h][0] + qerr[h][1] + qerr[h][2] + qerr[h][3];
        if (e < best) { best = e; bh = h; }
    }
    return bh;
}

/* How much the estimator trusts the eq. 18 features against the joint model and the
 * read-outs (opt.meas_select): with the Q scale and Hill choice in out, the blocked-CV runs,
 * each fold with its own held-out eq. 18 and R (x->mf), with R's eq. 18 block times each
 * scale of the grid; the least squared angle error summed over the joints and quarters wins
 * (as fitted on ties). */
emgss_status emgss__calib_select_meas(emgss__calib_cv *x, emgss_est_cfg *out, emgss__calib_readout_fits *rf,
                                      double *scale_out)
{
    const size_t m = emgss_est_meas_len(out), nz = (size_t)out->n_ch * out->n_feat;
    double err[EMGSS__CALIB_NJ], qerr[EMGSS__CALIB_MSEL_N][4];
    memset(qerr, 0, sizeof qerr);
    for (unsigned h = 0; h < EMGSS__CALIB_MSEL_N; h++) {
        *x->c = *out;
        x->meas_scale = emgss__calib_msel_grid[h];
        x->qerr = qerr[h];
        memset(err, 0, sizeof err);   /* per joint: not used, the quarters' sums are */
        emgss_status st = emgss__calib_cv_run(x, rf->fold_a, rf->fold_v, 0, err);
        x->qerr = NULL;
        if (st != EMGSS_OK) return st;
    }
    const double s = emgss__calib_msel_grid[emgss__calib_pick_meas((const double (*)[4])qerr, EMGSS__CALIB_MSEL_N)];
    x->meas_scale = s;
    *scale_out = s;
    for (size_t i = 0; i < nz; i++)
        for (size_t j = 0; j < nz; j++) out->R[i * m + j] = (emgss_real)((double)out->R[i * m + j] * s);
    return EMGSS_OK;
}

void emgss__calib_pick_lead(const double (*err)[EMGSS__CALIB_NJ], unsigned nc, unsigned nj, unsigned *h_out)
{
    for (unsigned j = 0; j < nj; j++) {
        unsigned bh = 0; /* lead 0 on ties */
        for (unsigned h = 1; h < nc; h++) if (err[h][j] < err[bh][j]) bh = h;
        h_out[j] = bh;
    }
}

/* Whether each joint's read-outs should be the ones fitted `lead` frames ahead (the estimate
 * lags the read-out by the filter's smoothing; a read-out of the angle a little ahead makes up
 * for it): with everything else calibrated (the Q scale and Hill choice in out), the same
 * blocked-CV runs as select_q with the fold read-outs of lead 0 and of lead `lead` for every
 * joint; each joint keeps the one with less error (lead 0 on ties), with its variances. */
emgss_status emgss__calib_select_lead(emgss__calib_cv *x, emgss_est_cfg *out, emgss__calib_readout_fits *rf,
                                      unsigned *lead_out)
{
    const unsigned nj = out->n_joints, nc = rf->n_lc > 3 ? 3 : rf->n_lc;
    double err[3][EMGSS__CALIB_NJ];
    const size_t m = emgss_est_meas_len(out), nzm = (size_t)out->n_ch * out->n_feat;
    memset(err, 0, sizeof err);
    for (unsigned h = 0; h < nc; h++) {
        *x->c = *out;
        for (unsigned j = 0; j < nj && h; j++) {
            x->c->R[(nzm + j) * m + nzm + j] = (emgss_real)rf->lead_var_a[(h - 1) * nj + j];
            if (x->c->ridge.vel) x->c->R[(nzm + nj + j) * m + nzm + nj + j] = (emgss_real)rf->lead_var_v[(h - 1) * nj + j];
        }
        emgss_status st = emgss__calib_cv_run(x, rf->fold_a, rf->fold_v, h, err[h]);
        if (st != EMGSS_OK) return st;
    }
    unsigned bh[EMGSS__CALIB_NJ];
    emgss__calib_pick_lead((const double (*)[EMGSS__CALIB_NJ])err, nc, nj, bh);
    for (unsigned j = 0; j < nj; j++) {
        lead_out[j] = bh[j] * rf->lead;
        if (!bh[j]) continue;
        const size_t i = (size_t)(bh[j] - 1u) * nj + j;
        emgss__calib_ridge_put(rf->lead_a[i], out->ridge.w[j], out->ridge.wq[j]);
        out->ridge.var_rad2[j] = (emgss_real)rf->lead_var_a[i];
        out->R[(nzm + j) * m + nzm + j] = (emgss_real)rf->lead_var_a[i];
        if (out->ridge.vel) {
            emgss__calib_ridge_put(rf->lead_v[i], out->ridge.wv[j], NULL);
            out->ridge.vel_var[j] = (emgss_real)rf->lead_var_v[i];
            out->R[(nzm + nj + j) * m + nzm + nj + j] = (emgss_real)rf->lead_var_v[i];
        }
    }
    return EMGSS_OK;
}

emgss_status emgss__calib_cv_select(emgss__calib_ctx *c, emgss_est_cfg *out, emgss__calib_readout_fits *rf)
{
    emgss__calib_cv cx;
    emgss_calib_report *rep = c->rep;
    emgss_status st = emgss__calib_cv_open(&cx, c, out);
    if (st != EMGSS_OK) return emgss__calib_fail(c, st, "cv selection: out of memory (estimator runs)", -1);
    cx.skip = rf->skip;
    cx.fold_k = out->kread.n_k ? rf->fold_k : NULL;   /* the folds' kernel read-outs */
    cx.meas_scale = 1.0;
    /* the held-out eq. 18 fits: for the eq. 18 R-scale choice (meas_select) and the angle sd */
    emgss__calib_meas_cv *mf = emgss__calib_malloc(1, sizeof *mf);
    const size_t span = (size_t)(out->ridge.n_lags - 1u) * out->ridge.lag_step + 1u;
    st = mf ? emgss__calib_meas_folds(c, out, span, mf) : EMGSS_ENOMEM;
    if (st != EMGSS_OK) {
        free(mf);
        emgss__calib_cv_free(&cx);
        return emgss__calib_fail(c, st, "cv selection: out of memory (held-out eq. 18 fits)", -1);
    }
    st = emgss__calib_select_q(&cx, out, rf, c->opt.hill_select, rep->q_scale, rep->hill);
    emgss__calib_fail(c, st, "cv selection: emgss_est_init refused a Q-scale candidate cfg", -1);
    if (st == EMGSS_OK && c->opt.meas_select) {
        /* these runs and the variance's take the held-out eq. 18 fits; the Q and lead runs
         * keep the eq. 18 fit on all training frames (out's, its R block scaled by the choice) */
        cx.mf = mf;
        st = emgss__calib_select_meas(&cx, out, rf, &rep->meas_scale);
        cx.mf = NULL;
        emgss__calib_fail(c, st, "cv selection: emgss_est_init refused an eq. 18 R-scale candidate cfg", -1);
    }
    if (st == EMGSS_OK && rf->lead) {
        st = emgss__calib_select_lead(&cx, out, rf, rep->ridge_lead);
        emgss__calib_fail(c, st, "cv selection: emgss_est_init refused a read-out lead candidate cfg", -1);
    }
    if (st == EMGSS_OK) {
        /* step 9: the angle sd from the errors of the final cfg's CV runs (calib_var.c), with
         * the eq. 18 fit held out of each quarter like the read-outs (its R block times the
         * chosen scale): a fit that saw the quarter makes its errors optimistic */
        unsigned jcol[EMGSS__CALIB_NJ];
        for (unsigned j = 0; j < out->n_joints; j++) jcol[j] = rf->lead ? rep->ridge_lead[j] / rf->lead : 0u;
        cx.mf = mf;
        cx.meas_scale = rep->meas_scale;
        st = emgss__calib_var_fit(&cx, out, rf, jcol, c);
        cx.mf = NULL;
        emgss__calib_fail(c, st, st == EMGSS_ENOMEM ? "angle sd: out of memory (CV errors)"
                                                    : "angle sd: emgss_est_init refused the calibrated cfg", -1);
    }
    emgss__calib_cv_free(&cx);
    free(mf);
    return st;
}
