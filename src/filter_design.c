/* SPDX-License-Identifier: MIT */
/* filter_design.c: Butterworth and notch design into SOS (scipy's algorithm, in double),
 * sosfilt_zi, frequency response, offline sosfilt / sosfiltfilt in double. */
#include "emgss/filter.h"

#include <math.h>

#include "internal/check.h"

/* This file computes in double on purpose (design and offline filtering), in both builds.
 *
 * The Butterworth design is a literal port of scipy 1.10's butter -> buttap -> lp2*_zpk ->
 * bilinear_zpk -> zpk2sos('nearest'). The pairing and ordering of zpk2sos is decided by
 * comparisons of pole radii and pole-zero distances; where two candidates are mathematically
 * tied (e.g. band edges with f1 + f2 = fs/2 give pole pairs of equal radius) the rounding of
 * the pole values decides, so the arithmetic below follows numpy's own operation by operation:
 * complex multiply (ar*br - ai*bi, ar*bi + ai*br), numpy's Smith division, glibc's csqrt
 * algorithm, hypot for |z|, stable sorts where numpy's sorts are stable (lexsort; argsort of
 * <= 16 elements is an insertion sort) and first-index argmin. */

typedef struct cplx { double re, im; } cplx;

/* Capacity of the pole/zero arrays: 2 * order (band designs), + 1 padding. */
#define ZPK_CAP (2u * EMGSS_BUTTER_MAX_ORDER + 2u)

static cplx cx(double re, double im) { cplx c; c.re = re; c.im = im; return c; }
static cplx c_add(cplx a, cplx b) { return cx(a.re + b.re, a.im + b.im); }
static cplx c_sub(cplx a, cplx b) { return cx(a.re - b.re, a.im - b.im); }
static cplx c_mul(cplx a, cplx b) { return cx(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re); }
static double c_abs(cplx a) { return hypot(a.re, a.im); }

/* numpy's complex division (Smith's algorithm, numpy/core/src/umath/loops.c.src). */
static cplx c_div(cplx a, cplx b)
{
    const double br_abs = fabs(b.re), bi_abs = fabs(b.im);
    if (br_abs >= bi_abs) {
        if (br_abs == 0.0 && bi_abs == 0.0) return cx(a.re / br_abs, a.im / br_abs);
        const double rat = b.im / b.re;
        const double scl = 1.0 / (b.re + b.im * rat);
        return cx((a.re + a.im * rat) * scl, (a.im - a.re * rat) * scl);
    } else {
        const double rat = b.re / b.im;
        const double scl = 1.0 / (b.im + b.re * rat);
        return cx((a.re * rat + a.im) * scl, (a.im * rat - a.re) * scl);
    }
}

/* Principal square root, glibc's csqrt algorithm for finite arguments of moderate size (the
 * only ones a design meets), which is what numpy calls. */
static cplx c_sqrt(cplx x)
{
    if (x.im == 0.0) {
        if (x.re < 0.0) return cx(0.0, copysign(sqrt(-x.re), x.im));
        return cx(fabs(sqrt(x.re)), copysign(0.0, x.im));
    }
    if (x.re == 0.0) {
        const double r = sqrt(0.5 * fabs(x.im));
        return cx(r, copysign(r, x.im));
    }
    const double d = hypot(x.re, x.im);
    double r, s;
    if (x.re > 0.0) {
        r = sqrt(0.5 * (d + x.re));
        s = 0.5 * (x.im / r);
    } else {
        s = sqrt(0.5 * (d - x.re));
        r = fabs(0.5 * (x.im / s));
    }
    return cx(r, copysign(s, x.im));
}

static int c_isreal(cplx a) { return a.im == 0.0; }

/* ---- small array helpers (numpy semantics) ---- */

static void arr_delete(cplx *a, size_t *n, size_t idx)
{
    for (size_t i = idx + 1; i < *n; i++) a[i - 1] = a[i];
    (*n)--;
}

/* np.argmin(np.abs(1 - np.abs(p))): the pole closest to the unit circle, first on ties. */
static size_t idx_worst(const cplx *p, size_t n)
{
    size_t best = 0;
    double bv = 0.0;
    for (size_t i = 0; i < n; i++) {
        const double v = fabs(1.0 - c_abs(p[i]));
        if (i == 0 || v < bv) { bv = v; best = i; }
    }
    return best;
}

enum which { WHICH_ANY, WHICH_REAL, WHICH_COMPLEX };

