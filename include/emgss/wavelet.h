/* SPDX-License-Identifier: MIT */
/* wavelet.h: pywt-exact discrete wavelet transform (wavedec/waverec), a streaming cA_J producer
 * and the paper's WC feature (mean |cA4| of a db3 4-level decomposition). */
#ifndef EMGSS_WAVELET_H
#define EMGSS_WAVELET_H

/**
 * @file
 * Multilevel DWT with orthogonal Daubechies / symlet filter banks in the layout of PyWavelets
 * (pywt 1.1.1), with pywt's numbers: the same taps, the same extension values and the same order
 * of additions, so that in the double build wavedec and every non-periodization waverec agree
 * with pywt to the last bit (all 416 + 48 public cases and a 91,680-case sweep of every wavelet,
 * mode, n = 1..48.., levels 1..7); periodization waverec agrees to 1e-15 of the signal's peak.
 * The reference tolerance is 1e-12 (tests/golden/ref/README.md).
 *
 * One analysis level of a signal x[0..N-1] with the decomposition filters lo, hi of F taps:
 *
 *     every mode but periodization (output length floor((N + F - 1)/2)):
 *         cA[o] = sum_{j=0}^{F-1} lo[j] * xe[2o + 1 - j],   cD[o] = same with hi
 *     periodization (output length ceil(N/2)):
 *         cA[o] = sum_{j=0}^{F-1} lo[j] * xp[(F/2 + 2o - j) mod Np]
 *
 * xe is x extended beyond both ends by the mode's rule (below), applied repeatedly when the
 * filter is longer than the signal, exactly as pywt does; xp is x, with its last sample repeated
 * once when N is odd (Np = N or N + 1), extended periodically. wavedec applies the level to the
 * previous cA and stores pywt's order [cA_J, cD_J, cD_{J-1}, ..., cD_1] in one array, with the
 * J + 1 array lengths beside it. Levels above emgss_dwt_max_level() are computed as pywt computes
 * them (pywt warns, nothing else changes).
 *
 * Extension modes (pywt names; MATLAB dwtmode in brackets), shown for x = a b c d:
 *     SYMMETRIC      ... b a | a b c d | d c ...     half-sample symmetric ('sym', pywt default)
 *     REFLECT        ... c b | a b c d | c b ...     whole-sample symmetric ('symw')
 *     ANTISYMMETRIC  ... -b -a | a b c d | -d -c ... half-sample antisymmetric ('asym')
 *     ANTIREFLECT    ... 2a-c 2a-b | a b c d | 2d-c 2d-b ...  whole-sample point symmetric ('asymw')
 *     ZERO           ... 0 0 | a b c d | 0 0 ...     ('zpd')
 *     CONSTANT       ... a a | a b c d | d d ...     border replication ('sp0')
 *     SMOOTH         ... a+2(a-b) a+(a-b) | a b c d | d+(d-c) ...  first-order ('sp1'); N = 1 -> CONSTANT
 *     PERIODIC       ... c d | a b c d | a b ...     ('ppd'; output length as the modes above)
 *     PERIODIZATION  ceil(N/2) coefficients per level, circular ('per')
 * A 1-sample level in REFLECT or ANTIREFLECT mode is extended by its value (pywt 1.1.1 never
 * returns there: its boundary loops make no progress; no reference can exist for it).
 *
 * Wavelets are named by vanishing moments, as pywt does: dbK and symK have K vanishing moments
 * and F = 2K taps (db3 = 6 taps; GSL counts taps instead). haar is db1. Taps are pywt 1.1.1's
 * float64 tables (src/wavelet_tables.c), in pywt's order: dec_lo, dec_hi, rec_lo, rec_hi.
 *
 * Memory: every function here writes only caller-owned buffers sized by the functions and
 * EMGSS_*_LEN macros below; nothing allocates. All arithmetic is in emgss_real.
 *
 * Reference: I. Daubechies, Ten Lectures on Wavelets, SIAM 1992; G. Lee et al., "PyWavelets: A
 * Python package for wavelet analysis", JOSS 4(36) 1237, 2019.
 */

#include <stddef.h>
#include <stdint.h>
#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ------------------------------------------------------------------------------------------ */
/* Filter banks                                                                                */
/* ------------------------------------------------------------------------------------------ */

