/* SPDX-License-Identifier: MIT */
/* baselines.c: the Table IV baselines' common steps: cfg, standardisation, training rows, dispatch (baselines.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "baselines_internal.h"
#include "splitmix.h"

const double emgss_bl_grnn_sigma[EMGSS_BL_GRNN_N_SIGMA] = {0.02, 0.03, 0.05, 0.07, 0.1, 0.14, 0.2, 0.3, 0.5, 0.8};

double emgss__bl_uniform(emgss__bl_rng *r)
{
    return (double)(emgss__splitmix64(&r->s) >> 11) * (1.0 / 9007199254740992.0);
}

size_t emgss__bl_below(emgss__bl_rng *r, size_t n)
{
    size_t i = (size_t)(emgss__bl_uniform(r) * (double)n);
    return i < n ? i : n - 1;
}

void emgss_bl_cfg_default(emgss_bl_cfg *cfg, emgss_bl_kind kind)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->kind = kind;
    cfg->n_lags = 10;
    cfg->lag_step = 10;
    cfg->n_hidden = 12;
    cfg->n_fb = kind == EMGSS_BL_NARX ? 3 : 0;
    cfg->fb_step = 5;
    cfg->max_epochs = 150;
    cfg->patience = 15;
    cfg->batch = 32;
    cfg->lr = 3e-3;
    cfg->l2 = 1e-2;
    cfg->n_dagger = kind == EMGSS_BL_NARX ? 2 : 0;
    cfg->max_rows = 1500;
    cfg->sigma = 0.0;
    cfg->seed = 1;
}

void emgss_bl_free(emgss_bl_model *m)
{
    if (!m) return;
    free(m->xm); free(m->xs); free(m->tx); free(m->ty); free(m->w);
    m->xm = m->xs = m->tx = m->ty = m->w = NULL;
    m->n_rows = m->n_w = 0;
}

static int cfg_ok(const emgss_bl_cfg *c, unsigned n_x, unsigned n_y)
{
    if (c->kind != EMGSS_BL_GRNN && c->kind != EMGSS_BL_BPNN && c->kind != EMGSS_BL_NARX) return 0;
    if (n_x == 0 || n_y == 0 || n_y > EMGSS_BL_MAX_Y || c->n_lags == 0 || c->lag_step == 0) return 0;
    const unsigned fb = c->kind == EMGSS_BL_NARX ? c->n_fb : 0;
    if (c->kind == EMGSS_BL_NARX && (c->n_fb == 0 || c->n_fb > 8 || c->fb_step == 0 || c->n_dagger > 4)) return 0;
    if ((size_t)c->n_lags * n_x + (size_t)fb * n_y > EMGSS_BL_MAX_IN) return 0;
    if (c->kind == EMGSS_BL_GRNN) return c->max_rows >= 16 && c->sigma >= 0.0 && isfinite(c->sigma);
    return c->n_hidden >= 1 && c->n_hidden <= EMGSS_BL_MAX_HIDDEN && c->max_epochs >= 1 && c->batch >= 1 &&
           c->lr > 0.0 && isfinite(c->lr) && c->l2 >= 0.0 && isfinite(c->l2);
}

int emgss__bl_window(const emgss_bl_model *m, const emgss_bl_seq *s, size_t k, double *row)
{
    if (k < m->span || k >= s->n_frames) return 0;
    for (unsigned l = 0; l < m->cfg.n_lags; l++) {
        const double *x = s->x + (k - (size_t)l * m->cfg.lag_step) * m->n_x;
        for (unsigned i = 0; i < m->n_x; i++) {
            double z = (x[i] - m->xm[i]) / m->xs[i];
            if (!isfinite(z)) return 0;
            row[(size_t)l * m->n_x + i] = z;
        }
    }
    return 1;
}

void emgss__bl_feedback(const emgss_bl_model *m, const double *hist, size_t base, size_t k, size_t seg0,
                        const double *y0, double *fb)
{
    for (unsigned d = 1; d <= m->cfg.n_fb; d++) {
        const size_t back = (size_t)d * m->cfg.fb_step;
        for (unsigned j = 0; j < m->n_y; j++)
            fb[(d - 1) * m->n_y + j] = k >= seg0 + back ? hist[(k - back - base) * m->n_y + j] : y0[j];
    }
}

/* A frame whose targets are all finite. */
static int y_finite(const emgss_bl_seq *s, size_t k, unsigned n_y)
{
    for (unsigned j = 0; j < n_y; j++) if (!isfinite(s->y[k * n_y + j])) return 0;
    return 1;
}

