/* SPDX-License-Identifier: MIT */
/* test_ridge.c: the read-out module: a hand-formed read-out (linear + quadratic, lag order,
 * lag_step), the log floor, pad fill, reset, the validity and clean rules, config rejection,
 * guard canaries. */
#include <math.h>
#include <string.h>
#include "emgss/ridge.h"
#include "internal/math.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

#define CAN EMGSS_R(-777.25)

/* 1 joint, 2 features, lags 0 and 2 (n_lags 2, lag_step 2: span 3), 1 quadratic lag, vel. */
static void make_cfg(emgss_ridge_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->n_lags = 2;
    c->lag_step = 2;
    c->n_quad = 1;
    c->vel = 1;
    const emgss_real w[5] = {EMGSS_R(0.5), EMGSS_R(1.0), EMGSS_R(-2.0), EMGSS_R(0.25), EMGSS_R(3.0)};
    const emgss_real wv[5] = {EMGSS_R(-0.1), EMGSS_R(0.2), EMGSS_R(0.3), EMGSS_R(-0.2), EMGSS_R(-0.3)};
    memcpy(c->w[0], w, sizeof w);
    memcpy(c->wv[0], wv, sizeof wv);
    c->wq[0][0] = EMGSS_R(0.125);
    c->wq[0][1] = EMGSS_R(-0.5);
}

static const emgss_real F[5][2] = {
    {EMGSS_R(2.0), EMGSS_R(0.5)}, {EMGSS_R(3.0), EMGSS_R(0.25)}, {EMGSS_R(1.5), EMGSS_R(4.0)},
    {EMGSS_R(0.0), EMGSS_R(-1.0)}, {EMGSS_R(8.0), EMGSS_R(1.0)}};

static emgss_real lf(emgss_real v) { return emgss_log(v > EMGSS_R(1e-6) ? v : EMGSS_R(1e-6)); }

/* The read-out written out by hand: newest frame a (lag 0), frame b two frames earlier (lag 1). */
static void expect(const emgss_ridge_cfg *c, const emgss_real *a, const emgss_real *b, double *th, double *vel)
{
    const double a0 = (double)lf(a[0]), a1 = (double)lf(a[1]), b0 = (double)lf(b[0]), b1 = (double)lf(b[1]);
    *th = (double)c->w[0][0] + (double)c->w[0][1] * a0 + (double)c->w[0][2] * a1 + (double)c->w[0][3] * b0 +
          (double)c->w[0][4] * b1 + (double)c->wq[0][0] * a0 * a0 + (double)c->wq[0][1] * a1 * a1;
    *vel = (double)c->wv[0][0] + (double)c->wv[0][1] * a0 + (double)c->wv[0][2] * a1 + (double)c->wv[0][3] * b0 +
           (double)c->wv[0][4] * b1;
}

