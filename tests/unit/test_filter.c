/* SPDX-License-Identifier: MIT */
/* test_filter.c: filter API: config rejection (every invalid design / init argument), the six
 * stateful tests of the SOS cascade (golden, split-block, reset, canaries, rejection,
 * non-finite), steady state, in-place, copy, every channel count against a sample-major
 * reference, sosfiltfilt edges. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "emgss/filter.h"
#include "ref.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"

XT_MAIN_DEFS

#define CANARY 12345.0
#define NCH 3
#define NFR 700

static void test_design_rejection(void)
{
    double sos[60];
    for (size_t i = 0; i < 60; i++) sos[i] = CANARY;
    uint16_t ns = 77;
    const double nan = (double)NAN, inf = HUGE_VAL;
    /* order */
    XT_EQ_INT(emgss_butter_design_f64(0, EMGSS_BAND_LOW, 10, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(9, EMGSS_BAND_LOW, 10, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    /* band */
    XT_EQ_INT(emgss_butter_design_f64(2, (emgss_band)7, 10, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, (emgss_band)-1, 10, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    /* edges */
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, 0, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, -5, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, 500, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_HIGH, 600, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, 6, 0, 10, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_PASS, 20, 500, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_PASS, 0, 450, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_PASS, 450, 20, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_STOP, 50, 50, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_STOP, 45, 600, 1000, sos, 60, &ns), EMGSS_EINVAL);
    /* non-finite, fs */
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, nan, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, 10, 0, nan, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, 10, 0, inf, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, inf, 0, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, 10, 0, 0, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_LOW, 10, 0, -1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_PASS, 20, nan, 1000, sos, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_STOP, 20, inf, 1000, sos, 60, &ns), EMGSS_EINVAL);
    /* sizes */
    XT_EQ_INT(emgss_butter_design_f64(4, EMGSS_BAND_PASS, 20, 450, 1000, sos, 18, &ns), EMGSS_ESIZE);
    XT_EQ_INT(emgss_butter_design_f64(4, EMGSS_BAND_PASS, 20, 450, 1000, NULL, 60, &ns), EMGSS_ESIZE);
    XT_EQ_INT(emgss_butter_design_f64(3, EMGSS_BAND_LOW, 20, 0, 1000, sos, 11, &ns), EMGSS_ESIZE);
    /* nothing written on failure */
    for (size_t i = 0; i < 60; i++) XT_CHECK(sos[i] == CANARY);
    XT_EQ_INT(ns, 77);
    /* exact size works; f2 ignored (even NaN) for LOW/HIGH; nothing past the length written */
    XT_EQ_INT(emgss_butter_design_f64(3, EMGSS_BAND_LOW, 20, nan, 1000, sos, 12, &ns), EMGSS_OK);
    XT_EQ_INT(ns, 2);
    for (size_t i = 12; i < 60; i++) XT_CHECK(sos[i] == CANARY);
    XT_EQ_INT(emgss_butter_design_f64(8, EMGSS_BAND_STOP, 45, 55, 1000, sos, 48, &ns), EMGSS_OK);
    XT_EQ_INT(ns, 8);
    XT_EQ_INT(EMGSS_BUTTER_N_SEC(8, EMGSS_BAND_STOP), 8);
    XT_EQ_INT(EMGSS_BUTTER_N_SEC(7, EMGSS_BAND_LOW), 4);
    /* n_sec may be NULL */
    XT_EQ_INT(emgss_butter_design_f64(2, EMGSS_BAND_HIGH, 10, 0, 1000, sos, 60, NULL), EMGSS_OK);
    /* unstable: poles that round onto z = 1 */
    XT_EQ_INT(emgss_butter_design_f64(8, EMGSS_BAND_LOW, 1e-14, 0, 2000, sos, 60, &ns), EMGSS_EUNSTABLE);

    /* emgss_real variant: same codes, plus its own size check */
    emgss_real c[60];
    for (size_t i = 0; i < 60; i++) c[i] = EMGSS_R(CANARY);
    XT_EQ_INT(emgss_butter_design(0, EMGSS_BAND_LOW, 10, 0, 1000, c, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design(2, EMGSS_BAND_PASS, 450, 20, 1000, c, 60, &ns), EMGSS_EINVAL);
    XT_EQ_INT(emgss_butter_design(4, EMGSS_BAND_PASS, 20, 450, 1000, c, 23, &ns), EMGSS_ESIZE);
    XT_EQ_INT(emgss_butter_design(4, EMGSS_BAND_PASS, 20, 450, 1000, NULL, 24, &ns), EMGSS_ESIZE);
    for (size_t i = 0; i < 60; i++) XT_CHECK(c[i] == EMGSS_R(CANARY));
    XT_EQ_INT(emgss_butter_design(4, EMGSS_BAND_PASS, 20, 450, 1000, c, 24, &ns), EMGSS_OK);
    XT_EQ_INT(ns, 4);
    /* rounding to float of a 0.01 Hz order-8 low-pass at 2 kHz puts poles on the circle */
    if (XT_IS_FLOAT)
        XT_EQ_INT(emgss_butter_design(8, EMGSS_BAND_LOW, 0.01, 0, 2000, c, 60, &ns), EMGSS_EUNSTABLE);
    else
        XT_EQ_INT(emgss_butter_design(8, EMGSS_BAND_LOW, 0.01, 0, 2000, c, 60, &ns), EMGSS_OK);
}

static void test_notch_rejection(void)
{
    double s[8];
    for (size_t i = 0; i < 8; i++) s[i] = CANARY;
    XT_EQ_INT(emgss_notch_design_f64(0, 30, 1000, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(-50, 30, 1000, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(500, 30, 1000, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(700, 30, 1000, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(50, 0, 1000, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(50, -1, 1000, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(50, (double)NAN, 1000, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64((double)NAN, 30, 1000, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(50, 30, (double)NAN, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(50, 30, 0, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(50, HUGE_VAL, 1000, s, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design_f64(50, 30, 1000, s, 5), EMGSS_ESIZE);
    XT_EQ_INT(emgss_notch_design_f64(50, 30, 1000, NULL, 6), EMGSS_ESIZE);
    XT_EQ_INT(emgss_notch_design_f64(400, 0.5, 1000, s, 6), EMGSS_EUNSTABLE);
    for (size_t i = 0; i < 8; i++) XT_CHECK(s[i] == CANARY);
    XT_EQ_INT(emgss_notch_design_f64(50, 30, 1000, s, 6), EMGSS_OK);
    XT_CHECK(s[6] == CANARY && s[7] == CANARY);
    XT_CHECK(s[3] == 1.0 && s[0] == s[2]);
    emgss_real c[6];
    XT_EQ_INT(emgss_notch_design(50, 30, 1000, c, 5), EMGSS_ESIZE);
    XT_EQ_INT(emgss_notch_design(50, 0, 1000, c, 6), EMGSS_EINVAL);
    XT_EQ_INT(emgss_notch_design(50, 30, 1000, c, 6), EMGSS_OK);
}

static void test_zi_rejection(void)
{
    double sos[12] = { 1, 2, 1, 1, -0.5, 0.2, 1, 0, 0, 1, -0.3, 0 };
    double zi[4] = { CANARY, CANARY, CANARY, CANARY };
    XT_EQ_INT(emgss_sosfilt_zi(sos, 0, zi, 4), EMGSS_EINVAL);
    XT_EQ_INT(emgss_sosfilt_zi(sos, 9, zi, 4), EMGSS_EINVAL);
    XT_EQ_INT(emgss_sosfilt_zi(NULL, 2, zi, 4), EMGSS_EINVAL);
    XT_EQ_INT(emgss_sosfilt_zi(sos, 2, zi, 3), EMGSS_ESIZE);
    XT_EQ_INT(emgss_sosfilt_zi(sos, 2, NULL, 4), EMGSS_ESIZE);
    sos[9] = 2.0;  /* a0 != 1 */
    XT_EQ_INT(emgss_sosfilt_zi(sos, 2, zi, 4), EMGSS_EINVAL);
    sos[9] = 1.0;
    sos[10] = -1.0;  /* pole at z = 1: no steady state */
    XT_EQ_INT(emgss_sosfilt_zi(sos, 2, zi, 4), EMGSS_EINVAL);
    sos[10] = (double)NAN;
    XT_EQ_INT(emgss_sosfilt_zi(sos, 2, zi, 4), EMGSS_EINVAL);
    for (size_t i = 0; i < 4; i++) XT_CHECK(zi[i] == CANARY);
    sos[10] = -0.3;
    XT_EQ_INT(emgss_sosfilt_zi(sos, 2, zi, 4), EMGSS_OK);
    /* lfilter_zi of section 0 solves zi = A zi + B: check by one step of the recursion with x = 1 */
    const double y = sos[0] + zi[0];
    XT_NEAR(sos[1] - sos[4] * y + zi[1], zi[0], 1e-14, 0);
    XT_NEAR(sos[2] - sos[5] * y, zi[1], 1e-14, 0);
}

static void design_real(emgss_real *coef, uint16_t *ns)
{
    XT_REQUIRE(emgss_butter_design(4, EMGSS_BAND_PASS, 20, 450, 2000, coef, 48, ns) == EMGSS_OK);
}

static void test_init_rejection(void)
{
    emgss_real coef[48], st[64];
    uint16_t ns;
    design_real(coef, &ns);
    emgss_sos f, g;
    memset(&f, 0xA5, sizeof f);
    g = f;
    for (size_t i = 0; i < 64; i++) st[i] = EMGSS_R(CANARY);
    emgss_sos_cfg cfg = { coef, ns, 2 };
    XT_EQ_INT(emgss_sos_init(NULL, &cfg, st, 64), EMGSS_EINVAL);
    XT_EQ_INT(emgss_sos_init(&f, NULL, st, 64), EMGSS_EINVAL);
    cfg.coef = NULL;
    XT_EQ_INT(emgss_sos_init(&f, &cfg, st, 64), EMGSS_EINVAL);
    cfg.coef = coef;
    cfg.n_sec = 0;
    XT_EQ_INT(emgss_sos_init(&f, &cfg, st, 64), EMGSS_EINVAL);
    cfg.n_sec = 9;
    XT_EQ_INT(emgss_sos_init(&f, &cfg, st, 64), EMGSS_EINVAL);
    cfg.n_sec = ns;
    cfg.n_ch = 0;
    XT_EQ_INT(emgss_sos_init(&f, &cfg, st, 64), EMGSS_EINVAL);
    cfg.n_ch = 2;
    XT_EQ_INT(emgss_sos_init(&f, &cfg, NULL, 64), EMGSS_ESIZE);
    XT_EQ_INT(emgss_sos_init(&f, &cfg, st, EMGSS_SOS_STATE_LEN(ns, 2) - 1), EMGSS_ESIZE);
    emgss_real bad[12] = { 1, 0, 0, 2, 0, 0, 1, 0, 0, 1, 0, 0 };
    emgss_sos_cfg cb = { bad, 2, 1 };
    XT_EQ_INT(emgss_sos_init(&f, &cb, st, 64), EMGSS_EINVAL);          /* a0 != 1 */
    bad[3] = 1;
    bad[7] = (emgss_real)(double)NAN;
    XT_EQ_INT(emgss_sos_init(&f, &cb, st, 64), EMGSS_EINVAL);          /* NaN coefficient */
    bad[7] = (emgss_real)HUGE_VAL;
    XT_EQ_INT(emgss_sos_init(&f, &cb, st, 64), EMGSS_EINVAL);
    bad[7] = 0;
    bad[10] = -2; bad[11] = 1;                                          /* double pole at z = 1 */
    XT_EQ_INT(emgss_sos_init(&f, &cb, st, 64), EMGSS_EUNSTABLE);
    bad[10] = 0; bad[11] = EMGSS_R(1.5);                                /* |a2| > 1 */
    XT_EQ_INT(emgss_sos_init(&f, &cb, st, 64), EMGSS_EUNSTABLE);
    bad[10] = EMGSS_R(-1.0); bad[11] = 0;                               /* first order, pole 1 */
    XT_EQ_INT(emgss_sos_init(&f, &cb, st, 64), EMGSS_EUNSTABLE);
    XT_CHECK(memcmp(&f, &g, sizeof f) == 0);                           /* object untouched */
    for (size_t i = 0; i < 64; i++) XT_CHECK(st[i] == EMGSS_R(CANARY));  /* state untouched */
    XT_EQ_INT(emgss_sos_init(&f, &cfg, st, EMGSS_SOS_STATE_LEN(ns, 2)), EMGSS_OK);
    for (size_t i = 0; i < EMGSS_SOS_STATE_LEN(ns, 2); i++) XT_CHECK(st[i] == 0);
    for (size_t i = EMGSS_SOS_STATE_LEN(ns, 2); i < 64; i++) XT_CHECK(st[i] == EMGSS_R(CANARY));
}

/* A multichannel test signal: channel c = noise * (c + 1) + offset. */
static void make_signal(emgss_real *x, size_t nfr, size_t nch, uint64_t seed)
{
    xt_rng r = { seed };
    for (size_t t = 0; t < nfr; t++)
        for (size_t c = 0; c < nch; c++)
            x[t * nch + c] = (emgss_real)(xt_rng_normal(&r) * (double)(c + 1) + 0.3 * (double)c);
}

static void run_whole(const emgss_real *coef, uint16_t ns, const emgss_real *x, emgss_real *y)
{
    emgss_real st[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, NCH)];
    emgss_sos f;
    const emgss_sos_cfg cfg = { coef, ns, NCH };
    XT_REQUIRE(emgss_sos_init(&f, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
    emgss_sos_process(&f, x, y, NFR);
}

/* 1. golden: the streaming cascade on the public input equals scipy's sosfilt column */
static void test_golden(void)
{
    xt_ref x, r;
    XT_REQUIRE(xt_ref_load(&x, "in_filt_x.txt") == 0);
    XT_REQUIRE(xt_ref_load(&r, "butter_bandpass_N4_fs2000_20-450.out.txt") == 0);
    emgss_real coef[48];
    uint16_t ns;
    design_real(coef, &ns);
    static emgss_real buf[4000];
    XT_REQUIRE(x.rows == 4000 && r.rows == 4000);
    for (size_t i = 0; i < 4000; i++) buf[i] = (emgss_real)x.data[i];
    emgss_real st[EMGSS_SOS_STATE_LEN(4, 1)];
    emgss_sos f;
    const emgss_sos_cfg cfg = { coef, ns, 1 };
    XT_REQUIRE(emgss_sos_init(&f, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
    emgss_sos_process(&f, buf, buf, 4000);
    double y[4000], ref[4000];
    for (size_t i = 0; i < 4000; i++) { y[i] = (double)buf[i]; ref[i] = xt_ref_at(&r, i, 1); }
    const double e = xt_nw_err(y, ref, 4000, 1, 1);
    XT_CHECK_MSG(e <= XT_TOL(1e-9, XT_TOL_F32_NW), "nw %.3g", e);
    if (XT_IS_FLOAT) XT_SNR_DB(y, ref, 4000, XT_TOL_F32_SNR);
    xt_ref_free(&x);
    xt_ref_free(&r);
}

/* 2. split-block equality: random chunks (including 0) are bit-identical to one block */
static void test_split(void)
{
    static emgss_real x[NFR * NCH], y1[NFR * NCH], y2[NFR * NCH];
    emgss_real coef[48];
    uint16_t ns;
    design_real(coef, &ns);
    make_signal(x, NFR, NCH, 11);
    run_whole(coef, ns, x, y1);
    for (uint64_t seed = 1; seed <= 20; seed++) {
        xt_rng r = { seed };
        emgss_real st[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, NCH)];
        emgss_sos f;
        const emgss_sos_cfg cfg = { coef, ns, NCH };
        XT_REQUIRE(emgss_sos_init(&f, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
        size_t t = 0;
        while (t < NFR) {
            size_t k = (size_t)xt_rng_int(&r, 0, 60);
            if (k > NFR - t) k = NFR - t;
            emgss_sos_process(&f, x + t * NCH, y2 + t * NCH, k);
            t += k;
        }
        XT_CHECK_MSG(memcmp(y1, y2, sizeof y1) == 0, "seed %llu", (unsigned long long)seed);
    }
    /* in place == out of place */
    memcpy(y2, x, sizeof x);
    run_whole(coef, ns, y2, y2);
    XT_CHECK(memcmp(y1, y2, sizeof y1) == 0);
}

/* 3. reset determinism */
static void test_reset(void)
{
    static emgss_real x[NFR * NCH], y1[NFR * NCH], y2[NFR * NCH];
    emgss_real coef[48];
    uint16_t ns;
    design_real(coef, &ns);
    make_signal(x, NFR, NCH, 12);
    run_whole(coef, ns, x, y1);
    emgss_real st[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, NCH)];
    emgss_sos f;
    const emgss_sos_cfg cfg = { coef, ns, NCH };
    XT_REQUIRE(emgss_sos_init(&f, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
    emgss_sos_process(&f, x, y2, 333);
    emgss_sos_reset(&f);
    emgss_sos_process(&f, x, y2, NFR);
    XT_CHECK(memcmp(y1, y2, sizeof y1) == 0);
    /* copy_state: a copy continues exactly as the original */
    emgss_real st2[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, NCH)];
    emgss_sos g;
    XT_REQUIRE(emgss_sos_init(&g, &cfg, st2, EMGSS_ARRAY_LEN(st2)) == EMGSS_OK);
    emgss_sos_reset(&f);
    emgss_sos_process(&f, x, y2, 200);
    emgss_sos_copy_state(&g, &f);
    emgss_sos_process(&f, x + 200 * NCH, y1, 100);
    emgss_sos_process(&g, x + 200 * NCH, y2, 100);
    XT_CHECK(memcmp(y1, y2, 100 * NCH * sizeof *y1) == 0);
}

/* 4. guard canaries on state, input and output */
static void test_canaries(void)
{
    emgss_real coef[48];
    uint16_t ns;
    design_real(coef, &ns);
    const size_t len = EMGSS_SOS_STATE_LEN(ns, NCH);
    emgss_real st[EMGSS_SOS_STATE_LEN(4, NCH) + 8], x[50 * NCH + 8], y[50 * NCH + 8];
    for (size_t i = 0; i < len + 8; i++) st[i] = EMGSS_R(CANARY);
    make_signal(x, 50, NCH, 3);
    for (size_t i = 50 * NCH; i < 50 * NCH + 8; i++) x[i] = y[i] = EMGSS_R(-CANARY);
    emgss_sos f;
    const emgss_sos_cfg cfg = { coef, ns, NCH };
    XT_REQUIRE(emgss_sos_init(&f, &cfg, st, len) == EMGSS_OK);
    emgss_sos_process(&f, x, y, 50);
    const emgss_real zi[8] = { 1, 2, 3, 4, 5, 6, 7, 8 };
    emgss_sos_set_steady(&f, zi, x);
    emgss_sos_process(&f, x, y, 50);
    emgss_sos_reset(&f);
    for (size_t i = len; i < len + 8; i++) XT_CHECK(st[i] == EMGSS_R(CANARY));
    for (size_t i = 50 * NCH; i < 50 * NCH + 8; i++) XT_CHECK(y[i] == EMGSS_R(-CANARY) && x[i] == EMGSS_R(-CANARY));
    /* coefficients untouched (borrowed, const) */
    emgss_real c2[48];
    design_real(c2, &ns);
    XT_CHECK(memcmp(coef, c2, 24 * sizeof *c2) == 0);
}

/* 6. non-finite policy: a NaN/Inf poisons only its channel, until reset */
static void test_nonfinite(void)
{
    static emgss_real x[NFR * NCH], y1[NFR * NCH], y2[NFR * NCH];
    emgss_real coef[48];
    uint16_t ns;
    design_real(coef, &ns);
    make_signal(x, NFR, NCH, 13);
    run_whole(coef, ns, x, y1);
    const emgss_real bad[2] = { (emgss_real)(double)NAN, (emgss_real)HUGE_VAL };
    for (int b = 0; b < 2; b++) {
        static emgss_real xb[NFR * NCH];
        memcpy(xb, x, sizeof x);
        xb[100 * NCH + 0] = bad[b];
        emgss_real st[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, NCH)];
        emgss_sos f;
        const emgss_sos_cfg cfg = { coef, ns, NCH };
        XT_REQUIRE(emgss_sos_init(&f, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
        emgss_sos_process(&f, xb, y2, NFR);
        /* before the bad sample: identical; channel 0 non-finite from then on; others identical */
        XT_CHECK(memcmp(y1, y2, 100 * NCH * sizeof *y1) == 0);
        int ch0_bad = 1, others_ok = 1;
        for (size_t t = 101; t < NFR; t++) {
            if (isfinite((double)y2[t * NCH])) ch0_bad = 0;
            for (size_t c = 1; c < NCH; c++)
                if (y2[t * NCH + c] != y1[t * NCH + c]) others_ok = 0;
        }
        XT_CHECK(ch0_bad);
        XT_CHECK(others_ok);
        /* reset recovers a clean, fresh-equal object */
        emgss_sos_reset(&f);
        emgss_sos_process(&f, x, y2, NFR);
        XT_CHECK(memcmp(y1, y2, sizeof y1) == 0);
    }
}

/* Sample-major reference of the cascade (frame by frame, section by section, channel by
 * channel, scipy's operation order), for the channel-grouped block loops of emgss_sos_process. */
static void ref_cascade(const emgss_real *coef, size_t ns, size_t nch, emgss_real *st,
                        const emgss_real *x, emgss_real *y, size_t nfr)
{
    for (size_t t = 0; t < nfr; t++)
        for (size_t c = 0; c < nch; c++) {
            emgss_real v = x[t * nch + c];
            for (size_t k = 0; k < ns; k++) {
                const emgss_real *q = coef + 6 * k;
                emgss_real *s = st + 2 * (k * nch + c);
                const emgss_real yv = q[0] * v + s[0];
                s[0] = q[1] * v - q[4] * yv + s[1];
                s[1] = q[2] * v - q[5] * yv;
                v = yv;
            }
            y[t * nch + c] = v;
        }
}

/* every channel count (groups of 4 and single channels) and section count: out of place, in
 * place and in random blocks, bit-identical to the sample-major reference */
static void test_channel_groups(void)
{
    enum { MAXCH = 11, NF = 157 };
    static const struct { unsigned order; emgss_band band; } d[] = {
        { 1, EMGSS_BAND_LOW }, { 5, EMGSS_BAND_HIGH }, { 4, EMGSS_BAND_PASS }, { 8, EMGSS_BAND_STOP },
    };
    static emgss_real x[NF * MAXCH], yr[NF * MAXCH], y[NF * MAXCH];
    xt_rng r = { 77 };
    for (size_t di = 0; di < EMGSS_ARRAY_LEN(d); di++) {
        emgss_real coef[48];
        uint16_t ns = 0;
        XT_REQUIRE(emgss_butter_design(d[di].order, d[di].band, 30, 300, 1000, coef, 48, &ns) == EMGSS_OK);
        for (size_t nch = 1; nch <= MAXCH; nch++) {
            emgss_real sr[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, MAXCH)] = { 0 };
            emgss_real st[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, MAXCH)];
            make_signal(x, NF, nch, 100 + nch);
            ref_cascade(coef, ns, nch, sr, x, yr, NF);
            emgss_sos f;
            const emgss_sos_cfg cfg = { coef, ns, (uint16_t)nch };
            XT_REQUIRE(emgss_sos_init(&f, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
            emgss_sos_process(&f, x, y, NF);
            XT_CHECK_MSG(memcmp(y, yr, NF * nch * sizeof *y) == 0, "design %zu n_ch %zu", di, nch);
            emgss_sos_reset(&f);
            memcpy(y, x, NF * nch * sizeof *y);
            size_t t = 0;
            while (t < NF) {
                size_t k = (size_t)xt_rng_int(&r, 0, 25);
                if (k > NF - t) k = NF - t;
                emgss_sos_process(&f, y + t * nch, y + t * nch, k);   /* in place, in blocks */
                t += k;
            }
            XT_CHECK_MSG(memcmp(y, yr, NF * nch * sizeof *y) == 0, "in place, design %zu n_ch %zu", di, nch);
        }
    }
}

/* steady state: constant input from zi * x0 gives a constant output H(1) x0 */
static void test_steady(void)
{
    const double x0v[NCH] = { 1.0, -2.5, 0.25 };
    const struct { unsigned o; emgss_band b; double f1, f2, fs; } d[] = {
        { 4, EMGSS_BAND_LOW, 20, 0, 1000 }, { 3, EMGSS_BAND_STOP, 45, 55, 1000 },
        { 2, EMGSS_BAND_HIGH, 10, 0, 1000 }, { 5, EMGSS_BAND_LOW, 100, 0, 500 } };
    for (size_t k = 0; k < EMGSS_ARRAY_LEN(d); k++) {
        emgss_real coef[48], zi[16], st[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, NCH)], x[NCH], y[NCH];
        double sosd[48];
        uint16_t ns;
        XT_REQUIRE(emgss_butter_design(d[k].o, d[k].b, d[k].f1, d[k].f2, d[k].fs, coef, 48, &ns) == EMGSS_OK);
        XT_REQUIRE(emgss_butter_design_f64(d[k].o, d[k].b, d[k].f1, d[k].f2, d[k].fs, sosd, 48, &ns) == EMGSS_OK);
        XT_REQUIRE(emgss_sos_zi(coef, ns, zi, 16) == EMGSS_OK);
        /* the DC gain of the coefficients that run (in the float build the rounded ones) */
        for (size_t i = 0; i < 6u * ns; i++) sosd[i] = (double)coef[i];
        double hr, hi;
        emgss_sos_freqz(sosd, ns, 0.0, d[k].fs, &hr, &hi);
        emgss_sos f;
        const emgss_sos_cfg cfg = { coef, ns, NCH };
        XT_REQUIRE(emgss_sos_init(&f, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
        for (size_t c = 0; c < NCH; c++) x[c] = (emgss_real)x0v[c];
        emgss_sos_set_steady(&f, zi, x);
        double worst = 0.0;
        for (int t = 0; t < 300; t++) {
            emgss_sos_process(&f, x, y, 1);
            for (size_t c = 0; c < NCH; c++) worst = fmax(worst, fabs((double)y[c] - hr * x0v[c]));
        }
        /* float: the state's rounding recirculates through poles near z = 1 and is amplified
         * by ~1/|1 - p|^2 (63 for 20 Hz at 1 kHz): measured 2.3e-5 for |x0| <= 2.5 */
        XT_CHECK_MSG(worst <= XT_TOL(1e-12, 1e-4), "design %zu: steady dev %.3g", k, worst);
    }
}

static void test_filtfilt_edges(void)
{
    double sos[48];
    uint16_t ns;
    XT_REQUIRE(emgss_butter_design_f64(8, EMGSS_BAND_LOW, 6, 0, 2000, sos, 48, &ns) == EMGSS_OK);
    const size_t p = emgss_sosfiltfilt_padlen(sos, ns);
    XT_EQ_INT(p, 27);
    double x[200], y[200], scr[EMGSS_SOSFILTFILT_SCRATCH_LEN(200, 4)];
    xt_rng r = { 5 };
    for (size_t i = 0; i < 200; i++) x[i] = xt_rng_normal(&r);
    for (size_t i = 0; i < 200; i++) y[i] = CANARY;
    XT_EQ_INT(emgss_sosfiltfilt(sos, ns, x, 1, p, y, 1, scr, EMGSS_ARRAY_LEN(scr)), EMGSS_ESIZE);
    XT_EQ_INT(emgss_sosfiltfilt(sos, ns, x, 1, p + 1, y, 1, scr, p + 1 + 2 * p - 1), EMGSS_ESIZE);
    XT_EQ_INT(emgss_sosfiltfilt(sos, ns, x, 1, 100, y, 1, NULL, 1000), EMGSS_ESIZE);
    XT_EQ_INT(emgss_sosfiltfilt(sos, 0, x, 1, 100, y, 1, scr, 1000), EMGSS_EINVAL);
    XT_EQ_INT(emgss_sosfiltfilt(sos, ns, x, 0, 100, y, 1, scr, 1000), EMGSS_EINVAL);
    for (size_t i = 0; i < 200; i++) XT_CHECK(y[i] == CANARY);
    XT_EQ_INT(emgss_sosfiltfilt(sos, ns, x, 1, p + 1, y, 1, scr, 3 * p + 1), EMGSS_OK);
    /* in place and strided equal contiguous */
    double y1[200], xs[400];
    XT_EQ_INT(emgss_sosfiltfilt(sos, ns, x, 1, 200, y1, 1, scr, EMGSS_ARRAY_LEN(scr)), EMGSS_OK);
    memcpy(y, x, sizeof x);
    XT_EQ_INT(emgss_sosfiltfilt(sos, ns, y, 1, 200, y, 1, scr, EMGSS_ARRAY_LEN(scr)), EMGSS_OK);
    XT_CHECK(memcmp(y, y1, sizeof y) == 0);
    for (size_t i = 0; i < 200; i++) { xs[2 * i] = x[i]; xs[2 * i + 1] = -7.0; }
    XT_EQ_INT(emgss_sosfiltfilt(sos, ns, xs, 2, 200, xs, 2, scr, EMGSS_ARRAY_LEN(scr)), EMGSS_OK);
    int same = 1;
    for (size_t i = 0; i < 200; i++) same &= (xs[2 * i] == y1[i]) && (xs[2 * i + 1] == -7.0);
    XT_CHECK(same);
    /* the double sosfilt equals the streaming cascade bit for bit in the double build */
    if (!XT_IS_FLOAT) {
        emgss_real coef[48], st[8], yr[200];
        XT_REQUIRE(emgss_butter_design(8, EMGSS_BAND_LOW, 6, 0, 2000, coef, 48, &ns) == EMGSS_OK);
        emgss_sos f;
        const emgss_sos_cfg cfg = { coef, ns, 1 };
        XT_REQUIRE(emgss_sos_init(&f, &cfg, st, 8) == EMGSS_OK);
        for (size_t i = 0; i < 200; i++) yr[i] = (emgss_real)x[i];
        emgss_sos_process(&f, yr, yr, 200);
        emgss_sosfilt_f64(sos, ns, NULL, x, 1, y, 1, 200);
        int eq = 1;
        for (size_t i = 0; i < 200; i++) eq &= ((double)yr[i] == y[i]);
        XT_CHECK(eq);
    }
}

int main(void)
{
    test_design_rejection();
    test_notch_rejection();
    test_zi_rejection();
    test_init_rejection();
    test_golden();
    test_split();
    test_reset();
    test_canaries();
    test_nonfinite();
    test_channel_groups();
    test_steady();
    test_filtfilt_edges();
    return XT_DONE();
}
