/* SPDX-License-Identifier: MIT */
/* fuzz_cfg.c: bytes -> every *_cfg of the library (filter, notch and Butterworth design, RMS,
 * activation, IRL, DWT stream, WC, dynamics, UKF, estimator, simulator). Each init must return
 * an error, or an object whose processing of finite input gives finite output; functions with
 * a status that succeed give finite results; failed UKF steps leave x and P unchanged.
 * The first byte picks the module; the rest fills its cfg (fz_real mixes in-range values with
 * NaN, inf, huge, tiny and raw bit patterns). */
#define FZ_GEN_HEADER ""
#include "emgss/activation.h"
#include "emgss/dynamics.h"
#include "emgss/estimator.h"
#include "emgss/filter.h"
#include "emgss/irl.h"
#include "emgss/rms.h"
#include "emgss/sim.h"
#include "emgss/ukf.h"
#include "emgss/wavelet.h"
#include "fuzz_common.h"
#include "fuzz_est.h"

#define N_IN 96 /* frames of finite input per accepted object */

static emgss_real *fz_alloc_real(size_t n)
{
    emgss_real *p = malloc((n ? n : 1) * sizeof *p);
    FZ_CHECK(p != NULL);
    return p;
}
static void fz_fill(fz_bytes *b, emgss_real *x, size_t n, double amp)
{
    for (size_t i = 0; i < n; i++) x[i] = (emgss_real)fz_sample(b, amp);
}
static void fz_all_finite(const emgss_real *x, size_t n)
{
    for (size_t i = 0; i < n; i++) FZ_CHECK(fz_finite(x[i]));
}
/* a length that is usually exactly right, sometimes one short or zero */
static size_t fz_len(fz_bytes *b, size_t need)
{
    uint8_t s = fz_u8(b);
    if (s < 240) return need;
    if (s < 250) return need ? need - 1 : 0;
    return 0;
}

/* ---- SOS cascade: arbitrary coefficients ---- */
static void fz_sos(fz_bytes *b)
{
    emgss_real coef[EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC + 2)];
    uint16_t n_sec = (uint16_t)(fz_u8(b) % (EMGSS_SOS_MAX_SEC + 2));
    uint16_t n_ch = (uint16_t)(fz_u8(b) % 5);
    for (size_t k = 0; k < EMGSS_SOS_MAX_SEC + 2; k++) {
        for (size_t i = 0; i < 6; i++) coef[6 * k + i] = (emgss_real)fz_real(b, -2.0, 2.0);
        if (fz_u8(b) < 240) coef[6 * k + 3] = 1; /* usually a0 == 1 */
    }
    emgss_sos_cfg cfg = {fz_u8(b) == 255 ? NULL : coef, n_sec, n_ch};
    size_t need = EMGSS_SOS_STATE_LEN(n_sec, n_ch), sl = fz_len(b, need);
    emgss_real *st = fz_alloc_real(sl);
    emgss_sos f;
    emgss_status s = emgss_sos_init(&f, &cfg, st, sl);
    if (s == EMGSS_OK) {
        emgss_real *x = fz_alloc_real(N_IN * n_ch);
        fz_fill(b, x, N_IN * n_ch, 10.0);
        emgss_sos_process(&f, x, x, N_IN);
        /* stable and finite coefficients; with |c| up to 1e300 (accepted: finite) b x itself
         * overflows, as any multiplication would, so finiteness is checked for |c| <= 1e6 */
        int huge = 0;
        for (size_t i = 0; i < EMGSS_SOS_COEF_LEN(n_sec); i++) huge |= fabs((double)coef[i]) > 1e6;
        if (!huge) fz_all_finite(x, N_IN * n_ch);
        emgss_sos_reset(&f);
        fz_all_finite(st, need);
        free(x);
    } else {
        FZ_CHECK(s == EMGSS_EINVAL || s == EMGSS_ESIZE || s == EMGSS_EUNSTABLE);
    }
    free(st);
}

