/* SPDX-License-Identifier: MIT */
/* test_wavelet.c: wavelet API, lengths, rejection, canaries, and the six stateful tests of the
 * streaming cA_J producer and the WC object. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/wavelet.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"

XT_MAIN_DEFS

#define SENT EMGSS_R(-7.0e30)

static void fill(emgss_real *a, size_t n, emgss_real v)
{
    for (size_t i = 0; i < n; i++) a[i] = v;
}

static int all_eq(const emgss_real *a, size_t n, emgss_real v)
{
    for (size_t i = 0; i < n; i++)
        if (a[i] != v) return 0;
    return 1;
}

static void randn(xt_rng *r, emgss_real *x, size_t n)
{
    for (size_t i = 0; i < n; i++) x[i] = (emgss_real)xt_rng_normal(r);
}

static const emgss_wavelet *W(emgss_wavelet_id id) { return emgss_wavelet_get(id); }

/* ---------------------------------------------------------------------------------------- */
static void test_tables(void)
{
    for (unsigned i = 0; i < (unsigned)EMGSS_WAVELET_COUNT; i++) {
        const emgss_wavelet *w = W((emgss_wavelet_id)i);
        XT_REQUIRE(w != NULL);
        XT_CHECK(emgss_wavelet_find(w->name) == w);
        XT_EQ_INT(w->filter_len, 2 * w->vanishing_moments);
        XT_CHECK(w->filter_len <= EMGSS_WAVELET_MAX_LEN);
        size_t F = w->filter_len;
        double s = 0, e = 0;
        for (size_t j = 0; j < F; j++) {
            /* pywt: rec_lo = dec_lo reversed; rec_hi[j] = (-1)^j dec_lo[j]... (QMF) */
            XT_CHECK(w->rec_lo[j] == w->dec_lo[F - 1 - j]);
            XT_CHECK(w->dec_hi[j] == w->rec_hi[F - 1 - j]);
            emgss_real qmf = (j % 2) ? w->rec_lo[j] : -w->rec_lo[j];
            XT_CHECK(w->dec_hi[j] == qmf);
            s += (double)w->dec_lo[j];
            e += (double)w->dec_lo[j] * (double)w->dec_lo[j];
        }
        /* sum lo = sqrt 2, sum lo^2 = 1 (pywt 1.1.1 sym4 is accurate to only ~5e-12) */
        XT_NEAR(s, sqrt(2.0), XT_TOL(2e-11, 1e-6), 0);
        XT_NEAR(e, 1.0, XT_TOL(2e-11, 1e-6), 0);
    }
    XT_CHECK(emgss_wavelet_find("haar") == W(EMGSS_WAVELET_DB1));
    XT_CHECK(emgss_wavelet_find("db3") == W(EMGSS_WAVELET_DB3));
    XT_CHECK(emgss_wavelet_db3() == W(EMGSS_WAVELET_DB3));
    XT_CHECK(W(EMGSS_WAVELET_DB3)->filter_len == 6);   /* named by vanishing moments */
    XT_CHECK(emgss_wavelet_find("sym10")->filter_len == 20);
    XT_CHECK(emgss_wavelet_find("db11") == NULL);
    XT_CHECK(emgss_wavelet_find("sym1") == NULL);
    XT_CHECK(emgss_wavelet_find("DB3") == NULL);
    XT_CHECK(emgss_wavelet_find("") == NULL);
    XT_CHECK(emgss_wavelet_find(NULL) == NULL);
    XT_CHECK(emgss_wavelet_get(EMGSS_WAVELET_COUNT) == NULL);
    XT_CHECK(emgss_wavelet_get((emgss_wavelet_id)-1) == NULL);

    for (unsigned m = 0; m < (unsigned)EMGSS_DWT_MODE_COUNT; m++) {
        emgss_dwt_mode got = EMGSS_DWT_MODE_COUNT;
        XT_EQ_INT(emgss_dwt_mode_find(emgss_dwt_mode_name((emgss_dwt_mode)m), &got), EMGSS_OK);
        XT_EQ_INT(got, m);
    }
    emgss_dwt_mode keep = EMGSS_DWT_MODE_ZERO;
    XT_EQ_INT(emgss_dwt_mode_find("sym", &keep), EMGSS_EINVAL);
    XT_EQ_INT(keep, EMGSS_DWT_MODE_ZERO);
    XT_EQ_INT(emgss_dwt_mode_find(NULL, &keep), EMGSS_EINVAL);
    XT_EQ_INT(emgss_dwt_mode_find("zero", NULL), EMGSS_EINVAL);
    XT_CHECK(strcmp(emgss_dwt_mode_name(EMGSS_DWT_MODE_COUNT), "") == 0);
    XT_EQ_INT(EMGSS_DWT_MODE_SYMMETRIC, 0);   /* pywt's default is the zero value */
}

