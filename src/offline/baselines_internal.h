/* SPDX-License-Identifier: MIT */
/* baselines_internal.h: shared steps of the Table IV baselines (baselines.c, grnn.c, mlp.c; emgss_offline internal). */
#ifndef EMGSS_OFFLINE_BASELINES_INTERNAL_H
#define EMGSS_OFFLINE_BASELINES_INTERNAL_H

#include "emgss/baselines.h"

/* The fit's RNG: splitmix64 (splitmix.h), state in the caller. */
typedef struct emgss__bl_rng {
    uint64_t s;
} emgss__bl_rng;
/* Uniform in [0, 1). */
double emgss__bl_uniform(emgss__bl_rng *r);
/* Uniform in 0..n-1 (n >= 1). */
size_t emgss__bl_below(emgss__bl_rng *r, size_t n);

/* The training rows of a fit: row i is frame frame[i] of sequence seq[i]; X [n * n_in] the
 * standardised inputs (NARX: window then teacher-forced feedback), Y [n * n_y] standardised
 * targets; seg0[i] the first frame of the run of finite-target frames that holds it. */
typedef struct emgss__bl_rows {
    size_t n;
    size_t *seq, *frame, *seg0;
    double *X, *Y;
} emgss__bl_rows;

/* The standardised window of frame k of s into row[L n_x]: 0 when k < span or a value is
 * not finite. */
int emgss__bl_window(const emgss_bl_model *m, const emgss_bl_seq *s, size_t k, double *row);
/* NARX feedback columns fb[n_fb n_y] of a row at frame k whose run starts at seg0 (>= base):
 * hist of frame k - d f for k - d f >= seg0, else y0 (standardised); hist holds frame j at
 * hist[(j - base) n_y]. */
void emgss__bl_feedback(const emgss_bl_model *m, const double *hist, size_t base, size_t k, size_t seg0,
                        const double *y0, double *fb);

/* GRNN: the spread (CV or cfg) and the kept rows into m. */
emgss_status emgss__bl_grnn_fit(emgss_bl_model *m, const emgss_bl_seq *seq, size_t n_seq, const emgss__bl_rows *r);
/* GRNN prediction of one standardised row into out[n_y] (standardised). */
void emgss__bl_grnn_eval(const emgss_bl_model *m, const double *row, double *out);

/* BPNN / NARX: the network's weights into m (m->w allocated here). */
emgss_status emgss__bl_mlp_fit(emgss_bl_model *m, const emgss_bl_seq *seq, size_t n_seq, emgss__bl_rows *r);
/* The network w on one row: out[n_y] (standardised); hid[H] scratch. */
void emgss__bl_mlp_eval(const emgss_bl_model *m, const double *w, const double *row, double *hid, double *out);
/* NARX closed loop over frames [lo, hi) of s with weights w from y0s (standardised):
 * pred[(hi - lo) n_y] standardised (NaN where the window is incomplete), hist[(hi - lo) n_y]
 * the fed-back values (the last finite prediction where pred is NaN). */
void emgss__bl_narx_run(const emgss_bl_model *m, const double *w, const emgss_bl_seq *s, size_t lo, size_t hi,
                        const double *y0s, double *pred, double *hist);

#endif