/* scipy _nearest_real_complex_idx: order = argsort(|fro - to|) (stable for n <= 16), then the
 * first entry of the wanted kind. Returns n when there is none (scipy would raise). */
static size_t nearest_idx(const cplx *fro, size_t n, cplx to, enum which w)
{
    size_t order[ZPK_CAP];
    double dist[ZPK_CAP];
    for (size_t i = 0; i < n; i++) { order[i] = i; dist[i] = c_abs(c_sub(fro[i], to)); }
    for (size_t i = 1; i < n; i++) {            /* stable insertion sort */
        const size_t oi = order[i];
        size_t j = i;
        while (j > 0 && dist[order[j - 1]] > dist[oi]) { order[j] = order[j - 1]; j--; }
        order[j] = oi;
    }
    for (size_t i = 0; i < n; i++) {
        const int r = c_isreal(fro[order[i]]);
        if (w == WHICH_ANY || (w == WHICH_REAL && r) || (w == WHICH_COMPLEX && !r)) return order[i];
    }
    return n;
}

/* lexsort key (real, then |imag|), stable. */
static int lex_gt(cplx a, cplx b)
{
    if (a.re != b.re) return a.re > b.re;
    return fabs(a.im) > fabs(b.im);
}

static void sort_lex(cplx *a, size_t n)
{
    for (size_t i = 1; i < n; i++) {
        const cplx v = a[i];
        size_t j = i;
        while (j > 0 && lex_gt(a[j - 1], v)) { a[j] = a[j - 1]; j--; }
        a[j] = v;
    }
}

static void sort_absimag(cplx *a, size_t n)
{
    for (size_t i = 1; i < n; i++) {
        const cplx v = a[i];
        size_t j = i;
        while (j > 0 && fabs(a[j - 1].im) > fabs(v.im)) { a[j] = a[j - 1]; j--; }
        a[j] = v;
    }
}

/* scipy _cplxreal followed by np.concatenate((zc, zr)): one element (imag > 0) per conjugate
 * pair, sorted by real part then |imag|, then the real elements sorted. Returns -1 when a
 * complex value has no conjugate (cannot happen for a Butterworth design). */
static int cplxreal(cplx *z, size_t *n)
{
    const double tol = 100.0 * 2.220446049250313e-16;
    cplx zp[ZPK_CAP], zn[ZPK_CAP], zr[ZPK_CAP];
    size_t np_ = 0, nn = 0, nr = 0;
    sort_lex(z, *n);
    for (size_t i = 0; i < *n; i++) {
        if (fabs(z[i].im) <= tol * c_abs(z[i])) zr[nr++] = cx(z[i].re, 0.0);
        else if (z[i].im > 0.0) zp[np_++] = z[i];
        else zn[nn++] = z[i];
    }
    if (np_ != nn) return -1;
    /* runs of (nearly) equal real part among zp: sort each run of zp and of zn by |imag| */
    size_t i = 0;
    while (i + 1 < np_) {
        if (zp[i + 1].re - zp[i].re <= tol * c_abs(zp[i])) {
            size_t j = i + 1;
            while (j + 1 < np_ && zp[j + 1].re - zp[j].re <= tol * c_abs(zp[j])) j++;
            sort_absimag(zp + i, j - i + 1);
            sort_absimag(zn + i, j - i + 1);
            i = j + 1;
        } else {
            i++;
        }
    }
    size_t m = 0;
    for (size_t k = 0; k < np_; k++) {
        const cplx c = cx(zn[k].re, -zn[k].im);
        if (c_abs(c_sub(zp[k], c)) > tol * c_abs(zn[k])) return -1;
        const cplx s = c_add(zp[k], c);
        z[m++] = cx(s.re * 0.5, s.im * 0.5);   /* numpy's /2 is exactly *0.5 */
    }
    for (size_t k = 0; k < nr; k++) z[m++] = zr[k];
    *n = m;
    return 0;
}

/* np.poly of up to two roots, real part (the imaginary part is exactly zero for the conjugate
 * or real pairs zpk2sos forms), right-aligned into out[3] as _single_zpksos does. */
static void poly_row(const cplx *r, size_t n, double *out)
{
    out[0] = out[1] = out[2] = 0.0;
    if (n == 0) {
        out[2] = 1.0;
    } else if (n == 1) {
        out[1] = 1.0;
        out[2] = -r[0].re;
    } else {
        const cplx m0 = cx(-r[0].re, -r[0].im), m1 = cx(-r[1].re, -r[1].im);
        out[0] = 1.0;
        out[1] = m1.re + m0.re;
        out[2] = c_mul(m0, m1).re;
    }
}

