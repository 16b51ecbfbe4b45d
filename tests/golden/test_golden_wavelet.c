/* SPDX-License-Identifier: MIT */
/* test_golden_wavelet.c: every public dwt / waverec / wavelet_filters / dwt_max_level /
 * dwt_coeff_len / wc reference case, and the extra_wavelet_* cases of tools/ref/gen_wavelet.py. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/wavelet.h"
#include "ref.h"
#include "tol.h"
#include "xt.h"

XT_MAIN_DEFS

/* Float build tolerances (emgss_real = float, reference float64), measured over the public
 * set, the extra set and the 91,680-case local sweep of tools/ref/gen_wavelet.py --sweep (every
 * wavelet and mode, n = 1..48 and longer, levels 1..7):
 *  - coefficients and waverec, modes whose extension preserves magnitudes (all but smooth and
 *    antireflect): nwx as in the manifest; float taps and float accumulation over up to 7
 *    cascaded levels of a 20-tap filter gave <= 2.4e-6 (public set <= 1.4e-6): 1e-5.
 *  - smooth and antireflect extrapolate: extension values grow linearly away from the edge and
 *    compound over levels where the signal is shorter than the filter, so small details are
 *    differences of large numbers. Their error is measured against the peak of the whole
 *    decomposition (max over every array and x; for waverec, over the coefficients and x):
 *    <= 6.5e-6 measured: 1e-4.
 *  - filter taps (abs): the taps rounded to float, |tap| < 1 -> <= 3e-8: 1e-7.
 *  - WC (rel per value): mean and max of |cA| of up to 20 coefficients: <= 1e-6 measured;
 *    5e-5 (the CMSIS-style 1e-4 budget, halved). */
#define TOL_F32_NWX        1e-5
#define TOL_F32_NWX_EXTRAP 1e-4
#define TOL_F32_REC        1e-5
#define TOL_F32_TAPS       1e-7
#define TOL_F32_WC         5e-5

typedef struct fam_stat { const char *name; int cases; double worst; char where[96]; } fam_stat;
static fam_stat st_dwt = {"dwt", 0, 0, ""}, st_rec = {"waverec", 0, 0, ""},
                st_fb = {"wavelet_filters", 0, 0, ""}, st_ml = {"dwt_max_level", 0, 0, ""},
                st_cl = {"dwt_coeff_len", 0, 0, ""}, st_wc = {"wc", 0, 0, ""},
                st_wcm = {"wc:matrix,rel", 0, 0, ""}, st_wcc = {"wc:cascade,rel", 0, 0, ""};
static const char *cur_case = "";
/* worst nwx error per mode (dwt and waverec), printed for the optional sweep */
static double worst_mode[EMGSS_DWT_MODE_COUNT];

static void note(fam_stat *s, double ratio)
{
    if (ratio > s->worst || ratio != ratio) {
        s->worst = ratio;
        snprintf(s->where, sizeof s->where, "%s", cur_case);
    }
}

static double tol_of(const xt_ref *r)
{
    const char *t = xt_ref_get(r, "tol");
    return t ? strtod(t, NULL) : (double)NAN;
}

/* the manifest's tolerance in the double build, the documented float one in the float build */
static double pick_tol(double manifest, double flt) { return XT_IS_FLOAT ? flt : manifest; }

static const char *need(const xt_ref *r, const char *key)
{
    const char *v = xt_ref_get(r, key);
    if (!v) {
        fprintf(stderr, "%s: header key %s missing\n", r->path, key);
        exit(1);
    }
    return v;
}

static void load_in(const char *dir, const char *name, xt_ref *in)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    XT_REQUIRE(xt_ref_load_path(in, path) == 0);
}

static emgss_real *to_real(const double *x, size_t n)
{
    emgss_real *y = malloc((n ? n : 1) * sizeof *y);
    XT_REQUIRE(y != NULL);
    for (size_t i = 0; i < n; i++) y[i] = (emgss_real)x[i];
    return y;
}

static double max_abs(const double *x, size_t n)
{
    double m = 0;
    for (size_t i = 0; i < n; i++) m = fabs(x[i]) > m ? fabs(x[i]) : m;
    return m;
}

/* nwx: max|c - r| <= t * max(max|r|, max|x|); returns the error relative to that scale */
static double nwx_err(const emgss_real *c, const double *r, size_t n, double xmax)
{
    double e = 0, s = max_abs(r, n);
    if (xmax > s) s = xmax;
    for (size_t i = 0; i < n; i++) {
        double d = fabs((double)c[i] - r[i]);
        if (!(d <= e)) e = d;
    }
    return s > 0 ? e / s : e;
}

