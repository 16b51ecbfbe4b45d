/* SPDX-License-Identifier: MIT */
/* rms.h: root mean square with the N-1 denominator (paper eq. 15), pure and per frame. */
#ifndef EMGSS_RMS_H
#define EMGSS_RMS_H

/**
 * @file
 * Root mean square of an sEMG frame, as the paper's measurement feature (Xi et al. 2021,
 * eqs. 15-16):
 *
 *     X_rms = sqrt( (1/(N-1)) * sum_{i=0}^{N-1} x_i^2 ),      N = T_win / T_emg = fs * T_win
 *
 * Note the N-1 (not N): the RMS of a constant c is |c| * sqrt(N/(N-1)), not |c|.
 *
 * Two forms:
 * - emgss_rms(): pure, over one contiguous array.
 * - emgss_rms_*: a streaming object over interleaved channels ([t0c0 t0c1 .. t1c0 ..]) that
 *   cuts the stream into consecutive, non-overlapping frames of N samples per channel and emits
 *   one feature row (n_ch values) per completed frame. Frames never straddle a reset; a
 *   trailing partial frame stays pending inside the object until more samples arrive.
 *
 * Frame length. N is given either directly (cfg.frame_len, in samples) or as
 * fs_hz * frame_s (20 samples at 2000 Hz with 10 ms frames, 10 at 1000 Hz). A rate and period
 * whose product is not an integer (within 1e-9 relative: 1024 Hz x 10 ms = 10.24) is
 * REFUSED with EMGSS_EINVAL; nothing is rounded silently. N must be in
 * [2, EMGSS_RMS_MAX_FRAME_LEN].
 *
 * Accuracy. The sum of squares is restarted at every frame (it is never a running sum with
 * subtraction), so rounding does not accumulate across frames: the relative error of one
 * frame's RMS is at most about (N/2 + 2) eps of emgss_real (recursive summation of N
 * non-negative terms, then one division and one sqrt). In the float build with N = 20 that is
 * about 1.4e-6, usually much less.
 *
 * Non-finite samples. A NaN sample makes that frame's RMS NaN for its channel only, a +-Inf
 * sample makes it +Inf; the sum restarts at the next frame, which is clean again. No check is
 * made per sample (IEEE arithmetic carries the NaN), so the cost is the same for any input.
 *
 * Outputs of emgss_rms_process() and emgss_rms_step() do not depend on how the stream is cut
 * into blocks: they are bit-identical for any split, and bit-identical to emgss_rms() applied
 * to each channel of each frame (the same summation order is used).
 */

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Largest frame length, in samples (float represents N-1 exactly up to here). */
#define EMGSS_RMS_MAX_FRAME_LEN 16777216u
/** Length, in elements, of the state buffer for n_ch channels (one partial sum per channel). */
#define EMGSS_RMS_STATE_LEN(n_ch) ((size_t)(n_ch))
/** An upper bound on the feature rows that one emgss_rms_process() call over n_frames frames
 *  can return, whatever the object's pending partial frame: floor(n_frames / frame_len) + 1. */
#define EMGSS_RMS_ROWS_MAX(n_frames, frame_len) ((size_t)(n_frames) / (size_t)(frame_len) + 1u)

/**
 * Root mean square of x[0..n-1] with the N-1 denominator of eq. 15:
 * sqrt(sum x_i^2 / (n - 1)).
 * @param[in] x  n samples (any finite or non-finite values; NaN gives NaN, Inf gives +Inf)
 * @param[in] n  number of samples, n >= 2 (EMGSS_ASSERT; in Release n < 2 returns 0)
 * @return the RMS, >= 0.
 * Cost: n multiply-adds, one division, one sqrt.
 */
emgss_real emgss_rms(const emgss_real *x, size_t n);

/** Configuration of the streaming per-frame RMS. Fill it, or start from emgss_rms_cfg_default(). */
typedef struct emgss_rms_cfg {
    uint16_t n_ch;      /**< channels per frame (interleaved), >= 1 */
    size_t frame_len;   /**< N in samples, 2..EMGSS_RMS_MAX_FRAME_LEN; 0 = compute fs_hz*frame_s */
    double fs_hz;       /**< sampling rate in Hz, finite > 0 (used only when frame_len == 0) */
    double frame_s;     /**< frame period T_win in s, finite > 0 (used only when frame_len == 0) */
} emgss_rms_cfg;

/** Streaming per-frame RMS (non-overlapping windows = frames). Declared here so it can be static or on the stack; the fields are
 *  private except where marked read-only. A struct copy shares its state buffer. */
typedef struct emgss_rms_win {
    emgss_real *acc;    /* [n_ch] sums of squares of the pending frame */
    emgss_real den;     /* N - 1 */
    size_t frame_len;   /**< read-only: N, samples per channel per frame */
    size_t pos;         /* samples of the pending frame already summed, 0..N-1 */
    uint16_t n_ch;      /**< read-only: channels */
} emgss_rms_win;

