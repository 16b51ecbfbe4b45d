/* SPDX-License-Identifier: MIT */
/* wavelet.c: pywt-exact wavedec / waverec, the streaming cA_J producer and the WC feature. */
#include "emgss/wavelet.h"

#include <string.h>

#include "internal/check.h"
#include "internal/math.h"
#include "internal/attr.h"

static int mode_ok(emgss_dwt_mode m) { return (unsigned)m < (unsigned)EMGSS_DWT_MODE_COUNT; }

/* Only orthogonal banks of even length are supported (pywt's synthesis needs even F too). */
static int flen_ok(size_t f_len) { return f_len >= 2u && (f_len % 2u) == 0u; }

static int wavelet_ok(const emgss_wavelet *w)
{
    return w && flen_ok(w->filter_len) && w->dec_lo && w->dec_hi && w->rec_lo && w->rec_hi;
}

const emgss_wavelet *emgss_wavelet_find(const char *name)
{
    if (!name) return NULL;
    if (strcmp(name, "haar") == 0) return emgss_wavelet_get(EMGSS_WAVELET_HAAR);
    for (unsigned i = 0; i < (unsigned)EMGSS_WAVELET_COUNT; i++) {
        const emgss_wavelet *w = emgss_wavelet_get((emgss_wavelet_id)i);
        if (strcmp(w->name, name) == 0) return w;
    }
    return NULL;
}

static const char *const mode_names[EMGSS_DWT_MODE_COUNT] = {
    "symmetric", "zero", "periodization", "periodic", "constant",
    "reflect", "smooth", "antisymmetric", "antireflect"};

emgss_status emgss_dwt_mode_find(const char *name, emgss_dwt_mode *mode)
{
    if (!name || !mode) return EMGSS_EINVAL;
    for (unsigned i = 0; i < (unsigned)EMGSS_DWT_MODE_COUNT; i++) {
        if (strcmp(mode_names[i], name) == 0) {
            *mode = (emgss_dwt_mode)i;
            return EMGSS_OK;
        }
    }
    return EMGSS_EINVAL;
}

const char *emgss_dwt_mode_name(emgss_dwt_mode mode)
{
    return mode_ok(mode) ? mode_names[mode] : "";
}

/* ---------------------------------------------------------------------------------------- */
/* lengths                                                                                   */
/* ---------------------------------------------------------------------------------------- */

size_t emgss_dwt_coeff_len(size_t n, size_t filter_len, emgss_dwt_mode mode)
{
    if (n == 0 || filter_len == 0 || !mode_ok(mode)) return 0;
    if (mode == EMGSS_DWT_MODE_PERIODIZATION) return n / 2u + (n & 1u);
    return (n + filter_len - 1u) / 2u;   /* floor((n + F - 1)/2), pywt's dwt_coeff_len */
}

unsigned emgss_dwt_max_level(size_t n, size_t filter_len)
{
    /* pywt: floor(log2(n / (F - 1))). For integers, 2^L <= n/(F-1) <=> 2^L <= floor(n/(F-1)),
     * so the integer log of the quotient is exact (no floating-point log2 at powers of two). */
    if (filter_len <= 1u || n < filter_len - 1u) return 0;
    size_t q = n / (filter_len - 1u);
    unsigned lev = 0;
    while (q > 1u) {
        q >>= 1;
        lev++;
    }
    return lev;
}

static int dec_args_ok(size_t n, size_t filter_len, unsigned levels, emgss_dwt_mode mode)
{
    return n > 0 && flen_ok(filter_len) && levels >= 1u && levels <= EMGSS_DWT_MAX_LEVELS &&
           mode_ok(mode);
}

size_t emgss_dwt_lengths(size_t n, size_t filter_len, unsigned levels, emgss_dwt_mode mode,
                         size_t *lengths)
{
    if (!dec_args_ok(n, filter_len, levels, mode)) return 0;
    size_t a = n, total = 0;
    for (unsigned l = 1; l <= levels; l++) {
        a = emgss_dwt_coeff_len(a, filter_len, mode);
        if (lengths) lengths[levels + 1u - l] = a;   /* cD_l sits at position J + 1 - l */
        total += a;
    }
    if (lengths) lengths[0] = a;
    return total + a;
}

size_t emgss_waverec_len(const size_t *lengths, unsigned levels, size_t filter_len,
                         emgss_dwt_mode mode)
{
    if (!lengths || levels < 1u || levels > EMGSS_DWT_MAX_LEVELS || !flen_ok(filter_len) ||
        !mode_ok(mode))
        return 0;
    size_t a = lengths[0];
    if (a == 0) return 0;
    for (unsigned l = 1; l <= levels; l++) {
        size_t d = lengths[l];
        if (a == d + 1u) a = d;   /* pywt.waverec trims the approximation by one */
        if (a != d || d == 0) return 0;
        if (mode == EMGSS_DWT_MODE_PERIODIZATION) {
            a = 2u * a;
        } else {
            if (a < filter_len / 2u) return 0;   /* pywt: invalid coefficient length */
            a = 2u * a - filter_len + 2u;         /* pywt's idwt_buffer_length */
        }
    }
    return a;
}

/* ---------------------------------------------------------------------------------------- */
/* one analysis level                                                                        */
/* ---------------------------------------------------------------------------------------- */

/* floor(a / b) for b > 0 */
static ptrdiff_t fdiv(ptrdiff_t a, ptrdiff_t b)
{
    ptrdiff_t q = a / b;
    if ((a % b) != 0 && a < 0) q--;
    return q;
}

/* Value of the mode's extension of x[0..n-1] at index i outside [0, n). The closed forms
 * below are what pywt's boundary loops produce when they wrap repeatedly (signal shorter than
 * the filter): symmetric and antisymmetric are periodic with period 2n (antisymmetric flips
 * sign every n samples) and reflect with period 2n - 2. */
