/* SPDX-License-Identifier: MIT */
/* filter.h: Butterworth / notch design into second-order sections, streaming SOS cascade,
 * steady-state initial conditions and offline zero-phase filtering (scipy.signal equivalents). */
#ifndef EMGSS_FILTER_H
#define EMGSS_FILTER_H

/**
 * @file
 * IIR filtering of sEMG: design (double precision, at init or offline) is separate from
 * running (emgss_real, per sample, no libm).
 *
 * SOS layout (scipy's `sos`): section k is the row c = sos + 6k = {b0, b1, b2, a0, a1, a2},
 * a0 == 1, with transfer function
 *
 *     H_k(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2),   H(z) = prod_k H_k(z)
 *
 * a1 and a2 are stored as scipy gives them (CMSIS-DSP negates them; we do not). Sections are
 * applied in row order. A first-order section is a row with b2 == a2 == 0.
 *
 * Running form: transposed direct form II, exactly scipy.signal.sosfilt's recursion
 * (so double results are bit-identical to scipy for identical coefficients):
 *
 *     y  = b0*x + s1
 *     s1 = b1*x - a1*y + s2
 *     s2 = b2*x - a2*y
 *
 * Frames are interleaved over n_ch channels ([t0c0 t0c1 .. t1c0 ..]); each channel has its own
 * (s1, s2) per section. State layout (private; EMGSS_SOS_STATE_LEN elements): s1 and s2 of
 * section k, channel ch at state[2 k n_ch + ch] and state[(2k + 1) n_ch + ch].
 *
 * Design reproduces scipy 1.10 exactly in structure: scipy.signal.butter(N, Wn, btype, fs=fs,
 * output='sos') = buttap -> lp2{lp,hp,bp,bs}_zpk on the pre-warped edges 4 tan(pi f/fs) ->
 * bilinear_zpk(fs=2) -> zpk2sos with the default 'nearest' pairing (sections ordered so the
 * poles closest to the unit circle come last; odd pole counts padded with a pole and a zero at
 * the origin; the whole gain k multiplied into section 0's b). Coefficients agree with scipy to
 * a few ulp. scipy.signal.iirnotch(w0, Q, fs) is reproduced as one section.
 *
 * Frequencies are in Hz with the sampling rate fs_hz alongside, never normalised.
 * References: Oppenheim & Schafer, Discrete-Time Signal Processing (bilinear transform,
 * transposed DF-II); Orfanidis, Introduction to Signal Processing, 11.3 (notch); scipy.signal.
 * See docs/modules/filter.md.
 */

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest number of sections of a cascade (an order-8 band-pass/-stop has 8). */
#define EMGSS_SOS_MAX_SEC 8u
/** Largest Butterworth order. */
#define EMGSS_BUTTER_MAX_ORDER 8u
/** Coefficients of n_sec sections, in elements (6 per section). */
#define EMGSS_SOS_COEF_LEN(n_sec) (6u * (size_t)(n_sec))
/** Streaming state of n_sec sections over n_ch channels, in elements (2 per section per channel). */
#define EMGSS_SOS_STATE_LEN(n_sec, n_ch) (2u * (size_t)(n_sec) * (size_t)(n_ch))
/** Steady-state vector zi (emgss_sosfilt_zi, emgss_sos_zi) of n_sec sections, in elements. */
#define EMGSS_SOS_ZI_LEN(n_sec) (2u * (size_t)(n_sec))
/** Sections of an order-`order` Butterworth of band `band`: ceil(order/2) for LOW/HIGH,
 *  order for PASS/STOP. */
#define EMGSS_BUTTER_N_SEC(order, band) \
    (((band) == EMGSS_BAND_PASS || (band) == EMGSS_BAND_STOP) ? (size_t)(order) : ((size_t)(order) + 1u) / 2u)
