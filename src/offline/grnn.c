/* SPDX-License-Identifier: MIT */
/* grnn.c: the general regression neural network baseline: kernel regression, spread by blocked CV (baselines.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "baselines_internal.h"

#define N_BLOCK 4u
#define CV_QUERIES 600u  /* CV queries at most (evenly strided over the kept rows) */
#define CV_GUARD 25u     /* frames beyond the window span left out around an inner block */
#define EXP_CUT 40.0     /* weights below exp(-40) relative to the nearest row are dropped */

static double dist2(const double *a, const double *b, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++) {
        double d = a[i] - b[i];
        s += d * d;
    }
    return s;
}

void emgss__bl_grnn_eval(const emgss_bl_model *m, const double *row, double *out)
{
    /* one pass with a running log-sum-exp shift: the largest log-weight so far is 0 */
    const double inv = 1.0 / (2.0 * m->sigma * m->sigma);
    double best = (double)INFINITY, den = 0.0, num[EMGSS_BL_MAX_Y] = {0};
    for (size_t i = 0; i < m->n_rows; i++) {
        double d = dist2(row, m->tx + i * m->n_in, m->n_in) * inv;
        if (d < best) {
            double sc = isfinite(best) ? exp(d - best) : 0.0;  /* rescale the old sums */
            den *= sc;
            for (unsigned j = 0; j < m->n_y; j++) num[j] *= sc;
            best = d;
        }
        if (d - best > EXP_CUT) continue;
        double w = exp(best - d);
        den += w;
        for (unsigned j = 0; j < m->n_y; j++) num[j] += w * m->ty[i * m->n_y + j];
    }
    for (unsigned j = 0; j < m->n_y; j++) out[j] = den > 0.0 ? num[j] / den : 0.0;
}

/* Inner block of a row: its frame's quarter of its sequence. */
static unsigned block_of(const emgss_bl_seq *seq, const emgss__bl_rows *r, size_t i)
{
    return (unsigned)(r->frame[i] * N_BLOCK / seq[r->seq[i]].n_frames);
}

/* Adds to err[g] the squared CV errors of query row i (of the kept rows) over the grid:
 * references are the kept rows outside its inner block and the block's guard. */
static int cv_query(const emgss_bl_model *m, const emgss_bl_seq *seq, const emgss__bl_rows *kept, size_t i,
                     double *dd, double *err)
{
    const size_t q = kept->seq[i], nf = seq[q].n_frames, gap = m->span + CV_GUARD;
    const unsigned b = block_of(seq, kept, i);
    const size_t lo = b * nf / N_BLOCK, hi = (b + 1) * nf / N_BLOCK;
    const size_t glo = lo > gap ? lo - gap : 0, ghi = hi + gap;
    double dmin = (double)INFINITY;
    for (size_t j = 0; j < kept->n; j++) {
        const size_t k = kept->frame[j];
        dd[j] = -1.0;
        if (kept->seq[j] == q && k >= glo && k < ghi) continue;
        dd[j] = dist2(kept->X + i * m->n_in, kept->X + j * m->n_in, m->n_in);
        if (dd[j] < dmin) dmin = dd[j];
    }
    if (!isfinite(dmin)) return 0;
    for (unsigned g = 0; g < EMGSS_BL_GRNN_N_SIGMA; g++) {
        const double s = emgss_bl_grnn_sigma[g] * sqrt((double)m->n_in), inv = 1.0 / (2.0 * s * s);
        double den = 0.0, num[EMGSS_BL_MAX_Y] = {0};
        for (size_t j = 0; j < kept->n; j++) {
            if (dd[j] < 0.0) continue;
            const double e = (dd[j] - dmin) * inv;
            if (e > EXP_CUT) continue;
            const double w = exp(-e);
            den += w;
            for (unsigned y = 0; y < m->n_y; y++) num[y] += w * kept->Y[j * m->n_y + y];
        }
        for (unsigned y = 0; y < m->n_y; y++) {
            const double e = num[y] / den - kept->Y[i * m->n_y + y];
            err[g] += e * e;
        }
    }
    return 1;
}

emgss_status emgss__bl_grnn_fit(emgss_bl_model *m, const emgss_bl_seq *seq, size_t n_seq, const emgss__bl_rows *r)
{
    (void)n_seq;
    const size_t stride = (r->n + m->cfg.max_rows - 1) / m->cfg.max_rows;
    emgss__bl_rows kept = *r;
    kept.n = 0;
    /* keep every stride-th row in place (the arrays are the caller's, compacted in front) */
    for (size_t i = 0; i < r->n; i += stride, kept.n++) {
        memmove(kept.X + kept.n * m->n_in, r->X + i * m->n_in, m->n_in * sizeof *r->X);
        memmove(kept.Y + kept.n * m->n_y, r->Y + i * m->n_y, m->n_y * sizeof *r->Y);
        kept.seq[kept.n] = r->seq[i];
        kept.frame[kept.n] = r->frame[i];
    }
    m->n_rows = kept.n;
    m->tx = malloc(kept.n * m->n_in * sizeof *m->tx);
    m->ty = malloc(kept.n * m->n_y * sizeof *m->ty);
    if (!m->tx || !m->ty) return EMGSS_ENOMEM;
    memcpy(m->tx, kept.X, kept.n * m->n_in * sizeof *m->tx);
    memcpy(m->ty, kept.Y, kept.n * m->n_y * sizeof *m->ty);
    if (m->cfg.sigma > 0.0) {
        m->sigma = m->cfg.sigma;
        return EMGSS_OK;
    }
    double err[EMGSS_BL_GRNN_N_SIGMA] = {0};
    double *dd = malloc(kept.n * sizeof *dd);
    if (!dd) return EMGSS_ENOMEM;
    const size_t qs = (kept.n + CV_QUERIES - 1) / CV_QUERIES;
    size_t n_scored = 0;
    for (size_t i = 0; i < kept.n; i += qs) n_scored += (size_t)cv_query(m, seq, &kept, i, dd, err);
    free(dd);
    unsigned best = 0;
    for (unsigned g = 1; g < EMGSS_BL_GRNN_N_SIGMA; g++) if (err[g] < err[best]) best = g;
    /* no query with references outside its block (one short block of rows): no CV */
    if (n_scored == 0 || !isfinite(err[best])) return EMGSS_ENUMERIC;
    m->sigma = emgss_bl_grnn_sigma[best] * sqrt((double)m->n_in);
    return EMGSS_OK;
}