static void single_zpksos(const cplx *z, size_t nz, const cplx *p, size_t np_, double *sec)
{
    poly_row(z, nz, sec);
    poly_row(p, np_, sec + 3);
}

/* scipy zpk2sos(z, p, k) with pairing='nearest', analog=False. z, p modified. */
static int zpk2sos(cplx *z, size_t nz, cplx *p, size_t np_, double k, double *sos, size_t *n_sec)
{
    while (np_ < nz) p[np_++] = cx(0.0, 0.0);
    while (nz < np_) z[nz++] = cx(0.0, 0.0);
    const size_t ns = (np_ + 1) / 2;
    if (np_ % 2 == 1) { p[np_++] = cx(0.0, 0.0); z[nz++] = cx(0.0, 0.0); }
    if (cplxreal(z, &nz) != 0 || cplxreal(p, &np_) != 0) return -1;

    for (size_t si = ns; si-- > 0;) {
        double *sec = sos + 6 * si;
        const size_t p1_idx = idx_worst(p, np_);
        const cplx p1 = p[p1_idx];
        arr_delete(p, &np_, p1_idx);
        size_t n_real_p = 0, n_real_z = 0;
        for (size_t i = 0; i < np_; i++) n_real_p += (size_t)c_isreal(p[i]);
        for (size_t i = 0; i < nz; i++) n_real_z += (size_t)c_isreal(z[i]);

        if (c_isreal(p1) && n_real_p == 0) {
            /* special case (1): last remaining real pole */
            const size_t z1_idx = nearest_idx(z, nz, p1, WHICH_REAL);
            if (z1_idx >= nz) return -1;
            const cplx zz[2] = { z[z1_idx], cx(0.0, 0.0) };
            const cplx pp[2] = { p1, cx(0.0, 0.0) };
            arr_delete(z, &nz, z1_idx);
            single_zpksos(zz, 2, pp, 2, sec);
        } else if (np_ + 1 == nz && !c_isreal(p1) && n_real_p == 1 && n_real_z == 1) {
            /* special case (2): one real pole and one real zero left: pair with a complex zero */
            const size_t z1_idx = nearest_idx(z, nz, p1, WHICH_COMPLEX);
            if (z1_idx >= nz) return -1;
            const cplx z1 = z[z1_idx];
            const cplx zz[2] = { z1, cx(z1.re, -z1.im) };
            const cplx pp[2] = { p1, cx(p1.re, -p1.im) };
            arr_delete(z, &nz, z1_idx);
            single_zpksos(zz, 2, pp, 2, sec);
        } else {
            cplx p2;
            if (c_isreal(p1)) {
                /* the worst remaining real pole */
                size_t best = np_;
                double bv = 0.0;
                for (size_t i = 0; i < np_; i++) {
                    if (!c_isreal(p[i])) continue;
                    const double v = fabs(1.0 - c_abs(p[i]));
                    if (best == np_ || v < bv) { bv = v; best = i; }
                }
                if (best >= np_) return -1;
                p2 = p[best];
                arr_delete(p, &np_, best);
            } else {
                p2 = cx(p1.re, -p1.im);
            }
            const cplx pp[2] = { p1, p2 };
            if (nz > 0) {
                const size_t z1_idx = nearest_idx(z, nz, p1, WHICH_ANY);
                const cplx z1 = z[z1_idx];
                arr_delete(z, &nz, z1_idx);
                if (!c_isreal(z1)) {
                    const cplx zz[2] = { z1, cx(z1.re, -z1.im) };
                    single_zpksos(zz, 2, pp, 2, sec);
                } else if (nz > 0) {
                    const size_t z2_idx = nearest_idx(z, nz, p1, WHICH_REAL);
                    if (z2_idx >= nz) return -1;
                    const cplx zz[2] = { z1, z[z2_idx] };
                    arr_delete(z, &nz, z2_idx);
                    single_zpksos(zz, 2, pp, 2, sec);
                } else {
                    single_zpksos(&z1, 1, pp, 2, sec);
                }
            } else {
                single_zpksos(NULL, 0, pp, 2, sec);
            }
        }
    }
    if (np_ != 0 || nz != 0) return -1;
    sos[0] *= k;
    sos[1] *= k;
    sos[2] *= k;
    *n_sec = ns;
    return 0;
}

/* Sequential complex product (np.prod). */
static cplx c_prod(const cplx *a, size_t n)
{
    cplx r = cx(1.0, 0.0);
    for (size_t i = 0; i < n; i++) r = (i == 0) ? a[0] : c_mul(r, a[i]);
    return r;
}

