/* SPDX-License-Identifier: MIT */
/* calib_prep.c: calibration steps 1-3: features, the smoothed angle, normalisation (calib_internal.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "calib_internal.h"
#include "emgss/filter.h"
#include "emgss/irl.h"

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* q-quantile of v[0..n) (copies into tmp; n > 0). */
double emgss__calib_quantile(const double *v, size_t n, double q, double *tmp)
{
    memcpy(tmp, v, n * sizeof *tmp);
    qsort(tmp, n, sizeof *tmp, cmp_double);
    size_t i = (size_t)(q * (double)(n - 1) + 0.5);
    return tmp[i];
}

emgss_status emgss__calib_smooth_angle(const double *ang, size_t nf, unsigned nj, double frame_s, double fc,
                                       double *th, double *thd, double *thdd)
{
    double sos[6 * 2];
    uint16_t n_sec = 0;
    double fs = 1.0 / frame_s;
    if (!(fc < 0.45 * fs)) fc = 0.45 * fs;
    emgss_status st = emgss_butter_design_f64(2, EMGSS_BAND_LOW, fc, 0.0, fs, sos, 12, &n_sec);
    if (st != EMGSS_OK) return st;
    const size_t sl = EMGSS_SOSFILTFILT_SCRATCH_LEN(nf, n_sec);
    double *x = emgss__calib_malloc(nf, sizeof *x), *y = emgss__calib_malloc(nf, sizeof *y);
    double *scr = emgss__calib_malloc(sl, sizeof *scr);
    if (!x || !y || !scr) { free(x); free(y); free(scr); return EMGSS_ENOMEM; }
    for (unsigned j = 0; j < nj && st == EMGSS_OK; j++) {
        double last = (double)NAN;
        for (size_t k = 0; k < nf; k++) if (isfinite(ang[k * nj + j])) { last = ang[k * nj + j]; break; }
        if (!isfinite(last)) { st = EMGSS_ENUMERIC; break; }
        for (size_t k = 0; k < nf; k++) {
            if (isfinite(ang[k * nj + j])) last = ang[k * nj + j];
            x[k] = last;
        }
        st = emgss_sosfiltfilt(sos, n_sec, x, 1, nf, y, 1, scr, sl);
        if (st != EMGSS_OK) break;
        for (size_t k = 0; k < nf; k++) {
            size_t km = k ? k - 1 : 0, kp = k + 1 < nf ? k + 1 : nf - 1;
            th[k * nj + j] = y[k];
            thd[k * nj + j] = (y[kp] - y[km]) / ((double)(kp - km) * frame_s);
        }
        for (size_t k = 0; k < nf; k++) {
            size_t km = k ? k - 1 : 0, kp = k + 1 < nf ? k + 1 : nf - 1;
            thdd[k * nj + j] = (thd[kp * nj + j] - thd[km * nj + j]) / ((double)(kp - km) * frame_s);
        }
    }
    free(x); free(y); free(scr);
    return st;
}

double emgss__calib_feat_of(const emgss_est_feat *f, unsigned ch, unsigned which)
{
    return which == EMGSS_EST_F_RMS ? (double)f->rms[ch] : which == EMGSS_EST_F_WC ? (double)f->wc[ch] : (double)f->mav[ch];
}

/* Frame-rate inputs (envelopes or activations): each row is a frame, and its value is both
 * the feature and the activation-dynamics input, as the estimator reads it. */
static void rows_as_features(const emgss_real *emg, size_t nf, unsigned n_ch, emgss_est_feat *feat)
{
    for (size_t k = 0; k < nf; k++) {
        memset(&feat[k], 0, sizeof feat[k]);
        for (unsigned ch = 0; ch < n_ch; ch++) {
            emgss_real v = emg[k * n_ch + ch];
            if (!isfinite(v)) { feat[k].nonfinite |= 1u << ch; v = 0; }
            v = v < 0 ? -v : v;
            feat[k].rms[ch] = feat[k].mav[ch] = v;
        }
    }
}

static int alloc_td(emgss__calib_td *d, size_t nf, unsigned nj, size_t nz, unsigned n_ch)
{
    d->feat = emgss__calib_malloc(nf, sizeof *d->feat);
    d->th = emgss__calib_malloc(nf * nj, sizeof *d->th);
    d->thd = emgss__calib_malloc(nf * nj, sizeof *d->thd);
    d->thdd = emgss__calib_malloc(nf * nj, sizeof *d->thdd);
    d->use = emgss__calib_malloc(nf, 1);
    d->z = emgss__calib_malloc(nf * nz, sizeof *d->z);
    d->e = emgss__calib_malloc(nf * n_ch, sizeof *d->e);
    d->a = emgss__calib_malloc(nf * n_ch, sizeof *d->a);
    return d->feat && d->th && d->thd && d->thdd && d->use && d->z && d->e && d->a;
}

