/* SPDX-License-Identifier: MIT */
/* filter_design.c: Butterworth and notch design into SOS (scipy's algorithm, in double),
 * sosfilt_zi, frequency response, offline sosfilt / sosfiltfilt in double. */
#include "emgss/filter.h"

#include <math.h>
#include <string.h>

#include "internal/check.h"
#include "internal/attr.h"

/* This file computes in double on purpose (design and offline filtering), in both builds.
 *
 * The Butterworth design is a literal port of scipy 1.10's butter -> buttap -> lp2*_zpk ->
 * bilinear_zpk -> zpk2sos('nearest'). The pairing and ordering of zpk2sos is decided by
 * comparisons of pole radii and pole-zero distances; where two candidates are mathematically
 * tied (e.g. band edges with f1 + f2 = fs/2 give pole pairs of equal radius) the rounding of
 * the pole values decides, so the arithmetic below follows numpy's own operation by operation:
 * complex multiply (ar*br - ai*bi, ar*bi + ai*br), numpy's Smith division, glibc's csqrt
 * algorithm, hypot for |z|, stable sorts where numpy's sorts are stable (lexsort; argsort of
 * <= 16 elements is an insertion sort) and first-index argmin.
 *
 * The design runs at init on the target (soft double on a Cortex-M4F), so its stack is part of
 * the firmware budget: the libm calls with deep frames (sin, cos, tan, pow) are made first,
 * into the caller's output buffer (butter_prep), before the pole array exists; the poles are
 * transformed in place in one 16-entry array, _cplxreal works in place, the zeros (equal
 * values by construction) are kept as counted groups, and each section is checked and stored
 * as soon as zpk2sos completes it, as float rows in the float build. The values are the same,
 * operation for operation, as those of the straightforward port with scipy's array copies. */

typedef struct cplx { double re, im; } cplx;

/* Functions of the design are kept out of line where that bounds the stack (every double
 * temporary of a soft-float target costs a stack slot, and GCC does not share the slots of
 * inlined callees well): the deepest path of a design at init is counted against the
 * firmware's 2 KB stack budget (tools/check_budget.sh). */
#if defined(__GNUC__)
#define DESIGN_NOINLINE __attribute__((noinline))
#else
#define DESIGN_NOINLINE
#endif

/* Capacity of the pole/zero arrays: 2 * order for band designs; a low/high-pass has order
 * poles, padded to order + 1 <= EMGSS_BUTTER_MAX_ORDER when odd. Everything below works in
 * place on these two arrays (the firmware budget counts every stack byte of a design at init). */
#define ZPK_CAP (2u * EMGSS_BUTTER_MAX_ORDER)

EMGSS_COLD static cplx cx(double re, double im) { cplx c; c.re = re; c.im = im; return c; }
EMGSS_COLD static cplx c_add(cplx a, cplx b) { return cx(a.re + b.re, a.im + b.im); }
EMGSS_COLD static cplx c_sub(cplx a, cplx b) { return cx(a.re - b.re, a.im - b.im); }
EMGSS_COLD DESIGN_NOINLINE static cplx c_mul(cplx a, cplx b)
{
    return cx(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re);
}
EMGSS_COLD static double c_abs(cplx a) { return hypot(a.re, a.im); }

/* numpy's complex division (Smith's algorithm, numpy/core/src/umath/loops.c.src). */
EMGSS_COLD static cplx c_div(cplx a, cplx b)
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
EMGSS_COLD static cplx c_sqrt(cplx x)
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

EMGSS_COLD static int c_isreal(cplx a) { return a.im == 0.0; }

/* ---- small array helpers (numpy semantics) ---- */

EMGSS_COLD static void arr_delete(cplx *a, size_t *n, size_t idx)
{
    for (size_t i = idx + 1; i < *n; i++) a[i - 1] = a[i];
    (*n)--;
}

/* np.argmin(np.abs(1 - np.abs(p))): the pole closest to the unit circle, first on ties. */
EMGSS_COLD static size_t idx_worst(const cplx *p, size_t n)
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

/* lexsort key (real, then |imag|), stable. */
EMGSS_COLD static int lex_gt(cplx a, cplx b)
{
    if (a.re != b.re) return a.re > b.re;
    return fabs(a.im) > fabs(b.im);
}