/* scipy.signal.butter(..., output='zpk') in digital form (fs = 2 after normalisation).
 * wn[0..1] = 2 f / fs. Fills z, p (complex, im = 0 for real values) and k. */
static void butter_zpk(unsigned N, emgss_band band, const double *wn, cplx *z, size_t *nz,
                       cplx *p, size_t *np_, double *k)
{
    const double pi = 3.141592653589793;
    cplx proto[EMGSS_BUTTER_MAX_ORDER];
    /* buttap: p = -exp(1j*pi*m/(2N)), m = -N+1, -N+3, ..., N-1; numpy divides the complex
     * value by 2N as multiplication by 1/(2N) (its Smith division with a real divisor). */
    const double inv2n = 1.0 / (2.0 * (double)N);
    for (unsigned i = 0; i < N; i++) {
        const double m = (double)(-(int)N + 1 + 2 * (int)i);
        const double th = (pi * m) * inv2n;
        proto[i] = (m == 0.0) ? cx(-1.0, -0.0) : cx(-cos(th), -sin(th));
    }
    /* pre-warp: warped = 2 * fs * tan(pi * Wn / fs), fs = 2 */
    double warped[2];
    warped[0] = 4.0 * tan(pi * wn[0] / 2.0);
    warped[1] = (band == EMGSS_BAND_PASS || band == EMGSS_BAND_STOP) ? 4.0 * tan(pi * wn[1] / 2.0) : 0.0;

    size_t n_z = 0, n_p = 0;
    double kk = 1.0;
    cplx zz[ZPK_CAP];   /* zeros after the analog transform */
    if (band == EMGSS_BAND_LOW) {
        const double wo = warped[0];
        for (unsigned i = 0; i < N; i++) p[n_p++] = cx(wo * proto[i].re, wo * proto[i].im);
        kk = pow(wo, (double)N);
    } else if (band == EMGSS_BAND_HIGH) {
        const double wo = warped[0];
        cplx negp[EMGSS_BUTTER_MAX_ORDER];
        for (unsigned i = 0; i < N; i++) {
            p[n_p++] = c_div(cx(wo, 0.0), proto[i]);
            negp[i] = cx(-proto[i].re, -proto[i].im);
            zz[n_z++] = cx(0.0, 0.0);
        }
        kk = c_div(cx(1.0, 0.0), c_prod(negp, N)).re;
    } else {
        const double bw = warped[1] - warped[0];
        const double wo = sqrt(warped[0] * warped[1]);
        const double wo2 = wo * wo;
        cplx base[EMGSS_BUTTER_MAX_ORDER], negp[EMGSS_BUTTER_MAX_ORDER];
        for (unsigned i = 0; i < N; i++) {
            negp[i] = cx(-proto[i].re, -proto[i].im);
            if (band == EMGSS_BAND_PASS) {
                base[i] = cx((proto[i].re * bw) * 0.5, (proto[i].im * bw) * 0.5);  /* p*bw/2 */
            } else {
                base[i] = c_div(cx(bw / 2.0, 0.0), proto[i]);                      /* (bw/2)/p */
            }
        }
        for (unsigned i = 0; i < N; i++) {
            const cplx sq = c_mul(base[i], base[i]);
            const cplx r = c_sqrt(cx(sq.re - wo2, sq.im));
            p[i] = c_add(base[i], r);
            p[N + i] = c_sub(base[i], r);
        }
        n_p = 2u * N;
        if (band == EMGSS_BAND_PASS) {
            for (unsigned i = 0; i < N; i++) zz[n_z++] = cx(0.0, 0.0);
            kk = pow(bw, (double)N);
        } else {
            for (unsigned i = 0; i < N; i++) zz[n_z++] = cx(0.0, wo);
            for (unsigned i = 0; i < N; i++) zz[n_z++] = cx(0.0, -wo);
            kk = c_div(cx(1.0, 0.0), c_prod(negp, N)).re;
        }
    }
    /* bilinear_zpk(z, p, k, fs=2): z -> (4 + z)/(4 - z), zeros at infinity -> -1,
     * k *= real(prod(4 - z) / prod(4 - p)) */
    const double fs2 = 4.0;
    cplx dz[ZPK_CAP], dp[ZPK_CAP];
    const size_t degree = n_p - n_z;
    for (size_t i = 0; i < n_z; i++) {
        dz[i] = c_sub(cx(fs2, 0.0), zz[i]);
        if (band == EMGSS_BAND_HIGH) z[i] = cx((fs2 + zz[i].re) / (fs2 - zz[i].re), 0.0);
        else z[i] = c_div(c_add(cx(fs2, 0.0), zz[i]), dz[i]);
    }
    for (size_t i = 0; i < degree; i++) z[n_z + i] = cx(-1.0, 0.0);
    for (size_t i = 0; i < n_p; i++) {
        dp[i] = c_sub(cx(fs2, 0.0), p[i]);
        p[i] = c_div(c_add(cx(fs2, 0.0), p[i]), dp[i]);
    }
    const cplx num = (n_z == 0) ? cx(1.0, 0.0) : c_prod(dz, n_z);
    kk = kk * c_div(num, c_prod(dp, n_p)).re;
    *nz = n_z + degree;
    *np_ = n_p;
    *k = kk;
}

