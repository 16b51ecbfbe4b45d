/* SPDX-License-Identifier: MIT */
/* test_golden_filter.c: Butterworth / notch design, sosfilt_zi, sosfreqz, streaming sosfilt,
 * sosfiltfilt and lfilter against scipy (public butter_* / iirnotch_* cases and the extra
 * extra_filter_* cases of tools/ref/gen_filter.py). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/filter.h"
#include "ref.h"
#include "tol.h"
#include "xt.h"

XT_MAIN_DEFS

/* Tolerances. Double build: the manifest's. Float build:
 * - design (.sos), zi, frequency response (.freqz), sosfiltfilt and the notch b,a / zi / freqz
 *   are computed in double in both builds (emgss_butter_design_f64, emgss_sosfiltfilt, ...), so
 *   they keep the manifest tolerance;
 * - the emgss_real coefficients of emgss_butter_design are the double ones rounded once:
 *   2^-24 relative per coefficient, checked at 1.2e-7 nw per section;
 * - the streaming float cascade (emgss_sos_process) is compared normwise to the column's peak
 *   and by SNR. Most designs reach the 1e-4 / 90 dB of tol.h. The exceptions are low-cutoff
 *   low-passes (6 Hz at 1-2 kHz, 3 Hz at 500 Hz): their poles sit within 0.004-0.02 of z = 1,
 *   so the 2^-24 rounding of a1 ~ -2 moves the DC gain 1/(1 + a1 + a2) of each section by up
 *   to ~1e-3 relative, and transposed-DF-II round-off is amplified by the same 1/|1-p|^2.
 *   Measured (gcc, x86-64): see float_stream_tol() below, where each limit is ~3-10x the
 *   measured error. These filters are ill-conditioned in float by nature; a float firmware that
 *   needs them should low-pass at a reduced rate or keep double state. */
#define TOL_SOS      1e-9
#define TOL_FREQZ    1e-9
#define TOL_SOSFILT  1e-9
#define TOL_NOTCH_BA 1e-13
#define TOL_NOTCH_ZI 1e-12
#define TOL_NOTCH_FZ 1e-12
#define TOL_LFILTER  1e-10
#define TOL_COEF_F32 1.2e-7

static double g_w_sos = 0.0, g_w_freqz = 0.0, g_w_filt64 = 0.0, g_w_filtfilt = 0.0, g_w_notch = 0.0;
static double g_worst_stream_nw = 0.0, g_worst_stream_snr = 400.0;
static char g_worst_stream_case[256] = "";

/* The float build's tolerance for the streaming output of a design. The sensitivity of a
 * section's DC gain b(1)/(1 + a1 + a2) to the 2^-24 rounding of a1 ~ -2 is ~ 2^-24/(1 + a1 + a2),
 * and 1 + a1 + a2 = |1 - p|^2 is small when a pole p is near z = 1 (6 Hz at 2 kHz: 3.5e-4).
 * So: nw <= max(1e-4, 30 * 2^-24 / min_k(1 + a1 + a2)) and SNR >= 90 dB minus the same factor
 * in dB. Measured worst cases (gcc x86-64): butter_lowpass_N6_fs2000_6 nw 4.5e-4 (limit 5.1e-3),
 * 66 dB (limit 56 dB); butter_lowpass_N8_fs1000_6 6.1e-5 / 86.5 dB (limits 1.3e-3 / 68 dB);
 * all other public cases <= 1.6e-5 nw and >= 94 dB. */
static void float_stream_tol(const double *sos, unsigned n_sec, double *nw, double *snr)
{
    double dmin = 1.0;
    for (unsigned s = 0; s < n_sec; s++) {
        const double d = fabs(1.0 + sos[6 * s + 4] + sos[6 * s + 5]);
        if (d < dmin) dmin = d;
    }
    *nw = fmax(XT_TOL_F32_NW, 30.0 * 0x1p-24 / dmin);
    *snr = XT_TOL_F32_SNR - 20.0 * log10(*nw / XT_TOL_F32_NW);
}

static int parse_band(const xt_ref *r, emgss_band *band, double *f1, double *f2, double *fs, unsigned *order)
{
    const char *bt = xt_ref_get(r, "btype"), *wn = xt_ref_get(r, "Wn_hz");
    if (!bt || !wn) return -1;
    if (!strcmp(bt, "lowpass")) *band = EMGSS_BAND_LOW;
    else if (!strcmp(bt, "highpass")) *band = EMGSS_BAND_HIGH;
    else if (!strcmp(bt, "bandpass")) *band = EMGSS_BAND_PASS;
    else if (!strcmp(bt, "bandstop")) *band = EMGSS_BAND_STOP;
    else return -1;
    char *end;
    *f1 = strtod(wn, &end);
    *f2 = 0.0;
    if (*band == EMGSS_BAND_PASS || *band == EMGSS_BAND_STOP) {
        if (*end != '-') return -1;
        *f2 = strtod(end + 1, NULL);
    }
    *fs = xt_ref_num(r, "fs");
    *order = (unsigned)xt_ref_num(r, "order");
    return 0;
}

