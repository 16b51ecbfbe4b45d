/* SPDX-License-Identifier: MIT */
/* sealed_init.c: the firmware's reduced check (EMGSS_FULL_CFG_CHECK 0: this program is linked
 * with src/estimator.c compiled at that level, tests/firmware/tests.cmake). Init checks the
 * structure and the export seal: it still refuses a cfg that was never sealed, one beyond the
 * capacities, and a sealed constant corrupted or edited afterwards; it runs a sealed one. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/estimator.h"
#include "xt.h"
XT_MAIN_DEFS

#if EMGSS_FULL_CFG_CHECK
#error "sealed_init.c must be compiled with EMGSS_FULL_CFG_CHECK=0"
#endif

static emgss_est est;
static emgss_real buf[8192];

static void seal(emgss_est_cfg *c) { c->seal = emgss_est_cfg_fingerprint(c, EMGSS_REAL_IS_FLOAT); }

static emgss_status init(const emgss_est_cfg *c) { return emgss_est_init(&est, c, buf, EMGSS_ARRAY_LEN(buf)); }

int main(void)
{
    emgss_est_cfg *c = malloc(sizeof *c);
    emgss_est_cfg_error e;
    XT_REQUIRE(c);
    emgss_est_cfg_default(c, 4, 1, 2000.0);
    c->ridge.n_lags = 2;
    c->ridge.w[0][3] = EMGSS_R(0.25);
    {
        const size_t m = emgss_est_meas_len(c);
        memset(c->R, 0, sizeof c->R);
        for (size_t i = 0; i < m; i++) c->R[i * m + i] = EMGSS_R(0.01);
    }
    XT_REQUIRE(emgss_est_buf_len(c) <= EMGSS_ARRAY_LEN(buf));
    /* not sealed: refused, by field (no message strings at this level) */
    XT_EQ_INT(init(c), EMGSS_EINVAL);
    XT_EQ_INT(emgss_est_cfg_check(c, &e), EMGSS_OK);   /* the full check itself is still there */
    /* sealed: runs */
    seal(c);
    XT_EQ_INT(init(c), EMGSS_OK);
    {
        emgss_real in[40 * 4] = {0};
        emgss_est_out out[2];
        for (size_t i = 0; i < EMGSS_ARRAY_LEN(in); i++) in[i] = (emgss_real)((i * 7u) % 11u) * EMGSS_R(0.01);
        XT_EQ_INT(emgss_est_process(&est, in, 40, out, 2), 2);
        XT_CHECK(out[1].frame == 1);
    }
    XT_EQ_INT(emgss_est_init(&est, c, buf, emgss_est_buf_len(c) - 1), EMGSS_ESIZE);
    /* corrupted after sealing: a flipped bit in a weight, in R, in the seal */
    {
        unsigned char *p = (unsigned char *)&c->ridge.w[0][3];   /* its least significant byte */
        p[0] ^= 1u;
        XT_EQ_INT(init(c), EMGSS_EINVAL);
        p[0] ^= 1u;
        XT_EQ_INT(init(c), EMGSS_OK);
    }
    c->R[0] = EMGSS_R(-1.0);   /* an edit the full check would refuse as not definite */
    XT_EQ_INT(init(c), EMGSS_EINVAL);
    c->R[0] = EMGSS_R(0.01);
    XT_EQ_INT(init(c), EMGSS_OK);
    c->seal ^= 0x80000000u;
    XT_EQ_INT(init(c), EMGSS_EINVAL);
    seal(c);
    /* beyond the capacities (memory safety): refused whatever the seal says */
    {
        const emgss_est_cfg keep = *c;
        c->n_ch = EMGSS_EST_MAX_CH + 1u;
        c->seal = keep.seal;
        XT_EQ_INT(init(c), EMGSS_EINVAL);
        *c = keep;
        c->ridge.n_lags = (uint8_t)(EMGSS_EST_RIDGE_MAX / 8u + 1u);   /* n_lags n_ch n_feat > RIDGE_MAX */
        seal(c);   /* 0: no fingerprint for an invalid structure */
        XT_EQ_INT(c->seal, 0);
        c->seal = keep.seal;
        XT_EQ_INT(init(c), EMGSS_EINVAL);
        XT_EQ_INT(emgss_est_buf_len(c), 0);
        *c = keep;
        c->n_pairs = EMGSS_EST_MAX_PAIRS + 1u;
        XT_EQ_INT(init(c), EMGSS_EINVAL);
        *c = keep;
        c->n_joints = EMGSS_EST_MAX_JOINTS + 1u;
        XT_EQ_INT(init(c), EMGSS_EINVAL);
        *c = keep;
        XT_EQ_INT(init(c), EMGSS_OK);
    }
    /* values init takes from the seal (not sizes: no structure check at this level) are still
     * refused by emgss_est_cfg_check, the full check a firmware runs on a cfg it changed */
    {
        const emgss_est_cfg keep = *c;
        c->flat_rms = EMGSS_R(-1.0);
        XT_EQ_INT(emgss_est_cfg_check(c, &e), EMGSS_EINVAL);
        XT_CHECK(e.field && strcmp(e.field, "flat_rms") == 0);
        *c = keep;
        c->bp_lo_hz = -20.0;
        XT_EQ_INT(emgss_est_cfg_check(c, &e), EMGSS_EINVAL);
        XT_CHECK(e.field && strcmp(e.field, "bp_lo_hz") == 0);
        *c = keep;
        c->notch_hz = 50.0;
        c->notch_q = -1.0;
        XT_EQ_INT(emgss_est_cfg_check(c, &e), EMGSS_EINVAL);
        XT_CHECK(e.field && strcmp(e.field, "notch_q") == 0);
        *c = keep;
    }
    /* the refusal names the field; the message is empty at this level */
    c->seal ^= 1u;
    XT_EQ_INT(emgss_est_cfg_check(c, &e), EMGSS_EINVAL);
    XT_CHECK(e.field && strcmp(e.field, "seal") == 0);
    XT_CHECK(e.msg && e.msg[0] == '\0');
    free(c);
    return XT_DONE();
}