EMGSS_COLD static void sort_lex(cplx *a, size_t n)
{
    for (size_t i = 1; i < n; i++) {
        const cplx v = a[i];
        size_t j = i;
        while (j > 0 && lex_gt(a[j - 1], v)) { a[j] = a[j - 1]; j--; }
        a[j] = v;
    }
}

EMGSS_COLD static void sort_absimag(cplx *a, size_t n)
{
    for (size_t i = 1; i < n; i++) {
        const cplx v = a[i];
        size_t j = i;
        while (j > 0 && fabs(a[j - 1].im) > fabs(v.im)) { a[j] = a[j - 1]; j--; }
        a[j] = v;
    }
}

/* Class of a value after cplxreal's real test (real ones have im == +0): the order of the
 * groups cplxreal works on, im > 0 first, then im < 0, then real. */
EMGSS_COLD static int cls(cplx a)
{
    if (a.im == 0.0) return 2;
    return a.im > 0.0 ? 0 : 1;
}

/* scipy _cplxreal followed by np.concatenate((zc, zr)): one element (imag > 0) per conjugate
 * pair, sorted by real part then |imag|, then the real elements sorted. Returns -1 when a
 * complex value has no conjugate (cannot happen for a Butterworth design).
 * In place: after the lexsort the values are stably grouped as [zp | zn | zr] (scipy's three
 * boolean-indexed arrays, each in lexsort order), the runs are sorted within zp and zn, and
 * the averaged pairs and then the reals are written back to the front. */
EMGSS_COLD static int cplxreal(cplx *z, size_t *n)
{
    const double tol = 100.0 * 2.220446049250313e-16;
    const size_t m = *n;
    size_t np_ = 0, nr = 0;
    sort_lex(z, m);
    for (size_t i = 0; i < m; i++) {
        if (fabs(z[i].im) <= tol * c_abs(z[i])) { z[i].im = 0.0; nr++; }
        else if (z[i].im > 0.0) np_++;
    }
    if (2u * np_ + nr != m) return -1;   /* as many im < 0 as im > 0 */
    for (size_t i = 1; i < m; i++) {     /* stable insertion sort by class */
        const cplx v = z[i];
        const int cv = cls(v);
        size_t j = i;
        while (j > 0 && cls(z[j - 1]) > cv) { z[j] = z[j - 1]; j--; }
        z[j] = v;
    }
    cplx *zp = z, *zn = z + np_;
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
    /* z[k] (= zp[k]) is written after zn[k] = z[np_ + k] is read; k < np_ never reaches zn */
    for (size_t k = 0; k < np_; k++) {
        const cplx c = cx(zn[k].re, -zn[k].im);
        if (c_abs(c_sub(zp[k], c)) > tol * c_abs(zn[k])) return -1;
        const cplx s = c_add(zp[k], c);
        z[k] = cx(s.re * 0.5, s.im * 0.5);   /* numpy's /2 is exactly *0.5 */
    }
    for (size_t k = 0; k < nr; k++) z[np_ + k] = z[2u * np_ + k];
    *n = np_ + nr;
    return 0;
}

/* The digital zeros of a Butterworth design as scipy's zpk2sos holds them after _cplxreal, as
 * at most three groups of equal values in array order: LOW N x -1, HIGH N x +1, PASS N x -1
 * then N x +1, STOP N x e^{j theta} (one per conjugate pair), plus one zero at 0 that pads an
 * odd LOW/HIGH order (in its lexsort place). zpk2sos only asks for the nearest zero of a kind
 * (argsort of the distances, stable: the first index on ties), removes one copy and counts
 * them; the copies of a group are equal and contiguous, so a group of n stands for its n array
 * entries exactly, in 3 x 24 bytes instead of a 16-entry complex array. */
typedef struct zgroup { cplx v; size_t n; } zgroup;
typedef struct zset { zgroup g[3]; size_t ng; } zset;

EMGSS_COLD static void zs_add(zset *zs, cplx v, size_t n)
{
    if (n == 0) return;
    zs->g[zs->ng].v = v;
    zs->g[zs->ng].n = n;
    zs->ng++;
}

/* number of zeros left, of all of them (real_only 0) or of the real ones */
EMGSS_COLD static size_t zs_count(const zset *zs, int real_only)
{
    size_t n = 0;
    for (size_t i = 0; i < zs->ng; i++)
        if (!real_only || c_isreal(zs->g[i].v)) n += zs->g[i].n;
    return n;
}