static double nw_err(const double *c, const double *r, size_t n, double floor_ref)
{
    double e = 0.0, m = floor_ref;
    for (size_t i = 0; i < n; i++) {
        const double d = fabs(c[i] - r[i]);
        if (!(d <= e)) e = d;
        if (fabs(r[i]) > m) m = fabs(r[i]);
    }
    return m > 0.0 ? e / m : e;
}

/* Design the case of header r (double), or fail the test. */
static int design_of(const xt_ref *r, double *sos, uint16_t *ns)
{
    emgss_band band;
    double f1, f2, fs;
    unsigned order;
    XT_REQUIRE(parse_band(r, &band, &f1, &f2, &fs, &order) == 0);
    const emgss_status st = emgss_butter_design_f64(order, band, f1, f2, fs, sos, 48, ns);
    XT_CHECK_MSG(st == EMGSS_OK, "%s: status %d", r->path, (int)st);
    return st == EMGSS_OK ? 0 : -1;
}

static void check_sos(const char *name)
{
    xt_ref r;
    XT_REQUIRE(xt_ref_load(&r, name) == 0);
    double sos[48], zi[16];
    uint16_t ns = 0;
    if (design_of(&r, sos, &ns) != 0) { xt_ref_free(&r); return; }
    XT_EQ_INT(ns, (long long)r.rows);
    XT_EQ_INT(ns, (long long)xt_ref_num(&r, "n_sections"));
    if (ns != r.rows) { xt_ref_free(&r); return; }
    XT_REQUIRE(emgss_sosfilt_zi(sos, ns, zi, 16) == EMGSS_OK);
    const char *tie = xt_ref_get(&r, "section_order_tie");
    const int unordered = tie && atoi(tie) == 1;
    double worst = 0.0;
    for (size_t s = 0; s < ns; s++) {
        const double *ref = r.data + s * 8;
        if (unordered) {
            /* mathematically tied radii: scipy's order is rounding noise; the sections (pairing)
             * must still match one to one as a set */
            double best = HUGE_VAL;
            for (size_t t = 0; t < ns; t++) {
                const double e = fmax(nw_err(sos + 6 * t, ref, 3, 0.0), nw_err(sos + 6 * t + 3, ref + 3, 3, 0.0));
                if (e < best) best = e;
            }
            if (best > worst) worst = best;
            continue;
        }
        const double eb = nw_err(sos + 6 * s, ref, 3, 0.0);
        const double ea = nw_err(sos + 6 * s + 3, ref + 3, 3, 0.0);
        const double ez = nw_err(zi + 2 * s, ref + 6, 2, 1.0);
        worst = fmax(worst, fmax(eb, fmax(ea, ez)));
    }
    g_w_sos = fmax(g_w_sos, worst);
    XT_CHECK_MSG(worst <= TOL_SOS, "%s: nwgroup err %.3g > %.3g", name, worst, TOL_SOS);
    const double rmax = xt_ref_num(&r, "max_pole_radius");
    XT_NEAR(emgss_sos_max_pole_radius(sos, ns), rmax, 1e-10, 0.0);
    XT_CHECK(emgss_sos_max_pole_radius(sos, ns) < 1.0);

    /* the emgss_real design = the double design rounded once */
    emgss_real coef[48];
    uint16_t ns2 = 0;
    emgss_band band;
    double f1, f2, fs;
    unsigned order;
    XT_REQUIRE(parse_band(&r, &band, &f1, &f2, &fs, &order) == 0);
    const emgss_status st = emgss_butter_design(order, band, f1, f2, fs, coef, 48, &ns2);
    XT_CHECK_MSG(st == EMGSS_OK, "%s: emgss_butter_design status %d", name, (int)st);
    if (st == EMGSS_OK) {
        XT_EQ_INT(ns2, ns);
        double cd[48];
        for (size_t i = 0; i < 6u * ns; i++) cd[i] = (double)coef[i];
        double ec = 0.0;
        for (size_t s = 0; s < ns; s++)
            ec = fmax(ec, fmax(nw_err(cd + 6 * s, sos + 6 * s, 3, 0.0), nw_err(cd + 6 * s + 3, sos + 6 * s + 3, 3, 0.0)));
        XT_CHECK_MSG(ec <= XT_TOL(0.0, TOL_COEF_F32), "%s: emgss_real coef err %.3g", name, ec);
    }
    xt_ref_free(&r);
}

