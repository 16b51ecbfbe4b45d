/* SPDX-License-Identifier: MIT */
/* filter.c: streaming SOS cascade (transposed direct form II) over interleaved channels. */
#include "emgss/filter.h"

#include "internal/check.h"
#include "internal/math.h"

/* Jury's test for 1 + a1 z^-1 + a2 z^-2: both roots strictly inside the unit circle iff
 * |a2| < 1 and |a1| < 1 + a2. Written with negated comparisons so that NaN fails. */
static int sec_stable(emgss_real a1, emgss_real a2)
{
    return (emgss_fabs(a2) < EMGSS_R(1.0)) && (emgss_fabs(a1) < EMGSS_R(1.0) + a2);
}

emgss_status emgss_sos_init(emgss_sos *f, const emgss_sos_cfg *cfg, emgss_real *state, size_t state_len)
{
    if (!f || !cfg || !cfg->coef) return EMGSS_EINVAL;
    if (cfg->n_sec == 0 || cfg->n_sec > EMGSS_SOS_MAX_SEC || cfg->n_ch == 0) return EMGSS_EINVAL;
    for (size_t i = 0; i < EMGSS_SOS_COEF_LEN(cfg->n_sec); i++)
        if (!emgss_isfinite(cfg->coef[i])) return EMGSS_EINVAL;
    for (size_t k = 0; k < cfg->n_sec; k++)
        if (cfg->coef[6 * k + 3] != EMGSS_R(1.0)) return EMGSS_EINVAL;
    if (!state || state_len < EMGSS_SOS_STATE_LEN(cfg->n_sec, cfg->n_ch)) return EMGSS_ESIZE;
    for (size_t k = 0; k < cfg->n_sec; k++)
        if (!sec_stable(cfg->coef[6 * k + 4], cfg->coef[6 * k + 5])) return EMGSS_EUNSTABLE;
    f->coef = cfg->coef;
    f->state = state;
    f->n_sec = cfg->n_sec;
    f->n_ch = cfg->n_ch;
    emgss_sos_reset(f);
    return EMGSS_OK;
}

void emgss_sos_reset(emgss_sos *f)
{
    EMGSS_ASSERT(f && f->state);
    const size_t len = EMGSS_SOS_STATE_LEN(f->n_sec, f->n_ch);
    for (size_t i = 0; i < len; i++) f->state[i] = EMGSS_R(0.0);
}

void emgss_sos_process(emgss_sos *f, const emgss_real *in, emgss_real *out, size_t n_frames)
{
    EMGSS_ASSERT(f && f->state && f->coef);
    EMGSS_ASSERT(n_frames == 0 || (in && out));
    const size_t n_ch = f->n_ch, n_sec = f->n_sec;
    const emgss_real *coef = f->coef;
    for (size_t t = 0; t < n_frames; t++) {
        for (size_t ch = 0; ch < n_ch; ch++) {
            emgss_real *s = f->state + 2u * ch * n_sec;
            emgss_real v = in[t * n_ch + ch];
            /* Sample by sample through the sections, in scipy.signal.sosfilt's exact order of
             * operations (y = b0 x + s1; s1 = (b1 x - a1 y) + s2; s2 = b2 x - a2 y), so a
             * double build reproduces scipy bit for bit for the same coefficients and the
             * result does not depend on how the stream is split into blocks. */
            for (size_t k = 0; k < n_sec; k++) {
                const emgss_real *c = coef + 6u * k;
                const emgss_real x = v;
                const emgss_real y = c[0] * x + s[0];
                s[0] = c[1] * x - c[4] * y + s[1];
                s[1] = c[2] * x - c[5] * y;
                v = y;
                s += 2;
            }
            out[t * n_ch + ch] = v;
        }
    }
}

void emgss_sos_set_steady(emgss_sos *f, const emgss_real *zi, const emgss_real *x0)
{
    EMGSS_ASSERT(f && f->state && zi && x0);
    for (size_t ch = 0; ch < f->n_ch; ch++) {
        emgss_real *s = f->state + 2u * ch * f->n_sec;
        for (size_t i = 0; i < 2u * f->n_sec; i++) s[i] = zi[i] * x0[ch];
    }
}

void emgss_sos_copy_state(emgss_sos *dst, const emgss_sos *src)
{
    EMGSS_ASSERT(dst && src && dst->n_sec == src->n_sec && dst->n_ch == src->n_ch);
    const size_t len = EMGSS_SOS_STATE_LEN(src->n_sec, src->n_ch);
    if (dst->state == src->state) return;
    for (size_t i = 0; i < len; i++) dst->state[i] = src->state[i];
}