/* scipy _nearest_real_complex_idx: order = argsort(|z - to|) (stable), then the first entry
 * of the wanted kind, i.e. the zero of that kind at the smallest distance, the first in array
 * order on ties (the distances of a design are finite). Returns the group, ng when there is
 * none (scipy would raise). */
EMGSS_COLD static size_t zs_nearest(const zset *zs, cplx to, enum which w)
{
    size_t best = zs->ng;
    double bd = 0.0;
    for (size_t i = 0; i < zs->ng; i++) {
        if (zs->g[i].n == 0) continue;
        const int r = c_isreal(zs->g[i].v);
        if (!(w == WHICH_ANY || (w == WHICH_REAL && r) || (w == WHICH_COMPLEX && !r))) continue;
        const double d = c_abs(c_sub(zs->g[i].v, to));
        if (best == zs->ng || d < bd) { bd = d; best = i; }
    }
    return best;
}

/* np.poly of two roots r0, r1, real part (the imaginary part is exactly zero for the conjugate
 * or real pairs zpk2sos forms): {1, -(r0 + r1), r0 r1} as numpy forms it. */
EMGSS_COLD static void poly2(cplx r0, cplx r1, double *out)
{
    const cplx m0 = cx(-r0.re, -r0.im), m1 = cx(-r1.re, -r1.im);
    out[0] = 1.0;
    out[1] = m1.re + m0.re;
    out[2] = c_mul(m0, m1).re;
}

/* np.poly of one root, right-aligned into out[3] as _single_zpksos does: {0, 1, -r}. */
EMGSS_COLD static void poly1(cplx r, double *out)
{
    out[0] = 0.0;
    out[1] = 1.0;
    out[2] = -r.re;
}

/* Jury's test for 1 + a1 z^-1 + a2 z^-2 (NaN fails). */
EMGSS_COLD static int sec_stable_d(double a1, double a2)
{
    return (fabs(a2) < 1.0) && (fabs(a1) < 1.0 + a2);
}

/* Where zpk2sos puts its sections: rows of double (d), or rows of emgss_real (r: the bytes of
 * the caller's double buffer, written with memcpy, so that the float rows can share the
 * buffer that held butter_prep's doubles without a second array). */
typedef struct sos_sink {
    double *d;
    unsigned char *r;
    int rounded_unstable;   /* r: a section whose rounded coefficients fail Jury's test */
} sos_sink;

/* Section si of the design: -1 unless finite and stable in double; for an emgss_real sink
 * rounded once, and the rounded section's stability recorded. */
EMGSS_COLD static int put_sec(sos_sink *out, size_t si, const double *sec)
{
    for (size_t i = 0; i < 6; i++)
        if (!isfinite(sec[i])) return -1;
    if (!sec_stable_d(sec[4], sec[5])) return -1;
    if (out->d) {
        for (size_t i = 0; i < 6; i++) out->d[6 * si + i] = sec[i];
        return 0;
    }
    emgss_real r[6];
    for (size_t i = 0; i < 6; i++) r[i] = (emgss_real)sec[i];
    if (!sec_stable_d((double)r[4], (double)r[5])) out->rounded_unstable = 1;
    memcpy(out->r + 6 * si * sizeof r[0], r, sizeof r);
    return 0;
}

/* scipy zpk2sos(z, p, k) with pairing='nearest', analog=False, into sos[6 * n_sec]: p (capacity
 * ZPK_CAP, n_p poles, padded here to an even count as scipy pads both z and p) and zs (the
 * zeros, as many as the poles before _cplxreal, already padded and in _cplxreal form, see
 * zset) are consumed. The sections come out last first; section 0, the last, carries the gain
 * k in its b, and each is checked and stored by put_sec as soon as it is complete. */
