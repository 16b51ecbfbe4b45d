/* SPDX-License-Identifier: MIT */
/* parse_num.c: the exact decimal parser of emgss_io (Clinger's fast path, strtod otherwise). */
#include <errno.h>
#include <float.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include "io_internal.h"

/* Powers of ten exactly representable in double. */
static const double pow10_exact[23] = {
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

#if defined(__GNUC__)
#define EMGSS__INLINE __attribute__((always_inline)) inline
#else
#define EMGSS__INLINE inline
#endif

/* Eight digits at a time (SWAR) on little-endian GCC/clang hosts; a plain loop elsewhere. */
#if defined(__GNUC__) && defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__) && \
    __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
#define SWAR8 1
/* Eight ASCII bytes as one little-endian word (byte 0 = the first character). */
static uint64_t load8(const char *p)
{
    uint64_t v;
    memcpy(&v, p, sizeof v);
    return v;
}

/* The value of eight digits, the first the most significant: pairs, then quads, then all
 * (Lemire, "Number parsing at a gigabyte per second", 2021). A byte is a digit when its high
 * nibble is 3 and adding 6 leaves it 3 (the test in digits()). */
static uint32_t eight_value(uint64_t v)
{
    const uint64_t mask = UINT64_C(0x000000FF000000FF);
    const uint64_t mul1 = UINT64_C(0x000F424000000064); /* 100 + (1000000 << 32) */
    const uint64_t mul2 = UINT64_C(0x0000271000000001); /* 1 + (10000 << 32) */
    v -= UINT64_C(0x3030303030303030);
    v = (v * 10) + (v >> 8); /* each even byte: two digits' value */
    return (uint32_t)((((v & mask) * mul1) + (((v >> 16) & mask) * mul2)) >> 32);
}
#endif

static const uint64_t pow10_u64[9] = {1u, 10u, 100u, 1000u, 10000u, 100000u, 1000000u, 10000000u, 100000000u};

/* Digits from p (before end) appended to *m (which wraps past 19 digits: the caller counts
 * them and then does not use m). Returns the end of the run of digits. Eight bytes at a time
 * while eight remain in the field's line: the run's length in the word from its non-digit
 * mask, its value by eight_value of the run left-padded with '0's. */
static EMGSS__INLINE const char *digits(const char *p, const char *end, uint64_t *m)
{
    uint64_t v = *m;
#ifdef SWAR8
    while (end - p >= 8) {
        const uint64_t w = load8(p);
        const uint64_t hi = UINT64_C(0xF0F0F0F0F0F0F0F0), threes = UINT64_C(0x3030303030303030);
        /* a byte's high nibble is non-zero here unless the byte is a digit; a carry out of a
         * byte >= 0xFA only disturbs the bytes after that non-digit, which are not used */
        const uint64_t nd = ((w & hi) ^ threes) | (((w + UINT64_C(0x0606060606060606)) & hi) ^ threes);
        if (nd == 0) {
            v = v * 100000000u + eight_value(w);
            p += 8;
            continue;
        }
        const unsigned k = (unsigned)__builtin_ctzll(nd) >> 3; /* digits before the first non-digit */
        if (k) v = v * pow10_u64[k] + eight_value((w << (8u * (8u - k))) | (threes >> (8u * k)));
        *m = v;
        return p + k;
    }
#endif
    for (unsigned d; p < end && (d = (unsigned)(unsigned char)*p - '0') < 10u; p++) v = v * 10u + d;
    *m = v;
    return p;
}

/* Significant digits of the mantissa text s[0..n) (digits and at most one '.'): the count
 * without the leading zeros. Only called when there are more than 19 digits in all. */
static long significant(const char *s, size_t n)
{
    size_t i = 0;
    long k = 0;
    while (i < n && (s[i] == '0' || s[i] == '.')) i++;
    for (; i < n; i++) k += s[i] != '.';
    return k;
}

/* strtod of the validated number text s[0..p): on a NUL-terminated copy, so text after p (the
 * caller's end may cut a longer run of digits) is never read; a number of 512 bytes or more
 * is read in place (then it must not continue past p, else it is refused: NULL). */
static const char *slow_path(const char *s, const char *p, double *out)
{
    char tmp[512], *q;
    const size_t n = (size_t)(p - s);
    double v;
    errno = 0;
    if (n < sizeof tmp) {
        memcpy(tmp, s, n);
        tmp[n] = '\0';
        v = strtod(tmp, &q);
        if (q != tmp + n) return NULL; /* cannot happen for the validated syntax */
    } else {
        v = strtod(s, &q);
        if (q != p) return NULL;
    }
    *out = v;
    return p;
}

/* Clinger (1990): when the decimal significand m has at most 19 digits and is at most 2^53,
 * and |e| <= 22, both m and 10^|e| are exact doubles and one IEEE multiply or divide gives the
 * correctly rounded value. Everything else (more significant digits, larger exponents) goes
 * to strtod, so the result is always the correctly rounded value of the decimal text: the
 * same double as strtod's, bit for bit (tests/property/prop_io.c). The fast path needs double
 * arithmetic without excess precision (FLT_EVAL_METHOD == 0); otherwise strtod does it all. */
const char *emgss__io_parse_double(const char *p, const char *end, double *out)
{
    const char *s = p, *m0, *m1;
    int neg = 0;
    uint64_t m = 0;
    long nd, e10 = 0;
    if (p < end && (*p == '+' || *p == '-')) { neg = (*p == '-'); p++; }
    m0 = p;
    p = digits(p, end, &m);
    nd = (long)(p - m0);
    if (p < end && *p == '.') {
        const char *f0 = ++p;
        p = digits(p, end, &m);
        e10 = -(long)(p - f0);
        nd -= e10;
    }
    if (nd == 0) return NULL; /* no digit: "", "-", ".", "+.e5" */
    m1 = p;
    if (p < end && (*p == 'e' || *p == 'E')) {
        const char *q = p + 1;
        int eneg = 0;
        long ex = 0;
        if (q < end && (*q == '+' || *q == '-')) { eneg = (*q == '-'); q++; }
        if (q < end && (unsigned)(unsigned char)*q - '0' < 10u) {
            for (; q < end && (unsigned)(unsigned char)*q - '0' < 10u; q++)
                if (ex < 100000) ex = ex * 10 + (*q - '0');
            e10 += eneg ? -ex : ex;
            p = q;
        }
        /* "1e" or "1e+": the number ends before the 'e'; the caller sees a bad field. */
    }
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD == 0
    if (nd <= 19 || significant(m0, (size_t)(m1 - m0)) <= 19) {
        /* m is exact here: at most 19 digits after the leading zeros (which add nothing) */
        if (m == 0) { *out = neg ? -0.0 : 0.0; return p; }
        if (m <= (UINT64_C(1) << 53) && e10 >= -22 && e10 <= 22) {
            double v = (double)m;
            v = e10 >= 0 ? v * pow10_exact[e10] : v / pow10_exact[-e10];
            *out = neg ? -v : v;
            return p;
        }
    }
#else
    (void)pow10_exact; (void)significant; (void)m1;
#endif
    return slow_path(s, p, out);
}
