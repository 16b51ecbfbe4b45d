/* SPDX-License-Identifier: MIT */
/* io_manifest.c: the trial manifest (one CSV row per trial), paths relative to its folder. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "io_internal.h"

static int is_blank(int c) { return c == ' ' || c == '\t'; }

char *emgss_io_path_join(const char *dir, const char *rel)
{
    size_t dn, rn;
    char *s;
    if (!rel) return NULL;
    rn = strlen(rel);
    if (rel[0] == '/' || !dir || !dir[0] || strcmp(dir, ".") == 0) return emgss__io_strndup(rel, rn);
    dn = strlen(dir);
    s = malloc(dn + rn + 2);
    if (!s) return NULL;
    memcpy(s, dir, dn);
    if (dir[dn - 1] != '/') s[dn++] = '/';
    memcpy(s + dn, rel, rn + 1);
    return s;
}

typedef struct fieldv {
    char  **v;
    size_t *col;  /* 1-based byte column of each field */
    size_t  n, cap;
} fieldv;

static void fieldv_free(fieldv *f)
{
    for (size_t i = 0; i < f->n; i++) free(f->v[i]);
    free(f->v);
    free(f->col);
    memset(f, 0, sizeof *f);
}

/* Splits one line on d with "quoted" fields ("" inside quotes is a quote). Fields are trimmed
 * of blanks outside quotes. Returns 0 ok, -1 out of memory, or the 1-based column of an
 * unterminated quote / text after a closing quote. */
static long split_line(const char *s, size_t n, char d, fieldv *f)
{
    size_t i = 0;
    f->n = 0;
    for (;;) {
        size_t start, cap = 16, k = 0;
        char *o = malloc(cap);
        if (!o) return -1;
        while (i < n && is_blank((unsigned char)s[i]) && s[i] != d) i++;
        start = i;
        if (i < n && s[i] == '"') {
            i++;
            for (;;) {
                if (i >= n) { free(o); return (long)start + 1; }
                if (s[i] == '"') {
                    if (i + 1 < n && s[i + 1] == '"') { i += 2; if (k + 2 > cap) { char *t = realloc(o, cap *= 2); if (!t) { free(o); return -1; } o = t; } o[k++] = '"'; continue; }
                    i++;
                    break;
                }
                if (k + 2 > cap) { char *t = realloc(o, cap *= 2); if (!t) { free(o); return -1; } o = t; }
                o[k++] = s[i++];
            }
            while (i < n && is_blank((unsigned char)s[i]) && s[i] != d) i++;
            if (i < n && s[i] != d) { free(o); return (long)i + 1; }
        } else {
            size_t e;
            while (i < n && s[i] != d) {
                if (k + 2 > cap) { char *t = realloc(o, cap *= 2); if (!t) { free(o); return -1; } o = t; }
                o[k++] = s[i++];
            }
            e = k;
            while (e > 0 && is_blank((unsigned char)o[e - 1])) e--;
            k = e;
        }
        o[k] = '\0';
        if (f->n == f->cap) {
            size_t nc = f->cap ? 2 * f->cap : 8;
            char **nv = realloc(f->v, nc * sizeof *nv);
            size_t *ncol;
            if (!nv) { free(o); return -1; }
            f->v = nv;
            ncol = realloc(f->col, nc * sizeof *ncol);
            if (!ncol) { free(o); return -1; }
            f->col = ncol;
            f->cap = nc;
        }
        f->v[f->n] = o;
        f->col[f->n] = start + 1;
        f->n++;
        if (i >= n) break;
        i++; /* delimiter */
    }
    return 0;
}

static int skip_line(const char *s, size_t n)
{
    size_t i = 0;
    while (i < n && is_blank((unsigned char)s[i])) i++;
    return i == n || s[i] == '#';
}

static size_t find_col(const fieldv *h, const char *name)
{
    for (size_t j = 0; j < h->n; j++)
        if (emgss__io_name_eq(h->v[j], strlen(h->v[j]), name)) return j;
    return EMGSS_IO_NO_COL;
}

static int parse_num_field(const char *s, double *v)
{
    const char *e = s + strlen(s);
    const char *q = emgss__io_parse_double(s, e, v);
    return q && q == e && isfinite(*v);
}

void emgss_io_manifest_free(emgss_io_manifest *m)
{
    if (!m) return;
    for (size_t i = 0; i < m->n_trials; i++) {
        emgss_io_trial *t = &m->trials[i];
        free(t->emg_path);
        free(t->angle_path);
        free(t->joint);
        free(t->angle_unit);
        if (t->fields) for (size_t j = 0; j < m->n_cols; j++) free(t->fields[j]);
        free(t->fields);
    }
    free(m->trials);
    if (m->names) for (size_t j = 0; j < m->n_cols; j++) free(m->names[j]);
    free(m->names);
    free(m->dir);
    memset(m, 0, sizeof *m);
}