static emgss_real ext_at(const emgss_real *x, ptrdiff_t n, ptrdiff_t i, emgss_dwt_mode mode)
{
    switch (mode) {
    case EMGSS_DWT_MODE_ZERO:
        return EMGSS_R(0.0);
    case EMGSS_DWT_MODE_CONSTANT:
        return i < 0 ? x[0] : x[n - 1];
    case EMGSS_DWT_MODE_SMOOTH:
        if (n < 2) return x[0];   /* pywt falls back to constant for n < 2 */
        if (i < 0) return x[0] + (emgss_real)(-i) * (x[0] - x[1]);
        return x[n - 1] + (emgss_real)(i - n + 1) * (x[n - 1] - x[n - 2]);
    case EMGSS_DWT_MODE_PERIODIC:
        return x[i - fdiv(i, n) * n];
    case EMGSS_DWT_MODE_SYMMETRIC:
    case EMGSS_DWT_MODE_ANTISYMMETRIC: {
        ptrdiff_t q = fdiv(i, n), m = i - q * n;
        int odd = (q % 2) != 0;
        emgss_real v = odd ? x[n - 1 - m] : x[m];
        return (mode == EMGSS_DWT_MODE_ANTISYMMETRIC && odd) ? -v : v;
    }
    case EMGSS_DWT_MODE_REFLECT: {
        if (n < 2) return x[0];
        ptrdiff_t q = fdiv(i, n - 1), m = i - q * (n - 1);
        return (q % 2) != 0 ? x[n - 1 - m] : x[m];
    }
    case EMGSS_DWT_MODE_ANTIREFLECT:   /* done by extend_antireflect() */
    case EMGSS_DWT_MODE_PERIODIZATION:
    case EMGSS_DWT_MODE_COUNT:
    default:
        return EMGSS_R(0.0);
    }
}

/* Antireflect (whole-sample point symmetry about each end, repeated outward): generated the
 * way pywt's boundary loops accumulate it, so that rounding agrees too. Going left from
 * le = x[0]: x[-k] = le - (x[k] - x[0]) for k = 1..n-1, then from the new le
 * x[-(n-1)-k] = le + (x[n-1-k] - x[n-1]), and so on; the right side mirrors this. A 1-sample
 * signal is extended by its value (pywt 1.1.1 never returns there: its loops start at k = 1). */
static void extend_antireflect(emgss_real *x, ptrdiff_t n, ptrdiff_t pad)
{
    if (n < 2) {
        for (ptrdiff_t i = 1; i <= pad; i++) x[-i] = x[n - 1 + i] = x[0];
        return;
    }
    ptrdiff_t i = 1;
    emgss_real le = x[0];
    while (i <= pad) {
        for (ptrdiff_t k = 1; k < n && i <= pad; k++, i++) x[-i] = le - (x[k] - x[0]);
        le = x[-(i - 1)];
        for (ptrdiff_t k = 1; k < n && i <= pad; k++, i++) x[-i] = le + (x[n - 1 - k] - x[n - 1]);
        le = x[-(i - 1)];
    }
    i = 1;
    le = x[n - 1];
    while (i <= pad) {
        for (ptrdiff_t k = 1; k < n && i <= pad; k++, i++)
            x[n - 1 + i] = le - (x[n - 1 - k] - x[n - 1]);
        le = x[n - 1 + (i - 1)];
        for (ptrdiff_t k = 1; k < n && i <= pad; k++, i++) x[n - 1 + i] = le + (x[k] - x[0]);
        le = x[n - 1 + (i - 1)];
    }
}

/* Length of the extended buffer for an n-sample level: n (+1 when periodization pads an odd n)
 * plus F - 1 on each side. */
static size_t ext_len(size_t n, size_t f_len) { return n + 1u + 2u * (f_len - 1u); }

/* xe[f_len - 1 .. f_len - 2 + n] holds the level's input; fill both pads of f_len - 1 samples.
 * Periodization first repeats the last sample of an odd-length input (pywt) and wraps with the
 * even length. Returns the length of the (possibly padded) signal. */
static size_t extend(emgss_real *xe, size_t n, size_t f_len, emgss_dwt_mode mode)
{
    emgss_real *x = xe + (f_len - 1u);
    ptrdiff_t pad = (ptrdiff_t)f_len - 1;
    if (mode == EMGSS_DWT_MODE_PERIODIZATION) {
        size_t np = n;
        if (n & 1u) x[np++] = x[n - 1];
        ptrdiff_t pn = (ptrdiff_t)np;
        for (ptrdiff_t i = -pad; i < 0; i++) x[i] = x[i - fdiv(i, pn) * pn];
        for (ptrdiff_t i = pn; i < pn + pad; i++) x[i] = x[i - fdiv(i, pn) * pn];
        return np;
    }
    ptrdiff_t sn = (ptrdiff_t)n;
    if (mode == EMGSS_DWT_MODE_SYMMETRIC && sn >= pad) {
        /* The common case (pywt's default mode, a level at least as long as the pad): one
         * mirror image on each side, ext_at's closed form without its divisions. */
        for (ptrdiff_t i = 0; i < pad; i++) {
            x[-1 - i] = x[i];
            x[sn + i] = x[sn - 1 - i];
        }
        return n;
    }
    if (mode == EMGSS_DWT_MODE_ANTIREFLECT) {
        extend_antireflect(x, sn, pad);
        return n;
    }
    for (ptrdiff_t i = -pad; i < 0; i++) x[i] = ext_at(x, sn, i, mode);
    for (ptrdiff_t i = sn; i < sn + pad; i++) x[i] = ext_at(x, sn, i, mode);
    return n;
}

/* y[o] = sum_j f[j] * p[2o - j] (p = xe + base): the full convolution sampled at every second
 * index, with the terms added in pywt's order, so that results agree to the last bit in most
 * cases and to rounding otherwise: j ascending, except that pywt first adds the r terms that
 * fall on the right extension (signal index >= n) nearest-first, i.e. j = r-1 down to 0, in
 * every mode that it extends by reflection or wrap-around (constant and smooth walk them with j
 * ascending, zero adds none: rev = 0 for those). i0 is the signal index of p[0] for o = 0. */