/* smooth and antireflect extrapolate: extension values grow linearly with the distance from
 * the edge, and compound over levels where the signal is shorter than the filter */
static int extrapolating(emgss_dwt_mode m)
{
    return m == EMGSS_DWT_MODE_SMOOTH || m == EMGSS_DWT_MODE_ANTIREFLECT;
}

static const emgss_wavelet *wavelet_of(const xt_ref *r)
{
    const emgss_wavelet *w = emgss_wavelet_find(need(r, "wavelet"));
    XT_REQUIRE(w != NULL);
    return w;
}

static emgss_dwt_mode mode_of(const xt_ref *r)
{
    emgss_dwt_mode m = EMGSS_DWT_MODE_COUNT;
    XT_REQUIRE(emgss_dwt_mode_find(need(r, "mode"), &m) == EMGSS_OK);
    return m;
}

static void check_dwt(const char *dir, const xt_ref *r)
{
    const emgss_wavelet *w = wavelet_of(r);
    emgss_dwt_mode mode = mode_of(r);
    size_t n = (size_t)xt_ref_num(r, "n");
    unsigned level = (unsigned)xt_ref_num(r, "level");
    double t = pick_tol(tol_of(r), extrapolating(mode_of(r)) ? TOL_F32_NWX_EXTRAP : TOL_F32_NWX);
    xt_ref in;
    load_in(dir, need(r, "input"), &in);
    XT_REQUIRE(in.rows * in.cols == n);
    double lens_d[EMGSS_DWT_MAX_LEVELS + 1];
    size_t nl = xt_parse_list(need(r, "lengths"), lens_d, EMGSS_DWT_MAX_LEVELS + 1);
    XT_REQUIRE(nl == level + 1u);

    XT_EQ_INT(emgss_dwt_max_level(n, w->filter_len), (long long)xt_ref_num(r, "dwt_max_level"));
    size_t len[EMGSS_DWT_MAX_LEVELS + 1];
    size_t total = emgss_dwt_lengths(n, w->filter_len, level, mode, len);
    XT_EQ_INT(total, r->rows);
    XT_CHECK(total <= EMGSS_DWT_COEF_LEN(n, w->filter_len, level));

    emgss_real *x = to_real(in.data, n);
    size_t cap = EMGSS_DWT_COEF_LEN(n, w->filter_len, level);
    size_t sl = EMGSS_DWT_SCRATCH_LEN(n, w->filter_len);
    emgss_real *coef = malloc(cap * sizeof *coef), *scr = malloc(sl * sizeof *scr);
    size_t got_len[EMGSS_DWT_MAX_LEVELS + 1];
    XT_REQUIRE(coef && scr);
    emgss_status s = emgss_wavedec(x, n, w, level, mode, coef, cap, got_len, scr, sl);
    XT_CHECK_MSG(s == EMGSS_OK, "%s: status %d", r->path, (int)s);
    if (s == EMGSS_OK) {
        double xmax = max_abs(in.data, n);
        if (XT_IS_FLOAT && extrapolating(mode)) {
            double all = max_abs(r->data, r->rows);
            if (all > xmax) xmax = all;
        }
        size_t off = 0;
        for (size_t a = 0; a <= level; a++) {
            XT_CHECK_MSG(got_len[a] == (size_t)lens_d[a] && len[a] == got_len[a],
                         "%s: array %zu length %zu, pywt %g", r->path, a, got_len[a], lens_d[a]);
            if (got_len[a] != (size_t)lens_d[a]) break;
            double e = nwx_err(coef + off, r->data + off, got_len[a], xmax);
            note(&st_dwt, e / t);
            if (e > worst_mode[mode]) worst_mode[mode] = e;
            XT_CHECK_MSG(e <= t, "%s: array %zu nwx error %.3g > %.3g", r->path, a, e, t);
            off += got_len[a];
        }
    }
    st_dwt.cases++;
    free(x); free(coef); free(scr);
    xt_ref_free(&in);
}