/** Largest pad length of emgss_sosfiltfilt for n_sec sections: 3 * (2 n_sec + 1). */
#define EMGSS_SOSFILTFILT_PADLEN_MAX(n_sec) (3u * (2u * (size_t)(n_sec) + 1u))
/** Scratch for emgss_sosfiltfilt on n samples, in elements (double): n + 2 * padlen_max. */
#define EMGSS_SOSFILTFILT_SCRATCH_LEN(n, n_sec) ((size_t)(n) + 2u * EMGSS_SOSFILTFILT_PADLEN_MAX(n_sec))

/** Band type of a Butterworth design. */
typedef enum emgss_band {
    EMGSS_BAND_LOW = 0,   /**< low-pass, edge f1_hz */
    EMGSS_BAND_HIGH = 1,  /**< high-pass, edge f1_hz */
    EMGSS_BAND_PASS = 2,  /**< band-pass, edges f1_hz < f2_hz */
    EMGSS_BAND_STOP = 3   /**< band-stop, edges f1_hz < f2_hz */
} emgss_band;

/* ------------------------------------------------------------------------------------------
 * Design (double precision; may run at init on a target, costs double arithmetic and libm)
 * ---------------------------------------------------------------------------------------- */

/**
 * Butterworth design into second-order sections, double output (offline use, tests, tables).
 * Equals scipy.signal.butter(order, Wn, btype, fs=fs_hz, output='sos') with Wn = f1_hz
 * (LOW/HIGH) or [f1_hz, f2_hz] (PASS/STOP): same pole/zero pairing, section order and gain
 * placement, coefficients within a few ulp.
 *
 * @param[in]  order  1..EMGSS_BUTTER_MAX_ORDER (for PASS/STOP the filter has order 2*order,
 *                    as in scipy)
 * @param[in]  band   EMGSS_BAND_LOW, _HIGH, _PASS or _STOP
 * @param[in]  f1_hz  edge (LOW/HIGH) or lower edge (PASS/STOP), Hz, 0 < f1_hz < fs_hz/2
 * @param[in]  f2_hz  upper edge for PASS/STOP, Hz, f1_hz < f2_hz < fs_hz/2; ignored (any value,
 *                    even NaN) for LOW/HIGH
 * @param[in]  fs_hz  sampling rate, Hz, finite > 0
 * @param[out] sos    EMGSS_BUTTER_N_SEC(order, band) rows of 6; untouched on failure
 * @param[in]  sos_len length of sos in elements, >= EMGSS_SOS_COEF_LEN(EMGSS_BUTTER_N_SEC(..))
 * @param[out] n_sec  number of sections written (may be NULL)
 * @return EMGSS_OK;
 *         EMGSS_EINVAL: order 0 or > 8 (order = 9), band not one of the four, a non-finite
 *           argument, fs_hz <= 0, an edge <= 0 or >= fs_hz/2 (LOW 6 Hz at fs 10 Hz: 6 >= 5),
 *           f1_hz >= f2_hz for PASS/STOP (PASS 450..20 Hz);
 *         EMGSS_ESIZE: sos NULL or sos_len too short (order 4 PASS needs 24, 18 given);
 *         EMGSS_EUNSTABLE: a designed pole has radius >= 1 in double (LOW 1e-9 Hz at 2 kHz,
 *           order 8: the poles round onto z = 1).
 * Cost: O(order^2) double operations, a few tan/sin/cos/sqrt/hypot; no allocation.
 */
emgss_status emgss_butter_design_f64(unsigned order, emgss_band band, double f1_hz, double f2_hz,
                                     double fs_hz, double *sos, size_t sos_len, uint16_t *n_sec);

/**
 * Butterworth design as emgss_butter_design_f64, written as emgss_real coefficients (rounded
 * once from the double design) ready for emgss_sos_init.
 * @param coef      [out] EMGSS_SOS_COEF_LEN(n_sec) elements; untouched on failure
 * @param coef_len  length of coef in elements
 * @return as emgss_butter_design_f64; in addition EMGSS_EUNSTABLE when the ROUNDED
 *         coefficients (float build) have a section with a pole on/outside the unit circle.
 * Cost: as emgss_butter_design_f64; stack about 1.4 KB deepest on a Cortex-M4F, float build,
 * soft double and libm included (tools/check_budget.sh, docs/modules/filter.md).
 */