static void test_readout(void)
{
    static emgss_ridge_cfg c;
    make_cfg(&c);
    emgss_ridge r;
    emgss_real buf[8 + 8];
    /* 2 log-features + span 3 x (angle, velocity) accumulators */
    XT_EQ_INT(emgss_ridge_buf_len(&c, 1, 2), 8);
    XT_EQ_INT(EMGSS_RIDGE_BUF_LEN(2, 2, 1, 1, 2), 8);
    XT_EQ_INT(EMGSS_RIDGE_BUF_LEN(16, 6, 1, 2, 16), 16 + 91 * 4);
    XT_EQ_INT(EMGSS_RIDGE_BUF_LEN(0, 6, 1, 2, 16), 0);
    XT_EQ_INT(EMGSS_RIDGE_SPAN(3, 0), 3);   /* lag_step 0 counts as 1 */
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(buf); i++) buf[i] = CAN;
    XT_REQUIRE(emgss_ridge_init(&r, &c, 1, 2, buf, 8) == EMGSS_OK);
    emgss_real th[1] = {CAN}, vel[1] = {CAN};
    double eth, evel;
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), 0);   /* nothing pushed */
    emgss_ridge_push(&r, F[0], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), 0);
    emgss_ridge_push(&r, F[1], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), 0);   /* 2 of 3 frames: not full, no pad */
    XT_CHECK(th[0] == CAN && vel[0] == CAN && !emgss_ridge_valid(&r));
    emgss_ridge_push(&r, F[2], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), EMGSS_RIDGE_COMPUTED | EMGSS_RIDGE_VALID | EMGSS_RIDGE_FUSE);
    XT_CHECK(emgss_ridge_valid(&r));
    expect(&c, F[2], F[0], &eth, &evel);   /* lag 1 = two frames back, not one */
    XT_NEAR(th[0], eth, 1e-12, 1e-5);
    XT_NEAR(vel[0], evel, 1e-12, 1e-5);
    /* a non-positive feature is floored at 1e-6 before the log */
    emgss_ridge_push(&r, F[3], 1);
    XT_REQUIRE(emgss_ridge_read(&r, th, vel) & EMGSS_RIDGE_VALID);
    expect(&c, F[3], F[1], &eth, &evel);
    XT_NEAR(th[0], eth, 1e-12, 1e-5);
    XT_NEAR(vel[0], evel, 1e-12, 1e-5);
    /* validity: a frame that is not clean withholds FUSE for the next span (3) frames */
    emgss_ridge_push(&r, F[4], 0);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), EMGSS_RIDGE_COMPUTED | EMGSS_RIDGE_VALID);
    emgss_ridge_push(&r, F[0], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel) & EMGSS_RIDGE_FUSE, 0);
    emgss_ridge_push(&r, F[1], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel) & EMGSS_RIDGE_FUSE, 0);
    emgss_ridge_push(&r, F[2], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel) & EMGSS_RIDGE_FUSE, EMGSS_RIDGE_FUSE);
    for (size_t i = 8; i < EMGSS_ARRAY_LEN(buf); i++) XT_CHECK(buf[i] == CAN);
    /* reset: as fresh, bit for bit */
    emgss_ridge_reset(&r);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), 0);
    XT_CHECK(!emgss_ridge_valid(&r));
    emgss_ridge fresh;
    emgss_real fbuf[8];
    XT_REQUIRE(emgss_ridge_init(&fresh, &c, 1, 2, fbuf, 8) == EMGSS_OK);
    emgss_real t2[1], v2[1];
    for (int k = 0; k < 5; k++) {
        emgss_ridge_push(&r, F[k], 1);
        emgss_ridge_push(&fresh, F[k], 1);
        const unsigned b1 = emgss_ridge_read(&r, th, vel), b2 = emgss_ridge_read(&fresh, t2, v2);
        XT_EQ_INT(b1, b2);
        if (b1) XT_CHECK(memcmp(th, t2, sizeof th) == 0 && memcmp(vel, v2, sizeof vel) == 0);
    }
}

/* pad: the first frame fills the history, so the read-out runs (and may be fused) at once;
 * VALID waits for span real frames. */
static void test_pad(void)
{
    static emgss_ridge_cfg c;
    make_cfg(&c);
    c.pad = 1;
    emgss_ridge r;
    emgss_real buf[8];
    XT_REQUIRE(emgss_ridge_init(&r, &c, 1, 2, buf, 8) == EMGSS_OK);
    emgss_real th[1], vel[1];
    double eth, evel;
    emgss_ridge_push(&r, F[0], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), EMGSS_RIDGE_COMPUTED | EMGSS_RIDGE_FUSE);
    expect(&c, F[0], F[0], &eth, &evel);
    XT_NEAR(th[0], eth, 1e-12, 1e-5);
    emgss_ridge_push(&r, F[1], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), EMGSS_RIDGE_COMPUTED | EMGSS_RIDGE_FUSE);
    expect(&c, F[1], F[0], &eth, &evel);   /* lag 1 = the pad copy of frame 0 */
    XT_NEAR(th[0], eth, 1e-12, 1e-5);
    XT_CHECK(!emgss_ridge_valid(&r));
    emgss_ridge_push(&r, F[2], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), EMGSS_RIDGE_COMPUTED | EMGSS_RIDGE_VALID | EMGSS_RIDGE_FUSE);
    XT_CHECK(emgss_ridge_valid(&r));
    /* a first frame that is not clean: computed, not fused */
    emgss_ridge_reset(&r);
    emgss_ridge_push(&r, F[0], 0);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), EMGSS_RIDGE_COMPUTED);
}

