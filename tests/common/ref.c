/* SPDX-License-Identifier: MIT */
/* ref.c: reference-vector reader for the tests (see ref.h). */
#define _POSIX_C_SOURCE 200809L
#include "ref.h"

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef EMGSS_REF_DIR
#error "EMGSS_REF_DIR must name tests/golden/ref"
#endif

static char *dupstr(const char *s, size_t n)
{
    char *d = malloc(n + 1);
    if (!d) { fprintf(stderr, "out of memory\n"); exit(2); }
    memcpy(d, s, n);
    d[n] = '\0';
    return d;
}

int xt_ref_load(xt_ref *r, const char *name)
{
    char path[512];
    snprintf(path, sizeof path, "%s/%s", EMGSS_REF_DIR, name);
    return xt_ref_load_path(r, path);
}

int xt_ref_load_path(xt_ref *r, const char *path)
{
    memset(r, 0, sizeof *r);
    snprintf(r->path, sizeof r->path, "%s", path);
    FILE *f = fopen(path, "r");
    if (!f) { fprintf(stderr, "%s: %s\n", path, strerror(errno)); return -1; }
    size_t cap = 0, n = 0;
    static char line[1 << 16];
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#') {
            char *p = line + 1;
            while (*p == ' ') p++;
            char *colon = strchr(p, ':');
            if (colon && r->n_keys < XT_REF_MAX_KEYS) {
                char *v = colon + 1;
                while (*v == ' ') v++;
                size_t vl = strlen(v);
                while (vl && (v[vl - 1] == '\n' || v[vl - 1] == '\r')) vl--;
                r->key[r->n_keys] = dupstr(p, (size_t)(colon - p));
                r->val[r->n_keys] = dupstr(v, vl);
                r->n_keys++;
            }
            continue;
        }
        char *p = line, *end;
        size_t in_row = 0;
        for (;;) {
            double v = strtod(p, &end);
            if (end == p) break;
            if (n == cap) {
                cap = cap ? 2 * cap : 1024;
                r->data = realloc(r->data, cap * sizeof *r->data);
                if (!r->data) { fprintf(stderr, "out of memory\n"); exit(2); }
            }
            r->data[n++] = v;
            in_row++;
            p = end;
        }
        if (in_row) {
            if (r->cols == 0) r->cols = in_row;
            else if (r->cols != in_row) {
                fprintf(stderr, "%s: ragged row (%zu values, expected %zu)\n", path, in_row, r->cols);
                fclose(f);
                return -1;
            }
            r->rows++;
        }
    }
    fclose(f);
    const char *rows = xt_ref_get(r, "rows"), *cols = xt_ref_get(r, "cols");
    if (rows && (size_t)atol(rows) != r->rows) {
        fprintf(stderr, "%s: header rows %s, read %zu\n", path, rows, r->rows);
        return -1;
    }
    if (cols && r->rows && (size_t)atol(cols) != r->cols) {
        fprintf(stderr, "%s: header cols %s, read %zu\n", path, cols, r->cols);
        return -1;
    }
    return 0;
}

void xt_ref_free(xt_ref *r)
{
    for (int i = 0; i < r->n_keys; i++) { free(r->key[i]); free(r->val[i]); }
    free(r->data);
    memset(r, 0, sizeof *r);
}

const char *xt_ref_get(const xt_ref *r, const char *key)
{
    for (int i = 0; i < r->n_keys; i++)
        if (strcmp(r->key[i], key) == 0) return r->val[i];
    return NULL;
}

double xt_ref_num(const xt_ref *r, const char *key)
{
    const char *v = xt_ref_get(r, key);
    return v ? strtod(v, NULL) : (double)NAN;
}

void xt_ref_col(const xt_ref *r, size_t j, double *out)
{
    for (size_t i = 0; i < r->rows; i++) out[i] = r->data[i * r->cols + j];
}

size_t xt_parse_list(const char *s, double *out, size_t cap)
{
    size_t n = 0;
    while (*s && n < cap) {
        if ((*s >= '0' && *s <= '9') || *s == '-' || *s == '+' || *s == '.') {
            char *end;
            double v = strtod(s, &end);
            if (end == s) { s++; continue; }
            out[n++] = v;
            s = end;
        } else {
            s++;
        }
    }
    return n;
}

double xt_nw_err(const double *c, const double *r, size_t n, size_t stride_c, size_t stride_r)
{
    double md = 0.0, mr = 0.0;
    for (size_t i = 0; i < n; i++) {
        double d = fabs(c[i * stride_c] - r[i * stride_r]);
        if (!(d <= md)) md = d;  /* NaN propagates as a failure */
        double a = fabs(r[i * stride_r]);
        if (a > mr) mr = a;
    }
    if (isnan(md)) return (double)INFINITY;
    return mr > 0.0 ? md / mr : md;
}

static int cmp_str(const void *a, const void *b)
{
    return strcmp(*(char *const *)a, *(char *const *)b);
}

size_t xt_ref_list(const char *prefix, const char *suffix, char ***names)
{
    DIR *d = opendir(EMGSS_REF_DIR);
    size_t n = 0, cap = 0;
    *names = NULL;
    if (!d) return 0;
    struct dirent *e;
    size_t lp = strlen(prefix), ls = strlen(suffix);
    while ((e = readdir(d))) {
        size_t l = strlen(e->d_name);
        if (l < lp + ls || strncmp(e->d_name, prefix, lp) || strcmp(e->d_name + l - ls, suffix)) continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            *names = realloc(*names, cap * sizeof **names);
            if (!*names) exit(2);
        }
        (*names)[n++] = dupstr(e->d_name, l);
    }
    closedir(d);
    if (n) qsort(*names, n, sizeof **names, cmp_str);
    return n;
}

void xt_ref_list_free(char **names, size_t n)
{
    for (size_t i = 0; i < n; i++) free(names[i]);
    free(names);
}