static void check_freqz(const char *name, int notch)
{
    xt_ref r;
    XT_REQUIRE(xt_ref_load(&r, name) == 0);
    XT_REQUIRE(r.cols == 4);
    double sos[48];
    uint16_t ns = 1;
    if (notch) {
        XT_REQUIRE(emgss_notch_design_f64(xt_ref_num(&r, "w0_hz"), xt_ref_num(&r, "Q"), xt_ref_num(&r, "fs"), sos, 6) == EMGSS_OK);
    } else if (design_of(&r, sos, &ns) != 0) {
        xt_ref_free(&r);
        return;
    }
    const double fs = xt_ref_num(&r, "fs");
    double worst = 0.0;
    for (size_t i = 0; i < r.rows; i++) {
        double hr, hi;
        emgss_sos_freqz(sos, ns, xt_ref_at(&r, i, 0), fs, &hr, &hi);
        worst = fmax(worst, fabs(hypot(hr, hi) - xt_ref_at(&r, i, 1)));
        worst = fmax(worst, fabs(hr - xt_ref_at(&r, i, 2)));
        worst = fmax(worst, fabs(hi - xt_ref_at(&r, i, 3)));
    }
    const double tol = notch ? TOL_NOTCH_FZ : TOL_FREQZ;
    if (notch) g_w_notch = fmax(g_w_notch, worst); else g_w_freqz = fmax(g_w_freqz, worst);
    XT_CHECK_MSG(worst <= tol, "%s: abs err %.3g > %.3g", name, worst, tol);
    xt_ref_free(&r);
}

/* Stream x through a cascade in blocks of 97 frames (n_ch = 1); out[n]. */
static void stream(const emgss_real *coef, uint16_t ns, const double *x, size_t n, double *out)
{
    emgss_real st[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, 1)];
    emgss_real *buf = malloc(n * sizeof *buf + 1);
    XT_REQUIRE(buf);
    emgss_sos f;
    const emgss_sos_cfg cfg = { coef, ns, 1 };
    XT_REQUIRE(emgss_sos_init(&f, &cfg, st, EMGSS_ARRAY_LEN(st)) == EMGSS_OK);
    for (size_t i = 0; i < n; i++) buf[i] = (emgss_real)x[i];
    for (size_t i = 0; i < n; i += 97) emgss_sos_process(&f, buf + i, buf + i, (n - i < 97) ? n - i : 97);
    for (size_t i = 0; i < n; i++) out[i] = (double)buf[i];
    free(buf);
}

static void check_stream_col(const char *name, const xt_ref *r, size_t col, const double *y, const double *sos,
                             unsigned ns, double dbl_tol)
{
    double *c = malloc(r->rows * sizeof *c), *ref = malloc(r->rows * sizeof *ref);
    XT_REQUIRE(c && ref);
    for (size_t i = 0; i < r->rows; i++) {
        c[i] = y[(size_t)xt_ref_at(r, i, 0)];
        ref[i] = xt_ref_at(r, i, col);
    }
    const double e = nw_err(c, ref, r->rows, 0.0);
    if (!XT_IS_FLOAT) {
        if (e > g_worst_stream_nw) g_worst_stream_nw = e;
        XT_CHECK_MSG(e <= dbl_tol, "%s col %zu: nw err %.3g > %.3g", name, col, e, dbl_tol);
    } else {
        double tnw, tsnr;
        float_stream_tol(sos, ns, &tnw, &tsnr);
        const double snr = xt_snr_db(c, ref, r->rows);
        if (getenv("XT_VERBOSE")) printf("float %s col %zu: nw %.3g snr %.1f (limit %.3g %.1f)\n", name, col, e, snr, tnw, tsnr);
        XT_CHECK_MSG(e <= tnw, "%s col %zu: float nw err %.3g > %.3g", name, col, e, tnw);
        XT_CHECK_MSG(snr >= tsnr, "%s col %zu: float SNR %.1f dB < %.1f", name, col, snr, tsnr);
        if (e > g_worst_stream_nw) { g_worst_stream_nw = e; snprintf(g_worst_stream_case, sizeof g_worst_stream_case, "%.200s", name); }
        if (snr < g_worst_stream_snr) g_worst_stream_snr = snr;
    }
    free(c);
    free(ref);
}