/** Defaults: n_ch = 1, frame_len = 0 (derive it), fs_hz = 2000, frame_s = 0.01 (N = 20, the
 *  paper's 100 Hz feature rate). @param[out] cfg filled; never fails. */
void emgss_rms_cfg_default(emgss_rms_cfg *cfg);

/**
 * The frame length a configuration gives, validating it the same way emgss_rms_init() does.
 * @param[in]  cfg        configuration
 * @param[out] frame_len  N on success (untouched on failure)
 * @return EMGSS_OK;
 *         EMGSS_EINVAL: cfg or frame_len NULL; frame_len == 1 or > EMGSS_RMS_MAX_FRAME_LEN;
 *         frame_len == 0 and fs_hz or frame_s not finite > 0 (e.g. fs_hz = 0), or
 *         fs_hz*frame_s not an integer (e.g. 1024 Hz x 0.01 s = 10.24), or the product < 2
 *         (100 Hz x 0.01 s = 1) or > EMGSS_RMS_MAX_FRAME_LEN.
 * n_ch is not looked at. Cost: O(1), computes in double.
 */
emgss_status emgss_rms_frame_len_of(const emgss_rms_cfg *cfg, size_t *frame_len);

/**
 * Initialise the streaming RMS. Copies the scalars of cfg; borrows state.
 * @param[out] obj        the object
 * @param[in]  cfg        configuration (may be a temporary)
 * @param[in]  state      caller buffer of at least EMGSS_RMS_STATE_LEN(cfg->n_ch) elements;
 *                        must outlive obj; nothing past that length is touched
 * @param[in]  state_len  its length in elements
 * @return EMGSS_OK (state zeroed, no pending samples);
 *         EMGSS_EINVAL: obj, cfg or state NULL; n_ch == 0; any frame length error of
 *         emgss_rms_frame_len_of() (e.g. fs_hz = 1024, frame_s = 0.01);
 *         EMGSS_ESIZE: state_len < EMGSS_RMS_STATE_LEN(n_ch) (e.g. 1 for n_ch = 2).
 * On failure obj and state are not modified. Cost: O(n_ch).
 */
emgss_status emgss_rms_init(emgss_rms_win *obj, const emgss_rms_cfg *cfg, emgss_real *state,
                            size_t state_len);

/** Back to the just-initialised state: the pending partial frame is discarded.
 *  Cost: O(n_ch). */
void emgss_rms_reset(emgss_rms_win *obj);

/** Copy the running state (pending sums and position) of src into dst; both must have been
 *  initialised with the same n_ch and frame length (EMGSS_ASSERT). */
void emgss_rms_copy_state(emgss_rms_win *dst, const emgss_rms_win *src);

/**
 * The number of feature rows the next emgss_rms_process() over n_frames frames will return:
 * floor((pending + n_frames) / N). Use it (or EMGSS_RMS_ROWS_MAX) to size out.
 * Cost: O(1).
 */
size_t emgss_rms_rows_for(const emgss_rms_win *obj, size_t n_frames);

/**
 * Feed n_frames interleaved frames; write one row of n_ch RMS values for every frame of N
 * samples that completes.
 * @param[in,out] obj           initialised object
 * @param[in]     in            n_frames * n_ch samples, interleaved
 * @param[in]     n_frames      frames (time steps) in `in`, any number including 0
 * @param[out]    out           out_cap_rows * n_ch values; row r = the r-th completed frame
 * @param[in]     out_cap_rows  capacity of out in rows; must be >= emgss_rms_rows_for(obj,
 *                              n_frames) (EMGSS_ASSERT; in Release, rows beyond the capacity
 *                              are computed and dropped, never written out of bounds)
 * @return the number of rows completed (= emgss_rms_rows_for(obj, n_frames) before the call).
 * Aliasing: out == in is allowed (a row is written only after the samples it overwrites have
 * been read); other overlaps are not.
 * Cost: one multiply-add per sample; one division and one sqrt per channel per row; no
 * branches on data.
 */
size_t emgss_rms_process(emgss_rms_win *obj, const emgss_real *in, size_t n_frames, emgss_real *out,
                         size_t out_cap_rows);

/**
 * Feed one interleaved frame (n_ch samples, one time step).
 * @param[in]  frame    n_ch samples
 * @param[out] out_row  n_ch values, written only when a frame completes (may equal frame)
 * @return 1 when a frame completed and out_row holds its RMS, else 0.
 * Same arithmetic as emgss_rms_process(); the two can be mixed freely.
 */
int emgss_rms_step(emgss_rms_win *obj, const emgss_real *frame, emgss_real *out_row);

#ifdef __cplusplus
}
#endif
#endif
