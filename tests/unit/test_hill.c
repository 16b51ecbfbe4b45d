/* SPDX-License-Identifier: MIT */
/* test_hill.c: Hill muscle (eqs. 2-11), corrected eq. 13 against the direct physics, rejection. */
#include <math.h>
#include <string.h>
#include "emgss/hill.h"
#include "xt.h"
#include "rng.h"
#include "tol.h"
#include "ref.h"
XT_MAIN_DEFS

/* eqs. 2-11 written out independently of src/hill.c (angle inside 0.5 <= l <= 1.5). */
static double direct_accel(const emgss_hill_cfg *p, double th, double a, double *scale)
{
    const double sign = p->arm == EMGSS_HILL_ARM_VIRTUAL_WORK ? -1.0 : 1.0;
    const double lmt = p->b0_m + p->b1_m_per_rad * th;             /* eq. 8 */
    const double lm = (lmt - p->lt_m) / cos(p->phi_rad);           /* eq. 7 */
    const double l = lm / p->l0_m;                                 /* eq. 3 */
    const double fa = (l >= 0.5 && l <= 1.5) ? p->q0 + p->q1 * l + p->q2 * l * l : 0.0; /* eq. 6 */
    const double fp = exp(10.0 * l - 15.0);
    const double r = sign * p->b1_m_per_rad;                       /* eq. 9 */
    const double act_t = fa * 1.0 * a * p->f0_newton * cos(p->phi_rad) * r; /* eqs. 4, 5, 10 */
    const double pas_t = fp * p->f0_newton * cos(p->phi_rad) * r;
    const double grav = p->tau_egm_newton_m * sin(th);             /* eq. 11 */
    if (scale != NULL) *scale = (fabs(act_t) + fabs(pas_t) + fabs(grav)) / p->inertia_kg_m2;
    return (act_t + pas_t - grav) / p->inertia_kg_m2;
}

/* The printed eq. 13 (k_i = q_i), to show where it departs from eqs. 2-11. */
static void printed_eq13(const emgss_hill_cfg *p, double s[5])
{
    const double F0 = p->f0_newton, b0 = p->b0_m, b1 = p->b1_m_per_rad, lt = p->lt_m, l0 = p->l0_m;
    const double c = cos(p->phi_rad), I = p->inertia_kg_m2;
    s[0] = p->q0 * F0 * b1 * c / I + p->q1 * F0 * (b0 - lt) * b1 / (l0 * I) +
           p->q2 * F0 * (b0 - lt) * (b0 - lt) * b1 / (l0 * l0 * I * c);
    s[1] = p->q1 * F0 * b1 * b1 / (l0 * I) + 2.0 * p->q2 * (b0 - lt) * b1 * b1 / (l0 * l0 * I * c);
    s[2] = p->q2 * F0 * b1 * b1 * b1 / I;
    s[3] = F0 * b1 * c / I * exp(10.0 * (b0 - lt) * b1 * b1 / (l0 * c) - 15.0);
    s[4] = 10.0 * b1 / (l0 * c);
}

static void random_cfg(xt_rng *r, emgss_hill_cfg *p)
{
    emgss_hill_cfg_default(p);
    p->f0_newton = xt_rng_range(r, 50.0, 6000.0);
    p->l0_m = xt_rng_range(r, 0.02, 0.35);
    p->lt_m = xt_rng_range(r, 0.0, 0.45);
    p->phi_rad = xt_rng_range(r, 0.0, 0.6);
    p->b1_m_per_rad = xt_rng_range(r, 0.004, 0.08) * (xt_rng_unif(r) < 0.5 ? -1.0 : 1.0);
    /* b0 such that l(theta0) = l_target at some theta0 in [-1.5, 2]: the valid band then
     * crosses the usual joint range */
    const double theta0 = xt_rng_range(r, -1.5, 2.0), ltarget = xt_rng_range(r, 0.6, 1.4);
    p->b0_m = p->lt_m + ltarget * p->l0_m * cos(p->phi_rad) - p->b1_m_per_rad * theta0;
    if (p->b0_m <= 0.0) p->b0_m = 0.01 + xt_rng_unif(r) * 0.1; /* still valid, band moves */
    p->inertia_kg_m2 = xt_rng_range(r, 0.02, 3.0);
    p->tau_egm_newton_m = xt_rng_range(r, 0.0, 60.0);
    p->q0 = -2.12 + 0.3 * xt_rng_normal(r);
    p->q1 = 6.09 + 0.3 * xt_rng_normal(r);
    p->q2 = -3.20 + 0.3 * xt_rng_normal(r);
    p->arm = xt_rng_unif(r) < 0.5 ? EMGSS_HILL_ARM_PAPER : EMGSS_HILL_ARM_VIRTUAL_WORK;
}

