/* SPDX-License-Identifier: MIT */
/* test_activation.c: activation API: config rejection per field, split-block bit-identity,
 * reset determinism, guard canaries, non-finite policy, aliasing, eq. 1 near A = 0. */
#include <float.h>
#include <string.h>
#include "emgss/activation.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

#define SENT EMGSS_R(-12345.5)
#define NCH 2
#define NF 1500
#define D 13

static const emgss_real REFS[NCH] = {EMGSS_R(0.8), EMGSS_R(2.5)};

static emgss_act_cfg base_cfg(void)
{
    emgss_act_cfg c;
    emgss_act_cfg_default(&c);
    c.n_ch = NCH;
    c.ref = REFS;
    c.g1 = -0.8;
    c.g2 = -0.4;
    c.delay_samples = D;
    c.shape = -2.0;
    return c;
}

static void fill(emgss_real *x, size_t n, uint64_t seed)
{
    xt_rng r = {seed};
    for (size_t i = 0; i < n; i++) x[i] = (emgss_real)xt_rng_normal(&r);
}

static void test_rejection(void)
{
    static emgss_real st[EMGSS_ACT_STATE_LEN(NCH, EMGSS_ACT_MAX_DELAY)];
    const size_t L = EMGSS_ACT_STATE_LEN(NCH, D);
    emgss_act o, o0;
    memset(&o, 0x5A, sizeof o);
    o0 = o;
    emgss_act_cfg c = base_cfg();
    XT_EQ_INT(emgss_act_init(NULL, &c, st, L), EMGSS_EINVAL);
    XT_EQ_INT(emgss_act_init(&o, NULL, st, L), EMGSS_EINVAL);
    XT_EQ_INT(emgss_act_init(&o, &c, NULL, L), EMGSS_EINVAL);
    c.n_ch = 0;
    XT_EQ_INT(emgss_act_init(&o, &c, st, L), EMGSS_EINVAL);
    const emgss_real bad_refs[] = {EMGSS_R(0), EMGSS_R(-1), EMGSS_R(NAN), EMGSS_R(INFINITY)};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(bad_refs); i++) {
        emgss_real r2[NCH] = {EMGSS_R(1), bad_refs[i]};
        c = base_cfg();
        c.ref = r2;
        XT_EQ_INT(emgss_act_init(&o, &c, st, L), EMGSS_EINVAL);
    }
    const double bad_g[] = {1.0, -1.0, 1.5, -7.0, (double)NAN, (double)INFINITY, -(double)INFINITY};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(bad_g); i++) {
        c = base_cfg();
        c.g1 = bad_g[i];
        XT_EQ_INT(emgss_act_init(&o, &c, st, L), EMGSS_EINVAL);
        c = base_cfg();
        c.g2 = bad_g[i];
        XT_EQ_INT(emgss_act_init(&o, &c, st, L), EMGSS_EINVAL);
    }
    c = base_cfg();
    c.delay_samples = EMGSS_ACT_MAX_DELAY + 1u;
    XT_EQ_INT(emgss_act_init(&o, &c, st, EMGSS_ARRAY_LEN(st)), EMGSS_EINVAL);
    const double bad_a[] = {-3.0000001, -4.0, 1e-300, 0.5, (double)NAN, -(double)INFINITY};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(bad_a); i++) {
        c = base_cfg();
        c.shape = bad_a[i];
        XT_EQ_INT(emgss_act_init(&o, &c, st, L), EMGSS_EINVAL);
    }
    c = base_cfg();
    XT_EQ_INT(emgss_act_init(&o, &c, st, L - 1), EMGSS_ESIZE);
    XT_CHECK(memcmp(&o, &o0, sizeof o) == 0);  /* failures leave obj alone */
    /* edges that are valid */
    c = base_cfg();
    c.delay_samples = EMGSS_ACT_MAX_DELAY;
    XT_EQ_INT(emgss_act_init(&o, &c, st, EMGSS_ARRAY_LEN(st)), EMGSS_OK);
    const double ok_a[] = {-3.0, 0.0, -0.0, -1e-300};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(ok_a); i++) {
        c = base_cfg();
        c.shape = ok_a[i];
        XT_EQ_INT(emgss_act_init(&o, &c, st, L), EMGSS_OK);
    }
    c = base_cfg();
    c.g1 = 0.999999;
    c.g2 = -0.999999;
    c.ref = NULL;
    c.delay_samples = 0;
    XT_EQ_INT(emgss_act_init(&o, &c, st, EMGSS_ACT_STATE_LEN(NCH, 0)), EMGSS_OK);
    /* coefficients as documented */
    c = base_cfg();
    XT_REQUIRE(emgss_act_init(&o, &c, st, L) == EMGSS_OK);
    XT_CHECK(o.beta1 == (emgss_real)(-0.8 + -0.4));
    XT_CHECK(o.beta2 == (emgss_real)(-0.8 * -0.4));
    XT_NEAR(o.alpha, 1.0 + (double)o.beta1 + (double)o.beta2, 0.0, (double)EMGSS_REAL_EPS);
    XT_EQ_INT(o.delay, D);
}