/** Built-in wavelets. dbK / symK: K vanishing moments, 2K taps. */
typedef enum emgss_wavelet_id {
    EMGSS_WAVELET_DB1 = 0, EMGSS_WAVELET_DB2, EMGSS_WAVELET_DB3, EMGSS_WAVELET_DB4,
    EMGSS_WAVELET_DB5, EMGSS_WAVELET_DB6, EMGSS_WAVELET_DB7, EMGSS_WAVELET_DB8,
    EMGSS_WAVELET_DB9, EMGSS_WAVELET_DB10,
    EMGSS_WAVELET_SYM2, EMGSS_WAVELET_SYM3, EMGSS_WAVELET_SYM4, EMGSS_WAVELET_SYM5,
    EMGSS_WAVELET_SYM6, EMGSS_WAVELET_SYM7, EMGSS_WAVELET_SYM8, EMGSS_WAVELET_SYM9,
    EMGSS_WAVELET_SYM10,
    EMGSS_WAVELET_COUNT
} emgss_wavelet_id;

/** haar is db1 (pywt: the same filter bank). */
#define EMGSS_WAVELET_HAAR EMGSS_WAVELET_DB1

/** Longest filter among the built-in wavelets (db10, sym10: 20 taps). */
#define EMGSS_WAVELET_MAX_LEN 20u

/** A filter bank. All four filters have filter_len taps, in pywt's order (pywt.Wavelet(name)
 *  .filter_bank); rec_lo is dec_lo reversed, dec_hi[j] = (-1)^(j+1) rec_lo[j]. Read-only. */
typedef struct emgss_wavelet {
    const char *name;              /**< pywt name: "db1".."db10", "sym2".."sym10" */
    uint8_t filter_len;            /**< F = 2 * vanishing_moments taps */
    uint8_t vanishing_moments;     /**< K of dbK / symK */
    const emgss_real *dec_lo;      /**< [filter_len] analysis low-pass */
    const emgss_real *dec_hi;      /**< [filter_len] analysis high-pass */
    const emgss_real *rec_lo;      /**< [filter_len] synthesis low-pass */
    const emgss_real *rec_hi;      /**< [filter_len] synthesis high-pass */
} emgss_wavelet;

/** The built-in wavelet id. @return a pointer to a static constant table; NULL when id is not
 *  in [0, EMGSS_WAVELET_COUNT). Cost O(1). */
const emgss_wavelet *emgss_wavelet_get(emgss_wavelet_id id);

/** db3, the paper's wavelet: the same object as emgss_wavelet_get(EMGSS_WAVELET_DB3). It
 *  references db3 alone, so a firmware that needs only the default links only db3's taps
 *  (with --gc-sections) instead of every built-in wavelet (about 4 KB of flash in float). */
const emgss_wavelet *emgss_wavelet_db3(void);

/** The built-in wavelet by pywt name ("db3", "sym8", "haar"; lower case, exact).
 *  @return a static constant table, or NULL for an unknown name or name == NULL. O(19) strcmp. */
const emgss_wavelet *emgss_wavelet_find(const char *name);

/* ------------------------------------------------------------------------------------------ */
/* Modes and lengths                                                                           */
/* ------------------------------------------------------------------------------------------ */

/** Signal extension modes (pywt.Modes). SYMMETRIC is 0, pywt's default. */
typedef enum emgss_dwt_mode {
    EMGSS_DWT_MODE_SYMMETRIC = 0,
    EMGSS_DWT_MODE_ZERO,
    EMGSS_DWT_MODE_PERIODIZATION,
    EMGSS_DWT_MODE_PERIODIC,
    EMGSS_DWT_MODE_CONSTANT,
    EMGSS_DWT_MODE_REFLECT,
    EMGSS_DWT_MODE_SMOOTH,
    EMGSS_DWT_MODE_ANTISYMMETRIC,
    EMGSS_DWT_MODE_ANTIREFLECT,
    EMGSS_DWT_MODE_COUNT
} emgss_dwt_mode;

/** Mode by pywt name ("symmetric", "zero", "periodization", "periodic", "constant", "reflect",
 *  "smooth", "antisymmetric", "antireflect").
 *  @param[out] mode set on success, untouched otherwise.
 *  @return EMGSS_OK; EMGSS_EINVAL for an unknown name or a NULL argument (e.g. "sym"). */
emgss_status emgss_dwt_mode_find(const char *name, emgss_dwt_mode *mode);