EMGSS_COLD DESIGN_NOINLINE static int zpk2sos(zset *zs, cplx *p, size_t np_, double k, sos_sink *out,
                                   size_t *n_sec)
{
    const cplx zero = cx(0.0, 0.0);
    const size_t ns = (np_ + 1) / 2;
    if (np_ % 2 == 1) p[np_++] = zero;
    if (cplxreal(p, &np_) != 0) return -1;

    for (size_t si = ns; si-- > 0;) {
        double sec[6];
        const size_t p1_idx = idx_worst(p, np_);
        const cplx p1 = p[p1_idx];
        arr_delete(p, &np_, p1_idx);
        size_t n_real_p = 0;
        for (size_t i = 0; i < np_; i++) n_real_p += (size_t)c_isreal(p[i]);
        const size_t nz = zs_count(zs, 0), n_real_z = zs_count(zs, 1);

        if (c_isreal(p1) && n_real_p == 0) {
            /* special case (1): last remaining real pole */
            const size_t z1 = zs_nearest(zs, p1, WHICH_REAL);
            if (z1 >= zs->ng) return -1;
            poly2(zs->g[z1].v, zero, sec);
            poly2(p1, zero, sec + 3);
            zs->g[z1].n--;
        } else if (np_ + 1 == nz && !c_isreal(p1) && n_real_p == 1 && n_real_z == 1) {
            /* special case (2): one real pole and one real zero left: pair with a complex zero */
            const size_t z1_idx = zs_nearest(zs, p1, WHICH_COMPLEX);
            if (z1_idx >= zs->ng) return -1;
            const cplx z1 = zs->g[z1_idx].v;
            poly2(z1, cx(z1.re, -z1.im), sec);
            poly2(p1, cx(p1.re, -p1.im), sec + 3);
            zs->g[z1_idx].n--;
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
            poly2(p1, p2, sec + 3);
            if (nz > 0) {
                const size_t z1_idx = zs_nearest(zs, p1, WHICH_ANY);
                const cplx z1 = zs->g[z1_idx].v;
                zs->g[z1_idx].n--;
                if (!c_isreal(z1)) {
                    poly2(z1, cx(z1.re, -z1.im), sec);
                } else if (nz > 1) {
                    const size_t z2 = zs_nearest(zs, p1, WHICH_REAL);
                    if (z2 >= zs->ng) return -1;
                    poly2(z1, zs->g[z2].v, sec);
                    zs->g[z2].n--;
                } else {
                    poly1(z1, sec);
                }
            } else {
                sec[0] = sec[1] = 0.0;   /* np.poly([]) = [1], right-aligned */
                sec[2] = 1.0;
            }
        }
        if (si == 0) {
            sec[0] *= k;
            sec[1] *= k;
            sec[2] *= k;
        }
        if (put_sec(out, si, sec) != 0) return -1;
    }
    if (np_ != 0 || zs_count(zs, 0) != 0) return -1;
    *n_sec = ns;
    return 0;
}

/* _cplxreal of the STOP zeros [za x N, zb x N] (the images of +j wo and -j wo) into zs.
 * zb == conj(za) exactly: Smith's division of conjugated operands takes the same branch with
 * rat negated, so it returns the exact conjugate. Then the lexsort keys are equal and cplxreal
 * averages equal pairs: N copies of the one with im > 0, or, when |im| is within cplxreal's
 * tolerance, 2N real zeros at Re za. -1 if the conjugate were not exact (cplxreal could then
 * average; that never happens in IEEE arithmetic). */
EMGSS_COLD static int stop_zeros(cplx za, cplx zb, size_t N, zset *zs)
{
    const double tol = 100.0 * 2.220446049250313e-16;
    if (!(zb.re == za.re && zb.im == -za.im)) return -1;
    if (fabs(za.im) <= tol * c_abs(za)) zs_add(zs, cx(za.re, 0.0), 2u * N);
    else zs_add(zs, za.im > 0.0 ? za : zb, N);
    return 0;
}

/* The libm values of a design, computed first into tv[0 .. BUTTER_TV_LEN(N) - 1] (the caller's
 * sos buffer, not yet in use), so that no trigonometric call, with libm's deep argument
 * reduction, happens below the frame that holds the pole/zero arrays:
 *   tv[0], tv[1]  pre-warped edges 2 fs tan(pi Wn / fs) with fs = 2 (tv[1] = 0 for LOW/HIGH),
 *   tv[2]         pow(w0, N) (LOW) or pow(bw, N) (PASS), tv[3] = sqrt(w0 w1) (PASS/STOP),
 *   tv[4 + 2i], tv[5 + 2i]  buttap's pole i: -exp(1j pi m / (2N)), m = -N+1, -N+3, ..., N-1;
 *                 numpy divides the complex value by 2N as multiplication by 1/(2N) (its
 *                 Smith division with a real divisor). */
#define BUTTER_TV_LEN(N) (4u + 2u * (size_t)(N))

