/* SPDX-License-Identifier: MIT */
/* mlp.c: the BPNN and NARX-MLP baselines: one tanh hidden layer, Adam, early stopping, DAgger (baselines.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "baselines_internal.h"

#define VAL_SHARE 5u    /* the last 1/5 of each sequence's rows validate (early stopping) */
#define VAL_MIN_ROWS 50u /* ... when it has at least this many rows */
#define VAL_GUARD 25u   /* frames beyond the row's history left out before the validation rows */

/* Offsets of the weights in m->w. */
typedef struct mlp_lay {
    size_t b1, w2, b2, n;
} mlp_lay;

static mlp_lay layout(const emgss_bl_model *m)
{
    const size_t H = m->cfg.n_hidden;
    mlp_lay l;
    l.b1 = H * m->n_in;
    l.w2 = l.b1 + H;
    l.b2 = l.w2 + (size_t)m->n_y * H;
    l.n = l.b2 + m->n_y;
    return l;
}

void emgss__bl_mlp_eval(const emgss_bl_model *m, const double *w, const double *row, double *hid, double *out)
{
    const mlp_lay l = layout(m);
    const unsigned H = m->cfg.n_hidden;
    for (unsigned u = 0; u < H; u++) {
        const double *wu = w + (size_t)u * m->n_in;
        double a = w[l.b1 + u];
        for (unsigned i = 0; i < m->n_in; i++) a += wu[i] * row[i];
        hid[u] = tanh(a);
    }
    for (unsigned j = 0; j < m->n_y; j++) {
        double o = w[l.b2 + j];
        for (unsigned u = 0; u < H; u++) o += w[l.w2 + (size_t)j * H + u] * hid[u];
        out[j] = o;
    }
}

void emgss__bl_narx_run(const emgss_bl_model *m, const double *w, const emgss_bl_seq *s, size_t lo, size_t hi,
                        const double *y0s, double *pred, double *hist)
{
    const size_t nw = (size_t)m->cfg.n_lags * m->n_x;
    const unsigned ny = m->n_y;
    double row[EMGSS_BL_MAX_IN], hid[EMGSS_BL_MAX_HIDDEN];
    for (size_t k = lo; k < hi; k++) {
        double *p = pred + (k - lo) * ny, *h = hist + (k - lo) * ny;
        const double *prev = k > lo ? h - ny : y0s;
        if (!emgss__bl_window(m, s, k, row)) {
            for (unsigned j = 0; j < ny; j++) { p[j] = (double)NAN; h[j] = prev[j]; }
            continue;
        }
        emgss__bl_feedback(m, hist, lo, k, lo, y0s, row + nw);
        emgss__bl_mlp_eval(m, w, row, hid, p);
        for (unsigned j = 0; j < ny; j++) h[j] = isfinite(p[j]) ? p[j] : prev[j];
    }
}

/* Everything one training shares. */
typedef struct mlp_ctx {
    emgss_bl_model *m;
    const emgss_bl_seq *seq;
    size_t n_seq;
    emgss__bl_rows *r;
    mlp_lay l;
    uint8_t *role;          /* [n rows] 0 train, 1 validate, 2 unused */
    size_t *train, n_train, n_val;
    double *g, *m1, *m2, *best; /* [n_w] gradient, Adam moments, best weights */
    double *pred, *hist;    /* [max nf * n_y] NARX runs */
    emgss__bl_rng rng;
} mlp_ctx;

/* Training and validation rows (rows are in sequence, frame order). */
static void split_rows(mlp_ctx *x)
{
    const emgss__bl_rows *r = x->r;
    const emgss_bl_model *m = x->m;
    const size_t gap = m->span + (size_t)m->cfg.n_fb * m->cfg.fb_step + VAL_GUARD;
    x->n_train = x->n_val = 0;
    for (size_t a = 0; a < r->n;) {
        size_t b = a;
        while (b < r->n && r->seq[b] == r->seq[a]) b++;
        const size_t ns = b - a, nv = ns >= VAL_MIN_ROWS ? ns / VAL_SHARE : 0;
        const size_t f0 = nv ? r->frame[b - nv] : (size_t)-1;
        for (size_t i = a; i < b; i++) {
            if (i >= b - nv) x->role[i] = 1;
            else x->role[i] = (uint8_t)(nv && r->frame[i] + gap >= f0 ? 2 : 0);
        }
        a = b;
    }
    for (size_t i = 0; i < r->n; i++) x->n_val += x->role[i] == 1;
    if (x->n_val < 10) for (size_t i = 0; i < r->n; i++) x->role[i] = 0;   /* too few: no early stopping */
    if (x->n_val < 10) x->n_val = 0;
    for (size_t i = 0; i < r->n; i++) if (x->role[i] == 0) x->train[x->n_train++] = i;
}

/* Validation error: BPNN on the rows, NARX closed loop over each sequence's validation
 * frames from the prior (as at test time). */