/* One trial: features, smoothed angle, usable frames (their count added to *total). */
static emgss_status trial_features(emgss__calib_ctx *c, emgss_est *fe, size_t t, size_t *total)
{
    const emgss_calib_trial *tr = &c->trials[t];
    const size_t fl = c->fl;
    const unsigned nj = c->nj;
    if (!tr->emg || !tr->angle_rad || !isfinite(tr->load_kg) || tr->load_kg < 0.0)
        return emgss__calib_fail(c, EMGSS_EINVAL, "features: trial without emg or angle, or load not >= 0", (long)t);
    size_t nf = tr->n_samples / fl;
    if ((double)nf * c->frame_s < 2.0)
        return emgss__calib_fail(c, EMGSS_EINVAL, "features: trial shorter than 2 s of frames", (long)t);
    emgss__calib_td *d = &c->td[t];
    d->nf = nf;
    d->load = tr->load_kg;
    double *ang = emgss__calib_calloc(nf * nj, sizeof *ang);
    if (!alloc_td(d, nf, nj, c->nz, c->n_ch) || !ang) {
        free(ang);
        return emgss__calib_fail(c, EMGSS_ENOMEM, "features: out of memory (trial arrays)", (long)t);
    }
    size_t got = nf;
    if (c->base->input == EMGSS_EST_RAW) {
        emgss_est_reset(fe);
        got = emgss_est_features(fe, tr->emg, nf * fl, d->feat, nf);
    } else {
        rows_as_features(tr->emg, nf, c->n_ch, d->feat);
    }
    emgss_calib_frame_angle(tr->angle_rad, nf * fl, nj, fl, ang);
    emgss_status ss = emgss__calib_smooth_angle(ang, nf, nj, c->frame_s, c->opt.smooth_hz, d->th, d->thd, d->thdd);
    for (size_t k = 0; k < nf; k++) {
        int u = k >= EMGSS__CALIB_WARMUP && (!tr->use_frame || tr->use_frame[k]);
        for (unsigned j = 0; j < nj; j++) if (!isfinite(ang[k * nj + j])) u = 0;
        if (d->feat[k].flat | d->feat[k].saturated | d->feat[k].nonfinite) u = 0;
        d->use[k] = (uint8_t)u;
        *total += (size_t)u;
    }
    free(ang);
    if (ss == EMGSS_ENOMEM) return emgss__calib_fail(c, ss, "smoothing: out of memory (filter buffers)", (long)t);
    if (got != nf) return emgss__calib_fail(c, EMGSS_ENUMERIC, "features: the front end returned too few frames", (long)t);
    if (ss != EMGSS_OK)
        return emgss__calib_fail(c, EMGSS_ENUMERIC, "smoothing: a joint without a finite angle, or the low-pass failed",
                                 (long)t);
    return EMGSS_OK;
}

emgss_status emgss__calib_features(emgss__calib_ctx *c, emgss_est *fe)
{
    size_t total_frames = 0;
    for (size_t t = 0; t < c->n_trials; t++) {
        emgss_status st = trial_features(c, fe, t, &total_frames);
        if (st != EMGSS_OK) return st;
    }
    if (total_frames < 100) return emgss__calib_fail(c, EMGSS_ENUMERIC, "features: fewer than 100 usable frames", -1);
    c->rep->n_frames = total_frames;
    return EMGSS_OK;
}

/* Per trial, channel and feature the 99th percentile of the usable frames:
 * peaks[(t n_ch + ch) EMGSS_EST_NF + f]; loads[t]; counts the distinct loads. */
static void trial_peaks(emgss__calib_ctx *c, size_t maxnf, double *peaks, double *loads)
{
    const emgss__calib_td *td = c->td;
    size_t n_distinct = 0;
    for (size_t t = 0; t < c->n_trials; t++) {
        loads[t] = td[t].load;
        int seen = 0;
        for (size_t u = 0; u < t; u++) if (fabs(td[u].load - td[t].load) < 1e-9) seen = 1;
        if (!seen) n_distinct++;
        for (unsigned ch = 0; ch < c->n_ch; ch++)
            for (unsigned f = 0; f < EMGSS_EST_NF; f++) {
                size_t n = 0;
                for (size_t k = 0; k < td[t].nf; k++) if (td[t].use[k]) c->tmp[n++] = emgss__calib_feat_of(&td[t].feat[k], ch, f);
                double q = n ? emgss__calib_quantile(c->tmp, n, 0.99, c->tmp + maxnf) : 0.0;
                peaks[(t * c->n_ch + ch) * EMGSS_EST_NF + f] = q;
            }
    }
    c->n_loads = n_distinct;
    c->max_load = 0.0;
    for (size_t t = 0; t < c->n_trials; t++) if (loads[t] > c->max_load) c->max_load = loads[t];
}

/* The reference of one channel and feature: the mean trial peak, and with irl the IRL
 * lambdas of eq. 22 fitted to (load, peak) when psi stays > 0 over the loads seen; every
 * trial counts (pk: [n_trials] scratch). */
