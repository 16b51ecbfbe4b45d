/* SPDX-License-Identifier: MIT */
/* test_irl.c: psi(m) (eq. 22), normalisation (eq. 23), the lambda fit; Table II worked
 * example, numpy.polyfit golden values, order reduction, rejection, canaries, properties. */
#include <math.h>
#include <string.h>
#include "emgss/irl.h"
#include "xt.h"
#include "rng.h"
#include "tol.h"
#include "ref.h"
XT_MAIN_DEFS

/* Table II of the paper: rows psi_RMS, psi_WC. */
static const double TAB2[6] = {0.6877, 2.1863, -0.9386, 1.6553, 8.6489, -2.4643};

static void test_table2_example(void)
{
    XT_NEAR(emgss_irl_psi(TAB2, 0.0), 0.6877, 0.0, 1e-15);
    XT_NEAR(emgss_irl_psi(TAB2 + 3, 0.0), 1.6553, 0.0, 1e-15);
    XT_NEAR(emgss_irl_psi(TAB2, 1.0), 1.9354, 0.0, 1e-14);
    XT_NEAR(emgss_irl_psi(TAB2 + 3, 1.0), 7.8399, 0.0, 1e-14);
    XT_NEAR(emgss_irl_psi(TAB2 + 3, 3.0), 5.4233, 0.0, 1e-14);
    XT_NEAR(emgss_irl_psi(TAB2, 3.0), -1.2008, 0.0, 1e-13); /* negative: see docs/model.md */
    emgss_irl irl;
    emgss_irl_cfg cfg = {2, TAB2, 0.0};
    XT_REQUIRE(emgss_irl_init(&irl, &cfg) == EMGSS_OK);
    XT_EQ_INT(irl.n_feat, 2);
    const emgss_real in[2] = {EMGSS_R(0.35), EMGSS_R(2.1)};
    emgss_real out[2];
    emgss_irl_process(&irl, in, out, 1);
    /* 0.35 / 0.6877 and 2.1 / 1.6553; float: one rounding of psi and of the quotient */
    XT_NEAR(out[0], 0.5089428529882216, 0.0, XT_TOL(1e-15, 2e-7));
    XT_NEAR(out[1], 1.2686522080589622, 0.0, XT_TOL(1e-15, 2e-7));
    /* the paper's own 3 kg session: psi_RMS(3) = -1.2008 <= 0 is rejected */
    cfg.load_kg = 3.0;
    XT_EQ_INT(emgss_irl_init(&irl, &cfg), EMGSS_EINVAL);
    /* WC alone at 3 kg is fine */
    emgss_irl_cfg cw = {1, TAB2 + 3, 3.0};
    XT_REQUIRE(emgss_irl_init(&irl, &cw) == EMGSS_OK);
    XT_NEAR(irl.psi[0], 5.4233, 0.0, XT_TOL(1e-14, 1e-7));
}

/* Golden values from numpy 1.24.2: numpy.polyfit(m, y, deg)[::-1] (see the comments). */
static void test_fit_golden(void)
{
    const double m[8] = {0, 0, 0, 1.5, 1.5, 3, 3, 3};
    const double y[8] = {0.70, 0.66, 0.69, 1.95, 2.01, -1.1, -1.25, -1.2};
    double lam[3];
    size_t used = 0;
    XT_EQ_INT(emgss_irl_fit(m, y, 8, 3, lam, &used), EMGSS_OK);
    XT_EQ_INT(used, 3);
    const double q[3] = {0.6833333333333336, 2.3511111111111105, -0.991111111111111}; /* polyfit deg 2 */
    XT_ARRAY_NEAR(lam, q, 3, 1e-14, 1e-13);
    XT_EQ_INT(emgss_irl_fit(m, y, 8, 2, lam, &used), EMGSS_OK);
    XT_EQ_INT(used, 2);
    const double l1[3] = {1.2408333333333328, -0.6222222222222221, 0.0}; /* polyfit deg 1 */
    XT_ARRAY_NEAR(lam, l1, 3, 1e-14, 1e-13);
    XT_EQ_INT(emgss_irl_fit(m, y, 8, 1, lam, &used), EMGSS_OK);
    double mean = 0.0;
    for (int i = 0; i < 8; i++) mean += y[i] / 8.0;
    XT_NEAR(lam[0], mean, 1e-15, 1e-14);
    XT_CHECK(lam[1] == 0.0 && lam[2] == 0.0);
}