/** pywt name of a mode; "" for a value outside the enum. Never NULL. */
const char *emgss_dwt_mode_name(emgss_dwt_mode mode);

/** Most levels wavedec/waverec accept (pywt has no limit; 32 levels of a 20-tap filter would
 *  already need a signal of 19 * 2^32 samples to be below dwt_max_level). */
#define EMGSS_DWT_MAX_LEVELS 32u

/** pywt.dwt_coeff_len: coefficients per array after one level of an n-sample signal.
 *  floor((n + filter_len - 1)/2) for every mode but periodization, ceil(n/2) for it.
 *  @return that length; 0 when n == 0, filter_len == 0 or mode is not an emgss_dwt_mode. O(1). */
size_t emgss_dwt_coeff_len(size_t n, size_t filter_len, emgss_dwt_mode mode);

/** pywt.dwt_max_level: the largest L with (filter_len - 1) * 2^L <= n, i.e.
 *  floor(log2(n / (filter_len - 1))); 0 when filter_len <= 1 or n < filter_len - 1.
 *  Levels above it are allowed everywhere in this module (pywt warns and computes). O(log n). */
unsigned emgss_dwt_max_level(size_t n, size_t filter_len);

/** Array lengths of a levels-level wavedec in pywt order: lengths[0] = len(cA_J),
 *  lengths[1] = len(cD_J), ..., lengths[levels] = len(cD_1).
 *  @param[out] lengths [levels + 1] or NULL (then only the total is returned).
 *  @return the total number of coefficients (sum of lengths); 0 when n == 0, filter_len < 2 or
 *          odd, levels == 0 or > EMGSS_DWT_MAX_LEVELS, or mode invalid (lengths untouched). */
size_t emgss_dwt_lengths(size_t n, size_t filter_len, unsigned levels, emgss_dwt_mode mode,
                         size_t *lengths);

/** Upper bound of emgss_dwt_lengths()'s total for any mode, usable in static declarations:
 *  n + (levels + 1) * (filter_len - 1). (Each level has at most n/2^l + filter_len - 1.) */
#define EMGSS_DWT_COEF_LEN(n, filter_len, levels) \
    ((size_t)(n) + ((size_t)(levels) + 1u) * ((size_t)(filter_len) - 1u))

/** Scratch for emgss_wavedec of an n-sample signal with a filter_len-tap wavelet (any levels,
 *  any mode): the extended signal of the current level plus one approximation. Also enough for
 *  the WC object's transform scratch. */
#define EMGSS_DWT_SCRATCH_LEN(n, filter_len) (2u * (size_t)(n) + 4u * (size_t)(filter_len))

/** Output length of emgss_waverec for the given array lengths (pywt.waverec): starting with
 *  a = lengths[0], for each detail d = lengths[1..levels]: a longer than d by one is cut to d
 *  (pywt does this); then a = 2a - filter_len + 2 (2a for periodization). For a wavedec of n
 *  samples the result is n for even n and n + 1 for odd n.
 *  @return the length; 0 when the lengths are inconsistent (a != d and a != d + 1, an
 *          approximation shorter than filter_len/2 in a mode other than periodization) or an
 *          argument is invalid (as emgss_dwt_lengths). O(levels). */
size_t emgss_waverec_len(const size_t *lengths, unsigned levels, size_t filter_len,
                         emgss_dwt_mode mode);

/** Scratch for emgss_waverec producing n_out samples: two intermediate approximations (each at
 *  most n_out + filter_len long: levels where the signal is shorter than the filter can be
 *  longer than the final output). */
#define EMGSS_WAVEREC_SCRATCH_LEN(n_out, filter_len) (2u * ((size_t)(n_out) + (size_t)(filter_len)))

/* ------------------------------------------------------------------------------------------ */
/* Batch transforms                                                                            */
/* ------------------------------------------------------------------------------------------ */