/* ---- Butterworth and notch design: a design that succeeds gives a stable, finite filter ---- */
static void fz_design(fz_bytes *b)
{
    unsigned order = fz_u8(b) % 12;
    emgss_band band = (emgss_band)(fz_u8(b) % 5);
    double fs = fz_real(b, 1.0, 20000.0);
    double f1 = fz_real(b, 0.0, fs / 2), f2 = fz_real(b, 0.0, fs / 2);
    double sos[EMGSS_SOS_COEF_LEN(16)];
    emgss_real coef[EMGSS_SOS_COEF_LEN(16)];
    uint16_t n_sec = 0;
    size_t cl = fz_u8(b) < 240 ? EMGSS_SOS_COEF_LEN(16) : (size_t)(fz_u8(b) % 48);
    emgss_status s = emgss_butter_design_f64(order, band, f1, f2, fs, sos, cl, &n_sec);
    if (s == EMGSS_OK) {
        FZ_CHECK(n_sec >= 1 && n_sec <= EMGSS_SOS_MAX_SEC);
        for (size_t i = 0; i < EMGSS_SOS_COEF_LEN(n_sec); i++) FZ_CHECK(isfinite(sos[i]));
        FZ_CHECK(emgss_sos_max_pole_radius(sos, n_sec) < 1.0);
    }
    s = emgss_butter_design(order, band, f1, f2, fs, coef, cl, &n_sec);
    if (s == EMGSS_OK) {
        /* the float rounding of a pole very near 1 may make it unstable: then init says so */
        emgss_real st[EMGSS_SOS_STATE_LEN(EMGSS_SOS_MAX_SEC, 2)];
        emgss_sos f;
        emgss_sos_cfg c = {coef, n_sec, 2};
        emgss_status si = emgss_sos_init(&f, &c, st, EMGSS_ARRAY_LEN(st));
        FZ_CHECK(si == EMGSS_OK || si == EMGSS_EUNSTABLE);
        if (si == EMGSS_OK) {
            emgss_real x[2 * N_IN];
            fz_fill(b, x, 2 * N_IN, 10.0);
            emgss_sos_process(&f, x, x, N_IN);
            fz_all_finite(x, 2 * N_IN);
        }
    } else {
        FZ_CHECK(s == EMGSS_EINVAL || s == EMGSS_ESIZE || s == EMGSS_EUNSTABLE);
    }
    double f0 = fz_real(b, 0.0, fs / 2), q = fz_real(b, 0.0, 100.0);
    s = emgss_notch_design(f0, q, fs, coef, fz_u8(b) < 240 ? 6 : 5);
    if (s == EMGSS_OK) {
        emgss_real st[2];
        emgss_sos f;
        emgss_sos_cfg c = {coef, 1, 1};
        emgss_status si = emgss_sos_init(&f, &c, st, 2);
        FZ_CHECK(si == EMGSS_OK || si == EMGSS_EUNSTABLE);
        if (si == EMGSS_OK) {
            emgss_real x[N_IN];
            fz_fill(b, x, N_IN, 10.0);
            emgss_sos_process(&f, x, x, N_IN);
            fz_all_finite(x, N_IN);
        }
    }
}

/* ---- RMS ---- */
static void fz_rms(fz_bytes *b)
{
    emgss_rms_cfg c;
    emgss_rms_cfg_default(&c);
    c.n_ch = (uint16_t)(fz_u8(b) % 5);
    uint8_t mode = fz_u8(b);
    c.frame_len = (mode & 1) ? (size_t)(fz_u16(b) % 70) : (mode & 2) ? (size_t)fz_u64(b) : 0;
    c.fs_hz = fz_real(b, 0.0, 5000.0);
    c.frame_s = fz_real(b, 0.0, 0.05);
    size_t fl = 0;
    emgss_status s0 = emgss_rms_frame_len_of(&c, &fl);
    size_t sl = fz_len(b, EMGSS_RMS_STATE_LEN(c.n_ch));
    emgss_real *st = fz_alloc_real(sl);
    emgss_rms_win w;
    emgss_status s = emgss_rms_init(&w, &c, st, sl);
    if (s == EMGSS_OK) {
        FZ_CHECK(s0 == EMGSS_OK && w.frame_len == fl && fl >= 2);
        size_t n = N_IN * 4;
        emgss_real *x = fz_alloc_real(n * c.n_ch);
        fz_fill(b, x, n * c.n_ch, 100.0);
        size_t cap = emgss_rms_rows_for(&w, n);
        emgss_real *y = fz_alloc_real(cap * c.n_ch);
        size_t got = emgss_rms_process(&w, x, n, y, cap);
        FZ_CHECK(got <= cap);
        fz_all_finite(y, got * c.n_ch);
        for (size_t i = 0; i < got * c.n_ch; i++) FZ_CHECK(y[i] >= 0);
        free(x);
        free(y);
    } else {
        FZ_CHECK(s == EMGSS_EINVAL || s == EMGSS_ESIZE);
    }
    free(st);
}

