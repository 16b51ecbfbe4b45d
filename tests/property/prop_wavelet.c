/* SPDX-License-Identifier: MIT */
/* prop_wavelet.c: seeded invariants of the DWT, the stream and WC over random wavelets, modes,
 * lengths and levels; plus random extra_wavelet_* reference cases re-checked through them. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/wavelet.h"
#include "ref.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"

XT_MAIN_DEFS

#define SEED 0x5EEDBA5Eull

typedef struct work {
    emgss_real *x, *c, *s, *y, *rs;
    size_t len[EMGSS_DWT_MAX_LEVELS + 1];
} work;

static void work_alloc(work *w, size_t n, size_t F, unsigned L)
{
    w->x = malloc(n * sizeof *w->x);
    w->c = malloc(EMGSS_DWT_COEF_LEN(n, F, L) * sizeof *w->c);
    w->s = malloc(EMGSS_DWT_SCRATCH_LEN(n, F) * sizeof *w->s);
    w->y = malloc((n + 1) * sizeof *w->y);
    w->rs = malloc(EMGSS_WAVEREC_SCRATCH_LEN(n + 1, F) * sizeof *w->rs);
    XT_REQUIRE(w->x && w->c && w->s && w->y && w->rs);
}

static void work_free(work *w)
{
    free(w->x); free(w->c); free(w->s); free(w->y); free(w->rs);
}

static size_t dec(work *w, size_t n, const emgss_wavelet *wv, unsigned L, emgss_dwt_mode m)
{
    XT_REQUIRE(emgss_wavedec(w->x, n, wv, L, m, w->c, EMGSS_DWT_COEF_LEN(n, wv->filter_len, L),
                             w->len, w->s, EMGSS_DWT_SCRATCH_LEN(n, wv->filter_len)) == EMGSS_OK);
    size_t t = 0;
    for (unsigned a = 0; a <= L; a++) t += w->len[a];
    return t;
}

/* Periodization with n divisible by 2^J is an orthogonal transform: energy is conserved. */
static void prop_energy(xt_rng *r)
{
    for (int it = 0; it < 300; it++) {
        const emgss_wavelet *wv = emgss_wavelet_get((emgss_wavelet_id)xt_rng_int(r, 0, EMGSS_WAVELET_COUNT - 1));
        unsigned L = (unsigned)xt_rng_int(r, 1, 7);
        size_t n = ((size_t)xt_rng_int(r, 1, 40)) << L;
        work w;
        work_alloc(&w, n, wv->filter_len, L);
        double ex = 0, ec = 0;
        for (size_t i = 0; i < n; i++) {
            w.x[i] = (emgss_real)xt_rng_normal(r);
            ex += (double)w.x[i] * (double)w.x[i];
        }
        size_t t = dec(&w, n, wv, L, EMGSS_DWT_MODE_PERIODIZATION);
        XT_EQ_INT(t, n);
        for (size_t i = 0; i < t; i++) ec += (double)w.c[i] * (double)w.c[i];
        /* pywt's sym4 taps are orthonormal to ~5e-12 only */
        XT_CHECK_MSG(fabs(ec - ex) <= XT_TOL(3e-11, 2e-5) * ex, "seed %llx it %d %s L=%u n=%zu: %.17g vs %.17g",
                     (unsigned long long)SEED, it, wv->name, L, n, ec, ex);
        work_free(&w);
    }
}

/* waverec(wavedec(x)) == x (first n samples) for every mode, wavelet, length and level,
 * including levels above dwt_max_level and signals shorter than the filter. */
