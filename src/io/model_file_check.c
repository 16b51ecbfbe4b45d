/* SPDX-License-Identifier: MIT */
/* model_file_check.c: checking an emgss_est_cfg against the table (emgss_model_check) and its canonical form. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "io_internal.h"
#include "model_file_internal.h"

/* The counts emgss__mf_check_dims guards, from the table's dimensions (model_file_keys.c). */
static size_t meas_len(const emgss_est_cfg *c) { return emgss__mf_dim_count(EMGSS__MF_D_MEAS, c, 0); }
static size_t ridge_n(const emgss_est_cfg *c) { return emgss__mf_dim_count(EMGSS__MF_D_RIDGE, c, 0) - 1u; }
static size_t quad_n(const emgss_est_cfg *c) { return emgss__mf_dim_count(EMGSS__MF_D_QUAD, c, 0); }

/* Cross-field checks that guard the array sizes (also made by the reader after the scalars).
 * Returns a message or NULL; *key_name gets the key to blame. */
const char *emgss__mf_check_dims(const emgss_est_cfg *c, char *msg, size_t cap, const char **key_name)
{
    if (3u * (size_t)c->n_joints > EMGSS_UKF_MAX_N) {
        *key_name = "n_joints";
        snprintf(msg, cap, "state length 3 n_joints = %u exceeds EMGSS_UKF_MAX_N = %u",
                 3u * c->n_joints, (unsigned)EMGSS_UKF_MAX_N);
        return msg;
    }
    if (meas_len(c) > EMGSS_UKF_MAX_M) {
        *key_name = c->ridge.n_lags ? "ridge_n_lags" : "n_feat";
        snprintf(msg, cap, "measurement length n_ch n_feat + (ridge_n_lags ? n_joints (1 + ridge_vel) : 0) = %zu exceeds "
                 "EMGSS_UKF_MAX_M = %u", meas_len(c), (unsigned)EMGSS_UKF_MAX_M);
        return msg;
    }
    if (ridge_n(c) > EMGSS_EST_RIDGE_MAX) {
        *key_name = "ridge_n_lags";
        snprintf(msg, cap, "ridge_n_lags n_ch n_feat = %zu exceeds EMGSS_EST_RIDGE_MAX = %u", ridge_n(c),
                 (unsigned)EMGSS_EST_RIDGE_MAX);
        return msg;
    }
    if (c->ridge.n_quad > c->ridge.n_lags || quad_n(c) > EMGSS_EST_RIDGE_QMAX) {
        *key_name = "ridge_n_quad";
        snprintf(msg, cap, "ridge_n_quad = %u must be <= ridge_n_lags = %u and ridge_n_quad n_ch n_feat = %zu <= "
                 "EMGSS_EST_RIDGE_QMAX = %u", (unsigned)c->ridge.n_quad, (unsigned)c->ridge.n_lags, quad_n(c),
                 (unsigned)EMGSS_EST_RIDGE_QMAX);
        return msg;
    }
    if (c->kread.n_k && (c->kread.n_k > EMGSS_KREAD_MAX_K || c->kread.n_lags == 0 ||
                         (size_t)c->kread.n_lags * c->n_ch * c->n_feat > EMGSS_KREAD_MAX_DIM)) {
        *key_name = "kread_n_k";
        snprintf(msg, cap, "kernel read-out: kread_n_k = %u must be <= EMGSS_KREAD_MAX_K = %u and kread_n_lags n_ch "
                 "n_feat = %zu in 1..EMGSS_KREAD_MAX_DIM = %u (this build's capacities)", (unsigned)c->kread.n_k,
                 (unsigned)EMGSS_KREAD_MAX_K, (size_t)c->kread.n_lags * c->n_ch * c->n_feat,
                 (unsigned)EMGSS_KREAD_MAX_DIM);
        return msg;
    }
    if (c->input == EMGSS_EST_RAW && !(c->fs_hz >= 500.0 && c->fs_hz <= 4000.0)) {
        *key_name = "fs_hz";
        snprintf(msg, cap, "fs_hz = %.17g out of range [500, 4000] for raw input", c->fs_hz);
        return msg;
    }
    return NULL;
}

typedef struct check_ctx {
    const emgss_est_cfg *c;
    emgss_io_err *err;
} check_ctx;