emgss_status emgss_butter_design(unsigned order, emgss_band band, double f1_hz, double f2_hz,
                                 double fs_hz, emgss_real *coef, size_t coef_len, uint16_t *n_sec);

/**
 * Second-order IIR notch, equal to scipy.signal.iirnotch(f0_hz, Q, fs=fs_hz) (Orfanidis 11.3):
 * bw = pi f0/(Q fs/2), beta = tan(bw/2), g = 1/(1 + beta),
 * b = g {1, -2 cos w0, 1}, a = {1, -2 g cos w0, 2g - 1}, w0 = 2 pi f0/fs.
 * Written as one SOS row {b0 b1 b2 1 a1 a2}.
 * @param[in]  f0_hz  notch frequency, Hz, 0 < f0_hz < fs_hz/2
 * @param[in]  q      quality factor f0 / (-3 dB bandwidth), finite > 0
 * @param[in]  fs_hz  sampling rate, Hz, finite > 0
 * @param[out] sos    6 elements; untouched on failure
 * @param[in]  sos_len >= 6
 * @return EMGSS_OK; EMGSS_EINVAL (f0_hz = 0, f0_hz = fs_hz/2, q = 0, NaN argument);
 *         EMGSS_ESIZE (sos NULL or sos_len < 6); EMGSS_EUNSTABLE (q so small that the
 *         bandwidth exceeds Nyquist, e.g. f0 = 400 Hz, fs = 1000 Hz, q = 0.5: |a2| >= 1).
 * Cost: one tan, one cos.
 */
emgss_status emgss_notch_design_f64(double f0_hz, double q, double fs_hz, double *sos, size_t sos_len);

/** As emgss_notch_design_f64, written as emgss_real coefficients (coef_len >= 6). Returns
 *  EMGSS_EUNSTABLE also when the rounded coefficients are unstable. */
emgss_status emgss_notch_design(double f0_hz, double q, double fs_hz, emgss_real *coef, size_t coef_len);

/**
 * Steady-state initial conditions of a cascade, equal to scipy.signal.sosfilt_zi(sos):
 * zi[2k..2k+1] is the state of section k after an infinitely long unit step (so a cascade
 * started with state zi * x0 outputs a constant H(1) x0 for a constant input x0).
 * Per section (lfilter_zi): z0 = (B0 + B1)/(1 + a1 + a2), z1 = B1 - a2 z0 with
 * B0 = b1 - a1 b0, B1 = b2 - a2 b0, scaled by the DC gain of the sections before it.
 * @param[in]  sos    n_sec rows of 6, a0 == 1
 * @param[in]  n_sec  1..EMGSS_SOS_MAX_SEC
 * @param[out] zi     EMGSS_SOS_ZI_LEN(n_sec) elements; untouched on failure
 * @param[in]  zi_len length of zi in elements
 * @return EMGSS_OK; EMGSS_EINVAL (n_sec 0 or > 8, sos NULL, a0 != 1, a section with a pole at
 *         z = 1, i.e. 1 + a1 + a2 == 0, where no steady state exists); EMGSS_ESIZE (zi short).
 * Cost: O(n_sec), double.
 */
emgss_status emgss_sosfilt_zi(const double *sos, unsigned n_sec, double *zi, size_t zi_len);

/**
 * As emgss_sosfilt_zi, for emgss_real coefficients (those the cascade actually runs): computed
 * in double from the rounded coefficients, written as emgss_real, so in the float build the
 * steady state is that of the float filter. Returns the same codes.
 */
emgss_status emgss_sos_zi(const emgss_real *coef, unsigned n_sec, emgss_real *zi, size_t zi_len);

/**
 * Complex frequency response H(e^{jw}) of a cascade at f_hz (w = 2 pi f_hz / fs_hz), in double;
 * what scipy.signal.sosfreqz / freqz return at that frequency. Pure helper, no validation
 * (EMGSS_ASSERT on NULL pointers).
 * @param[in]  sos   n_sec rows of 6 (a0 is used as given: H_k = B_k / A_k)
 * @param[in]  n_sec number of sections (0 gives H = 1)
 * @param[in]  f_hz  frequency, Hz (any real; negative frequencies give the conjugate)
 * @param[in]  fs_hz sampling rate, Hz, > 0
 * @param[out] h_re, h_im  real and imaginary part of H
 * Cost: O(n_sec) plus 4 sin/cos.
 */