/* Jury's test for 1 + a1 z^-1 + a2 z^-2 (NaN fails). */
static int sec_stable_d(double a1, double a2)
{
    return (fabs(a2) < 1.0) && (fabs(a1) < 1.0 + a2);
}

emgss_status emgss_butter_design_f64(unsigned order, emgss_band band, double f1_hz, double f2_hz,
                                     double fs_hz, double *sos, size_t sos_len, uint16_t *n_sec)
{
    if (order < 1 || order > EMGSS_BUTTER_MAX_ORDER) return EMGSS_EINVAL;
    if (band != EMGSS_BAND_LOW && band != EMGSS_BAND_HIGH && band != EMGSS_BAND_PASS &&
        band != EMGSS_BAND_STOP) return EMGSS_EINVAL;
    const int is_band = (band == EMGSS_BAND_PASS || band == EMGSS_BAND_STOP);
    if (!isfinite(fs_hz) || !(fs_hz > 0.0) || !isfinite(f1_hz)) return EMGSS_EINVAL;
    if (is_band && !isfinite(f2_hz)) return EMGSS_EINVAL;
    double wn[2];
    /* scipy: Wn = 2*Wn/fs, then 0 < Wn < 1 and Wn[0] < Wn[1] */
    wn[0] = 2.0 * f1_hz / fs_hz;
    wn[1] = is_band ? 2.0 * f2_hz / fs_hz : 0.0;
    if (!(f1_hz > 0.0) || !(f1_hz < fs_hz / 2.0) || !(wn[0] > 0.0) || !(wn[0] < 1.0)) return EMGSS_EINVAL;
    if (is_band) {
        if (!(f2_hz < fs_hz / 2.0) || !(wn[1] < 1.0)) return EMGSS_EINVAL;
        if (!(f1_hz < f2_hz) || !(wn[0] < wn[1])) return EMGSS_EINVAL;
    }
    const size_t ns_expect = EMGSS_BUTTER_N_SEC(order, band);
    if (!sos || sos_len < EMGSS_SOS_COEF_LEN(ns_expect)) return EMGSS_ESIZE;

    cplx z[ZPK_CAP], p[ZPK_CAP];
    size_t nz = 0, np_ = 0, ns = 0;
    double k = 0.0;
    butter_zpk(order, band, wn, z, &nz, p, &np_, &k);
    double rmax = 0.0;
    for (size_t i = 0; i < np_; i++) {
        const double r = c_abs(p[i]);
        if (!(r <= rmax)) rmax = r;    /* NaN propagates */
    }
    if (!(rmax < 1.0) || !isfinite(k)) return EMGSS_EUNSTABLE;
    double tmp[EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC)];
    if (zpk2sos(z, nz, p, np_, k, tmp, &ns) != 0 || ns != ns_expect) return EMGSS_EUNSTABLE;
    for (size_t i = 0; i < 6 * ns; i++)
        if (!isfinite(tmp[i])) return EMGSS_EUNSTABLE;
    for (size_t s = 0; s < ns; s++)
        if (!sec_stable_d(tmp[6 * s + 4], tmp[6 * s + 5])) return EMGSS_EUNSTABLE;
    for (size_t i = 0; i < 6 * ns; i++) sos[i] = tmp[i];
    if (n_sec) *n_sec = (uint16_t)ns;
    return EMGSS_OK;
}