const char *emgss_io_manifest_get(const emgss_io_manifest *m, size_t i, const char *name)
{
    if (!m || i >= m->n_trials || !name) return NULL;
    for (size_t j = 0; j < m->n_cols; j++)
        if (emgss__io_name_eq(m->names[j], strlen(m->names[j]), name)) return m->trials[i].fields[j];
    return NULL;
}

/* Column indices of the known columns (EMGSS_IO_NO_COL when absent). */
typedef struct manifest_cols {
    size_t emg, ang, load, fs, joint, unit;
} manifest_cols;

static emgss_status oom_error(emgss_io_err *err, const char *path)
{
    emgss__io_errf(err, path, 0, 0, "out of memory");
    return EMGSS_ENOMEM;
}

/* The header row (the first line that is not blank or a comment): the delimiter, the column
 * names (into m), the known columns (into mc). */
static emgss_status read_header(emgss_io_reader *lr, const char *path, emgss_io_manifest *m, manifest_cols *mc,
                                char *d, size_t *header_line, emgss_io_err *err)
{
    char *line;
    size_t len, lineno;
    fieldv h;
    long bad;
    emgss_status st = EMGSS_OK;
    for (;;) {
        st = emgss__io_lines_next(lr, &line, &len, &lineno, err);
        if (st != EMGSS_OK) return st;
        if (!line) {
            emgss__io_errf(err, path, 0, 0, lr->next_line_no == 1 ? "empty file"
                           : "no header row (expected emg_file,angle_file,load_kg)");
            return EMGSS_EPARSE;
        }
        if (!skip_line(line, len)) break;
    }
    *header_line = lineno;
    *d = ',';
    if (!memchr(line, ',', len)) {
        if (memchr(line, ';', len)) *d = ';';
        else if (memchr(line, '\t', len)) *d = '\t';
    }
    memset(&h, 0, sizeof h);
    bad = split_line(line, len, *d, &h);
    if (bad < 0) {
        st = oom_error(err, path);
    } else if (bad > 0) {
        emgss__io_errf(err, path, lineno, (size_t)bad, "unbalanced double quote");
        st = EMGSS_EPARSE;
    } else {
        mc->emg = find_col(&h, "emg_file");
        mc->ang = find_col(&h, "angle_file");
        mc->load = find_col(&h, "load_kg");
        mc->fs = find_col(&h, "fs_hz");
        mc->joint = find_col(&h, "joint");
        mc->unit = find_col(&h, "angle_unit");
        if (mc->emg == EMGSS_IO_NO_COL || mc->ang == EMGSS_IO_NO_COL || mc->load == EMGSS_IO_NO_COL) {
            emgss__io_errf(err, path, lineno, 1,
                           "the header row must name the columns emg_file, angle_file and load_kg; missing:%s%s%s",
                           mc->emg == EMGSS_IO_NO_COL ? " emg_file" : "", mc->ang == EMGSS_IO_NO_COL ? " angle_file" : "",
                           mc->load == EMGSS_IO_NO_COL ? " load_kg" : "");
            st = EMGSS_EPARSE;
        }
        for (size_t j = 0; j < h.n && st == EMGSS_OK; j++) {
            for (size_t i = 0; i < j; i++) {
                if (emgss__io_name_eq(h.v[i], strlen(h.v[i]), h.v[j])) {
                    emgss__io_errf(err, path, lineno, h.col[j], "column '%s' appears twice in the header", h.v[j]);
                    st = EMGSS_EPARSE;
                    break;
                }
            }
        }
    }
    if (st == EMGSS_OK) {
        m->n_cols = h.n;
        m->names = h.v;
        h.v = NULL;
        h.n = 0;
    }
    fieldv_free(&h);
    return st;
}

/* The known fields of trial t (its raw fields already in t->fields; f: their columns). */
static emgss_status take_trial_fields(emgss_io_trial *t, const manifest_cols *mc, const fieldv *f, const char *dir,
                                      const char *path, size_t lineno, emgss_io_err *err)
{
    double v;
    if (!t->fields[mc->emg][0]) {
        emgss__io_errf(err, path, lineno, f->col[mc->emg], "empty emg_file");
        return EMGSS_EPARSE;
    }
    t->emg_path = emgss_io_path_join(dir, t->fields[mc->emg]);
    if (!t->emg_path) return oom_error(err, path);
    if (t->fields[mc->ang][0]) {
        t->angle_path = emgss_io_path_join(dir, t->fields[mc->ang]);
        if (!t->angle_path) return oom_error(err, path);
    }
    if (!parse_num_field(t->fields[mc->load], &v) || v < 0.0) {
        emgss__io_errf(err, path, lineno, f->col[mc->load], "load_kg must be a finite number >= 0, found \"%.40s\"",
                       t->fields[mc->load]);
        return EMGSS_EPARSE;
    }
    t->load_kg = v;
    if (mc->fs != EMGSS_IO_NO_COL && t->fields[mc->fs][0]) {
        if (!parse_num_field(t->fields[mc->fs], &v) || !(v > 0.0)) {
            emgss__io_errf(err, path, lineno, f->col[mc->fs], "fs_hz must be a number > 0, found \"%.40s\"",
                           t->fields[mc->fs]);
            return EMGSS_EPARSE;
        }
        t->fs_hz = v;
    }
    if (mc->joint != EMGSS_IO_NO_COL && t->fields[mc->joint][0]) {
        t->joint = emgss__io_strndup(t->fields[mc->joint], strlen(t->fields[mc->joint]));
        if (!t->joint) return oom_error(err, path);
    }
    if (mc->unit != EMGSS_IO_NO_COL && t->fields[mc->unit][0]) {
        const char *u = t->fields[mc->unit];
        if (!emgss__io_name_eq(u, strlen(u), "deg") && !emgss__io_name_eq(u, strlen(u), "rad")) {
            emgss__io_errf(err, path, lineno, f->col[mc->unit], "angle_unit must be deg or rad, found \"%.40s\"", u);
            return EMGSS_EPARSE;
        }
        t->angle_unit = emgss__io_strndup(u[0] == 'd' || u[0] == 'D' ? "deg" : "rad", 3);
        if (!t->angle_unit) return oom_error(err, path);
    }
    return EMGSS_OK;
}