EMGSS_COLD static void butter_prep(unsigned N, emgss_band band, const double *wn, double *tv)
{
    EMGSS_ASSERT(N <= EMGSS_BUTTER_MAX_ORDER);
    const double pi = 3.141592653589793;
    const double inv2n = 1.0 / (2.0 * (double)N);
    for (unsigned i = 0; i < N; i++) {
        const double m = (double)(-(int)N + 1 + 2 * (int)i);
        const double th = (pi * m) * inv2n;
        tv[4 + 2 * i] = (m == 0.0) ? -1.0 : -cos(th);
        tv[5 + 2 * i] = (m == 0.0) ? -0.0 : -sin(th);
    }
    const int is_band = (band == EMGSS_BAND_PASS || band == EMGSS_BAND_STOP);
    const double w0 = 4.0 * tan(pi * wn[0] / 2.0);
    const double w1 = is_band ? 4.0 * tan(pi * wn[1] / 2.0) : 0.0;
    tv[0] = w0;
    tv[1] = w1;
    tv[2] = (band == EMGSS_BAND_LOW) ? pow(w0, (double)N) : (band == EMGSS_BAND_PASS) ? pow(w1 - w0, (double)N) : 0.0;
    tv[3] = is_band ? sqrt(w0 * w1) : 0.0;
}


/* lp2lp / lp2hp / lp2bp / lp2bs of the prototype in p[0..N-1] (from tv, see butter_prep), in
 * place; returns the number of analog poles (N or 2N) and sets *k to the analog gain. */
EMGSS_COLD DESIGN_NOINLINE static size_t analog_poles(unsigned N, emgss_band band, const double *tv, cplx *p,
                                           double *k)
{
    for (unsigned i = 0; i < N; i++) p[i] = cx(tv[4 + 2 * i], tv[5 + 2 * i]);
    const double w0 = tv[0], w1 = tv[1];
    cplx negprod = cx(1.0, 0.0);   /* np.prod(-p) of the prototype */
    if (band == EMGSS_BAND_LOW) {
        for (unsigned i = 0; i < N; i++) p[i] = cx(w0 * p[i].re, w0 * p[i].im);
        *k = tv[2];
        return N;
    }
    if (band == EMGSS_BAND_HIGH) {
        for (unsigned i = 0; i < N; i++) {
            const cplx negp = cx(-p[i].re, -p[i].im);
            negprod = (i == 0) ? negp : c_mul(negprod, negp);
            p[i] = c_div(cx(w0, 0.0), p[i]);
        }
        *k = c_div(cx(1.0, 0.0), negprod).re;
        return N;
    }
    const double bw = w1 - w0;
    const double wo = tv[3];
    const double wo2 = wo * wo;
    for (unsigned i = 0; i < N; i++) {
        const cplx negp = cx(-p[i].re, -p[i].im);
        negprod = (i == 0) ? negp : c_mul(negprod, negp);
        if (band == EMGSS_BAND_PASS) p[i] = cx((p[i].re * bw) * 0.5, (p[i].im * bw) * 0.5);  /* p*bw/2 */
        else p[i] = c_div(cx(bw / 2.0, 0.0), p[i]);                                          /* (bw/2)/p */
    }
    /* base +- sqrt(base^2 - wo^2): the + root stays at i, the - root goes to N + i */
    for (unsigned i = 0; i < N; i++) {
        const cplx base = p[i];
        const cplx sq = c_mul(base, base);
        const cplx r = c_sqrt(cx(sq.re - wo2, sq.im));
        p[i] = c_add(base, r);
        p[N + i] = c_sub(base, r);
    }
    *k = (band == EMGSS_BAND_PASS) ? tv[2] : c_div(cx(1.0, 0.0), negprod).re;
    return 2u * N;
}

/* The bilinear images of the analog zeros into zs (see zset) and prod(4 - z) into *num. The
 * analog zeros: none (LOW), N at 0 (HIGH, PASS), N at +j wo then N at -j wo (STOP); the
 * zeros at infinity map to -1. -1 where scipy's _cplxreal would fail. */
