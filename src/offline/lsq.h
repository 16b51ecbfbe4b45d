/* SPDX-License-Identifier: MIT */
/* lsq.h: small dense least squares for calibration (double; emgss_offline internal). */
#ifndef EMGSS_OFFLINE_LSQ_H
#define EMGSS_OFFLINE_LSQ_H

#include <stddef.h>

#include "emgss/types.h"

#define EMGSS_LSQ_MAX_P 516 /* ridge sensor: 1 + EMGSS_EST_RIDGE_MAX (256) + EMGSS_EST_RIDGE_QMAX (128) columns */
#define EMGSS_LSQ_MAX_RHS 4

/** Normal-equation accumulator for Y ~ X W with p columns and n_rhs right-hand sides that
 *  share X (e.g. one ridge read-out per joint). */
typedef struct emgss_lsq {
    size_t p, n, n_rhs;
    size_t cap;    /* allocated columns */
    double *xtx;   /* p*p, lower triangle accumulated */
    double *xty;   /* n_rhs*p */
    double yty[EMGSS_LSQ_MAX_RHS];
    double *work;  /* the solver's scratch (cap*cap + (n_rhs + 2) cap), allocated by the first solve */
} emgss_lsq;

/** Allocate (emgss__calib_calloc) for up to p columns and n_rhs right-hand sides.
 *  @return EMGSS_OK; EMGSS_EINVAL (p = 0 or > EMGSS_LSQ_MAX_P, n_rhs = 0 or > EMGSS_LSQ_MAX_RHS);
 *          EMGSS_ENOMEM (a is then zeroed). */
emgss_status emgss__lsq_init(emgss_lsq *a, size_t p, size_t n_rhs);
void emgss__lsq_free(emgss_lsq *a);
/** Zero the sums; p may be lowered (<= the allocated p) for a smaller problem. */
void emgss__lsq_clear(emgss_lsq *a, size_t p);
/** Add one row x[p] with targets y[n_rhs] and a weight. */
void emgss__lsq_add(emgss_lsq *a, const double *row, const double *y, double weight);
/** In place: part <- all - part - other (the sums of the rows in all but in neither part nor
 *  other; all three with the same p and n_rhs), for cross-validation folds. */
void emgss__lsq_train_of(const emgss_lsq *all, emgss_lsq *part, const emgss_lsq *other);
/** Solve (XtX + lambda mean-diag I) W = XtY after column equilibration (the ridge is
 *  scale-free); columns never excited get 0. w is [n_rhs][p]; rss (may be NULL) [n_rhs] gets
 *  the residual sums of squares on the accumulated data.
 *  @return EMGSS_OK; EMGSS_ENUMERIC (not positive definite: singular); EMGSS_ENOMEM. */
emgss_status emgss__lsq_solve(emgss_lsq *a, double lambda, double *w, double *rss);
/** The same solve for the n_sub leading subsystems of p_sub[u] columns (1 <= p_sub[u] <= p):
 *  the models that use only the first p_sub[u] columns, at the cost of one factorisation
 *  (computed with interleaved partial sums: faster, not bit-identical to emgss__lsq_solve).
 *  w is [n_sub][n_rhs][p], zero beyond p_sub[u].
 *  @return EMGSS_OK; EMGSS_EINVAL (a p_sub[u] = 0 or > p); EMGSS_ENUMERIC (singular); EMGSS_ENOMEM. */
emgss_status emgss__lsq_solve_nested(emgss_lsq *a, double lambda, size_t n_sub, const size_t *p_sub, double *w);

#endif
