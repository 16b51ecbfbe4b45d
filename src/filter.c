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

/* One section over the n_ch channels of one frame, in place on y. The pointers are restrict
 * parameters (GCC honours restrict on parameters, not on block-scope pointers): y is reached
 * only through y, the state (a separate caller buffer) only through s1 and s2, so the channel
 * loop vectorises without run-time overlap checks. Per channel the operations are
 * scipy.signal.sosfilt's, in its order: y = b0 x + s1; s1 = (b1 x - a1 y) + s2; s2 = b2 x - a2 y. */
static void sec_frame(const emgss_real *c, emgss_real *restrict y, emgss_real *restrict s1,
                      emgss_real *restrict s2, size_t n_ch)
{
    const emgss_real b0 = c[0], b1 = c[1], b2 = c[2], a1 = c[4], a2 = c[5];
    for (size_t ch = 0; ch < n_ch; ch++) {
        const emgss_real xv = y[ch];
        const emgss_real yv = b0 * xv + s1[ch];
        s1[ch] = b1 * xv - a1 * yv + s2[ch];
        s2[ch] = b2 * xv - a2 * yv;
        y[ch] = yv;
    }
}

/* State layout (private): section-major with the channels contiguous: s1 and s2 of section k,
 * channel ch at state[2k n_ch + ch] and state[(2k + 1) n_ch + ch]. */
void emgss_sos_process(emgss_sos *f, const emgss_real *in, emgss_real *out, size_t n_frames)
{
    EMGSS_ASSERT(f && f->state && f->coef);
    EMGSS_ASSERT(n_frames == 0 || (in && out));
    const size_t n_ch = f->n_ch, n_sec = f->n_sec;
    /* Frame by frame, section by section, channels innermost (independent and contiguous:
     * SIMD across channels). Each section sees the same sample sequence per channel as in
     * scipy's sample-major loop, so a double build reproduces scipy bit for bit and the result
     * does not depend on how the stream is split into blocks. The frame is first copied to
     * out (in == out allowed: then nothing is copied) and filtered there in place. */
    for (size_t t = 0; t < n_frames; t++) {
        emgss_real *y = out + t * n_ch;
        const emgss_real *x = in + t * n_ch;
        if (x != y)
            for (size_t ch = 0; ch < n_ch; ch++) y[ch] = x[ch];
        for (size_t k = 0; k < n_sec; k++) {
            emgss_real *s1 = f->state + 2u * k * n_ch;
            sec_frame(f->coef + 6u * k, y, s1, s1 + n_ch, n_ch);
        }
    }
}

void emgss_sos_set_steady(emgss_sos *f, const emgss_real *zi, const emgss_real *x0)
{
    EMGSS_ASSERT(f && f->state && zi && x0);
    for (size_t ch = 0; ch < f->n_ch; ch++)
        for (size_t i = 0; i < 2u * f->n_sec; i++) f->state[i * f->n_ch + ch] = zi[i] * x0[ch];
}

void emgss_sos_copy_state(emgss_sos *dst, const emgss_sos *src)
{
    EMGSS_ASSERT(dst && src && dst->n_sec == src->n_sec && dst->n_ch == src->n_ch);
    const size_t len = EMGSS_SOS_STATE_LEN(src->n_sec, src->n_ch);
    if (dst->state == src->state) return;
    for (size_t i = 0; i < len; i++) dst->state[i] = src->state[i];
}