static double val_error(mlp_ctx *x, const double *w)
{
    const emgss_bl_model *m = x->m;
    const emgss__bl_rows *r = x->r;
    const unsigned ny = m->n_y;
    double e = 0.0, hid[EMGSS_BL_MAX_HIDDEN], o[EMGSS_BL_MAX_Y];
    const double zero[EMGSS_BL_MAX_Y] = {0};
    for (size_t a = 0; a < r->n;) {
        size_t b = a;
        while (b < r->n && x->role[b] != 1) b++;
        if (b == r->n) break;
        size_t c = b;
        while (c < r->n && r->seq[c] == r->seq[b] && x->role[c] == 1) c++;
        if (m->cfg.kind == EMGSS_BL_NARX) {
            const size_t lo = r->frame[b], hi = r->frame[c - 1] + 1;
            emgss__bl_narx_run(m, w, &x->seq[r->seq[b]], lo, hi, zero, x->pred, x->hist);
            for (size_t i = b; i < c; i++)
                for (unsigned j = 0; j < ny; j++) {
                    double d = x->pred[(r->frame[i] - lo) * ny + j] - r->Y[i * ny + j];
                    e += isfinite(d) ? d * d : 1e6;
                }
        } else {
            for (size_t i = b; i < c; i++) {
                emgss__bl_mlp_eval(m, w, r->X + i * m->n_in, hid, o);
                for (unsigned j = 0; j < ny; j++) e += (o[j] - r->Y[i * ny + j]) * (o[j] - r->Y[i * ny + j]);
            }
        }
        a = c;
    }
    return e;
}

/* Back-propagation of the squared error of rows idx[0..n) into x->g (mean over the rows). */
static void gradient(mlp_ctx *x, const double *w, const size_t *idx, size_t n)
{
    const emgss_bl_model *m = x->m;
    const unsigned H = m->cfg.n_hidden, ny = m->n_y, ni = m->n_in;
    const mlp_lay l = x->l;
    double hid[EMGSS_BL_MAX_HIDDEN], o[EMGSS_BL_MAX_Y], dh[EMGSS_BL_MAX_HIDDEN];
    memset(x->g, 0, l.n * sizeof *x->g);
    for (size_t t = 0; t < n; t++) {
        const double *row = x->r->X + idx[t] * ni, *y = x->r->Y + idx[t] * ny;
        emgss__bl_mlp_eval(m, w, row, hid, o);
        for (unsigned u = 0; u < H; u++) dh[u] = 0.0;
        for (unsigned j = 0; j < ny; j++) {
            const double e = o[j] - y[j];   /* d(e^2 / 2) / d o_j */
            x->g[l.b2 + j] += e;
            for (unsigned u = 0; u < H; u++) {
                x->g[l.w2 + (size_t)j * H + u] += e * hid[u];
                dh[u] += w[l.w2 + (size_t)j * H + u] * e;
            }
        }
        for (unsigned u = 0; u < H; u++) {
            const double d = dh[u] * (1.0 - hid[u] * hid[u]);   /* tanh' = 1 - tanh^2 */
            double *gu = x->g + (size_t)u * ni;
            x->g[l.b1 + u] += d;
            for (unsigned i = 0; i < ni; i++) gu[i] += d * row[i];
        }
    }
    for (size_t i = 0; i < l.n; i++) x->g[i] /= (double)n;
}

/* One Adam step (Kingma & Ba 2015; beta1 0.9, beta2 0.999), weight decay on W1 and W2. */
static void adam_step(mlp_ctx *x, double *w, unsigned long t)
{
    const double b1 = 0.9, b2 = 0.999, lr = x->m->cfg.lr, l2 = x->m->cfg.l2;
    const double c1 = 1.0 - pow(b1, (double)t), c2 = 1.0 - pow(b2, (double)t);
    for (size_t i = 0; i < x->l.n; i++) {
        const int is_w = i < x->l.b1 || (i >= x->l.w2 && i < x->l.b2);
        const double g = x->g[i] + (is_w ? l2 * w[i] : 0.0);
        x->m1[i] = b1 * x->m1[i] + (1.0 - b1) * g;
        x->m2[i] = b2 * x->m2[i] + (1.0 - b2) * g * g;
        w[i] -= lr * (x->m1[i] / c1) / (sqrt(x->m2[i] / c2) + 1e-8);
    }
}

/* One training stage from w: up to max_epochs epochs of shuffled mini-batches, early
 * stopping on the validation error (patience), w left at the best epoch (or the start). */
