/* SPDX-License-Identifier: MIT */
/* xt.h: the test harness (about 100 lines): checks that count failures and report file:line. */
#ifndef EMGSS_XT_H
#define EMGSS_XT_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

extern int xt_failures;  /* defined once per test program by XT_MAIN */
extern int xt_checks;

#define XT_MAIN_DEFS int xt_failures = 0; int xt_checks = 0;

#define XT_CHECK(cond) do { xt_checks++; if (!(cond)) { xt_failures++; \
    fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); } } while (0)

#define XT_CHECK_MSG(cond, ...) do { xt_checks++; if (!(cond)) { xt_failures++; \
    fprintf(stderr, "%s:%d: CHECK failed: %s: ", __FILE__, __LINE__, #cond); \
    fprintf(stderr, __VA_ARGS__); fputc('\n', stderr); } } while (0)

/* Fatal: stop the test program (the rest would only crash or mislead). */
#define XT_REQUIRE(cond) do { xt_checks++; if (!(cond)) { \
    fprintf(stderr, "%s:%d: REQUIRE failed: %s\n", __FILE__, __LINE__, #cond); exit(1); } } while (0)

#define XT_EQ_INT(a, b) do { long long xa_ = (long long)(a), xb_ = (long long)(b); xt_checks++; \
    if (xa_ != xb_) { xt_failures++; fprintf(stderr, "%s:%d: %s == %s failed: %lld != %lld\n", \
    __FILE__, __LINE__, #a, #b, xa_, xb_); } } while (0)

/* |a-b| <= abs_tol + rel_tol*|b|; NaN never passes. */
#define XT_NEAR(a, b, abs_tol, rel_tol) do { double xa_ = (double)(a), xb_ = (double)(b); \
    xt_checks++; if (!(fabs(xa_ - xb_) <= (abs_tol) + (rel_tol) * fabs(xb_))) { xt_failures++; \
    fprintf(stderr, "%s:%d: %s ~ %s failed: %.17g vs %.17g (diff %.3g)\n", __FILE__, __LINE__, \
    #a, #b, xa_, xb_, fabs(xa_ - xb_)); } } while (0)

/* Element-wise XT_NEAR over n values; reports the worst index. */
#define XT_ARRAY_NEAR(a, b, n, abs_tol, rel_tol) do { size_t xi_, xw_ = 0; double xd_ = -1.0; \
    int xbad_ = 0; xt_checks++; for (xi_ = 0; xi_ < (size_t)(n); xi_++) { \
      double xa_ = (double)(a)[xi_], xb_ = (double)(b)[xi_], d_ = fabs(xa_ - xb_); \
      if (!(d_ <= (abs_tol) + (rel_tol) * fabs(xb_))) { xbad_ = 1; if (!(d_ <= xd_)) { xd_ = d_; xw_ = xi_; } } } \
    if (xbad_) { xt_failures++; fprintf(stderr, "%s:%d: %s ~ %s failed at [%zu]: %.17g vs %.17g\n", \
      __FILE__, __LINE__, #a, #b, xw_, (double)(a)[xw_], (double)(b)[xw_]); } } while (0)

/* Signal-to-noise ratio of a against reference b, in dB. */
static inline double xt_snr_db(const double *a, const double *b, size_t n)
{
    double s = 0.0, e = 0.0;
    for (size_t i = 0; i < n; i++) { s += b[i] * b[i]; e += (a[i] - b[i]) * (a[i] - b[i]); }
    if (e == 0.0) return 400.0;
    return 10.0 * log10(s / e);
}

#define XT_SNR_DB(a, b, n, min_db) do { double xs_ = xt_snr_db((a), (b), (n)); xt_checks++; \
    if (!(xs_ >= (min_db))) { xt_failures++; fprintf(stderr, "%s:%d: SNR %.1f dB < %.1f dB\n", \
    __FILE__, __LINE__, xs_, (double)(min_db)); } } while (0)

/* End of main: print the summary line ctest shows and return the exit code. */
#define XT_DONE() (printf("%d checks, %d failed\n", xt_checks, xt_failures), xt_failures ? 1 : 0)

#endif
