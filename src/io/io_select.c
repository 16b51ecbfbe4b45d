/* SPDX-License-Identifier: MIT */
/* io_select.c: column lists from user strings, and time alignment by linear interpolation. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "io_internal.h"

static int is_blank(int c) { return c == ' ' || c == '\t'; }
static int is_digit(int c) { return c >= '0' && c <= '9'; }

/* Appends "1 'RF', 2 'BF', ..." to msg (truncated with "..."). */
static void list_cols(char *msg, size_t cap, const char *const *names, size_t n_cols)
{
    size_t k = strlen(msg);
    for (size_t j = 0; j < n_cols && k + 8 < cap; j++) {
        int w;
        if (names && names[j] && names[j][0])
            w = snprintf(msg + k, cap - k, "%s%zu '%s'", j ? ", " : "", j + 1, names[j]);
        else
            w = snprintf(msg + k, cap - k, "%s%zu", j ? ", " : "", j + 1);
        if (w < 0 || (size_t)w >= cap - k) {
            if (cap > 5) strcpy(msg + cap - 5, "...");
            return;
        }
        k += (size_t)w;
    }
}

/* Parses an unsigned decimal in s[0..n) (no sign). */
static int parse_index(const char *s, size_t n, size_t *out)
{
    size_t v = 0;
    if (n == 0 || n > 18) return 0;
    for (size_t i = 0; i < n; i++) {
        if (!is_digit((unsigned char)s[i])) return 0;
        v = v * 10 + (size_t)(s[i] - '0');
    }
    *out = v;
    return 1;
}

emgss_status emgss_io_select(const char *spec, const char *label, const char *const *names,
                             size_t n_cols, size_t *idx, size_t cap, size_t *n_idx,
                             emgss_io_err *err)
{
    const char *p = spec;
    size_t k = 0;
    if (n_idx) *n_idx = 0;
    if (!label) label = "";
    if (!spec || !idx || !n_idx) {
        emgss__io_errf(err, label, 0, 0, "no column list given");
        return EMGSS_EINVAL;
    }
    for (;;) {
        const char *f = p, *e;
        size_t a, b, pos;
        const char *dash = NULL;
        while (*p && *p != ',') p++;
        e = p;
        while (f < e && is_blank((unsigned char)*f)) f++;
        while (e > f && is_blank((unsigned char)e[-1])) e--;
        pos = (size_t)(f - spec) + 1;
        if (f == e) {
            emgss__io_errf(err, label, 0, pos, "empty item at character %zu of \"%s\"", pos, spec);
            return EMGSS_EINVAL;
        }
        for (const char *q = f; q < e; q++) if (*q == '-') { dash = q; break; }
        if (parse_index(f, (size_t)(e - f), &a)) {
            b = a;
        } else if (dash && dash > f) {
            const char *l0 = f, *l1 = dash, *r0 = dash + 1, *r1 = e;
            while (l1 > l0 && is_blank((unsigned char)l1[-1])) l1--;
            while (r0 < r1 && is_blank((unsigned char)*r0)) r0++;
            if (parse_index(l0, (size_t)(l1 - l0), &a) && parse_index(r0, (size_t)(r1 - r0), &b)) {
                if (b < a) {
                    emgss__io_errf(err, label, 0, pos, "range \"%.*s\" runs backwards", (int)(e - f), f);
                    return EMGSS_EINVAL;
                }
            } else {
                goto by_name;
            }
        } else {
        by_name:
            a = EMGSS_IO_NO_COL;
            for (size_t j = 0; j < n_cols && names; j++) {
                if (names[j] && names[j][0] && emgss__io_name_eq(f, (size_t)(e - f), names[j])) { a = j + 1; break; }
            }
            if (a == EMGSS_IO_NO_COL) {
                emgss__io_errf(err, label, 0, pos, "no column named '%.*s'; columns: ", (int)(e - f), f);
                if (err) list_cols(err->message, sizeof err->message, names, n_cols);
                return EMGSS_EINVAL;
            }
            b = a;
        }
        if (a < 1 || b > n_cols) {
            emgss__io_errf(err, label, 0, pos, "column %zu is out of range: the file has %zu columns: ",
                           a < 1 ? a : b, n_cols);
            if (err) list_cols(err->message, sizeof err->message, names, n_cols);
            return EMGSS_EINVAL;
        }
        for (size_t c = a; c <= b; c++) {
            for (size_t i = 0; i < k; i++) {
                if (idx[i] == c - 1) {
                    emgss__io_errf(err, label, 0, pos, "column %zu is selected twice in \"%s\"", c, spec);
                    return EMGSS_EINVAL;
                }
            }
            if (k >= cap) {
                emgss__io_errf(err, label, 0, pos, "more than %zu columns selected", cap);
                return EMGSS_ESIZE;
            }
            idx[k++] = c - 1;
        }
        if (!*p) break;
        p++;
    }
    *n_idx = k;
    return EMGSS_OK;
}

