/* SPDX-License-Identifier: MIT */
/* offline/irl.c: the IRL object (psi per feature, eq. 23 by division) and the lambda fit (emgss_offline). */
#include <math.h>
#include "emgss/irl.h"
#include "internal/check.h"

emgss_status emgss_irl_init(emgss_irl *irl, const emgss_irl_cfg *cfg)
{
    if (irl == NULL || cfg == NULL || cfg->lambda == NULL) return EMGSS_EINVAL;
    if (cfg->n_feat < 1 || cfg->n_feat > EMGSS_IRL_MAX_FEAT) return EMGSS_EINVAL;
    if (!isfinite(cfg->load_kg)) return EMGSS_ENUMERIC;
    if (!(cfg->load_kg >= 0.0)) return EMGSS_EINVAL;
    emgss_real psi[EMGSS_IRL_MAX_FEAT];
    for (size_t f = 0; f < cfg->n_feat; f++) {
        /* the core's one validation of a psi (irl.c) */
        emgss_status st = emgss_irl_scale(cfg->lambda + 3 * f, cfg->load_kg, NULL);
        if (st != EMGSS_OK) return st;
        psi[f] = (emgss_real)emgss_irl_psi(cfg->lambda + 3 * f, cfg->load_kg);
    }
    irl->n_feat = cfg->n_feat;
    for (size_t f = 0; f < cfg->n_feat; f++) irl->psi[f] = psi[f];
    for (size_t f = cfg->n_feat; f < EMGSS_IRL_MAX_FEAT; f++) irl->psi[f] = EMGSS_R(1.0);
    return EMGSS_OK;
}

void emgss_irl_process(const emgss_irl *irl, const emgss_real *in, emgss_real *out, size_t n_frames)
{
    EMGSS_ASSERT(irl != NULL && ((in != NULL && out != NULL) || n_frames == 0));
    const size_t nf = irl->n_feat;
    /* A division, not a multiplication by a stored 1/psi, so that RMS^n is the correctly
     * rounded RMS/psi of eq. 23. */
    for (size_t k = 0; k < n_frames; k++)
        for (size_t f = 0; f < nf; f++) out[k * nf + f] = in[k * nf + f] / irl->psi[f];
}

/* Fold row (x[0..k-1], y) into the upper-triangular R (k x k, row-major, stride 3) and
 * qty = Q^T y with Givens rotations: the streaming QR of the least-squares problem. */
static void givens_add(double R[3][3], double qty[3], size_t k, double x[3], double y)
{
    for (size_t i = 0; i < k; i++) {
        if (x[i] == 0.0) continue;
        const double r = hypot(R[i][i], x[i]);
        const double c = R[i][i] / r, s = x[i] / r;
        R[i][i] = r;
        x[i] = 0.0;
        for (size_t j = i + 1; j < k; j++) {
            const double rij = R[i][j];
            R[i][j] = c * rij + s * x[j];
            x[j] = -s * rij + c * x[j];
        }
        const double q = qty[i];
        qty[i] = c * q + s * y;
        y = -s * q + c * y;
    }
}

emgss_status emgss_irl_fit(const double *load, const double *peak, size_t n, size_t n_coef,
                           double lambda[EMGSS_IRL_NCOEF], size_t *n_used)
{
    if (load == NULL || peak == NULL || lambda == NULL || n == 0) return EMGSS_EINVAL;
    if (n_coef < 1 || n_coef > EMGSS_IRL_NCOEF) return EMGSS_EINVAL;
    double mmax = 0.0, sum = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(load[i]) || !isfinite(peak[i]) || !(load[i] >= 0.0)) return EMGSS_EINVAL;
        if (load[i] > mmax) mmax = load[i];
        sum += load[i];
    }
    /* Count distinct loads, up to 3 (all that matters), in O(n). */
    const double tol = 1e-9 * (mmax > 1.0 ? mmax : 1.0);
    double v[3];
    size_t d = 1;
    v[0] = load[0];
    for (size_t i = 1; i < n && d < 3; i++) {
        int is_new = 1;
        for (size_t k = 0; k < d; k++)
            if (fabs(load[i] - v[k]) <= tol) is_new = 0;
        if (is_new) v[d++] = load[i];
    }
    const size_t k = n_coef < d ? n_coef : d;

    /* Centre and scale: t = (m - mu)/sc in [-1, 1], so the columns 1, t, t^2 are O(1) and
     * well conditioned whatever the unit or offset of the loads. */
    const double mu = sum / (double)n;
    double sc = 0.0;
    for (size_t i = 0; i < n; i++) {
        const double a = fabs(load[i] - mu);
        if (a > sc) sc = a;
    }
    if (!(sc > 0.0)) sc = 1.0; /* one distinct load (k == 1): t is unused */

    double R[3][3] = {{0.0}}, qty[3] = {0.0, 0.0, 0.0};
    for (size_t i = 0; i < n; i++) {
        const double t = (load[i] - mu) / sc;
        double x[3] = {1.0, t, t * t};
        givens_add(R, qty, k, x, peak[i]);
    }
    /* Back substitution R c = qty. With k <= d distinct points the k columns are a
     * Vandermonde basis of full rank, so the diagonal is nonzero in exact arithmetic. */
    double c[3] = {0.0, 0.0, 0.0};
    for (size_t ii = k; ii-- > 0;) {
        double acc = qty[ii];
        for (size_t j = ii + 1; j < k; j++) acc -= R[ii][j] * c[j];
        if (R[ii][ii] == 0.0) return EMGSS_EINVAL; /* unreachable for valid data */
        c[ii] = acc / R[ii][ii];
    }
    /* psi = c0 + c1 t + c2 t^2 with t = (m - mu)/sc, expanded in m. */
    double l0, l1, l2;
    if (k == 1) {
        l0 = c[0];
        l1 = l2 = 0.0;
    } else {
        const double a1 = c[1] / sc, a2 = c[2] / (sc * sc);
        l2 = a2;
        l1 = a1 - 2.0 * a2 * mu;
        l0 = c[0] - a1 * mu + a2 * mu * mu;
    }
    lambda[0] = l0;
    lambda[1] = l1;
    lambda[2] = l2;
    if (n_used != NULL) *n_used = k;
    return k < n_coef ? EMGSS_WREDUCED : EMGSS_OK;
}
