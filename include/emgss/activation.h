/* SPDX-License-Identifier: MIT */
/* activation.h: sEMG envelope -> neural activation u -> muscle activation a (paper eq. 1). */
#ifndef EMGSS_ACTIVATION_H
#define EMGSS_ACTIVATION_H

/**
 * @file
 * Muscle activation from sEMG (Lloyd & Besier 2003; Xi et al. 2021 eq. 1), per channel:
 *
 *     e(k) = |x(k)| / ref                                 full-wave rectification, normalisation
 *     u(k) = alpha e(k-d) - beta1 u(k-1) - beta2 u(k-2)   neural activation (recursive filter)
 *            beta1 = g1 + g2,  beta2 = g1 g2,  alpha = 1 + beta1 + beta2
 *     a(k) = (e^{A u(k)} - 1) / (e^{A} - 1)               muscle activation (eq. 1), A in [-3, 0]
 *
 * Conventions.
 * - x is interleaved over n_ch channels ([t0c0 t0c1 .. t1c0 ..]); n counts frames (time steps).
 * - ref is the per-channel normalisation reference in the units of x (the MVC value or the
 *   peak of a calibration recording), finite > 0; e = 1 at the reference.
 * - Initial conditions are zero: e(k) = 0 for k < 0 and u(-1) = u(-2) = 0 (after init and
 *   after emgss_act_reset()).
 * - The filter's characteristic polynomial is (z + g1)(z + g2): poles at -g1, -g2, so
 *   |g1|, |g2| < 1 is exactly stability (checked). alpha gives unity DC gain: a constant
 *   e = c drives u to c. For g1, g2 in (-1, 0] (real non-negative poles, Lloyd & Besier's
 *   usual choice) the impulse response is non-negative and sums to 1, so e in [0, 1] gives
 *   u in [0, 1] and a in [0, 1]; positive g values make u ring and it can leave [0, 1].
 * - d is the electromechanical delay in samples, 0..EMGSS_ACT_MAX_DELAY; the caller's state
 *   buffer holds the delay line (EMGSS_ACT_STATE_LEN).
 * - A = 0 is the linear limit a = u (returned exactly); A -> 0 is continuous (see
 *   emgss_act_nonlin()). Lloyd & Besier use A in (-3, 0).
 *
 * Cost per sample and channel: one fabs, one division (normalisation), 3 multiplies and 2
 * subtractions (recursion), one expm1 and one division (eq. 1). Memory: the object struct
 * plus EMGSS_ACT_STATE_LEN(n_ch, d) caller elements. See docs/modules/activation.md.
 *
 * Non-finite input. A NaN or Inf sample of a channel reaches the recursion d samples later
 * and makes that channel's u and a non-finite from then on (NaN; an Inf turns into NaN within
 * two samples): a recursive filter keeps it in its state. Other channels are unaffected;
 * nothing is written out of bounds. The channel recovers only by emgss_act_reset() (check
 * outputs with isfinite() if the input can be bad).
 *
 * Outputs are bit-identical whatever the block split, and a(k) equals
 * emgss_act_nonlin(u(k), A) bit for bit.
 */

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest delay d, in samples (2 s at 2 kHz). */
#define EMGSS_ACT_MAX_DELAY 4096u
/** Length, in elements, of the state buffer for n_ch channels and a delay of d samples:
 *  u(k-1), u(k-2) per channel plus the d-sample delay line per channel. */
#define EMGSS_ACT_STATE_LEN(n_ch, d) ((size_t)(n_ch) * (2u + (size_t)(d)))
/** Shape factor range of eq. 1. */
#define EMGSS_ACT_SHAPE_MIN (-3.0)
#define EMGSS_ACT_SHAPE_MAX 0.0

/**
 * Full-wave rectification: out[i] = |in[i]| for i < n.
 * Aliasing: out == in allowed. Cost: n fabs. NaN stays NaN, -Inf becomes +Inf.
 */
void emgss_act_rectify(const emgss_real *in, emgss_real *out, size_t n);

/**
 * The nonlinearity of eq. 1, a = (e^{A u} - 1)/(e^{A} - 1), evaluated without cancellation.
 * @param[in] u      neural activation (normally in [0, 1]; any finite value is computed)
 * @param[in] shape  A; meant for [-3, 0]. Not checked (pure function); |A| up to about 80
 *                   (float) or 700 (double) does not overflow. A u is clamped to 80 (float) or
 *                   690 (double) before the exponential, so a finite u gives a finite a
 *                   for A in [-3, 0] (outside the series branch |A| < EMGSS_ACT_SERIES_A,
 *                   which is finite for |u| < 1e15).
 * @return a; a(0) = 0 and a(1) = 1 exactly for every A; a = u exactly when A == 0; NaN for NaN.
 * For |A| >= EMGSS_ACT_SERIES_A it is expm1(A u) / expm1(A) (no cancellation for any A, since
 * expm1 is accurate near 0); below, where A u may underflow and 0/0 looms, it is the series
 * u (1 + A (u-1)/2 + A^2 (u-1)(2u-1)/12), whose truncation error O(A^3) is below the rounding
 * of the real type. The two forms agree to a few ulp at the switch, so a is continuous in A.
 * Cost: two expm1 and a division (or 5 multiply-adds in the series branch).
 */
emgss_real emgss_act_nonlin(emgss_real u, emgss_real shape);

/** |A| below which emgss_act_nonlin() uses its series (double: 1e-6, float: 1e-3). */
#if EMGSS_REAL_IS_FLOAT
#define EMGSS_ACT_SERIES_A 1e-3f
#else
#define EMGSS_ACT_SERIES_A 1e-6
#endif