EMGSS_COLD DESIGN_NOINLINE static int digital_zeros(unsigned N, emgss_band band, const double *tv, zset *zs,
                                         cplx *num)
{
    const double fs2 = 4.0;
    const cplx four = cx(fs2, 0.0);
    *num = cx(1.0, 0.0);
    zs->ng = 0;
    if (band == EMGSS_BAND_LOW) {
        zs_add(zs, cx(-1.0, 0.0), N);                          /* N zeros at infinity */
        zs_add(zs, cx(0.0, 0.0), N % 2);                       /* zpk2sos's pad, lexsorted after -1 */
    } else if (band == EMGSS_BAND_HIGH || band == EMGSS_BAND_PASS) {
        const cplx za = cx(0.0, 0.0), d = c_sub(four, za);
        for (unsigned i = 0; i < N; i++) *num = (i == 0) ? d : c_mul(*num, d);
        if (band == EMGSS_BAND_HIGH) {
            zs_add(zs, cx(0.0, 0.0), N % 2);                   /* the pad, lexsorted before +1 */
            zs_add(zs, cx((fs2 + za.re) / (fs2 - za.re), 0.0), N);
        } else {
            const cplx zd = c_div(c_add(four, za), d);         /* +1 */
            zs_add(zs, cx(-1.0, 0.0), N);                      /* N zeros at infinity */
            zs_add(zs, cx(zd.re, 0.0), N);
        }
    } else {
        const double wo = tv[3];
        const cplx za = cx(0.0, wo), zb = cx(0.0, -wo);
        const cplx da = c_sub(four, za), db = c_sub(four, zb);
        for (unsigned i = 0; i < 2u * N; i++) *num = (i == 0) ? da : c_mul(*num, (i < N) ? da : db);
        return stop_zeros(c_div(c_add(four, za), da), c_div(c_add(four, zb), db), N, zs);
    }
    return 0;
}

/* The bilinear images of the n analog poles, in place, and prod(4 - p) into *den. */
EMGSS_COLD DESIGN_NOINLINE static void digital_poles(cplx *p, size_t n, cplx *den)
{
    const cplx four = cx(4.0, 0.0);
    for (size_t i = 0; i < n; i++) {
        const cplx d = c_sub(four, p[i]);
        *den = (i == 0) ? d : c_mul(*den, d);
        p[i] = c_div(c_add(four, p[i]), d);
    }
}

/* scipy.signal.butter(..., output='zpk') in digital form (fs = 2 after normalisation): buttap,
 * lp2*_zpk, bilinear_zpk(fs=2), in place in p (capacity ZPK_CAP), from the values tv of
 * butter_prep. Fills p (complex, im = 0 for real values), the zero set zs and k; -1 where
 * scipy's _cplxreal would fail. The analog prototype is built in p and every transform
 * overwrites it; the products scipy takes over whole arrays (np.prod, sequential) are
 * accumulated in the same order while the array is transformed:
 * k = k_analog * real(prod(4 - z) / prod(4 - p)). */
EMGSS_COLD static int butter_zpk(unsigned N, emgss_band band, const double *tv, zset *zs, cplx *p,
                      size_t *np_, double *k)
{
    double ka = 1.0;
    cplx num, den = cx(1.0, 0.0);
    const size_t n_p = analog_poles(N, band, tv, p, &ka);
    if (digital_zeros(N, band, tv, zs, &num) != 0) return -1;
    digital_poles(p, n_p, &den);
    *k = ka * c_div(num, den).re;
    *np_ = n_p;
    return 0;
}

/* scipy's argument checks of butter(): wn = 2 f / fs, 0 < wn < 1, wn[0] < wn[1] for bands. */
EMGSS_COLD static emgss_status butter_args(unsigned order, emgss_band band, double f1_hz, double f2_hz,
                                double fs_hz, double *wn)
{
    if (order < 1 || order > EMGSS_BUTTER_MAX_ORDER) return EMGSS_EINVAL;
    if (band != EMGSS_BAND_LOW && band != EMGSS_BAND_HIGH && band != EMGSS_BAND_PASS &&
        band != EMGSS_BAND_STOP) return EMGSS_EINVAL;
    const int is_band = (band == EMGSS_BAND_PASS || band == EMGSS_BAND_STOP);
    if (!isfinite(fs_hz) || !(fs_hz > 0.0) || !isfinite(f1_hz)) return EMGSS_EINVAL;
    if (is_band && !isfinite(f2_hz)) return EMGSS_EINVAL;
    wn[0] = 2.0 * f1_hz / fs_hz;
    wn[1] = is_band ? 2.0 * f2_hz / fs_hz : 0.0;
    if (!(f1_hz > 0.0) || !(f1_hz < fs_hz / 2.0) || !(wn[0] > 0.0) || !(wn[0] < 1.0)) return EMGSS_EINVAL;
    if (is_band) {
        if (!(f2_hz < fs_hz / 2.0) || !(wn[1] < 1.0)) return EMGSS_EINVAL;
        if (!(f1_hz < f2_hz) || !(wn[0] < wn[1])) return EMGSS_EINVAL;
    }
    return EMGSS_OK;
}