static void run_whole(const emgss_act_cfg *c, const emgss_real *x, size_t nf, emgss_real *a, emgss_real *u)
{
    static emgss_real st[EMGSS_ACT_STATE_LEN(NCH, D)];
    emgss_act o;
    XT_REQUIRE(emgss_act_init(&o, c, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
    emgss_act_process(&o, x, a, u, nf);
}

static void test_split(void)
{
    static emgss_real x[NF * NCH], a[NF * NCH], u[NF * NCH], b[NF * NCH], v[NF * NCH];
    const double shapes[] = {-2.0, 0.0, -1e-9, -3.0};
    for (size_t t = 0; t < EMGSS_ARRAY_LEN(shapes); t++) {
        const uint64_t seed = 300 + t;
        fill(x, NF * NCH, seed);
        emgss_act_cfg c = base_cfg();
        c.shape = shapes[t];
        run_whole(&c, x, NF, a, u);
        static emgss_real st[EMGSS_ACT_STATE_LEN(NCH, D)];
        emgss_act o;
        XT_REQUIRE(emgss_act_init(&o, &c, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
        xt_rng r = {seed};
        for (size_t k = 0; k < NF;) {
            size_t m = (size_t)xt_rng_int(&r, 0, 40);
            if (m > NF - k) m = NF - k;
            emgss_act_process(&o, x + k * NCH, b + k * NCH, v + k * NCH, m);
            k += m;
        }
        XT_CHECK_MSG(memcmp(a, b, sizeof a) == 0 && memcmp(u, v, sizeof u) == 0,
                     "split differs, seed %llu", (unsigned long long)seed);
        if (shapes[t] == 0.0) XT_CHECK(memcmp(a, u, sizeof a) == 0);  /* A = 0: a == u exactly */
        /* u_out = NULL gives the same a; in place (a_out == in, then u_out == in) too */
        run_whole(&c, x, NF, b, NULL);
        XT_CHECK(memcmp(a, b, sizeof a) == 0);
        memcpy(b, x, sizeof b);
        run_whole(&c, b, NF, b, v);
        XT_CHECK(memcmp(a, b, sizeof a) == 0 && memcmp(u, v, sizeof u) == 0);
        memcpy(v, x, sizeof v);
        run_whole(&c, v, NF, b, v);
        XT_CHECK(memcmp(a, b, sizeof a) == 0 && memcmp(u, v, sizeof u) == 0);
    }
}

static void test_reset_copy(void)
{
    static emgss_real x[NF * NCH], y[NF * NCH], a[NF * NCH], b[NF * NCH];
    fill(x, NF * NCH, 41);
    fill(y, NF * NCH, 42);
    emgss_act_cfg c = base_cfg();
    run_whole(&c, x, NF, a, NULL);
    static emgss_real st[EMGSS_ACT_STATE_LEN(NCH, D)], st2[EMGSS_ACT_STATE_LEN(NCH, D)];
    emgss_act o, o2;
    XT_REQUIRE(emgss_act_init(&o, &c, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
    emgss_act_process(&o, y, b, NULL, 777);  /* mid-ring, non-zero history */
    emgss_act_reset(&o);
    emgss_act_process(&o, x, b, NULL, NF);
    XT_CHECK(memcmp(a, b, sizeof a) == 0);
    XT_REQUIRE(emgss_act_init(&o, &c, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
    XT_REQUIRE(emgss_act_init(&o2, &c, st2, EMGSS_ARRAY_LEN(st2)) == EMGSS_OK);
    emgss_act_process(&o, x, b, NULL, 600);
    emgss_act_copy_state(&o2, &o);
    emgss_act_process(&o2, x + 600 * NCH, b + 600 * NCH, NULL, NF - 600);
    XT_CHECK(memcmp(a, b, sizeof a) == 0);
}

static void test_canaries(void)
{
    enum { NFR = 40, L = EMGSS_ACT_STATE_LEN(NCH, D) };
    emgss_real x[NFR * NCH], st[L + 8], a[NFR * NCH + 8], u[NFR * NCH + 8];
    fill(x, NFR * NCH, 6);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(st); i++) st[i] = SENT;
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(a); i++) a[i] = u[i] = SENT;
    emgss_act_cfg c = base_cfg();
    emgss_act o;
    XT_REQUIRE(emgss_act_init(&o, &c, st, L) == EMGSS_OK);
    emgss_act_process(&o, x, a, u, NFR);
    emgss_act_reset(&o);
    emgss_act_process(&o, x, a, u, NFR);
    int ok = 1;
    for (size_t i = L; i < EMGSS_ARRAY_LEN(st); i++) ok &= st[i] == SENT;
    for (size_t i = NFR * NCH; i < EMGSS_ARRAY_LEN(a); i++) ok &= a[i] == SENT && u[i] == SENT;
    for (size_t i = 0; i < NFR * NCH; i++) ok &= a[i] != SENT && u[i] != SENT;
    XT_CHECK(ok);
}

static void test_nonfinite(void)
{
    enum { NFR = 200, K0 = 50 };
    emgss_real x[NFR * NCH], a0[NFR * NCH], u0[NFR * NCH], a[NFR * NCH], u[NFR * NCH];
    fill(x, NFR * NCH, 8);
    emgss_act_cfg c = base_cfg();
    run_whole(&c, x, NFR, a0, u0);
    const emgss_real bad[] = {EMGSS_R(NAN), EMGSS_R(INFINITY), EMGSS_R(-INFINITY)};
    for (size_t b = 0; b < 3; b++) {
        emgss_real y[NFR * NCH];
        memcpy(y, x, sizeof y);
        y[K0 * NCH + 0] = bad[b];
        static emgss_real st[EMGSS_ACT_STATE_LEN(NCH, D)];
        emgss_act o;
        XT_REQUIRE(emgss_act_init(&o, &c, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
        emgss_act_process(&o, y, a, u, NFR);
        int ok = 1;
        for (size_t k = 0; k < NFR; k++) {
            /* channel 1 untouched; channel 0 clean until the bad sample leaves the delay line,
             * non-finite from then on (two samples later at most for Inf, which becomes NaN) */
            ok &= a[k * NCH + 1] == a0[k * NCH + 1] && u[k * NCH + 1] == u0[k * NCH + 1];
            if (k < K0 + D) ok &= a[k * NCH] == a0[k * NCH];
            else if (k >= K0 + D + 2) ok &= isnan(u[k * NCH]) && isnan(a[k * NCH]);
            else ok &= !isfinite(u[k * NCH]);
        }
        XT_CHECK_MSG(ok, "non-finite policy, case %zu", b);
        /* reset recovers exactly */
        emgss_act_reset(&o);
        emgss_act_process(&o, x, a, u, NFR);
        XT_CHECK(memcmp(a, a0, sizeof a) == 0 && memcmp(u, u0, sizeof u) == 0);
    }
    XT_CHECK(isnan(emgss_act_nonlin(EMGSS_R(NAN), EMGSS_R(-1))));
    XT_CHECK(isnan(emgss_act_nonlin(EMGSS_R(NAN), EMGSS_R(0))));
}

static void test_rectify(void)
{
    emgss_real v[5] = {EMGSS_R(-1.5), EMGSS_R(0), EMGSS_R(-0.0), EMGSS_R(2), EMGSS_R(-INFINITY)};
    emgss_act_rectify(v, v, 5);
    XT_CHECK(v[0] == EMGSS_R(1.5) && v[1] == 0 && !signbit(v[2]) && v[3] == 2 && isinf(v[4]) && v[4] > 0);
}

/* eq. 1 in long double, as the reference for continuity near A = 0 */
static long double nl_ref(long double u, long double A)
{
    return expm1l(A * u) / expm1l(A);
}

static void test_nonlin(void)
{
    const emgss_real eps = EMGSS_REAL_EPS;
    /* end points exact for every A, A = 0 (and -0) linear exactly */
    const double As[] = {-3.0, -2.0, -1.0, -0.01, -1e-3, -1.01e-3, -0.99e-3, -1e-6, -1.01e-6,
                         -0.99e-6, -1e-8, -1e-12, -1e-30, -1e-300, -0.0, 0.0};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(As); i++) {
        const emgss_real A = (emgss_real)As[i];
        XT_CHECK(emgss_act_nonlin(0, A) == 0);
        XT_CHECK(emgss_act_nonlin(1, A) == 1);
    }
    for (int i = 0; i <= 100; i++) {
        const emgss_real u = (emgss_real)i / EMGSS_R(100);
        XT_CHECK(emgss_act_nonlin(u, 0) == u);
        XT_CHECK(emgss_act_nonlin(u, EMGSS_R(-0.0)) == u);
    }
    /* continuity and accuracy through A -> 0, both sides of the series switch: relative error
     * against a long double expm1 reference within a few eps of emgss_real */
    double worst = 0.0;
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(As); i++) {
        const emgss_real A = (emgss_real)As[i];
        if (A == 0 || fabs((double)A) < 1e-290) continue;
        for (int j = 1; j < 1000; j++) {
            const emgss_real u = (emgss_real)j / EMGSS_R(1000);
            const long double r = nl_ref((long double)u, (long double)A);
            const double e = (double)fabsl(((long double)emgss_act_nonlin(u, A) - r) / r);
            if (e > worst) worst = e;
        }
    }
    XT_CHECK_MSG(worst <= 4.0 * (double)eps, "eq. 1 near A = 0: rel err %.3g > 4 eps", worst);
    printf("eq. 1, A in [-3, -1e-30]: max relative error %.3g (%.2f eps)\n", worst, worst / (double)eps);
    /* tiny A where expm1(A u) / expm1(A) would underflow: still ~u */
    XT_NEAR(emgss_act_nonlin(EMGSS_R(0.3), EMGSS_R(-1e-30)), 0.3, 0.0, 2.0 * (double)eps);
    /* the jump across the switch (between -s and the next real towards 0) is a few ulp */
    const emgss_real s = EMGSS_ACT_SERIES_A;
#if EMGSS_REAL_IS_FLOAT
    const emgss_real in_series = nextafterf(-s, 0.0f);
#else
    const emgss_real in_series = nextafter(-s, 0.0);
#endif
    XT_CHECK(in_series > -s);
    for (int j = 1; j < 100; j++) {
        const emgss_real u = (emgss_real)j / EMGSS_R(100);
        const emgss_real below = emgss_act_nonlin(u, in_series),
                         above = emgss_act_nonlin(u, -s);
        XT_NEAR(below, above, 0.0, 4.0 * (double)eps);
    }
}

int main(void)
{
    test_rejection();
    test_split();
    test_reset_copy();
    test_canaries();
    test_nonfinite();
    test_rectify();
    test_nonlin();
    return XT_DONE();
}