static void prop_reconstruct(xt_rng *r)
{
    double worst = 0, worst_ex = 0;
    for (int it = 0; it < 3000; it++) {
        const emgss_wavelet *wv = emgss_wavelet_get((emgss_wavelet_id)xt_rng_int(r, 0, EMGSS_WAVELET_COUNT - 1));
        emgss_dwt_mode m = (emgss_dwt_mode)xt_rng_int(r, 0, EMGSS_DWT_MODE_COUNT - 1);
        unsigned L = (unsigned)xt_rng_int(r, 1, 8);
        size_t n = (size_t)(it % 3 ? xt_rng_int(r, 1, 40) : xt_rng_int(r, 41, 600));
        work w;
        work_alloc(&w, n, wv->filter_len, L);
        double xm = 0, cm = 0;
        for (size_t i = 0; i < n; i++) {
            w.x[i] = (emgss_real)xt_rng_normal(r);
            xm = fmax(xm, fabs((double)w.x[i]));
        }
        size_t t = dec(&w, n, wv, L, m), n_out = 0;
        for (size_t i = 0; i < t; i++) cm = fmax(cm, fabs((double)w.c[i]));
        XT_REQUIRE(emgss_waverec(w.c, w.len, L, wv, m, w.y, n + 1, &n_out, w.rs,
                                 EMGSS_WAVEREC_SCRATCH_LEN(n + 1, wv->filter_len)) == EMGSS_OK);
        XT_EQ_INT(n_out, n + (n & 1u));
        double e = 0;
        for (size_t i = 0; i < n; i++) e = fmax(e, fabs((double)w.y[i] - (double)w.x[i]));
        /* smooth / antireflect extrapolate, the inverse cancels large coefficients: scale by them */
        int ex = m == EMGSS_DWT_MODE_SMOOTH || m == EMGSS_DWT_MODE_ANTIREFLECT;
        double rel = e / (ex ? fmax(xm, cm) : xm);
        if (ex) worst_ex = fmax(worst_ex, rel); else worst = fmax(worst, rel);
        /* pywt's float64 taps are orthonormal only to ~1e-12 (sym3, sym4, ...): over 8 levels
         * of a signal shorter than the filter the round trip loses up to ~3e-11 in double */
        XT_CHECK_MSG(rel <= XT_TOL(1e-10, 2e-5), "seed %llx it %d %s %s L=%u n=%zu: rel %.3g",
                     (unsigned long long)SEED, it, wv->name, emgss_dwt_mode_name(m), L, n, rel);
        if (m == EMGSS_DWT_MODE_PERIODIZATION && (n & 1u))   /* pywt's extra sample = x[n-1] */
            XT_NEAR(w.y[n], w.x[n - 1], XT_TOL(2e-11, 2e-5) * xm, 0);
        work_free(&w);
    }
    printf("reconstruction: worst rel error %.3g (smooth/antireflect, vs coefficient peak: %.3g)\n",
           worst, worst_ex);
}

/* Linearity: wavedec(a x + b y) = a wavedec(x) + b wavedec(y); scaling by 2 is exact. */
static void prop_linear(xt_rng *r)
{
    for (int it = 0; it < 500; it++) {
        const emgss_wavelet *wv = emgss_wavelet_get((emgss_wavelet_id)xt_rng_int(r, 0, EMGSS_WAVELET_COUNT - 1));
        emgss_dwt_mode m = (emgss_dwt_mode)xt_rng_int(r, 0, EMGSS_DWT_MODE_COUNT - 1);
        unsigned L = (unsigned)xt_rng_int(r, 1, 6);
        size_t n = (size_t)xt_rng_int(r, 1, 200), F = wv->filter_len;
        work a, b;
        work_alloc(&a, n, F, L);
        work_alloc(&b, n, F, L);
        for (size_t i = 0; i < n; i++) {
            a.x[i] = (emgss_real)xt_rng_normal(r);
            b.x[i] = EMGSS_R(2.0) * a.x[i];
        }
        size_t t = dec(&a, n, wv, L, m);
        XT_EQ_INT(dec(&b, n, wv, L, m), t);
        int exact = 1;
        for (size_t i = 0; i < t; i++) exact &= b.c[i] == EMGSS_R(2.0) * a.c[i];
        XT_CHECK_MSG(exact, "2x not exact: %s %s L=%u n=%zu", wv->name, emgss_dwt_mode_name(m), L, n);
        /* a x + y */
        emgss_real *keep = malloc(t * sizeof *keep);
        XT_REQUIRE(keep);
        memcpy(keep, a.c, t * sizeof *keep);
        double cm = 0;
        for (size_t i = 0; i < n; i++) b.x[i] = (emgss_real)xt_rng_normal(r);
        dec(&b, n, wv, L, m);
        for (size_t i = 0; i < t; i++) cm = fmax(cm, fabs((double)keep[i]) + fabs((double)b.c[i]));
        for (size_t i = 0; i < n; i++) a.x[i] = a.x[i] + b.x[i];
        dec(&a, n, wv, L, m);
        double e = 0;
        for (size_t i = 0; i < t; i++) e = fmax(e, fabs((double)a.c[i] - ((double)keep[i] + (double)b.c[i])));
        XT_CHECK_MSG(e <= XT_TOL(1e-13, 1e-5) * cm, "linearity %s %s L=%u n=%zu: %.3g", wv->name,
                     emgss_dwt_mode_name(m), L, n, e / cm);
        free(keep);
        work_free(&a);
        work_free(&b);
    }
}