/* The checked design from butter_prep's values tv into out (which may share tv's storage):
 * EMGSS_EUNSTABLE unless every pole is inside the unit circle, k and every coefficient are
 * finite and every section passes Jury's test. The pole and zero arrays live only here. */
EMGSS_COLD static emgss_status butter_sos(unsigned order, emgss_band band, const double *tv, sos_sink *out,
                               size_t *n_sec)
{
    cplx p[ZPK_CAP];
    zset zs = { .ng = 0 };
    size_t np_ = 0, ns = 0;
    double k = 0.0;
    if (butter_zpk(order, band, tv, &zs, p, &np_, &k) != 0) return EMGSS_EUNSTABLE;
    double rmax = 0.0;
    for (size_t i = 0; i < np_; i++) {
        const double r = c_abs(p[i]);
        if (!(r <= rmax)) rmax = r;    /* NaN propagates */
    }
    if (!(rmax < 1.0) || !isfinite(k)) return EMGSS_EUNSTABLE;
    if (zpk2sos(&zs, p, np_, k, out, &ns) != 0 || ns != EMGSS_BUTTER_N_SEC(order, band))
        return EMGSS_EUNSTABLE;
    *n_sec = ns;
    return EMGSS_OK;
}

EMGSS_COLD emgss_status emgss_butter_design_f64(unsigned order, emgss_band band, double f1_hz, double f2_hz,
                                     double fs_hz, double *sos, size_t sos_len, uint16_t *n_sec)
{
    double wn[2];
    emgss_status st = butter_args(order, band, f1_hz, f2_hz, fs_hz, wn);
    if (st != EMGSS_OK) return st;
    if (!sos || sos_len < EMGSS_SOS_COEF_LEN(EMGSS_BUTTER_N_SEC(order, band))) return EMGSS_ESIZE;
    double tmp[EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC)];   /* sos untouched on failure */
    sos_sink out = { tmp, NULL, 0 };
    size_t ns = 0;
    butter_prep(order, band, wn, tmp);
    st = butter_sos(order, band, tmp, &out, &ns);
    if (st != EMGSS_OK) return st;
    for (size_t i = 0; i < 6 * ns; i++) sos[i] = tmp[i];
    if (n_sec) *n_sec = (uint16_t)ns;
    return EMGSS_OK;
}

/* Round a double design to emgss_real, after checking the rounded sections are still stable
 * (coef untouched when they are not). */
EMGSS_COLD static emgss_status to_real(const double *d, size_t ns, emgss_real *coef)
{
    for (size_t s = 0; s < ns; s++)
        if (!sec_stable_d((double)(emgss_real)d[6 * s + 4], (double)(emgss_real)d[6 * s + 5]))
            return EMGSS_EUNSTABLE;
    for (size_t i = 0; i < 6 * ns; i++) coef[i] = (emgss_real)d[i];
    return EMGSS_OK;
}

/* Doubles of emgss_butter_design's buffer: butter_prep's values first, then the emgss_real
 * rows (192 bytes in the float build instead of a 384-byte double design). */
#define REAL_ROWS_IN_DOUBLES \
    ((EMGSS_SOS_COEF_LEN(EMGSS_SOS_MAX_SEC) * sizeof(emgss_real) + sizeof(double) - 1) / sizeof(double))
#define DESIGN_BUF_LEN \
    (REAL_ROWS_IN_DOUBLES > BUTTER_TV_LEN(EMGSS_BUTTER_MAX_ORDER) ? REAL_ROWS_IN_DOUBLES \
                                                                 : BUTTER_TV_LEN(EMGSS_BUTTER_MAX_ORDER))

/* The same checks in the same order as emgss_butter_design_f64 (the rounding cannot change a
 * double design's coefficients into non-finite ones), then the size of coef, then the
 * stability of the rounded sections. */