static void conv_down(const emgss_real *xe, size_t base, ptrdiff_t i0, size_t n, int rev,
                      const emgss_real *f, size_t f_len, emgss_real *y, size_t n_out)
{
    /* outputs o < o_edge have no right-extension term: i0 + 2o < n */
    size_t o_edge = (ptrdiff_t)n > i0 ? ((size_t)((ptrdiff_t)n - i0) + 1u) / 2u : 0u;
    if (o_edge > n_out || !rev) o_edge = n_out;
    if (f_len == 6u) {
        /* db3 (and any 6-tap bank), unrolled: the same sum in the same order (j ascending,
         * from 0), so bit-identical to the loop below. */
        const emgss_real f0 = f[0], f1 = f[1], f2 = f[2], f3 = f[3], f4 = f[4], f5 = f[5];
        for (size_t o = 0; o < o_edge; o++) {
            const emgss_real *p = xe + base + 2u * o;
            emgss_real s = EMGSS_R(0.0);
            s += f0 * p[0];
            s += f1 * p[-1];
            s += f2 * p[-2];
            s += f3 * p[-3];
            s += f4 * p[-4];
            s += f5 * p[-5];
            y[o] = s;
        }
    } else {
        for (size_t o = 0; o < o_edge; o++) {
            const emgss_real *p = xe + base + 2u * o;
            emgss_real s = EMGSS_R(0.0);
            for (size_t j = 0; j < f_len; j++) s += f[j] * *(p - j);
            y[o] = s;
        }
    }
    for (size_t o = o_edge; o < n_out; o++) {
        const emgss_real *p = xe + base + 2u * o;
        size_t r = (size_t)(i0 + 2 * (ptrdiff_t)o - (ptrdiff_t)n) + 1u;   /* >= 1 here */
        if (r > f_len) r = f_len;
        emgss_real s = EMGSS_R(0.0);
        for (size_t j = r; j-- > 0;) s += f[j] * *(p - j);
        for (size_t j = r; j < f_len; j++) s += f[j] * *(p - j);
        y[o] = s;
    }
}

/* One analysis level of the n samples already placed at xe + F - 1. cA and/or cD may be NULL.
 * Returns the coefficient count. Non-periodization: cA[o] = sum lo[j] x[2o + 1 - j], i.e.
 * base F (index 2o + 1 shifted by the F - 1 pad); periodization: x[F/2 + 2o - j], base
 * F - 1 + F/2. */
static size_t analysis(emgss_real *xe, size_t n, const emgss_wavelet *w, emgss_dwt_mode mode,
                       emgss_real *cA, emgss_real *cD)
{
    size_t f_len = w->filter_len;
    size_t np = extend(xe, n, f_len, mode);
    size_t n_out, base;
    if (mode == EMGSS_DWT_MODE_PERIODIZATION) {
        n_out = np / 2u;
        base = f_len - 1u + f_len / 2u;
    } else {
        n_out = (n + f_len - 1u) / 2u;
        base = f_len;
    }
    int rev = mode != EMGSS_DWT_MODE_ZERO && mode != EMGSS_DWT_MODE_CONSTANT &&
              mode != EMGSS_DWT_MODE_SMOOTH;
    ptrdiff_t i0 = (ptrdiff_t)base - (ptrdiff_t)(f_len - 1u);
    if (cA) conv_down(xe, base, i0, n, rev, w->dec_lo, f_len, cA, n_out);
    if (cD) conv_down(xe, base, i0, n, rev, w->dec_hi, f_len, cD, n_out);
    return n_out;
}

/* Largest level input: lengths never exceed max(n, F - 1) (floor((m + F - 1)/2) <= max(m, F - 1)). */
static size_t max_level_len(size_t n, size_t f_len) { return n > f_len - 1u ? n : f_len - 1u; }

emgss_status emgss_wavedec(const emgss_real *x, size_t n, const emgss_wavelet *w, unsigned levels,
                           emgss_dwt_mode mode, emgss_real *coef, size_t coef_len,
                           size_t *lengths, emgss_real *scratch, size_t scratch_len)
{
    if (!x || !coef || !scratch || !wavelet_ok(w)) return EMGSS_EINVAL;
    size_t f_len = w->filter_len;
    size_t len[EMGSS_DWT_MAX_LEVELS + 1u];
    size_t total = emgss_dwt_lengths(n, f_len, levels, mode, len);
    if (total == 0) return EMGSS_EINVAL;
    if (coef_len < total || scratch_len < EMGSS_DWT_SCRATCH_LEN(n, f_len)) return EMGSS_ESIZE;

    /* scratch = [extended level input | current approximation]; both bounds are proved in
     * the header's EMGSS_DWT_SCRATCH_LEN (max level length <= max(n, F - 1)). */
    size_t mx = max_level_len(n, f_len);
    emgss_real *xe = scratch;
    emgss_real *approx = scratch + ext_len(mx, f_len);
    EMGSS_ASSERT(ext_len(mx, f_len) + (mx + f_len) / 2u <= scratch_len);

    const emgss_real *src = x;
    size_t cur = n;
    size_t off = total;   /* cD_l ends where cD_{l-1} starts */
    for (unsigned l = 1; l <= levels; l++) {
        size_t dl = len[levels + 1u - l];
        off -= dl;
        memcpy(xe + (f_len - 1u), src, cur * sizeof *src);
        emgss_real *ca = (l == levels) ? coef : approx;
        size_t got = analysis(xe, cur, w, mode, ca, coef + off);
        EMGSS_ASSERT(got == dl);
        src = approx;
        cur = got;
    }
    EMGSS_ASSERT(off == len[0]);
    if (lengths) memcpy(lengths, len, (levels + 1u) * sizeof *len);
    return EMGSS_OK;
}

/* ---------------------------------------------------------------------------------------- */
/* synthesis                                                                                 */
/* ---------------------------------------------------------------------------------------- */

/* pywt's idwt for every mode but periodization ("valid" upsampling convolution): with h = F/2,
 *     y[2m + p] = sum_{j<h} rec_lo[2j + p] a[m + h - 1 - j]  +  sum_{j<h} rec_hi[2j + p] d[...]
 * for m = 0 .. n - h, p = 0, 1; 2n - F + 2 outputs. pywt adds the two sums separately. */
static size_t synth_valid(const emgss_real *a, const emgss_real *d, size_t n,
                          const emgss_wavelet *w, emgss_real *y)
{
    size_t h = w->filter_len / 2u;
    const emgss_real *lo = w->rec_lo, *hi = w->rec_hi;
    for (size_t m = 0; m + h <= n; m++) {
        emgss_real se = EMGSS_R(0.0), so = EMGSS_R(0.0), de = EMGSS_R(0.0), dd = EMGSS_R(0.0);
        for (size_t j = 0; j < h; j++) {
            size_t k = m + h - 1u - j;
            se += lo[2u * j] * a[k];
            so += lo[2u * j + 1u] * a[k];
            de += hi[2u * j] * d[k];
            dd += hi[2u * j + 1u] * d[k];
        }
        y[2u * m] = se + de;
        y[2u * m + 1u] = so + dd;
    }
    return 2u * n - 2u * h + 2u;
}