/* ---- activation dynamics ---- */
static void fz_act(fz_bytes *b)
{
    emgss_act_cfg c;
    emgss_act_cfg_default(&c);
    c.n_ch = (uint16_t)(fz_u8(b) % 5);
    emgss_real ref[4];
    for (size_t i = 0; i < 4; i++) ref[i] = (emgss_real)fz_real(b, 0.0, 5.0);
    c.ref = (fz_u8(b) & 1) ? ref : NULL;
    c.g1 = fz_real(b, -1.0, 1.0);
    c.g2 = fz_real(b, -1.0, 1.0);
    uint8_t dm = fz_u8(b);
    c.delay_samples = dm < 200 ? (uint32_t)(dm % 8) : fz_u32(b) % (EMGSS_ACT_MAX_DELAY + 10);
    c.shape = fz_real(b, -3.0, 0.0);
    size_t need = EMGSS_ACT_STATE_LEN(c.n_ch, c.delay_samples), sl = fz_len(b, need);
    emgss_real *st = fz_alloc_real(sl);
    emgss_act a;
    emgss_status s = emgss_act_init(&a, &c, st, sl);
    if (s == EMGSS_OK) {
        emgss_real *x = fz_alloc_real(N_IN * c.n_ch), *u = fz_alloc_real(N_IN * c.n_ch);
        fz_fill(b, x, N_IN * c.n_ch, 3.0);
        emgss_act_process(&a, x, x, u, N_IN);
        /* e = |x| / ref: a reference below 1e-12 (accepted: "finite > 0") makes e, and then
         * the recursion u, overflow for ordinary input, as any division would; the finiteness
         * property is checked for references >= 1e-12 */
        int tiny = 0;
        for (size_t i = 0; c.ref && i < c.n_ch; i++) tiny |= (double)ref[i] < 1e-12;
        if (tiny) {
            free(x);
            free(u);
            free(st);
            return;
        }
        fz_all_finite(u, N_IN * c.n_ch);
        /* eq. 1 is finite for any finite u (the exponent is clamped), except in the series
         * branch (|A| < EMGSS_ACT_SERIES_A) beyond the documented |u| < 1e15 */
        for (size_t i = 0; i < N_IN * c.n_ch; i++)
            if (fabs(c.shape) >= (double)EMGSS_ACT_SERIES_A || fabs((double)u[i]) < 1e15) {
                if (!fz_finite(x[i]))
                    fprintf(stderr, "act: A %.17g u %.17g a %g\n", c.shape, (double)u[i], (double)x[i]);
                FZ_CHECK(fz_finite(x[i]));
            }
        free(x);
        free(u);
    } else {
        FZ_CHECK(s == EMGSS_EINVAL || s == EMGSS_ESIZE);
    }
    free(st);
}

/* ---- IRL ---- */
static void fz_irl(fz_bytes *b)
{
    double lam[3 * (EMGSS_IRL_MAX_FEAT + 1)];
    emgss_irl_cfg c;
    c.n_feat = fz_u8(b) % (EMGSS_IRL_MAX_FEAT + 2);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(lam); i++) lam[i] = fz_real(b, -2.0, 2.0);
    c.lambda = fz_u8(b) == 255 ? NULL : lam;
    c.load_kg = fz_real(b, 0.0, 30.0);
    emgss_irl irl;
    emgss_status s = emgss_irl_init(&irl, &c);
    if (s == EMGSS_OK) {
        for (size_t i = 0; i < c.n_feat; i++) FZ_CHECK(fz_finite(irl.psi[i]) && irl.psi[i] > 0);
        emgss_real *x = fz_alloc_real(8 * c.n_feat);
        fz_fill(b, x, 8 * c.n_feat, 10.0);
        emgss_irl_process(&irl, x, x, 8);
        /* eq. 23 is x / psi: finite whenever |x| / psi is representable (init refuses psi <= 0,
         * and psi < FLT_MIN in the float build; a double psi of 1e-300 is accepted, and then
         * 10 / psi overflows, as any division would) */
        for (size_t k = 0; k < 8; k++)
            for (size_t i = 0; i < c.n_feat; i++)
                if ((double)irl.psi[i] > 1e-280) FZ_CHECK(fz_finite(x[k * c.n_feat + i]));
        free(x);
    } else {
        FZ_CHECK(s == EMGSS_EINVAL || s == EMGSS_ENUMERIC);
    }
}

/* ---- streaming DWT and the WC feature ---- */
static const emgss_wavelet *fz_wavelet(fz_bytes *b)
{
    uint8_t id = fz_u8(b) % (EMGSS_WAVELET_COUNT + 2);
    return id >= EMGSS_WAVELET_COUNT ? NULL : emgss_wavelet_get((emgss_wavelet_id)id);
}
static void fz_dwt(fz_bytes *b)
{
    emgss_dwt_stream_cfg c = {fz_wavelet(b), (uint16_t)(fz_u8(b) % 4), (uint8_t)(fz_u8(b) % 20)};
    size_t F = c.wavelet ? c.wavelet->filter_len : 6;
    size_t sl = fz_len(b, EMGSS_DWT_STREAM_STATE_LEN(F, c.levels, c.n_ch));
    emgss_real *st = fz_alloc_real(sl);
    emgss_dwt_stream s;
    emgss_status r = emgss_dwt_stream_init(&s, &c, st, sl);
    if (r == EMGSS_OK) {
        size_t n = 4 * N_IN, cap = EMGSS_DWT_STREAM_MAX_ROWS(n, c.levels);
        emgss_real *x = fz_alloc_real(n * c.n_ch), *y = fz_alloc_real(cap * c.n_ch);
        fz_fill(b, x, n * c.n_ch, 10.0);
        size_t got = emgss_dwt_stream_process(&s, x, n, y, cap);
        FZ_CHECK(got <= cap);
        fz_all_finite(y, got * c.n_ch);
        free(x);
        free(y);
    } else {
        FZ_CHECK(r == EMGSS_EINVAL || r == EMGSS_ESIZE);
    }
    free(st);
}
static void fz_wc(fz_bytes *b)
{
    emgss_wc_cfg c;
    emgss_wc_cfg_default(&c, (uint16_t)(fz_u8(b) % 4), (uint32_t)(fz_u16(b) % 300));
    c.window_len = (fz_u8(b) & 1) ? (uint32_t)(fz_u16(b) % 1100) : 0;
    c.wavelet = fz_wavelet(b);
    c.levels = (uint8_t)(fz_u8(b) % 36);
    c.mode = (emgss_dwt_mode)(fz_u8(b) % (EMGSS_DWT_MODE_COUNT + 1));
    c.emit_max = (uint8_t)(fz_u8(b) % 3);
    size_t W = c.window_len ? c.window_len : c.frame_len;
    size_t bl = fz_len(b, EMGSS_WC_BUF_LEN(c.n_ch, W));
    emgss_real *buf = fz_alloc_real(bl);
    emgss_wc w;
    emgss_status r = emgss_wc_init(&w, &c, buf, bl);
    if (r == EMGSS_OK) {
        size_t n = 2 * (c.frame_len + W) + 7;
        size_t cap = EMGSS_WC_MAX_ROWS(n, c.frame_len), rl = EMGSS_WC_ROW_LEN(c.n_ch, c.emit_max);
        emgss_real *x = fz_alloc_real(n * c.n_ch), *y = fz_alloc_real(cap * rl);
        fz_fill(b, x, n * c.n_ch, 10.0);
        size_t got = emgss_wc_process(&w, x, n, y, cap);
        FZ_CHECK(got <= cap);
        fz_all_finite(y, got * rl);
        for (size_t i = 0; i < got * rl; i++) FZ_CHECK(y[i] >= 0);
        free(x);
        free(y);
    } else {
        FZ_CHECK(r == EMGSS_EINVAL || r == EMGSS_ESIZE);
    }
    free(buf);
}

