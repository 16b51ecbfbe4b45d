/* SPDX-License-Identifier: MIT */
/* activation.c: rectification, normalisation, Lloyd & Besier recursive filter, eq. 1. */
#include "emgss/activation.h"

#include <math.h>
#include "internal/check.h"
#include "internal/math.h"
#include "internal/attr.h"

void emgss_act_rectify(const emgss_real *in, emgss_real *out, size_t n)
{
    EMGSS_ASSERT(n == 0 || (in != NULL && out != NULL));
    for (size_t i = 0; i < n; i++) out[i] = emgss_fabs(in[i]);
}

/* Eq. 1 with den = expm1(A) precomputed (only used in the expm1 branch).
 * (e^{Au} - 1)/(e^A - 1) written with expm1 has no cancellation for any A != 0: expm1 is
 * accurate to an ulp or so near 0 where exp(x) - 1 loses everything. It fails only when A u
 * underflows (|A| ~ 1e-300 in double, 1e-38 in float) and at A = 0 (0/0), so for
 * |A| < EMGSS_ACT_SERIES_A the Taylor series in A is used instead:
 *     a = u [1 + A (u-1)/2 + A^2 (u-1)(2u-1)/12 + O(A^3)]
 * (from expm1(x) = x (1 + x/2 + x^2/6 + ...), divided). The dropped O(A^3) term is below
 * 1e-18 (double, |A| < 1e-6) or 1e-9 (float, |A| < 1e-3), under the rounding of either type.
 * Written as u + u*A*(u-1)*(...) so that A == 0 returns u exactly, and u = 0, u = 1 map to
 * 0 and 1 exactly in both branches. */
#if EMGSS_REAL_IS_FLOAT
#define ACT_EXP_MAX 80.0f /* expm1f(80) / 1e-3 (smallest |expm1(A)| of the series cut-off) < FLT_MAX */
#else
#define ACT_EXP_MAX 690.0 /* expm1(690) / 1e-6 (smallest |expm1(A)| of the series cut-off) < DBL_MAX */
#endif
static inline emgss_real nonlin(emgss_real u, emgss_real A, emgss_real den)
{
    if (emgss_fabs(A) < EMGSS_ACT_SERIES_A) {
        const emgss_real c = EMGSS_R(0.5) + A * (EMGSS_R(2) * u - EMGSS_R(1)) / EMGSS_R(12);
        return u + u * (A * (u - EMGSS_R(1)) * c);
    }
    /* A u above ACT_EXP_MAX would overflow expm1 to +inf (a finite but absurd u, e.g. an
     * input far above its reference with A < 0 and u < 0): clamp the exponent so that a stays
     * finite, monotone and saturated there. Values that did not overflow are unchanged. */
    emgss_real x = A * u;
    if (x > ACT_EXP_MAX) x = ACT_EXP_MAX;
    return emgss_expm1(x) / den;
}

emgss_real emgss_act_nonlin(emgss_real u, emgss_real shape)
{
    const emgss_real den = emgss_fabs(shape) < EMGSS_ACT_SERIES_A ? EMGSS_R(1) : emgss_expm1(shape);
    return nonlin(u, shape, den);
}

void emgss_act_cfg_default(emgss_act_cfg *cfg)
{
    EMGSS_ASSERT(cfg != NULL);
    if (!cfg) return;
    cfg->n_ch = 1;
    cfg->ref = NULL;
    cfg->g1 = -0.5;
    cfg->g2 = -0.5;
    cfg->delay_samples = 0;
    cfg->shape = -1.0;
}

static int pole_ok(double g) { return isfinite(g) && fabs(g) < 1.0; }

EMGSS_COLD emgss_status emgss_act_cfg_check(const emgss_act_cfg *cfg)
{
    if (!cfg || cfg->n_ch == 0) return EMGSS_EINVAL;
    if (cfg->ref) {
        for (size_t c = 0; c < cfg->n_ch; c++) {
            const emgss_real r = cfg->ref[c];
            if (!(emgss_isfinite(r) && r > EMGSS_R(0))) return EMGSS_EINVAL;
        }
    }
    if (!pole_ok(cfg->g1) || !pole_ok(cfg->g2)) return EMGSS_EINVAL;
    if (cfg->delay_samples > EMGSS_ACT_MAX_DELAY) return EMGSS_EINVAL;
    if (!(isfinite(cfg->shape) && cfg->shape >= EMGSS_ACT_SHAPE_MIN && cfg->shape <= EMGSS_ACT_SHAPE_MAX))
        return EMGSS_EINVAL;
    return EMGSS_OK;
}

