/* SPDX-License-Identifier: MIT */
/* calib_meas.c: calibration steps 5 and 7: eq. 18 and R, Q, the initial state and limits (calib_internal.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "calib_internal.h"

/* Eq. 18 regressor of channel dc at frame k of trial t; returns its length (6 or 12). */
static size_t meas_row(const emgss_dyn_channel *dc, const emgss__calib_td *t, size_t k, unsigned nj, double *row)
{
    const unsigned two = dc->n_joints == 2;
    const unsigned ja = dc->joint[0], jb = two ? dc->joint[1] : 0;
    if (two) emgss_dyn_meas_regressor2(t->thd[k * nj + ja], t->th[k * nj + ja], t->thd[k * nj + jb], t->th[k * nj + jb], row);
    else emgss_dyn_meas_regressor(t->thd[k * nj + ja], t->th[k * nj + ja], row);
    return two ? 12u : 6u;
}

/* 1: frame k of trial t is a training frame of CV fold f: usable and neither in quarter f nor
 * within span frames of it (the read-outs' blocked-CV rule, calib_ridge.c); f < 0: usable. */
static int meas_use(const emgss__calib_td *t, size_t k, int f, size_t span)
{
    if (!t->use[k]) return 0;
    if (f < 0) return 1;
    const size_t lo = (size_t)f * t->nf / 4u, hi = ((size_t)f + 1u) * t->nf / 4u;
    return !(k + span >= lo && k < hi + span);
}

/* Eq. 18 of every channel and feature by least squares over the training frames of fold f
 * (f < 0: all usable frames; then the report's R^2 too, and a failure is named):
 * cw[ch nfe + f][12] and out->channels. */
static emgss_status fit_eq18(emgss__calib_ctx *c, emgss_est_cfg *out, emgss_lsq *ma, double (*cw)[12], int fold,
                             size_t span)
{
    const unsigned nj = c->nj, nfe = c->nfe;
    const size_t nz = c->nz;
    for (unsigned ch = 0; ch < c->n_ch; ch++) {
        emgss_dyn_channel *dc = &out->channels[ch];
        const size_t p = dc->n_joints == 2 ? 12u : 6u;
        dc->n_feat = (uint8_t)nfe;
        for (unsigned f = 0; f < nfe; f++) {
            emgss__lsq_clear(ma, p);
            double sy = 0, syy = 0;
            size_t n = 0;
            for (size_t t = 0; t < c->n_trials; t++)
                for (size_t k = 0; k < c->td[t].nf; k++) {
                    if (!meas_use(&c->td[t], k, fold, span)) continue;
                    double row[12];
                    meas_row(dc, &c->td[t], k, nj, row);
                    double y = c->td[t].z[k * nz + ch * nfe + f];
                    emgss__lsq_add(ma, row, &y, 1.0);
                    sy += y; syy += y * y; n++;
                }
            double rss = 0;
            emgss_status st = n > p ? emgss__lsq_solve(ma, 1e-8, cw[ch * nfe + f], &rss) : EMGSS_ENUMERIC;
            if (fold >= 0 && st != EMGSS_OK) return st;
            if (st == EMGSS_ENOMEM) return emgss__calib_fail(c, st, "measurement: out of memory (solver)", (long)ch);
            if (st != EMGSS_OK)
                return emgss__calib_fail(c, EMGSS_ENUMERIC, "measurement: eq. 18 normal equations singular (channel)",
                                         (long)ch);
            for (size_t i = 0; i < 12; i++) dc->c[f][i] = i < p ? (emgss_real)cw[ch * nfe + f][i] : EMGSS_R(0.0);
            double tss = syy - sy * sy / (double)n;
            if (fold < 0) c->rep->meas_r2[ch][f] = tss > 0 ? 1.0 - rss / tss : 0.0;
        }
    }
    return EMGSS_OK;
}