static void test_defaults_and_golden(void)
{
    emgss_hill_cfg p;
    emgss_hill_cfg_default(&p);
    XT_EQ_INT(emgss_hill_validate(&p), EMGSS_OK);
    XT_CHECK(p.q0 == -2.12 && p.q1 == 6.09 && p.q2 == -3.20 && p.arm == EMGSS_HILL_ARM_PAPER);
    double s[EMGSS_HILL_NS];
    XT_EQ_INT(emgss_hill_coefs(&p, s), EMGSS_OK);
    /* Hand computation (docs/model.md worked example; python3 float64 of the same formulas):
     * c = cos 0.1, u0 = 0.1/(0.1 c), u1 = 0.04/(0.1 c), K = 1000 c 0.04/0.5. */
    const double want[EMGSS_HILL_NS] = {61.16193845833025, -10.948284088413201, -41.165656817682645,
                                        0.563959670106153, 4.020083673601821, 40.0};
    XT_ARRAY_NEAR(s, want, EMGSS_HILL_NS, 0.0, 1e-14);
    /* one point: theta 0.5 rad, a 0.3 -> l = 1.20602510208, thdd = -1.34892079696902 */
    XT_NEAR(emgss_hill_lnorm(&p, 0.5), 1.2060251020805464, 0.0, 1e-15);
    XT_NEAR(emgss_hill_accel(&p, 0.5, 0.3), -1.3489207969690185, 0.0, 1e-13);
    XT_NEAR(emgss_hill_eq12(s, 0.5, 0.3), -1.3489207969690185, 0.0, 1e-13);
    /* pieces */
    XT_CHECK(emgss_hill_fa(&p, 0.4999) == 0.0 && emgss_hill_fa(&p, 1.5001) == 0.0);
    XT_NEAR(emgss_hill_fa(&p, 1.0), -2.12 + 6.09 - 3.20, 0.0, 1e-15);
    XT_NEAR(emgss_hill_fa(&p, 0.5), -2.12 + 6.09 * 0.5 - 3.20 * 0.25, 0.0, 1e-15);
    XT_NEAR(emgss_hill_fp(1.5), 1.0, 0.0, 0.0);
    XT_NEAR(emgss_hill_fp(1.0), exp(-5.0), 0.0, 1e-15);
    XT_CHECK(emgss_hill_fv(0.7) == 1.0 && emgss_hill_fv(-3.0) == 1.0);
    XT_NEAR(emgss_hill_lmt(&p, 1.0), 0.34, 0.0, 1e-15);
    XT_CHECK(emgss_hill_moment_arm(&p) == 0.04);
    p.arm = EMGSS_HILL_ARM_VIRTUAL_WORK;
    XT_CHECK(emgss_hill_moment_arm(&p) == -0.04);
    double sv[EMGSS_HILL_NS];
    XT_EQ_INT(emgss_hill_coefs(&p, sv), EMGSS_OK);
    for (int i = 0; i < 4; i++) XT_CHECK(sv[i] == -s[i]);
    XT_CHECK(sv[4] == s[4] && sv[5] == s[5]);
}

/* The central check of issue 3: eq. 12 with emgss_hill_coefs() equals (tau - tau_eg)/I_e
 * from eqs. 2-11, for random valid parameter sets and angles with l in [0.5, 1.5].
 * Relative to the size of the terms (|active| + |passive| + |gravity|): the sum itself may
 * cancel to ~0, where no formula could be accurate relative to the result.
 * Hill works in double in both builds, so the tolerance is 1e-12 in both. */
