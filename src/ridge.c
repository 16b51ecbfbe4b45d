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

size_t emgss_ridge_buf_len(const emgss_ridge_cfg *cfg, size_t n_joints, size_t n_in)
{
    return cfg ? EMGSS_RIDGE_BUF_LEN(cfg->n_lags, cfg->lag_step, cfg->vel ? 1u : 0u, n_joints, n_in) : 0u;
}

EMGSS_COLD emgss_status emgss_ridge_init(emgss_ridge *r, const emgss_ridge_cfg *cfg, size_t n_joints,
                                         size_t n_in, emgss_real *buf, size_t buf_len)
{
    if (!r) return EMGSS_EINVAL;
    emgss_status st = emgss_ridge_check(cfg, n_joints, n_in, NULL);
    if (st != EMGSS_OK) return st;
    const size_t need = emgss_ridge_buf_len(cfg, n_joints, n_in);
    if (need > 0 && (!buf || buf_len < need)) return EMGSS_ESIZE;
    memset(r, 0, sizeof *r);
    r->cfg = cfg;
    r->n_in = n_in;
    r->n_joints = (uint8_t)n_joints;
    r->n_out = (uint8_t)(n_joints * (cfg->vel ? 2u : 1u));
    r->span = EMGSS_RIDGE_SPAN(cfg->n_lags, cfg->lag_step);
    r->step = cfg->lag_step ? cfg->lag_step : 1u;
    r->lf = need ? buf : NULL;
    r->acc = need ? buf + n_in : NULL;
    emgss_ridge_reset(r);
    return EMGSS_OK;
}

/* Start the accumulators of one output frame (slot): the biases w[j][0] (angles), wv[j][0]
 * (velocities). */
static void start_slot(const emgss_ridge *r, size_t slot)
{
    emgss_real *a = r->acc + slot * r->n_out;
    for (unsigned j = 0; j < r->n_joints; j++) {
        a[j] = r->cfg->w[j][0];
        if (r->cfg->vel) a[r->n_joints + j] = r->cfg->wv[j][0];
    }
}

EMGSS_COLD void emgss_ridge_reset(emgss_ridge *r)
{
    EMGSS_ASSERT(r != NULL);
    if (r->acc) {
        memset(r->lf, 0, r->n_in * sizeof *r->lf);
        for (size_t s = 0; s < r->span; s++) start_slot(r, s);
    }
    r->pos = r->filled = r->clean = r->newest = 0;
}

/* Joint j's terms of lag l from the log-features h = r->lf: *th = w_l . h (+ wq_l . h^2 when
 * l < n_quad), *v = wv_l . h (when vel), each sum in feature order with its own accumulator.
 * wl, ql, vl: the lag's weights (ql read only when l < n_quad, vl only when vel). */
static inline void lag_sum(const emgss_real *restrict h, size_t nf, const emgss_real *restrict wl,
                                 const emgss_real *restrict ql, const emgss_real *restrict vl,
                                 int quad, int vel, emgss_real *th, emgss_real *v)
{
    emgss_real a = EMGSS_R(0.0), q = EMGSS_R(0.0), s = EMGSS_R(0.0);
    if (quad && vel) {   /* the default read-out: the three sums in one pass */
        for (size_t i = 0; i < nf; i++) {
            const emgss_real x = h[i];
            a += wl[i] * x;
            q += ql[i] * x * x;
            s += vl[i] * x;
        }
    } else {
        for (size_t i = 0; i < nf; i++) a += wl[i] * h[i];
        if (quad)
            for (size_t i = 0; i < nf; i++) q += ql[i] * h[i] * h[i];
        if (vel)
            for (size_t i = 0; i < nf; i++) s += vl[i] * h[i];
    }
    *th = quad ? a + q : a;
    *v = s;
}

/* The contributions of the log-features lf (r->lf) at lag l to each output (angles, then
 * velocities): c[o] += w_l . lf (+ wq_l . lf^2 for the n_quad most recent lags). */
static void lag_terms(const emgss_ridge *r, size_t l, emgss_real *c)
{
    const emgss_ridge_cfg *cf = r->cfg;
    const size_t nf = r->n_in, nj = r->n_joints;
    for (size_t j = 0; j < nj; j++) {
        emgss_real th, v;
        const int quad = l < cf->n_quad;   /* wq holds n_quad lags only: no pointer past them */
        lag_sum(r->lf, nf, cf->w[j] + 1 + l * nf, quad ? cf->wq[j] + l * nf : NULL,
                cf->wv[j] + 1 + l * nf, quad, cf->vel, &th, &v);
        c[j] += th;
        if (cf->vel) c[nj + j] += v;
    }
}