/* R's eq. 18 block: the covariance of the eq. 18 residuals over the training frames of fold f
 * (meas_use; diagonal >= 1e-8), at stride emgss_est_meas_len(out); the rest of R zero.
 * @return 0 if fewer than 2 frames. */
static int residual_cov(const emgss__calib_ctx *c, emgss_est_cfg *out, const double (*cw)[12], double *res_sum,
                        double *res_cross, int fold, size_t span)
{
    const unsigned nj = c->nj, nfe = c->nfe;
    const size_t nz = c->nz, m_meas = nz;
    size_t n = 0;
    for (size_t t = 0; t < c->n_trials; t++)
        for (size_t k = 0; k < c->td[t].nf; k++) {
            if (!meas_use(&c->td[t], k, fold, span)) continue;
            double r[2 * EMGSS__CALIB_NCH] = {0};
            for (unsigned ch = 0; ch < c->n_ch; ch++) {
                double row[12];
                const size_t p = meas_row(&out->channels[ch], &c->td[t], k, nj, row);
                for (unsigned f = 0; f < nfe; f++) {
                    double zh = 0;
                    for (size_t i = 0; i < p; i++) zh += cw[ch * nfe + f][i] * row[i];
                    r[ch * nfe + f] = c->td[t].z[k * nz + ch * nfe + f] - zh;
                }
            }
            for (size_t i = 0; i < m_meas; i++) {
                res_sum[i] += r[i];
                for (size_t j2 = 0; j2 < m_meas; j2++) res_cross[i * m_meas + j2] += r[i] * r[j2];
            }
            n++;
        }
    if (n < 2) return 0;
    const size_t m = emgss_est_meas_len(out);
    memset(out->R, 0, sizeof out->R);
    for (size_t i = 0; i < m_meas; i++)
        for (size_t j2 = 0; j2 < m_meas; j2++) {
            double cov = (res_cross[i * m_meas + j2] - res_sum[i] * res_sum[j2] / (double)n) / (double)(n - 1);
            if (i == j2) cov = cov > 1e-8 ? cov : 1e-8;
            out->R[i * m + j2] = (emgss_real)cov;
        }
    return 1;
}

/* 1 when the leading m x m block of R (stride ld) is positive definite with every pivot at
 * least 1e-6 of its diagonal (a margin for the estimator's check in emgss_real); work[m m]. */
static int r_block_pd(const emgss_real *R, size_t m, size_t ld, double *work)
{
    for (size_t i = 0; i < m; i++)
        for (size_t j = 0; j <= i; j++) {
            double v = (double)R[i * ld + j];
            for (size_t k = 0; k < j; k++) v -= work[i * m + k] * work[j * m + k];
            if (i == j) {
                if (!(v >= 1e-6 * (double)R[i * ld + i]) || !(v > 0)) return 0;
                work[i * m + i] = sqrt(v);
            } else {
                work[i * m + j] = v / work[j * m + j];
            }
        }
    return 1;
}

/* R's eq. 18 block not positive definite (collinear features, e.g. two channels recording the
 * same muscle): its off-diagonal kept at 1/2, then 1/5, then 0: the diagonal (always
 * positive definite: its floor is 1e-8). Only where the check fails (docs/calibration.md 2.12). */
static emgss_status shrink_r(emgss__calib_ctx *c, emgss_est_cfg *out, double *work, int fold)
{
    static const double keep[] = {0.5, 0.2, 0.0};   /* of the original off-diagonal */
    const size_t mz = c->nz, m = emgss_est_meas_len(out);
    if (r_block_pd(out->R, mz, m, work)) return EMGSS_OK;
    for (size_t s = 0; s < sizeof keep / sizeof *keep; s++) {
        const double f = s ? keep[s] / keep[s - 1] : keep[0];
        for (size_t i = 0; i < mz; i++)
            for (size_t j = 0; j < mz; j++)
                if (i != j) out->R[i * m + j] = (emgss_real)((double)out->R[i * m + j] * f);
        if (keep[s] == 0.0 || r_block_pd(out->R, mz, m, work)) {
            if (fold < 0)
                emgss__calib_note(c, keep[s] == 0.0 ? "measurement: R not positive definite (collinear features): diagonal"
                                                : "measurement: R not positive definite (collinear features): shrunk");
            return EMGSS_OK;
        }
    }
    return emgss__calib_fail(c, EMGSS_ENUMERIC, "measurement: R not positive definite after shrinking", -1);
}

