/* SPDX-License-Identifier: MIT */
/* io_internal.h: helpers shared by the emgss_io sources (not installed). */
#ifndef EMGSS_IO_INTERNAL_H
#define EMGSS_IO_INTERNAL_H

#include <stdarg.h>
#include "emgss/io.h"

#if defined(__GNUC__)
#define EMGSS__PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define EMGSS__PRINTF(a, b)
#endif

/** Fills err (if not NULL) with path, line, column and a printf-style message. */
void emgss__io_errf(emgss_io_err *err, const char *path, size_t line, size_t col,
                    const char *fmt, ...) EMGSS__PRINTF(5, 6);

/** Exact decimal parser (parse_num.c): [+-]digits[.digits][(e|E)[+-]digits] (or .digits).
 *  Returns the end of the number, or NULL when p does not start a number. *out is the
 *  correctly rounded value, bit-identical to strtod's (Clinger's fast path when m <= 2^53 with
 *  at most 19 significant digits and |exponent| <= 22, else strtod on a copy of the number).
 *  Nothing at or after end is read, except by a number of 512 bytes or more, which must then
 *  not continue past end (else NULL). */
const char *emgss__io_parse_double(const char *p, const char *end, double *out);

/** Opens r's file for line reading only (no header/data logic). */
emgss_status emgss__io_lines_open(emgss_io_reader *r, const char *path, size_t max_line,
                                  emgss_io_err *err);
/** Next line: *line (NUL-terminated, without CR/LF; the first line without BOM), *len, *lineno.
 *  *line == NULL at end of file. Errors: line over the cap, NUL byte, read error. */
emgss_status emgss__io_lines_next(emgss_io_reader *r, char **line, size_t *len, size_t *lineno,
                                  emgss_io_err *err);

/** ASCII case-insensitive equality of s[0..n) (blank-trimmed) and the NUL-terminated t. */
int emgss__io_name_eq(const char *s, size_t n, const char *t);

/** strdup of s[0..n). */
char *emgss__io_strndup(const char *s, size_t n);

#endif