/** Configuration. Fill it, or start from emgss_act_cfg_default(). */
typedef struct emgss_act_cfg {
    uint16_t n_ch;             /**< channels, >= 1 */
    const emgss_real *ref;     /**< [n_ch] borrowed (must outlive the object, may sit in
                                    flash): reference per channel, finite > 0, in the units of
                                    the input; NULL = 1 for every channel (input already
                                    normalised) */
    double g1;                 /**< filter pole parameter, |g1| < 1 (dimensionless) */
    double g2;                 /**< filter pole parameter, |g2| < 1 */
    uint32_t delay_samples;    /**< d, 0..EMGSS_ACT_MAX_DELAY samples */
    double shape;              /**< A of eq. 1, in [-3, 0] (0 = linear, a = u) */
} emgss_act_cfg;

/** Streaming activation over interleaved channels. Private except where marked read-only;
 *  a struct copy shares the state buffer. */
typedef struct emgss_act {
    emgss_real *state;       /* [2*n_ch] u(k-1), u(k-2) per channel, then [d*n_ch] delay line */
    const emgss_real *ref;   /* borrowed [n_ch], or NULL for unit references */
    emgss_real alpha;        /**< read-only: alpha = 1 + beta1 + beta2 */
    emgss_real beta1;        /**< read-only: beta1 = g1 + g2 */
    emgss_real beta2;        /**< read-only: beta2 = g1 g2 */
    emgss_real shape;        /**< read-only: A */
    emgss_real den;          /* expm1(A) (used when |A| >= EMGSS_ACT_SERIES_A) */
    size_t delay;            /**< read-only: d in samples */
    size_t ring_pos;         /* next delay-line slot, 0..d-1 */
    uint16_t n_ch;           /**< read-only: channels */
} emgss_act;

/** Defaults: n_ch = 1, ref = NULL (unit), g1 = g2 = -0.5 (a critically damped pair of poles
 *  at z = 0.5), d = 0, A = -1. @param[out] cfg filled; never fails. */
void emgss_act_cfg_default(emgss_act_cfg *cfg);

/** Validate cfg alone (emgss_act_init's EMGSS_EINVAL rules but the NULL obj/state ones).
 *  @return EMGSS_OK; EMGSS_EINVAL (cfg NULL, n_ch == 0, a ref, g1, g2, delay_samples or shape
 *          out of range, as listed for emgss_act_init). Cost O(n_ch). */
emgss_status emgss_act_cfg_check(const emgss_act_cfg *cfg);

/**
 * Initialise. Copies the scalars of cfg, borrows cfg->ref and state.
 * Coefficients: beta1 = g1 + g2, beta2 = g1 g2 and alpha = 1 + beta1 + beta2 are computed in
 * double; the float build rounds beta1 and beta2 to float and then sets alpha from the
 * rounded values (alpha = 1 + beta1_f + beta2_f, rounded once), which keeps the DC gain of the
 * float filter at 1 to within one rounding.
 * @param[out] obj        the object
 * @param[in]  cfg        configuration (may be a temporary)
 * @param[in]  state      caller buffer of EMGSS_ACT_STATE_LEN(n_ch, delay_samples) elements,
 *                        must outlive obj; nothing past that length is touched
 * @param[in]  state_len  its length in elements
 * @return EMGSS_OK (zero initial conditions);
 *         EMGSS_EINVAL: obj, cfg or state NULL; n_ch == 0; a ref[c] <= 0 or not finite
 *         (e.g. an MVC of 0); |g1| >= 1 or |g2| >= 1 or not finite (e.g. g1 = -1, an
 *         integrating pole); delay_samples > EMGSS_ACT_MAX_DELAY; shape outside [-3, 0] or
 *         not finite (e.g. A = 0.5);
 *         EMGSS_ESIZE: state_len < EMGSS_ACT_STATE_LEN(n_ch, delay_samples).
 * Checked in that order; on failure obj and state are not modified. Cost: O(n_ch), one expm1.
 */
emgss_status emgss_act_init(emgss_act *obj, const emgss_act_cfg *cfg, emgss_real *state,
                            size_t state_len);

/** Back to zero initial conditions (u(-1) = u(-2) = 0, empty delay line), exactly as after
 *  init. Cost: O(n_ch (d + 2)). */
void emgss_act_reset(emgss_act *obj);

/** Copy the running state (u history, delay line, ring position) of src into dst; both must
 *  have been initialised with the same n_ch and delay (EMGSS_ASSERT). */
void emgss_act_copy_state(emgss_act *dst, const emgss_act *src);

/**
 * Run n_frames interleaved frames through rectification, normalisation, the recursive filter
 * and eq. 1.
 * @param[in,out] obj       initialised object
 * @param[in]     in        n_frames * n_ch samples (raw band-passed sEMG, or an envelope), interleaved
 * @param[out]    a_out     n_frames * n_ch muscle activations a (required)
 * @param[out]    u_out     n_frames * n_ch neural activations u, or NULL when not wanted
 * @param[in]     n_frames  frames, any number including 0
 * Aliasing: a_out == in and u_out == in are each allowed (element i is read before it is
 * written); a_out and u_out must not overlap each other; no partial overlaps.
 * Cost per sample: one fabs, one division, 3 multiplies + 2 subtractions, and one expm1
 * plus one division for eq. 1 (expm1(A) is kept from init; about 5 multiply-adds instead
 * when |A| < EMGSS_ACT_SERIES_A). No branches on data.
 */
void emgss_act_process(emgss_act *obj, const emgss_real *in, emgss_real *a_out,
                       emgss_real *u_out, size_t n_frames);

#ifdef __cplusplus
}
#endif
#endif
