/* SPDX-License-Identifier: MIT */
/* ridge.c: the learned angle and velocity read-outs over a history of log-features (ridge.h). */
#include "emgss/ridge.h"

#include <string.h>

#include "internal/check.h"
#include "internal/math.h"
#include "internal/attr.h"

#define RIDGE_FLOOR EMGSS_R(1e-6)

static emgss_status refuse(emgss_ridge_error *err, emgss_status st, const char *field, int index, int entry)
{
    if (err) {
        err->field = field;
        err->index = index;
        err->entry = entry;
    }
    return st;
}

/* The first non-finite entry of w[0..len-1], or -1. */
static int first_nonfinite(const emgss_real *w, size_t len)
{
    for (size_t i = 0; i < len; i++)
        if (!emgss_isfinite(w[i])) return (int)i;
    return -1;
}

EMGSS_COLD emgss_status emgss_ridge_check(const emgss_ridge_cfg *c, size_t n_joints, size_t n_in,
                                          emgss_ridge_error *err)
{
    (void)refuse(err, EMGSS_OK, NULL, -1, -1);
    if (!c) return refuse(err, EMGSS_EINVAL, "ridge", -1, -1);
    if (n_joints == 0 || n_joints > EMGSS_RIDGE_MAX_JOINTS) return refuse(err, EMGSS_EINVAL, "n_joints", -1, -1);
    if (n_in == 0) return refuse(err, EMGSS_EINVAL, "n_ch", -1, -1);
    if ((size_t)c->n_lags * n_in > EMGSS_RIDGE_MAX) return refuse(err, EMGSS_EINVAL, "ridge.n_lags", -1, -1);
    if (c->vel > 1) return refuse(err, EMGSS_EINVAL, "ridge.vel", -1, -1);
    if (c->pad > 1) return refuse(err, EMGSS_EINVAL, "ridge.pad", -1, -1);
    if (!(c->gate >= 0)) return refuse(err, EMGSS_EINVAL, "ridge.gate", -1, -1);
    if (c->n_quad > c->n_lags || (size_t)c->n_quad * n_in > EMGSS_RIDGE_QMAX)
        return refuse(err, EMGSS_EINVAL, "ridge.n_quad", -1, -1);
    if (!c->n_lags) return EMGSS_OK;   /* off: the weights are not read */
    const size_t nw = 1u + (size_t)c->n_lags * n_in, nq = (size_t)c->n_quad * n_in;
    for (size_t j = 0; j < n_joints; j++) {
        int e = first_nonfinite(c->w[j], nw);
        if (e >= 0) return refuse(err, EMGSS_ENUMERIC, "ridge.w", (int)j, e);
        if (c->vel && (e = first_nonfinite(c->wv[j], nw)) >= 0)
            return refuse(err, EMGSS_ENUMERIC, "ridge.wv", (int)j, e);
        if ((e = first_nonfinite(c->wq[j], nq)) >= 0) return refuse(err, EMGSS_ENUMERIC, "ridge.wq", (int)j, e);
    }
    return EMGSS_OK;
}

size_t emgss_ridge_buf_len(const emgss_ridge_cfg *cfg, size_t n_in)
{
    return cfg ? EMGSS_RIDGE_BUF_LEN(cfg->n_lags, cfg->lag_step, n_in) : 0u;
}

EMGSS_COLD emgss_status emgss_ridge_init(emgss_ridge *r, const emgss_ridge_cfg *cfg, size_t n_joints,
                                         size_t n_in, emgss_real *buf, size_t buf_len)
{
    if (!r) return EMGSS_EINVAL;
    emgss_status st = emgss_ridge_check(cfg, n_joints, n_in, NULL);
    if (st != EMGSS_OK) return st;
    const size_t need = emgss_ridge_buf_len(cfg, n_in);
    if (need > 0 && (!buf || buf_len < need)) return EMGSS_ESIZE;
    memset(r, 0, sizeof *r);
    r->cfg = cfg;
    r->n_in = n_in;
    r->n_joints = (uint8_t)n_joints;
    r->span = EMGSS_RIDGE_SPAN(cfg->n_lags, cfg->lag_step);
    r->hist = need ? buf : NULL;
    emgss_ridge_reset(r);
    return EMGSS_OK;
}