/* ---- joint dynamics ---- */
static void fz_dyn_arrays(fz_bytes *b, emgss_dyn_joint *jt, emgss_dyn_pair *pr, emgss_dyn_channel *ch,
                          unsigned nj, unsigned np, unsigned nc)
{
    for (unsigned j = 0; j < nj; j++) {
        jt[j].s5 = (emgss_real)fz_real(b, -20.0, 20.0);
        jt[j].damping_per_s = (emgss_real)fz_real(b, 0.0, 5.0);
    }
    for (unsigned k = 0; k < np; k++) {
        emgss_dyn_pair *p = &pr[k];
        memset(p, 0, sizeof *p);
        uint8_t sel = fz_u8(b);
        p->muscle = (uint8_t)(sel < 200 ? k : fz_u8(b) % 20);
        p->joint = (uint8_t)(fz_u8(b) % (nj + 1));
        p->s0 = (emgss_real)fz_real(b, -50.0, 50.0);
        p->s1 = (emgss_real)fz_real(b, -50.0, 50.0);
        p->s2 = (emgss_real)fz_real(b, -50.0, 50.0);
        p->s3 = (emgss_real)fz_real(b, -5.0, 5.0);
        p->s4 = (emgss_real)fz_real(b, -5.0, 5.0);
        p->coupled = (uint8_t)(fz_u8(b) % 3 == 1);
        if (p->coupled) {
            p->other_joint = (uint8_t)(fz_u8(b) % (nj + 1));
            p->sx1 = (emgss_real)fz_real(b, -10.0, 10.0);
            p->sx2 = (emgss_real)fz_real(b, -10.0, 10.0);
            p->sx3 = (emgss_real)fz_real(b, -10.0, 10.0);
            p->s4x = (emgss_real)fz_real(b, -5.0, 5.0);
        }
    }
    for (unsigned c = 0; c < nc; c++) {
        emgss_dyn_channel *d = &ch[c];
        memset(d, 0, sizeof *d);
        d->n_joints = (uint8_t)(1 + fz_u8(b) % 3 / 2);
        d->joint[0] = (uint8_t)(fz_u8(b) % (nj + 1));
        d->joint[1] = (uint8_t)(fz_u8(b) % (nj + 1));
        d->n_feat = (uint8_t)(fz_u8(b) % 4);
        for (unsigned f = 0; f < EMGSS_DYN_MAX_FEAT; f++)
            for (unsigned i = 0; i < EMGSS_DYN_CH_NCOEF; i++) d->c[f][i] = (emgss_real)fz_real(b, -2.0, 2.0);
    }
}
static void fz_dyn(fz_bytes *b)
{
    emgss_dyn_joint jt[EMGSS_DYN_MAX_JOINTS + 1];
    emgss_dyn_pair pr[EMGSS_DYN_MAX_PAIRS + 1];
    emgss_dyn_channel ch[EMGSS_DYN_MAX_CHANNELS + 1];
    emgss_dyn_cfg c;
    memset(&c, 0, sizeof c);
    c.n_joints = (uint8_t)(fz_u8(b) % (EMGSS_DYN_MAX_JOINTS + 2));
    c.n_muscles = (uint8_t)(fz_u8(b) % (EMGSS_DYN_MAX_MUSCLES + 2));
    c.n_pairs = (uint8_t)(fz_u8(b) % (EMGSS_DYN_MAX_PAIRS + 2));
    c.n_channels = (uint8_t)(fz_u8(b) % (EMGSS_DYN_MAX_CHANNELS + 2));
    c.integrator = (emgss_dyn_integrator)(fz_u8(b) % 3);
    fz_dyn_arrays(b, jt, pr, ch, c.n_joints, c.n_pairs, c.n_channels);
    uint8_t nulls = fz_u8(b);
    c.joints = (nulls & 0xF0) == 0xF0 ? NULL : jt;
    c.pairs = (nulls & 0x0F) == 0x0F ? NULL : pr;
    c.channels = (nulls == 0x77) ? NULL : ch;
    static emgss_dyn_model m;
    emgss_status s = emgss_dyn_init(&m, &c);
    if (s != EMGSS_OK) {
        FZ_CHECK(s == EMGSS_EINVAL || s == EMGSS_ENUMERIC);
        return;
    }
    const size_t n = emgss_dyn_state_len(&m), nu = emgss_dyn_input_len(&m), nm = emgss_dyn_meas_len(&m);
    FZ_CHECK(n == 3u * c.n_joints && n <= EMGSS_DYN_MAX_STATE && nm <= EMGSS_DYN_MAX_MEAS);
    emgss_real x[EMGSS_DYN_MAX_STATE], xn[EMGSS_DYN_MAX_STATE], u[EMGSS_DYN_MAX_MUSCLES + 1],
        z[EMGSS_DYN_MAX_MEAS + 1];
    for (int it = 0; it < 8; it++) {
        fz_fill(b, x, n, 3.0);
        for (size_t i = 0; i < nu; i++) u[i] = (emgss_real)(0.5 + fz_sample(b, 0.5));
        emgss_real dt = (emgss_real)(0.001 + 0.01 * (double)(it % 3));
        if (emgss_dyn_f(&m, x, u, dt, xn) == EMGSS_OK) fz_all_finite(xn, n);
        if (nm && emgss_dyn_h(&m, x, z) == EMGSS_OK) fz_all_finite(z, nm);
    }
}