/**
 * Multilevel DWT, pywt.wavedec(x, wavelet, level=levels, mode=mode).
 *
 * @param[in]  x        [n] signal, n >= 1.
 * @param[in]  w        filter bank (emgss_wavelet_get / _find), not NULL.
 * @param[in]  levels   1..EMGSS_DWT_MAX_LEVELS (above emgss_dwt_max_level is allowed).
 * @param[out] coef     [coef_len] receives [cA_J, cD_J, ..., cD_1] concatenated (pywt order);
 *                      coef_len >= emgss_dwt_lengths(n, F, levels, mode, NULL), e.g.
 *                      EMGSS_DWT_COEF_LEN(n, F, levels). Elements past the total are untouched.
 * @param[out] lengths  [levels + 1] array lengths as emgss_dwt_lengths, or NULL.
 * @param      scratch  [scratch_len] work space, scratch_len >= EMGSS_DWT_SCRATCH_LEN(n, F).
 * Aliasing: x, coef and scratch must not overlap.
 * @return EMGSS_OK; EMGSS_EINVAL (x, w, coef or scratch NULL, n == 0, levels out of range, mode
 *         not an emgss_dwt_mode; e.g. levels = 0); EMGSS_ESIZE (coef_len or scratch_len too
 *         small; e.g. coef_len = n for db3). On failure nothing is written.
 * Cost: about 2 * F * (total coefficients) multiply-adds; no libm.
 */
emgss_status emgss_wavedec(const emgss_real *x, size_t n, const emgss_wavelet *w, unsigned levels,
                           emgss_dwt_mode mode, emgss_real *coef, size_t coef_len,
                           size_t *lengths, emgss_real *scratch, size_t scratch_len);

/**
 * Multilevel inverse DWT, pywt.waverec(coeffs, wavelet, mode=mode).
 *
 * The inverse of every mode but periodization is the same ("valid" synthesis convolution; pywt
 * gives bit-identical results whatever non-periodization mode is passed): pass the mode used
 * for wavedec anyway. For an odd-length wavedec input pywt returns n + 1 samples, and so does
 * this (the extra sample is pywt's; for periodization it equals x[n-1]).
 *
 * @param[in]  coef     [sum of lengths] [cA_J, cD_J, ..., cD_1] as written by emgss_wavedec
 *                      (any values, e.g. with details set to zero).
 * @param[in]  lengths  [levels + 1] array lengths in the same order.
 * @param[in]  levels   1..EMGSS_DWT_MAX_LEVELS.
 * @param[out] out      [out_len] reconstruction, out_len >= emgss_waverec_len(...).
 * @param[out] n_out    number of samples written (emgss_waverec_len), or NULL.
 * @param      scratch  [scratch_len], scratch_len >= EMGSS_WAVEREC_SCRATCH_LEN(n_out, F).
 * Aliasing: coef, out and scratch must not overlap.
 * @return EMGSS_OK; EMGSS_EINVAL (NULL pointer, levels out of range, invalid mode, lengths
 *         inconsistent: emgss_waverec_len() == 0); EMGSS_ESIZE (out_len or scratch_len too
 *         small). On failure nothing is written.
 * Cost: about 2 * F multiply-adds per output sample of each level; no libm.
 */
emgss_status emgss_waverec(const emgss_real *coef, const size_t *lengths, unsigned levels,
                           const emgss_wavelet *w, emgss_dwt_mode mode, emgss_real *out,
                           size_t out_len, size_t *n_out, emgss_real *scratch, size_t scratch_len);

/* ------------------------------------------------------------------------------------------ */
/* Streaming cA_J producer                                                                     */
/* ------------------------------------------------------------------------------------------ */

/**
 * Streaming approximation coefficients cA_J, over n_ch interleaved channels.
 *
 * A cascade of J causal FIR low-pass + decimate-by-2 stages (dec_lo, F taps) with a delay line
 * of F samples per level and channel. It emits only boundary-free (interior) coefficients: those
 * whose whole dependency tree lies inside the samples seen so far, so no extension mode is
 * involved. The k-th output row (k = 0, 1, ... since init/reset) equals, for every channel,
 *
 *     pywt.wavedec(x[0:N], wavelet, level=J, mode=M)[0][first_index + k]
 *
 * for any N and any mode M other than periodization, as soon as N covers that coefficient's
 * support (which is when the stream emits it). first_index = m_J, with m_0 = 0 and
 * m_{l+1} = ceil((m_l + F - 2) / 2) (db3, J = 4: m = 2, 3, 4, 4). After the first output, one row
 * comes every 2^J input frames. Periodization aligns its filters differently and is not matched.
 *
 * Non-finite input: a NaN/Inf sample makes the outputs that depend on it non-finite; it leaves
 * the delay lines after at most F * 2^J frames, after which outputs are again exactly those of a
 * stream that never saw it (FIR: no state is corrupted for longer).
 */