/* ------------------------------------------------------------------------ interpolation */

emgss_status emgss_io_interp(const double *t_src, const double *y_src, size_t n_src, size_t n_ch,
                             const double *t_dst, size_t n_dst, double *y_dst,
                             size_t *first, size_t *count, emgss_io_err *err)
{
    size_t i, j = 0, f = n_dst, c = 0;
    if (first) *first = 0;
    if (count) *count = 0;
    if (!t_src || !y_src || !t_dst || (!y_dst && n_dst) || n_src < 1 || n_dst < 1) {
        emgss__io_errf(err, "", 0, 0, "interpolation needs at least one source and one destination row");
        return EMGSS_EINVAL;
    }
    for (i = 0; i < n_src; i++) {
        if (!isfinite(t_src[i]) || (i > 0 && !(t_src[i] > t_src[i - 1]))) {
            emgss__io_errf(err, "", 0, 0, "source time at row %zu (%.9g s) is %s", i + 1, t_src[i],
                           isfinite(t_src[i]) ? "not after the previous row's" : "not finite");
            return EMGSS_EINVAL;
        }
    }
    for (i = 0; i < n_dst; i++) {
        if (!isfinite(t_dst[i]) || (i > 0 && t_dst[i] < t_dst[i - 1])) {
            emgss__io_errf(err, "", 0, 0, "destination time at row %zu (%.9g s) is %s", i + 1, t_dst[i],
                           isfinite(t_dst[i]) ? "before the previous row's" : "not finite");
            return EMGSS_EINVAL;
        }
    }
    if (t_dst[n_dst - 1] < t_src[0] || t_dst[0] > t_src[n_src - 1]) {
        emgss__io_errf(err, "", 0, 0, "time ranges do not overlap: source %.9g..%.9g s, destination %.9g..%.9g s",
                       t_src[0], t_src[n_src - 1], t_dst[0], t_dst[n_dst - 1]);
        return EMGSS_EINVAL;
    }
    for (i = 0; i < n_dst; i++) {
        double t = t_dst[i];
        double *o = y_dst + i * n_ch;
        if (t < t_src[0] || t > t_src[n_src - 1]) {
            for (size_t k = 0; k < n_ch; k++) o[k] = (double)NAN;
            continue;
        }
        while (j + 1 < n_src && t_src[j + 1] < t) j++;
        if (f == n_dst) f = i;
        c++;
        if (t == t_src[j] || j + 1 >= n_src) {
            memcpy(o, y_src + j * n_ch, n_ch * sizeof *o);
        } else if (t == t_src[j + 1]) {
            memcpy(o, y_src + (j + 1) * n_ch, n_ch * sizeof *o);
        } else {
            double w = (t - t_src[j]) / (t_src[j + 1] - t_src[j]);
            const double *ya = y_src + j * n_ch, *yb = ya + n_ch;
            for (size_t k = 0; k < n_ch; k++) o[k] = ya[k] + w * (yb[k] - ya[k]);
        }
    }
    if (first) *first = f;
    if (count) *count = c;
    return EMGSS_OK;
}

/* ------------------------------------------------------------------------ streaming align */