static double *load_input(const xt_ref *r, size_t *n)
{
    const char *in = xt_ref_get(r, "input");
    XT_REQUIRE(in);
    xt_ref x;
    XT_REQUIRE(xt_ref_load(&x, in) == 0);
    *n = x.rows * x.cols;
    double *v = malloc(*n * sizeof *v);
    XT_REQUIRE(v);
    memcpy(v, x.data, *n * sizeof *v);
    xt_ref_free(&x);
    return v;
}

static void check_out(const char *name)
{
    xt_ref r;
    XT_REQUIRE(xt_ref_load(&r, name) == 0);
    XT_REQUIRE(r.cols == 3);
    double sos[48];
    uint16_t ns = 0;
    if (design_of(&r, sos, &ns) != 0) { xt_ref_free(&r); return; }
    XT_EQ_INT(emgss_sosfiltfilt_padlen(sos, ns), (long long)xt_ref_num(&r, "effective_padlen"));
    size_t n;
    double *x = load_input(&r, &n);
    double *y = malloc(n * sizeof *y);
    size_t sl = EMGSS_SOSFILTFILT_SCRATCH_LEN(n, ns);
    double *scr = malloc(sl * sizeof *scr);
    XT_REQUIRE(y && scr);

    /* sosfilt column: the streaming emgss_real cascade with emgss_butter_design coefficients */
    emgss_real coef[48];
    emgss_band band;
    double f1, f2, fs;
    unsigned order;
    XT_REQUIRE(parse_band(&r, &band, &f1, &f2, &fs, &order) == 0);
    XT_REQUIRE(emgss_butter_design(order, band, f1, f2, fs, coef, 48, NULL) == EMGSS_OK);
    stream(coef, ns, x, n, y);
    check_stream_col(name, &r, 1, y, sos, ns, TOL_SOSFILT);

    /* double sosfilt too (both builds) */
    emgss_sosfilt_f64(sos, ns, NULL, x, 1, y, 1, n);
    {
        double e = 0.0, m = 0.0;
        for (size_t i = 0; i < r.rows; i++) {
            e = fmax(e, fabs(y[(size_t)xt_ref_at(&r, i, 0)] - xt_ref_at(&r, i, 1)));
            m = fmax(m, fabs(xt_ref_at(&r, i, 1)));
        }
        g_w_filt64 = fmax(g_w_filt64, e / m);
        XT_CHECK_MSG(e <= TOL_SOSFILT * m, "%s: sosfilt_f64 nw %.3g", name, e / m);
    }

    /* sosfiltfilt column: double in both builds */
    XT_CHECK(emgss_sosfiltfilt(sos, ns, x, 1, n, y, 1, scr, sl) == EMGSS_OK);
    {
        double e = 0.0, m = 0.0;
        for (size_t i = 0; i < r.rows; i++) {
            e = fmax(e, fabs(y[(size_t)xt_ref_at(&r, i, 0)] - xt_ref_at(&r, i, 2)));
            m = fmax(m, fabs(xt_ref_at(&r, i, 2)));
        }
        g_w_filtfilt = fmax(g_w_filtfilt, e / m);
        XT_CHECK_MSG(e <= TOL_SOSFILT * m, "%s: sosfiltfilt nw %.3g > %.3g", name, e / m, TOL_SOSFILT);
    }
    free(scr);
    free(y);
    free(x);
    xt_ref_free(&r);
}

