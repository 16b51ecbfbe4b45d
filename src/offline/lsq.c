/* SPDX-License-Identifier: MIT */
/* lsq.c: normal-equation least squares with equilibration and a ridge (see lsq.h). */
#include "lsq.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int emgss__lsq_init(emgss_lsq *a, size_t p)
{
    memset(a, 0, sizeof *a);
    if (p == 0 || p > EMGSS_LSQ_MAX_P) return -1;
    a->p = p;
    a->xtx = calloc(p * p, sizeof *a->xtx);
    a->xty = calloc(p, sizeof *a->xty);
    if (!a->xtx || !a->xty) { emgss__lsq_free(a); return -1; }
    return 0;
}

void emgss__lsq_free(emgss_lsq *a)
{
    free(a->xtx);
    free(a->xty);
    memset(a, 0, sizeof *a);
}

void emgss__lsq_clear(emgss_lsq *a)
{
    memset(a->xtx, 0, a->p * a->p * sizeof *a->xtx);
    memset(a->xty, 0, a->p * sizeof *a->xty);
    a->yty = 0.0;
    a->n = 0;
}

void emgss__lsq_add(emgss_lsq *a, const double *row, double y, double weight)
{
    const size_t p = a->p;
    for (size_t i = 0; i < p; i++) {
        double wi = weight * row[i];
        if (wi == 0.0) continue;
        double *r = a->xtx + i * p;
        for (size_t j = 0; j <= i; j++) r[j] += wi * row[j];
        a->xty[i] += wi * y;
    }
    a->yty += weight * y * y;
    a->n++;
}

int emgss__lsq_solve(const emgss_lsq *a, double lambda, double *w, double *rss)
{
    const size_t p = a->p;
    double *A = malloc(p * p * sizeof *A), *b = malloc(p * sizeof *b), *sc = malloc(p * sizeof *sc);
    int rc = 0;
    if (!A || !b || !sc) { rc = -1; goto out; }
    /* equilibrate: scale column i by 1/sqrt(XtX_ii) so the ridge acts evenly */
    double mean_diag = 0.0;
    size_t live = 0;
    for (size_t i = 0; i < p; i++) {
        double d = a->xtx[i * p + i];
        sc[i] = d > 0.0 ? 1.0 / sqrt(d) : 0.0;
        if (d > 0.0) live++;
    }
    for (size_t i = 0; i < p; i++)
        for (size_t j = 0; j <= i; j++) {
            double v = a->xtx[i * p + j] * sc[i] * sc[j];
            A[i * p + j] = A[j * p + i] = v;
        }
    for (size_t i = 0; i < p; i++) {
        mean_diag += sc[i] > 0.0 ? 1.0 : 0.0;
        b[i] = a->xty[i] * sc[i];
    }
    mean_diag = live ? mean_diag / (double)live : 1.0;
    for (size_t i = 0; i < p; i++) A[i * p + i] = sc[i] > 0.0 ? A[i * p + i] + lambda * mean_diag + 1e-12 : 1.0;
    /* Cholesky A = L L^T in place (lower) */
    for (size_t j = 0; j < p; j++) {
        double d = A[j * p + j];
        for (size_t k = 0; k < j; k++) d -= A[j * p + k] * A[j * p + k];
        if (!(d > 0.0)) { rc = -1; goto out; }
        d = sqrt(d);
        A[j * p + j] = d;
        for (size_t i = j + 1; i < p; i++) {
            double s = A[i * p + j];
            for (size_t k = 0; k < j; k++) s -= A[i * p + k] * A[j * p + k];
            A[i * p + j] = s / d;
        }
    }
    for (size_t i = 0; i < p; i++) {
        double s = b[i];
        for (size_t k = 0; k < i; k++) s -= A[i * p + k] * b[k];
        b[i] = s / A[i * p + i];
    }
    for (size_t ii = p; ii-- > 0;) {
        double s = b[ii];
        for (size_t k = ii + 1; k < p; k++) s -= A[k * p + ii] * b[k];
        b[ii] = s / A[ii * p + ii];
    }
    for (size_t i = 0; i < p; i++) w[i] = b[i] * sc[i];
    if (rss) {
        /* rss = yty - 2 w.xty + w' XtX w */
        double r = a->yty;
        for (size_t i = 0; i < p; i++) {
            r -= 2.0 * w[i] * a->xty[i];
            double s = 0.0;
            for (size_t j = 0; j < p; j++) s += (j <= i ? a->xtx[i * p + j] : a->xtx[j * p + i]) * w[j];
            r += w[i] * s;
        }
        *rss = r > 0.0 ? r : 0.0;
    }
out:
    free(A);
    free(b);
    free(sc);
    return rc;
}