EMGSS_COLD emgss_status emgss_butter_design(unsigned order, emgss_band band, double f1_hz, double f2_hz,
                                 double fs_hz, emgss_real *coef, size_t coef_len, uint16_t *n_sec)
{
    double wn[2];
    emgss_status st = butter_args(order, band, f1_hz, f2_hz, fs_hz, wn);
    if (st != EMGSS_OK) return st;
    double buf[DESIGN_BUF_LEN];
    sos_sink out = { NULL, (unsigned char *)buf, 0 };
    size_t ns = 0;
    butter_prep(order, band, wn, buf);
    st = butter_sos(order, band, buf, &out, &ns);
    if (st != EMGSS_OK) return st;
    if (!coef || coef_len < EMGSS_SOS_COEF_LEN(ns)) return EMGSS_ESIZE;
    if (out.rounded_unstable) return EMGSS_EUNSTABLE;
    memcpy(coef, buf, EMGSS_SOS_COEF_LEN(ns) * sizeof *coef);
    if (n_sec) *n_sec = (uint16_t)ns;
    return EMGSS_OK;
}

EMGSS_COLD emgss_status emgss_notch_design_f64(double f0_hz, double q, double fs_hz, double *sos, size_t sos_len)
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

EMGSS_COLD emgss_status emgss_notch_design(double f0_hz, double q, double fs_hz, emgss_real *coef, size_t coef_len)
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
EMGSS_COLD static int sec_zi(const double *c, double *zi)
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

EMGSS_COLD static int sos_valid(const double *sos, unsigned n_sec)
{
    if (!sos || n_sec < 1 || n_sec > EMGSS_SOS_MAX_SEC) return 0;
    for (unsigned s = 0; s < n_sec; s++) {
        if (sos[6 * s + 3] != 1.0) return 0;
        for (unsigned i = 0; i < 6; i++)
            if (!isfinite(sos[6 * s + i])) return 0;
    }
    return 1;
}

/* One section of sosfilt_zi: lfilter_zi of c scaled by the DC gain of the sections before it
 * (*scale, then multiplied by this section's). */
EMGSS_COLD static int zi_sec(const double *c, double *scale, double *z)
{
    if (sec_zi(c, z) != 0) return -1;
    z[0] = *scale * z[0];
    z[1] = *scale * z[1];
    /* b.sum()/a.sum(): the section's DC gain, the steady state of its step response */
    *scale *= ((c[0] + c[1]) + c[2]) / ((c[3] + c[4]) + c[5]);
    return 0;
}

/* sosfilt_zi on a validated cascade into out (no checks of out). */
EMGSS_COLD static int zi_core(const double *sos, unsigned n_sec, double *out)
{
    double scale = 1.0;
    for (unsigned s = 0; s < n_sec; s++)
        if (zi_sec(sos + 6 * s, &scale, out + 2 * s) != 0) return -1;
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

/* emgss_sosfilt_zi of the exact double values of coef, section by section (no double copy of
 * the whole cascade), rounded once to emgss_real. */
emgss_status emgss_sos_zi(const emgss_real *coef, unsigned n_sec, emgss_real *zi, size_t zi_len)
{
    if (!coef || n_sec < 1 || n_sec > EMGSS_SOS_MAX_SEC) return EMGSS_EINVAL;
    for (size_t i = 0; i < EMGSS_SOS_COEF_LEN(n_sec); i++)
        if (!isfinite((double)coef[i]) || (i % 6 == 3 && coef[i] != EMGSS_R(1.0))) return EMGSS_EINVAL;
    emgss_real t[EMGSS_SOS_ZI_LEN(EMGSS_SOS_MAX_SEC)];
    double scale = 1.0;
    for (unsigned s = 0; s < n_sec; s++) {
        double c[6], z[2];
        for (size_t i = 0; i < 6; i++) c[i] = (double)coef[6 * s + i];
        if (zi_sec(c, &scale, z) != 0) return EMGSS_EINVAL;
        t[2 * s] = (emgss_real)z[0];
        t[2 * s + 1] = (emgss_real)z[1];
    }
    if (!zi || zi_len < EMGSS_SOS_ZI_LEN(n_sec)) return EMGSS_ESIZE;
    for (size_t i = 0; i < EMGSS_SOS_ZI_LEN(n_sec); i++) zi[i] = t[i];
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
EMGSS_COLD static void sosfilt_rev(const double *sos, unsigned n_sec, double *st, double *e, size_t m)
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
