/* SPDX-License-Identifier: MIT */
/* internal/check.h: EMGSS_ASSERT for caller bugs on hot paths (assert in Debug, nothing in
 * Release, or the firmware's own trap when it defines EMGSS_TRAP). */
#ifndef EMGSS_INTERNAL_CHECK_H
#define EMGSS_INTERNAL_CHECK_H

#if defined(EMGSS_TRAP)
#define EMGSS_ASSERT(c) do { if (!(c)) { EMGSS_TRAP(); } } while (0)
#elif defined(NDEBUG)
#define EMGSS_ASSERT(c) ((void)0)
#else
#include <assert.h>
#define EMGSS_ASSERT(c) assert(c)
#endif

#endif
