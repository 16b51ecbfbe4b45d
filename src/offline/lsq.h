/* SPDX-License-Identifier: MIT */
/* lsq.h: small dense least squares for calibration (double; emgss_offline internal). */
#ifndef EMGSS_OFFLINE_LSQ_H
#define EMGSS_OFFLINE_LSQ_H

#include <stddef.h>

#define EMGSS_LSQ_MAX_P 260 /* ridge sensor: 1 + EMGSS_EST_RIDGE_MAX (256) columns */

/** Normal-equation accumulator for y ~ X w with p columns (p <= EMGSS_LSQ_MAX_P). */
typedef struct emgss_lsq {
    size_t p, n;
    double *xtx;   /* p*p */
    double *xty;   /* p */
    double yty;
} emgss_lsq;

/** Allocate (malloc); returns 0 on success. */
int emgss__lsq_init(emgss_lsq *a, size_t p);
void emgss__lsq_free(emgss_lsq *a);
void emgss__lsq_clear(emgss_lsq *a);
void emgss__lsq_add(emgss_lsq *a, const double *row, double y, double weight);
/** Solve (XtX + lambda * diag(XtX) mean) w = Xty by Cholesky with column equilibration;
 *  the ridge term is lambda times the mean diagonal (scale-free). Columns never excited get
 *  w = 0. Returns 0, or -1 if the system is singular even with the ridge. If rss is not NULL
 *  it receives the residual sum of squares of the fitted w on the accumulated data. */
int emgss__lsq_solve(const emgss_lsq *a, double lambda, double *w, double *rss);

#endif
