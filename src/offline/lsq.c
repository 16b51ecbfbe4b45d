/* SPDX-License-Identifier: MIT */
/* lsq.c: normal-equation least squares with equilibration and a ridge (see lsq.h). */
#include "lsq.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "calib_internal.h"

emgss_status emgss__lsq_init(emgss_lsq *a, size_t p, size_t n_rhs)
{
    memset(a, 0, sizeof *a);
    if (p == 0 || p > EMGSS_LSQ_MAX_P || n_rhs == 0 || n_rhs > EMGSS_LSQ_MAX_RHS) return EMGSS_EINVAL;
    a->p = p;
    a->n_rhs = n_rhs;
    a->xtx = emgss__calib_calloc(p * p, sizeof *a->xtx);
    a->xty = emgss__calib_calloc(n_rhs * p, sizeof *a->xty);
    if (!a->xtx || !a->xty) { emgss__lsq_free(a); return EMGSS_ENOMEM; }
    a->cap = p;
    return EMGSS_OK;
}

void emgss__lsq_free(emgss_lsq *a)
{
    free(a->xtx);
    free(a->xty);
    free(a->work);
    memset(a, 0, sizeof *a);
}

void emgss__lsq_clear(emgss_lsq *a, size_t p)
{
    a->p = p;
    memset(a->xtx, 0, p * p * sizeof *a->xtx);
    memset(a->xty, 0, a->n_rhs * p * sizeof *a->xty);
    memset(a->yty, 0, sizeof a->yty);
    a->n = 0;
}

void emgss__lsq_add(emgss_lsq *a, const double *row, const double *y, double weight)
{
    const size_t p = a->p;
    for (size_t i = 0; i < p; i++) {
        double wi = weight * row[i];
        if (wi == 0.0) continue;
        double *r = a->xtx + i * p;
        for (size_t j = 0; j <= i; j++) r[j] += wi * row[j];
        for (size_t k = 0; k < a->n_rhs; k++) a->xty[k * p + i] += wi * y[k];
    }
    for (size_t k = 0; k < a->n_rhs; k++) a->yty[k] += weight * y[k] * y[k];
    a->n++;
}

void emgss__lsq_train_of(const emgss_lsq *all, emgss_lsq *part, const emgss_lsq *other)
{
    const size_t p = all->p;
    for (size_t i = 0; i < p; i++)
        for (size_t j = 0; j <= i; j++)
            part->xtx[i * p + j] = all->xtx[i * p + j] - part->xtx[i * p + j] - other->xtx[i * p + j];
    for (size_t i = 0; i < all->n_rhs * p; i++) part->xty[i] = all->xty[i] - part->xty[i] - other->xty[i];
    for (size_t k = 0; k < all->n_rhs; k++) part->yty[k] = all->yty[k] - part->yty[k] - other->yty[k];
    part->n = all->n - part->n - other->n;
}

/* Equilibrate, add the ridge, factor, and solve every leading subsystem of p_sub[s] columns
 * (p_sub ascending or not; each <= p). The factor of a leading principal block is the leading
 * block of the factor (and the forward substitution's prefix is the subsystem's), so one
 * Cholesky serves all: only the back substitution is per subsystem. */
/* sum_k x[k] y[k], k < n, in four interleaved partial sums (they pipeline and vectorise; the
 * result differs from the sequential sum in the last bits) */
static double dot4(const double *x, const double *y, size_t n)
{
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    size_t k = 0;
    for (; k + 4 <= n; k += 4) {
        s0 += x[k] * y[k];
        s1 += x[k + 1] * y[k + 1];
        s2 += x[k + 2] * y[k + 2];
        s3 += x[k + 3] * y[k + 3];
    }
    for (; k < n; k++) s0 += x[k] * y[k];
    return (s0 + s2) + (s1 + s3);
}