static void check_rec(const char *dir, const xt_ref *r)
{
    const emgss_wavelet *w = wavelet_of(r);
    emgss_dwt_mode mode = mode_of(r);
    size_t n = (size_t)xt_ref_num(r, "n");
    unsigned level = (unsigned)xt_ref_num(r, "level");
    size_t n_ref = (size_t)xt_ref_num(r, "output_len");
    int zcd1 = strstr(need(r, "case"), "zcd1") != NULL;
    double t = pick_tol(tol_of(r), extrapolating(mode_of(r)) ? TOL_F32_NWX_EXTRAP : TOL_F32_REC);
    xt_ref in;
    load_in(dir, need(r, "input"), &in);
    XT_REQUIRE(in.rows * in.cols == n && r->rows == n_ref);

    emgss_real *x = to_real(in.data, n);
    size_t cap = EMGSS_DWT_COEF_LEN(n, w->filter_len, level);
    size_t sl = EMGSS_DWT_SCRATCH_LEN(n, w->filter_len);
    size_t rl = EMGSS_WAVEREC_SCRATCH_LEN(n + 1, w->filter_len);
    emgss_real *coef = malloc(cap * sizeof *coef), *scr = malloc((sl > rl ? sl : rl) * sizeof *scr);
    emgss_real *y = malloc((n + 1) * sizeof *y);
    size_t len[EMGSS_DWT_MAX_LEVELS + 1], n_out = 0;
    XT_REQUIRE(coef && scr && y);
    XT_REQUIRE(emgss_wavedec(x, n, w, level, mode, coef, cap, len, scr, sl) == EMGSS_OK);
    if (zcd1) {
        size_t total = 0;
        for (size_t a = 0; a <= level; a++) total += len[a];
        for (size_t i = total - len[level]; i < total; i++) coef[i] = EMGSS_R(0.0);
    }
    XT_EQ_INT(emgss_waverec_len(len, level, w->filter_len, mode), n_ref);
    emgss_status s = emgss_waverec(coef, len, level, w, mode, y, n + 1, &n_out, scr,
                                   sl > rl ? sl : rl);
    XT_CHECK_MSG(s == EMGSS_OK && n_out == n_ref, "%s: status %d, %zu samples, pywt %zu",
                 r->path, (int)s, n_out, n_ref);
    if (s == EMGSS_OK && n_out == n_ref) {
        double xmax = max_abs(in.data, n);
        if (XT_IS_FLOAT && extrapolating(mode)) {
            /* reconstruction cancels the extension-inflated coefficients */
            size_t total = 0;
            for (size_t a = 0; a <= level; a++) total += len[a];
            for (size_t i = 0; i < total; i++)
                if (fabs((double)coef[i]) > xmax) xmax = fabs((double)coef[i]);
        }
        double e = nwx_err(y, r->data, n_ref, xmax);
        note(&st_rec, e / t);
        if (e > worst_mode[mode]) worst_mode[mode] = e;
        XT_CHECK_MSG(e <= t, "%s: nwx error %.3g > %.3g", r->path, e, t);
    }
    st_rec.cases++;
    free(x); free(coef); free(scr); free(y);
    xt_ref_free(&in);
}

static void check_filters(const xt_ref *r)
{
    const emgss_wavelet *w = wavelet_of(r);
    double t = pick_tol(tol_of(r), TOL_F32_TAPS);
    XT_EQ_INT(w->filter_len, (long long)xt_ref_num(r, "filter_len"));
    XT_EQ_INT(w->vanishing_moments * 2, w->filter_len);
    XT_REQUIRE(r->rows == 4 && r->cols == w->filter_len);
    const emgss_real *f[4] = {w->dec_lo, w->dec_hi, w->rec_lo, w->rec_hi};
    for (size_t i = 0; i < 4; i++) {
        double e = 0;
        for (size_t j = 0; j < r->cols; j++) {
            double d = fabs((double)f[i][j] - xt_ref_at(r, i, j));
            if (!(d <= e)) e = d;
        }
        note(&st_fb, e / t);
        XT_CHECK_MSG(e <= t, "%s: row %zu abs error %.3g", r->path, i, e);
    }
    st_fb.cases++;
}

static void check_max_level(const xt_ref *r)
{
    XT_REQUIRE(r->cols == 3 && r->rows > 0);
    for (size_t i = 0; i < r->rows; i++) {
        size_t n = (size_t)xt_ref_at(r, i, 0), fl = (size_t)xt_ref_at(r, i, 1);
        unsigned want = (unsigned)xt_ref_at(r, i, 2);
        XT_CHECK_MSG(emgss_dwt_max_level(n, fl) == want, "n=%zu F=%zu: %u != %u", n, fl,
                     emgss_dwt_max_level(n, fl), want);
    }
    st_ml.cases++;
}