/* Stream == wavedec interior for random wavelets, levels, channels and split points. */
static void prop_stream(xt_rng *r)
{
    for (int it = 0; it < 60; it++) {
        const emgss_wavelet *wv = emgss_wavelet_get((emgss_wavelet_id)xt_rng_int(r, 0, EMGSS_WAVELET_COUNT - 1));
        uint8_t J = (uint8_t)xt_rng_int(r, 1, 6);
        uint16_t nch = (uint16_t)xt_rng_int(r, 1, 3);
        size_t n = (size_t)xt_rng_int(r, 1, 900), F = wv->filter_len;
        emgss_dwt_stream s;
        emgss_dwt_stream_cfg cfg = {wv, nch, J};
        size_t sl = EMGSS_DWT_STREAM_STATE_LEN(F, J, nch);
        emgss_real *st = malloc(sl * sizeof *st), *x = malloc(n * nch * sizeof *x);
        emgss_real *out = malloc((n + 1) * nch * sizeof *out);
        work w;
        work_alloc(&w, n, F, J);
        XT_REQUIRE(st && x && out && emgss_dwt_stream_init(&s, &cfg, st, sl) == EMGSS_OK);
        for (size_t i = 0; i < n * nch; i++) x[i] = (emgss_real)xt_rng_normal(r);
        size_t done = 0, rows = 0;
        while (done < n) {
            size_t k = (size_t)xt_rng_int(r, 1, 100);
            if (k > n - done) k = n - done;
            rows += emgss_dwt_stream_process(&s, x + done * nch, k, out + rows * nch, EMGSS_DWT_STREAM_MAX_ROWS(k, J));
            done += k;
        }
        size_t m0 = emgss_dwt_stream_first_index(&s);
        emgss_dwt_mode m = (emgss_dwt_mode)xt_rng_int(r, 0, EMGSS_DWT_MODE_COUNT - 1);
        if (m == EMGSS_DWT_MODE_PERIODIZATION) m = EMGSS_DWT_MODE_ZERO;
        int same = 1;
        for (uint16_t ch = 0; ch < nch; ch++) {
            for (size_t i = 0; i < n; i++) w.x[i] = x[i * nch + ch];
            dec(&w, n, wv, J, m);
            for (size_t k = 0; k < rows; k++) same &= (m0 + k < w.len[0]) && out[k * nch + ch] == w.c[m0 + k];
        }
        XT_CHECK_MSG(same, "stream %s J=%u n=%zu", wv->name, (unsigned)J, n);
        free(st); free(x); free(out);
        work_free(&w);
    }
}

/* WC: WC(2^k x) = 2^k WC(x) exactly; WC of a constant c in symmetric mode is |c| 2^(J/2)
 * (each level of a constant maps it to c * sum(lo) = c sqrt 2). */