/* ---- UKF on a linear model whose matrices come from the bytes ---- */
typedef struct fz_lin {
    size_t n, m;
    emgss_real A[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N];
    emgss_real H[EMGSS_UKF_MAX_M * EMGSS_UKF_MAX_N];
    int fail_f, fail_h;
} fz_lin;
static emgss_status lin_f(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt_s, emgss_real *xn)
{
    const fz_lin *L = user;
    (void)u;
    (void)dt_s;
    if (L->fail_f) return EMGSS_EMODEL;
    for (size_t i = 0; i < L->n; i++) {
        emgss_real s = 0;
        for (size_t j = 0; j < L->n; j++) s += L->A[i * L->n + j] * x[j];
        xn[i] = s;
    }
    return EMGSS_OK;
}
static emgss_status lin_h(void *user, const emgss_real *x, emgss_real *z)
{
    const fz_lin *L = user;
    if (L->fail_h) return EMGSS_EMODEL;
    for (size_t i = 0; i < L->m; i++) {
        emgss_real s = 0;
        for (size_t j = 0; j < L->n; j++) s += L->H[i * L->n + j] * x[j];
        z[i] = s;
    }
    return EMGSS_OK;
}
static void fz_ukf_state_ok(const emgss_ukf *k)
{
    for (size_t i = 0; i < k->n; i++) FZ_CHECK(fz_finite(k->x[i]));
    for (size_t i = 0; i < k->n; i++)
        for (size_t j = 0; j < k->n; j++) {
            FZ_CHECK(fz_finite(k->P[i * k->n + j]));
            FZ_CHECK(k->P[i * k->n + j] == k->P[j * k->n + i]); /* exactly symmetric */
        }
}
static void fz_ukf(fz_bytes *b)
{
    static fz_lin L;
    static emgss_ukf k, save;
    emgss_ukf_cfg c;
    emgss_ukf_cfg_default(&c);
    c.n = fz_u8(b) % (EMGSS_UKF_MAX_N + 2);
    c.m = fz_u8(b) % (EMGSS_UKF_MAX_M + 2);
    c.alpha = (emgss_real)fz_real(b, 0.0, 2.0);
    c.beta = (emgss_real)fz_real(b, -1.0, 4.0);
    c.kappa = (emgss_real)fz_real(b, -3.0, 3.0);
    c.sigma_mode = (emgss_ukf_sigma_mode)(fz_u8(b) % 3);
    uint8_t nulls = fz_u8(b);
    c.f = nulls == 251 ? NULL : lin_f;
    c.h = nulls == 252 ? NULL : lin_h;
    c.user = &L;
    L.n = c.n;
    L.m = c.m;
    const size_t n = c.n <= EMGSS_UKF_MAX_N ? c.n : EMGSS_UKF_MAX_N, m = c.m <= EMGSS_UKF_MAX_M ? c.m : EMGSS_UKF_MAX_M;
    for (size_t i = 0; i < n * n; i++) L.A[i] = (emgss_real)fz_real(b, -0.6, 0.6);
    for (size_t i = 0; i < m * n; i++) L.H[i] = (emgss_real)fz_real(b, -1.0, 1.0);
    emgss_real x0[EMGSS_UKF_MAX_N], P0[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N] = {0};
    emgss_real Q[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N] = {0}, R[EMGSS_UKF_MAX_M * EMGSS_UKF_MAX_M] = {0};
    fz_fill(b, x0, n, 2.0);
    for (size_t i = 0; i < n; i++) {
        P0[i * n + i] = (emgss_real)fz_real(b, 0.0, 2.0);
        Q[i * n + i] = (emgss_real)fz_real(b, 0.0, 0.1);
    }
    for (size_t i = 0; i < m; i++) R[i * m + i] = (emgss_real)fz_real(b, 0.0, 0.5);
    if (n > 1) P0[n] = (emgss_real)fz_real(b, -0.5, 0.5); /* an off-diagonal (lower) entry */
    emgss_status s = emgss_ukf_init(&k, &c, x0, P0);
    if (s != EMGSS_OK) {
        FZ_CHECK(s == EMGSS_EINVAL || s == EMGSS_ENUMERIC);
        return;
    }
    fz_ukf_state_ok(&k);
    emgss_real z[EMGSS_UKF_MAX_M];
    uint8_t present[EMGSS_UKF_MAX_M];
    for (int it = 0; it < 12; it++) {
        L.fail_f = fz_u8(b) == 250;
        L.fail_h = fz_u8(b) == 250;
        save = k;
        s = emgss_ukf_predict(&k, NULL, Q, (emgss_real)0.01);
        if (s != EMGSS_OK) {
            FZ_CHECK(s == EMGSS_ENUMERIC || s == EMGSS_EMODEL);
            FZ_CHECK(memcmp(k.x, save.x, sizeof k.x) == 0 && memcmp(k.P, save.P, sizeof k.P) == 0);
        }
        fz_ukf_state_ok(&k);
        for (size_t i = 0; i < m; i++) {
            z[i] = (emgss_real)fz_sample(b, 5.0);
            present[i] = (uint8_t)(fz_u8(b) > 40);
        }
        save = k;
        uint8_t how = fz_u8(b);
        if (how & 1)
            s = emgss_ukf_update(&k, z, R);
        else
            s = emgss_ukf_update_masked(&k, z, R, (how & 2) ? EMGSS_UKF_R_DIAG : EMGSS_UKF_R_FULL, present);
        if (s != EMGSS_OK) {
            FZ_CHECK(s == EMGSS_ENUMERIC || s == EMGSS_EMODEL);
            FZ_CHECK(memcmp(k.x, save.x, sizeof k.x) == 0 && memcmp(k.P, save.P, sizeof k.P) == 0);
        } else {
            FZ_CHECK(fz_finite(k.nis) && k.nis >= 0);
        }
        fz_ukf_state_ok(&k);
    }
}