/* Fewer distinct loads than coefficients: EMGSS_WREDUCED and the lower-order fit. */
static void test_fit_reduced(void)
{
    /* the paper's design: two loads, 0 and 3 kg -> the line through the two mean peaks */
    const double m[4] = {0, 0, 3, 3}, y[4] = {0.7, 0.68, 1.9, 1.95};
    double lam[3];
    size_t used = 9;
    XT_EQ_INT(emgss_irl_fit(m, y, 4, 3, lam, &used), EMGSS_WREDUCED);
    XT_EQ_INT(used, 2);
    XT_NEAR(lam[0], 0.69, 1e-15, 1e-14);               /* numpy.polyfit(m, y, 1) */
    XT_NEAR(lam[1], 0.41166666666666646, 1e-15, 1e-13);
    XT_CHECK(lam[2] == 0.0);
    XT_EQ_INT(emgss_irl_fit(m, y, 4, 2, lam, &used), EMGSS_OK);
    /* one load: the mean */
    const double m1[3] = {2, 2, 2}, y1[3] = {1.0, 2.0, 4.5};
    XT_EQ_INT(emgss_irl_fit(m1, y1, 3, 3, lam, &used), EMGSS_WREDUCED);
    XT_EQ_INT(used, 1);
    XT_NEAR(lam[0], 2.5, 1e-15, 1e-15);
    XT_CHECK(lam[1] == 0.0 && lam[2] == 0.0);
    XT_EQ_INT(emgss_irl_fit(m1, y1, 3, 2, lam, &used), EMGSS_WREDUCED);
    XT_EQ_INT(emgss_irl_fit(m1, y1, 3, 1, lam, &used), EMGSS_OK);
    /* single point */
    XT_EQ_INT(emgss_irl_fit(m1, y1, 1, 3, lam, NULL), EMGSS_WREDUCED);
    XT_CHECK(lam[0] == 1.0);
    /* loads within 1e-9 count as one */
    const double mc[3] = {1.0, 1.0 + 1e-12, 1.0 - 1e-12}, yc[3] = {1.0, 1.1, 1.2};
    XT_EQ_INT(emgss_irl_fit(mc, yc, 3, 3, lam, &used), EMGSS_WREDUCED);
    XT_EQ_INT(used, 1);
}

