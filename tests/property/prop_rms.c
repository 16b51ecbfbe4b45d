/* SPDX-License-Identifier: MIT */
/* prop_rms.c: seeded invariants of the N-1 RMS (eq. 15): constants, scaling, bounds. */
#include <string.h>
#include "emgss/rms.h"
#include "rng.h"
#include "xt.h"
XT_MAIN_DEFS

#define MAXN 200
#define NCH 4

int main(void)
{
    const double eps = (double)EMGSS_REAL_EPS;
    for (uint64_t seed = 1; seed <= 200; seed++) {
        xt_rng r = {seed};
        const size_t N = (size_t)xt_rng_int(&r, 2, MAXN);
        const size_t nfr = 3 * N + (size_t)xt_rng_int(&r, 0, (int)N - 1);
        const size_t rows = nfr / N;
        static emgss_real x[4 * MAXN * NCH], y[4 * MAXN * NCH], o1[4 * NCH], o2[4 * NCH];
        emgss_real st[NCH];
        emgss_rms_cfg cfg;
        emgss_rms_cfg_default(&cfg);
        cfg.n_ch = NCH;
        cfg.frame_len = N;
        emgss_rms_win w;

        /* 1. RMS of a constant c is |c| sqrt(N/(N-1)) (the N-1 of eq. 15), per channel */
        double c[NCH];
        for (size_t ch = 0; ch < NCH; ch++) c[ch] = xt_rng_range(&r, -1e3, 1e3);
        for (size_t k = 0; k < nfr; k++)
            for (size_t ch = 0; ch < NCH; ch++) x[k * NCH + ch] = (emgss_real)c[ch];
        XT_REQUIRE(emgss_rms_init(&w, &cfg, st, NCH) == EMGSS_OK);
        XT_EQ_INT(emgss_rms_process(&w, x, nfr, o1, 4), rows);
        int ok = 1;
        for (size_t k = 0; k < rows; k++)
            for (size_t ch = 0; ch < NCH; ch++) {
                const double cr = (double)(emgss_real)c[ch];
                const double want = fabs(cr) * sqrt((double)N / (double)(N - 1));
                ok &= fabs((double)o1[k * NCH + ch] - want) <= (double)(N + 4) * eps * want;
            }
        XT_CHECK_MSG(ok, "constant: seed %llu N %zu", (unsigned long long)seed, N);

        /* 2. scaling: rms(s x) = |s| rms(x); exactly for a power of two, within N eps else */
        for (size_t i = 0; i < nfr * NCH; i++) x[i] = (emgss_real)xt_rng_normal(&r);
        const double s = xt_rng_range(&r, -50.0, 50.0);
        const int p2 = xt_rng_int(&r, -20, 20);
        XT_REQUIRE(emgss_rms_init(&w, &cfg, st, NCH) == EMGSS_OK);
        emgss_rms_process(&w, x, nfr, o1, 4);
        for (size_t i = 0; i < nfr * NCH; i++) y[i] = x[i] * (emgss_real)ldexp(-1.0, p2);
        XT_REQUIRE(emgss_rms_init(&w, &cfg, st, NCH) == EMGSS_OK);
        emgss_rms_process(&w, y, nfr, o2, 4);
        ok = 1;
        for (size_t i = 0; i < rows * NCH; i++) ok &= o2[i] == o1[i] * (emgss_real)ldexp(1.0, p2);
        XT_CHECK_MSG(ok, "power-of-two scaling not exact: seed %llu", (unsigned long long)seed);
        for (size_t i = 0; i < nfr * NCH; i++) y[i] = x[i] * (emgss_real)s;
        XT_REQUIRE(emgss_rms_init(&w, &cfg, st, NCH) == EMGSS_OK);
        emgss_rms_process(&w, y, nfr, o2, 4);
        ok = 1;
        for (size_t i = 0; i < rows * NCH; i++) {
            const double want = fabs((double)(emgss_real)s) * (double)o1[i];
            ok &= fabs((double)o2[i] - want) <= (double)(N + 4) * eps * want;
        }
        XT_CHECK_MSG(ok, "scaling: seed %llu N %zu s %g", (unsigned long long)seed, N, s);

        /* 3. bounds: sqrt((N-1)/N) rms >= |mean| (Cauchy-Schwarz) and rms <= max|x| sqrt(N/(N-1)) */
        ok = 1;
        for (size_t k = 0; k < rows; k++)
            for (size_t ch = 0; ch < NCH; ch++) {
                double m = 0.0, mx = 0.0;
                for (size_t i = 0; i < N; i++) {
                    const double v = (double)x[(k * N + i) * NCH + ch];
                    m += v;
                    if (fabs(v) > mx) mx = fabs(v);
                }
                m /= (double)N;
                const double q = (double)o1[k * NCH + ch];
                ok &= q * sqrt((double)(N - 1) / (double)N) >= fabs(m) * (1.0 - (double)(N + 4) * eps);
                ok &= q <= mx * sqrt((double)N / (double)(N - 1)) * (1.0 + (double)(N + 4) * eps);
            }
        XT_CHECK_MSG(ok, "bounds: seed %llu", (unsigned long long)seed);
    }
    return XT_DONE();
}