/* Periodization inverse: the transpose of the (orthogonal) periodized analysis,
 *     y[(F/2 + 2o - j) mod 2n] += dec_lo[j] a[o] + dec_hi[j] d[o],
 * which wraps as often as needed when 2n < F. Returns 2n. */
static size_t synth_per(const emgss_real *a, const emgss_real *d, size_t n,
                        const emgss_wavelet *w, emgss_real *y)
{
    size_t f_len = w->filter_len, m2 = 2u * n;
    for (size_t i = 0; i < m2; i++) y[i] = EMGSS_R(0.0);
    ptrdiff_t pm = (ptrdiff_t)m2;
    for (size_t o = 0; o < n; o++) {
        for (size_t j = 0; j < f_len; j++) {
            ptrdiff_t i = (ptrdiff_t)(f_len / 2u + 2u * o) - (ptrdiff_t)j;
            i -= fdiv(i, pm) * pm;
            y[i] += w->dec_lo[j] * a[o] + w->dec_hi[j] * d[o];
        }
    }
    return m2;
}

emgss_status emgss_waverec(const emgss_real *coef, const size_t *lengths, unsigned levels,
                           const emgss_wavelet *w, emgss_dwt_mode mode, emgss_real *out,
                           size_t out_len, size_t *n_out, emgss_real *scratch, size_t scratch_len)
{
    if (!coef || !lengths || !out || !scratch || !wavelet_ok(w)) return EMGSS_EINVAL;
    size_t f_len = w->filter_len;
    size_t total = emgss_waverec_len(lengths, levels, f_len, mode);
    if (total == 0) return EMGSS_EINVAL;
    if (out_len < total || scratch_len < EMGSS_WAVEREC_SCRATCH_LEN(total, f_len))
        return EMGSS_ESIZE;

    size_t half = total + f_len;   /* each intermediate is <= total + F (see the header) */
    const emgss_real *a = coef;
    size_t alen = lengths[0], off = lengths[0];
    for (unsigned l = 1; l <= levels; l++) {
        const emgss_real *d = coef + off;
        size_t dl = lengths[l];
        off += dl;
        if (alen == dl + 1u) alen = dl;
        emgss_real *dst = (l == levels) ? out : scratch + ((l % 2u) ? 0u : half);
        alen = (mode == EMGSS_DWT_MODE_PERIODIZATION) ? synth_per(a, d, alen, w, dst)
                                                      : synth_valid(a, d, alen, w, dst);
        EMGSS_ASSERT(l == levels || alen <= half);
        a = dst;
    }
    EMGSS_ASSERT(alen == total);
    if (n_out) *n_out = total;
    return EMGSS_OK;
}

/* ---------------------------------------------------------------------------------------- */
/* streaming cA_J                                                                            */
/* ---------------------------------------------------------------------------------------- */

emgss_status emgss_dwt_stream_init(emgss_dwt_stream *s, const emgss_dwt_stream_cfg *cfg,
                                   emgss_real *state, size_t state_len)
{
    if (!s || !cfg || !state) return EMGSS_EINVAL;
    const emgss_wavelet *w = cfg->wavelet ? cfg->wavelet : emgss_wavelet_db3();
    if (!wavelet_ok(w) || cfg->n_ch == 0 || cfg->levels == 0 ||
        cfg->levels > EMGSS_DWT_STREAM_MAX_LEVELS)
        return EMGSS_EINVAL;
    if (state_len < EMGSS_DWT_STREAM_STATE_LEN(w->filter_len, cfg->levels, cfg->n_ch))
        return EMGSS_ESIZE;
    memset(s, 0, sizeof *s);
    s->lo = w->dec_lo;
    s->state = state;
    s->n_ch = cfg->n_ch;
    s->f_len = w->filter_len;
    s->levels = cfg->levels;
    /* m_0 = 0, m_{l+1} = ceil((m_l + F - 2)/2): the first cA_{l+1} index whose support
     * 2o + 1 - (F - 1) .. 2o + 1 starts at or after m_l. Level l's input stream begins at
     * batch index m_l; it emits when that index is odd and F inputs have been seen. */
    size_t m = 0;
    for (unsigned l = 0; l < cfg->levels; l++) {
        s->odd0[l] = (uint8_t)(m & 1u);
        m = (m + w->filter_len - 1u) / 2u;
    }
    s->first_index = m;
    emgss_dwt_stream_reset(s);
    return EMGSS_OK;
}

void emgss_dwt_stream_reset(emgss_dwt_stream *s)
{
    EMGSS_ASSERT(s && s->state);
    size_t n = EMGSS_DWT_STREAM_STATE_LEN(s->f_len, s->levels, s->n_ch);
    for (size_t i = 0; i < n; i++) s->state[i] = EMGSS_R(0.0);
    for (unsigned l = 0; l < s->levels; l++) {
        s->pos[l] = 0;
        s->fill[l] = 0;
        s->odd[l] = s->odd0[l];
    }
}

size_t emgss_dwt_stream_first_index(const emgss_dwt_stream *s) { return s->first_index; }

size_t emgss_dwt_stream_process(emgss_dwt_stream *s, const emgss_real *in, size_t n_frames,
                                emgss_real *out, size_t out_cap_rows)
{
    EMGSS_ASSERT(s && (in || n_frames == 0));
    size_t f_len = s->f_len, n_ch = s->n_ch, levels = s->levels, rows = 0;
    size_t ring = 2u * f_len;   /* each sample is written at p and p + F: the last F samples are
                                   always contiguous, oldest first, at [p_next, p_next + F) */
    uint8_t wpos[EMGSS_DWT_STREAM_MAX_LEVELS];
    for (size_t t = 0; t < n_frames; t++) {
        /* Which levels emit this frame depends only on the counters: level l receives iff
         * l == 0 or level l - 1 emitted. */
        size_t n_emit = 0;
        for (size_t l = 0; l < levels; l++) {
            int emits = s->odd[l] && (size_t)s->fill[l] + 1u >= f_len;
            wpos[l] = s->pos[l];
            if (s->fill[l] < f_len) s->fill[l]++;
            s->odd[l] ^= 1u;
            s->pos[l] = (uint8_t)((s->pos[l] + 1u == f_len) ? 0u : s->pos[l] + 1u);
            if (!emits) break;
            n_emit++;
        }
        size_t n_recv = n_emit < levels ? n_emit + 1u : levels;
        emgss_real *row = (n_emit == levels && rows < out_cap_rows) ? out + rows * n_ch : NULL;
        for (size_t ch = 0; ch < n_ch; ch++) {
            emgss_real v = in[t * n_ch + ch];
            for (size_t l = 0; l < n_recv; l++) {
                emgss_real *r = s->state + (l * n_ch + ch) * ring;
                r[wpos[l]] = v;
                r[wpos[l] + f_len] = v;
                if (l >= n_emit) break;
                /* newest sample at r[p_next + F - 1]: y = sum_j lo[j] x[m - j] */
                const emgss_real *newest = r + s->pos[l] + f_len - 1u;
                emgss_real acc = EMGSS_R(0.0);
                for (size_t j = 0; j < f_len; j++) acc += s->lo[j] * *(newest - j);
                v = acc;
            }
            if (row) row[ch] = v;
        }
        if (n_emit == levels) {
            EMGSS_ASSERT(row != NULL);   /* out_cap_rows too small: the row is dropped */
            if (row) rows++;
        }
    }
    return rows;
}

