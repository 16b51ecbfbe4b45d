/* SPDX-License-Identifier: MIT */
/* test_rms.c: per-frame RMS API: config rejection, frame length from fs, split-block
 * bit-identity, reset determinism, guard canaries, non-finite policy, aliasing. */
#include <string.h>
#include "emgss/rms.h"
#include "rng.h"
#include "xt.h"
XT_MAIN_DEFS

#define SENT EMGSS_R(-12345.5)

static emgss_rms_cfg cfg_n(uint16_t n_ch, size_t frame_len)
{
    emgss_rms_cfg c;
    emgss_rms_cfg_default(&c);
    c.n_ch = n_ch;
    c.frame_len = frame_len;
    return c;
}

static emgss_status init_fs(double fs, double t, size_t *n)
{
    emgss_rms_cfg c;
    emgss_rms_cfg_default(&c);
    c.fs_hz = fs;
    c.frame_s = t;
    emgss_real st[1];
    emgss_rms_win w;
    const emgss_status s = emgss_rms_init(&w, &c, st, 1);
    if (s == EMGSS_OK) *n = w.frame_len;
    return s;
}

static void test_frame_len(void)
{
    size_t n = 0;
    XT_EQ_INT(init_fs(2000.0, 0.01, &n), EMGSS_OK);  /* the default: paper's 20 samples */
    XT_EQ_INT(n, 20);
    XT_EQ_INT(init_fs(1000.0, 0.01, &n), EMGSS_OK);
    XT_EQ_INT(n, 10);
    XT_EQ_INT(init_fs(1500.0, 0.07, &n), EMGSS_OK);  /* 105.00000000000001 in double */
    XT_EQ_INT(n, 105);
    XT_EQ_INT(init_fs(2048.0, 0.125, &n), EMGSS_OK);
    XT_EQ_INT(n, 256);
    XT_EQ_INT(init_fs(1024.0, 0.01, &n), EMGSS_EINVAL);  /* 10.24 samples: refused */
    XT_EQ_INT(init_fs(2000.0, 0.0105, &n), EMGSS_OK);
    XT_EQ_INT(n, 21);
    XT_EQ_INT(init_fs(2000.0, 0.01025, &n), EMGSS_EINVAL); /* 20.5 */
    XT_EQ_INT(init_fs(100.0, 0.01, &n), EMGSS_EINVAL);   /* N = 1: N-1 = 0 */
    XT_EQ_INT(init_fs(0.0, 0.01, &n), EMGSS_EINVAL);
    XT_EQ_INT(init_fs(-2000.0, 0.01, &n), EMGSS_EINVAL);
    XT_EQ_INT(init_fs((double)NAN, 0.01, &n), EMGSS_EINVAL);
    XT_EQ_INT(init_fs((double)INFINITY, 0.01, &n), EMGSS_EINVAL);
    XT_EQ_INT(init_fs(2000.0, 0.0, &n), EMGSS_EINVAL);
    XT_EQ_INT(init_fs(2000.0, -0.01, &n), EMGSS_EINVAL);
    XT_EQ_INT(init_fs(2000.0, (double)NAN, &n), EMGSS_EINVAL);
    XT_EQ_INT(init_fs(1e9, 1e3, &n), EMGSS_EINVAL);      /* above EMGSS_RMS_MAX_FRAME_LEN */
    /* emgss_rms_frame_len_of agrees and ignores n_ch */
    emgss_rms_cfg c;
    emgss_rms_cfg_default(&c);
    c.n_ch = 0;
    XT_EQ_INT(emgss_rms_frame_len_of(&c, &n), EMGSS_OK);
    XT_EQ_INT(n, 20);
    c.frame_len = 40;
    c.fs_hz = (double)NAN;  /* ignored when frame_len is given */
    XT_EQ_INT(emgss_rms_frame_len_of(&c, &n), EMGSS_OK);
    XT_EQ_INT(n, 40);
    XT_EQ_INT(emgss_rms_frame_len_of(NULL, &n), EMGSS_EINVAL);
    XT_EQ_INT(emgss_rms_frame_len_of(&c, NULL), EMGSS_EINVAL);
}

