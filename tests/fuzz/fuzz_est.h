/* SPDX-License-Identifier: MIT */
/* fuzz_est.h: run an accepted estimator configuration on finite input and check the output. */
#ifndef EMGSS_FUZZ_EST_H
#define EMGSS_FUZZ_EST_H

#include "emgss/estimator.h"
#include "fuzz_common.h"

static inline int fz_finite(emgss_real v) { return isfinite((double)v); }

/* Checks one output row: everything finite, angle inside the limits, variances >= 0, the
 * channel masks inside n_ch. */
static inline void fz_check_out(const emgss_est_cfg *c, const emgss_est_out *o)
{
    const uint32_t chmask = c->n_ch >= 32 ? 0xFFFFFFFFu : ((1u << c->n_ch) - 1u);
    for (unsigned j = 0; j < c->n_joints; j++) {
        FZ_CHECK(fz_finite(o->angle_rad[j]) && fz_finite(o->vel_rad_s[j]) && fz_finite(o->acc_rad_s2[j]));
        FZ_CHECK(fz_finite(o->angle_var[j]) && fz_finite(o->vel_var[j]) && fz_finite(o->acc_var[j]));
        FZ_CHECK(o->angle_var[j] >= 0 && o->vel_var[j] >= 0 && o->acc_var[j] >= 0);
        FZ_CHECK(o->angle_rad[j] >= c->theta_min_rad[j] && o->angle_rad[j] <= c->theta_max_rad[j]);
        if (o->flags & EMGSS_EST_FLAG_RIDGE_VALID) FZ_CHECK(fz_finite(o->ridge_angle_rad[j]));
    }
    FZ_CHECK(fz_finite(o->nis));
    FZ_CHECK((o->ch_in_use & ~chmask) == 0 && (o->ch_flat & ~chmask) == 0);
    FZ_CHECK((o->ch_saturated & ~chmask) == 0 && (o->ch_nonfinite & ~chmask) == 0);
}

/* init with an exact-size buffer; if accepted, n_frames frames of finite input (amplitude
 * amp, from the bytes or a fixed pattern when they run out) must give finite rows.
 * Returns the init status. */
static inline emgss_status fz_run_est(const emgss_est_cfg *c, fz_bytes *b, size_t n_frames, double amp)
{
    /* F1 (fs_hz * frame_s converted before validation) is fixed in emgss_est_buf_len: the
     * regression inputs regress_est_buf_len_* run unguarded. */
    size_t bl = emgss_est_buf_len(c);
    if (bl > ((size_t)64 << 20)) return EMGSS_ESIZE; /* a valid but huge window: too big to fuzz */
    emgss_est *est = malloc(sizeof *est);
    emgss_real *buf = malloc((bl ? bl : 1) * sizeof *buf);
    FZ_CHECK(est && buf);
    emgss_status st = emgss_est_init(est, c, buf, bl);
    if (st == EMGSS_OK) {
        FZ_CHECK(bl > 0);
        FZ_CHECK(est->frame_len >= 1 && est->n_state == emgss_est_state_len(c) && est->n_meas == emgss_est_meas_len(c));
        const size_t rows = n_frames * est->frame_len;
        const size_t n_in = rows * c->n_ch;
        emgss_real *in = malloc(n_in * sizeof *in);
        emgss_est_out *out = malloc((n_frames + 1) * sizeof *out);
        FZ_CHECK(in && out);
        for (size_t i = 0; i < n_in; i++) {
            double v = b->n >= 2 ? fz_sample(b, amp) : amp * sin(0.37 * (double)i) * cos(0.011 * (double)i);
            in[i] = (emgss_real)v;
        }
        size_t want = emgss_est_rows_for(est, rows);
        FZ_CHECK(want == n_frames);
        size_t got = emgss_est_process(est, in, rows, out, n_frames + 1);
        FZ_CHECK(got == n_frames);
        for (size_t k = 0; k < got; k++) {
            FZ_CHECK(out[k].frame == k);
            fz_check_out(c, &out[k]);
        }
        /* a load change (if IRL) and a reset keep it sane */
        (void)emgss_est_set_load(est, 1.5);
        emgss_est_reset(est);
        got = emgss_est_process(est, in, rows / 2 + 1, out, n_frames + 1);
        for (size_t k = 0; k < got; k++) fz_check_out(c, &out[k]);
        free(in);
        free(out);
    } else {
        FZ_CHECK(st == EMGSS_EINVAL || st == EMGSS_ESIZE || st == EMGSS_ENUMERIC || st == EMGSS_EUNSTABLE);
    }
    free(buf);
    free(est);
    return st;
}

#endif
