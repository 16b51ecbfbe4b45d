/* SPDX-License-Identifier: MIT */
/* prop_activation.c: seeded invariants: a in [0, 1] for e in [0, 1] (non-negative poles),
 * eq. 1 monotone in u, unity DC gain of the recursive filter, A = 0 linear. */
#include <float.h>
#include <string.h>
#include "emgss/activation.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

#define NF 3000
#define NCH 3
#define MAXD 64

int main(void)
{
    const double eps = (double)EMGSS_REAL_EPS;
    static emgss_real st[EMGSS_ACT_STATE_LEN(NCH, MAXD)];
    static emgss_real x[NF * NCH], a[NF * NCH], u[NF * NCH];
    for (uint64_t seed = 1; seed <= 60; seed++) {
        xt_rng r = {seed};
        emgss_act_cfg cfg;
        emgss_act_cfg_default(&cfg);
        cfg.n_ch = NCH;
        /* Lloyd & Besier's usual range: real non-negative poles -g in [0, 1) */
        cfg.g1 = -xt_rng_range(&r, 0.0, 0.97);
        cfg.g2 = -xt_rng_range(&r, 0.0, 0.97);
        cfg.delay_samples = (uint32_t)xt_rng_int(&r, 0, MAXD);
        cfg.shape = xt_rng_int(&r, 0, 5) == 0 ? -xt_rng_range(&r, 0.0, 1e-5) : -xt_rng_range(&r, 0.0, 3.0);
        emgss_real refs[NCH];
        for (size_t c = 0; c < NCH; c++) refs[c] = (emgss_real)xt_rng_range(&r, 0.1, 10.0);
        cfg.ref = refs;
        const double gain = (1.0 + fabs(cfg.g1 + cfg.g2) + fabs(cfg.g1 * cfg.g2)) /
                            ((1.0 - fabs(cfg.g1)) * (1.0 - fabs(cfg.g2)));
        const double slack = 8.0 * eps * gain;  /* rounding of the recursion, see golden test */
        emgss_act o;

        /* 1. |x| <= ref (e in [0, 1]) gives u, a in [0, 1] (up to rounding) */
        for (size_t k = 0; k < NF; k++)
            for (size_t c = 0; c < NCH; c++)
                x[k * NCH + c] = refs[c] * (emgss_real)xt_rng_range(&r, -1.0, 1.0);
        XT_REQUIRE(emgss_act_init(&o, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
        emgss_act_process(&o, x, a, u, NF);
        int ok = 1;
        for (size_t i = 0; i < NF * NCH; i++)
            ok &= (double)u[i] >= -slack && (double)u[i] <= 1.0 + slack && (double)a[i] >= -slack &&
                  (double)a[i] <= 1.0 + 4.0 * slack;
        XT_CHECK_MSG(ok, "range: seed %llu g=(%g,%g) A=%g", (unsigned long long)seed, cfg.g1, cfg.g2, cfg.shape);

        /* 2. unity DC gain: a constant |x| = c ref drives u to c */
        const double cst = xt_rng_range(&r, 0.0, 1.0);
        for (size_t k = 0; k < NF; k++)
            for (size_t c = 0; c < NCH; c++) x[k * NCH + c] = (emgss_real)(-cst * (double)refs[c]);
        XT_REQUIRE(emgss_act_init(&o, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
        emgss_act_process(&o, x, a, u, NF);
        ok = 1;
        for (size_t c = 0; c < NCH; c++) {
            const double e = (double)(emgss_real)((emgss_real)(cst * (double)refs[c]) / refs[c]);
            ok &= fabs((double)u[(NF - 1) * NCH + c] - e) <= slack * (e > 1e-3 ? e : 1e-3) + 1e-300;
            ok &= a[(NF - 1) * NCH + c] == emgss_act_nonlin(u[(NF - 1) * NCH + c], (emgss_real)cfg.shape);
        }
        XT_CHECK_MSG(ok, "DC gain: seed %llu g=(%g,%g)", (unsigned long long)seed, cfg.g1, cfg.g2);
    }

    /* 3. eq. 1 is monotone (non-decreasing) in u on [0, 1] and strictly increasing over steps
     *    of 1e-3, for A across [-3, 0], both sides of the series switch */
    const double As[] = {-3.0, -2.2, -1.0, -0.3, -0.01, -1.5e-3, -1e-3, -9e-4, -1.5e-6, -1e-6,
                         -9e-7, -1e-8, -1e-12, 0.0};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(As); i++) {
        const emgss_real A = (emgss_real)As[i];
        int mono = 1, strict = 1;
        emgss_real prev = emgss_act_nonlin(0, A);
        for (int j = 1; j <= 20000; j++) {
            const emgss_real v = emgss_act_nonlin((emgss_real)j / EMGSS_R(20000), A);
            mono &= v >= prev;
            prev = v;
        }
        prev = emgss_act_nonlin(0, A);
        for (int j = 1; j <= 1000; j++) {
            const emgss_real v = emgss_act_nonlin((emgss_real)j / EMGSS_R(1000), A);
            strict &= v > prev;
            prev = v;
        }
        XT_CHECK_MSG(mono && strict, "monotone: A = %g", As[i]);
        /* a(u) >= u for A < 0 (the curve bows up), within rounding */
        int above = 1;
        for (int j = 0; j <= 100; j++) {
            const emgss_real uu = (emgss_real)j / EMGSS_R(100);
            above &= (double)emgss_act_nonlin(uu, A) >= (double)uu * (1.0 - 4.0 * eps);
        }
        XT_CHECK_MSG(above, "a >= u: A = %g", As[i]);
    }
    return XT_DONE();
}