static void test_fit_rejection(void)
{
    const double m[3] = {0, 1, 2}, y[3] = {1, 2, 3};
    double lam[3] = {7, 7, 7};
    XT_EQ_INT(emgss_irl_fit(m, y, 0, 3, lam, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_irl_fit(NULL, y, 3, 3, lam, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_irl_fit(m, NULL, 3, 3, lam, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_irl_fit(m, y, 3, 3, NULL, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_irl_fit(m, y, 3, 0, lam, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_irl_fit(m, y, 3, 4, lam, NULL), EMGSS_EINVAL);
    const double mn[3] = {0, (double)NAN, 2}, yi[3] = {1, (double)INFINITY, 3}, mneg[3] = {0, -1, 2};
    XT_EQ_INT(emgss_irl_fit(mn, y, 3, 3, lam, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_irl_fit(m, yi, 3, 3, lam, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_irl_fit(mneg, y, 3, 3, lam, NULL), EMGSS_EINVAL);
    XT_CHECK(lam[0] == 7 && lam[1] == 7 && lam[2] == 7);
}

/* Properties of the fit: exact quadratics are recovered; the fit is invariant to shifting and
 * scaling of the peaks; offset loads (e.g. total mass 60..63 kg) stay accurate. */
static void test_fit_properties(void)
{
    const uint64_t seed = 123u;
    xt_rng r = {seed};
    double worst = 0.0, worst_off = 0.0;
    for (int it = 0; it < 500; it++) {
        const double lt[3] = {xt_rng_range(&r, 0.1, 3.0), xt_rng_normal(&r), 0.5 * xt_rng_normal(&r)};
        const int n = xt_rng_int(&r, 3, 40);
        double m[40], y[40], lam[3];
        const double off = (it % 2) ? 60.0 : 0.0;
        for (int i = 0; i < n; i++) {
            m[i] = off + (i < 3 ? 1.5 * i : xt_rng_range(&r, 0.0, 3.0)); /* >= 3 distinct */
            y[i] = emgss_irl_psi(lt, m[i]);
        }
        XT_REQUIRE(emgss_irl_fit(m, y, (size_t)n, 3, lam, NULL) == EMGSS_OK);
        double e = 0.0, ys = 0.0;
        for (int i = 0; i < n; i++) {
            const double d = fabs(emgss_irl_psi(lam, m[i]) - y[i]);
            if (d > e) e = d;
            if (fabs(y[i]) > ys) ys = fabs(y[i]);
        }
        e /= ys;
        if (off == 0.0) {
            if (e > worst) worst = e;
            XT_ARRAY_NEAR(lam, lt, 3, 1e-11, 1e-10);
        } else if (e > worst_off) {
            worst_off = e;
        }
        /* affine in the data: fit(2 y + 1) = 2 fit(y) + [1, 0, 0] */
        double y2[40], lam2[3];
        for (int i = 0; i < n; i++) y2[i] = 2.0 * y[i] + 1.0;
        XT_REQUIRE(emgss_irl_fit(m, y2, (size_t)n, 3, lam2, NULL) == EMGSS_OK);
        for (int i = 0; i < n; i++)
            XT_NEAR(emgss_irl_psi(lam2, m[i]), 2.0 * emgss_irl_psi(lam, m[i]) + 1.0, 1e-9 * (ys + 1.0), 0.0);
    }
    printf("fit: max normwise psi error %.3g (loads 0..3 kg), %.3g (loads 60..63 kg)\n", worst, worst_off);
    XT_CHECK(worst <= 1e-13);
    /* at 60 kg the monomial lambdas cancel (lambda0 ~ lambda2 * 3600); psi at the data is
     * still good to rounding (measured 1.3e-15) */
    XT_CHECK(worst_off <= 1e-12);
    (void)seed;
}

static void test_init_rejection(void)
{
    emgss_irl irl, before;
    emgss_irl_cfg good = {2, TAB2, 1.0};
    XT_REQUIRE(emgss_irl_init(&irl, &good) == EMGSS_OK);
    before = irl;
    emgss_irl_cfg c;
    double bad[6];
#define REJ(stmt, want) do { c = good; memcpy(bad, TAB2, sizeof bad); c.lambda = bad; stmt; \
    XT_EQ_INT(emgss_irl_init(&irl, &c), want); \
    if ((want) != EMGSS_OK) XT_CHECK(memcmp(&irl, &before, sizeof irl) == 0); /* unchanged */ \
    else XT_REQUIRE(emgss_irl_init(&irl, &good) == EMGSS_OK); } while (0)
    XT_EQ_INT(emgss_irl_init(NULL, &good), EMGSS_EINVAL);
    XT_EQ_INT(emgss_irl_init(&irl, NULL), EMGSS_EINVAL);
    REJ(c.lambda = NULL, EMGSS_EINVAL);
    REJ(c.n_feat = 0, EMGSS_EINVAL);
    REJ(c.n_feat = EMGSS_IRL_MAX_FEAT + 1, EMGSS_EINVAL);
    REJ(c.load_kg = -0.5, EMGSS_EINVAL);
    REJ(c.load_kg = (double)NAN, EMGSS_ENUMERIC);
    REJ(c.load_kg = (double)INFINITY, EMGSS_ENUMERIC);
    REJ(bad[4] = (double)NAN, EMGSS_ENUMERIC);
    REJ(bad[2] = (double)-INFINITY, EMGSS_ENUMERIC);
    REJ(bad[0] = -1.9354 + 0.6877, EMGSS_EINVAL);   /* psi_RMS(1) == 0 (to rounding) */
    REJ((bad[0] = 0.0, bad[1] = 0.0, bad[2] = 0.0), EMGSS_EINVAL); /* psi == 0 exactly */
    REJ(bad[3] = -20.0, EMGSS_EINVAL);
    REJ(c.load_kg = 3.0, EMGSS_EINVAL);              /* Table II's psi_RMS(3) < 0 */
    REJ(bad[0] = 1e300, XT_IS_FLOAT ? EMGSS_ENUMERIC : EMGSS_OK); /* psi fits a double only */
    REJ((bad[0] = 1e300, bad[1] = 1e300), XT_IS_FLOAT ? EMGSS_ENUMERIC : EMGSS_OK);
    REJ((bad[0] = 1e308, bad[1] = 1e308), EMGSS_ENUMERIC); /* psi overflows to Inf */
#undef REJ
    /* reset determinism: a re-init with the same cfg is bit-identical */
    emgss_irl a, b;
    XT_REQUIRE(emgss_irl_init(&a, &good) == EMGSS_OK);
    XT_REQUIRE(emgss_irl_init(&b, &good) == EMGSS_OK);
    XT_CHECK(memcmp(&a, &b, sizeof a) == 0);
}

/* Split-block equality, in-place, guard canaries, non-finite propagation. */
static void test_process(void)
{
    double lam[3 * 5];
    xt_rng r = {8u};
    for (int f = 0; f < 5; f++) {
        lam[3 * f] = xt_rng_range(&r, 0.5, 2.0);
        lam[3 * f + 1] = xt_rng_range(&r, 0.0, 1.0);
        lam[3 * f + 2] = xt_rng_range(&r, -0.1, 0.1);
    }
    emgss_irl irl;
    emgss_irl_cfg cfg = {5, lam, 2.5};
    XT_REQUIRE(emgss_irl_init(&irl, &cfg) == EMGSS_OK);
    for (int f = 0; f < 5; f++) XT_NEAR(irl.psi[f], emgss_irl_psi(lam + 3 * f, 2.5), 0.0, XT_TOL(0.0, 1e-7));
    enum { N = 300 };
    static emgss_real in[N * 5], whole[N * 5], parts[N * 5 + 8], inplace[N * 5];
    for (int i = 0; i < N * 5; i++) in[i] = (emgss_real)xt_rng_range(&r, 0.0, 3.0);
    emgss_irl_process(&irl, in, whole, N);
    for (int k = 0; k < N; k++)
        for (int f = 0; f < 5; f++) XT_CHECK(whole[5 * k + f] == in[5 * k + f] / irl.psi[f]);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(parts); i++) parts[i] = EMGSS_R(-5.0);
    size_t k = 0;
    while (k < N) {
        size_t c = (size_t)xt_rng_int(&r, 0, 17);
        if (c > N - k) c = N - k;
        emgss_irl_process(&irl, in + 5 * k, parts + 5 * k, c);
        k += c;
    }
    XT_CHECK(memcmp(parts, whole, sizeof whole) == 0);
    for (size_t i = N * 5; i < EMGSS_ARRAY_LEN(parts); i++) XT_CHECK(parts[i] == EMGSS_R(-5.0));
    memcpy(inplace, in, sizeof in);
    emgss_irl_process(&irl, inplace, inplace, N);
    XT_CHECK(memcmp(inplace, whole, sizeof whole) == 0);
    /* NaN/Inf propagate to their own element only */
    emgss_real x[5] = {EMGSS_R(1.0), (emgss_real)NAN, (emgss_real)INFINITY, EMGSS_R(-1.0), EMGSS_R(0.0)}, y[5];
    emgss_irl_process(&irl, x, y, 1);
    XT_CHECK(isnan(y[1]) && isinf(y[2]) && y[2] > 0);
    XT_CHECK(isfinite(y[0]) && isfinite(y[3]) && y[4] == EMGSS_R(0.0));
    emgss_irl_process(&irl, NULL, NULL, 0);
}

/* Extra reference (tools/ref/gen_model.py): numpy.polyfit on noisy data sets, including two
 * loads (reduced order), offset loads (60..63 kg) and a single load. psi at the data is
 * compared normwise (the monomial lambdas of offset loads are ill-conditioned by nature;
 * they are compared only to 1e-6 there). */
static void test_golden_polyfit(void)
{
    char **names = NULL;
    const size_t n = xt_ref_list("extra_model_irl_fit_", ".txt", &names);
    XT_CHECK(n >= 5);
    for (size_t f = 0; f < n; f++) {
        xt_ref r;
        XT_REQUIRE(xt_ref_load(&r, names[f]) == 0);
        double m[64], y[64], want[3], lam[3], pc[64], pr[64];
        XT_REQUIRE(r.rows <= 64 && r.cols == 2);
        XT_REQUIRE(xt_parse_list(xt_ref_get(&r, "lambda"), want, 3) == 3);
        const size_t used_want = (size_t)xt_ref_num(&r, "n_coef_used");
        for (size_t i = 0; i < r.rows; i++) { m[i] = xt_ref_at(&r, i, 0); y[i] = xt_ref_at(&r, i, 1); }
        size_t used = 0;
        const emgss_status st = emgss_irl_fit(m, y, r.rows, 3, lam, &used);
        XT_EQ_INT(st, used_want < 3 ? EMGSS_WREDUCED : EMGSS_OK);
        XT_EQ_INT(used, used_want);
        double mmax = 0.0;
        for (size_t i = 0; i < r.rows; i++) {
            pc[i] = emgss_irl_psi(lam, m[i]);
            pr[i] = emgss_irl_psi(want, m[i]);
            if (m[i] > mmax) mmax = m[i];
        }
        const double e = xt_nw_err(pc, pr, r.rows, 1, 1);
        printf("%s: psi nw err %.3g, lambda = [%.6g %.6g %.6g]\n", names[f], e, lam[0], lam[1], lam[2]);
        XT_CHECK(e <= 1e-10);
        XT_ARRAY_NEAR(lam, want, 3, 1e-12, mmax > 10.0 ? 1e-6 : 1e-10);
        xt_ref_free(&r);
    }
    xt_ref_list_free(names, n);
}

int main(void)
{
    test_golden_polyfit();
    test_table2_example();
    test_fit_golden();
    test_fit_reduced();
    test_fit_rejection();
    test_fit_properties();
    test_init_rejection();
    test_process();
    return XT_DONE();
}