#define EMGSS_DWT_STREAM_MAX_LEVELS 16u

/** State length: a double-written ring of 2F values per level and channel. */
#define EMGSS_DWT_STREAM_STATE_LEN(filter_len, levels, n_ch) \
    (2u * (size_t)(filter_len) * (size_t)(levels) * (size_t)(n_ch))

/** Most rows one emgss_dwt_stream_process call of n_frames frames can emit. */
#define EMGSS_DWT_STREAM_MAX_ROWS(n_frames, levels) (((size_t)(n_frames) >> (levels)) + 1u)

typedef struct emgss_dwt_stream_cfg {
    const emgss_wavelet *wavelet;  /**< borrowed; NULL = db3 */
    uint16_t n_ch;                 /**< channels, >= 1 */
    uint8_t levels;                /**< J, 1..EMGSS_DWT_STREAM_MAX_LEVELS */
} emgss_dwt_stream_cfg;

typedef struct emgss_dwt_stream {  /* private: use the functions below */
    const emgss_real *lo;
    emgss_real *state;
    size_t first_index;            /* read-only via emgss_dwt_stream_first_index */
    uint16_t n_ch;
    uint8_t f_len, levels;
    uint8_t pos[EMGSS_DWT_STREAM_MAX_LEVELS];    /* ring write position, 0..F-1 */
    uint8_t fill[EMGSS_DWT_STREAM_MAX_LEVELS];   /* inputs seen, saturating at F */
    uint8_t odd[EMGSS_DWT_STREAM_MAX_LEVELS];    /* parity of the next input's batch index */
    uint8_t odd0[EMGSS_DWT_STREAM_MAX_LEVELS];   /* that parity after reset (m_l mod 2) */
} emgss_dwt_stream;

/** Initialise (and reset) a stream.
 *  @param[in] cfg     scalars copied, wavelet borrowed.
 *  @param     state   [state_len] >= EMGSS_DWT_STREAM_STATE_LEN(F, levels, n_ch); borrowed.
 *  @return EMGSS_OK; EMGSS_EINVAL (s, cfg or state NULL, n_ch == 0, levels == 0 or >
 *          EMGSS_DWT_STREAM_MAX_LEVELS); EMGSS_ESIZE (state_len too small). */
emgss_status emgss_dwt_stream_init(emgss_dwt_stream *s, const emgss_dwt_stream_cfg *cfg,
                                   emgss_real *state, size_t state_len);

/** Back to just-initialised: delay lines zeroed, phase counters restarted. */
void emgss_dwt_stream_reset(emgss_dwt_stream *s);

/** Index in wavedec's cA_J of the stream's first output row (m_J above). */
size_t emgss_dwt_stream_first_index(const emgss_dwt_stream *s);

/** Push n_frames frames of n_ch interleaved samples; write each new cA_J row (n_ch values).
 *  @param[in]  in   [n_frames * n_ch].
 *  @param[out] out  [out_cap_rows * n_ch]; out_cap_rows >= EMGSS_DWT_STREAM_MAX_ROWS(n_frames,
 *                   levels) guarantees room (EMGSS_ASSERT); rows past the capacity are dropped.
 *  in and out must not overlap. Any split of a signal into calls gives bit-identical rows.
 *  @return rows written. Cost: <= 2 * F multiply-adds per frame and channel; no libm. */
size_t emgss_dwt_stream_process(emgss_dwt_stream *s, const emgss_real *in, size_t n_frames,
                                emgss_real *out, size_t out_cap_rows);

/* ------------------------------------------------------------------------------------------ */
/* WC feature                                                                                  */
/* ------------------------------------------------------------------------------------------ */