/* ---- estimator: a default cfg of a fuzzed shape, then fuzzed patches of its fields ---- */
enum { K_INT, K_DBL, K_REAL };
typedef struct fz_field {
    size_t off, size;
    int kind;
    double lo, hi;
} fz_field;
#define FLD(f, k, lo, hi) {offsetof(emgss_est_cfg, f), sizeof(((emgss_est_cfg *)0)->f), k, lo, hi}
static const fz_field est_fields[] = {
    FLD(version, K_INT, 0, 2), FLD(input, K_INT, 0, 3), FLD(fs_hz, K_DBL, 400, 4100),
    FLD(frame_s, K_DBL, 0.0005, 0.11), FLD(n_ch, K_INT, 0, 17), FLD(bp_order, K_INT, 0, 9),
    FLD(bp_lo_hz, K_DBL, 0, 600), FLD(bp_hi_hz, K_DBL, 0, 2100), FLD(notch_hz, K_DBL, 0, 2100),
    FLD(notch_q, K_DBL, 0, 100), FLD(wc_window, K_INT, 0, 900), FLD(n_feat, K_INT, 0, 3),
    FLD(irl_enabled, K_INT, 0, 2), FLD(load_kg, K_DBL, -1, 30), FLD(act_g1, K_DBL, -1.1, 1.1),
    FLD(act_g2, K_DBL, -1.1, 1.1), FLD(act_delay_frames, K_INT, 0, 40), FLD(act_shape, K_DBL, -3.5, 0.5),
    FLD(n_joints, K_INT, 0, 5), FLD(n_pairs, K_INT, 0, 33), FLD(integrator, K_INT, 0, 2),
    FLD(ukf_alpha, K_DBL, 0, 2), FLD(ukf_beta, K_DBL, -1, 4), FLD(ukf_kappa, K_DBL, -13, 3),
    FLD(sigma_mode, K_INT, 0, 2), FLD(ridge.n_lags, K_INT, 0, 6), FLD(ridge.lag_step, K_INT, 0, 5),
    FLD(flat_rms, K_REAL, 0, 0.1), FLD(sat_abs, K_REAL, 0, 5), FLD(fault_hold_frames, K_INT, 0, 60),
    FLD(open_loop, K_INT, 0, 2),
};
typedef struct fz_arr {
    size_t off, count, esize;
    int kind;
    double lo, hi;
} fz_arr;
#define ARR(f, k, lo, hi) \
    {offsetof(emgss_est_cfg, f), sizeof(((emgss_est_cfg *)0)->f) / sizeof(((emgss_est_cfg *)0)->f[0]), \
     sizeof(((emgss_est_cfg *)0)->f[0]), k, lo, hi}
