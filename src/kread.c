/* SPDX-License-Identifier: MIT */
/* kread.c: the kernel angle read-out over K prototypes (kread.h). */
#include "emgss/kread.h"

#include <string.h>

#include "internal/check.h"
#include "internal/math.h"
#include "internal/attr.h"

#define KREAD_FLOOR EMGSS_R(1e-6)
/* prototypes further than this (in d_k - min d) have a weight below exp(-40): left out */
#define KREAD_CUT EMGSS_R(40.0)

static emgss_status refuse(emgss_kread_error *err, emgss_status st, const char *field, int index, int entry)
{
    if (err) {
        err->field = field;
        err->index = index;
        err->entry = entry;
    }
    return st;
}

EMGSS_COLD emgss_status emgss_kread_check(const emgss_kread_cfg *c, size_t n_joints, size_t n_in,
                                          emgss_kread_error *err)
{
    (void)refuse(err, EMGSS_OK, NULL, -1, -1);
    if (!c) return refuse(err, EMGSS_EINVAL, "kread", -1, -1);
    if (!c->n_k) return EMGSS_OK;   /* off: nothing else is read */
#if EMGSS_KREAD_MAX_K < 255   /* n_k is 8 bits: at 255 every value fits */
    if (c->n_k > EMGSS_KREAD_MAX_K) return refuse(err, EMGSS_EINVAL, "kread.n_k", -1, -1);
#endif
    if (n_joints == 0 || n_joints > EMGSS_MAX_JOINTS) return refuse(err, EMGSS_EINVAL, "n_joints", -1, -1);
    if (n_in == 0) return refuse(err, EMGSS_EINVAL, "n_ch", -1, -1);
    if (c->n_lags == 0 || (size_t)c->n_lags * n_in > EMGSS_KREAD_MAX_DIM)
        return refuse(err, EMGSS_EINVAL, "kread.n_lags", -1, -1);
    const size_t dim = (size_t)c->n_lags * n_in;
    for (size_t i = 0; i < dim; i++)
        if (!(c->wt[i] >= 0) || !emgss_isfinite(c->wt[i])) return refuse(err, EMGSS_ENUMERIC, "kread.wt", -1, (int)i);
    for (size_t k = 0; k < c->n_k; k++) {
        if (!emgss_isfinite(c->b[k])) return refuse(err, EMGSS_ENUMERIC, "kread.b", (int)k, -1);
        for (size_t i = 0; i < dim; i++)
            if (!emgss_isfinite(c->c[k][i])) return refuse(err, EMGSS_ENUMERIC, "kread.c", (int)k, (int)i);
        for (size_t j = 0; j < n_joints; j++)
            if (!emgss_isfinite(c->y[k][j])) return refuse(err, EMGSS_ENUMERIC, "kread.y", (int)k, (int)j);
    }
    return EMGSS_OK;
}

size_t emgss_kread_buf_len(const emgss_kread_cfg *cfg, size_t n_in)
{
    return cfg ? EMGSS_KREAD_BUF_LEN(cfg->n_k, cfg->n_lags, cfg->lag_step, n_in) : 0u;
}

EMGSS_COLD emgss_status emgss_kread_init(emgss_kread *k, const emgss_kread_cfg *cfg, size_t n_joints, size_t n_in,
                                         int pad, emgss_real *buf, size_t buf_len)
{
    if (!k) return EMGSS_EINVAL;
    emgss_status st = emgss_kread_check(cfg, n_joints, n_in, NULL);
    if (st != EMGSS_OK) return st;
    const size_t need = emgss_kread_buf_len(cfg, n_in);
    if (need > 0 && (!buf || buf_len < need)) return EMGSS_ESIZE;
    memset(k, 0, sizeof *k);
    k->cfg = cfg;
    k->n_in = n_in;
    k->n_joints = (uint8_t)n_joints;
    k->pad = (uint8_t)(pad != 0);
    k->span = EMGSS_KREAD_SPAN(cfg->n_k, cfg->n_lags, cfg->lag_step);
    k->step = cfg->lag_step ? cfg->lag_step : 1u;
    k->ring = need ? buf : NULL;
    emgss_kread_reset(k);
    return EMGSS_OK;
}

