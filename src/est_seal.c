/* SPDX-License-Identifier: MIT */
/* est_seal.c: the fingerprint of an estimator configuration (estimator.h, emgss_est_cfg_fingerprint):
 * a CRC-32 of every value `emgss export-c` writes, in an order and a byte form that do not depend
 * on the build's capacities, struct layout or byte order, so that the host that checked a model
 * and the firmware that runs it compute the same number. */
#include "emgss/estimator.h"

#include <stddef.h>
#include <string.h>

#include "internal/attr.h"

typedef struct crc_acc {
    uint32_t h;
    int as_float;   /* emgss_real values hashed as float bits (1) or double bits (0) */
} crc_acc;

/* CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320) of v's bytes, least significant
 * first: four bits per step from a 16-entry table (64 B of flash; a bit at a time is 4 times
 * slower, a byte table 1 KB). */
static const uint32_t crc_nibble[16] = {
    0x00000000u, 0x1DB71064u, 0x3B6E20C8u, 0x26D930ACu, 0x76DC4190u, 0x6B6B51F4u, 0x4DB26158u, 0x5005713Cu,
    0xEDB88320u, 0xF00F9344u, 0xD6D6A3E8u, 0xCB61B38Cu, 0x9B64C2B0u, 0x86D3D2D4u, 0xA00AE278u, 0xBDBDF21Cu};

static void put_u32(crc_acc *a, uint32_t v)
{
    uint32_t h = a->h ^ v;
    for (unsigned i = 0; i < 8u; i++) h = (h >> 4) ^ crc_nibble[h & 15u];
    a->h = h;
}

static void put_f64(crc_acc *a, double v)
{
    uint64_t u;
    memcpy(&u, &v, sizeof u);
    put_u32(a, (uint32_t)u);
    put_u32(a, (uint32_t)(u >> 32));
}

static void put_reals(crc_acc *a, const emgss_real *v, size_t n)
{
    for (size_t i = 0; i < n; i++) {
#if EMGSS_REAL_IS_FLOAT
        uint32_t u;
        memcpy(&u, &v[i], sizeof u);
        put_u32(a, u);
#else
        if (a->as_float) {
            const float f = (float)v[i];
            uint32_t u;
            memcpy(&u, &f, sizeof u);
            put_u32(a, u);
        } else {
            put_f64(a, v[i]);
        }
#endif
    }
}

static void put_f64s(crc_acc *a, const double *v, size_t n)
{
    for (size_t i = 0; i < n; i++) put_f64(a, v[i]);
}

/* the runs of consecutive double fields hashed by put_f64s */
_Static_assert(offsetof(emgss_est_cfg, frame_s) == offsetof(emgss_est_cfg, fs_hz) + sizeof(double) &&
                   offsetof(emgss_est_cfg, notch_q) == offsetof(emgss_est_cfg, bp_lo_hz) + 3u * sizeof(double) &&
                   offsetof(emgss_est_cfg, act_g2) == offsetof(emgss_est_cfg, act_g1) + sizeof(double) &&
                   offsetof(emgss_est_cfg, ukf_kappa) == offsetof(emgss_est_cfg, ukf_alpha) + 2u * sizeof(double),
               "emgss_est_cfg: the double runs hashed by put_f64s");

_Static_assert(offsetof(emgss_dyn_pair, s4) == offsetof(emgss_dyn_pair, s0) + 4u * sizeof(emgss_real) &&
                   offsetof(emgss_dyn_pair, s4x) == offsetof(emgss_dyn_pair, sx1) + 3u * sizeof(emgss_real),
               "emgss_dyn_pair: s0..s4 and sx1..s4x hashed as runs");

/* The joint model: pairs, joints, channels (the coefficients the file and the header write:
 * n_feat rows of 6, or 12 for a two-joint channel). */
static void put_model(crc_acc *a, const emgss_est_cfg *c)
{
    put_u32(a, c->n_joints);
    put_u32(a, c->n_pairs);
    for (unsigned p = 0; p < c->n_pairs; p++) {
        const emgss_dyn_pair *q = &c->pairs[p];
        put_u32(a, (uint32_t)q->muscle | (uint32_t)q->joint << 8 | (uint32_t)q->coupled << 16 |
                       (uint32_t)q->other_joint << 24);
        put_reals(a, &q->s0, 5);    /* s0..s4 and sx1..s4x: consecutive (asserted above) */
        put_reals(a, &q->sx1, 4);
    }
    for (unsigned j = 0; j < c->n_joints; j++) {
        put_reals(a, &c->joints[j].s5, 1);
        put_reals(a, &c->joints[j].damping_per_s, 1);
    }
    for (unsigned ch = 0; ch < c->n_ch; ch++) {
        const emgss_dyn_channel *d = &c->channels[ch];
        const size_t nc = d->n_joints == 2 ? EMGSS_DYN_CH_NCOEF : EMGSS_DYN_CH_NCOEF / 2u;
        put_u32(a, (uint32_t)d->n_joints | (uint32_t)d->joint[0] << 8 | (uint32_t)d->joint[1] << 16 |
                       (uint32_t)d->n_feat << 24);
        for (unsigned f = 0; f < d->n_feat && f < EMGSS_DYN_MAX_FEAT; f++) put_reals(a, d->c[f], nc);
    }
    put_reals(a, c->act_gain_per_kg, c->n_ch);
    put_reals(a, c->s5_per_kg, c->n_joints);
    put_reals(a, c->damping_per_kg, c->n_joints);
    put_u32(a, (uint32_t)c->integrator);
}

