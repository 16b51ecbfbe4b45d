/* SPDX-License-Identifier: MIT */
/* status.c: names of the status codes. */
#include "emgss/types.h"

const char *emgss_status_str(emgss_status s)
{
    switch (s) {
    case EMGSS_OK:        return "ok";
    case EMGSS_WREDUCED:  return "reduced order (too few distinct points)";
    case EMGSS_EINVAL:    return "invalid argument or configuration";
    case EMGSS_ESIZE:     return "buffer too small or length mismatch";
    case EMGSS_ENUMERIC:  return "numerical failure (non-finite value or matrix not positive definite)";
    case EMGSS_EUNSTABLE: return "unstable filter design";
    case EMGSS_EMODEL:    return "model callback failed";
    case EMGSS_EIO:       return "input/output error";
    case EMGSS_EPARSE:    return "parse error";
    case EMGSS_ENOMEM:    return "out of memory";
    }
    return "unknown status";
}