static void train_stage(mlp_ctx *x, double *w)
{
    const emgss_bl_cfg *c = &x->m->cfg;
    memset(x->m1, 0, x->l.n * sizeof *x->m1);
    memset(x->m2, 0, x->l.n * sizeof *x->m2);
    double best = x->n_val ? val_error(x, w) : (double)INFINITY;
    memcpy(x->best, w, x->l.n * sizeof *w);
    unsigned since = 0;
    unsigned long t = 0;
    for (unsigned ep = 0; ep < c->max_epochs; ep++) {
        for (size_t i = x->n_train; i > 1; i--) {   /* Fisher-Yates */
            size_t j = emgss__bl_below(&x->rng, i), tmp = x->train[i - 1];
            x->train[i - 1] = x->train[j];
            x->train[j] = tmp;
        }
        for (size_t a = 0; a < x->n_train; a += c->batch) {
            size_t n = x->n_train - a < c->batch ? x->n_train - a : c->batch;
            gradient(x, w, x->train + a, n);
            adam_step(x, w, ++t);
        }
        x->m->epochs++;
        if (!x->n_val) continue;
        double e = val_error(x, w);
        if (e < best) {
            best = e;
            since = 0;
            memcpy(x->best, w, x->l.n * sizeof *w);
        } else if (++since >= c->patience) {
            break;
        }
    }
    if (x->n_val) memcpy(w, x->best, x->l.n * sizeof *w);
}

/* Glorot-uniform weights, zero biases. */
static void init_weights(mlp_ctx *x, double *w)
{
    const emgss_bl_model *m = x->m;
    const double a1 = sqrt(6.0 / (double)(m->n_in + m->cfg.n_hidden)), a2 = sqrt(6.0 / (double)(m->cfg.n_hidden + m->n_y));
    memset(w, 0, x->l.n * sizeof *w);
    for (size_t i = 0; i < x->l.b1; i++) w[i] = a1 * (2.0 * emgss__bl_uniform(&x->rng) - 1.0);
    for (size_t i = x->l.w2; i < x->l.b2; i++) w[i] = a2 * (2.0 * emgss__bl_uniform(&x->rng) - 1.0);
}

/* DAgger round: every row's feedback columns from the network's own closed-loop run over its
 * run of finite-target frames (from the prior 0 at the run's start). */
static void dagger_rows(mlp_ctx *x, const double *w)
{
    const emgss_bl_model *m = x->m;
    emgss__bl_rows *r = x->r;
    const size_t nw = (size_t)m->cfg.n_lags * m->n_x;
    const double zero[EMGSS_BL_MAX_Y] = {0};
    for (size_t a = 0; a < r->n;) {
        size_t b = a;
        while (b < r->n && r->seq[b] == r->seq[a] && r->seg0[b] == r->seg0[a]) b++;
        const size_t lo = r->seg0[a], hi = r->frame[b - 1] + 1;
        emgss__bl_narx_run(m, w, &x->seq[r->seq[a]], lo, hi, zero, x->pred, x->hist);
        for (size_t i = a; i < b; i++) emgss__bl_feedback(m, x->hist, lo, r->frame[i], lo, zero, r->X + i * m->n_in + nw);
        a = b;
    }
}

emgss_status emgss__bl_mlp_fit(emgss_bl_model *m, const emgss_bl_seq *seq, size_t n_seq, emgss__bl_rows *r)
{
    mlp_ctx x;
    memset(&x, 0, sizeof x);
    x.m = m;
    x.seq = seq;
    x.n_seq = n_seq;
    x.r = r;
    x.l = layout(m);
    x.rng.s = m->cfg.seed;
    size_t max_nf = 1;
    for (size_t q = 0; q < n_seq; q++) if (seq[q].n_frames > max_nf) max_nf = seq[q].n_frames;
    m->n_w = x.l.n;
    m->w = malloc(x.l.n * sizeof *m->w);
    x.g = malloc(x.l.n * sizeof *x.g);
    x.m1 = malloc(x.l.n * sizeof *x.m1);
    x.m2 = malloc(x.l.n * sizeof *x.m2);
    x.best = malloc(x.l.n * sizeof *x.best);
    x.role = malloc(r->n);
    x.train = malloc(r->n * sizeof *x.train);
    x.pred = malloc(max_nf * m->n_y * sizeof *x.pred);
    x.hist = malloc(max_nf * m->n_y * sizeof *x.hist);
    emgss_status st = EMGSS_ENOMEM;
    if (m->w && x.g && x.m1 && x.m2 && x.best && x.role && x.train && x.pred && x.hist) {
        split_rows(&x);
        m->n_rows = x.n_train;
        st = x.n_train >= 20 ? EMGSS_OK : EMGSS_ENUMERIC;
    }
    if (st == EMGSS_OK) {
        init_weights(&x, m->w);
        train_stage(&x, m->w);
        for (unsigned d = 0; m->cfg.kind == EMGSS_BL_NARX && d < m->cfg.n_dagger; d++) {
            dagger_rows(&x, m->w);
            train_stage(&x, m->w);
        }
        for (size_t i = 0; i < x.l.n; i++) if (!isfinite(m->w[i])) st = EMGSS_ENUMERIC;
    }
    free(x.g); free(x.m1); free(x.m2); free(x.best); free(x.role); free(x.train); free(x.pred); free(x.hist);
    return st;
}