static emgss_status feature_ref(emgss__calib_ctx *c, emgss_est_cfg *out, unsigned ch, unsigned f, int irl,
                                const double *peaks, const double *ld, double *pk)
{
    double mean = 0.0;
    const size_t np = c->n_trials;
    for (size_t t = 0; t < np; t++) {
        double v = peaks[(t * c->n_ch + ch) * EMGSS_EST_NF + f];
        mean += v;
        pk[t] = v;
    }
    mean /= (double)np;
    if (f == EMGSS_EST_F_WC && c->nfe < 2) mean = mean > 0 ? mean : 1.0;
    if (!(mean > 0.0))
        return emgss__calib_fail(c, EMGSS_EINVAL, "normalisation: a channel's feature is zero in every trial", (long)ch);
    out->feat_ref[ch][f] = (emgss_real)mean;
    out->irl_lambda[ch][f][0] = mean;
    out->irl_lambda[ch][f][1] = out->irl_lambda[ch][f][2] = 0.0;
    if (irl) {
        double lam[3];
        emgss_status s2 = emgss_irl_fit(ld, pk, np, 3, lam, NULL);
        if (s2 == EMGSS_OK || s2 == EMGSS_WREDUCED) {
            /* keep psi > 0 over the loads seen; else fall back to the mean */
            int okp = 1;
            for (size_t i = 0; i < np; i++) if (!(emgss_irl_psi(lam, ld[i]) > 0.0)) okp = 0;
            if (okp) memcpy(out->irl_lambda[ch][f], lam, sizeof lam);
        }
    }
    return EMGSS_OK;
}

/* Every trial's normalised features z, MAV e and log-features lz. */
static emgss_status normalised_features(emgss__calib_ctx *c, const emgss_est_cfg *out)
{
    const size_t nz = c->nz;
    const unsigned n_ch = c->n_ch, nfe = c->nfe;
    emgss__calib_td *td = c->td;
    for (size_t t = 0; t < c->n_trials; t++)
        for (size_t k = 0; k < td[t].nf; k++)
            for (unsigned ch = 0; ch < n_ch; ch++) {
                double sc[EMGSS_EST_NF];
                const emgss_est_feat *fk = &td[t].feat[k];
                for (unsigned f = 0; f < EMGSS_EST_NF; f++)
                    sc[f] = out->irl_enabled ? emgss_irl_psi(out->irl_lambda[ch][f], td[t].load) : (double)out->feat_ref[ch][f];
                td[t].z[k * nz + ch * nfe] = emgss__calib_feat_of(fk, ch, EMGSS_EST_F_RMS) / sc[EMGSS_EST_F_RMS];
                if (nfe > 1) td[t].z[k * nz + ch * nfe + 1] = emgss__calib_feat_of(fk, ch, EMGSS_EST_F_WC) / sc[EMGSS_EST_F_WC];
                td[t].e[k * n_ch + ch] = emgss__calib_feat_of(fk, ch, EMGSS_EST_F_MAV) / sc[EMGSS_EST_F_MAV];
            }
    for (size_t t = 0; t < c->n_trials; t++) {
        td[t].lz = emgss__calib_malloc(td[t].nf * nz, sizeof *td[t].lz);
        if (!td[t].lz) return emgss__calib_fail(c, EMGSS_ENOMEM, "normalisation: out of memory (log-features)", (long)t);
        for (size_t i = 0; i < td[t].nf * nz; i++) td[t].lz[i] = log(td[t].z[i] > 1e-6 ? td[t].z[i] : 1e-6);
    }
    return EMGSS_OK;
}

emgss_status emgss__calib_normalise(emgss__calib_ctx *c, emgss_est_cfg *out)
{
    size_t maxnf = 0; /* sum of the trials' frames: tmp serves pooled quantiles too */
    for (size_t t = 0; t < c->n_trials; t++) maxnf += c->td[t].nf;
    c->tmp = emgss__calib_malloc(2 * maxnf + 1, sizeof *c->tmp);
    double *peaks = emgss__calib_malloc(c->n_trials * EMGSS_EST_NF * c->n_ch, sizeof *peaks);
    double *loads = emgss__calib_malloc(c->n_trials, sizeof *loads);
    double *pk = emgss__calib_malloc(c->n_trials, sizeof *pk);
    emgss_status st = EMGSS_OK;
    if (!c->tmp || !peaks || !loads || !pk) {
        st = emgss__calib_fail(c, EMGSS_ENOMEM, "normalisation: out of memory (peaks)", -1);
    } else {
        trial_peaks(c, maxnf, peaks, loads);
        int irl = c->opt.irl < 0 ? c->n_loads >= 2 : c->opt.irl;
        out->irl_enabled = (uint8_t)(irl != 0);
        c->rep->irl_used = irl != 0;
        for (unsigned ch = 0; ch < c->n_ch && st == EMGSS_OK; ch++)
            for (unsigned f = 0; f < EMGSS_EST_NF && st == EMGSS_OK; f++)
                st = feature_ref(c, out, ch, f, irl, peaks, loads, pk);
    }
    free(pk);
    free(peaks);
    free(loads);
    return st == EMGSS_OK ? normalised_features(c, out) : st;
}