/* Every lag's terms of the newest frame straight into the accumulators of its output (slot
 * pos + l step): lag_terms for l = 0..n_lags-1, joint by joint (each accumulator gets one
 * addition per frame, so the order of joints and lags changes no sum); a joint's weights are
 * contiguous over the lags, walked with pointers. */
static void push_terms(const emgss_ridge *r, size_t pos)
{
    const emgss_ridge_cfg *cf = r->cfg;
    const size_t nf = r->n_in, nj = r->n_joints, span = r->span, step = r->step, no = r->n_out;
    const size_t nl = cf->n_lags, nq = cf->n_quad;
    const int vel = cf->vel;
    for (size_t j = 0; j < nj; j++) {
        const emgss_real *wl = cf->w[j] + 1, *ql = cf->wq[j], *vl = cf->wv[j] + 1;
        emgss_real *acc = r->acc;
        /* ql stops at the end of the n_quad lags wq holds (no pointer past them) */
        for (size_t l = 0, slot = pos; l < nl; l++, wl += nf, ql += l <= nq ? nf : 0u, vl += nf) {
            emgss_real th, v;
            lag_sum(r->lf, nf, wl, ql, vl, l < nq, vel, &th, &v);
            acc[slot * no + j] += th;
            if (vel) acc[slot * no + nj + j] += v;
            slot += step;
            if (slot >= span) slot -= span;
        }
    }
}

/* Add c[0..n_out-1] to the accumulators of slot. */
static void add_to_slot(const emgss_ridge *r, size_t slot, const emgss_real *c)
{
    emgss_real *a = r->acc + slot * r->n_out;
    for (unsigned o = 0; o < r->n_out; o++) a[o] += c[o];
}

/* The transposed (direct-form II-transposed FIR) read-out: the output of frame t is
 *     y(t) = bias + sum_l c_l(lf(t - l step)),
 * a sum over lags of a function of one frame, so each new frame s adds c_l(lf(s)) to the
 * accumulators of output s + l step (slot (pos + l step) mod span) instead of keeping span
 * frames of features: span x n_out partial sums, the same multiply-adds. The output
 * s + span - 1 gets its first term (lag n_lags - 1) from frame s: its slot, the one of output
 * s - 1 (read), restarts at the bias. pad: frame s is also every earlier frame, so its lag-l
 * term goes to the outputs s .. s + l step - 1 too (once, at the first frame). */
void emgss_ridge_push(emgss_ridge *r, const emgss_real *feat, int clean)
{
    EMGSS_ASSERT(r != NULL && feat != NULL);
    if (!r->span) return;
    const size_t nf = r->n_in, span = r->span, pos = r->pos;
    for (size_t i = 0; i < nf; i++) r->lf[i] = emgss_log(feat[i] > RIDGE_FLOOR ? feat[i] : RIDGE_FLOOR);
    const int pad = r->filled == 0 && r->cfg->pad;
    start_slot(r, (pos + span - 1u) % span);
    if (!pad) {
        push_terms(r, pos);
    } else {
        /* pad: each lag's terms also stand for the frames before this one (into c, then to
         * the outputs s .. s + l step) */
        emgss_real c[2 * EMGSS_RIDGE_MAX_JOINTS];
        for (size_t l = 0; l < r->cfg->n_lags; l++) {
            memset(c, 0, sizeof c);
            lag_terms(r, l, c);
            for (size_t d = 0; d <= l * r->step; d++) add_to_slot(r, (pos + d) % span, c);
        }
    }
    /* pad: the history counts as clean but for this frame, so the read-outs run from it */
    if (pad) r->clean = span - 1u;
    if (r->filled < span) r->filled++;
    r->newest = pos;
    r->pos = pos + 1u < span ? pos + 1u : 0u;
    if (!clean) r->clean = 0;
    else if (r->clean < span) r->clean++;
}

unsigned emgss_ridge_read(const emgss_ridge *r, emgss_real *th, emgss_real *vel)
{
    EMGSS_ASSERT(r != NULL && th != NULL && vel != NULL);
    if (!r->span || r->filled == 0) return 0;
    const int real = r->filled >= r->span;
    if (!real && !r->cfg->pad) return 0;
    const emgss_real *a = r->acc + r->newest * r->n_out;
    for (unsigned j = 0; j < r->n_joints; j++) {
        th[j] = a[j];
        vel[j] = r->cfg->vel ? a[r->n_joints + j] : EMGSS_R(0.0);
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