EMGSS_COLD emgss_status emgss_act_init(emgss_act *obj, const emgss_act_cfg *cfg, emgss_real *state,
                            size_t state_len)
{
    if (!obj || !cfg || !state) return EMGSS_EINVAL;
    emgss_status st = emgss_act_cfg_check(cfg);
    if (st != EMGSS_OK) return st;
    if (state_len < EMGSS_ACT_STATE_LEN(cfg->n_ch, cfg->delay_samples)) return EMGSS_ESIZE;

    /* Coefficients in double (init only). In the double build this is exactly
     * beta1 = g1 + g2, beta2 = g1*g2, alpha = 1 + beta1 + beta2. In the float build alpha is
     * formed from the already-rounded beta1, beta2, so 1 + beta1 + beta2 - alpha (the DC gain
     * error of the float recursion) is a single rounding of alpha, not three. */
    const emgss_real b1 = (emgss_real)(cfg->g1 + cfg->g2);
    const emgss_real b2 = (emgss_real)(cfg->g1 * cfg->g2);
    obj->beta1 = b1;
    obj->beta2 = b2;
    obj->alpha = (emgss_real)(1.0 + (double)b1 + (double)b2);
    obj->shape = (emgss_real)cfg->shape;
    /* The same den emgss_act_nonlin() computes, so a(k) == emgss_act_nonlin(u(k), A). */
    obj->den = emgss_fabs(obj->shape) < EMGSS_ACT_SERIES_A ? EMGSS_R(1) : emgss_expm1(obj->shape);
    obj->ref = cfg->ref;
    obj->state = state;
    obj->delay = cfg->delay_samples;
    obj->n_ch = cfg->n_ch;
    emgss_act_reset(obj);
    return EMGSS_OK;
}

void emgss_act_reset(emgss_act *obj)
{
    EMGSS_ASSERT(obj != NULL && obj->state != NULL);
    const size_t len = EMGSS_ACT_STATE_LEN(obj->n_ch, obj->delay);
    for (size_t i = 0; i < len; i++) obj->state[i] = EMGSS_R(0);
    obj->ring_pos = 0;
}

void emgss_act_copy_state(emgss_act *dst, const emgss_act *src)
{
    EMGSS_ASSERT(dst && src && dst->n_ch == src->n_ch && dst->delay == src->delay);
    if (dst == src) return;
    const size_t len = EMGSS_ACT_STATE_LEN(dst->n_ch, dst->delay);
    for (size_t i = 0; i < len; i++) dst->state[i] = src->state[i];
    dst->ring_pos = src->ring_pos;
}

void emgss_act_process(emgss_act *obj, const emgss_real *in, emgss_real *a_out,
                       emgss_real *u_out, size_t n_frames)
{
    EMGSS_ASSERT(obj != NULL && (n_frames == 0 || (in != NULL && a_out != NULL)));
    EMGSS_ASSERT(u_out == NULL || u_out != a_out);
    const size_t n_ch = obj->n_ch, d = obj->delay;
    const emgss_real al = obj->alpha, b1 = obj->beta1, b2 = obj->beta2;
    const emgss_real A = obj->shape, den = obj->den;
    const emgss_real *ref = obj->ref;
    emgss_real *uh = obj->state;              /* uh[2c] = u(k-1), uh[2c+1] = u(k-2) */
    emgss_real *ring = obj->state + 2u * n_ch; /* ring[slot*n_ch + c] = e(k-d) at slot */
    size_t pos = obj->ring_pos;

    for (size_t k = 0; k < n_frames; k++) {
        const size_t base = k * n_ch;
        for (size_t c = 0; c < n_ch; c++) {
            /* full-wave rectification and normalisation: e = |x| / ref */
            emgss_real e = emgss_fabs(in[base + c]);
            if (ref) e /= ref[c];
            if (d) {  /* delay line: read e(k-d), then store e(k) in its slot */
                emgss_real *slot = ring + pos * n_ch + c;
                const emgss_real ed = *slot;
                *slot = e;
                e = ed;
            }
            /* u(k) = alpha e(k-d) - beta1 u(k-1) - beta2 u(k-2), evaluated in this order
             * (the reference generator's order, so double results match it bit for bit). */
            const emgss_real u1 = uh[2u * c], u2 = uh[2u * c + 1u];
            const emgss_real u = al * e - b1 * u1 - b2 * u2;
            uh[2u * c + 1u] = u1;
            uh[2u * c] = u;
            if (u_out) u_out[base + c] = u;
            a_out[base + c] = nonlin(u, A, den);  /* eq. 1 */
        }
        if (d) pos = (pos + 1u == d) ? 0u : pos + 1u;
    }
    obj->ring_pos = pos;
}
