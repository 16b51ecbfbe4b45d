/* SPDX-License-Identifier: MIT */
/* attr.h: function attributes shared by the core's modules (internal). */
#ifndef EMGSS_INTERNAL_ATTR_H
#define EMGSS_INTERNAL_ATTR_H

/* EMGSS_COLD marks code that runs at init, not per sample or frame (filter design, config
 * checks, object set-up): GCC and clang optimise it for size and keep it out of the hot text.
 * It keeps the Cortex-M4F image under its flash budget at -O2 (docs/performance.md); the
 * results are the same (no value-changing optimisation is involved). */
#if defined(__GNUC__)
#define EMGSS_COLD __attribute__((cold))
#else
#define EMGSS_COLD
#endif

/* EMGSS_NOINLINE keeps a function's locals out of its callers' frames: for init-time steps
 * whose stack would otherwise add up along the deepest path (estimator.c's checks). */
#if defined(__GNUC__)
#define EMGSS_NOINLINE __attribute__((noinline))
#else
#define EMGSS_NOINLINE
#endif

/* EMGSS_INLINE: a kernel written for constant parameters (block widths, flags) that must be
 * inlined into each caller to become the specialised loop, also at -Os (where GCC otherwise
 * keeps one copy and tests the parameters per element: linalg.c's row updates and solves). */
#if defined(__GNUC__)
#define EMGSS_INLINE inline __attribute__((always_inline))
#else
#define EMGSS_INLINE inline
#endif

#endif