static void test_eq12_vs_direct(void)
{
    xt_rng r = {20260101u};
    double worst = 0.0, worst_lib = 0.0;
    int printed_bad = 0, n_cases = 0;
    for (int it = 0; it < 2000; it++) {
        emgss_hill_cfg p;
        random_cfg(&r, &p);
        XT_REQUIRE(emgss_hill_validate(&p) == EMGSS_OK);
        double s[EMGSS_HILL_NS], lo, hi;
        XT_REQUIRE(emgss_hill_coefs(&p, s) == EMGSS_OK);
        XT_REQUIRE(emgss_hill_theta_range(&p, &lo, &hi) == EMGSS_OK);
        if (lo < -3.14159) lo = -3.14159;
        if (hi > 3.14159) hi = 3.14159;
        if (!(lo < hi)) continue;
        double pe[5];
        printed_eq13(&p, pe);
        if (p.arm == EMGSS_HILL_ARM_PAPER &&
            (fabs(pe[1] - s[1]) > 1e-9 * fabs(s[1]) || fabs(pe[2] - s[2]) > 1e-9 * fabs(s[2]) ||
             fabs(pe[3] - s[3]) > 1e-9 * fabs(s[3])))
            printed_bad++;
        if (p.arm == EMGSS_HILL_ARM_PAPER) {
            /* s0, s4, s5 are printed correctly */
            XT_NEAR(pe[0], s[0], 1e-12 * (fabs(pe[0]) + 1.0), 1e-12);
            XT_NEAR(pe[4], s[4], 0.0, 1e-14);
        }
        for (int k = 0; k < 10; k++) {
            /* keep a hair inside the band: l computed two ways may straddle 0.5 or 1.5 */
            const double th = lo + (hi - lo) * (1e-9 + (1.0 - 2e-9) * xt_rng_unif(&r));
            const double a = xt_rng_unif(&r);
            double scale;
            const double want = direct_accel(&p, th, a, &scale);
            const double got = emgss_hill_eq12(s, th, a);
            const double e = fabs(got - want) / scale;
            if (e > worst) worst = e;
            const double el = fabs(emgss_hill_accel(&p, th, a) - want) / scale;
            if (el > worst_lib) worst_lib = el;
            XT_CHECK_MSG(e <= 1e-12, "it %d th %.17g a %.17g: %.17g vs %.17g (rel %.3g)", it, th, a, got, want, e);
            n_cases++;
        }
    }
    printf("eq12 vs direct: %d cases, max rel err %.3g (library accel %.3g); printed eq. 13 wrong in %d sets\n",
           n_cases, worst, worst_lib, printed_bad);
    XT_CHECK(n_cases > 15000);
    XT_CHECK(worst_lib <= 1e-13); /* same physics, other rounding order */
    XT_CHECK(printed_bad > 900); /* essentially every paper-convention set (about half of 2000) */
}

/* Outside the band eq. 12 is not the model (f_A is 0 there): documented, shown here. */
static void test_outside_band(void)
{
    emgss_hill_cfg p;
    emgss_hill_cfg_default(&p);
    double s[EMGSS_HILL_NS], lo, hi;
    XT_REQUIRE(emgss_hill_coefs(&p, s) == EMGSS_OK);
    XT_REQUIRE(emgss_hill_theta_range(&p, &lo, &hi) == EMGSS_OK);
    XT_NEAR(emgss_hill_lnorm(&p, lo), 0.5, 1e-12, 0.0);
    XT_NEAR(emgss_hill_lnorm(&p, hi), 1.5, 1e-12, 0.0);
    const double th = hi + 0.2;
    XT_CHECK(emgss_hill_fa(&p, emgss_hill_lnorm(&p, th)) == 0.0);
    XT_CHECK(fabs(emgss_hill_eq12(s, th, 1.0) - emgss_hill_accel(&p, th, 1.0)) > 1.0);
    /* with zero activation the bands do not matter: passive + gravity only */
    XT_NEAR(emgss_hill_eq12(s, th, 0.0), emgss_hill_accel(&p, th, 0.0), 1e-12, 1e-12);
    /* b1 < 0: the band is still ordered lo < hi */
    p.b1_m_per_rad = -0.04;
    p.b0_m = 0.32;
    XT_REQUIRE(emgss_hill_theta_range(&p, &lo, &hi) == EMGSS_OK);
    XT_CHECK(lo < hi);
    XT_NEAR(emgss_hill_lnorm(&p, lo), 1.5, 1e-12, 0.0);
}

/* emgss_real evaluation of eq. 12. Float: eq. 12 rounds each term to ~6e-8 relative and
 * sin/exp to 1 ulp; 1e-5 of the term scale leaves a wide margin (measured ~2e-7). */
static void test_eq12_real(void)
{
    xt_rng r = {77u};
    double worst = 0.0;
    for (int it = 0; it < 2000; it++) {
        double sd[EMGSS_HILL_NS];
        emgss_real sr[EMGSS_HILL_NS];
        for (int i = 0; i < EMGSS_HILL_NS; i++) {
            sd[i] = (double)(emgss_real)(xt_rng_normal(&r) * 10.0);
            sr[i] = (emgss_real)sd[i];
        }
        sd[4] = (double)(emgss_real)(xt_rng_normal(&r));
        sr[4] = (emgss_real)sd[4];
        const emgss_real th = (emgss_real)xt_rng_range(&r, -2.0, 2.0), a = (emgss_real)xt_rng_unif(&r);
        const double want = emgss_hill_eq12(sd, (double)th, (double)a);
        const double scale = (fabs(sd[0]) + fabs(sd[1] * (double)th) + fabs(sd[2] * (double)th * (double)th)) * (double)a +
                             fabs(sd[3] * exp(sd[4] * (double)th)) + fabs(sd[5]);
        const double e = fabs((double)emgss_hill_eq12_r(sr, th, a) - want) / scale;
        if (e > worst) worst = e;
    }
    printf("eq12_r vs double: max err %.3g of term scale\n", worst);
    XT_CHECK(worst <= XT_TOL(1e-14, 1e-5));
}