/* ---------------------------------------------------------------------------------------- */
/* WC feature                                                                                */
/* ---------------------------------------------------------------------------------------- */

void emgss_wc_cfg_default(emgss_wc_cfg *cfg, uint16_t n_ch, uint32_t frame_len)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->n_ch = n_ch;
    cfg->frame_len = frame_len;
    cfg->window_len = 0;
    cfg->wavelet = emgss_wavelet_db3();
    cfg->levels = 4;
    cfg->mode = EMGSS_DWT_MODE_SYMMETRIC;
    cfg->emit_max = 0;
}

/* Scratch of the in-place low-pass cascade below: the extended input of the longest level
 * (ext_len, whose one extra sample only periodization's odd-length padding uses). */
static size_t casc_scratch_len(size_t win, size_t f_len, emgss_dwt_mode mode)
{
    return ext_len(max_level_len(win, f_len), f_len) - (mode != EMGSS_DWT_MODE_PERIODIZATION);
}

/* cA_J of the n samples at xe + F - 1, computed in place: level l's output o goes to xe[o]
 * once its taps have been read, and those taps sit at xe[2o + 1 ..] (xe[F/2 + 2o ..] for
 * periodization), beyond o and beyond every earlier output, so no unread input is
 * overwritten. The arithmetic is analysis()'s, so the result has the same bits as wavedec's
 * cA_J. Returns len(cA_J), the coefficients at xe[0 ..). */
static size_t lo_cascade(emgss_real *xe, size_t n, const emgss_wavelet *w, unsigned levels,
                         emgss_dwt_mode mode)
{
    size_t f1 = w->filter_len - 1u, cur = n;
    for (unsigned l = 1; l <= levels; l++) {
        if (l > 1) memmove(xe + f1, xe, cur * sizeof *xe);
        cur = analysis(xe, cur, w, mode, xe, NULL);
    }
    return cur;
}

/* Validated cfg -> (wavelet, levels, W); 0 when the cfg is invalid. */
static int wc_cfg_ok(const emgss_wc_cfg *cfg, const emgss_wavelet **wv, unsigned *levels,
                     size_t *win)
{
    *wv = cfg->wavelet ? cfg->wavelet : emgss_wavelet_db3();
    *levels = cfg->levels ? cfg->levels : 4u;
    *win = cfg->window_len ? cfg->window_len : cfg->frame_len;
    if (!wavelet_ok(*wv) || (*wv)->filter_len > EMGSS_WAVELET_MAX_LEN || cfg->n_ch == 0 ||
        cfg->frame_len == 0 || *levels > EMGSS_DWT_MAX_LEVELS || !mode_ok(cfg->mode) ||
        cfg->emit_max > 1u)
        return 0;
    return *win <= ((size_t)-1) / 4u / ((size_t)cfg->n_ch + 2u);   /* no size overflow */
}

static size_t wc_ca_len_of(size_t win, const emgss_wavelet *wv, unsigned levels,
                           emgss_dwt_mode mode)
{
    size_t len[EMGSS_DWT_MAX_LEVELS + 1u];
    (void)emgss_dwt_lengths(win, wv->filter_len, levels, mode, len);
    return len[0];
}

size_t emgss_wc_buf_len(const emgss_wc_cfg *cfg)
{
    const emgss_wavelet *wv;
    unsigned levels;
    size_t win;
    if (!cfg || !wc_cfg_ok(cfg, &wv, &levels, &win)) return 0;
    size_t base = EMGSS_WC_BUF_LEN(cfg->n_ch, win);
    if (win > EMGSS_WC_MATRIX_MAX_WINDOW) return base;
    size_t ca = wc_ca_len_of(win, wv, levels, cfg->mode);
    size_t ring = (size_t)cfg->n_ch * win, sl = casc_scratch_len(win, wv->filter_len, cfg->mode);
    size_t need = 2u * ca + ca * win + (ring > sl ? ring : sl);   /* band <= ca * W (dense) */
    return need > base ? need : base;
}

/* The matrix path. cA_J of a window is linear in the window (every extension mode is linear):
 * cA_J = M x, M of cA_len x W. Row k only depends on the columns in its band [lo_k, lo_k +
 * len_k): the samples cA_J[k] depends on structurally, found by pushing a NaN through the
 * cascade at each window position (a NaN reaches exactly the coefficients whose dependency
 * tree holds that sample). Only the bands are stored, row after row, so a sample outside a row's
 * band never meets that row: M x has the cascade's NaN reach, and zeros outside the band are
 * neither stored nor multiplied. The values are the cascade's response to unit vectors.
 *
 * Layout when taken: buf = [band: 2 * cA_len | M bands: mat_len | ring: n_ch * W]; the init
 * scratch (casc_scratch_len) sits where the ring goes (reset zeroes it afterwards), or right
 * after the band table during the first pass. band[2k], band[2k + 1] are lo_k, len_k stored as
 * exact integers (W <= EMGSS_WC_MATRIX_MAX_WINDOW < 2^24). Returns 0, having written only
 * buf[0 .. buf_len), when the bands do not fit; the caller then uses the cascade. */