static void check_notch(const char *stem)
{
    char name[600];
    xt_ref r;
    double sos[6];
    snprintf(name, sizeof name, "%s.ba.txt", stem);
    XT_REQUIRE(xt_ref_load(&r, name) == 0);
    const double f0 = xt_ref_num(&r, "w0_hz"), q = xt_ref_num(&r, "Q"), fs = xt_ref_num(&r, "fs");
    XT_REQUIRE(emgss_notch_design_f64(f0, q, fs, sos, 6) == EMGSS_OK);
    XT_REQUIRE(r.rows == 2 && r.cols == 3);
    const double eb = nw_err(sos, r.data, 3, 0.0), ea = nw_err(sos + 3, r.data + 3, 3, 0.0);
    g_w_notch = fmax(g_w_notch, fmax(eb, ea));
    XT_CHECK_MSG(eb <= TOL_NOTCH_BA && ea <= TOL_NOTCH_BA, "%s: b err %.3g a err %.3g", name, eb, ea);
    xt_ref_free(&r);

    snprintf(name, sizeof name, "%s.lfilter_zi.txt", stem);
    XT_REQUIRE(xt_ref_load(&r, name) == 0);
    double zi[2];
    XT_REQUIRE(emgss_sosfilt_zi(sos, 1, zi, 2) == EMGSS_OK);
    const double ez = nw_err(zi, r.data, 2, 0.0);
    XT_CHECK_MSG(ez <= TOL_NOTCH_ZI, "%s: zi nw %.3g", name, ez);
    emgss_real zr[2];
    emgss_real cr[6];
    XT_REQUIRE(emgss_notch_design(f0, q, fs, cr, 6) == EMGSS_OK);
    XT_REQUIRE(emgss_sos_zi(cr, 1, zr, 2) == EMGSS_OK);
    const double zd[2] = { (double)zr[0], (double)zr[1] };
    if (getenv("XT_VERBOSE")) printf("%s: emgss_sos_zi nw %.3g\n", name, nw_err(zd, r.data, 2, 0.0));
    /* float: zi of the rounded coefficients. B = {b1 - a1 b0, b2 - a2 b0} = O(1 - g) cancels,
     * g = b0 = 1/(1 + tan(bw/2)), so the rounding is amplified by 1/(1 - g) (1-g = 0.0052 for
     * 50 Hz Q30 at 1 kHz: measured 1.1e-4; 150 Hz Q50 at 4 kHz, 1-g = 0.0024: 4.5e-4). */
    XT_CHECK(nw_err(zd, r.data, 2, 0.0) <= XT_TOL(TOL_NOTCH_ZI, 100.0 * 0x1p-24 / (1.0 - sos[0])));
    xt_ref_free(&r);

    snprintf(name, sizeof name, "%s.freqz.txt", stem);
    check_freqz(name, 1);

    snprintf(name, sizeof name, "%s.lfilter.txt", stem);
    XT_REQUIRE(xt_ref_load(&r, name) == 0);
    size_t n;
    double *x = load_input(&r, &n), *y = malloc(n * sizeof *y);
    XT_REQUIRE(y);
    stream(cr, 1, x, n, y);
    /* lfilter column is column 1 of (index value) */
    check_stream_col(name, &r, 1, y, sos, 1, TOL_LFILTER);
    free(y);
    free(x);
    xt_ref_free(&r);
}

static size_t run_list(const char *prefix, const char *suffix, void (*fn)(const char *))
{
    char **names = NULL;
    const size_t n = xt_ref_list(prefix, suffix, &names);
    for (size_t i = 0; i < n; i++) fn(names[i]);
    xt_ref_list_free(names, n);
    return n;
}

static void freqz_butter(const char *name) { check_freqz(name, 0); }

static void notch_of(const char *ba_name)
{
    char stem[400];
    snprintf(stem, sizeof stem, "%.380s", ba_name);
    char *dot = strstr(stem, ".ba.txt");
    XT_REQUIRE(dot);
    *dot = '\0';
    check_notch(stem);
}

int main(void)
{
    size_t n;
    n = run_list("butter_", ".sos.txt", check_sos);        XT_EQ_INT(n, 48);
    n = run_list("butter_", ".freqz.txt", freqz_butter);   XT_EQ_INT(n, 48);
    n = run_list("butter_", ".out.txt", check_out);        XT_EQ_INT(n, 48);
    n = run_list("iirnotch_", ".ba.txt", notch_of);        XT_EQ_INT(n, 2);
    size_t ne = 0;
    ne += run_list("extra_filter_butter_", ".sos.txt", check_sos);
    ne += run_list("extra_filter_butter_", ".freqz.txt", freqz_butter);
    ne += run_list("extra_filter_butter_", ".out.txt", check_out);
    ne += run_list("extra_filter_iirnotch_", ".ba.txt", notch_of);
    printf("extra_filter cases: %zu\n", ne);
    XT_CHECK(ne > 0);
    printf("worst: sos/zi nwgroup %.3g, sosfreqz abs %.3g, sosfilt_f64 nw %.3g, sosfiltfilt nw %.3g, notch (ba nw, freqz abs) %.3g\n",
           g_w_sos, g_w_freqz, g_w_filt64, g_w_filtfilt, g_w_notch);
    if (!XT_IS_FLOAT) printf("streaming emgss_sos (double) worst nw %.3g\n", g_worst_stream_nw);
    if (XT_IS_FLOAT)
        printf("float streaming: worst nw %.3g (%s), worst SNR %.1f dB\n", g_worst_stream_nw,
               g_worst_stream_case, g_worst_stream_snr);
    return XT_DONE();
}