static void check_coeff_len(const xt_ref *r)
{
    XT_REQUIRE(r->cols == 4 && r->rows > 0);
    for (size_t i = 0; i < r->rows; i++) {
        size_t n = (size_t)xt_ref_at(r, i, 0), fl = (size_t)xt_ref_at(r, i, 1);
        size_t other = (size_t)xt_ref_at(r, i, 2), per = (size_t)xt_ref_at(r, i, 3);
        for (unsigned m = 0; m < (unsigned)EMGSS_DWT_MODE_COUNT; m++) {
            size_t want = (m == EMGSS_DWT_MODE_PERIODIZATION) ? per : other;
            size_t got = emgss_dwt_coeff_len(n, fl, (emgss_dwt_mode)m);
            XT_CHECK_MSG(got == want, "n=%zu F=%zu mode %u: %zu != %zu", n, fl, m, got, want);
        }
    }
    st_cl.cases++;
}

/* WC through the streaming object, 3 channels: x, -x and 2x (negation and scaling by 2 are
 * exact, so channels 1 and 2 must equal -> exactly |ch0| and 2*ch0); and 13 channels (x, -x,
 * 2x, x, ...: lane groups of 8, 4 and 1 must agree to the bit). Twice: with EMGSS_WC_BUF_LEN
 * (the matrix path where its bands fit, else the cascade) and with emgss_wc_buf_len (the
 * matrix path for every case here, W <= 256). The cascade reproduces pywt's bits; the matrix
 * path sums in another order (worst measured in the summary lines "wc(matrix)"). */
static void check_wc_one(const xt_ref *r, const xt_ref *in, uint16_t nch, int big)
{
    size_t win = (size_t)xt_ref_num(r, "window"), hop = (size_t)xt_ref_num(r, "hop");
    double t = pick_tol(tol_of(r), TOL_F32_WC);
    size_t n = in->rows * in->cols;
    emgss_wc_cfg cfg;
    emgss_wc_cfg_default(&cfg, nch, (uint32_t)hop);
    cfg.window_len = (uint32_t)win;
    cfg.wavelet = wavelet_of(r);
    cfg.levels = (uint8_t)xt_ref_num(r, "level");
    cfg.mode = mode_of(r);
    cfg.emit_max = 1;
    size_t bl = big ? emgss_wc_buf_len(&cfg) : EMGSS_WC_BUF_LEN(nch, win);
    emgss_real *buf = malloc(bl * sizeof *buf), *x = malloc(nch * n * sizeof *x);
    size_t rl = EMGSS_WC_ROW_LEN(nch, 1), max_rows = EMGSS_WC_MAX_ROWS(n, hop);
    emgss_real *out = malloc(max_rows * rl * sizeof *out);
    XT_REQUIRE(buf && x && out);
    for (size_t i = 0; i < n; i++) {
        for (size_t c = 0; c < nch; c++) {
            emgss_real v = (emgss_real)in->data[i];
            x[nch * i + c] = (c % 3 == 0) ? v : (c % 3 == 1) ? -v : EMGSS_R(2.0) * v;
        }
    }
    emgss_wc w;
    XT_REQUIRE(emgss_wc_init(&w, &cfg, buf, bl) == EMGSS_OK);
    int mat = emgss_wc_uses_matrix(&w);
    if (big) XT_CHECK_MSG(mat, "%s: no matrix path with emgss_wc_buf_len", r->path);
    fam_stat *ps = mat ? &st_wcm : &st_wcc;
    XT_EQ_INT(emgss_wc_ca_len(&w), (long long)xt_ref_num(r, "cA_len"));
    size_t rows = emgss_wc_process(&w, x, n, out, max_rows);
    XT_EQ_INT(rows, n / hop);
    size_t first = emgss_wc_first_full_row(&w);
    XT_REQUIRE(r->rows > 0 && r->cols == 4);
    XT_EQ_INT(xt_ref_at(r, 0, 0), first);
    XT_EQ_INT(first + r->rows, rows);
    for (size_t i = 0; i < r->rows && first + i < rows; i++) {
        size_t k = (size_t)xt_ref_at(r, i, 0);
        XT_EQ_INT(k, first + i);
        XT_EQ_INT(xt_ref_at(r, i, 1), hop * (k + 1));
        const emgss_real *row = out + k * rl;
        for (int c = 0; c < 2; c++) {
            const emgss_real *g = row + (size_t)c * nch;
            double ref = xt_ref_at(r, i, 2 + (size_t)c), got = (double)g[0];
            double e = fabs(got - ref) / fabs(ref);
            note(&st_wc, e / t);
            note(ps, e);
            XT_CHECK_MSG(e <= t, "%s (%s, %u ch): row %zu %s %.17g vs %.17g (rel %.3g)", r->path,
                         mat ? "matrix" : "cascade", (unsigned)nch, k, c ? "max" : "mean", got,
                         ref, e);
            for (size_t ch = 1; ch < nch; ch++) {
                emgss_real want = (ch % 3 == 2) ? EMGSS_R(2.0) * g[0] : g[0];
                XT_CHECK(g[ch] == want);
            }
        }
    }
    ps->cases++;
    free(buf); free(x); free(out);
}