/* One trial row (split into f): appended to m, its fields taken. */
static emgss_status add_trial(emgss_io_manifest *m, size_t *cap, fieldv *f, const manifest_cols *mc,
                              const char *path, size_t lineno, emgss_io_err *err)
{
    emgss_io_trial *t;
    if (m->n_trials == *cap) {
        size_t nc = *cap ? 2 * *cap : 16;
        emgss_io_trial *nt = realloc(m->trials, nc * sizeof *nt);
        if (!nt) return oom_error(err, path);
        m->trials = nt;
        *cap = nc;
    }
    t = &m->trials[m->n_trials++];
    memset(t, 0, sizeof *t);
    t->line = lineno;
    t->fields = malloc(f->n * sizeof *t->fields);
    if (!t->fields) return oom_error(err, path);
    for (size_t j = 0; j < f->n; j++) { t->fields[j] = f->v[j]; f->v[j] = NULL; }
    return take_trial_fields(t, mc, f, m->dir, path, lineno, err);
}

/* The trial rows after the header, up to the end of the file. */
static emgss_status read_trials(emgss_io_reader *lr, const char *path, emgss_io_manifest *m, const manifest_cols *mc,
                                char d, size_t header_line, emgss_io_err *err)
{
    char *line;
    size_t len, lineno, cap = 0;
    fieldv f;
    emgss_status st = EMGSS_OK;
    memset(&f, 0, sizeof f);
    for (;;) {
        long bad;
        st = emgss__io_lines_next(lr, &line, &len, &lineno, err);
        if (st != EMGSS_OK || !line) break;
        if (skip_line(line, len)) continue;
        fieldv_free(&f);
        bad = split_line(line, len, d, &f);
        if (bad < 0) { st = oom_error(err, path); break; }
        if (bad > 0) {
            emgss__io_errf(err, path, lineno, (size_t)bad, "unbalanced double quote or text after a closing quote");
            st = EMGSS_EPARSE;
            break;
        }
        if (f.n != m->n_cols) {
            emgss__io_errf(err, path, lineno, f.n > m->n_cols ? f.col[m->n_cols] : len + 1,
                           "ragged row: %zu fields where the header (line %zu) has %zu", f.n, header_line, m->n_cols);
            st = EMGSS_EPARSE;
            break;
        }
        if ((st = add_trial(m, &cap, &f, mc, path, lineno, err)) != EMGSS_OK) break;
    }
    fieldv_free(&f);
    if (st == EMGSS_OK && m->n_trials == 0) {
        emgss__io_errf(err, path, 0, 0, "no trial rows after the header");
        st = EMGSS_EPARSE;
    }
    return st;
}

emgss_status emgss_io_manifest_read(const char *path, emgss_io_manifest *m, emgss_io_err *err)
{
    emgss_io_reader lr;
    emgss_status st;
    manifest_cols mc;
    size_t header_line = 0;
    char d = ',';
    memset(m, 0, sizeof *m);
    memset(&mc, 0, sizeof mc);
    st = emgss__io_lines_open(&lr, path, 0, err);
    if (st != EMGSS_OK) { emgss_io_reader_close(&lr); return st; }
    {
        const char *slash = strrchr(path, '/');
        m->dir = slash ? emgss__io_strndup(path, slash == path ? 1 : (size_t)(slash - path))
                       : emgss__io_strndup(".", 1);
    }
    if (!m->dir) st = oom_error(err, path);
    if (st == EMGSS_OK) st = read_header(&lr, path, m, &mc, &d, &header_line, err);
    if (st == EMGSS_OK) st = read_trials(&lr, path, m, &mc, d, header_line, err);
    emgss_io_reader_close(&lr);
    return st;
}