static void test_rejection(void)
{
    emgss_real st[4];
    emgss_rms_win w, w0;
    memset(&w, 0xA5, sizeof w);
    w0 = w;
    emgss_rms_cfg c = cfg_n(2, 10);
    XT_EQ_INT(emgss_rms_init(NULL, &c, st, 4), EMGSS_EINVAL);
    XT_EQ_INT(emgss_rms_init(&w, NULL, st, 4), EMGSS_EINVAL);
    XT_EQ_INT(emgss_rms_init(&w, &c, NULL, 4), EMGSS_EINVAL);
    c = cfg_n(0, 10);
    XT_EQ_INT(emgss_rms_init(&w, &c, st, 4), EMGSS_EINVAL);  /* n_ch */
    c = cfg_n(2, 1);
    XT_EQ_INT(emgss_rms_init(&w, &c, st, 4), EMGSS_EINVAL);  /* frame_len 1 */
    c = cfg_n(2, (size_t)EMGSS_RMS_MAX_FRAME_LEN + 1u);
    XT_EQ_INT(emgss_rms_init(&w, &c, st, 4), EMGSS_EINVAL);  /* frame_len too long */
    c = cfg_n(2, 0);
    c.fs_hz = 1024.0;
    XT_EQ_INT(emgss_rms_init(&w, &c, st, 4), EMGSS_EINVAL);  /* non-integer fs*frame_s */
    c = cfg_n(2, 10);
    XT_EQ_INT(emgss_rms_init(&w, &c, st, 1), EMGSS_ESIZE);   /* state_len < n_ch */
    XT_CHECK(memcmp(&w, &w0, sizeof w) == 0);                /* failures leave obj alone */
    c = cfg_n(2, 2);
    XT_EQ_INT(emgss_rms_init(&w, &c, st, 2), EMGSS_OK);
    c = cfg_n(2, EMGSS_RMS_MAX_FRAME_LEN);
    XT_EQ_INT(emgss_rms_init(&w, &c, st, 2), EMGSS_OK);
}

#define NCH 3
#define NF 1000

static void fill(emgss_real *x, size_t n, uint64_t seed)
{
    xt_rng r = {seed};
    for (size_t i = 0; i < n; i++) x[i] = (emgss_real)xt_rng_normal(&r);
}

/* whole-signal rows of a fresh object */
static size_t run_whole(size_t N, const emgss_real *x, size_t nf, emgss_real *out)
{
    emgss_real st[NCH];
    emgss_rms_win w;
    emgss_rms_cfg c = cfg_n(NCH, N);
    XT_REQUIRE(emgss_rms_init(&w, &c, st, NCH) == EMGSS_OK);
    return emgss_rms_process(&w, x, nf, out, nf / N + 1);
}

static void test_split(void)
{
    static emgss_real x[NF * NCH], a[NF * NCH], b[NF * NCH];
    const size_t Ns[] = {2, 7, 20, 64};
    for (size_t t = 0; t < EMGSS_ARRAY_LEN(Ns); t++) {
        const size_t N = Ns[t];
        const uint64_t seed = 1000 + t;
        fill(x, NF * NCH, seed);
        const size_t ra = run_whole(N, x, NF, a);
        XT_EQ_INT(ra, NF / N);
        emgss_real st[NCH];
        emgss_rms_win w;
        emgss_rms_cfg c = cfg_n(NCH, N);
        XT_REQUIRE(emgss_rms_init(&w, &c, st, NCH) == EMGSS_OK);
        xt_rng r = {seed};
        size_t k = 0, rb = 0;
        while (k < NF) {
            size_t m = (size_t)xt_rng_int(&r, 0, 3 * (int)N);
            if (m > NF - k) m = NF - k;
            if (xt_rng_int(&r, 0, 4) == 0 && m > 0) {  /* sometimes one frame at a time via step */
                rb += (size_t)emgss_rms_step(&w, x + k * NCH, b + rb * NCH);
                m = 1;
            } else {
                const size_t want = emgss_rms_rows_for(&w, m);
                XT_CHECK(want <= EMGSS_RMS_ROWS_MAX(m, N));
                const size_t got = emgss_rms_process(&w, x + k * NCH, m, b + rb * NCH, want);
                XT_EQ_INT(got, want);
                rb += got;
            }
            k += m;
        }
        XT_EQ_INT(rb, ra);
        XT_CHECK_MSG(memcmp(a, b, ra * NCH * sizeof *a) == 0, "split differs, N=%zu seed=%llu", N,
                     (unsigned long long)seed);
        /* in place: out == in gives the same rows */
        memcpy(b, x, sizeof x);
        XT_EQ_INT(run_whole(N, b, NF, b), ra);
        XT_CHECK(memcmp(a, b, ra * NCH * sizeof *a) == 0);
    }
}