/* Round a double design to emgss_real and check the rounded sections are still stable. */
static emgss_status to_real(const double *d, size_t ns, emgss_real *coef)
{
    emgss_real tmp[EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC)];
    for (size_t i = 0; i < 6 * ns; i++) tmp[i] = (emgss_real)d[i];
    for (size_t s = 0; s < ns; s++)
        if (!sec_stable_d((double)tmp[6 * s + 4], (double)tmp[6 * s + 5])) return EMGSS_EUNSTABLE;
    for (size_t i = 0; i < 6 * ns; i++) coef[i] = tmp[i];
    return EMGSS_OK;
}

emgss_status emgss_butter_design(unsigned order, emgss_band band, double f1_hz, double f2_hz,
                                 double fs_hz, emgss_real *coef, size_t coef_len, uint16_t *n_sec)
{
    double d[EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC)];
    uint16_t ns = 0;
    emgss_status st = emgss_butter_design_f64(order, band, f1_hz, f2_hz, fs_hz, d, EMGSS_ARRAY_LEN(d), &ns);
    if (st != EMGSS_OK) return st;
    if (!coef || coef_len < EMGSS_SOS_COEF_LEN(ns)) return EMGSS_ESIZE;
    st = to_real(d, ns, coef);
    if (st == EMGSS_OK && n_sec) *n_sec = ns;
    return st;
}

emgss_status emgss_notch_design_f64(double f0_hz, double q, double fs_hz, double *sos, size_t sos_len)
{
    const double pi = 3.141592653589793;
    if (!isfinite(f0_hz) || !isfinite(q) || !isfinite(fs_hz) || !(fs_hz > 0.0) || !(q > 0.0)) return EMGSS_EINVAL;
    double w0 = 2.0 * f0_hz / fs_hz;
    if (!(f0_hz > 0.0) || !(f0_hz < fs_hz / 2.0) || !(w0 > 0.0) || !(w0 < 1.0)) return EMGSS_EINVAL;
    if (!sos || sos_len < 6) return EMGSS_ESIZE;
    /* scipy _design_notch_peak_filter, operation for operation */
    double bw = w0 / q;
    bw = bw * pi;
    w0 = w0 * pi;
    const double gb = 1.0 / sqrt(2.0);
    const double beta = (sqrt(1.0 - pow(gb, 2.0)) / gb) * tan(bw / 2.0);
    const double gain = 1.0 / (1.0 + beta);
    const double c = cos(w0);
    double s[6];
    s[0] = gain * 1.0;
    s[1] = gain * (-2.0 * c);
    s[2] = gain * 1.0;
    s[3] = 1.0;
    s[4] = -2.0 * gain * c;
    s[5] = 2.0 * gain - 1.0;
    for (size_t i = 0; i < 6; i++)
        if (!isfinite(s[i])) return EMGSS_EUNSTABLE;
    if (!sec_stable_d(s[4], s[5])) return EMGSS_EUNSTABLE;
    for (size_t i = 0; i < 6; i++) sos[i] = s[i];
    return EMGSS_OK;
}

emgss_status emgss_notch_design(double f0_hz, double q, double fs_hz, emgss_real *coef, size_t coef_len)
{
    double d[6];
    emgss_status st = emgss_notch_design_f64(f0_hz, q, fs_hz, d, 6);
    if (st != EMGSS_OK) return st;
    if (!coef || coef_len < 6) return EMGSS_ESIZE;
    return to_real(d, 1, coef);
}

/* scipy lfilter_zi for one section (a0 == 1): solve (I - A^T) zi = B with
 * I - A^T = [[1 + a1, -1], [a2, 1]], B = [b1 - a1 b0, b2 - a2 b0], by LU with partial
 * pivoting as LAPACK's dgesv does (multiplier formed with the pivot's reciprocal). */
static int sec_zi(const double *c, double *zi)
{
    const double b0 = c[0], b1 = c[1], b2 = c[2], a1 = c[4], a2 = c[5];
    const double m00 = 1.0 + a1, m01 = -1.0, m10 = a2, m11 = 1.0;
    const double B0 = b1 - a1 * b0, B1 = b2 - a2 * b0;
    double z0, z1;
    if (fabs(m00) >= fabs(m10)) {
        if (m00 == 0.0) return -1;
        const double l = m10 * (1.0 / m00);
        const double u11 = m11 - l * m01;
        if (u11 == 0.0 || !isfinite(u11)) return -1;
        z1 = (B1 - l * B0) / u11;
        z0 = (B0 - m01 * z1) / m00;
    } else {
        const double l = m00 * (1.0 / m10);
        const double u11 = m01 - l * m11;
        if (u11 == 0.0 || !isfinite(u11)) return -1;
        z1 = (B0 - l * B1) / u11;
        z0 = (B1 - m11 * z1) / m10;
    }
    zi[0] = z0;
    zi[1] = z1;
    return 0;
}