EMGSS_COLD void emgss_ridge_reset(emgss_ridge *r)
{
    EMGSS_ASSERT(r != NULL);
    if (r->hist) memset(r->hist, 0, r->span * r->n_in * sizeof *r->hist);
    r->pos = r->filled = r->clean = r->newest = 0;
}

/* pad: the first frame after init or reset fills every other slot of the history with its
 * log-features (once: span copies) and counts the history as clean but for this frame, so
 * the read-outs run from this frame. */
EMGSS_COLD static void pad_history(emgss_ridge *r, const emgss_real *row)
{
    for (size_t s = 0; s < r->span; s++)
        if (s != r->pos) memcpy(r->hist + s * r->n_in, row, r->n_in * sizeof *row);
    r->clean = r->span - 1u;
}

void emgss_ridge_push(emgss_ridge *r, const emgss_real *feat, int clean)
{
    EMGSS_ASSERT(r != NULL && feat != NULL);
    if (!r->span) return;
    const size_t nf = r->n_in;
    emgss_real *row = r->hist + r->pos * nf;
    for (size_t i = 0; i < nf; i++) row[i] = emgss_log(feat[i] > RIDGE_FLOOR ? feat[i] : RIDGE_FLOOR);
    if (r->filled == 0 && r->cfg->pad) pad_history(r, row);
    if (r->filled < r->span) r->filled++;
    r->newest = r->pos;
    r->pos = (r->pos + 1u) % r->span;
    if (!clean) r->clean = 0;
    else if (r->clean < r->span) r->clean++;
}

/* One read-out: w[0] + sum over lags and features of w[1 + l nf + i] hist(l)[i]. */
static emgss_real ridge_dot(const emgss_ridge *r, const emgss_real *w, size_t step)
{
    const size_t nf = r->n_in;
    emgss_real acc = w[0];
    for (size_t l = 0; l < r->cfg->n_lags; l++) {
        size_t slot = (r->newest + r->span - l * step) % r->span;
        const emgss_real *h = r->hist + slot * nf, *wl = w + 1 + l * nf;
        for (size_t i = 0; i < nf; i++) acc += wl[i] * h[i];
    }
    return acc;
}

/* The quadratic part of an angle read-out: sum of wq[l nf + i] hist(l)[i]^2 over the n_quad
 * most recent lags. */
static emgss_real ridge_quad(const emgss_ridge *r, const emgss_real *wq, size_t step)
{
    const size_t nf = r->n_in;
    emgss_real acc = EMGSS_R(0.0);
    for (size_t l = 0; l < r->cfg->n_quad; l++) {
        size_t slot = (r->newest + r->span - l * step) % r->span;
        const emgss_real *h = r->hist + slot * nf, *wl = wq + l * nf;
        for (size_t i = 0; i < nf; i++) acc += wl[i] * h[i] * h[i];
    }
    return acc;
}

unsigned emgss_ridge_read(const emgss_ridge *r, emgss_real *th, emgss_real *vel)
{
    EMGSS_ASSERT(r != NULL && th != NULL && vel != NULL);
    const emgss_ridge_cfg *c = r->cfg;
    if (!r->span || r->filled == 0) return 0;
    const int real = r->filled >= r->span;
    if (!real && !c->pad) return 0;
    const size_t step = c->lag_step ? c->lag_step : 1u;
    for (unsigned j = 0; j < r->n_joints; j++) {
        th[j] = ridge_dot(r, c->w[j], step);
        if (c->n_quad) th[j] += ridge_quad(r, c->wq[j], step);
        vel[j] = c->vel ? ridge_dot(r, c->wv[j], step) : EMGSS_R(0.0);
    }
    /* a read-out that is not finite (absurd features) is not usable (fuzz finding F3) */
    for (unsigned j = 0; j < r->n_joints; j++)
        if (!emgss_isfinite(th[j]) || !emgss_isfinite(vel[j])) return 0;
    unsigned bits = EMGSS_RIDGE_COMPUTED;
    if (real) bits |= EMGSS_RIDGE_VALID;
    if (r->clean >= r->span) bits |= EMGSS_RIDGE_FUSE;
    return bits;
}

int emgss_ridge_valid(const emgss_ridge *r)
{
    EMGSS_ASSERT(r != NULL);
    return r->span > 0 && r->filled >= r->span;
}