emgss_status emgss__calib_meas(emgss__calib_ctx *c, emgss_est_cfg *out)
{
    const size_t m_meas = c->nz;
    double *res_sum = emgss__calib_calloc(m_meas, sizeof *res_sum);
    double *res_cross = emgss__calib_calloc(m_meas * m_meas, sizeof *res_cross);
    double (*cw)[12] = emgss__calib_calloc(m_meas, sizeof *cw);
    emgss_lsq ma;
    memset(&ma, 0, sizeof ma);
    emgss_status st;
    if (!res_sum || !res_cross || !cw || emgss__lsq_init(&ma, 12, 1) != EMGSS_OK) {
        st = emgss__calib_fail(c, EMGSS_ENOMEM, "measurement: out of memory (eq. 18 sums)", -1);
    } else {
        st = fit_eq18(c, out, &ma, cw, -1, 0);
        if (st == EMGSS_OK && !residual_cov(c, out, (const double (*)[12])cw, res_sum, res_cross, -1, 0))
            st = emgss__calib_fail(c, EMGSS_ENUMERIC, "measurement: fewer than 2 usable frames for R", -1);
        if (st == EMGSS_OK) st = shrink_r(c, out, res_cross, -1);   /* res_cross: m_meas^2 scratch now */
    }
    if (ma.xtx) emgss__lsq_free(&ma);
    free(res_sum); free(res_cross); free(cw);
    return st;
}

void emgss__calib_noise(const emgss__calib_ctx *c, emgss_est_cfg *out)
{
    const unsigned nj = c->nj;
    const size_t n = 3u * nj;
    const double frame_s = c->frame_s;
    memset(out->Q, 0, sizeof out->Q);
    for (unsigned j = 0; j < nj; j++) {
        double sv = 0, st2 = 0;
        size_t cnt = 0;
        for (size_t t = 0; t < c->n_trials; t++) {
            const emgss__calib_td *d = &c->td[t];
            for (size_t k = 0; k + 1 < d->nf; k++) {
                if (!d->use[k] || !d->use[k + 1]) continue;
                double rv = d->thd[(k + 1) * nj + j] - d->thd[k * nj + j] - d->thdd[k * nj + j] * frame_s;
                double rt = d->th[(k + 1) * nj + j] - d->th[k * nj + j] - d->thd[k * nj + j] * frame_s;
                sv += rv * rv; st2 += rt * rt; cnt++;
            }
        }
        double qa = c->rep->dyn_rmse_rad_s2[j] * c->rep->dyn_rmse_rad_s2[j];
        double qv = cnt ? sv / (double)cnt : 1e-6, qt = cnt ? st2 / (double)cnt : 1e-8;
        out->Q[(3 * j) * n + 3 * j] = (emgss_real)(qa > 1e-6 ? qa : 1e-6);
        out->Q[(3 * j + 1) * n + 3 * j + 1] = (emgss_real)(qv > 1e-8 ? qv : 1e-8);
        out->Q[(3 * j + 2) * n + 3 * j + 2] = (emgss_real)(qt > 1e-10 ? qt : 1e-10);
    }
}