/**
 * The paper's wavelet-coefficient (WC) feature, streaming over interleaved channels:
 *
 *     WC_k[ch] = mean_i |cA_J[i]|,   cA_J = wavedec(x_ch[e_k - W : e_k], wavelet, J, mode)[0]
 *
 * with frames of frame_len samples (20 at 2 kHz, the paper's RMS frame), e_k = frame_len*(k+1)
 * the end (exclusive) of frame k counted from init/reset, and a trailing window of W =
 * window_len samples (default W = frame_len: the frame itself, as the paper does). Defaults:
 * db3, J = 4, symmetric mode. Optionally max_i |cA_J[i]| too. One row per frame.
 *
 * Before the first full window (e_k < W) the samples before the first input are taken as zero
 * (zero history): those rows are computed, not skipped; emgss_wc_first_full_row() says which row
 * is the first whose window is all real signal (0 when W <= frame_len).
 *
 * Window length trade-off. A 20-sample frame decomposed 4 levels with db3 (6 taps) is mostly
 * boundary extension: pywt's max level for 20 samples is 2, it warns at 4, and cA4's 5
 * coefficients are built largely from mirrored copies of the frame, so WC then behaves like a
 * smoothed mean absolute value of the frame rather than a 0-62 Hz band coefficient. A longer
 * trailing window (128 or 256 samples at 2 kHz: max level 4 / 5) gives a real low-band
 * coefficient, at the price of lag (the window's centre is W/2 samples behind the frame end:
 * 32 ms for W = 128 at 2 kHz) and of cost and memory proportional to W.
 *
 * Two computations, chosen once at init (emgss_wc_uses_matrix() says which):
 *
 * Matrix path (the usual one). cA_J of a window is a linear map of the window in every mode,
 * cA_J = M x with M of cA_len x W, so init precomputes M by pushing unit vectors through the
 * cascade below and stores, for each row, only its band: the columns [lo_k, lo_k + len_k) whose
 * samples cA_J[k] depends on (found by pushing a NaN through the cascade at each position).
 * Per frame and channel: sum_k len_k multiply-adds straight from the window ring (no copy, no
 * extension; db3, J = 4, W = 20: 100), channels 4 at a time, then |.|, sum and max over the
 * cA_len values. Taken when W <= EMGSS_WC_MATRIX_MAX_WINDOW and buf_len holds the band table,
 * the bands and the ring (emgss_wc_buf_len() gives a length that always does; EMGSS_WC_BUF_LEN
 * does for short windows: the default db3, J = 4 at W = 10 and W = 20 for 1..16 channels,
 * tested; not at W = 128 or 256, whose bands hold 640 and 1,248 values). A band has at
 * most (F-1)(2^J - 1) + 1 columns away from the window's ends, against F(2^J - 1) multiply-adds
 * per cA_J coefficient for the cascade (amortised), so whenever it fits this path does no more
 * arithmetic than the cascade, and none of its boundary work. Init costs 2W cascades, once
 * (x86-64 instructions: 0.09 M for W = 20, 1.3 M for W = 128, 4.1 M for W = 256).
 *
 * Cascade path (long windows in a short buffer, W > EMGSS_WC_MATRIX_MAX_WINDOW). Per frame and
 * channel: one copy of W samples plus about (W + F*J) * F multiply-adds (the low-pass branch of
 * wavedec, in pywt's order; details are not computed). The mean is summed the way numpy sums
 * (pairwise, 8 accumulators), so this path equals numpy.mean(abs(pywt.wavedec(...)[0])) to the
 * bit in the double build.
 *
 * Accuracy. The matrix path adds the same terms in another order (and M's entries are rounded
 * once), so it agrees with pywt to rounding, not to the bit: worst relative error over the 3
 * public and 10 extra reference cases 4.0e-15 (double; tolerance 1e-12) and 9.6e-7 (float;
 * tolerance 5e-5). Against a long-double evaluation of the same windows it is no less accurate
 * than pywt itself (worst 2.0e-15 vs pywt's 3.1e-15, W = 10..256; docs/modules/wavelet.md). Both paths are deterministic: the result for a
 * window depends on the window's samples only (not on the ring's rotation or the call split).
 * Work is fixed for a given cfg: no data-dependent loops. No libm beyond fabs.
 *
 * Memory: EMGSS_WC_BUF_LEN(n_ch, W) from the caller (always accepted), or more (emgss_wc_buf_len
 * for the matrix path). Matrix path: 2 cA_len + sum_k len_k + n_ch W elements are used (db3,
 * J = 4, W = 20, 8 ch: 10 + 100 + 160 = 270 of EMGSS_WC_BUF_LEN's 280); cascade path: n_ch W +
 * casc scratch. Nothing else; the object itself is a few pointers and counters.
 *
 * Non-finite input: a NaN/Inf sample makes the WC of its channel non-finite for the frames whose
 * window contains it, and nothing else: once it has left the window, results are bit-identical
 * to those of an object that never saw it (in both paths the row is a function of the window's
 * samples only; in the matrix path a sample only meets the rows whose band holds it).
 */