/* Feature means and SDs over the frames that may train (use, finite); SD 1 when 0. */
static emgss_status standardise(emgss_bl_model *m, const emgss_bl_seq *seq, size_t n_seq)
{
    m->xm = calloc(m->n_x, sizeof *m->xm);
    m->xs = calloc(m->n_x, sizeof *m->xs);
    if (!m->xm || !m->xs) return EMGSS_ENOMEM;
    for (unsigned i = 0; i < m->n_x; i++) {
        double s = 0.0, s2 = 0.0;
        size_t n = 0;
        for (size_t q = 0; q < n_seq; q++)
            for (size_t k = 0; k < seq[q].n_frames; k++) {
                double v = seq[q].x[k * m->n_x + i];
                if ((seq[q].use && !seq[q].use[k]) || !isfinite(v)) continue;
                s += v;
                n++;
            }
        m->xm[i] = n ? s / (double)n : 0.0;
        for (size_t q = 0; q < n_seq; q++)
            for (size_t k = 0; k < seq[q].n_frames; k++) {
                double v = seq[q].x[k * m->n_x + i] - m->xm[i];
                if ((seq[q].use && !seq[q].use[k]) || !isfinite(v)) continue;
                s2 += v * v;
            }
        double sd = n > 1 ? sqrt(s2 / (double)(n - 1)) : 0.0;
        m->xs[i] = sd > 1e-12 ? sd : 1.0;
    }
    return EMGSS_OK;
}

static void free_rows(emgss__bl_rows *r)
{
    free(r->seq); free(r->frame); free(r->seg0); free(r->X); free(r->Y);
    memset(r, 0, sizeof *r);
}

/* Frame k's row of a pass (r->X == NULL: count only); the target standardisation is done
 * by the caller once the rows are known. */
static int put_row(const emgss_bl_model *m, const emgss_bl_seq *s, size_t q, size_t k, size_t seg0,
                   emgss__bl_rows *r)
{
    double row[EMGSS_BL_MAX_IN];
    if ((s->use && !s->use[k]) || !y_finite(s, k, m->n_y) || !emgss__bl_window(m, s, k, row)) return 0;
    if (r->X) {
        const size_t i = r->n, nw = (size_t)m->cfg.n_lags * m->n_x;
        memcpy(r->X + i * m->n_in, row, nw * sizeof *row);
        for (unsigned j = 0; j < m->n_y; j++) r->Y[i * m->n_y + j] = s->y[k * m->n_y + j];
        r->seq[i] = q;
        r->frame[i] = k;
        r->seg0[i] = seg0;
    }
    r->n++;
    return 1;
}

/* Every training row (two passes: count, fill), then the targets standardised and, for
 * NARX, the teacher-forced feedback columns (the measured targets, the prior 0 before the
 * run's start). */
static emgss_status build_rows(emgss_bl_model *m, const emgss_bl_seq *seq, size_t n_seq, emgss__bl_rows *r)
{
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1) {
            const size_t n = r->n ? r->n : 1;
            r->seq = malloc(n * sizeof *r->seq);
            r->frame = malloc(n * sizeof *r->frame);
            r->seg0 = malloc(n * sizeof *r->seg0);
            r->X = malloc(n * m->n_in * sizeof *r->X);
            r->Y = malloc(n * m->n_y * sizeof *r->Y);
            if (!r->seq || !r->frame || !r->seg0 || !r->X || !r->Y) return EMGSS_ENOMEM;
        }
        r->n = 0;
        for (size_t q = 0; q < n_seq; q++) {
            size_t seg0 = 0;
            for (size_t k = 0; k < seq[q].n_frames; k++) {
                if (!y_finite(&seq[q], k, m->n_y)) { seg0 = k + 1; continue; }
                (void)put_row(m, &seq[q], q, k, seg0, r);
            }
        }
    }
    if (r->n < 20) return EMGSS_ENUMERIC;
    for (unsigned j = 0; j < m->n_y; j++) {
        double s = 0.0, s2 = 0.0;
        for (size_t i = 0; i < r->n; i++) s += r->Y[i * m->n_y + j];
        m->ym[j] = s / (double)r->n;
        for (size_t i = 0; i < r->n; i++) s2 += (r->Y[i * m->n_y + j] - m->ym[j]) * (r->Y[i * m->n_y + j] - m->ym[j]);
        double sd = sqrt(s2 / (double)(r->n - 1));
        m->ys[j] = sd > 1e-12 ? sd : 1.0;
        for (size_t i = 0; i < r->n; i++) r->Y[i * m->n_y + j] = (r->Y[i * m->n_y + j] - m->ym[j]) / m->ys[j];
    }
    if (m->cfg.kind != EMGSS_BL_NARX) return EMGSS_OK;
    const size_t nw = (size_t)m->cfg.n_lags * m->n_x;
    const double zero[EMGSS_BL_MAX_Y] = {0};
    for (size_t i = 0; i < r->n; i++) {
        const emgss_bl_seq *s = &seq[r->seq[i]];
        double hist[8 * EMGSS_BL_MAX_Y] = {0};
        /* the measured targets of the delays, standardised, gathered into a short history */
        for (unsigned d = 1; d <= m->cfg.n_fb; d++) {
            const size_t back = (size_t)d * m->cfg.fb_step, k = r->frame[i];
            for (unsigned j = 0; j < m->n_y; j++)
                hist[(d - 1) * m->n_y + j] = k >= r->seg0[i] + back ? (s->y[(k - back) * m->n_y + j] - m->ym[j]) / m->ys[j] : zero[j];
        }
        memcpy(r->X + i * m->n_in + nw, hist, (size_t)m->cfg.n_fb * m->n_y * sizeof *hist);
    }
    return EMGSS_OK;
}

