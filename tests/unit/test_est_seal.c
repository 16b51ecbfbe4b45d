/* SPDX-License-Identifier: MIT */
/* test_est_seal.c: the cfg's fingerprint (emgss_est_cfg_fingerprint) covers every value export-c
 * writes and nothing else, and init refuses a sealed cfg whose values changed after sealing. */
#include <stdlib.h>
#include <string.h>

#include "emgss/estimator.h"
#include "internal/est_layout.h"
#include "io/model_file_internal.h"
#include "xt.h"
XT_MAIN_DEFS

/* A model with every part on: two joints, a two-joint channel, a coupled pair, notch, IRL,
 * read-outs with velocity and quadratic terms, designed filters, health, variance terms. */
static void full_cfg(emgss_est_cfg *c)
{
    emgss_est_cfg_default(c, 4, 2, 2000.0);
    c->notch_hz = 50.0;
    c->irl_enabled = 1;
    for (unsigned ch = 0; ch < 4; ch++)
        for (unsigned f = 0; f < EMGSS_EST_NF; f++) {
            c->irl_lambda[ch][f][1] = 0.01 * (ch + 1);
            c->irl_lambda[ch][f][2] = 0.001 * (f + 1);
        }
    c->channels[1].n_joints = 2;
    c->channels[1].joint[1] = 0;
    c->channels[1].c[0][7] = EMGSS_R(0.05);
    c->pairs[2].coupled = 1;
    c->pairs[2].other_joint = 1;
    c->pairs[2].sx1 = EMGSS_R(0.25);
    c->ridge.n_lags = 2;
    c->ridge.lag_step = 1;
    c->ridge.vel = 1;
    c->ridge.n_quad = 1;
    c->ridge.gate = EMGSS_R(4.0);
    for (unsigned j = 0; j < 2; j++) {
        for (unsigned i = 0; i < 17; i++) c->ridge.w[j][i] = c->ridge.wv[j][i] = EMGSS_R(0.01) * (emgss_real)(i + j);
        for (unsigned i = 0; i < 8; i++) c->ridge.wq[j][i] = EMGSS_R(0.001) * (emgss_real)(i + 1);
    }
    const size_t m = emgss_est_meas_len(c);
    memset(c->R, 0, sizeof c->R);
    for (size_t i = 0; i < m; i++) c->R[i * m + i] = EMGSS_R(0.01);
    c->flat_rms = EMGSS_R(0.002);
    c->sat_abs = EMGSS_R(1.0);
    c->var_scale[0] = EMGSS_R(2.0);
    c->unsure_sd_rad = EMGSS_R(0.3);
    XT_REQUIRE(emgss_est_cfg_design_filters(c) == EMGSS_OK);
}

typedef struct perturb_ctx {
    emgss_est_cfg *c;
    uint32_t base[2];
    int n_values, n_missed;
} perturb_ctx;

static uint32_t fp(const emgss_est_cfg *c, int as_float) { return emgss_est_cfg_fingerprint(c, as_float); }

/* Every value the header writes (the model file's keys) changes the fingerprint. */
static int perturb_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    perturb_ctx *x = vctx;
    size_t nv = emgss__mf_n_values(k, x->c, i0);
    for (size_t v = 0; v < nv; v++) {
        const emgss__mf_col *col = emgss__mf_col_of(k, v);
        if (col->t != EMGSS__MF_REAL && col->t != EMGSS__MF_F64) continue;  /* counts: below */
        char *p = (char *)x->c + emgss__mf_offset(k, x->c, i0, i1, v);
        const double old = emgss__mf_get(col->t, p);
        emgss__mf_set(col->t, p, old == 0.0 ? 0.5 : old * 1.5);
        for (int as_float = EMGSS_REAL_IS_FLOAT; as_float <= 1; as_float++) {
            const uint32_t f = fp(x->c, as_float);
            if (f == x->base[as_float] || f == 0u) {   /* 0: the perturbed structure was refused */
                char path[128];
                emgss__mf_cpath(k, x->c, i0, i1, v, path, sizeof path);
                XT_CHECK_MSG(0, "%s (as_float %d): fingerprint %08lx unchanged or 0", path, as_float,
                             (unsigned long)f);
                x->n_missed++;
            }
        }
        emgss__mf_set(col->t, p, old);
        x->n_values++;
    }
    return 0;
}

