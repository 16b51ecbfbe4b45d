/* SPDX-License-Identifier: MIT */
/* prop_filter.c: seeded random Butterworth designs (orders 1-8, all bands, rates 250-10000 Hz):
 * every pole inside the unit circle, the Butterworth gains (1 in the passband centre, 1/sqrt(2)
 * at every edge, 0 at the stop point), the DC gain of the streaming cascade from the steady
 * state, split-block bit-identity, and sosfiltfilt = |H|^2 with zero phase on a sinusoid. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "emgss/filter.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"

XT_MAIN_DEFS

static double mag(const double *sos, unsigned ns, double f, double fs)
{
    double hr, hi;
    emgss_sos_freqz(sos, ns, f, fs, &hr, &hi);
    return hypot(hr, hi);
}

static void random_design(xt_rng *r, unsigned *order, emgss_band *band, double *f1, double *f2, double *fs)
{
    static const double rates[] = { 250, 500, 1000, 1500, 2000, 4000, 10000, 1234.5 };
    *order = (unsigned)xt_rng_int(r, 1, 8);
    *band = (emgss_band)xt_rng_int(r, 0, 3);
    *fs = rates[xt_rng_int(r, 0, 7)];
    const double ny = *fs / 2.0;
    /* edges in [0.5% , 95%] of Nyquist, log-uniform */
    double a = ny * exp(xt_rng_range(r, log(0.005), log(0.95)));
    double b = ny * exp(xt_rng_range(r, log(0.005), log(0.95)));
    if (a > b) { const double t = a; a = b; b = t; }
    if (b < a * 1.05) b = fmin(a * 1.05, 0.96 * ny);
    *f1 = a;
    *f2 = b;
}