static void test_lengths(void)
{
    XT_EQ_INT(emgss_dwt_coeff_len(20, 6, EMGSS_DWT_MODE_SYMMETRIC), 12);
    XT_EQ_INT(emgss_dwt_coeff_len(7, 6, EMGSS_DWT_MODE_PERIODIZATION), 4);
    XT_EQ_INT(emgss_dwt_coeff_len(0, 6, EMGSS_DWT_MODE_ZERO), 0);
    XT_EQ_INT(emgss_dwt_coeff_len(5, 0, EMGSS_DWT_MODE_ZERO), 0);
    XT_EQ_INT(emgss_dwt_coeff_len(5, 6, EMGSS_DWT_MODE_COUNT), 0);
    XT_EQ_INT(emgss_dwt_max_level(20, 6), 2);
    XT_EQ_INT(emgss_dwt_max_level(128, 6), 4);
    XT_EQ_INT(emgss_dwt_max_level(4, 6), 0);
    XT_EQ_INT(emgss_dwt_max_level(100, 1), 0);
    XT_EQ_INT(emgss_dwt_max_level((size_t)1 << 20, 2), 20);

    /* db3, 4 levels, 20 samples: 12, 8, 6, 5 -> [cA4 cD4 cD3 cD2 cD1] = 5 5 6 8 12 */
    size_t len[6], want[5] = {5, 5, 6, 8, 12};
    XT_EQ_INT(emgss_dwt_lengths(20, 6, 4, EMGSS_DWT_MODE_SYMMETRIC, len), 36);
    for (int i = 0; i < 5; i++) XT_EQ_INT(len[i], want[i]);
    XT_EQ_INT(emgss_waverec_len(len, 4, 6, EMGSS_DWT_MODE_SYMMETRIC), 20);
    XT_EQ_INT(emgss_dwt_lengths(20, 6, 4, EMGSS_DWT_MODE_SYMMETRIC, NULL), 36);
    len[5] = 99;
    size_t bad_len[6] = {1, 2, 3, 4, 5, 6};
    XT_EQ_INT(emgss_dwt_lengths(0, 6, 4, EMGSS_DWT_MODE_SYMMETRIC, bad_len), 0);
    XT_EQ_INT(emgss_dwt_lengths(20, 5, 4, EMGSS_DWT_MODE_SYMMETRIC, bad_len), 0);
    XT_EQ_INT(emgss_dwt_lengths(20, 6, 0, EMGSS_DWT_MODE_SYMMETRIC, bad_len), 0);
    XT_EQ_INT(emgss_dwt_lengths(20, 6, EMGSS_DWT_MAX_LEVELS + 1, EMGSS_DWT_MODE_SYMMETRIC, bad_len), 0);
    XT_EQ_INT(emgss_dwt_lengths(20, 6, 4, EMGSS_DWT_MODE_COUNT, bad_len), 0);
    XT_EQ_INT(bad_len[0], 1);   /* untouched on failure */
    /* inconsistent lengths */
    size_t inc[3] = {5, 7, 12};
    XT_EQ_INT(emgss_waverec_len(inc, 2, 6, EMGSS_DWT_MODE_SYMMETRIC), 0);
    size_t tiny[2] = {2, 2};   /* shorter than F/2 = 3 for a non-periodization inverse */
    XT_EQ_INT(emgss_waverec_len(tiny, 1, 6, EMGSS_DWT_MODE_ZERO), 0);
    XT_EQ_INT(emgss_waverec_len(tiny, 1, 6, EMGSS_DWT_MODE_PERIODIZATION), 4);
    XT_EQ_INT(emgss_waverec_len(NULL, 1, 6, EMGSS_DWT_MODE_ZERO), 0);
    /* odd n: pywt returns n + 1 */
    XT_EQ_INT(emgss_dwt_lengths(33, 6, 3, EMGSS_DWT_MODE_ZERO, len) > 0, 1);
    XT_EQ_INT(emgss_waverec_len(len, 3, 6, EMGSS_DWT_MODE_ZERO), 34);

    /* the static bounds hold for every built-in wavelet, mode, n and level */
    for (unsigned wi = 0; wi < (unsigned)EMGSS_WAVELET_COUNT; wi++) {
        size_t F = W((emgss_wavelet_id)wi)->filter_len;
        for (size_t n = 1; n <= 300; n += (n < 50 ? 1 : 37)) {
            for (unsigned L = 1; L <= 10; L++) {
                for (unsigned m = 0; m < (unsigned)EMGSS_DWT_MODE_COUNT; m++) {
                    size_t l2[11];
                    size_t tot = emgss_dwt_lengths(n, F, L, (emgss_dwt_mode)m, l2);
                    XT_CHECK(tot > 0 && tot <= EMGSS_DWT_COEF_LEN(n, F, L));
                    size_t nr = emgss_waverec_len(l2, L, F, (emgss_dwt_mode)m);
                    XT_CHECK(nr == n + (n & 1u));
                }
            }
        }
    }
}