static void test_rejection(void)
{
    emgss_hill_cfg p, d;
    emgss_hill_cfg_default(&d);
    XT_EQ_INT(emgss_hill_validate(NULL), EMGSS_EINVAL);
#define REJ(field, val) do { p = d; p.field = (val); XT_EQ_INT(emgss_hill_validate(&p), EMGSS_EINVAL); } while (0)
    REJ(f0_newton, 0.0); REJ(f0_newton, -5.0); REJ(f0_newton, (double)NAN); REJ(f0_newton, (double)INFINITY);
    REJ(l0_m, 0.0); REJ(l0_m, -0.1); REJ(l0_m, (double)NAN);
    REJ(lt_m, -1e-3); REJ(lt_m, (double)INFINITY);
    REJ(phi_rad, -0.01); REJ(phi_rad, 1.5707963267948966); REJ(phi_rad, 1.6); REJ(phi_rad, (double)NAN);
    REJ(b0_m, 0.0); REJ(b0_m, -0.3); REJ(b0_m, (double)NAN);
    REJ(b1_m_per_rad, 0.0); REJ(b1_m_per_rad, (double)NAN); REJ(b1_m_per_rad, -(double)INFINITY);
    REJ(inertia_kg_m2, 0.0); REJ(inertia_kg_m2, -1.0); REJ(inertia_kg_m2, (double)NAN);
    REJ(tau_egm_newton_m, -0.1); REJ(tau_egm_newton_m, (double)NAN);
    REJ(q0, (double)NAN); REJ(q1, (double)INFINITY); REJ(q2, -(double)INFINITY);
    REJ(arm, (emgss_hill_arm)2);
#undef REJ
    /* the boundaries that are valid */
    p = d; p.lt_m = 0.0; p.phi_rad = 0.0; p.tau_egm_newton_m = 0.0; p.b1_m_per_rad = -0.01;
    XT_EQ_INT(emgss_hill_validate(&p), EMGSS_OK);
    /* coefs/theta_range: invalid cfg or NULL output -> EINVAL, output untouched */
    double s[EMGSS_HILL_NS + 8];
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(s); i++) s[i] = 12345.0;
    p = d; p.f0_newton = -1.0;
    XT_EQ_INT(emgss_hill_coefs(&p, s), EMGSS_EINVAL);
    XT_EQ_INT(emgss_hill_coefs(&d, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_hill_coefs(NULL, s), EMGSS_EINVAL);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(s); i++) XT_CHECK(s[i] == 12345.0);
    /* guard canary: a good call writes exactly EMGSS_HILL_NS values */
    XT_EQ_INT(emgss_hill_coefs(&d, s), EMGSS_OK);
    for (size_t i = EMGSS_HILL_NS; i < EMGSS_ARRAY_LEN(s); i++) XT_CHECK(s[i] == 12345.0);
    double lo = 7.0, hi = 7.0;
    XT_EQ_INT(emgss_hill_theta_range(&p, &lo, &hi), EMGSS_EINVAL);
    XT_EQ_INT(emgss_hill_theta_range(&d, NULL, &hi), EMGSS_EINVAL);
    XT_CHECK(lo == 7.0 && hi == 7.0);
}

/* Non-finite policy: the physics functions are pure: NaN in gives NaN out (no crash); eq. 12
 * with a NaN angle is NaN; f_A of NaN takes the "otherwise" branch (0) but f_P is NaN. */
