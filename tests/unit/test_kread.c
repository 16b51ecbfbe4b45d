/* SPDX-License-Identifier: MIT */
/* test_kread.c: the kernel read-out module: a hand-computed Nadaraya-Watson read-out (lag
 * order, lag_step, the prototype weights b), the ring wrap over many frames, pad fill, the
 * validity and clean rules, config rejection. */
#include <math.h>
#include <string.h>
#include "emgss/kread.h"
#include "xt.h"
XT_MAIN_DEFS

#define NIN 2u

/* 2 joints, 2 features, lags 0 and 3 (n_lags 2, lag_step 3: span 4), 3 prototypes. */
static void make_cfg(emgss_kread_cfg *c)
{
    memset(c, 0, sizeof *c);
    c->n_k = 3;
    c->n_lags = 2;
    c->lag_step = 3;
    const emgss_real wt[4] = {EMGSS_R(0.5), EMGSS_R(2.0), EMGSS_R(1.0), EMGSS_R(0.25)};
    memcpy(c->wt, wt, sizeof wt);
    const emgss_real cc[3][4] = {{EMGSS_R(0.0), EMGSS_R(0.5), EMGSS_R(1.0), EMGSS_R(-0.5)},
                                 {EMGSS_R(1.0), EMGSS_R(-1.0), EMGSS_R(0.0), EMGSS_R(0.5)},
                                 {EMGSS_R(2.0), EMGSS_R(0.0), EMGSS_R(1.5), EMGSS_R(1.0)}};
    for (int k = 0; k < 3; k++) memcpy(c->c[k], cc[k], sizeof cc[k]);
    c->b[0] = EMGSS_R(0.0);
    c->b[1] = EMGSS_R(1.0);
    c->b[2] = EMGSS_R(-0.5);
    for (int k = 0; k < 3; k++) {
        c->y[k][0] = (emgss_real)(0.3 * k - 0.2);
        c->y[k][1] = (emgss_real)(1.0 - 0.4 * k);
    }
}

/* The frame sequence: features of frame t (positive, varied). */
static void feat_of(unsigned t, emgss_real *f)
{
    f[0] = (emgss_real)exp(0.7 * sin(0.9 * t));
    f[1] = (emgss_real)exp(0.5 * cos(1.3 * t) - 0.2);
}

/* The read-out by hand (double): the newest frame t (lag 0), frame t - 3 (lag 1). */
static void expect(const emgss_kread_cfg *c, unsigned t, double *th)
{
    double x[4], d[3], num[2] = {0, 0}, den = 0.0;
    emgss_real f[NIN];
    feat_of(t, f);
    x[0] = log((double)f[0]);
    x[1] = log((double)f[1]);
    feat_of(t - 3u, f);
    x[2] = log((double)f[0]);
    x[3] = log((double)f[1]);
    for (int k = 0; k < 3; k++) {
        d[k] = 0.0;
        for (int i = 0; i < 4; i++) d[k] += (double)c->wt[i] * (x[i] - (double)c->c[k][i]) * (x[i] - (double)c->c[k][i]);
        const double w = exp((double)c->b[k] - d[k]);
        den += w;
        for (int j = 0; j < 2; j++) num[j] += w * (double)c->y[k][j];
    }
    th[0] = num[0] / den;
    th[1] = num[1] / den;
}

static void test_values(void)
{
    emgss_kread_cfg c;
    make_cfg(&c);
    emgss_real buf[EMGSS_KREAD_BUF_LEN(3, 2, 3, NIN) + 1];
    XT_EQ_INT(emgss_kread_buf_len(&c, NIN), 8);
    buf[8] = EMGSS_R(-777.25);   /* canary */
    emgss_kread k;
    XT_REQUIRE(emgss_kread_init(&k, &c, 2, NIN, 0, buf, 8) == EMGSS_OK);
    const double tol = EMGSS_REAL_IS_FLOAT ? 1e-5 : 1e-12;
    for (unsigned t = 0; t < 40; t++) {   /* the ring wraps ten times */
        emgss_real f[NIN], th[2] = {0, 0};
        feat_of(t, f);
        emgss_kread_push(&k, f, 1);
        const unsigned bits = emgss_kread_read(&k, th);
        if (t < 3) {
            XT_EQ_INT(bits, 0);   /* no pad: the history is not full yet */
            continue;
        }
        XT_EQ_INT(bits, EMGSS_KREAD_COMPUTED | EMGSS_KREAD_VALID | EMGSS_KREAD_FUSE);
        double e[2];
        expect(&c, t, e);
        XT_NEAR(th[0], e[0], tol, 0);
        XT_NEAR(th[1], e[1], tol, 0);
    }
    XT_CHECK(buf[8] == EMGSS_R(-777.25));
    /* a dirty frame: not fusable until span clean frames again */
    emgss_real f[NIN], th[2];
    feat_of(40, f);
    emgss_kread_push(&k, f, 0);
    XT_EQ_INT(emgss_kread_read(&k, th), EMGSS_KREAD_COMPUTED | EMGSS_KREAD_VALID);
    for (unsigned t = 41; t < 45; t++) {
        feat_of(t, f);
        emgss_kread_push(&k, f, 1);
    }
    XT_EQ_INT(emgss_kread_read(&k, th) & EMGSS_KREAD_FUSE, EMGSS_KREAD_FUSE);
    /* reset: empty again */
    emgss_kread_reset(&k);
    XT_EQ_INT(emgss_kread_read(&k, th), 0);
}