/* ---------------------------------------------------------------------------------------- */
static void test_wavedec_api(void)
{
    const emgss_wavelet *w = W(EMGSS_WAVELET_DB3);
    enum { N = 50, L = 3 };
    emgss_real x[N], coef[EMGSS_DWT_COEF_LEN(N, 6, L) + 8], scr[EMGSS_DWT_SCRATCH_LEN(N, 6) + 8];
    size_t cl = EMGSS_DWT_COEF_LEN(N, 6, L), sl = EMGSS_DWT_SCRATCH_LEN(N, 6), len[L + 1];
    size_t total = emgss_dwt_lengths(N, 6, L, EMGSS_DWT_MODE_SYMMETRIC, NULL);
    xt_rng r = {11};
    randn(&r, x, N);
    fill(coef, cl + 8, SENT);
    fill(scr, sl + 8, SENT);
    /* rejection: specific status, nothing written */
    XT_EQ_INT(emgss_wavedec(NULL, N, w, L, 0, coef, cl, len, scr, sl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_wavedec(x, N, NULL, L, 0, coef, cl, len, scr, sl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_wavedec(x, N, w, L, 0, NULL, cl, len, scr, sl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_wavedec(x, N, w, L, 0, coef, cl, len, NULL, sl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_wavedec(x, 0, w, L, 0, coef, cl, len, scr, sl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_wavedec(x, N, w, 0, 0, coef, cl, len, scr, sl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_wavedec(x, N, w, EMGSS_DWT_MAX_LEVELS + 1, 0, coef, cl, len, scr, sl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_wavedec(x, N, w, L, EMGSS_DWT_MODE_COUNT, coef, cl, len, scr, sl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_wavedec(x, N, w, L, 0, coef, total - 1, len, scr, sl), EMGSS_ESIZE);
    XT_EQ_INT(emgss_wavedec(x, N, w, L, 0, coef, cl, len, scr, sl - 1), EMGSS_ESIZE);
    emgss_wavelet odd = *w;
    odd.filter_len = 5;
    XT_EQ_INT(emgss_wavedec(x, N, &odd, L, 0, coef, cl, len, scr, sl), EMGSS_EINVAL);
    XT_CHECK(all_eq(coef, cl + 8, SENT) && all_eq(scr, sl + 8, SENT));
    /* success writes exactly total coefficients; canaries past the buffers stay */
    XT_EQ_INT(emgss_wavedec(x, N, w, L, 0, coef, cl, len, scr, sl), EMGSS_OK);
    XT_CHECK(all_eq(coef + total, cl + 8 - total, SENT));
    XT_CHECK(all_eq(scr + sl, 8, SENT));
    XT_CHECK(all_eq(x, 0, 0));
    /* lengths may be NULL; same coefficients */
    emgss_real c2[EMGSS_DWT_COEF_LEN(N, 6, L)];
    XT_EQ_INT(emgss_wavedec(x, N, w, L, 0, c2, cl, NULL, scr, sl), EMGSS_OK);
    XT_CHECK(memcmp(c2, coef, total * sizeof *c2) == 0);

    /* waverec rejection / canaries */
    emgss_real y[N + 8], rs[EMGSS_WAVEREC_SCRATCH_LEN(N, 6) + 8];
    size_t rl = EMGSS_WAVEREC_SCRATCH_LEN(N, 6), n_out = 0;
    fill(y, N + 8, SENT);
    fill(rs, rl + 8, SENT);
    XT_EQ_INT(emgss_waverec(NULL, len, L, w, 0, y, N, &n_out, rs, rl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_waverec(coef, NULL, L, w, 0, y, N, &n_out, rs, rl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_waverec(coef, len, L, NULL, 0, y, N, &n_out, rs, rl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_waverec(coef, len, 0, w, 0, y, N, &n_out, rs, rl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_waverec(coef, len, L, w, EMGSS_DWT_MODE_COUNT, y, N, &n_out, rs, rl), EMGSS_EINVAL);
    XT_EQ_INT(emgss_waverec(coef, len, L, w, 0, y, N - 1, &n_out, rs, rl), EMGSS_ESIZE);
    XT_EQ_INT(emgss_waverec(coef, len, L, w, 0, y, N, &n_out, rs, rl - 1), EMGSS_ESIZE);
    size_t badl[L + 1];
    memcpy(badl, len, sizeof badl);
    badl[1] += 3;
    XT_EQ_INT(emgss_waverec(coef, badl, L, w, 0, y, N, &n_out, rs, rl), EMGSS_EINVAL);
    XT_CHECK(all_eq(y, N + 8, SENT) && all_eq(rs, rl + 8, SENT) && n_out == 0);
    XT_EQ_INT(emgss_waverec(coef, len, L, w, 0, y, N, &n_out, rs, rl), EMGSS_OK);
    XT_EQ_INT(n_out, N);
    XT_CHECK(all_eq(y + N, 8, SENT) && all_eq(rs + rl, 8, SENT));
    double e = 0;
    for (size_t i = 0; i < N; i++) e = fmax(e, fabs((double)y[i] - (double)x[i]));
    XT_CHECK(e < XT_TOL(1e-13, 1e-5));

    /* scratch macros are enough for every wavelet, mode, tiny and long n, deep levels: the
     * sentinels right after the macro-sized buffers never change (ASan would also see it) */
    for (unsigned wi = 0; wi < (unsigned)EMGSS_WAVELET_COUNT; wi++) {
        const emgss_wavelet *ww = W((emgss_wavelet_id)wi);
        size_t F = ww->filter_len;
        for (size_t n = 1; n <= 70; n += (n < 30 ? 1 : 13)) {
            for (unsigned m = 0; m < (unsigned)EMGSS_DWT_MODE_COUNT; m++) {
                unsigned lev = 1 + (unsigned)((n + wi + m) % 8);
                size_t cap = EMGSS_DWT_COEF_LEN(n, F, lev), s1 = EMGSS_DWT_SCRATCH_LEN(n, F);
                size_t s2 = EMGSS_WAVEREC_SCRATCH_LEN(n + 1, F);
                emgss_real *xx = malloc(n * sizeof *xx), *cc = malloc((cap + 8) * sizeof *cc);
                emgss_real *ss = malloc((s1 + 8) * sizeof *ss), *rr = malloc((s2 + 8) * sizeof *rr);
                emgss_real *yy = malloc((n + 1 + 8) * sizeof *yy);
                size_t ll[9], no = 0;
                XT_REQUIRE(xx && cc && ss && rr && yy);
                randn(&r, xx, n);
                fill(cc, cap + 8, SENT);
                fill(ss, s1 + 8, SENT);
                fill(rr, s2 + 8, SENT);
                fill(yy, n + 9, SENT);
                XT_EQ_INT(emgss_wavedec(xx, n, ww, lev, (emgss_dwt_mode)m, cc, cap, ll, ss, s1), EMGSS_OK);
                XT_CHECK(all_eq(ss + s1, 8, SENT) && all_eq(cc + cap, 8, SENT));
                XT_EQ_INT(emgss_waverec(cc, ll, lev, ww, (emgss_dwt_mode)m, yy, n + 1, &no, rr, s2), EMGSS_OK);
                XT_EQ_INT(no, n + (n & 1u));
                XT_CHECK(all_eq(rr + s2, 8, SENT) && all_eq(yy + n + 1, 8, SENT));
                free(xx); free(cc); free(ss); free(rr); free(yy);
            }
        }
    }
}

/* ---------------------------------------------------------------------------------------- */
/* streaming cA_J                                                                            */

typedef struct stream_fix {
    emgss_dwt_stream s;
    emgss_real *state;
    size_t state_len;
} stream_fix;

static void stream_make(stream_fix *f, const emgss_wavelet *w, uint16_t n_ch, uint8_t levels)
{
    emgss_dwt_stream_cfg c = {w, n_ch, levels};
    f->state_len = EMGSS_DWT_STREAM_STATE_LEN(w->filter_len, levels, n_ch);
    f->state = malloc((f->state_len + 8) * sizeof *f->state);
    XT_REQUIRE(f->state);
    fill(f->state, f->state_len + 8, SENT);
    XT_REQUIRE(emgss_dwt_stream_init(&f->s, &c, f->state, f->state_len) == EMGSS_OK);
}

/* Last interior index of cA_J for N samples: M_0 = N - 1, M_{l+1} = floor((M_l - 1)/2). */
static long last_interior(long n, unsigned levels)
{
    long m = n - 1;
    for (unsigned l = 0; l < levels; l++) m = (m - 1) >= 0 ? (m - 1) / 2 : -1;
    return m;
}

static void test_stream(void)
{
    xt_rng r = {2024};
    /* 1. golden: equals wavedec's interior cA_J (bit for bit: same terms, same order), for
     *    several wavelets, levels, channel counts and modes */
    const emgss_wavelet_id ids[] = {EMGSS_WAVELET_DB3, EMGSS_WAVELET_DB1, EMGSS_WAVELET_SYM4,
                                    EMGSS_WAVELET_DB10, EMGSS_WAVELET_SYM7};
    for (size_t t = 0; t < 5; t++) {
        const emgss_wavelet *w = W(ids[t]);
        uint8_t J = (uint8_t)(t == 0 ? 4 : 1 + t);
        uint16_t nch = (uint16_t)(1 + t % 3);
        size_t n = 700 + 37 * t, F = w->filter_len;
        emgss_real *x = malloc(n * nch * sizeof *x), *xc = malloc(n * sizeof *xc);
        size_t rows_cap = EMGSS_DWT_STREAM_MAX_ROWS(n, J);
        emgss_real *out = malloc(rows_cap * nch * sizeof *out);
        XT_REQUIRE(x && xc && out);
        randn(&r, x, n * nch);
        stream_fix f;
        stream_make(&f, w, nch, J);
        size_t rows = emgss_dwt_stream_process(&f.s, x, n, out, rows_cap);
        size_t m0 = emgss_dwt_stream_first_index(&f.s);
        if (ids[t] == EMGSS_WAVELET_DB3) XT_EQ_INT(m0, 4);   /* m = 2, 3, 4, 4 */
        long want_rows = last_interior((long)n, J) - (long)m0 + 1;
        XT_EQ_INT(rows, want_rows);
        XT_CHECK(all_eq(f.state + f.state_len, 8, SENT));
        size_t cap = EMGSS_DWT_COEF_LEN(n, F, J), sl = EMGSS_DWT_SCRATCH_LEN(n, F);
        emgss_real *c = malloc(cap * sizeof *c), *s = malloc(sl * sizeof *s);
        XT_REQUIRE(c && s);
        for (unsigned mode = 0; mode < (unsigned)EMGSS_DWT_MODE_COUNT; mode++) {
            if (mode == EMGSS_DWT_MODE_PERIODIZATION) continue;
            for (uint16_t ch = 0; ch < nch; ch++) {
                for (size_t i = 0; i < n; i++) xc[i] = x[i * nch + ch];
                size_t len[20];
                XT_REQUIRE(emgss_wavedec(xc, n, w, J, (emgss_dwt_mode)mode, c, cap, len, s, sl) == EMGSS_OK);
                int same = 1;
                for (size_t k = 0; k < rows; k++) same &= out[k * nch + ch] == c[m0 + k];
                XT_CHECK_MSG(same, "%s J=%u ch=%u mode=%u: stream != wavedec interior", w->name,
                             (unsigned)J, (unsigned)ch, mode);
            }
        }
        /* 2. split-block equality: random chunk sizes, bit-identical */
        emgss_real *out2 = malloc(rows_cap * nch * sizeof *out2);
        XT_REQUIRE(out2);
        emgss_dwt_stream_reset(&f.s);
        size_t done = 0, rows2 = 0;
        while (done < n) {
            size_t k = (size_t)xt_rng_int(&r, 0, 40);
            if (k > n - done) k = n - done;
            rows2 += emgss_dwt_stream_process(&f.s, x + done * nch, k, out2 + rows2 * nch,
                                              EMGSS_DWT_STREAM_MAX_ROWS(k, J));
            done += k;
        }
        XT_EQ_INT(rows2, rows);
        XT_CHECK(memcmp(out, out2, rows * nch * sizeof *out) == 0);
        /* 3. reset determinism: after reset, output equals a fresh object's */
        emgss_dwt_stream_reset(&f.s);
        stream_fix g;
        stream_make(&g, w, nch, J);
        size_t ra = emgss_dwt_stream_process(&f.s, x, n / 2, out, rows_cap);
        size_t rb = emgss_dwt_stream_process(&g.s, x, n / 2, out2, rows_cap);
        XT_EQ_INT(ra, rb);
        XT_CHECK(memcmp(out, out2, ra * nch * sizeof *out) == 0);
        /* 4. guard canaries: out rows past the returned count and state past LEN untouched */
        fill(out, rows_cap * nch, SENT);
        emgss_dwt_stream_reset(&f.s);
        size_t rc = emgss_dwt_stream_process(&f.s, x, n, out, rows_cap);
        XT_CHECK(all_eq(out + rc * nch, (rows_cap - rc) * nch, SENT));
        XT_CHECK(all_eq(f.state + f.state_len, 8, SENT));
        free(g.state); free(f.state); free(x); free(xc); free(out); free(out2); free(c); free(s);
    }

    /* 5. config rejection */
    emgss_dwt_stream s;
    emgss_real st[EMGSS_DWT_STREAM_STATE_LEN(6, 4, 2)];
    emgss_dwt_stream_cfg c = {NULL, 2, 4};   /* NULL wavelet = db3 */
    XT_EQ_INT(emgss_dwt_stream_init(&s, &c, st, EMGSS_ARRAY_LEN(st)), EMGSS_OK);
    XT_EQ_INT(emgss_dwt_stream_init(NULL, &c, st, EMGSS_ARRAY_LEN(st)), EMGSS_EINVAL);
    XT_EQ_INT(emgss_dwt_stream_init(&s, NULL, st, EMGSS_ARRAY_LEN(st)), EMGSS_EINVAL);
    XT_EQ_INT(emgss_dwt_stream_init(&s, &c, NULL, EMGSS_ARRAY_LEN(st)), EMGSS_EINVAL);
    XT_EQ_INT(emgss_dwt_stream_init(&s, &c, st, EMGSS_ARRAY_LEN(st) - 1), EMGSS_ESIZE);
    c.n_ch = 0;
    XT_EQ_INT(emgss_dwt_stream_init(&s, &c, st, EMGSS_ARRAY_LEN(st)), EMGSS_EINVAL);
    c.n_ch = 2; c.levels = 0;
    XT_EQ_INT(emgss_dwt_stream_init(&s, &c, st, EMGSS_ARRAY_LEN(st)), EMGSS_EINVAL);
    c.levels = EMGSS_DWT_STREAM_MAX_LEVELS + 1;
    XT_EQ_INT(emgss_dwt_stream_init(&s, &c, st, EMGSS_ARRAY_LEN(st)), EMGSS_EINVAL);
    emgss_wavelet odd = *W(EMGSS_WAVELET_DB3);
    odd.filter_len = 7;
    c.levels = 4; c.wavelet = &odd;
    XT_EQ_INT(emgss_dwt_stream_init(&s, &c, st, EMGSS_ARRAY_LEN(st)), EMGSS_EINVAL);

    /* 6. non-finite: a NaN makes the rows that depend on it NaN, and once it has left the
     *    delay lines (F * 2^J frames) rows are bit-identical to a clean stream's */
    {
        const emgss_wavelet *w = W(EMGSS_WAVELET_DB3);
        enum { N = 600, NCH = 2 };
        emgss_real x[N * NCH], xz[N * NCH], o1[N * NCH], o2[N * NCH];
        randn(&r, x, N * NCH);
        memcpy(xz, x, sizeof x);
        size_t t0 = 200;
        x[t0 * NCH + 1] = (emgss_real)NAN;
        xz[t0 * NCH + 1] = EMGSS_R(0.0);
        stream_fix a, b;
        stream_make(&a, w, NCH, 4);
        stream_make(&b, w, NCH, 4);
        size_t ra = emgss_dwt_stream_process(&a.s, x, N, o1, N);
        size_t rb = emgss_dwt_stream_process(&b.s, xz, N, o2, N);
        XT_EQ_INT(ra, rb);
        int n_nan = 0, ch0_same = 1, tail_same = 1, finite_elsewhere = 1;
        /* row k is emitted at frame 4 + 16k + ... ; rows emitted after t0 + F*16 are clean */
        size_t m0 = emgss_dwt_stream_first_index(&a.s);
        for (size_t k = 0; k < ra; k++) {
            ch0_same &= o1[k * NCH] == o2[k * NCH];
            int bad = isnan((double)o1[k * NCH + 1]);
            n_nan += bad;
            /* cA4[m] depends on x[16m + 15 - 75 .. 16m + 15] (support (F-1)(2^J - 1) + 1) */
            size_t idx = m0 + k, hi = 16 * idx + 15, lo = hi >= 75 ? hi - 75 : 0;
            if (t0 < lo || t0 > hi) {
                tail_same &= o1[k * NCH + 1] == o2[k * NCH + 1];
                finite_elsewhere &= !bad;
            }
        }
        XT_CHECK(n_nan > 0);
        XT_CHECK(ch0_same);
        XT_CHECK(tail_same);
        XT_CHECK(finite_elsewhere);
        free(a.state); free(b.state);
    }
}

/* ---------------------------------------------------------------------------------------- */
/* WC                                                                                        */

typedef struct wc_fix {
    emgss_wc w;
    emgss_real *buf;
    size_t buf_len;
} wc_fix;

/* big = 0: EMGSS_WC_BUF_LEN (the matrix path where it fits, else the cascade); 1:
 * emgss_wc_buf_len (the matrix path whenever W <= EMGSS_WC_MATRIX_MAX_WINDOW) */
static int wc_big = 0;
static void wc_make(wc_fix *f, const emgss_wc_cfg *c)
{
    size_t win = c->window_len ? c->window_len : c->frame_len;
    f->buf_len = wc_big ? emgss_wc_buf_len(c) : EMGSS_WC_BUF_LEN(c->n_ch, win);
    XT_REQUIRE(f->buf_len >= EMGSS_WC_BUF_LEN(c->n_ch, win));
    f->buf = malloc((f->buf_len + 8) * sizeof *f->buf);
    XT_REQUIRE(f->buf);
    fill(f->buf, f->buf_len + 8, SENT);
    XT_REQUIRE(emgss_wc_init(&f->w, c, f->buf, f->buf_len) == EMGSS_OK);
}

/* direct: wavedec of the zero-history trailing window of channel ch ending at e (exclusive) */
static void wc_direct(const emgss_real *x, size_t n_ch, size_t ch, size_t e, const emgss_wc_cfg *c,
                      double *mean, double *mx)
{
    const emgss_wavelet *w = c->wavelet ? c->wavelet : W(EMGSS_WAVELET_DB3);
    size_t win = c->window_len ? c->window_len : c->frame_len, F = w->filter_len;
    unsigned L = c->levels ? c->levels : 4;
    emgss_real *seg = malloc(win * sizeof *seg);
    size_t cap = EMGSS_DWT_COEF_LEN(win, F, L), sl = EMGSS_DWT_SCRATCH_LEN(win, F), len[40];
    emgss_real *co = malloc(cap * sizeof *co), *s = malloc(sl * sizeof *s);
    XT_REQUIRE(seg && co && s);
    for (size_t i = 0; i < win; i++) {
        long t = (long)e - (long)win + (long)i;
        seg[i] = t < 0 ? EMGSS_R(0.0) : x[(size_t)t * n_ch + ch];
    }
    XT_REQUIRE(emgss_wavedec(seg, win, w, L, c->mode, co, cap, len, s, sl) == EMGSS_OK);
    double sum = 0, m = 0;
    for (size_t i = 0; i < len[0]; i++) {
        sum += fabs((double)co[i]);
        m = fmax(m, fabs((double)co[i]));
    }
    *mean = sum / (double)len[0];
    *mx = m;
    free(seg); free(co); free(s);
}

static void test_wc(int big)
{
    xt_rng r = {777};
    wc_big = big;
    emgss_wc_cfg d;
    emgss_wc_cfg_default(&d, 8, 20);
    XT_CHECK(d.n_ch == 8 && d.frame_len == 20 && d.window_len == 0 && d.levels == 4 &&
             d.mode == EMGSS_DWT_MODE_SYMMETRIC && d.emit_max == 0 &&
             d.wavelet == W(EMGSS_WAVELET_DB3));
    {
        wc_fix f;
        wc_make(&f, &d);
        XT_EQ_INT(emgss_wc_ca_len(&f.w), 5);
        XT_EQ_INT(emgss_wc_first_full_row(&f.w), 0);
        /* the default cfg gets the matrix path in EMGSS_WC_BUF_LEN: db3 J = 4 W = 20 is dense */
        XT_EQ_INT(emgss_wc_uses_matrix(&f.w), 1);
        XT_EQ_INT(emgss_wc_matrix_len(&f.w), 100);
        free(f.buf);
        emgss_wc_cfg z;
        memset(&z, 0, sizeof z);   /* zero cfg + n_ch + frame_len = the paper's defaults */
        z.n_ch = 1; z.frame_len = 20; z.window_len = 128;
        wc_make(&f, &z);
        XT_EQ_INT(emgss_wc_ca_len(&f.w), 12);
        XT_EQ_INT(emgss_wc_first_full_row(&f.w), 6);
        /* W = 128: the bands (640 values, measured with pywt) do not fit EMGSS_WC_BUF_LEN */
        XT_EQ_INT(emgss_wc_uses_matrix(&f.w), big);
        XT_EQ_INT(emgss_wc_matrix_len(&f.w), big ? 640 : 0);
        free(f.buf);
        /* the default cfg takes the matrix path in EMGSS_WC_BUF_LEN for 1..16 channels at the
         * window lengths of 10 ms frames at 1 and 2 kHz */
        for (uint16_t nch = 1; nch <= 16; nch++) {
            for (uint32_t fl = 10; fl <= 20; fl += 10) {
                emgss_wc_cfg q;
                emgss_wc_cfg_default(&q, nch, fl);
                wc_make(&f, &q);
                XT_CHECK_MSG(emgss_wc_uses_matrix(&f.w), "n_ch %u frame %u", (unsigned)nch, (unsigned)fl);
                free(f.buf);
            }
        }
        /* past EMGSS_WC_MATRIX_MAX_WINDOW: always the cascade, and emgss_wc_buf_len is the macro */
        z.window_len = EMGSS_WC_MATRIX_MAX_WINDOW + 1u;
        XT_EQ_INT(emgss_wc_buf_len(&z), EMGSS_WC_BUF_LEN(1, EMGSS_WC_MATRIX_MAX_WINDOW + 1u));
        wc_make(&f, &z);
        XT_EQ_INT(emgss_wc_uses_matrix(&f.w), 0);
        free(f.buf);
        z.window_len = 128;
        z.n_ch = 0;
        XT_EQ_INT(emgss_wc_buf_len(&z), 0);
        XT_EQ_INT(emgss_wc_buf_len(NULL), 0);
    }

    /* configurations: (n_ch, frame, window, wavelet, levels, mode, emit_max) */
    struct { uint16_t nch; uint32_t fr, win; emgss_wavelet_id id; uint8_t L; emgss_dwt_mode m; uint8_t mx; } cs[] = {
        {3, 20, 0, EMGSS_WAVELET_DB3, 4, EMGSS_DWT_MODE_SYMMETRIC, 1},
        {2, 20, 128, EMGSS_WAVELET_DB3, 4, EMGSS_DWT_MODE_SYMMETRIC, 0},
        {1, 10, 37, EMGSS_WAVELET_SYM5, 3, EMGSS_DWT_MODE_REFLECT, 1},
        {4, 7, 5, EMGSS_WAVELET_DB10, 6, EMGSS_DWT_MODE_PERIODIZATION, 1},
        {2, 16, 64, EMGSS_WAVELET_DB1, 5, EMGSS_DWT_MODE_ANTIREFLECT, 1},
        {13, 20, 0, EMGSS_WAVELET_DB3, 4, EMGSS_DWT_MODE_SYMMETRIC, 1},   /* lanes 8 + 4 + 1 */
        {8, 10, 0, EMGSS_WAVELET_DB3, 4, EMGSS_DWT_MODE_ZERO, 1},
        {4, 25, 40, EMGSS_WAVELET_SYM4, 3, EMGSS_DWT_MODE_SMOOTH, 1},
        {9, 12, 30, EMGSS_WAVELET_DB2, 2, EMGSS_DWT_MODE_PERIODIC, 1},
        {5, 20, 256, EMGSS_WAVELET_DB3, 4, EMGSS_DWT_MODE_CONSTANT, 1},
        {3, 40, 20, EMGSS_WAVELET_DB5, 7, EMGSS_DWT_MODE_ANTISYMMETRIC, 1},   /* W < frame */
    };
    for (size_t ci = 0; ci < EMGSS_ARRAY_LEN(cs); ci++) {
        emgss_wc_cfg c;
        emgss_wc_cfg_default(&c, cs[ci].nch, cs[ci].fr);
        c.window_len = cs[ci].win;
        c.wavelet = W(cs[ci].id);
        c.levels = cs[ci].L;
        c.mode = cs[ci].m;
        c.emit_max = cs[ci].mx;
        size_t nch = c.n_ch, n = 1013, rl = EMGSS_WC_ROW_LEN(nch, c.emit_max);
        size_t cap = EMGSS_WC_MAX_ROWS(n, c.frame_len);
        emgss_real *x = malloc(n * nch * sizeof *x);
        emgss_real *o1 = malloc((cap * rl + 8) * sizeof *o1), *o2 = malloc(cap * rl * sizeof *o2);
        XT_REQUIRE(x && o1 && o2);
        randn(&r, x, n * nch);
        wc_fix f;
        wc_make(&f, &c);
        /* 1. golden (here: against wavedec of the zero-history window; the pywt cases are in
         *    test_golden_wavelet) */
        fill(o1, cap * rl + 8, SENT);
        size_t rows = emgss_wc_process(&f.w, x, n, o1, cap);
        XT_EQ_INT(rows, n / c.frame_len);
        double worst = 0;
        for (size_t k = 0; k < rows; k++) {
            for (size_t ch = 0; ch < nch; ch++) {
                double mean, mx;
                wc_direct(x, nch, ch, c.frame_len * (k + 1), &c, &mean, &mx);
                worst = fmax(worst, fabs((double)o1[k * rl + ch] - mean) / mean);
                if (c.emit_max) worst = fmax(worst, fabs((double)o1[k * rl + nch + ch] - mx) / mx);
            }
        }
        /* float: both sides are float, summed in different orders (the matrix path against
         * the float wavedec); cfg 3 (db10, periodization wrapping a 5-sample window over 6
         * levels: one coefficient, a sum that cancels) differs by 2.2e-5 relative, the cascade
         * path by less than 2e-5; against pywt (test_golden_wavelet) both stay below 1e-6 */
        XT_CHECK_MSG(worst <= XT_TOL(1e-13, 1e-4), "cfg %zu (%s path): WC vs direct rel %.3g", ci,
                     emgss_wc_uses_matrix(&f.w) ? "matrix" : "cascade", worst);
        if (big) XT_CHECK_MSG(emgss_wc_uses_matrix(&f.w), "cfg %zu: no matrix path", ci);
        /* 4. guard canaries (out past the rows, buffer past LEN) */
        XT_CHECK(all_eq(o1 + rows * rl, (cap - rows) * rl + 8, SENT));
        XT_CHECK(all_eq(f.buf + f.buf_len, 8, SENT));
        /* 2. split-block equality, bit-identical */
        emgss_wc_reset(&f.w);
        size_t done = 0, rows2 = 0;
        while (done < n) {
            size_t k = (size_t)xt_rng_int(&r, 0, 3 * (int)c.frame_len);
            if (k > n - done) k = n - done;
            rows2 += emgss_wc_process(&f.w, x + done * nch, k, o2 + rows2 * rl,
                                      EMGSS_WC_MAX_ROWS(k, c.frame_len));
            done += k;
        }
        XT_EQ_INT(rows2, rows);
        XT_CHECK(memcmp(o1, o2, rows * rl * sizeof *o1) == 0);
        /* 3. reset determinism after a partial frame */
        emgss_wc_process(&f.w, x, c.frame_len / 2 + 1, o2, cap);
        emgss_wc_reset(&f.w);
        wc_fix g;
        wc_make(&g, &c);
        size_t ra = emgss_wc_process(&f.w, x, n, o1, cap), rb = emgss_wc_process(&g.w, x, n, o2, cap);
        XT_EQ_INT(ra, rb);
        XT_CHECK(memcmp(o1, o2, ra * rl * sizeof *o1) == 0);
        XT_CHECK(all_eq(g.buf + g.buf_len, 8, SENT));
        /* a too-small out capacity drops rows instead of overrunning (Release behaviour; the
         * Debug build asserts, so only the exact-capacity case is exercised here) */
        emgss_wc_reset(&f.w);
        XT_EQ_INT(emgss_wc_process(&f.w, x, c.frame_len * 3, o2, 3), 3);
        free(g.buf); free(f.buf); free(x); free(o1); free(o2);
    }

    /* 5. config rejection, each field with its status */
    {
        emgss_wc w;
        emgss_real buf[EMGSS_WC_BUF_LEN(2, 128)];
        emgss_wc_cfg c;
        emgss_wc_cfg_default(&c, 2, 20);
        c.window_len = 128;
        XT_EQ_INT(emgss_wc_init(&w, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_OK);
        XT_EQ_INT(emgss_wc_init(NULL, &c, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
        XT_EQ_INT(emgss_wc_init(&w, NULL, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
        XT_EQ_INT(emgss_wc_init(&w, &c, NULL, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
        XT_EQ_INT(emgss_wc_init(&w, &c, buf, EMGSS_ARRAY_LEN(buf) - 1), EMGSS_ESIZE);
        emgss_wc_cfg b = c; b.n_ch = 0;
        XT_EQ_INT(emgss_wc_init(&w, &b, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
        b = c; b.frame_len = 0;
        XT_EQ_INT(emgss_wc_init(&w, &b, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
        b = c; b.levels = EMGSS_DWT_MAX_LEVELS + 1;
        XT_EQ_INT(emgss_wc_init(&w, &b, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
        b = c; b.mode = EMGSS_DWT_MODE_COUNT;
        XT_EQ_INT(emgss_wc_init(&w, &b, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
        b = c; b.emit_max = 2;
        XT_EQ_INT(emgss_wc_init(&w, &b, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
        emgss_wavelet odd = *W(EMGSS_WAVELET_DB3);
        odd.filter_len = 3;
        b = c; b.wavelet = &odd;
        XT_EQ_INT(emgss_wc_init(&w, &b, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_EINVAL);
        b = c; b.window_len = 129;   /* buffer sized for 128 */
        XT_EQ_INT(emgss_wc_init(&w, &b, buf, EMGSS_ARRAY_LEN(buf)), EMGSS_ESIZE);
    }

    /* 6. non-finite: NaN / Inf in channel 1 makes that channel's WC non-finite exactly for the
     *    frames whose window holds it; channel 0 is unaffected, and once the sample has left the
     *    window rows are bit-identical to an object fed 0 there */
    for (int kind = 0; kind < 2; kind++) {
        for (size_t win = 20; win <= 128; win += 108) {   /* 128: cascade unless big */
            emgss_wc_cfg c;
            emgss_wc_cfg_default(&c, 2, 20);
            c.window_len = (uint32_t)win;
            c.emit_max = 1;
            enum { N = 600 };
            emgss_real x[N * 2], xz[N * 2], o1[N * 4], o2[N * 4];
            randn(&r, x, N * 2);
            size_t rows_ok = 1;
            for (size_t t0 = 150; t0 < 150 + win; t0 += 7) {   /* every position in a window */
                memcpy(xz, x, sizeof x);
                emgss_real keep = x[t0 * 2 + 1];
                x[t0 * 2 + 1] = kind ? (emgss_real)INFINITY : (emgss_real)NAN;
                xz[t0 * 2 + 1] = EMGSS_R(0.0);
                wc_fix a, b;
                wc_make(&a, &c);
                wc_make(&b, &c);
                size_t ra = emgss_wc_process(&a.w, x, N, o1, N), rb = emgss_wc_process(&b.w, xz, N, o2, N);
                XT_EQ_INT(ra, rb);
                for (size_t k = 0; k < ra; k++) {
                    size_t e = 20 * (k + 1);
                    int inside = t0 < e && t0 + win >= e + 0 && t0 >= (e > win ? e - win : 0);
                    int ok0 = o1[k * 4 + 0] == o2[k * 4 + 0] && o1[k * 4 + 2] == o2[k * 4 + 2];
                    int fin1 = isfinite((double)o1[k * 4 + 1]) && isfinite((double)o1[k * 4 + 3]);
                    int same1 = o1[k * 4 + 1] == o2[k * 4 + 1] && o1[k * 4 + 3] == o2[k * 4 + 3];
                    if (!ok0 || (inside && fin1) || (!inside && !same1)) rows_ok = 0;
                }
                x[t0 * 2 + 1] = keep;
                free(a.buf); free(b.buf);
            }
            XT_CHECK_MSG(rows_ok, "non-finite policy, kind %d, window %zu", kind, win);
        }
    }
}

/* In place (emgss_wc_frame_ring): samples written straight into the ring's rows give the
 * rows of copying them in, bit for bit, on both paths and for any split of a frame; a window
 * longer than the frame has no frame ring. */
static void test_wc_in_place(int big)
{
    xt_rng r = {4242};
    wc_big = big;
    enum { NCH = 3, FL = 20, NF = 12 };
    emgss_real x[NF * FL * NCH], o1[NF * NCH], o2[NF * NCH];
    randn(&r, x, NF * FL * NCH);
    emgss_wc_cfg c;
    emgss_wc_cfg_default(&c, NCH, FL);
    c.mode = big ? EMGSS_DWT_MODE_SYMMETRIC : EMGSS_DWT_MODE_PERIODIZATION;
    wc_fix a, b;
    wc_make(&a, &c);
    wc_make(&b, &c);
    XT_EQ_INT(emgss_wc_process(&a.w, x, NF * FL, o1, NF), NF);
    emgss_real *ring = emgss_wc_frame_ring(&b.w);
    XT_REQUIRE(ring != NULL);
    size_t rows = 0, t = 0, i = 0;
    const size_t split[] = {7, 13, 1, 19, 20, 3, 17};
    for (size_t k = 0; t < NF * FL; k++) {
        size_t n = split[k % EMGSS_ARRAY_LEN(split)];
        if (n > FL - i) n = FL - i;   /* the caller's chunk ends at the frame end */
        memcpy(ring + i * NCH, x + t * NCH, n * NCH * sizeof *x);
        rows += emgss_wc_process(&b.w, ring + i * NCH, n, o2 + rows * NCH, NF - rows);
        t += n;
        i = (i + n) % FL;
    }
    XT_EQ_INT(rows, NF);
    XT_CHECK(memcmp(o1, o2, sizeof o1) == 0);
    free(a.buf);
    free(b.buf);
    c.window_len = 2 * FL;
    wc_make(&a, &c);
    XT_CHECK(emgss_wc_frame_ring(&a.w) == NULL);
    free(a.buf);
}

/* emgss_wc_init_table with the table emgss_wc_table gives: the same rows, bit for bit, from
 * a buffer holding only the ring; tables that are not one for the cfg are refused. */
static void test_wc_table(void)
{
    xt_rng r = {99};
    enum { NCH = 5, FL = 20, NF = 9 };
    emgss_real x[NF * FL * NCH], o1[NF * NCH * 2], o2[NF * NCH * 2], t[256];
    randn(&r, x, NF * FL * NCH);
    for (uint32_t win = 10; win <= 30; win += 10) {
        emgss_wc_cfg c;
        emgss_wc_cfg_default(&c, NCH, FL);
        c.window_len = win;
        c.emit_max = 1;
        wc_big = 1;
        wc_fix a;
        wc_make(&a, &c);
        size_t len = 0;
        const emgss_real *tab = emgss_wc_table(&a.w, &len);
        XT_REQUIRE(tab && len == 2u * emgss_wc_ca_len(&a.w) + emgss_wc_matrix_len(&a.w) && len <= 256);
        memcpy(t, tab, len * sizeof *t);
        emgss_wc b;
        emgss_real *rg = malloc((size_t)NCH * win * sizeof *rg);
        XT_REQUIRE(rg);
        XT_EQ_INT(emgss_wc_init_table(&b, &c, t, len, rg, (size_t)NCH * win - 1), EMGSS_ESIZE);
        XT_EQ_INT(emgss_wc_init_table(&b, &c, t, len, rg, (size_t)NCH * win), EMGSS_OK);
        XT_CHECK(emgss_wc_uses_matrix(&b) && emgss_wc_ca_len(&b) == emgss_wc_ca_len(&a.w));
        XT_EQ_INT(emgss_wc_process(&a.w, x, NF * FL, o1, NF), NF);
        XT_EQ_INT(emgss_wc_process(&b, x, NF * FL, o2, NF), NF);
        XT_CHECK_MSG(memcmp(o1, o2, sizeof o1) == 0, "window %u: table rows differ", (unsigned)win);
        /* not a table of this cfg */
        XT_EQ_INT(emgss_wc_init_table(&b, &c, t, len - 1, rg, (size_t)NCH * win), EMGSS_EINVAL);
        XT_EQ_INT(emgss_wc_init_table(&b, &c, t, 2, rg, (size_t)NCH * win), EMGSS_EINVAL);
        t[1] += 1;   /* row 0 one column longer: the lengths no longer add up */
        XT_EQ_INT(emgss_wc_init_table(&b, &c, t, len, rg, (size_t)NCH * win), EMGSS_EINVAL);
        t[1] -= 1;
        t[0] = EMGSS_R(0.5);   /* not an integer */
        XT_EQ_INT(emgss_wc_init_table(&b, &c, t, len, rg, (size_t)NCH * win), EMGSS_EINVAL);
        t[0] = (emgss_real)win;   /* beyond the window */
        XT_EQ_INT(emgss_wc_init_table(&b, &c, t, len, rg, (size_t)NCH * win), EMGSS_EINVAL);
        XT_EQ_INT(emgss_wc_init_table(&b, &c, NULL, len, rg, (size_t)NCH * win), EMGSS_EINVAL);
        free(rg);
        free(a.buf);
    }
}

int main(void)
{
    test_wc_table();
    test_wc_in_place(0);
    test_wc_in_place(1);
    test_tables();
    test_lengths();
    test_wavedec_api();
    test_stream();
    test_wc(0);
    test_wc(1);
    return XT_DONE();
}