void emgss_sos_freqz(const double *sos, unsigned n_sec, double f_hz, double fs_hz,
                     double *h_re, double *h_im);

/** Largest pole radius over the sections of a cascade (roots of z^2 + a1 z + a2; a0 == 1
 *  assumed), in double. A stable cascade has a value < 1. Pure helper. Cost: O(n_sec), n_sec sqrt. */
double emgss_sos_max_pole_radius(const double *sos, unsigned n_sec);

/* ------------------------------------------------------------------------------------------
 * Offline filtering (double, whole arrays)
 * ---------------------------------------------------------------------------------------- */

/**
 * Pad length scipy.signal.sosfiltfilt uses by default (padlen=None): 3 * ntaps with
 * ntaps = 2 n_sec + 1 - min(#sections with b2 == 0, #sections with a2 == 0).
 * Cost: O(n_sec).
 */
size_t emgss_sosfiltfilt_padlen(const double *sos, unsigned n_sec);

/**
 * Causal SOS filtering of one strided double signal, same recursion as the streaming cascade
 * (scipy.signal.sosfilt along one axis).
 * @param[in]     sos    n_sec rows of 6 (not validated; a0 == 1 assumed)
 * @param[in]     n_sec  1..EMGSS_SOS_MAX_SEC
 * @param[in,out] state  EMGSS_SOS_ZI_LEN(n_sec) values {s1, s2} per section; NULL = start from
 *                       zero (and do not return the final state)
 * @param[in]     x      x[i * x_stride], i < n
 * @param[out]    y      y[i * y_stride]; y == x with equal strides allowed, other overlap not
 * Cost: 5 mul + 4 add per section per sample.
 */
void emgss_sosfilt_f64(const double *sos, unsigned n_sec, double *state, const double *x,
                       size_t x_stride, double *y, size_t y_stride, size_t n);

/**
 * Zero-phase forward-backward filtering, equal to scipy.signal.sosfiltfilt(sos, x) with its
 * defaults (padtype='odd', padlen = emgss_sosfiltfilt_padlen(sos) = p): x is extended at each
 * end by p samples of odd extension (2 x[0] - x[p..1], 2 x[n-1] - x[n-2..n-1-p]), filtered
 * forward from state zi * ext[0], then backward from state zi * (last forward output), with
 * zi = emgss_sosfilt_zi(sos); the p padded samples are dropped at each end. Double throughout
 * (in both builds); the magnitude response is |H|^2, the phase zero.
 * @param[in]  sos      n_sec rows of 6, a0 == 1
 * @param[in]  n_sec    1..EMGSS_SOS_MAX_SEC
 * @param[in]  x        x[i * x_stride], i < n (single channel; pass stride n_ch and x + ch
 *                      for one channel of interleaved data)
 * @param[in]  n        number of samples, n > p (scipy raises for n <= padlen)
 * @param[out] y        y[i * y_stride], i < n; y may equal x (same strides): the input is
 *                      copied to scratch first. Untouched on failure.
 * @param[out] scratch  caller workspace, >= EMGSS_SOSFILTFILT_SCRATCH_LEN(n, n_sec) elements
 *                      (n + 2p used); must not overlap x or y
 * @return EMGSS_OK; EMGSS_EINVAL (as emgss_sosfilt_zi, or a zero stride);
 *         EMGSS_ESIZE (n <= p: 27 samples for an order-8 low-pass with p = 27;
 *         scratch NULL or shorter than n + 2p).
 * Cost: 2 (n + 2p) n_sec sections steps (5 mul + 4 add each), O(n) copies.
 */
emgss_status emgss_sosfiltfilt(const double *sos, unsigned n_sec, const double *x, size_t x_stride,
                               size_t n, double *y, size_t y_stride, double *scratch, size_t scratch_len);