emgss_status emgss_bl_fit(const emgss_bl_cfg *cfg, const emgss_bl_seq *seq, size_t n_seq, unsigned n_x,
                          unsigned n_y, emgss_bl_model *m)
{
    if (!m) return EMGSS_EINVAL;
    memset(m, 0, sizeof *m);
    if (!cfg || !seq || n_seq == 0 || !cfg_ok(cfg, n_x, n_y)) return EMGSS_EINVAL;
    for (size_t q = 0; q < n_seq; q++) if (!seq[q].x || !seq[q].y) return EMGSS_EINVAL;
    m->cfg = *cfg;
    if (cfg->kind != EMGSS_BL_NARX) m->cfg.n_fb = 0;
    m->n_x = n_x;
    m->n_y = n_y;
    m->n_in = cfg->n_lags * n_x + m->cfg.n_fb * n_y;
    m->span = (size_t)(cfg->n_lags - 1) * cfg->lag_step;
    emgss__bl_rows r;
    memset(&r, 0, sizeof r);
    emgss_status st = standardise(m, seq, n_seq);
    if (st == EMGSS_OK) st = build_rows(m, seq, n_seq, &r);
    if (st == EMGSS_OK)
        st = cfg->kind == EMGSS_BL_GRNN ? emgss__bl_grnn_fit(m, seq, n_seq, &r) : emgss__bl_mlp_fit(m, seq, n_seq, &r);
    free_rows(&r);
    if (st != EMGSS_OK) emgss_bl_free(m);
    return st;
}

emgss_status emgss_bl_predict(const emgss_bl_model *m, const emgss_bl_seq *s, size_t lo, size_t hi,
                              const double *y0, double *out)
{
    if (!m || !s || !s->x || !out || lo > hi || hi > s->n_frames || (!m->w && !m->tx)) return EMGSS_EINVAL;
    const unsigned ny = m->n_y;
    if (m->cfg.kind == EMGSS_BL_NARX) {
        const size_t n = hi - lo;
        double y0s[EMGSS_BL_MAX_Y] = {0};
        for (unsigned j = 0; j < ny; j++) y0s[j] = y0 && isfinite(y0[j]) ? (y0[j] - m->ym[j]) / m->ys[j] : 0.0;
        double *hist = malloc((n ? n : 1) * ny * sizeof *hist);
        if (!hist) return EMGSS_ENOMEM;
        emgss__bl_narx_run(m, m->w, s, lo, hi, y0s, out, hist);
        free(hist);
        for (size_t i = 0; i < n * ny; i++) out[i] = out[i] * m->ys[i % ny] + m->ym[i % ny];
        return EMGSS_OK;
    }
    double row[EMGSS_BL_MAX_IN], hid[EMGSS_BL_MAX_HIDDEN], o[EMGSS_BL_MAX_Y];
    for (size_t k = lo; k < hi; k++) {
        double *dst = out + (k - lo) * ny;
        if (!emgss__bl_window(m, s, k, row)) {
            for (unsigned j = 0; j < ny; j++) dst[j] = (double)NAN;
            continue;
        }
        if (m->cfg.kind == EMGSS_BL_GRNN) emgss__bl_grnn_eval(m, row, o);
        else emgss__bl_mlp_eval(m, m->w, row, hid, o);
        for (unsigned j = 0; j < ny; j++) dst[j] = o[j] * m->ys[j] + m->ym[j];
    }
    return EMGSS_OK;
}
