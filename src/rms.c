/* SPDX-License-Identifier: MIT */
/* rms.c: RMS with the N-1 denominator (eq. 15), pure and streaming per frame (eq. 16). */
#include "emgss/rms.h"

#include <math.h>
#include "internal/check.h"
#include "internal/math.h"
#include "internal/attr.h"

emgss_real emgss_rms(const emgss_real *x, size_t n)
{
    EMGSS_ASSERT(x != NULL && n >= 2);
    if (n < 2) return EMGSS_R(0);
    /* Plain left-to-right summation, the same order the streaming object uses, so that
     * emgss_rms() of one frame equals the object's row bit for bit. */
    emgss_real s = EMGSS_R(0);
    for (size_t i = 0; i < n; i++) s += x[i] * x[i];
    return emgss_sqrt(s / (emgss_real)(n - 1));  /* eq. 15: 1/(N-1), not 1/N */
}

void emgss_rms_cfg_default(emgss_rms_cfg *cfg)
{
    EMGSS_ASSERT(cfg != NULL);
    if (!cfg) return;
    cfg->n_ch = 1;
    cfg->frame_len = 0;
    cfg->fs_hz = 2000.0;
    cfg->frame_s = 0.01;
}

emgss_status emgss_rms_frame_len_of(const emgss_rms_cfg *cfg, size_t *frame_len)
{
    if (!cfg || !frame_len) return EMGSS_EINVAL;
    if (cfg->frame_len != 0) {
        if (cfg->frame_len < 2 || cfg->frame_len > EMGSS_RMS_MAX_FRAME_LEN) return EMGSS_EINVAL;
        *frame_len = cfg->frame_len;
        return EMGSS_OK;
    }
    /* eq. 16: N = T_win / T_emg = fs * T_win. Computed in double at init only. The product of
     * two decimal-looking doubles is not always an exact integer (2000 * 0.01 is 20, 1500 *
     * 0.07 is 105.00000000000001), so "integer" means within 1e-9 relative; anything further off
     * (1024 Hz x 10 ms = 10.24 samples) is refused rather than rounded. */
    const double fs = cfg->fs_hz, t = cfg->frame_s;
    if (!(isfinite(fs) && fs > 0.0 && isfinite(t) && t > 0.0)) return EMGSS_EINVAL;
    const double p = fs * t;
    if (!(p >= 1.5 && p <= (double)EMGSS_RMS_MAX_FRAME_LEN + 0.5)) return EMGSS_EINVAL;
    const double r = floor(p + 0.5);
    if (fabs(p - r) > 1e-9 * r) return EMGSS_EINVAL;
    *frame_len = (size_t)r;
    return EMGSS_OK;
}

EMGSS_COLD emgss_status emgss_rms_init(emgss_rms_win *obj, const emgss_rms_cfg *cfg, emgss_real *state,
                            size_t state_len)
{
    if (!obj || !cfg || !state || cfg->n_ch == 0) return EMGSS_EINVAL;
    size_t n = 0;
    const emgss_status st = emgss_rms_frame_len_of(cfg, &n);
    if (st != EMGSS_OK) return st;
    if (state_len < EMGSS_RMS_STATE_LEN(cfg->n_ch)) return EMGSS_ESIZE;
    obj->acc = state;
    obj->n_ch = cfg->n_ch;
    obj->frame_len = n;
    obj->den = (emgss_real)(n - 1);
    emgss_rms_reset(obj);
    return EMGSS_OK;
}

void emgss_rms_reset(emgss_rms_win *obj)
{
    EMGSS_ASSERT(obj != NULL && obj->acc != NULL);
    for (size_t c = 0; c < obj->n_ch; c++) obj->acc[c] = EMGSS_R(0);
    obj->pos = 0;
}

void emgss_rms_copy_state(emgss_rms_win *dst, const emgss_rms_win *src)
{
    EMGSS_ASSERT(dst && src && dst->n_ch == src->n_ch && dst->frame_len == src->frame_len);
    if (dst == src) return;
    for (size_t c = 0; c < dst->n_ch; c++) dst->acc[c] = src->acc[c];
    dst->pos = src->pos;
}

size_t emgss_rms_rows_for(const emgss_rms_win *obj, size_t n_frames)
{
    EMGSS_ASSERT(obj != NULL);
    /* pos < N, so pos + n_frames only overflows for n_frames near SIZE_MAX: split the sum. */
    return n_frames / obj->frame_len + (obj->pos + n_frames % obj->frame_len) / obj->frame_len;
}

/* One frame of n_ch samples into the pending sums; on frame completion write the RMS row
 * (if row != NULL) and restart the sums. Returns 1 when a frame completed. Restarting the sum
 * every frame keeps the rounding error of each row at O(N eps) however long the stream runs. */
static int feed(emgss_rms_win *obj, const emgss_real *x, emgss_real *row)
{
    emgss_real *acc = obj->acc;
    const size_t n_ch = obj->n_ch;
    for (size_t c = 0; c < n_ch; c++) acc[c] += x[c] * x[c];
    if (++obj->pos < obj->frame_len) return 0;
    /* x (== row when in-place) has been fully read above. */
    for (size_t c = 0; c < n_ch; c++) {
        if (row) row[c] = emgss_sqrt(acc[c] / obj->den);  /* eq. 15 */
        acc[c] = EMGSS_R(0);
    }
    obj->pos = 0;
    return 1;
}

size_t emgss_rms_process(emgss_rms_win *obj, const emgss_real *in, size_t n_frames, emgss_real *out,
                         size_t out_cap_rows)
{
    EMGSS_ASSERT(obj != NULL && (n_frames == 0 || in != NULL));
    EMGSS_ASSERT(out_cap_rows >= emgss_rms_rows_for(obj, n_frames));
    EMGSS_ASSERT(out != NULL || out_cap_rows == 0);
    const size_t n_ch = obj->n_ch, N = obj->frame_len;
    emgss_real *acc = obj->acc;
    size_t rows = 0, k = 0;
    while (k < n_frames) {
        /* the samples up to the end of the pending frame into the sums: what feed() does, a
         * run at a time (each channel's squares summed in the same order: bit-identical) */
        size_t run = N - obj->pos;
        if (run > n_frames - k) run = n_frames - k;
        const emgss_real *x = in + k * n_ch;
        for (size_t i = 0; i < run; i++, x += n_ch)
            for (size_t c = 0; c < n_ch; c++) acc[c] += x[c] * x[c];
        k += run;
        obj->pos += run;
        if (obj->pos < N) break;
        /* row r of the output lies over input rows < k, all read (in-place safe) */
        emgss_real *row = rows < out_cap_rows ? out + rows * n_ch : NULL;
        for (size_t c = 0; c < n_ch; c++) {
            if (row) row[c] = emgss_sqrt(acc[c] / obj->den);  /* eq. 15 */
            acc[c] = EMGSS_R(0);
        }
        obj->pos = 0;
        rows++;
    }
    return rows;
}

int emgss_rms_step(emgss_rms_win *obj, const emgss_real *frame, emgss_real *out_row)
{
    EMGSS_ASSERT(obj != NULL && frame != NULL && out_row != NULL);
    return feed(obj, frame, out_row);
}