static void test_rejection(void)
{
    static emgss_ridge_cfg c;
    emgss_ridge r;
    emgss_real buf[8];
    emgss_ridge_error e;
    make_cfg(&c);
    XT_EQ_INT(emgss_ridge_check(&c, 1, 2, &e), EMGSS_OK);
    XT_CHECK(e.field == NULL);
    XT_EQ_INT(emgss_ridge_init(&r, &c, 1, 2, buf, 7), EMGSS_ESIZE);
    XT_EQ_INT(emgss_ridge_init(&r, &c, 1, 2, NULL, 8), EMGSS_ESIZE);
    c.n_quad = 3;
    XT_EQ_INT(emgss_ridge_check(&c, 1, 2, &e), EMGSS_EINVAL);
    XT_CHECK(strcmp(e.field, "ridge.n_quad") == 0);
    XT_EQ_INT(emgss_ridge_init(&r, &c, 1, 2, buf, 8), EMGSS_EINVAL);
    make_cfg(&c);
    c.vel = 2;
    XT_EQ_INT(emgss_ridge_check(&c, 1, 2, &e), EMGSS_EINVAL);
    XT_CHECK(strcmp(e.field, "ridge.vel") == 0);
    make_cfg(&c);
    c.pad = 2;
    XT_EQ_INT(emgss_ridge_check(&c, 1, 2, &e), EMGSS_EINVAL);
    make_cfg(&c);
    c.gate = EMGSS_R(-1.0);
    XT_EQ_INT(emgss_ridge_check(&c, 1, 2, &e), EMGSS_EINVAL);
    XT_CHECK(strcmp(e.field, "ridge.gate") == 0);
    make_cfg(&c);
    c.n_lags = 129;   /* 129 x 2 > EMGSS_RIDGE_MAX */
    XT_EQ_INT(emgss_ridge_check(&c, 1, 2, &e), EMGSS_EINVAL);
    XT_CHECK(strcmp(e.field, "ridge.n_lags") == 0);
    make_cfg(&c);
    c.wv[0][4] = (emgss_real)NAN;
    XT_EQ_INT(emgss_ridge_check(&c, 1, 2, &e), EMGSS_ENUMERIC);
    XT_CHECK(strcmp(e.field, "ridge.wv") == 0 && e.index == 0 && e.entry == 4);
    c.vel = 0;   /* wv is not read */
    XT_EQ_INT(emgss_ridge_check(&c, 1, 2, &e), EMGSS_OK);
    make_cfg(&c);
    c.w[0][5] = (emgss_real)NAN;   /* past 1 + n_lags n_in = 5: not read */
    XT_EQ_INT(emgss_ridge_check(&c, 1, 2, &e), EMGSS_OK);
    XT_EQ_INT(emgss_ridge_check(&c, 0, 2, &e), EMGSS_EINVAL);
    XT_EQ_INT(emgss_ridge_check(&c, 1, 0, &e), EMGSS_EINVAL);
    /* off: no buffer, nothing computed */
    memset(&c, 0, sizeof c);
    XT_EQ_INT(emgss_ridge_init(&r, &c, 1, 2, NULL, 0), EMGSS_OK);
    emgss_real th[1] = {CAN}, vel[1] = {CAN};
    emgss_ridge_push(&r, F[0], 1);
    XT_EQ_INT(emgss_ridge_read(&r, th, vel), 0);
    XT_CHECK(th[0] == CAN && !emgss_ridge_valid(&r));
}

/* The transposed form against the direct form: the direct-form read-out, written in double
 * over a kept history of log-features (the pad fill: frames before the first are the first),
 * for 2 joints, 5 features, 7 lags 3 frames apart (span 19), 3 quadratic lags, velocities,
 * with and without pad, unclean frames and a reset part-way. Agreement to rounding of the
 * summation order, relative to the sum of the terms' magnitudes; the bits exactly. */
enum { RJ = 2, RF = 5, RL = 7, RS = 3, RQ = 3, RSPAN = (RL - 1) * RS + 1, RN = 120 };

