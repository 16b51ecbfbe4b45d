/* SPDX-License-Identifier: MIT */
/* calib_alloc.c: the calibration's allocations (calib_internal.h); alone in its file so a test can replace it. */
#include <stdint.h>
#include <stdlib.h>

#include "calib_internal.h"

void *emgss__calib_malloc(size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size) return NULL;
    return malloc(n && size ? n * size : 1);
}

void *emgss__calib_calloc(size_t n, size_t size)
{
    if (size && n > SIZE_MAX / size) return NULL;
    return calloc(n ? n : 1, size ? size : 1);
}