static int wc_build_matrix(emgss_wc *w, emgss_real *buf, size_t buf_len)
{
    size_t win = w->window_len, f1 = w->w->filter_len - 1u, ca = w->cA_len;
    size_t sl = casc_scratch_len(win, w->w->filter_len, w->mode), hl = 2u * ca;
    size_t ring = (size_t)w->n_ch * win;
    if (win > EMGSS_WC_MATRIX_MAX_WINDOW || ca == 0 || hl + sl > buf_len) return 0;
    emgss_real *band = buf, *xe = buf + hl;

    /* pass 1: bands. band[2k] = lo, band[2k + 1] = hi (exclusive) while scanning. */
    for (size_t k = 0; k < ca; k++) {
        band[2u * k] = (emgss_real)win;
        band[2u * k + 1u] = EMGSS_R(0.0);
    }
    for (size_t i = 0; i < win; i++) {
        for (size_t j = 0; j < win; j++) xe[f1 + j] = EMGSS_R(0.0);
        xe[f1 + i] = (emgss_real)NAN;
        size_t got = lo_cascade(xe, win, w->w, w->levels, w->mode);
        EMGSS_ASSERT(got == ca);
        (void)got;
        for (size_t k = 0; k < ca; k++) {
            if (xe[k] == xe[k]) continue;   /* not reached by sample i */
            if ((emgss_real)i < band[2u * k]) band[2u * k] = (emgss_real)i;
            band[2u * k + 1u] = (emgss_real)(i + 1u);
        }
    }
    size_t nnz = 0;
    for (size_t k = 0; k < ca; k++) {
        size_t lo = (size_t)band[2u * k], hi = (size_t)band[2u * k + 1u];
        if (hi <= lo) lo = hi = 0;   /* a row no sample reaches: cA_J[k] = 0 */
        band[2u * k] = (emgss_real)lo;
        band[2u * k + 1u] = (emgss_real)(hi - lo);
        nnz += hi - lo;
    }
    if (hl + nnz + (ring > sl ? ring : sl) > buf_len) return 0;

    /* pass 2: values, M[k][i] = cA_J[k] of the unit vector e_i, for i inside band k */
    emgss_real *mat = buf + hl;
    xe = mat + nnz;
    for (size_t i = 0; i < win; i++) {
        for (size_t j = 0; j < win; j++) xe[f1 + j] = EMGSS_R(0.0);
        xe[f1 + i] = EMGSS_R(1.0);
        (void)lo_cascade(xe, win, w->w, w->levels, w->mode);
        size_t off = 0;
        for (size_t k = 0; k < ca; k++) {
            size_t lo = (size_t)band[2u * k], len = (size_t)band[2u * k + 1u];
            if (i >= lo && i < lo + len) mat[off + (i - lo)] = xe[k];
            off += len;
        }
    }
    w->band = band;
    w->mat = mat;
    w->mat_len = nnz;
    w->ring = mat + nnz;
    w->scratch = NULL;
    w->matrix = 1u;
    return 1;
}

/* The object's shape fields from a checked cfg (wc_cfg_ok): everything but the storage. */
static void wc_set_shape(emgss_wc *w, const emgss_wc_cfg *cfg, const emgss_wavelet *wv, unsigned levels,
                         size_t win, size_t ca)
{
    memset(w, 0, sizeof *w);
    w->w = wv;
    w->window_len = win;
    w->frame_len = cfg->frame_len;
    w->mode = cfg->mode;
    w->n_ch = cfg->n_ch;
    w->levels = (uint8_t)levels;
    w->emit_max = cfg->emit_max;
    w->cA_len = ca;
    w->first_full = (win + w->frame_len - 1u) / w->frame_len - 1u;
}

EMGSS_COLD emgss_status emgss_wc_init(emgss_wc *w, const emgss_wc_cfg *cfg, emgss_real *buf, size_t buf_len)
{
    if (!w || !cfg || !buf) return EMGSS_EINVAL;
    const emgss_wavelet *wv;
    unsigned levels;
    size_t win;
    if (!wc_cfg_ok(cfg, &wv, &levels, &win)) return EMGSS_EINVAL;
    if (buf_len < EMGSS_WC_BUF_LEN(cfg->n_ch, win)) return EMGSS_ESIZE;
    wc_set_shape(w, cfg, wv, levels, win, wc_ca_len_of(win, wv, levels, cfg->mode));
    if (!wc_build_matrix(w, buf, buf_len)) {
#if !EMGSS_FILTER_DESIGN
        return EMGSS_ESIZE;   /* this build's emgss_wc_process has only the matrix path */
#endif
        /* the cascade: buf = [ring: n_ch * W | scratch] */
        w->matrix = 0;
        w->band = w->mat = NULL;
        w->mat_len = 0;
        w->ring = buf;
        w->scratch = buf + (size_t)cfg->n_ch * win;
    }
    emgss_wc_reset(w);
    return EMGSS_OK;
}

const emgss_real *emgss_wc_table(const emgss_wc *w, size_t *len)
{
    *len = w->matrix ? 2u * w->cA_len + w->mat_len : 0u;
    return w->matrix ? w->band : NULL;
}

/* A table's bands: cA_len rows of integer lo_k, len_k with lo_k + len_k <= W, and the values
 * after them (sum len_k of them); returns that sum, or (size_t)-1 when the table is not one. */
static size_t table_values(const emgss_real *t, size_t table_len, size_t ca, size_t win)
{
    size_t nnz = 0;
    if (ca == 0 || table_len < 2u * ca) return (size_t)-1;
    for (size_t k = 0; k < ca; k++) {
        const emgss_real lo = t[2u * k], len = t[2u * k + 1u];
        if (!(lo >= 0 && len >= 0 && lo + len <= (emgss_real)win)) return (size_t)-1;
        if ((emgss_real)(size_t)lo != lo || (emgss_real)(size_t)len != len) return (size_t)-1;
        nnz += (size_t)len;
    }
    return nnz == table_len - 2u * ca ? nnz : (size_t)-1;
}

EMGSS_COLD emgss_status emgss_wc_init_table(emgss_wc *w, const emgss_wc_cfg *cfg, const emgss_real *table,
                                            size_t table_len, emgss_real *buf, size_t buf_len)
{
    if (!w || !cfg || !table || !buf) return EMGSS_EINVAL;
    const emgss_wavelet *wv;
    unsigned levels;
    size_t win;
    if (!wc_cfg_ok(cfg, &wv, &levels, &win) || win > EMGSS_WC_MATRIX_MAX_WINDOW) return EMGSS_EINVAL;
    const size_t ca = wc_ca_len_of(win, wv, levels, cfg->mode), nnz = table_values(table, table_len, ca, win);
    if (nnz == (size_t)-1) return EMGSS_EINVAL;
    if (buf_len < (size_t)cfg->n_ch * win) return EMGSS_ESIZE;
    wc_set_shape(w, cfg, wv, levels, win, ca);
    w->band = table;
    w->mat = table + 2u * ca;
    w->mat_len = nnz;
    w->ring = buf;
    w->matrix = 1u;
    emgss_wc_reset(w);
    return EMGSS_OK;
}