static int sos_valid(const double *sos, unsigned n_sec)
{
    if (!sos || n_sec < 1 || n_sec > EMGSS_SOS_MAX_SEC) return 0;
    for (unsigned s = 0; s < n_sec; s++) {
        if (sos[6 * s + 3] != 1.0) return 0;
        for (unsigned i = 0; i < 6; i++)
            if (!isfinite(sos[6 * s + i])) return 0;
    }
    return 1;
}

/* sosfilt_zi on a validated cascade into out (no checks of out). */
static int zi_core(const double *sos, unsigned n_sec, double *out)
{
    double scale = 1.0;
    for (unsigned s = 0; s < n_sec; s++) {
        const double *c = sos + 6 * s;
        double z[2];
        if (sec_zi(c, z) != 0) return -1;
        out[2 * s] = scale * z[0];
        out[2 * s + 1] = scale * z[1];
        /* b.sum()/a.sum(): the section's DC gain, the steady state of its step response */
        scale *= ((c[0] + c[1]) + c[2]) / ((c[3] + c[4]) + c[5]);
    }
    return 0;
}

emgss_status emgss_sosfilt_zi(const double *sos, unsigned n_sec, double *zi, size_t zi_len)
{
    double tmp[EMGSS_SOS_ZI_LEN(EMGSS_SOS_MAX_SEC)];
    if (!sos_valid(sos, n_sec)) return EMGSS_EINVAL;
    if (zi_core(sos, n_sec, tmp) != 0) return EMGSS_EINVAL;
    if (!zi || zi_len < EMGSS_SOS_ZI_LEN(n_sec)) return EMGSS_ESIZE;
    for (size_t i = 0; i < EMGSS_SOS_ZI_LEN(n_sec); i++) zi[i] = tmp[i];
    return EMGSS_OK;
}

emgss_status emgss_sos_zi(const emgss_real *coef, unsigned n_sec, emgss_real *zi, size_t zi_len)
{
    double d[EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC)], t[EMGSS_SOS_ZI_LEN(EMGSS_SOS_MAX_SEC)];
    if (!coef || n_sec < 1 || n_sec > EMGSS_SOS_MAX_SEC) return EMGSS_EINVAL;
    for (size_t i = 0; i < EMGSS_SOS_COEF_LEN(n_sec); i++) d[i] = (double)coef[i];
    emgss_status st = emgss_sosfilt_zi(d, n_sec, t, EMGSS_ARRAY_LEN(t));
    if (st != EMGSS_OK) return st;
    if (!zi || zi_len < EMGSS_SOS_ZI_LEN(n_sec)) return EMGSS_ESIZE;
    for (size_t i = 0; i < EMGSS_SOS_ZI_LEN(n_sec); i++) zi[i] = (emgss_real)t[i];
    return EMGSS_OK;
}

void emgss_sos_freqz(const double *sos, unsigned n_sec, double f_hz, double fs_hz,
                     double *h_re, double *h_im)
{
    EMGSS_ASSERT(h_re && h_im && (n_sec == 0 || sos));
    const double w = 2.0 * 3.141592653589793 * f_hz / fs_hz;
    /* z^-1 = e^{-jw}, z^-2 = e^{-2jw} */
    const cplx z1 = cx(cos(w), -sin(w)), z2 = cx(cos(2.0 * w), -sin(2.0 * w));
    cplx h = cx(1.0, 0.0);
    for (unsigned s = 0; s < n_sec; s++) {
        const double *c = sos + 6 * s;
        const cplx num = cx(c[0] + c[1] * z1.re + c[2] * z2.re, c[1] * z1.im + c[2] * z2.im);
        const cplx den = cx(c[3] + c[4] * z1.re + c[5] * z2.re, c[4] * z1.im + c[5] * z2.im);
        h = c_mul(h, c_div(num, den));
    }
    *h_re = h.re;
    *h_im = h.im;
}

double emgss_sos_max_pole_radius(const double *sos, unsigned n_sec)
{
    double rmax = 0.0;
    for (unsigned s = 0; s < n_sec; s++) {
        const double a1 = sos[6 * s + 4], a2 = sos[6 * s + 5];
        const double disc = a1 * a1 - 4.0 * a2;
        double r;
        if (disc < 0.0) {
            r = sqrt(a2);                       /* complex pair: |p|^2 = a2 */
        } else {
            const double sq = sqrt(disc);
            /* larger-magnitude root without cancellation */
            const double q = -0.5 * (a1 + copysign(sq, a1));
            r = fabs(q);
            if (q != 0.0 && fabs(a2 / q) > r) r = fabs(a2 / q);
        }
        if (!(r <= rmax)) rmax = r;
    }
    return rmax;
}