static emgss_status align_read(emgss_io_align *a, double *dst, int *have, emgss_io_err *err)
{
    const double *row;
    emgss_status st = emgss_io_reader_next(a->src, &row, err);
    if (st != EMGSS_OK) return st;
    if (!row) { *have = 0; return EMGSS_OK; }
    if (!isfinite(row[a->tcol])) {
        emgss__io_errf(err, a->src->path_only.path, a->src->line, 0, "time is not finite");
        return EMGSS_EPARSE;
    }
    memcpy(dst, row, a->n_cols * sizeof *dst);
    *have = 1;
    return EMGSS_OK;
}

emgss_status emgss_io_align_init(emgss_io_align *a, emgss_io_reader *src, size_t tcol,
                                 emgss_io_err *err)
{
    emgss_status st;
    memset(a, 0, sizeof *a);
    if (!src || !src->row || tcol >= src->n_cols) {
        emgss__io_errf(err, src ? src->path_only.path : "", 0, 0, "time column out of range");
        return EMGSS_EINVAL;
    }
    a->src = src;
    a->tcol = tcol;
    a->n_cols = src->n_cols;
    a->a = malloc(a->n_cols * sizeof *a->a);
    a->b = malloc(a->n_cols * sizeof *a->b);
    if (!a->a || !a->b) {
        emgss__io_errf(err, src->path_only.path, 0, 0, "out of memory");
        return EMGSS_ENOMEM;
    }
    st = align_read(a, a->a, &a->have_a, err);
    if (st != EMGSS_OK) return st;
    if (!a->have_a) {
        emgss__io_errf(err, src->path_only.path, 0, 0, "no data rows");
        return EMGSS_EPARSE;
    }
    a->t_first = a->a[tcol];
    st = align_read(a, a->b, &a->have_b, err);
    if (st != EMGSS_OK) return st;
    if (a->have_b && !(a->b[tcol] > a->a[tcol])) {
        emgss__io_errf(err, src->path_only.path, src->line, 0,
                       "time %.9g s is not after the previous row's %.9g s", a->b[tcol], a->a[tcol]);
        return EMGSS_EPARSE;
    }
    return EMGSS_OK;
}

emgss_status emgss_io_align_at(emgss_io_align *a, double t_s, double *out, int *inside,
                               emgss_io_err *err)
{
    size_t tc = a->tcol, n = a->n_cols;
    *inside = 0;
    if (!isfinite(t_s) || (a->started && t_s < a->t_last)) {
        emgss__io_errf(err, a->src->path_only.path, 0, 0,
                       "alignment time %.9g s is %s", t_s, isfinite(t_s) ? "decreasing" : "not finite");
        return EMGSS_EINVAL;
    }
    a->started = 1;
    a->t_last = t_s;
    while (a->have_b && a->b[tc] < t_s) {
        double *tmp = a->a;
        emgss_status st;
        a->a = a->b;
        a->b = tmp;
        st = align_read(a, a->b, &a->have_b, err);
        if (st != EMGSS_OK) return st;
        if (a->have_b && !(a->b[tc] > a->a[tc])) {
            emgss__io_errf(err, a->src->path_only.path, a->src->line, 0,
                           "time %.9g s is not after the previous row's %.9g s", a->b[tc], a->a[tc]);
            return EMGSS_EPARSE;
        }
    }
    if (t_s < a->a[tc] || (!a->have_b && t_s > a->a[tc])) {
        for (size_t k = 0; k < n; k++) out[k] = (double)NAN;
        return EMGSS_OK;
    }
    *inside = 1;
    if (t_s == a->a[tc] || !a->have_b) {
        memcpy(out, a->a, n * sizeof *out);
    } else if (t_s == a->b[tc]) {
        memcpy(out, a->b, n * sizeof *out);
    } else {
        double w = (t_s - a->a[tc]) / (a->b[tc] - a->a[tc]);
        for (size_t k = 0; k < n; k++) out[k] = a->a[k] + w * (a->b[k] - a->a[k]);
    }
    out[tc] = t_s;
    return EMGSS_OK;
}

void emgss_io_align_free(emgss_io_align *a)
{
    if (!a) return;
    free(a->a);
    free(a->b);
    a->a = a->b = NULL;
}