static void test_nonfinite(void)
{
    emgss_hill_cfg p;
    emgss_hill_cfg_default(&p);
    double s[EMGSS_HILL_NS];
    XT_REQUIRE(emgss_hill_coefs(&p, s) == EMGSS_OK);
    XT_CHECK(isnan(emgss_hill_accel(&p, (double)NAN, 0.5)));
    XT_CHECK(isnan(emgss_hill_eq12(s, (double)NAN, 0.5)));
    XT_CHECK(isnan(emgss_hill_eq12(s, 0.3, (double)NAN)));
    XT_CHECK(emgss_hill_fa(&p, (double)NAN) == 0.0);
    XT_CHECK(isnan(emgss_hill_fp((double)NAN)));
    emgss_real sr[EMGSS_HILL_NS];
    for (int i = 0; i < EMGSS_HILL_NS; i++) sr[i] = (emgss_real)s[i];
    XT_CHECK(isnan(emgss_hill_eq12_r(sr, (emgss_real)NAN, EMGSS_R(0.5))));
}

/* Extra reference (tools/ref/gen_model.py): s0..s5 derived by sympy's symbolic expansion of
 * eqs. 2-11 (independent of the hand derivation), and thdd at l = 1 in 40-digit arithmetic.
 * Double in both builds. */
static void test_golden_sympy(void)
{
    xt_ref r;
    XT_REQUIRE(xt_ref_load(&r, "extra_model_hill_coefs.txt") == 0);
    XT_REQUIRE(r.cols == 21 && r.rows >= 10);
    double worst_s = 0.0, worst_a = 0.0;
    for (size_t i = 0; i < r.rows; i++) {
        emgss_hill_cfg p;
        emgss_hill_cfg_default(&p);
        p.f0_newton = xt_ref_at(&r, i, 0); p.l0_m = xt_ref_at(&r, i, 1); p.lt_m = xt_ref_at(&r, i, 2);
        p.phi_rad = xt_ref_at(&r, i, 3); p.b0_m = xt_ref_at(&r, i, 4); p.b1_m_per_rad = xt_ref_at(&r, i, 5);
        p.inertia_kg_m2 = xt_ref_at(&r, i, 6); p.tau_egm_newton_m = xt_ref_at(&r, i, 7);
        p.q0 = xt_ref_at(&r, i, 8); p.q1 = xt_ref_at(&r, i, 9); p.q2 = xt_ref_at(&r, i, 10);
        p.arm = xt_ref_at(&r, i, 11) != 0.0 ? EMGSS_HILL_ARM_VIRTUAL_WORK : EMGSS_HILL_ARM_PAPER;
        double s[EMGSS_HILL_NS];
        XT_REQUIRE(emgss_hill_coefs(&p, s) == EMGSS_OK);
        /* s0 and s1 are sums that may cancel (f_A(u0) near a root): measure them against the
         * size of their terms, the others relative to themselves */
        const double c = cos(p.phi_rad), u0 = (p.b0_m - p.lt_m) / (p.l0_m * c), u1 = p.b1_m_per_rad / (p.l0_m * c);
        const double K = fabs(p.f0_newton * c * p.b1_m_per_rad / p.inertia_kg_m2);
        const double sc[EMGSS_HILL_NS] = {K * (fabs(p.q0) + fabs(p.q1 * u0) + fabs(p.q2) * u0 * u0),
                                          K * fabs(u1) * (fabs(p.q1) + fabs(2.0 * p.q2 * u0)), 0, 0, 0, 0};
        for (int k = 0; k < EMGSS_HILL_NS; k++) {
            const double want = xt_ref_at(&r, i, 12 + (size_t)k);
            const double e = fabs(s[k] - want) / (sc[k] > 0.0 ? sc[k] : fabs(want));
            if (e > worst_s) worst_s = e;
            /* 1e-13: s3 = K exp(10 u0 - 15) inherits eps (10 |u0| + 15) from its exponent */
            XT_CHECK_MSG(e <= 1e-13, "set %zu s%d: %.17g vs %.17g", i, k, s[k], want);
        }
        const double th = xt_ref_at(&r, i, 18), a = xt_ref_at(&r, i, 19), want = xt_ref_at(&r, i, 20);
        double scale;
        (void)direct_accel(&p, th, a, &scale);
        const double e1 = fabs(emgss_hill_eq12(s, th, a) - want) / scale;
        const double e2 = fabs(emgss_hill_accel(&p, th, a) - want) / scale;
        if (e1 > worst_a) worst_a = e1;
        if (e2 > worst_a) worst_a = e2;
        XT_CHECK(e1 <= 1e-12 && e2 <= 1e-12);
    }
    printf("sympy reference: %zu sets, max err of s %.3g (of term scale), of thdd %.3g (term scale)\n", r.rows, worst_s, worst_a);
    xt_ref_free(&r);
}

int main(void)
{
    test_golden_sympy();
    test_defaults_and_golden();
    test_eq12_vs_direct();
    test_outside_band();
    test_eq12_real();
    test_rejection();
    test_nonfinite();
    return XT_DONE();
}