#define ARR2(f, k, lo, hi) \
    {offsetof(emgss_est_cfg, f), sizeof(((emgss_est_cfg *)0)->f) / sizeof(emgss_real), sizeof(emgss_real), k, lo, hi}
static const fz_arr est_arrays[] = {
    ARR2(feat_ref, K_REAL, 0, 3), ARR2(act_rest, K_REAL, -0.5, 1.5), ARR(Q, K_REAL, -0.1, 1),
    ARR(R, K_REAL, -0.1, 1), ARR(x0, K_REAL, -4, 4), ARR(P0, K_REAL, -0.2, 2), ARR2(ridge.w, K_REAL, -3, 3),
    ARR(ridge.var_rad2, K_REAL, -0.1, 1), ARR(theta_min_rad, K_REAL, -4, 1), ARR(theta_max_rad, K_REAL, -1, 4),
    {offsetof(emgss_est_cfg, irl_lambda), EMGSS_EST_MAX_CH * EMGSS_EST_NF * 3, sizeof(double), K_DBL, -2, 2},
};
static void fz_put(void *p, size_t size, int kind, double v, uint64_t iv)
{
    if (kind == K_DBL) {
        memcpy(p, &v, sizeof v);
    } else if (kind == K_REAL) {
        emgss_real r = (emgss_real)v;
        memcpy(p, &r, sizeof r);
    } else if (size == 1) {
        uint8_t u = (uint8_t)iv;
        memcpy(p, &u, 1);
    } else if (size == 2) {
        uint16_t u = (uint16_t)iv;
        memcpy(p, &u, 2);
    } else if (size == 4) {
        uint32_t u = (uint32_t)iv;
        memcpy(p, &u, 4);
    } else {
        memcpy(p, &iv, size < 8 ? size : 8);
    }
}
static void fz_est_patch(fz_bytes *b, emgss_est_cfg *c)
{
    unsigned char *base = (unsigned char *)c;
    uint8_t mode = fz_u8(b) % 6;
    if (mode <= 1) { /* a scalar field */
        const fz_field *f = &est_fields[fz_u8(b) % EMGSS_ARRAY_LEN(est_fields)];
        if (f->kind == K_INT) { /* usually a small value around the valid range, sometimes any */
            uint64_t iv = fz_u8(b) < 230 ? (uint64_t)fz_u8(b) % (uint64_t)(f->hi + 1) : fz_u64(b);
            fz_put(base + f->off, f->size, f->kind, 0, iv);
        } else {
            fz_put(base + f->off, f->size, f->kind, fz_real(b, f->lo, f->hi), 0);
        }
    } else if (mode == 2) { /* an array element */
        const fz_arr *a = &est_arrays[fz_u8(b) % EMGSS_ARRAY_LEN(est_arrays)];
        size_t i = fz_u16(b) % a->count;
        fz_put(base + a->off + i * a->esize, a->esize, a->kind, fz_real(b, a->lo, a->hi), 0);
    } else if (mode == 3) { /* a muscle-joint pair */
        emgss_dyn_pair *p = &c->pairs[fz_u8(b) % EMGSS_EST_MAX_PAIRS];
        uint8_t w = fz_u8(b) % 13;
        emgss_real v = (emgss_real)fz_real(b, -50, 50);
        switch (w) {
        case 0: p->muscle = (uint8_t)(fz_u8(b) % 18); break;
        case 1: p->joint = (uint8_t)(fz_u8(b) % 5); break;
        case 2: p->coupled = (uint8_t)(fz_u8(b) % 3); break;
        case 3: p->other_joint = (uint8_t)(fz_u8(b) % 5); break;
        case 4: p->s0 = v; break;
        case 5: p->s1 = v; break;
        case 6: p->s2 = v; break;
        case 7: p->s3 = v; break;
        case 8: p->s4 = v / 10; break;
        case 9: p->sx1 = v; break;
        case 10: p->sx2 = v; break;
        case 11: p->sx3 = v; break;
        default: p->s4x = v / 10; break;
        }
    } else if (mode == 4) { /* a joint or a channel's measurement model */
        if (fz_u8(b) & 1) {
            emgss_dyn_joint *j = &c->joints[fz_u8(b) % EMGSS_EST_MAX_JOINTS];
            if (fz_u8(b) & 1)
                j->s5 = (emgss_real)fz_real(b, -30, 30);
            else
                j->damping_per_s = (emgss_real)fz_real(b, -1, 10);
        } else {
            emgss_dyn_channel *d = &c->channels[fz_u8(b) % EMGSS_EST_MAX_CH];
            uint8_t w = fz_u8(b) % 5;
            if (w == 0) d->n_joints = (uint8_t)(fz_u8(b) % 4);
            else if (w == 1) d->joint[fz_u8(b) & 1] = (uint8_t)(fz_u8(b) % 5);
            else if (w == 2) d->n_feat = (uint8_t)(fz_u8(b) % 4);
            else d->c[fz_u8(b) & 1][fz_u8(b) % EMGSS_DYN_CH_NCOEF] = (emgss_real)fz_real(b, -3, 3);
        }
    } else { /* a raw byte anywhere */
        size_t off = fz_u16(b) % sizeof *c;
        base[off] = fz_u8(b);
    }
}
static void fz_est(fz_bytes *b)
{
    static emgss_est_cfg c;
    uint16_t n_ch = (uint16_t)(1 + fz_u8(b) % EMGSS_EST_MAX_CH);
    uint8_t nj = (uint8_t)(1 + fz_u8(b) % EMGSS_EST_MAX_JOINTS);
    static const double rates[] = {500, 1000, 1200, 2000, 4000, 800};
    emgss_est_cfg_default(&c, n_ch, nj, rates[fz_u8(b) % EMGSS_ARRAY_LEN(rates)]);
    /* give the default model some life: muscles that pull, gravity, a damped joint */
    for (unsigned k = 0; k < c.n_pairs; k++) c.pairs[k].s0 = (emgss_real)((k & 1) ? -20.0 : 20.0);
    for (unsigned j = 0; j < nj; j++) {
        c.joints[j].s5 = EMGSS_R(5.0);
        c.joints[j].damping_per_s = EMGSS_R(1.0);
    }
    unsigned n_patch = fz_u8(b) % 24;
    for (unsigned i = 0; i < n_patch; i++) fz_est_patch(b, &c);
    double amp = (fz_u8(b) & 1) ? 1.0 : 1e6; /* sometimes a huge (still finite) input */
    (void)fz_run_est(&c, b, 3, amp);
}