/* pad: the first frame stands for the history; valid only after span real frames. */
static void test_pad(void)
{
    emgss_kread_cfg c;
    make_cfg(&c);
    emgss_real buf[8];
    emgss_kread k;
    XT_REQUIRE(emgss_kread_init(&k, &c, 2, NIN, 1, buf, 8) == EMGSS_OK);
    emgss_real f[NIN], th[2];
    feat_of(0, f);
    emgss_kread_push(&k, f, 1);
    XT_EQ_INT(emgss_kread_read(&k, th), EMGSS_KREAD_COMPUTED | EMGSS_KREAD_FUSE);
    /* the padded history is frame 0 at every lag: the read-out of a constant history */
    emgss_kread_cfg c2 = c;
    double x[4] = {log((double)f[0]), log((double)f[1]), log((double)f[0]), log((double)f[1])}, num = 0, den = 0;
    for (int p = 0; p < 3; p++) {
        double d = 0;
        for (int i = 0; i < 4; i++) d += (double)c2.wt[i] * (x[i] - (double)c2.c[p][i]) * (x[i] - (double)c2.c[p][i]);
        den += exp((double)c2.b[p] - d);
        num += exp((double)c2.b[p] - d) * (double)c2.y[p][0];
    }
    XT_NEAR(th[0], num / den, EMGSS_REAL_IS_FLOAT ? 1e-5 : 1e-12, 0);
    for (unsigned t = 1; t < 4; t++) {
        feat_of(t, f);
        emgss_kread_push(&k, f, 1);
        const unsigned bits = emgss_kread_read(&k, th);
        XT_EQ_INT(bits & EMGSS_KREAD_VALID, t == 3 ? EMGSS_KREAD_VALID : 0u);
    }
}

static void test_refusals(void)
{
    emgss_kread_cfg c;
    emgss_kread_error e;
    make_cfg(&c);
    XT_EQ_INT(emgss_kread_check(&c, 2, NIN, &e), EMGSS_OK);
    XT_CHECK(e.field == NULL);
    XT_EQ_INT(emgss_kread_check(NULL, 2, NIN, &e), EMGSS_EINVAL);
    XT_EQ_INT(emgss_kread_check(&c, 0, NIN, &e), EMGSS_EINVAL);
    XT_CHECK(e.field && strcmp(e.field, "n_joints") == 0);
    c.n_lags = 0;
    XT_EQ_INT(emgss_kread_check(&c, 2, NIN, &e), EMGSS_EINVAL);
    XT_CHECK(e.field && strcmp(e.field, "kread.n_lags") == 0);
    XT_EQ_INT(emgss_kread_check(&c, 2, EMGSS_KREAD_MAX_DIM + 1u, &e), EMGSS_EINVAL);
    make_cfg(&c);
    c.wt[3] = EMGSS_R(-1.0);
    XT_EQ_INT(emgss_kread_check(&c, 2, NIN, &e), EMGSS_ENUMERIC);
    XT_CHECK(e.field && strcmp(e.field, "kread.wt") == 0 && e.entry == 3);
    make_cfg(&c);
    c.c[2][1] = (emgss_real)NAN;
    XT_EQ_INT(emgss_kread_check(&c, 2, NIN, &e), EMGSS_ENUMERIC);
    XT_CHECK(e.field && strcmp(e.field, "kread.c") == 0 && e.index == 2 && e.entry == 1);
    make_cfg(&c);
    c.y[1][1] = (emgss_real)INFINITY;
    XT_EQ_INT(emgss_kread_check(&c, 2, NIN, &e), EMGSS_ENUMERIC);
    XT_CHECK(e.field && strcmp(e.field, "kread.y") == 0 && e.index == 1);
    /* off: nothing else is read, no buffer needed */
    memset(&c, 0xFF, sizeof c);
    c.n_k = 0;
    XT_EQ_INT(emgss_kread_check(&c, 2, NIN, &e), EMGSS_OK);
    XT_EQ_INT(emgss_kread_buf_len(&c, NIN), 0);
    emgss_kread k;
    XT_EQ_INT(emgss_kread_init(&k, &c, 2, NIN, 0, NULL, 0), EMGSS_OK);
    emgss_real th[2];
    XT_EQ_INT(emgss_kread_read(&k, th), 0);
    /* a buffer too short */
    make_cfg(&c);
    emgss_real buf[8];
    XT_EQ_INT(emgss_kread_init(&k, &c, 2, NIN, 0, buf, 7), EMGSS_ESIZE);
}

int main(void)
{
    test_values();
    test_pad();
    test_refusals();
    return XT_DONE();
}