/** Caller buffer for emgss_wc_init that is always enough: the window ring (n_ch * window_len)
 *  plus the cascade's scratch for any built-in wavelet; the matrix path is taken in it when its
 *  bands fit (see above). window_len is the actual W (frame_len when cfg says 0). */
#define EMGSS_WC_BUF_LEN(n_ch, window_len) \
    ((size_t)(n_ch) * (size_t)(window_len) + EMGSS_DWT_SCRATCH_LEN(window_len, EMGSS_WAVELET_MAX_LEN))

/** Longest window W for which init builds the matrix (its cost is 2W cascades of W samples). */
#define EMGSS_WC_MATRIX_MAX_WINDOW 256u

/** Values per output row: n_ch means, then n_ch maxima when emit_max. */
#define EMGSS_WC_ROW_LEN(n_ch, emit_max) ((size_t)(n_ch) * ((emit_max) ? 2u : 1u))

typedef struct emgss_wc_cfg {
    uint16_t n_ch;                 /**< channels, >= 1 */
    uint32_t frame_len;            /**< samples per channel per feature frame (hop), >= 1 */
    uint32_t window_len;           /**< trailing window W in samples, 0 = frame_len */
    const emgss_wavelet *wavelet;  /**< borrowed; NULL = db3 */
    uint8_t levels;                /**< J, 0 = 4; 1..EMGSS_DWT_MAX_LEVELS */
    emgss_dwt_mode mode;           /**< extension mode; EMGSS_DWT_MODE_SYMMETRIC (0) is the default */
    uint8_t emit_max;              /**< 0: rows of n_ch means; 1: n_ch means then n_ch max |cA_J| */
} emgss_wc_cfg;

typedef struct emgss_wc {          /* private: use the functions below */
    const emgss_wavelet *w;
    emgss_real *ring;              /* [window_len * n_ch], interleaved by time */
    emgss_real *scratch;           /* cascade path: transform scratch; NULL otherwise */
    const emgss_real *band;        /* matrix path: [2 * cA_len] lo_k, len_k (exact integers) */
    const emgss_real *mat;         /* matrix path: [mat_len] the bands of M, row after row */
    size_t mat_len;
    size_t window_len, frame_len;
    size_t pos;                    /* next ring slot (time index) */
    size_t phase;                  /* samples into the current frame */
    size_t cA_len;                 /* length of cA_J for a W-sample window */
    size_t first_full;
    emgss_dwt_mode mode;
    uint16_t n_ch;
    uint8_t levels, emit_max;
    uint8_t matrix;                /* 1: matrix path, 0: cascade */
} emgss_wc;

/** cfg with the paper's defaults: db3, 4 levels, symmetric, window = frame, no maxima. */
void emgss_wc_cfg_default(emgss_wc_cfg *cfg, uint16_t n_ch, uint32_t frame_len);

/** A buffer length with which emgss_wc_init always takes the matrix path when W <=
 *  EMGSS_WC_MATRIX_MAX_WINDOW (it counts dense rows, cA_len * W, plus the ring and the init
 *  scratch; init may use less), and never less than EMGSS_WC_BUF_LEN(n_ch, W). Longer windows:
 *  EMGSS_WC_BUF_LEN. @return that length; 0 for a cfg emgss_wc_init rejects with EMGSS_EINVAL
 *  (or cfg NULL). O(levels). */
size_t emgss_wc_buf_len(const emgss_wc_cfg *cfg);

/** Initialise (and reset) a WC object. Chooses the path (see above) and, for the matrix path,
 *  builds M in buf: 2W cascades of a W-sample window (db3, J = 4, W = 20: about 0.1 M
 *  instructions), once.
 *  @param[in] cfg  scalars copied, wavelet borrowed.
 *  @param     buf  [buf_len] >= EMGSS_WC_BUF_LEN(n_ch, W); borrowed for the object's lifetime.
 *                  Only buf[0 .. buf_len) is written, whichever path.
 *  @return EMGSS_OK; EMGSS_EINVAL (w, cfg or buf NULL; n_ch == 0; frame_len == 0; levels >
 *          EMGSS_DWT_MAX_LEVELS; mode not an emgss_dwt_mode; e.g. frame_len = 0);
 *          EMGSS_ESIZE (buf_len < EMGSS_WC_BUF_LEN(n_ch, W)). */