static void test_covers_every_value(void)
{
    emgss_est_cfg *c = malloc(sizeof *c);
    perturb_ctx x;
    XT_REQUIRE(c);
    full_cfg(c);
    XT_EQ_INT(emgss_est_cfg_check(c, NULL), EMGSS_OK);
    x.c = c;
    x.base[0] = EMGSS_REAL_IS_FLOAT ? 0u : fp(c, 0);
    x.base[1] = fp(c, 1);
    x.n_values = x.n_missed = 0;
    XT_CHECK(x.base[1] != 0u && (EMGSS_REAL_IS_FLOAT || x.base[0] != 0u));
    XT_CHECK(EMGSS_REAL_IS_FLOAT || x.base[0] != x.base[1]);
    emgss__mf_visit(c, -1, perturb_line, &x);
    XT_CHECK(x.n_values > 300);   /* the whole model was visited */
    XT_EQ_INT(x.n_missed, 0);
    /* the designed filters (not in a model file) */
    for (size_t i = 0; i < EMGSS_SOS_COEF_LEN(c->bp_n_sec); i++) {
        const emgss_real old = c->bp_sos[i];
        c->bp_sos[i] = old * EMGSS_R(1.5) + EMGSS_R(0.25);
        XT_CHECK(fp(c, 1) != x.base[1]);
        c->bp_sos[i] = old;
    }
    XT_CHECK(c->wc_table_len > 0);
    for (size_t i = 0; i < c->wc_table_len; i++) {
        const emgss_real old = c->wc_table[i];
        c->wc_table[i] = old * EMGSS_R(1.5) + EMGSS_R(0.25);
        XT_CHECK_MSG(fp(c, 1) != x.base[1], "wc_table[%zu] is not in the fingerprint", i);
        c->wc_table[i] = old;
    }
    c->notch_sos[4] += EMGSS_R(0.125);
    XT_CHECK(fp(c, 1) != x.base[1]);
    c->notch_sos[4] -= EMGSS_R(0.125);
    /* counts and switches */
    uint8_t *u8s[] = {&c->bp_order, &c->n_feat, &c->irl_enabled, &c->open_loop, &c->ridge.pad, &c->ridge.lag_step,
                      &c->ridge.vel, &c->ridge.n_quad, &c->pairs[0].muscle, &c->channels[2].joint[0], &c->notch_designed};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(u8s); i++) {
        *u8s[i] ^= 1u;
        XT_CHECK_MSG(fp(c, 1) != x.base[1], "uint8 field %zu is not in the fingerprint", i);
        *u8s[i] ^= 1u;
    }
    c->wc_window ^= 8u;
    XT_CHECK(fp(c, 1) != x.base[1]);
    c->wc_window ^= 8u;
    c->fault_hold_frames ^= 1u;
    XT_CHECK(fp(c, 1) != x.base[1]);
    c->fault_hold_frames ^= 1u;
    c->act_delay_frames ^= 1u;
    XT_CHECK(fp(c, 1) != x.base[1]);
    c->act_delay_frames ^= 1u;
    c->sigma_mode = (emgss_ukf_sigma_mode)((int)c->sigma_mode ^ 1);
    XT_CHECK(fp(c, 1) != x.base[1]);
    c->sigma_mode = (emgss_ukf_sigma_mode)((int)c->sigma_mode ^ 1);
    c->integrator = (emgss_dyn_integrator)((int)c->integrator ^ 1);
    XT_CHECK(fp(c, 1) != x.base[1]);
    c->integrator = (emgss_dyn_integrator)((int)c->integrator ^ 1);
    XT_EQ_INT(fp(c, 1), x.base[1]);   /* all restored */
    free(c);
}

/* Room the cfg does not use (beyond its counts) and the seal itself are not hashed: a
 * constant at other capacities, or with garbage in unused room, has the same fingerprint. */
static void test_ignores_unused_room(void)
{
    emgss_est_cfg *c = malloc(sizeof *c);
    XT_REQUIRE(c);
    full_cfg(c);
    const uint32_t base = fp(c, 1);
    const size_t m = emgss_est_meas_len(c), n = emgss_est_state_len(c);
    if (m * m < EMGSS_ARRAY_LEN(c->R)) c->R[m * m] = EMGSS_R(7.0);   /* (any capacities) */
    if (n * n < EMGSS_ARRAY_LEN(c->Q)) c->Q[n * n] = EMGSS_R(7.0);
    c->ridge.w[0][1 + 2 * 8] = EMGSS_R(7.0);
    c->ridge.wq[1][8] = EMGSS_R(7.0);
    if (EMGSS_EST_MAX_CH > 5) {
        c->feat_ref[4][0] = EMGSS_R(7.0);
        c->irl_lambda[5][0][0] = 7.0;
    }
    c->channels[0].c[0][6] = EMGSS_R(7.0);   /* a one-joint channel: entries 6..11 unused */
    if (c->n_pairs < EMGSS_EST_MAX_PAIRS) c->pairs[c->n_pairs].s0 = EMGSS_R(7.0);
    if (EMGSS_EST_MAX_JOINTS > 2) c->theta_max_rad[2] = EMGSS_R(7.0);
    c->seal = 0x12345678u;
    XT_EQ_INT(fp(c, 1), base);
    /* a structure beyond the capacities has none */
    c->n_ch = EMGSS_EST_MAX_CH + 1u;
    XT_EQ_INT(fp(c, 1), 0);
    XT_EQ_INT(fp(NULL, 1), 0);
    free(c);
}