size_t emgss_sosfiltfilt_padlen(const double *sos, unsigned n_sec)
{
    size_t nb = 0, na = 0;
    for (unsigned s = 0; s < n_sec; s++) {
        nb += (size_t)(sos[6 * s + 2] == 0.0);
        na += (size_t)(sos[6 * s + 5] == 0.0);
    }
    return 3u * (2u * (size_t)n_sec + 1u - (nb < na ? nb : na));
}

void emgss_sosfilt_f64(const double *sos, unsigned n_sec, double *state, const double *x,
                       size_t x_stride, double *y, size_t y_stride, size_t n)
{
    double zero[EMGSS_SOS_ZI_LEN(EMGSS_SOS_MAX_SEC)] = { 0 };
    EMGSS_ASSERT(sos && n_sec >= 1 && n_sec <= EMGSS_SOS_MAX_SEC);
    double *st = state ? state : zero;
    for (size_t i = 0; i < n; i++) {
        double v = x[i * x_stride];
        double *s = st;
        for (unsigned k = 0; k < n_sec; k++) {    /* scipy _sosfilt.pyx order of operations */
            const double *c = sos + 6 * k;
            const double xn = v;
            const double yn = c[0] * xn + s[0];
            s[0] = c[1] * xn - c[4] * yn + s[1];
            s[1] = c[2] * xn - c[5] * yn;
            v = yn;
            s += 2;
        }
        y[i * y_stride] = v;
    }
}

/* In-place filtering of e[0..m-1] backwards (e[m-1] first), from state st. */
static void sosfilt_rev(const double *sos, unsigned n_sec, double *st, double *e, size_t m)
{
    for (size_t i = m; i-- > 0;) {
        double v = e[i];
        double *s = st;
        for (unsigned k = 0; k < n_sec; k++) {
            const double *c = sos + 6 * k;
            const double xn = v;
            const double yn = c[0] * xn + s[0];
            s[0] = c[1] * xn - c[4] * yn + s[1];
            s[1] = c[2] * xn - c[5] * yn;
            v = yn;
            s += 2;
        }
        e[i] = v;
    }
}

emgss_status emgss_sosfiltfilt(const double *sos, unsigned n_sec, const double *x, size_t x_stride,
                               size_t n, double *y, size_t y_stride, double *scratch, size_t scratch_len)
{
    double zi[EMGSS_SOS_ZI_LEN(EMGSS_SOS_MAX_SEC)], st[EMGSS_SOS_ZI_LEN(EMGSS_SOS_MAX_SEC)];
    if (!sos_valid(sos, n_sec) || x_stride == 0 || y_stride == 0) return EMGSS_EINVAL;
    if (zi_core(sos, n_sec, zi) != 0) return EMGSS_EINVAL;
    const size_t p = emgss_sosfiltfilt_padlen(sos, n_sec);
    if (n <= p) return EMGSS_ESIZE;
    if (!x || !y || !scratch || scratch_len < n + 2 * p) return EMGSS_ESIZE;
    const size_t m = n + 2 * p;
    double *e = scratch;
    /* odd extension: left 2 x[0] - x[p..1], right 2 x[n-1] - x[n-2 .. n-1-p] */
    const double x0 = x[0], xl = x[(n - 1) * x_stride];
    for (size_t i = 0; i < p; i++) e[i] = 2.0 * x0 - x[(p - i) * x_stride];
    for (size_t i = 0; i < n; i++) e[p + i] = x[i * x_stride];
    for (size_t j = 0; j < p; j++) e[p + n + j] = 2.0 * xl - x[(n - 2 - j) * x_stride];
    const size_t nz = EMGSS_SOS_ZI_LEN(n_sec);
    /* forward from zi * ext[0] */
    for (size_t i = 0; i < nz; i++) st[i] = zi[i] * e[0];
    emgss_sosfilt_f64(sos, n_sec, st, e, 1, e, 1, m);
    /* backward from zi * (last forward output) */
    const double y0 = e[m - 1];
    for (size_t i = 0; i < nz; i++) st[i] = zi[i] * y0;
    sosfilt_rev(sos, n_sec, st, e, m);
    for (size_t i = 0; i < n; i++) y[i * y_stride] = e[p + i];
    return EMGSS_OK;
}