static int check_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    check_ctx *x = vctx;
    size_t nv = emgss__mf_n_values(k, x->c, i0);
    for (size_t v = 0; v < nv; v++) {
        const emgss__mf_col *col = emgss__mf_col_of(k, v);
        const char *p = (const char *)x->c + emgss__mf_offset(k, x->c, i0, i1, v);
        double val = emgss__mf_get(col->t, p);
        char path[96], num[48], rng[96];
        int ok;
        if (emgss__mf_is_enum(col->t)) ok = val >= 0 && (size_t)val < emgss__mf_enum_count(col->t);
        else ok = emgss__mf_in_range(col, x->c, val);
        if (ok) continue;
        emgss__mf_cpath(k, x->c, i0, i1, v, path, sizeof path);
        if (emgss__mf_is_enum(col->t)) {
            emgss__io_errf(x->err, "", 0, 0, "cfg field %s = %d: not a valid enum value", path + 1, (int)val);
        } else if (!isfinite(val)) {
            emgss_io_fmt_g(num, val, 17);
            emgss__io_errf(x->err, "", 0, 0, "cfg field %s = %s: not a finite number", path + 1, num);
        } else {
            emgss_io_fmt_g(num, val, 17);
            emgss__mf_range_text(col, x->c, rng, sizeof rng);
            emgss__io_errf(x->err, "", 0, 0, "cfg field %s = %s: out of range %s", path + 1, num, rng);
        }
        return 1;
    }
    return 0;
}

emgss_status emgss_model_check(const emgss_est_cfg *cfg, emgss_io_err *err)
{
    check_ctx x;
    char msg[256];
    const char *kn = NULL;
    if (!cfg) {
        emgss__io_errf(err, "", 0, 0, "no configuration given");
        return EMGSS_EINVAL;
    }
    x.c = cfg;
    x.err = err;
    /* the counts first: they size everything else */
    if (emgss__mf_visit(cfg, 0, check_line, &x)) return EMGSS_EINVAL;
    if (emgss__mf_check_dims(cfg, msg, sizeof msg, &kn)) {
        emgss__io_errf(err, "", 0, 0, "cfg: %s", msg);
        return EMGSS_EINVAL;
    }
    if (emgss__mf_visit(cfg, 1, check_line, &x)) return EMGSS_EINVAL;
    for (unsigned ch = 0; ch < cfg->n_ch; ch++) {
        if (cfg->channels[ch].n_feat != cfg->n_feat) {
            emgss__io_errf(err, "", 0, 0, "cfg field channels[%u].n_feat = %u: must equal n_feat = %u", ch,
                           (unsigned)cfg->channels[ch].n_feat, (unsigned)cfg->n_feat);
            return EMGSS_EINVAL;
        }
    }
    if (emgss__mf_visit(cfg, 2, check_line, &x)) return EMGSS_EINVAL;
    return EMGSS_OK;
}

typedef struct copy_ctx {
    const emgss_est_cfg *src;
    emgss_est_cfg *dst;
} copy_ctx;

static int copy_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    copy_ctx *x = vctx;
    size_t nv = emgss__mf_n_values(k, x->src, i0);
    for (size_t v = 0; v < nv; v++) {
        size_t off = emgss__mf_offset(k, x->src, i0, i1, v);
        memcpy((char *)x->dst + off, (const char *)x->src + off, emgss__mf_size(emgss__mf_col_of(k, v)->t));
    }
    return 0;
}

emgss_status emgss_model_canonical(emgss_est_cfg *dst, const emgss_est_cfg *src)
{
    emgss_est_cfg *tmp;
    copy_ctx x;
    if (!dst || !src) return EMGSS_EINVAL;
    if (emgss_model_check(src, NULL) != EMGSS_OK) {
        memset(dst, 0, sizeof *dst);
        return EMGSS_EINVAL;
    }
    tmp = calloc(1, sizeof *tmp); /* 43.5 kB (double build): not on the stack of small threads */
    if (!tmp) return EMGSS_ENOMEM;
    x.src = src;
    x.dst = tmp;
    emgss__mf_visit(src, -1, copy_line, &x);
    memcpy(dst, tmp, sizeof *tmp);
    free(tmp);
    return EMGSS_OK;
}