/* The read-outs (ridge.h): the weights they use. */
static void put_ridge(crc_acc *a, const emgss_est_cfg *c)
{
    const emgss_ridge_cfg *r = &c->ridge;
    const size_t n_in = (size_t)c->n_ch * c->n_feat, nw = 1u + (size_t)r->n_lags * n_in;
    put_u32(a, (uint32_t)r->n_lags | (uint32_t)r->lag_step << 8 | (uint32_t)r->vel << 16 |
                   (uint32_t)r->n_quad << 24);
    put_u32(a, r->pad);
    put_reals(a, &r->gate, 1);
    put_reals(a, r->var_rad2, c->n_joints);
    put_reals(a, r->vel_var, c->n_joints);
    if (!r->n_lags) return;
    for (unsigned j = 0; j < c->n_joints; j++) {
        put_reals(a, r->w[j], nw);
        if (r->vel) put_reals(a, r->wv[j], nw);
        put_reals(a, r->wq[j], (size_t)r->n_quad * n_in);
    }
    /* the kernel angle read-out (kread.h), only when on: a cfg without it hashes as before */
    const emgss_kread_cfg *k = &c->kread;
    if (!k->n_k || (size_t)k->n_lags * n_in > EMGSS_KREAD_MAX_DIM) return;
    const size_t dim = (size_t)k->n_lags * n_in;
    put_u32(a, (uint32_t)k->n_k | (uint32_t)k->n_lags << 8 | (uint32_t)k->lag_step << 16);
    put_reals(a, k->wt, dim);
    put_reals(a, k->b, k->n_k);
    for (unsigned p = 0; p < k->n_k; p++) {
        put_reals(a, k->c[p], dim);
        put_reals(a, k->y[p], c->n_joints);
    }
}

EMGSS_COLD uint32_t emgss_est_cfg_fingerprint(const emgss_est_cfg *c, int as_float)
{
#if EMGSS_REAL_IS_FLOAT
    if (!as_float) return 0;   /* a float build holds no double emgss_real to hash */
#endif
    if (!c || emgss_est_frame_len(c) == 0) return 0;   /* the structure: counts within capacity */
    crc_acc a = {0xFFFFFFFFu, as_float != 0};
    const size_t n = emgss_est_state_len(c), m = emgss_est_meas_len(c);
    put_u32(&a, c->version);
    put_u32(&a, (uint32_t)c->input);
    put_u32(&a, c->n_ch);
    put_u32(&a, (uint32_t)c->bp_order | (uint32_t)c->n_feat << 8 | (uint32_t)c->irl_enabled << 16 |
                    (uint32_t)c->open_loop << 24);
    put_u32(&a, c->wc_window);
    put_u32(&a, (uint32_t)c->act_delay_frames | (uint32_t)c->fault_hold_frames << 16);
    put_u32(&a, (uint32_t)c->sigma_mode);
    put_f64s(&a, &c->fs_hz, 2);          /* fs_hz, frame_s */
    put_f64s(&a, &c->bp_lo_hz, 4);       /* bp_lo_hz, bp_hi_hz, notch_hz, notch_q */
    put_f64(&a, c->load_kg);
    put_f64s(&a, &c->act_g1, 2);         /* act_g1, act_g2 */
    put_f64(&a, c->act_shape);
    put_f64s(&a, &c->ukf_alpha, 3);      /* ukf_alpha, ukf_beta, ukf_kappa */
    put_u32(&a, (uint32_t)c->bp_n_sec | (uint32_t)c->notch_designed << 8);
    if (c->bp_n_sec <= EMGSS_SOS_MAX_SEC) put_reals(&a, c->bp_sos, EMGSS_SOS_COEF_LEN(c->bp_n_sec));
    if (c->notch_designed) put_reals(&a, c->notch_sos, EMGSS_SOS_COEF_LEN(1));
    put_u32(&a, c->wc_table_len);
    put_reals(&a, c->wc_table, c->wc_table_len);   /* <= EMGSS_EST_WC_TABLE_MAX: the structure */
    put_reals(&a, &c->feat_ref[0][0], (size_t)c->n_ch * EMGSS_EST_NF);
    put_f64s(&a, &c->irl_lambda[0][0][0], (size_t)c->n_ch * EMGSS_EST_NF * 3u);
    put_reals(&a, c->act_rest, c->n_ch);
    put_model(&a, c);
    put_reals(&a, c->Q, n * n);
    put_reals(&a, c->R, m * m);
    put_reals(&a, c->x0, n);
    put_reals(&a, c->P0, n * n);
    put_ridge(&a, c);
    put_reals(&a, c->theta_min_rad, c->n_joints);
    put_reals(&a, c->theta_max_rad, c->n_joints);
    put_reals(&a, &c->flat_rms, 1);
    put_reals(&a, &c->sat_abs, 1);
    put_reals(&a, c->var_scale, c->n_joints);
    put_reals(&a, c->var_floor_rad2, c->n_joints);
    put_reals(&a, c->var_cap_rad2, c->n_joints);
    put_reals(&a, &c->unsure_sd_rad, 1);
    const uint32_t h = ~a.h;
    return h ? h : 1u;   /* 0 means "not sealed" */
}