/* ------------------------------------------------------------------------------------------
 * Streaming cascade (emgss_real; runs on the target)
 * ---------------------------------------------------------------------------------------- */

/** Configuration of a streaming cascade. init copies the scalars and borrows coef. */
typedef struct emgss_sos_cfg {
    const emgss_real *coef;  /**< [EMGSS_SOS_COEF_LEN(n_sec)] borrowed, may be const/shared/flash */
    uint16_t n_sec;          /**< 1..EMGSS_SOS_MAX_SEC */
    uint16_t n_ch;           /**< >= 1 interleaved channels */
} emgss_sos_cfg;

/** Streaming cascade object. Fields are private: use the functions below. A struct copy
 *  shares the state buffer; to duplicate, init another object and emgss_sos_copy_state(). */
typedef struct emgss_sos {
    const emgss_real *coef;
    emgss_real *state;
    uint16_t n_sec, n_ch;
} emgss_sos;

/**
 * Initialise a cascade over caller memory and zero its state (scipy's zero initial state).
 * @param[out] f         object
 * @param[in]  cfg       configuration (may be a temporary)
 * @param[in]  state     EMGSS_SOS_STATE_LEN(n_sec, n_ch) elements, owned by the caller;
 *                       nothing past that length is touched
 * @param[in]  state_len length of state in elements
 * @return EMGSS_OK;
 *         EMGSS_EINVAL: cfg or coef NULL, n_sec 0 or > 8, n_ch 0, a coefficient not finite,
 *           a0 != 1 (a row {1,0,0,2,0,0});
 *         EMGSS_ESIZE: state NULL or state_len < EMGSS_SOS_STATE_LEN (2 sections x 3 channels
 *           need 12);
 *         EMGSS_EUNSTABLE: a section with a pole on or outside the unit circle (|a2| >= 1 or
 *           |a1| >= 1 + a2, e.g. a1 = -2, a2 = 1: a double pole at z = 1).
 * On failure f and state are untouched.
 * Cost: O(n_sec + state_len).
 */
emgss_status emgss_sos_init(emgss_sos *f, const emgss_sos_cfg *cfg, emgss_real *state, size_t state_len);

/** Back to just-initialised: zero state. Cost: O(state_len). */
void emgss_sos_reset(emgss_sos *f);

/**
 * Filter n_frames interleaved frames (n_frames * n_ch samples). Any block size, including 0:
 * the output is bit-identical however the stream is split. in == out allowed (in place);
 * partial overlap is not.
 * Non-finite input: a NaN/Inf sample makes that channel's output and state non-finite (IIR
 * memory) until emgss_sos_reset() or emgss_sos_set_steady(); other channels are unaffected.
 * No check is made per sample.
 * Cost: 5 mul + 4 add per section per channel per frame; no libm, no branches on data. The
 * block is run per group of 4 channels (then single channels), section by section, the
 * samples innermost with the state in registers: out holds the intermediate section outputs.
 */
void emgss_sos_process(emgss_sos *f, const emgss_real *in, emgss_real *out, size_t n_frames);

/**
 * Start from the steady state of a constant input: state of section k of channel ch =
 * zi[2k..2k+1] * x0[ch], so that a constant input x0 gives a constant output from the first
 * sample (scipy: sosfilt(sos, x, zi=sosfilt_zi(sos) * x[0])).
 * @param[in] zi  EMGSS_SOS_ZI_LEN(n_sec) values from emgss_sos_zi (or emgss_sosfilt_zi, cast)
 * @param[in] x0  n_ch values, typically the first frame of the stream
 * Cost: 2 n_sec n_ch multiplies.
 */
void emgss_sos_set_steady(emgss_sos *f, const emgss_real *zi, const emgss_real *x0);

/** Copy the state of src into dst (same n_sec and n_ch, EMGSS_ASSERT). Cost: O(state_len). */
void emgss_sos_copy_state(emgss_sos *dst, const emgss_sos *src);

#ifdef __cplusplus
}
#endif
#endif