/* ---- simulator (emgss_offline) ---- */
static void fz_sim(fz_bytes *b)
{
    emgss_sim_cfg c;
    emgss_sim_cfg_default(&c, (emgss_sim_motion)(fz_u8(b) % 5));
    double *f[] = {&c.duration_s, &c.fs_hz, &c.frame_s, &c.mocap_fs_hz, &c.load_kg, &c.cycle_s,
                   &c.knee_lo_deg, &c.knee_hi_deg, &c.ankle_lo_deg, &c.ankle_hi_deg, &c.cocontraction,
                   &c.emg_gain_mv, &c.noise_floor_mv, &c.mains_hz, &c.mains_mv, &c.artefact_mv,
                   &c.mocap_noise_deg, &c.act_g1, &c.act_g2, &c.act_shape};
    unsigned n_patch = fz_u8(b) % 6;
    for (unsigned i = 0; i < n_patch; i++) {
        double *p = f[fz_u8(b) % EMGSS_ARRAY_LEN(f)];
        *p = fz_real(b, -2.0 * fabs(*p) - 1, 2.0 * fabs(*p) + 1);
    }
    if (fz_u8(b) > 200) c.act_delay = fz_u8(b);
    c.seed = fz_u64(b);
    static emgss_sim sim;
    if (emgss_sim_init(&sim, &c) != EMGSS_OK) return;
    const emgss_sim_layout *L = &sim.lay;
    if (L->frame_len > 4000) return; /* keep each run short */
    size_t nf = 3, ns = nf * L->frame_len;
    double *emg = malloc(ns * L->n_ch * sizeof *emg), *ang = malloc(ns * L->n_joints * sizeof *ang);
    double *act = malloc(nf * L->n_ch * sizeof *act), *exc = malloc(nf * L->n_ch * sizeof *exc);
    size_t mcap = ns + 2;
    double *mo = malloc(mcap * L->n_joints * sizeof *mo);
    FZ_CHECK(emg && ang && act && exc && mo);
    emgss_sim_out o = {emg, ang, mo, act, exc};
    size_t n_mocap = 0;
    emgss_sim_generate(&sim, nf, &o, &n_mocap, NULL);
    for (size_t i = 0; i < ns * L->n_ch; i++) FZ_CHECK(isfinite(emg[i]));
    for (size_t i = 0; i < ns * L->n_joints; i++) FZ_CHECK(isfinite(ang[i]));
    /* excitations are clipped to [0, 1] (sim.h); the reported activations are the forward
     * dynamics of them, not promised to stay in [0, 1] (1 + 2^-52 was seen with g1 = -0.6,
     * g2 = 0.73), so they are only checked finite */
    for (size_t i = 0; i < nf * L->n_ch; i++) FZ_CHECK(isfinite(act[i]) && exc[i] >= 0 && exc[i] <= 1);
    free(emg);
    free(ang);
    free(act);
    free(exc);
    free(mo);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz_bytes b = {data, size};
    switch (fz_u8(&b) % 11) {
    case 0: fz_sos(&b); break;
    case 1: fz_design(&b); break;
    case 2: fz_rms(&b); break;
    case 3: fz_act(&b); break;
    case 4: fz_irl(&b); break;
    case 5: fz_dwt(&b); break;
    case 6: fz_wc(&b); break;
    case 7: fz_dyn(&b); break;
    case 8: fz_ukf(&b); break;
    case 9: fz_est(&b); break;
    default: fz_sim(&b); break;
    }
    return 0;
}