int main(void)
{
    const uint64_t seed = 20240611u;
    xt_rng r = { seed };
    int n_ok = 0;
    double worst_edge = 0.0, worst_center = 0.0, worst_dc = 0.0;
    for (int it = 0; it < 400; it++) {
        unsigned order;
        emgss_band band;
        double f1, f2, fs;
        random_design(&r, &order, &band, &f1, &f2, &fs);
        double sos[48];
        uint16_t ns = 0;
        const emgss_status st = emgss_butter_design_f64(order, band, f1, f2, fs, sos, 48, &ns);
        XT_CHECK_MSG(st == EMGSS_OK, "seed %llu it %d: status %d (N=%u band %d %g %g fs %g)",
                     (unsigned long long)seed, it, (int)st, order, (int)band, f1, f2, fs);
        if (st != EMGSS_OK) continue;
        n_ok++;
        XT_EQ_INT(ns, EMGSS_BUTTER_N_SEC(order, band));
        /* stability */
        XT_CHECK_MSG(emgss_sos_max_pole_radius(sos, ns) < 1.0, "it %d: radius %.17g", it,
                     emgss_sos_max_pole_radius(sos, ns));
        /* Butterworth: |H| = 1/sqrt(2) at the edges (the bilinear pre-warp puts them there exactly) */
        const double g3 = 1.0 / sqrt(2.0);
        const int is_band = band == EMGSS_BAND_PASS || band == EMGSS_BAND_STOP;
        double e = fabs(mag(sos, ns, f1, fs) - g3);
        if (is_band) e = fmax(e, fabs(mag(sos, ns, f2, fs) - g3));
        worst_edge = fmax(worst_edge, e);
        XT_CHECK_MSG(e <= 1e-9, "it %d: edge gain error %.3g", it, e);
        /* passband centre gain 1, stop point gain 0 */
        const double pi = 3.141592653589793;
        const double fc = fs / pi * atan(sqrt(tan(pi * f1 / fs) * tan(pi * f2 / fs)));  /* warped centre */
        double g_pass, g_stop;
        switch (band) {
        case EMGSS_BAND_LOW:  g_pass = mag(sos, ns, 0.0, fs); g_stop = mag(sos, ns, fs / 2, fs); break;
        case EMGSS_BAND_HIGH: g_pass = mag(sos, ns, fs / 2, fs); g_stop = mag(sos, ns, 0.0, fs); break;
        case EMGSS_BAND_PASS: g_pass = mag(sos, ns, fc, fs); g_stop = mag(sos, ns, 0.0, fs); break;
        default:              g_pass = mag(sos, ns, 0.0, fs); g_stop = mag(sos, ns, fc, fs); break;
        }
        worst_center = fmax(worst_center, fabs(g_pass - 1.0));
        XT_CHECK_MSG(fabs(g_pass - 1.0) <= 1e-9, "it %d: passband gain %.17g", it, g_pass);
        XT_CHECK_MSG(g_stop <= 1e-6, "it %d: stop gain %.3g", it, g_stop);
        /* |H| <= 1 everywhere (Butterworth is maximally flat, never above 1) */
        for (int k = 0; k <= 64; k++)
            XT_CHECK(mag(sos, ns, fs / 2 * k / 64.0, fs) <= 1.0 + 1e-9);

        /* streaming cascade: from the steady state of a constant, output = H(1) * x0 (the DC
         * gain of the coefficients that run); split-block bit-identity */
        emgss_real coef[48], zi[16], state[EMGSS_SOS_STATE_LEN(8, 2)];
        const emgss_status st2 = emgss_butter_design(order, band, f1, f2, fs, coef, 48, &ns);
        if (XT_IS_FLOAT && st2 == EMGSS_EUNSTABLE) continue;   /* rounding to float can do this */
        XT_CHECK(st2 == EMGSS_OK);
        if (st2 != EMGSS_OK) continue;
        double run[48];
        for (size_t i = 0; i < 6u * ns; i++) run[i] = (double)coef[i];
        double h0r, h0i;
        emgss_sos_freqz(run, ns, 0.0, fs, &h0r, &h0i);
        if (emgss_sos_zi(coef, ns, zi, 16) == EMGSS_OK && !XT_IS_FLOAT) {
            emgss_sos f;
            const emgss_sos_cfg cfg = { coef, ns, 2 };
            XT_REQUIRE(emgss_sos_init(&f, &cfg, state, EMGSS_ARRAY_LEN(state)) == EMGSS_OK);
            const emgss_real x0[2] = { EMGSS_R(1.0), EMGSS_R(-3.0) };
            emgss_sos_set_steady(&f, zi, x0);
            emgss_real y[2];
            double d = 0.0;
            for (int t = 0; t < 50; t++) {
                emgss_sos_process(&f, x0, y, 1);
                d = fmax(d, fmax(fabs((double)y[0] - h0r), fabs((double)y[1] + 3.0 * h0r)));
            }
            worst_dc = fmax(worst_dc, d);
            XT_CHECK_MSG(d <= 1e-8, "it %d: steady DC deviation %.3g", it, d);
        }
        {
            enum { N = 300 };
            emgss_real x[2 * N], ya[2 * N], yb[2 * N];
            for (int i = 0; i < 2 * N; i++) x[i] = (emgss_real)xt_rng_normal(&r);
            emgss_sos f;
            const emgss_sos_cfg cfg = { coef, ns, 2 };
            XT_REQUIRE(emgss_sos_init(&f, &cfg, state, EMGSS_ARRAY_LEN(state)) == EMGSS_OK);
            emgss_sos_process(&f, x, ya, N);
            emgss_sos_reset(&f);
            size_t t = 0;
            while (t < N) {
                size_t k = (size_t)xt_rng_int(&r, 0, 17);
                if (k > N - t) k = N - t;
                emgss_sos_process(&f, x + 2 * t, yb + 2 * t, k);
                t += k;
            }
            XT_CHECK_MSG(memcmp(ya, yb, sizeof ya) == 0, "it %d: split-block mismatch", it);
        }
    }
    XT_CHECK(n_ok >= 390);

    /* zero phase: sosfiltfilt of a long sinusoid in its passband is the sinusoid scaled by
     * |H|^2, in phase (checked away from the ends) */
    {
        enum { N = 6000 };
        static double x[N], y[N], scr[EMGSS_SOSFILTFILT_SCRATCH_LEN(N, 8)];
        double sos[48];
        uint16_t ns;
        XT_REQUIRE(emgss_butter_design_f64(4, EMGSS_BAND_PASS, 20, 450, 2000, sos, 48, &ns) == EMGSS_OK);
        const double f = 37.0, fs = 2000.0, g = mag(sos, ns, f, fs);
        for (int i = 0; i < N; i++) x[i] = sin(2 * 3.141592653589793 * f * i / fs);
        XT_REQUIRE(emgss_sosfiltfilt(sos, ns, x, 1, N, y, 1, scr, EMGSS_ARRAY_LEN(scr)) == EMGSS_OK);
        double e = 0.0;
        for (int i = 1500; i < N - 1500; i++) e = fmax(e, fabs(y[i] - g * g * x[i]));
        XT_CHECK_MSG(e <= 1e-9, "zero-phase error %.3g", e);
    }
    printf("seed %llu: %d designs; worst |H(edge)| - 1/sqrt2 %.3g, |H(pass)| - 1 %.3g, steady DC %.3g\n",
           (unsigned long long)seed, n_ok, worst_edge, worst_center, worst_dc);
    return XT_DONE();
}