static void prop_wc(xt_rng *r)
{
    for (int it = 0; it < 40; it++) {
        emgss_wc_cfg c;
        emgss_wc_cfg_default(&c, 2, (uint32_t)xt_rng_int(r, 5, 40));
        c.window_len = (uint32_t)xt_rng_int(r, 0, 200);
        c.levels = (uint8_t)xt_rng_int(r, 1, 6);
        c.wavelet = emgss_wavelet_get((emgss_wavelet_id)xt_rng_int(r, 0, EMGSS_WAVELET_COUNT - 1));
        size_t win = c.window_len ? c.window_len : c.frame_len, n = 400;
        size_t bl = (it % 2) ? emgss_wc_buf_len(&c) : EMGSS_WC_BUF_LEN(2, win);
        size_t cap = EMGSS_WC_MAX_ROWS(n, c.frame_len);
        emgss_real *buf = malloc(bl * sizeof *buf), *x = malloc(2 * n * sizeof *x);
        emgss_real *o = malloc(cap * 2 * sizeof *o);
        emgss_wc w;
        XT_REQUIRE(buf && x && o && emgss_wc_init(&w, &c, buf, bl) == EMGSS_OK);
        emgss_real cst = (emgss_real)xt_rng_range(r, -3, 3);
        for (size_t i = 0; i < n; i++) {
            x[2 * i] = (emgss_real)xt_rng_normal(r);
            x[2 * i + 1] = cst;
        }
        size_t rows = emgss_wc_process(&w, x, n, o, cap);
        emgss_real *o2 = malloc(cap * 2 * sizeof *o2);
        XT_REQUIRE(o2);
        for (size_t i = 0; i < n; i++) x[2 * i] *= EMGSS_R(4.0);
        emgss_wc_reset(&w);
        XT_EQ_INT(emgss_wc_process(&w, x, n, o2, cap), rows);
        double want = fabs((double)cst) * pow(2.0, 0.5 * c.levels), worst = 0;
        int exact = 1;
        for (size_t k = emgss_wc_first_full_row(&w); k < rows; k++) {
            exact &= o2[2 * k] == EMGSS_R(4.0) * o[2 * k];
            worst = fmax(worst, fabs((double)o[2 * k + 1] - want));
        }
        XT_CHECK(exact);
        XT_CHECK_MSG(worst <= XT_TOL(1e-10, 1e-4) * want, "WC of a constant: %s L=%u err %.3g",
                     c.wavelet->name, (unsigned)c.levels, worst / want);
        free(buf); free(x); free(o); free(o2);
    }
}

/* WC, the two paths: a random cfg run with the matrix path (emgss_wc_buf_len) and with the
 * cascade (a window past EMGSS_WC_MATRIX_MAX_WINDOW cannot be used, so the cascade is forced by
 * running the same window through emgss_wavedec directly, as the cascade does): rows agree to
 * rounding; and a NaN at a random time in a random channel of up to 12 channels (lane groups of
 * 8, 4 and 1) makes exactly that channel's rows whose window holds it NaN (mean and max), leaves
 * every other value bit-identical to a clean run, and the rows after it bit-identical too. */