static void test_reset_copy(void)
{
    static emgss_real x[NF * NCH], y[NF * NCH], a[NF * NCH], b[NF * NCH];
    fill(x, NF * NCH, 77);
    fill(y, NF * NCH, 78);
    const size_t N = 13;
    const size_t ra = run_whole(N, x, NF, a);
    emgss_real st[NCH], st2[NCH];
    emgss_rms_win w, w2;
    emgss_rms_cfg c = cfg_n(NCH, N);
    XT_REQUIRE(emgss_rms_init(&w, &c, st, NCH) == EMGSS_OK);
    emgss_rms_process(&w, y, 100, b, EMGSS_RMS_ROWS_MAX(100, N));  /* leaves a partial frame */
    XT_CHECK(w.pos != 0);
    emgss_rms_reset(&w);
    XT_EQ_INT(emgss_rms_process(&w, x, NF, b, EMGSS_RMS_ROWS_MAX(NF, N)), ra);
    XT_CHECK(memcmp(a, b, ra * NCH * sizeof *a) == 0);
    /* copy_state: continue from a copied mid-frame state */
    XT_REQUIRE(emgss_rms_init(&w, &c, st, NCH) == EMGSS_OK);
    XT_REQUIRE(emgss_rms_init(&w2, &c, st2, NCH) == EMGSS_OK);
    const size_t r1 = emgss_rms_process(&w, x, 500, b, EMGSS_RMS_ROWS_MAX(500, N));
    emgss_rms_copy_state(&w2, &w);
    const size_t r2 = emgss_rms_process(&w2, x + 500 * NCH, NF - 500, b + r1 * NCH,
                                        EMGSS_RMS_ROWS_MAX(NF - 500, N));
    XT_EQ_INT(r1 + r2, ra);
    XT_CHECK(memcmp(a, b, ra * NCH * sizeof *a) == 0);
}

static void test_canaries(void)
{
    enum { N = 5, NFR = 23, ROWS = NFR / N };
    emgss_real x[NFR * NCH], st[NCH + 8], out[ROWS * NCH + 8];
    fill(x, NFR * NCH, 5);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(st); i++) st[i] = SENT;
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(out); i++) out[i] = SENT;
    emgss_rms_win w;
    emgss_rms_cfg c = cfg_n(NCH, N);
    XT_REQUIRE(emgss_rms_init(&w, &c, st, EMGSS_RMS_STATE_LEN(NCH)) == EMGSS_OK);
    XT_EQ_INT(emgss_rms_rows_for(&w, NFR), ROWS);
    XT_EQ_INT(emgss_rms_process(&w, x, NFR, out, ROWS), ROWS);
    emgss_rms_reset(&w);
    int ok = 1;
    for (size_t i = NCH; i < EMGSS_ARRAY_LEN(st); i++) ok &= st[i] == SENT;
    for (size_t i = ROWS * NCH; i < EMGSS_ARRAY_LEN(out); i++) ok &= out[i] == SENT;
    for (size_t i = 0; i < ROWS * NCH; i++) ok &= out[i] != SENT;
    XT_CHECK(ok);
}

static void test_nonfinite(void)
{
    enum { N = 10, NFR = 60 };
    emgss_real x[NFR * NCH], clean[NFR * NCH], out[NFR * NCH];
    fill(x, NFR * NCH, 9);
    const size_t rows = run_whole(N, x, NFR, clean);
    const emgss_real bad[] = {EMGSS_R(NAN), EMGSS_R(INFINITY), EMGSS_R(-INFINITY)};
    for (size_t b = 0; b < 3; b++) {
        emgss_real y[NFR * NCH];
        memcpy(y, x, sizeof y);
        y[(2 * N + 3) * NCH + 1] = bad[b];  /* frame 2, channel 1 */
        XT_EQ_INT(run_whole(N, y, NFR, out), rows);
        for (size_t k = 0; k < rows; k++)
            for (size_t c = 0; c < NCH; c++) {
                const emgss_real v = out[k * NCH + c];
                if (k == 2 && c == 1) {
                    if (b == 0) XT_CHECK(isnan(v));
                    else XT_CHECK(isinf(v) && v > 0);
                } else {
                    XT_CHECK(v == clean[k * NCH + c]);  /* other channels, later frames clean */
                }
            }
    }
    /* pure form */
    emgss_real f[4] = {1, 2, EMGSS_R(NAN), 3};
    XT_CHECK(isnan(emgss_rms(f, 4)));
    f[2] = EMGSS_R(-INFINITY);
    XT_CHECK(isinf(emgss_rms(f, 4)));
}

static void test_pure(void)
{
    const emgss_real two[2] = {EMGSS_R(3), EMGSS_R(-4)};
    XT_CHECK(emgss_rms(two, 2) == EMGSS_R(5));  /* sqrt((9 + 16)/1) */
    const emgss_real z[3] = {0, 0, 0};
    XT_CHECK(emgss_rms(z, 3) == 0);
    const emgss_real c[4] = {2, 2, 2, 2};     /* |c| sqrt(N/(N-1)) = 2 sqrt(4/3) */
    XT_NEAR(emgss_rms(c, 4), 2.0 * sqrt(4.0 / 3.0), 0.0, 4.0 * (double)EMGSS_REAL_EPS);
}

int main(void)
{
    test_frame_len();
    test_rejection();
    test_split();
    test_reset_copy();
    test_canaries();
    test_nonfinite();
    test_pure();
    return XT_DONE();
}