static emgss_status solve_core(emgss_lsq *a, double lambda, size_t n_sub, const size_t *p_sub, double *w, int fast)
{
    const size_t p = a->p, nr = a->n_rhs, cap = a->cap;
    /* the scratch, once per accumulator (sized for its capacity, so every p <= cap fits) */
    if (!a->work && !(a->work = emgss__calib_malloc(cap * cap + (nr + 2u) * cap, sizeof *a->work))) return EMGSS_ENOMEM;
    double *A = a->work, *b = A + p * p, *sc = b + nr * p, *x = sc + p;
    emgss_status rc = EMGSS_OK;
    /* equilibrate: scale column i by 1/sqrt(XtX_ii) so the ridge acts evenly */
    for (size_t i = 0; i < p; i++) {
        double d = a->xtx[i * p + i];
        sc[i] = d > 0.0 ? 1.0 / sqrt(d) : 0.0;
    }
    for (size_t i = 0; i < p; i++)
        for (size_t j = 0; j <= i; j++) A[i * p + j] = a->xtx[i * p + j] * sc[i] * sc[j];
    for (size_t k = 0; k < nr; k++)
        for (size_t i = 0; i < p; i++) b[k * p + i] = a->xty[k * p + i] * sc[i];
    /* every live equilibrated diagonal is 1: the ridge adds lambda; dead columns get 1 */
    for (size_t i = 0; i < p; i++) A[i * p + i] = sc[i] > 0.0 ? A[i * p + i] + lambda + 1e-12 : 1.0;
    /* Cholesky A = L L^T in place (lower triangle); `fast`: the dot products in dot4 (the
     * ridge read-outs), else sequential (bit-for-bit the fits of the paper's model) */
    for (size_t j = 0; j < p; j++) {
        double d = A[j * p + j];
        if (fast) d -= dot4(A + j * p, A + j * p, j);
        else for (size_t k = 0; k < j; k++) d -= A[j * p + k] * A[j * p + k];
        if (!(d > 0.0)) { rc = EMGSS_ENUMERIC; goto out; }
        d = sqrt(d);
        A[j * p + j] = d;
        for (size_t i = j + 1; i < p; i++) {
            double s = A[i * p + j];
            if (fast) s -= dot4(A + i * p, A + j * p, j);
            else for (size_t k = 0; k < j; k++) s -= A[i * p + k] * A[j * p + k];
            A[i * p + j] = s / d;
        }
    }
    for (size_t k = 0; k < nr; k++) {
        double *bk = b + k * p;
        for (size_t i = 0; i < p; i++) {
            double s = bk[i];
            if (fast) s -= dot4(A + i * p, bk, i);
            else for (size_t q = 0; q < i; q++) s -= A[i * p + q] * bk[q];
            bk[i] = s / A[i * p + i];
        }
        for (size_t u = 0; u < n_sub; u++) {
            const size_t ps = p_sub[u];
            memcpy(x, bk, ps * sizeof *x);
            for (size_t ii = ps; ii-- > 0;) {
                double s = x[ii];
                for (size_t q = ii + 1; q < ps; q++) s -= A[q * p + ii] * x[q];
                x[ii] = s / A[ii * p + ii];
            }
            double *wk = w + (u * nr + k) * p;
            for (size_t i = 0; i < p; i++) wk[i] = i < ps ? x[i] * sc[i] : 0.0;
        }
    }
out:
    return rc;
}

emgss_status emgss__lsq_solve_nested(emgss_lsq *a, double lambda, size_t n_sub, const size_t *p_sub, double *w)
{
    for (size_t u = 0; u < n_sub; u++) if (p_sub[u] == 0 || p_sub[u] > a->p) return EMGSS_EINVAL;
    return solve_core(a, lambda, n_sub, p_sub, w, 1);
}

emgss_status emgss__lsq_solve(emgss_lsq *a, double lambda, double *w, double *rss)
{
    const size_t p = a->p, nr = a->n_rhs;
    emgss_status st = solve_core(a, lambda, 1, &a->p, w, 0);
    if (st != EMGSS_OK) return st;
    if (rss)
        for (size_t k = 0; k < nr; k++) {
            /* rss = yty - 2 w.xty + w' XtX w */
            double r = a->yty[k];
            const double *wk = w + k * p, *xy = a->xty + k * p;
            for (size_t i = 0; i < p; i++) {
                r -= 2.0 * wk[i] * xy[i];
                double s = 0.0;
                for (size_t j = 0; j < p; j++) s += (j <= i ? a->xtx[i * p + j] : a->xtx[j * p + i]) * wk[j];
                r += wk[i] * s;
            }
            rss[k] = r > 0.0 ? r : 0.0;
        }
    return EMGSS_OK;
}