void emgss_wc_reset(emgss_wc *w)
{
    EMGSS_ASSERT(w && w->ring);
    size_t n = (size_t)w->n_ch * w->window_len;
    for (size_t i = 0; i < n; i++) w->ring[i] = EMGSS_R(0.0);
    w->pos = 0;
    w->phase = 0;
}

size_t emgss_wc_ca_len(const emgss_wc *w) { return w->cA_len; }

size_t emgss_wc_first_full_row(const emgss_wc *w) { return w->first_full; }

int emgss_wc_uses_matrix(const emgss_wc *w) { return w->matrix != 0; }

emgss_real *emgss_wc_frame_ring(emgss_wc *w) { return w->window_len == w->frame_len ? w->ring : NULL; }

size_t emgss_wc_matrix_len(const emgss_wc *w) { return w->mat_len; }

#if EMGSS_FILTER_DESIGN   /* the cascade path (emgss_wc_process) */
/* numpy's pairwise summation (pairwise_sum in numpy's loops, block 128, 8 accumulators), which
 * numpy.mean uses; summing the same way makes WC equal to the reference's mean to the bit.
 * The recursion depth is log2(n / 128), fixed by the cfg. */
static emgss_real pairwise_sum(const emgss_real *a, size_t n)
{
    if (n < 8u) {
        emgss_real s = EMGSS_R(0.0);
        for (size_t i = 0; i < n; i++) s += a[i];
        return s;
    }
    if (n <= 128u) {
        emgss_real r[8];
        size_t i;
        for (i = 0; i < 8u; i++) r[i] = a[i];
        for (i = 8u; i < n - (n % 8u); i += 8u)
            for (size_t k = 0; k < 8u; k++) r[k] += a[i + k];
        emgss_real s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for (; i < n; i++) s += a[i];
        return s;
    }
    size_t n2 = n / 2u;
    n2 -= n2 % 8u;
    return pairwise_sum(a, n2) + pairwise_sum(a + n2, n - n2);
}

/* max |.| that stays NaN once a NaN was seen */
static emgss_real nan_max(emgss_real m, emgss_real a)
{
    if (a > m || a != a) m = (m != m) ? m : a;
    return m;
}

/* Cascade path: cA_J of the current window of channel ch (low-pass branch only, pywt's bits),
 * then mean and max of |.|. Work depends on the cfg only. */
static void wc_channel(const emgss_wc *w, size_t ch, emgss_real *mean, emgss_real *mx)
{
    size_t f_len = w->w->filter_len, win = w->window_len, n_ch = w->n_ch;
    emgss_real *xe = w->scratch;
    /* window oldest-first: the ring's next write slot holds the oldest sample */
    emgss_real *x = xe + (f_len - 1u);
    size_t p = w->pos;
    for (size_t i = 0; i < win; i++) {
        x[i] = w->ring[p * n_ch + ch];
        p = (p + 1u == win) ? 0u : p + 1u;
    }
    size_t cur = lo_cascade(xe, win, w->w, w->levels, w->mode);
    emgss_real m = EMGSS_R(0.0);
    for (size_t i = 0; i < cur; i++) {
        emgss_real a = emgss_fabs(xe[i]);
        xe[i] = a;
        m = nan_max(m, a);
    }
    *mean = pairwise_sum(xe, cur) / (emgss_real)cur;
    *mx = m;
}

#endif

/* Matrix path. For a group of nl channels (ch .. ch + nl - 1) and each row k: cA_J[k] =
 * sum over the band of M[k][i] * x[i], i ascending from lo_k, with one accumulator per channel
 * (the channels are independent lanes, so keeping them in registers or in SIMD lanes changes no
 * sum and every group size gives the same bits), reading the window straight from the ring in
 * its two contiguous pieces: window index i sits in slot pos + i for i < W - pos, in slot
 * i - (W - pos) after. Then |cA_J[k]| goes into the channel's sum (k ascending, the order numpy
 * uses for fewer than 8 terms) and max. */
#define WC_LANES 8u   /* wc_dot8 below is written for 8 */

#if !defined(EMGSS_WC_SCALAR) && defined(__GNUC__) && (defined(__SSE2__) || defined(__ARM_NEON))
/* GNU C vectors of 16 bytes where the target has such SIMD (x86-64, AArch64), lane = channel;
 * elsewhere (Cortex-M4F) the plain scalar lanes below. Each lane does exactly the scalar
 * operations (multiply, then add; contraction is off in ISO C mode), so both give the same bits. */
typedef emgss_real wc_vec __attribute__((vector_size(16)));
#define WC_VLEN (16u / sizeof(emgss_real))

static inline void wc_dot_lanes(const emgss_real *v, size_t n, const emgss_real *x,
                                size_t stride, size_t nl, emgss_real *acc)
{
    wc_vec a[WC_LANES / WC_VLEN];
    const size_t nv = nl / WC_VLEN;
    memcpy(a, acc, nl * sizeof *acc);
    for (size_t i = 0; i < n; i++, x += stride) {
        const emgss_real c = v[i];
        for (size_t q = 0; q < nv; q++) {
            wc_vec xq;
            memcpy(&xq, x + q * WC_VLEN, sizeof xq);
            a[q] += c * xq;
        }
    }
    memcpy(acc, a, nl * sizeof *acc);
}
#else
/* Scalar lanes, written out so that the accumulators stay in registers even at -Os (a loop
 * over a runtime lane count keeps them in memory: 6 instead of 2 instructions per
 * multiply-add on a Cortex-M4F). */
static void wc_dot4(const emgss_real *v, size_t n, const emgss_real *x, size_t stride,
                    emgss_real *acc)
{
    emgss_real a0 = acc[0], a1 = acc[1], a2 = acc[2], a3 = acc[3];
    for (size_t i = 0; i < n; i++, x += stride) {
        const emgss_real c = v[i];
        a0 += c * x[0];
        a1 += c * x[1];
        a2 += c * x[2];
        a3 += c * x[3];
    }
    acc[0] = a0; acc[1] = a1; acc[2] = a2; acc[3] = a3;
}

