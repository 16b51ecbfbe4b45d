/* SPDX-License-Identifier: MIT */
/* prop_hill.c: seeded invariants of the Hill muscle (STYLE.md section 7). */
#include <math.h>
#include "emgss/hill.h"
#include "xt.h"
#include "rng.h"
XT_MAIN_DEFS

static void random_cfg(xt_rng *r, emgss_hill_cfg *p)
{
    emgss_hill_cfg_default(p);
    p->f0_newton = xt_rng_range(r, 50.0, 6000.0);
    p->l0_m = xt_rng_range(r, 0.02, 0.35);
    p->lt_m = xt_rng_range(r, 0.0, 0.45);
    p->phi_rad = xt_rng_range(r, 0.0, 0.6);
    p->b1_m_per_rad = xt_rng_range(r, 0.004, 0.08) * (xt_rng_unif(r) < 0.5 ? -1.0 : 1.0);
    p->b0_m = p->lt_m + xt_rng_range(r, 0.6, 1.4) * p->l0_m * cos(p->phi_rad);
    p->inertia_kg_m2 = xt_rng_range(r, 0.02, 3.0);
    p->tau_egm_newton_m = xt_rng_range(r, 0.0, 60.0);
}

int main(void)
{
    const uint64_t seed = 4242u;
    xt_rng r = {seed};
    int bad_passive = 0, bad_mono = 0, bad_peak = 0, bad_affine = 0, bad_pmono = 0;
    for (int it = 0; it < 3000; it++) {
        emgss_hill_cfg p;
        random_cfg(&r, &p);
        const double l = xt_rng_range(&r, 0.3, 1.7);
        const double F0c = p.f0_newton * cos(p.phi_rad);
        /* 1. zero activation: passive force only, F_mt = f_P(l) F0 cos(phi) */
        if (!(fabs(emgss_hill_fmt(&p, l, 0.0) - emgss_hill_fp(l) * F0c) <= 1e-12 * F0c)) bad_passive++;
        /* 2. force is monotone in activation wherever f_A >= 0 (and constant where f_A = 0) */
        const double a1 = xt_rng_unif(&r), a2 = a1 + (1.0 - a1) * xt_rng_unif(&r);
        if (emgss_hill_fa(&p, l) >= 0.0 && !(emgss_hill_fmt(&p, l, a2) >= emgss_hill_fmt(&p, l, a1))) bad_mono++;
        /* 3. passive force grows with length */
        if (!(emgss_hill_fp(l + 0.01) > emgss_hill_fp(l))) bad_pmono++;
        /* 4. with a normalised force-length curve (q = 0, 2, -1: f_A = 1 - (l-1)^2, peak 1 at
         *    l_opt), the active fibre force at l = 1 and v = 0 is a F0 exactly */
        emgss_hill_cfg pn = p;
        pn.q0 = 0.0; pn.q1 = 2.0; pn.q2 = -1.0;
        const double fa_act = emgss_hill_fmt(&pn, 1.0, a1) - emgss_hill_fmt(&pn, 1.0, 0.0);
        if (!(fabs(fa_act - a1 * F0c) <= 1e-12 * F0c)) bad_peak++;
        /* 5. the acceleration is affine in activation: A(a) = A(0) + a (A(1) - A(0)) */
        const double th = xt_rng_range(&r, -1.0, 1.0);
        const double A0 = emgss_hill_accel(&p, th, 0.0), A1 = emgss_hill_accel(&p, th, 1.0);
        const double Aa = emgss_hill_accel(&p, th, a1);
        if (!(fabs(Aa - (A0 + a1 * (A1 - A0))) <= 1e-11 * (fabs(A0) + fabs(A1) + 1.0))) bad_affine++;
    }
    /* The paper's q peak at l = q1/(-2 q2) = 0.9516 with f_A = 0.7776 (not 1): documented. */
    emgss_hill_cfg d;
    emgss_hill_cfg_default(&d);
    const double lpk = -d.q1 / (2.0 * d.q2);
    XT_NEAR(lpk, 0.95156250, 1e-8, 0.0);
    XT_NEAR(emgss_hill_fa(&d, lpk), -2.12 + 6.09 * 6.09 / 12.8, 1e-12, 0.0);
    XT_CHECK(emgss_hill_fa(&d, lpk) >= emgss_hill_fa(&d, lpk + 1e-3));
    XT_CHECK(emgss_hill_fa(&d, lpk) >= emgss_hill_fa(&d, lpk - 1e-3));
    if (bad_passive + bad_mono + bad_peak + bad_affine + bad_pmono)
        fprintf(stderr, "seed %llu: passive %d mono %d peak %d affine %d pmono %d\n",
                (unsigned long long)seed, bad_passive, bad_mono, bad_peak, bad_affine, bad_pmono);
    XT_EQ_INT(bad_passive, 0);
    XT_EQ_INT(bad_mono, 0);
    XT_EQ_INT(bad_pmono, 0);
    XT_EQ_INT(bad_peak, 0);
    XT_EQ_INT(bad_affine, 0);
    return XT_DONE();
}
