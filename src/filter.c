/* SPDX-License-Identifier: MIT */
/* filter.c: streaming SOS cascade (transposed direct form II) over interleaved channels. */
#include "emgss/filter.h"

#include "internal/check.h"
#include "internal/math.h"
#include "internal/attr.h"

/* Jury's test for 1 + a1 z^-1 + a2 z^-2: both roots strictly inside the unit circle iff
 * |a2| < 1 and |a1| < 1 + a2. Written with negated comparisons so that NaN fails. */
static int sec_stable(emgss_real a1, emgss_real a2)
{
    return (emgss_fabs(a2) < EMGSS_R(1.0)) && (emgss_fabs(a1) < EMGSS_R(1.0) + a2);
}

EMGSS_COLD emgss_status emgss_sos_init(emgss_sos *f, const emgss_sos_cfg *cfg, emgss_real *state, size_t state_len)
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

/* One section over a block of n samples of G adjacent channels (G = 4 or 1): x[t stride + g]
 * in, y[t stride + g] out, x == y allowed (the first section reads the caller's input, the
 * later ones filter the output in place). The section's coefficients and the channels' two
 * state words stay in locals for the whole block, so the per-sample work is the recursion only.
 * Per channel the operations are scipy.signal.sosfilt's, in its order:
 *     y = b0 x + s1;  s1 = (b1 x - a1 y) + s2;  s2 = b2 x - a2 y,
 * and each channel sees its samples in time order, so the result is bit-identical to a
 * sample-major loop (and to scipy in double) however the stream is split into blocks.
 * The G samples of a frame are all read before any is written, so with x == y nothing has to
 * be reordered around a store and the compiler can keep the G channels in SIMD lanes (SSE2 on
 * x86-64) without knowing whether x and y alias. */
static void sec_block4(const emgss_real *c, const emgss_real *x, emgss_real *y, size_t stride,
                       size_t n, emgss_real *s1p, emgss_real *s2p)
{
    const emgss_real b0 = c[0], b1 = c[1], b2 = c[2], a1 = c[4], a2 = c[5];
    /* named scalars rather than arrays: GCC and clang then keep them in (vector) registers */
    emgss_real s1a = s1p[0], s1b = s1p[1], s1c = s1p[2], s1d = s1p[3];
    emgss_real s2a = s2p[0], s2b = s2p[1], s2c = s2p[2], s2d = s2p[3];
    for (size_t t = 0; t < n; t++) {
        const emgss_real xa = x[0], xb = x[1], xc = x[2], xd = x[3];
        const emgss_real ya = b0 * xa + s1a, yb = b0 * xb + s1b;
        const emgss_real yc = b0 * xc + s1c, yd = b0 * xd + s1d;
        s1a = b1 * xa - a1 * ya + s2a;
        s1b = b1 * xb - a1 * yb + s2b;
        s1c = b1 * xc - a1 * yc + s2c;
        s1d = b1 * xd - a1 * yd + s2d;
        s2a = b2 * xa - a2 * ya;
        s2b = b2 * xb - a2 * yb;
        s2c = b2 * xc - a2 * yc;
        s2d = b2 * xd - a2 * yd;
        y[0] = ya;
        y[1] = yb;
        y[2] = yc;
        y[3] = yd;
        x += stride;
        y += stride;
    }
    s1p[0] = s1a; s1p[1] = s1b; s1p[2] = s1c; s1p[3] = s1d;
    s2p[0] = s2a; s2p[1] = s2b; s2p[2] = s2c; s2p[3] = s2d;
}

static void sec_block1(const emgss_real *c, const emgss_real *x, emgss_real *y, size_t stride,
                       size_t n, emgss_real *s1p, emgss_real *s2p)
{
    const emgss_real b0 = c[0], b1 = c[1], b2 = c[2], a1 = c[4], a2 = c[5];
    emgss_real s1 = *s1p, s2 = *s2p;
    for (size_t t = 0; t < n; t++) {
        const emgss_real xv = *x;
        const emgss_real yv = b0 * xv + s1;
        s1 = b1 * xv - a1 * yv + s2;
        s2 = b2 * xv - a2 * yv;
        *y = yv;
        x += stride;
        y += stride;
    }
    *s1p = s1;
    *s2p = s2;
}

/* All sections over the block for the g channels ch .. ch+g-1 (g = 4 or 1). */
static void run_group(emgss_sos *f, const emgss_real *in, emgss_real *out, size_t n, size_t ch,
                      unsigned g)
{
    const size_t n_ch = f->n_ch;
    const emgss_real *x = in + ch;
    for (size_t k = 0; k < f->n_sec; k++) {
        const emgss_real *c = f->coef + 6u * k;
        emgss_real *s1 = f->state + 2u * k * n_ch + ch;
        if (g == 4) sec_block4(c, x, out + ch, n_ch, n, s1, s1 + n_ch);
        else sec_block1(c, x, out + ch, n_ch, n, s1, s1 + n_ch);
        x = out + ch;
    }
}

/* State layout (private): section-major with the channels contiguous: s1 and s2 of section k,
 * channel ch at state[2k n_ch + ch] and state[(2k + 1) n_ch + ch]. */
void emgss_sos_process(emgss_sos *f, const emgss_real *in, emgss_real *out, size_t n_frames)
{
    EMGSS_ASSERT(f && f->state && f->coef);
    EMGSS_ASSERT(n_frames == 0 || (in && out));
    if (n_frames == 0) return;
    const size_t n_ch = f->n_ch;
    /* Channel groups outer, sections, samples inner (the whole block per channel group and
     * section). Section 0 reads in and writes out; sections 1.. run in place on out, which
     * holds the previous section's output (in == out: all in place). */
    size_t ch = 0;
    for (; ch + 4 <= n_ch; ch += 4) run_group(f, in, out, n_frames, ch, 4);
    for (; ch < n_ch; ch++) run_group(f, in, out, n_frames, ch, 1);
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