static void direct(const emgss_ridge_cfg *c, const emgss_real (*lfh)[RF], int t, int t0, double *out, double *mag)
{
    for (int o = 0; o < 2 * RJ; o++) {
        const int j = o % RJ, v = o >= RJ;
        const emgss_real *w = v ? c->wv[j] : c->w[j];
        double acc = (double)w[0], m = fabs((double)w[0]);
        for (int l = 0; l < RL; l++) {
            const int k = t - l * RS < t0 ? t0 : t - l * RS;
            for (int i = 0; i < RF; i++) {
                const double h = (double)lfh[k][i], a = (double)w[1 + l * RF + i] * h;
                acc += a;
                m += fabs(a);
                if (!v && l < RQ) {
                    const double q = (double)c->wq[j][l * RF + i] * h * h;
                    acc += q;
                    m += fabs(q);
                }
            }
        }
        out[o] = acc;
        mag[o] = m;
    }
}

static void test_transposed_vs_direct(void)
{
    static emgss_ridge_cfg c;
    static emgss_real feat[RN][RF], lfh[RN][RF];
    xt_rng g = {20261220u};
    memset(&c, 0, sizeof c);
    c.n_lags = RL;
    c.lag_step = RS;
    c.n_quad = RQ;
    c.vel = 1;
    for (int j = 0; j < RJ; j++) {
        for (int i = 0; i < 1 + RL * RF; i++) {
            c.w[j][i] = (emgss_real)xt_rng_range(&g, -1.0, 1.0);
            c.wv[j][i] = (emgss_real)xt_rng_range(&g, -3.0, 3.0);
        }
        for (int i = 0; i < RQ * RF; i++) c.wq[j][i] = (emgss_real)xt_rng_range(&g, -0.2, 0.2);
    }
    for (int t = 0; t < RN; t++)
        for (int i = 0; i < RF; i++) {
            feat[t][i] = (emgss_real)exp(xt_rng_range(&g, -4.0, 2.0));
            lfh[t][i] = lf(feat[t][i]);
        }
    const int reset_at = 70;   /* the second run starts here */
    for (int pad = 0; pad <= 1; pad++) {
        c.pad = (uint8_t)pad;
        emgss_ridge r;
        emgss_real buf[RF + RSPAN * 2 * RJ + 4];
        for (size_t i = 0; i < EMGSS_ARRAY_LEN(buf); i++) buf[i] = CAN;
        XT_EQ_INT(emgss_ridge_buf_len(&c, RJ, RF), RF + RSPAN * 2 * RJ);
        XT_REQUIRE(emgss_ridge_init(&r, &c, RJ, RF, buf, RF + RSPAN * 2 * RJ) == EMGSS_OK);
        int t0 = 0, clean_run = 0, n_checked = 0;
        for (int t = 0; t < RN; t++) {
            if (t == reset_at) {
                emgss_ridge_reset(&r);
                t0 = t;
                clean_run = 0;
            }
            const int clean = (t % 23) != 5;
            emgss_ridge_push(&r, feat[t], clean);
            const int filled = t - t0 + 1;
            if (pad && filled == 1) clean_run = RSPAN - 1;
            clean_run = clean ? (clean_run < RSPAN ? clean_run + 1 : RSPAN) : 0;
            unsigned want = 0;
            if (filled >= RSPAN || pad) want = EMGSS_RIDGE_COMPUTED;
            if (want && filled >= RSPAN) want |= EMGSS_RIDGE_VALID;
            if (want && clean_run >= RSPAN) want |= EMGSS_RIDGE_FUSE;
            emgss_real th[RJ], vel[RJ];
            const unsigned bits = emgss_ridge_read(&r, th, vel);
            XT_EQ_INT(bits, want);
            XT_EQ_INT(emgss_ridge_valid(&r), filled >= RSPAN);
            if (!bits) continue;
            double ref[2 * RJ], mag[2 * RJ];
            direct(&c, (const emgss_real(*)[RF])lfh, t, t0, ref, mag);
            for (int o = 0; o < 2 * RJ; o++) {
                const double got = (double)(o < RJ ? th[o] : vel[o - RJ]);
                XT_NEAR(got, ref[o], XT_TOL(1e-14, 2e-6) * mag[o], 0.0);
            }
            n_checked++;
        }
        XT_EQ_INT(n_checked, pad ? RN : RN - 2 * (RSPAN - 1));
        for (size_t i = RF + RSPAN * 2 * RJ; i < EMGSS_ARRAY_LEN(buf); i++) XT_CHECK(buf[i] == CAN);
    }
}

int main(void)
{
    test_transposed_vs_direct();
    test_readout();
    test_pad();
    test_rejection();
    return XT_DONE();
}