static void prop_wc_paths(xt_rng *r)
{
    for (int it = 0; it < 60; it++) {
        emgss_wc_cfg c;
        uint16_t nch = (uint16_t)xt_rng_int(r, 1, 12);
        emgss_wc_cfg_default(&c, nch, (uint32_t)xt_rng_int(r, 3, 40));
        c.window_len = (uint32_t)xt_rng_int(r, 0, 90);
        c.levels = (uint8_t)xt_rng_int(r, 1, 6);
        c.mode = (emgss_dwt_mode)xt_rng_int(r, 0, EMGSS_DWT_MODE_COUNT - 1);
        c.wavelet = emgss_wavelet_get((emgss_wavelet_id)xt_rng_int(r, 0, EMGSS_WAVELET_COUNT - 1));
        c.emit_max = 1;
        size_t win = c.window_len ? c.window_len : c.frame_len, n = 3 * (win + c.frame_len) + 11;
        size_t bl = emgss_wc_buf_len(&c), cap = EMGSS_WC_MAX_ROWS(n, c.frame_len);
        size_t rl = EMGSS_WC_ROW_LEN(nch, 1);
        emgss_real *buf = malloc(bl * sizeof *buf), *buf2 = malloc(bl * sizeof *buf2);
        emgss_real *x = malloc(n * nch * sizeof *x), *xn = malloc(n * nch * sizeof *xn);
        emgss_real *o = malloc(cap * rl * sizeof *o), *on = malloc(cap * rl * sizeof *on);
        XT_REQUIRE(buf && buf2 && x && xn && o && on);
        emgss_wc w, wn;
        XT_REQUIRE(emgss_wc_init(&w, &c, buf, bl) == EMGSS_OK);
        XT_REQUIRE(emgss_wc_init(&wn, &c, buf2, bl) == EMGSS_OK);
        XT_CHECK(emgss_wc_uses_matrix(&w));
        for (size_t i = 0; i < n * nch; i++) x[i] = (emgss_real)xt_rng_normal(r);
        size_t rows = emgss_wc_process(&w, x, n, o, cap);
        /* against the batch transform of each window (the cascade's arithmetic) */
        size_t F = c.wavelet->filter_len, cl = EMGSS_DWT_COEF_LEN(win, F, c.levels);
        size_t sl = EMGSS_DWT_SCRATCH_LEN(win, F), len[EMGSS_DWT_MAX_LEVELS + 1];
        emgss_real *seg = malloc(win * sizeof *seg), *co = malloc(cl * sizeof *co);
        emgss_real *sc = malloc(sl * sizeof *sc);
        XT_REQUIRE(seg && co && sc);
        double worst = 0;
        for (size_t k = 0; k < rows; k++) {
            size_t e = c.frame_len * (k + 1);
            for (size_t ch = 0; ch < nch; ch++) {
                for (size_t i = 0; i < win; i++) {
                    long t = (long)e - (long)win + (long)i;
                    seg[i] = t < 0 ? EMGSS_R(0.0) : x[(size_t)t * nch + ch];
                }
                XT_REQUIRE(emgss_wavedec(seg, win, c.wavelet, c.levels, c.mode, co, cl, len, sc, sl) == EMGSS_OK);
                double sum = 0, mx = 0, peak = 0;
                for (size_t i = 0; i < len[0]; i++) {
                    sum += fabs((double)co[i]);
                    mx = fmax(mx, fabs((double)co[i]));
                }
                for (size_t i = 0; i < win; i++) peak = fmax(peak, fabs((double)seg[i]));
                /* relative to max(max |cA_J|, the window's peak): smooth and antireflect
                 * extrapolate, so their coefficients are differences of values far larger than
                 * the window (see test_golden_wavelet); an all-zero window has WC 0 */
                double sc2 = fmax(fmax(mx, peak), 1e-300);
                worst = fmax(worst, fabs((double)o[k * rl + ch] - sum / (double)len[0]) / sc2);
                worst = fmax(worst, fabs((double)o[k * rl + nch + ch] - mx) / sc2);
            }
        }
        XT_CHECK_MSG(worst <= XT_TOL(1e-13, 1e-4), "WC matrix vs cascade: %s %s L=%u W=%zu err %.3g",
                     c.wavelet->name, emgss_dwt_mode_name(c.mode), (unsigned)c.levels, win, worst);
        /* NaN at t0 in channel cn */
        size_t t0 = (size_t)xt_rng_int(r, 0, (int)n - 1), cn = (size_t)xt_rng_int(r, 0, nch - 1);
        memcpy(xn, x, n * nch * sizeof *x);
        xn[t0 * nch + cn] = (emgss_real)NAN;
        XT_EQ_INT(emgss_wc_process(&wn, xn, n, on, cap), rows);
        int ok = 1;
        for (size_t k = 0; k < rows; k++) {
            size_t e = c.frame_len * (k + 1);
            int inside = t0 < e && t0 + win >= e;
            for (size_t j = 0; j < rl; j++) {
                int mine = (j % nch) == cn;
                if (mine && inside) ok &= o[k * rl + j] == o[k * rl + j] && on[k * rl + j] != on[k * rl + j];
                else ok &= memcmp(&o[k * rl + j], &on[k * rl + j], sizeof *o) == 0;
            }
        }
        XT_CHECK_MSG(ok, "WC NaN reach: %s %s L=%u W=%zu n_ch=%u t0=%zu ch=%zu", c.wavelet->name,
                     emgss_dwt_mode_name(c.mode), (unsigned)c.levels, win, (unsigned)nch, t0, cn);
        free(buf); free(buf2); free(x); free(xn); free(o); free(on); free(seg); free(co); free(sc);
    }
}