emgss_status emgss_wc_init(emgss_wc *w, const emgss_wc_cfg *cfg, emgss_real *buf, size_t buf_len);

/** Back to just-initialised: zero history, frame phase 0 (M, if any, is kept). */
void emgss_wc_reset(emgss_wc *w);

/** 1 when init took the matrix path, 0 for the cascade. */
int emgss_wc_uses_matrix(const emgss_wc *w);

/** The matrix init built (matrix path; NULL for the cascade): *len values, cA_len pairs
 *  lo_k, len_k (exact integers: row k's band of window columns) then the bands' values, row
 *  after row, as emgss_wc_init_table takes them (emgss export-c stores it in the model). */
const emgss_real *emgss_wc_table(const emgss_wc *w, size_t *len);

/** Initialise (and reset) a WC object on the matrix path with a table emgss_wc_table gave
 *  for the same cfg (borrowed: it must outlive the object, e.g. a const in flash), so no
 *  matrix is built: no DWT code, and buf holds only the window ring.
 *  @param buf [buf_len] >= n_ch * W. @return EMGSS_OK; EMGSS_EINVAL (a NULL pointer, a cfg
 *  emgss_wc_init refuses, W > EMGSS_WC_MATRIX_MAX_WINDOW, or a table that is not one for
 *  this cfg: its length, a band not of integers inside the window); EMGSS_ESIZE. The values
 *  are not checked (the seal of the estimator's cfg covers them, estimator.h). O(cA_len). */
emgss_status emgss_wc_init_table(emgss_wc *w, const emgss_wc_cfg *cfg, const emgss_real *table, size_t table_len,
                                 emgss_real *buf, size_t buf_len);

/** The window ring when W == frame_len (the paper's WC), else NULL: frame_len * n_ch elements,
 *  interleaved by time, sample i of every frame (counted from init/reset) in row i. A caller
 *  may write a frame's samples straight into their rows and pass in = ring + i n_ch (i the
 *  frame's samples pushed so far) to emgss_wc_process, which then copies nothing: the same
 *  rows, without a frame buffer of the caller's own (the estimator does). */
emgss_real *emgss_wc_frame_ring(emgss_wc *w);

/** Stored elements of M's bands (sum_k len_k = multiply-adds per frame and channel); 0 for the
 *  cascade path. */
size_t emgss_wc_matrix_len(const emgss_wc *w);

/** Length of cA_J per window (5 for db3, 4 levels, W = 20; 12 for W = 128). */
size_t emgss_wc_ca_len(const emgss_wc *w);

/** Index (from init/reset) of the first row whose window holds no zero history:
 *  ceil(W / frame_len) - 1. */
size_t emgss_wc_first_full_row(const emgss_wc *w);

/** Most rows one call with n_frames frames can write: floor(n_frames / frame_len) + 1 (at most
 *  that; exactly the number of frame ends crossed). */
#define EMGSS_WC_MAX_ROWS(n_frames, frame_len) ((size_t)(n_frames) / (size_t)(frame_len) + 1u)

/**
 * Push n_frames sample frames (time steps of n_ch interleaved values); at every completed
 * feature frame write one row of EMGSS_WC_ROW_LEN(n_ch, emit_max) values.
 * @param[in]  in   [n_frames * n_ch].
 * @param[out] out  [out_cap_rows * row_len]. Room for EMGSS_WC_MAX_ROWS(n_frames, frame_len)
 *                  rows guarantees nothing is lost (EMGSS_ASSERT on overflow); rows past
 *                  out_cap_rows are computed and dropped.
 * in and out must not overlap; in may be the ring itself (emgss_wc_frame_ring). Any split of
 * a signal into calls gives bit-identical rows.
 * Cost per frame: the copy of frame_len * n_ch samples into the ring (memcpy runs), then per
 * channel sum_k len_k multiply-adds (matrix path) or the cascade above. Measured with
 * bench/run_bench.sh (x86-64, gcc 12 -O3, callgrind): 8 ch, 2 kHz, W = 20: 2,574 instructions
 * per frame (the cascade: 19,208); 4 ch, 1 kHz, W = 10: 1,135 (9,100). See docs/modules/wavelet.md.
 * @return rows written.
 */
size_t emgss_wc_process(emgss_wc *w, const emgss_real *in, size_t n_frames, emgss_real *out,
                        size_t out_cap_rows);

#ifdef __cplusplus
}
#endif
#endif