static void check_wc(const char *dir, const xt_ref *r)
{
    xt_ref in;
    load_in(dir, need(r, "input"), &in);
    for (int big = 0; big < 2; big++) {
        check_wc_one(r, &in, 3, big);
        check_wc_one(r, &in, 13, big);
    }
    st_wc.cases++;
    xt_ref_free(&in);
}

static void dispatch(const char *dir, const char *path)
{
    xt_ref r;
    XT_REQUIRE(xt_ref_load_path(&r, path) == 0);
    const char *fam = need(&r, "family");
    cur_case = need(&r, "case");
    if (strcmp(fam, "dwt") == 0) check_dwt(dir, &r);
    else if (strcmp(fam, "waverec") == 0) check_rec(dir, &r);
    else if (strcmp(fam, "wavelet_filters") == 0) check_filters(&r);
    else if (strcmp(fam, "dwt_max_level") == 0) check_max_level(&r);
    else if (strcmp(fam, "dwt_coeff_len") == 0) check_coeff_len(&r);
    else if (strcmp(fam, "wc") == 0) check_wc(dir, &r);
    xt_ref_free(&r);
}

static int run_prefix(const char *prefix)
{
    char **names;
    size_t n = xt_ref_list(prefix, ".txt", &names);
    for (size_t i = 0; i < n; i++) {
        char path[1024];
        snprintf(path, sizeof path, "%s/%s", EMGSS_REF_DIR, names[i]);
        dispatch(EMGSS_REF_DIR, path);
    }
    xt_ref_list_free(names, n);
    return (int)n;
}

static void summary(const char *what, fam_stat *s, int want)
{
    printf("%-8s %-16s %5d cases, worst error / tolerance = %.3g (%s)\n", what, s->name, s->cases,
           s->worst, s->worst > 0 ? s->where : "-");
    if (want >= 0) XT_CHECK_MSG(s->cases == want, "%s: %d cases, expected %d", s->name, s->cases, want);
    s->cases = 0;
    s->worst = 0;
    s->where[0] = '\0';
}

int main(void)
{
    /* public set: exact counts from tests/golden/ref/README.md */
    run_prefix("dwt_");
    run_prefix("waverec_");
    run_prefix("wavelet_filters_");
    run_prefix("wc_");
    summary("public", &st_dwt, 416);
    summary("public", &st_rec, 48);
    summary("public", &st_fb, 6);
    summary("public", &st_ml, 1);
    summary("public", &st_cl, 1);
    summary("public", &st_wc, 3);
    summary("public", &st_wcm, -1);
    summary("public", &st_wcc, -1);

    /* extra cases of tools/ref/gen_wavelet.py (counts as that script writes them) */
    run_prefix("extra_wavelet_");
    summary("extra", &st_dwt, 175);
    summary("extra", &st_rec, 61);
    summary("extra", &st_fb, 19);
    summary("extra", &st_ml, 1);
    summary("extra", &st_cl, 1);
    summary("extra", &st_wc, 10);
    summary("extra", &st_wcm, -1);
    summary("extra", &st_wcc, -1);

    /* optional local sweep: EMGSS_WAVELET_EXTRA_DIR=/tmp/wsweep (gen_wavelet.py --sweep) */
    const char *dir = getenv("EMGSS_WAVELET_EXTRA_DIR");
    if (dir && *dir) {
        DIR *d = opendir(dir);
        XT_REQUIRE(d != NULL);
        struct dirent *e;
        while ((e = readdir(d)) != NULL) {
            size_t l = strlen(e->d_name);
            if (l < 5 || strcmp(e->d_name + l - 4, ".txt") != 0) continue;
            char path[1024];
            snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
            dispatch(dir, path);
        }
        closedir(d);
        summary("sweep", &st_dwt, -1);
        summary("sweep", &st_rec, -1);
        summary("sweep", &st_fb, -1);
        summary("sweep", &st_wc, -1);
        for (unsigned m = 0; m < (unsigned)EMGSS_DWT_MODE_COUNT; m++)
            printf("sweep    %-16s worst nwx %.3g\n", emgss_dwt_mode_name((emgss_dwt_mode)m), worst_mode[m]);
    }
    return XT_DONE();
}