static void wc_dot8(const emgss_real *v, size_t n, const emgss_real *x, size_t stride,
                    emgss_real *acc)
{
    emgss_real a0 = acc[0], a1 = acc[1], a2 = acc[2], a3 = acc[3];
    emgss_real a4 = acc[4], a5 = acc[5], a6 = acc[6], a7 = acc[7];
    for (size_t i = 0; i < n; i++, x += stride) {
        const emgss_real c = v[i];
        a0 += c * x[0];
        a1 += c * x[1];
        a2 += c * x[2];
        a3 += c * x[3];
        a4 += c * x[4];
        a5 += c * x[5];
        a6 += c * x[6];
        a7 += c * x[7];
    }
    acc[0] = a0; acc[1] = a1; acc[2] = a2; acc[3] = a3;
    acc[4] = a4; acc[5] = a5; acc[6] = a6; acc[7] = a7;
}

static inline void wc_dot_lanes(const emgss_real *v, size_t n, const emgss_real *x,
                                size_t stride, size_t nl, emgss_real *acc)
{
    if (nl == 8u) wc_dot8(v, n, x, stride, acc);
    else wc_dot4(v, n, x, stride, acc);
}
#endif

/* nl = 1, 4 or WC_LANES (a multiple of WC_VLEN when > 1); mean[nl], mx[nl]. */
static inline void wc_mat_group(const emgss_wc *w, size_t ch, size_t nl, emgss_real *mean,
                                emgss_real *mx)
{
    const size_t n_ch = w->n_ch, pos = w->pos, s = w->window_len - pos;
    const emgss_real *v = w->mat, *xb = w->ring + ch;
    emgss_real sum[WC_LANES], m[WC_LANES];
    for (size_t j = 0; j < nl; j++) sum[j] = m[j] = EMGSS_R(0.0);
    for (size_t k = 0; k < w->cA_len; k++) {
        const size_t lo = (size_t)(int32_t)w->band[2u * k];
        const size_t hi = lo + (size_t)(int32_t)w->band[2u * k + 1u];
        const size_t e = hi < s ? hi : s;
        emgss_real a[WC_LANES];
        for (size_t j = 0; j < nl; j++) a[j] = EMGSS_R(0.0);
        if (lo < e) {
            if (nl == 1u) {
                const emgss_real *x = xb + (pos + lo) * n_ch;
                for (size_t i = 0; i < e - lo; i++, x += n_ch) a[0] += v[i] * *x;
            } else {
                wc_dot_lanes(v, e - lo, xb + (pos + lo) * n_ch, n_ch, nl, a);
            }
        }
        const size_t b = lo > e ? lo : e;   /* second piece: slots from b - s */
        if (b < hi) {
            if (nl == 1u) {
                const emgss_real *x = xb + (b - s) * n_ch;
                for (size_t i = b - lo; i < hi - lo; i++, x += n_ch) a[0] += v[i] * *x;
            } else {
                wc_dot_lanes(v + (b - lo), hi - b, xb + (b - s) * n_ch, n_ch, nl, a);
            }
        }
        v += hi - lo;
        for (size_t j = 0; j < nl; j++) {
            const emgss_real aj = emgss_fabs(a[j]);
            sum[j] += aj;
            m[j] = aj > m[j] ? aj : m[j];
        }
    }
    const emgss_real n = (emgss_real)w->cA_len;
    for (size_t j = 0; j < nl; j++) {
        mean[j] = sum[j] / n;
        /* a NaN |cA| made the sum NaN (all terms are >= 0, so nothing else can): the max is NaN
         * too, as numpy's max would be */
        mx[j] = (sum[j] != sum[j]) ? sum[j] : m[j];
    }
}

size_t emgss_wc_process(emgss_wc *w, const emgss_real *in, size_t n_frames, emgss_real *out,
                        size_t out_cap_rows)
{
    EMGSS_ASSERT(w && (in || n_frames == 0));
    size_t n_ch = w->n_ch, rows = 0;
    size_t row_len = EMGSS_WC_ROW_LEN(n_ch, w->emit_max);
    size_t t = 0;
    while (t < n_frames) {
        /* the ring is interleaved by time like the input: copy the longest run that neither
         * wraps the ring nor crosses a frame end */
        size_t step = n_frames - t;
        if (step > w->frame_len - w->phase) step = w->frame_len - w->phase;
        if (step > w->window_len - w->pos) step = w->window_len - w->pos;
        emgss_real *slot = w->ring + w->pos * n_ch;
        if (in + t * n_ch != slot) memcpy(slot, in + t * n_ch, step * n_ch * sizeof *in);   /* else in place */
        t += step;
        w->pos += step;
        if (w->pos == w->window_len) w->pos = 0;
        w->phase += step;
        if (w->phase < w->frame_len) continue;
        w->phase = 0;
        EMGSS_ASSERT(rows < out_cap_rows);
        if (rows >= out_cap_rows) continue;   /* Release: no room, the row is dropped */
        emgss_real *row = out + rows * row_len;
        emgss_real mxl[WC_LANES];
        if (w->matrix) {
            size_t ch = 0;
            for (; ch + WC_LANES <= n_ch; ch += WC_LANES) {
                wc_mat_group(w, ch, WC_LANES, row + ch, mxl);
                if (w->emit_max) memcpy(row + n_ch + ch, mxl, WC_LANES * sizeof *mxl);
            }
            if (ch + 4u <= n_ch) {
                wc_mat_group(w, ch, 4u, row + ch, mxl);
                if (w->emit_max) memcpy(row + n_ch + ch, mxl, 4u * sizeof *mxl);
                ch += 4u;
            }
            for (; ch < n_ch; ch++) {
                wc_mat_group(w, ch, 1u, row + ch, mxl);
                if (w->emit_max) row[n_ch + ch] = mxl[0];
            }
        } else {
#if EMGSS_FILTER_DESIGN   /* without the design code init never takes the cascade */
            for (size_t ch = 0; ch < n_ch; ch++) {
                emgss_real mean, mx;
                wc_channel(w, ch, &mean, &mx);
                row[ch] = mean;
                if (w->emit_max) row[n_ch + ch] = mx;
            }
#endif
        }
        rows++;
    }
    return rows;
}