EMGSS_COLD void emgss_kread_reset(emgss_kread *k)
{
    EMGSS_ASSERT(k != NULL);
    if (k->ring) memset(k->ring, 0, k->span * k->n_in * sizeof *k->ring);
    k->pos = k->filled = k->clean = 0;
}

void emgss_kread_push(emgss_kread *k, const emgss_real *feat, int clean)
{
    EMGSS_ASSERT(k != NULL && feat != NULL);
    if (!k->span) return;
    const size_t nf = k->n_in;
    emgss_real *row = k->ring + k->pos * nf;
    for (size_t i = 0; i < nf; i++) row[i] = emgss_log(feat[i] > KREAD_FLOOR ? feat[i] : KREAD_FLOOR);
    if (k->filled == 0 && k->pad) {
        /* power-on: the first frame stands for every earlier one, counted clean */
        for (size_t s = 0; s < k->span; s++)
            if (s != k->pos) memcpy(k->ring + s * nf, row, nf * sizeof *row);
        k->clean = k->span - 1u;
    }
    if (k->filled < k->span) k->filled++;
    k->pos = k->pos + 1u < k->span ? k->pos + 1u : 0u;
    if (!clean) k->clean = 0;
    else if (k->clean < k->span) k->clean++;
}

/* d_k of prototype p for the history ending at the newest frame (slot newest). */
static emgss_real proto_dist(const emgss_kread *k, size_t p, size_t newest)
{
    const emgss_kread_cfg *c = k->cfg;
    const size_t nf = k->n_in;
    emgss_real d = EMGSS_R(0.0);
    size_t slot = newest;
    for (size_t l = 0; l < c->n_lags; l++) {
        const emgss_real *x = k->ring + slot * nf, *ck = c->c[p] + l * nf, *w = c->wt + l * nf;
        for (size_t i = 0; i < nf; i++) {
            const emgss_real e = x[i] - ck[i];
            d += w[i] * e * e;
        }
        slot = slot >= k->step ? slot - k->step : slot + k->span - k->step;
    }
    return d - c->b[p];
}

unsigned emgss_kread_read(const emgss_kread *k, emgss_real *th)
{
    EMGSS_ASSERT(k != NULL && th != NULL);
    if (!k->span || k->filled == 0) return 0;
    const int real = k->filled >= k->span;
    if (!real && !k->pad) return 0;
    const emgss_kread_cfg *c = k->cfg;
    const size_t newest = k->pos ? k->pos - 1u : k->span - 1u;
    emgss_real d[EMGSS_KREAD_K_LEN] = {0}, dmin = EMGSS_R(0.0); /* = {0}: gcc -Os at capacity 0 */
    for (size_t p = 0; p < c->n_k; p++) {
        d[p] = proto_dist(k, p, newest);
        if (p == 0 || d[p] < dmin) dmin = d[p];
    }
    emgss_real den = EMGSS_R(0.0), num[EMGSS_MAX_JOINTS] = {0};
    for (size_t p = 0; p < c->n_k; p++) {
        const emgss_real e = d[p] - dmin;
        if (!(e <= KREAD_CUT)) continue;
        const emgss_real w = emgss_exp(-e);
        den += w;
        for (size_t j = 0; j < k->n_joints; j++) num[j] += w * c->y[p][j];
    }
    if (!(den > 0)) return 0;   /* every distance NaN (absurd features) */
    for (size_t j = 0; j < k->n_joints; j++) {
        th[j] = num[j] / den;
        if (!emgss_isfinite(th[j])) return 0;
    }
    unsigned bits = EMGSS_KREAD_COMPUTED;
    if (real) bits |= EMGSS_KREAD_VALID;
    if (k->clean >= k->span) bits |= EMGSS_KREAD_FUSE;
    return bits;
}