void emgss__calib_init_state(emgss__calib_ctx *c, emgss_est_cfg *out)
{
    const unsigned nj = c->nj, n_ch = c->n_ch;
    const size_t n = 3u * nj;
    const emgss__calib_td *td = c->td;
    memset(out->x0, 0, sizeof out->x0);
    memset(out->P0, 0, sizeof out->P0);
    for (unsigned j = 0; j < nj; j++) {
        double s = 0, s2 = 0, lo = (double)INFINITY, hi = -(double)INFINITY;
        size_t cnt = 0;
        for (size_t t = 0; t < c->n_trials; t++)
            for (size_t k = 0; k < td[t].nf; k++) {
                if (!td[t].use[k]) continue;
                double v = td[t].th[k * nj + j];
                s += v; s2 += v * v; cnt++;
                if (v < lo) lo = v;
                if (v > hi) hi = v;
            }
        double mean = s / (double)cnt, var = s2 / (double)cnt - mean * mean;
        out->x0[3 * j + 2] = (emgss_real)mean;
        out->P0[(3 * j) * n + 3 * j] = EMGSS_R(1.0);
        out->P0[(3 * j + 1) * n + 3 * j + 1] = EMGSS_R(0.25);
        out->P0[(3 * j + 2) * n + 3 * j + 2] = (emgss_real)(var > 1e-4 ? var : 1e-4);
        double mg = c->opt.limit_margin * (hi - lo);
        out->theta_min_rad[j] = (emgss_real)(lo - mg);
        out->theta_max_rad[j] = (emgss_real)(hi + mg);
    }
    for (unsigned ch = 0; ch < n_ch; ch++) {
        size_t cnt = 0;
        for (size_t t = 0; t < c->n_trials; t++)
            for (size_t k = 0; k < td[t].nf; k++) if (td[t].use[k]) c->tmp[cnt++] = td[t].a[k * n_ch + ch];
        double q = cnt ? emgss__calib_quantile(c->tmp, cnt, 0.05, c->tmp + cnt) : 0.0;
        out->act_rest[ch] = (emgss_real)(q < 0 ? 0 : (q > 1 ? 1 : q));
    }
}

emgss_status emgss__calib_meas_folds(emgss__calib_ctx *c, const emgss_est_cfg *out, size_t span,
                                     emgss__calib_meas_cv *mf)
{
    const size_t nz = c->nz, m = emgss_est_meas_len(out);
    emgss_est_cfg *tmp = emgss__calib_malloc(1, sizeof *tmp);
    double *res_sum = emgss__calib_calloc(nz, sizeof *res_sum);
    double *res_cross = emgss__calib_calloc(nz * nz, sizeof *res_cross);
    double (*cw)[12] = emgss__calib_calloc(nz, sizeof *cw);
    emgss_lsq ma;
    memset(&ma, 0, sizeof ma);
    emgss_status st = EMGSS_OK;
    if (!tmp || !res_sum || !res_cross || !cw || emgss__lsq_init(&ma, 12, 1) != EMGSS_OK) st = EMGSS_ENOMEM;
    for (int f = 0; f < 4 && st == EMGSS_OK; f++) {
        *tmp = *out;
        memset(res_sum, 0, nz * sizeof *res_sum);
        memset(res_cross, 0, nz * nz * sizeof *res_cross);
        emgss_status sf = fit_eq18(c, tmp, &ma, cw, f, span);
        if (sf == EMGSS_ENOMEM) { st = sf; break; }
        mf->ok[f] = (uint8_t)(sf == EMGSS_OK && residual_cov(c, tmp, (const double (*)[12])cw, res_sum, res_cross, f, span)
                              && shrink_r(c, tmp, res_cross, f) == EMGSS_OK);
        const emgss_est_cfg *src = mf->ok[f] ? tmp : out;   /* too few frames: the full fit stands in */
        for (unsigned ch = 0; ch < c->n_ch; ch++) memcpy(mf->c[f][ch], src->channels[ch].c, sizeof mf->c[f][ch]);
        for (size_t i = 0; i < nz; i++)
            for (size_t j = 0; j < nz; j++) mf->R[f][i][j] = src->R[i * m + j];
    }
    if (ma.xtx) emgss__lsq_free(&ma);
    free(tmp); free(res_sum); free(res_cross); free(cw);
    return st;
}