/* Init and emgss_est_cfg_check accept the right seal and refuse a wrong one by name. */
static void test_init_verifies_seal(void)
{
    emgss_est_cfg *c = malloc(sizeof *c);
    emgss_est *est = malloc(sizeof *est);
    emgss_est_cfg_error e;
    XT_REQUIRE(c && est);
    full_cfg(c);
    const size_t len = emgss_est_buf_len(c);
    emgss_real *buf = malloc(len * sizeof *buf);
    XT_REQUIRE(buf);
    XT_EQ_INT(emgss_est_init(est, c, buf, len), EMGSS_OK);   /* seal 0: not sealed, full check */
    c->seal = fp(c, EMGSS_REAL_IS_FLOAT);
    XT_EQ_INT(emgss_est_init(est, c, buf, len), EMGSS_OK);
    XT_EQ_INT(emgss_est_cfg_check(c, &e), EMGSS_OK);
    /* one weight changed after sealing: still a valid model, but not the checked one */
    const emgss_real keep = c->ridge.w[1][3];
    c->ridge.w[1][3] += EMGSS_R(0.5);
    XT_EQ_INT(emgss_est_cfg_check(c, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_est_init(est, c, buf, len), EMGSS_EINVAL);
    XT_EQ_INT(emgss_est_cfg_check(c, &e), EMGSS_EINVAL);
    XT_CHECK(e.field && strcmp(e.field, "seal") == 0);
    XT_CHECK(e.msg && strstr(e.msg, "fingerprint") != NULL);
    c->ridge.w[1][3] = keep;
    XT_EQ_INT(emgss_est_init(est, c, buf, len), EMGSS_OK);
    c->seal ^= 0x100u;   /* a corrupted seal */
    XT_EQ_INT(emgss_est_init(est, c, buf, len), EMGSS_EINVAL);
    free(buf);
    free(est);
    free(c);
}

/* The WC matrix designed ahead of init (emgss_est_cfg_design_filters, export-c): the matrix
 * init builds; a build with the design code refuses a table that is not its own; a build
 * without it needs the ring alone (emgss__est_buf_len_no_design, the header's second
 * BUF_LEN). */
static void test_wc_table(void)
{
    emgss_est_cfg *c = malloc(sizeof *c);
    emgss_est *est = malloc(sizeof *est);
    emgss_est_cfg_error e;
    XT_REQUIRE(c && est);
    emgss_est_cfg_default(c, 8, 2, 2000.0);   /* the deployed model's front end: W = 20 */
    XT_EQ_INT(emgss_est_cfg_design_filters(c), EMGSS_OK);
    XT_EQ_INT(c->wc_table_len, 2 * 5 + 100);   /* cA_len 5, dense bands of 20 */
    const size_t len = emgss_est_buf_len(c);
    XT_EQ_INT(emgss__est_buf_len_no_design(c), len - (EMGSS_WC_BUF_LEN(8, 20) - 8 * 20));
    emgss_real *buf = malloc(len * sizeof *buf);
    XT_REQUIRE(buf);
    XT_EQ_INT(emgss_est_init(est, c, buf, len), EMGSS_OK);
    const emgss_real keep = c->wc_table[40];
    c->wc_table[40] = keep * EMGSS_R(1.001) + EMGSS_R(1e-3);   /* not the design */
    XT_EQ_INT(emgss_est_init(est, c, buf, len), EMGSS_EINVAL);
    c->wc_table[40] = keep;
    c->wc_table[1] -= 1;                      /* a band one column shorter */
    XT_EQ_INT(emgss_est_init(est, c, buf, len), EMGSS_EINVAL);
    c->wc_table[1] += 1;
    XT_EQ_INT(emgss_est_init(est, c, buf, len), EMGSS_OK);
    c->wc_table_len = EMGSS_EST_WC_TABLE_MAX + 1u;   /* beyond the capacity: the structure */
    XT_EQ_INT(emgss_est_buf_len(c), 0);
    XT_EQ_INT(emgss_est_cfg_check(c, &e), EMGSS_EINVAL);
    XT_CHECK(e.field && strcmp(e.field, "wc_table_len") == 0);
    /* a window whose matrix does not fit the capacity: no table (init builds it) */
    c->wc_table_len = 0;
    c->wc_window = 64;
    XT_EQ_INT(emgss_est_cfg_design_filters(c), EMGSS_OK);
    XT_EQ_INT(c->wc_table_len, 0);
    /* no WC feature: none */
    c->wc_window = 0;
    c->n_feat = 1;
    for (unsigned ch = 0; ch < 8; ch++) c->channels[ch].n_feat = 1;
    XT_EQ_INT(emgss_est_cfg_design_filters(c), EMGSS_OK);
    XT_EQ_INT(c->wc_table_len, 0);
    free(buf);
    free(est);
    free(c);
}

int main(void)
{
    test_wc_table();
    test_covers_every_value();
    test_ignores_unused_room();
    test_init_verifies_seal();
    return XT_DONE();
}