/* Random extra reference cases: their pywt coefficients (decoded here) reconstruct their input
 * through emgss_waverec, and emgss_wavedec of 2x their input is exactly 2x our coefficients. */
static void prop_extra_cases(xt_rng *r)
{
    char **names;
    size_t nn = xt_ref_list("extra_wavelet_dwt_", ".txt", &names), used = 0;
    XT_REQUIRE(nn > 0);
    for (int it = 0; it < 40; it++) {
        const char *nm = names[(size_t)xt_rng_int(r, 0, (int)nn - 1)];
        if (strstr(nm, "max_level") || strstr(nm, "coeff_len")) continue;
        xt_ref c, in;
        XT_REQUIRE(xt_ref_load(&c, nm) == 0);
        XT_REQUIRE(xt_ref_load(&in, xt_ref_get(&c, "input")) == 0);
        const emgss_wavelet *wv = emgss_wavelet_find(xt_ref_get(&c, "wavelet"));
        emgss_dwt_mode m;
        XT_REQUIRE(wv && emgss_dwt_mode_find(xt_ref_get(&c, "mode"), &m) == EMGSS_OK);
        unsigned L = (unsigned)xt_ref_num(&c, "level");
        size_t n = in.rows, t = c.rows, n_out = 0;
        double lens[EMGSS_DWT_MAX_LEVELS + 1];
        XT_REQUIRE(xt_parse_list(xt_ref_get(&c, "lengths"), lens, EMGSS_DWT_MAX_LEVELS + 1) == L + 1);
        work w;
        work_alloc(&w, n, wv->filter_len, L);
        for (unsigned a = 0; a <= L; a++) w.len[a] = (size_t)lens[a];
        for (size_t i = 0; i < t; i++) w.c[i] = (emgss_real)c.data[i];
        XT_REQUIRE(emgss_waverec(w.c, w.len, L, wv, m, w.y, n + 1, &n_out, w.rs,
                                 EMGSS_WAVEREC_SCRATCH_LEN(n + 1, wv->filter_len)) == EMGSS_OK);
        double xm = 0, cm = 0, e = 0;
        for (size_t i = 0; i < n; i++) xm = fmax(xm, fabs(in.data[i]));
        for (size_t i = 0; i < t; i++) cm = fmax(cm, fabs(c.data[i]));
        for (size_t i = 0; i < n; i++) e = fmax(e, fabs((double)w.y[i] - in.data[i]));
        int ex = m == EMGSS_DWT_MODE_SMOOTH || m == EMGSS_DWT_MODE_ANTIREFLECT;
        XT_CHECK_MSG(e <= XT_TOL(1e-10, 2e-5) * (ex ? fmax(xm, cm) : xm), "%s: rec %.3g", nm, e);
        for (size_t i = 0; i < n; i++) w.x[i] = (emgss_real)(2.0 * in.data[i]);
        dec(&w, n, wv, L, m);
        double e2 = 0;
        for (size_t i = 0; i < t; i++) e2 = fmax(e2, fabs((double)w.c[i] - 2.0 * c.data[i]));
        XT_CHECK_MSG(e2 <= XT_TOL(2e-12, ex ? 2e-4 : 2e-5) * 2.0 * fmax(xm, cm), "%s: 2x %.3g", nm, e2);
        used++;
        work_free(&w);
        xt_ref_free(&c);
        xt_ref_free(&in);
    }
    XT_CHECK(used > 20);
    xt_ref_list_free(names, nn);
}

int main(void)
{
    xt_rng r = {SEED};
    prop_energy(&r);
    prop_reconstruct(&r);
    prop_linear(&r);
    prop_stream(&r);
    prop_wc(&r);
    prop_wc_paths(&r);
    prop_extra_cases(&r);
    return XT_DONE();
}
