/* SPDX-License-Identifier: MIT */
/* ref.h: reader for the reference vectors (format refgen-1, tests/golden/ref/README.md) and
 * the comparison kinds of their manifest (abs, rel, nw). Test code only: it allocates. */
#ifndef EMGSS_TEST_REF_H
#define EMGSS_TEST_REF_H

#include <stddef.h>

#define XT_REF_MAX_KEYS 64

typedef struct xt_ref {
    char path[512];
    size_t rows, cols;
    double *data;                 /* rows*cols, row-major; NaN-free as written by the generator */
    int n_keys;
    char *key[XT_REF_MAX_KEYS];   /* header "# key: value" pairs, in file order */
    char *val[XT_REF_MAX_KEYS];
} xt_ref;

/** Load tests/golden/ref/<name> (EMGSS_REF_DIR). Returns 0, or -1 with a message on stderr. */
int xt_ref_load(xt_ref *r, const char *name);
/** Load any file by path. */
int xt_ref_load_path(xt_ref *r, const char *path);
void xt_ref_free(xt_ref *r);
/** Header value of key, or NULL. */
const char *xt_ref_get(const xt_ref *r, const char *key);
/** Header value parsed as a double (NaN when missing). */
double xt_ref_num(const xt_ref *r, const char *key);
/** Element (i, j). */
static inline double xt_ref_at(const xt_ref *r, size_t i, size_t j) { return r->data[i * r->cols + j]; }
/** Copy column j into out[rows]. */
void xt_ref_col(const xt_ref *r, size_t j, double *out);

/** Parse a list of numbers ("[1, 2, 3]", "diag[1, 2]" or "1 2 3") into out; returns count. */
size_t xt_parse_list(const char *s, double *out, size_t cap);

/** max|c-r| (over n) divided by max|r|: the normwise error of the manifest's `nw` kind. */
double xt_nw_err(const double *c, const double *r, size_t n, size_t stride_c, size_t stride_r);

/** List the reference files whose name starts with prefix and ends with suffix; returns count,
 *  names[i] malloc'd (free with xt_ref_list_free). */
size_t xt_ref_list(const char *prefix, const char *suffix, char ***names);
void xt_ref_list_free(char **names, size_t n);

#endif
