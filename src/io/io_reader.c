/* SPDX-License-Identifier: MIT */
/* io_reader.c: streaming delimited-text and OpenSim .sto reader (numbers: parse_num.c). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include "io_internal.h"

/* ---------------------------------------------------------------- errors and small helpers */

void emgss__io_errf(emgss_io_err *err, const char *path, size_t line, size_t col,
                    const char *fmt, ...)
{
    va_list ap;
    if (!err) return;
    if (path != err->path) snprintf(err->path, sizeof err->path, "%s", path ? path : "");
    err->line = line;
    err->column = col;
    va_start(ap, fmt);
    vsnprintf(err->message, sizeof err->message, fmt, ap);
    va_end(ap);
}

void emgss_io_err_clear(emgss_io_err *e)
{
    if (!e) return;
    e->path[0] = '\0';
    e->line = 0;
    e->column = 0;
    e->message[0] = '\0';
}

int emgss_io_err_format(const emgss_io_err *e, char *buf, size_t len)
{
    if (!e) return snprintf(buf, len, "(no error)");
    if (e->path[0] == '\0') {
        if (e->line && e->column) return snprintf(buf, len, "%zu:%zu: %s", e->line, e->column, e->message);
        return snprintf(buf, len, "%s", e->message);
    }
    if (e->line == 0) return snprintf(buf, len, "%s: %s", e->path, e->message);
    if (e->column == 0) return snprintf(buf, len, "%s:%zu: %s", e->path, e->line, e->message);
    return snprintf(buf, len, "%s:%zu:%zu: %s", e->path, e->line, e->column, e->message);
}

static int lower(int c) { return (c >= 'A' && c <= 'Z') ? c - 'A' + 'a' : c; }
static int is_blank(int c) { return c == ' ' || c == '\t'; }
static int is_digit(int c) { return c >= '0' && c <= '9'; }

int emgss__io_name_eq(const char *s, size_t n, const char *t)
{
    size_t tn;
    while (n && is_blank((unsigned char)*s)) { s++; n--; }
    while (n && is_blank((unsigned char)s[n - 1])) n--;
    while (*t && is_blank((unsigned char)*t)) t++;
    tn = strlen(t);
    while (tn && is_blank((unsigned char)t[tn - 1])) tn--;
    if (n != tn) return 0;
    for (size_t i = 0; i < n; i++)
        if (lower((unsigned char)s[i]) != lower((unsigned char)t[i])) return 0;
    return 1;
}

char *emgss__io_strndup(const char *s, size_t n)
{
    char *d = malloc(n + 1);
    if (!d) return NULL;
    memcpy(d, s, n);
    d[n] = '\0';
    return d;
}

/* Shows a field in a message: at most 40 bytes, non-printable bytes as '?'. */
static void show_field(char *dst, size_t cap, const char *s, size_t n)
{
    size_t k = 0;
    if (n > 40) n = 40;
    for (size_t i = 0; i < n && k + 1 < cap; i++) {
        unsigned char c = (unsigned char)s[i];
        dst[k++] = (c >= 32 && c < 127) ? (char)c : '?';
    }
    dst[k] = '\0';
}

/* ---------------------------------------------------------------------------- line reader */

#define CHUNK ((size_t)1 << 20)

emgss_status emgss__io_lines_open(emgss_io_reader *r, const char *path, size_t max_line,
                                  emgss_io_err *err)
{
    memset(r, 0, sizeof *r);
    r->time_col = EMGSS_IO_NO_COL;
    r->in_degrees = -1;
    r->sto_n_rows = -1;
    r->sto_n_cols = -1;
    if (!path || !*path) {
        emgss__io_errf(err, "", 0, 0, "no file name given");
        return EMGSS_EINVAL;
    }
    snprintf(r->path_only.path, sizeof r->path_only.path, "%s", path);
    r->max_line = max_line ? max_line : EMGSS_IO_MAX_LINE_DEFAULT;
    if (strcmp(path, "-") == 0) {
        r->fp = stdin;
        r->own_fp = 0;
    } else {
        r->fp = fopen(path, "rb");
        if (!r->fp) {
            emgss__io_errf(err, path, 0, 0, "cannot open: %s", strerror(errno));
            return EMGSS_EIO;
        }
        r->own_fp = 1;
    }
    r->buf_cap = (r->max_line + 2 < CHUNK) ? r->max_line + 2 : CHUNK;
    if (r->buf_cap < 64) r->buf_cap = 64;
    r->buf = malloc(r->buf_cap);
    if (!r->buf) {
        emgss__io_errf(err, path, 0, 0, "out of memory");
        return EMGSS_ENOMEM;
    }
    r->next_line_no = 1;
    return EMGSS_OK;
}

emgss_status emgss__io_lines_next(emgss_io_reader *r, char **line, size_t *len, size_t *lineno,
                                  emgss_io_err *err)
{
    const char *path = r->path_only.path;
    size_t scanned = 0; /* bytes after buf_pos already searched for '\n' */
    *line = NULL;
    for (;;) {
        char *s = r->buf + r->buf_pos;
        size_t avail = r->buf_end - r->buf_pos;
        char *nl = avail > scanned ? memchr(s + scanned, '\n', avail - scanned) : NULL;
        size_t n;
        if (nl || (r->eof && avail > 0)) {
            char *z;
            n = nl ? (size_t)(nl - s) : avail;
            r->buf_pos += nl ? n + 1 : n;
            if (n > 0 && s[n - 1] == '\r') n--;
            if (n > r->max_line) {
                emgss__io_errf(err, path, r->next_line_no, r->max_line + 1,
                               "line longer than the limit of %zu bytes", r->max_line);
                return EMGSS_EPARSE;
            }
            s[n] = '\0'; /* overwrites '\r' or '\n', or the reserved byte at buf_end */
            if (r->next_line_no == 1) {
                if (n >= 3 && (unsigned char)s[0] == 0xEF && (unsigned char)s[1] == 0xBB &&
                    (unsigned char)s[2] == 0xBF) {
                    s += 3;
                    n -= 3;
                } else if (n >= 2 && (((unsigned char)s[0] == 0xFF && (unsigned char)s[1] == 0xFE) ||
                                      ((unsigned char)s[0] == 0xFE && (unsigned char)s[1] == 0xFF))) {
                    emgss__io_errf(err, path, 1, 1, "UTF-16 text is not supported; save the file as UTF-8 or ASCII");
                    return EMGSS_EPARSE;
                }
            }
            z = memchr(s, '\0', n);
            if (z) {
                emgss__io_errf(err, path, r->next_line_no, (size_t)(z - s) + 1,
                               "binary data (NUL byte): not a text file");
                return EMGSS_EPARSE;
            }
            *line = s;
            *len = n;
            *lineno = r->next_line_no++;
            return EMGSS_OK;
        }
        if (r->eof) return EMGSS_OK;
        scanned = avail;
        if (avail > r->max_line + 1) {
            emgss__io_errf(err, path, r->next_line_no, r->max_line + 1,
                           "line longer than the limit of %zu bytes", r->max_line);
            return EMGSS_EPARSE;
        }
        if (r->buf_pos > 0) {
            memmove(r->buf, r->buf + r->buf_pos, avail);
            r->buf_pos = 0;
            r->buf_end = avail;
        }
        if (r->buf_cap - r->buf_end < 2) {
            size_t nc = r->buf_cap * 2;
            char *nb;
            if (nc > r->max_line + 3 + CHUNK) nc = r->max_line + 3 + CHUNK;
            if (nc <= r->buf_cap) nc = r->buf_cap + 2;
            nb = realloc(r->buf, nc);
            if (!nb) {
                emgss__io_errf(err, path, r->next_line_no, 0, "out of memory");
                return EMGSS_ENOMEM;
            }
            r->buf = nb;
            r->buf_cap = nc;
        }
        {
            /* Keep one byte free after buf_end for the terminating NUL of a last line. */
            size_t want = r->buf_cap - r->buf_end - 1;
            size_t got = fread(r->buf + r->buf_end, 1, want, r->fp);
            r->buf_end += got;
            if (got < want) {
                if (ferror(r->fp)) {
                    emgss__io_errf(err, path, r->next_line_no, 0, "read error: %s", strerror(errno));
                    return EMGSS_EIO;
                }
                if (feof(r->fp)) r->eof = 1;
            }
        }
    }
}

/* ------------------------------------------------------------------------- row splitting */

typedef struct rowinfo {
    size_t n_fields;
    size_t n_empty;
    size_t first_empty_field;  /* 0-based */
    size_t first_empty_col;    /* 1-based byte column */
    size_t n_gap;              /* empty cells in gap columns (not counted in n_empty) */
    int    first_empty_nan;    /* the first empty field was a "nan" cell (at open) */
    int    blank;              /* line has no field content at all */
} rowinfo;

/* Is the field at p (up to the delimiter d or end) the text "nan" (any case, blanks around)?
 * The end of the word into *q when it is. */
static int is_nan_text(const char *p, const char *end, char d, const char **q)
{
    while (p < end && is_blank((unsigned char)*p) && (d == ' ' || *p != d)) p++;
    if (end - p < 3 || lower((unsigned char)p[0]) != 'n' || lower((unsigned char)p[1]) != 'a' ||
        lower((unsigned char)p[2]) != 'n')
        return 0;
    const char *e = p + 3;
    if (d != ' ')
        while (e < end && is_blank((unsigned char)*e) && *e != d) e++;
    if (e < end && (d == ' ' ? !is_blank((unsigned char)*e) : *e != d)) return 0;
    *q = p + 3;
    return 1;
}

/* Is this line a candidate first data row under delimiter d? All non-empty fields numbers,
 * at least one number; *n_fields set. Does not report errors. */
static int try_numeric(const char *s, size_t n, char d, size_t *n_fields)
{
    const char *p = s, *end = s + n;
    size_t nf = 0, nnum = 0;
    double v;
    if (d == ' ') {
        for (;;) {
            const char *q;
            while (p < end && is_blank((unsigned char)*p)) p++;
            if (p == end) break;
            if (is_nan_text(p, end, d, &q)) { nf++; p = q; continue; } /* a NaN cell (a gap?) */
            q = emgss__io_parse_double(p, end, &v);
            if (!q || (q < end && !is_blank((unsigned char)*q))) return 0;
            nf++; nnum++;
            p = q;
        }
    } else {
        for (;;) {
            const char *q;
            while (p < end && is_blank((unsigned char)*p) && *p != d) p++;
            nf++;
            if (p < end && *p != d && is_nan_text(p, end, d, &q)) {
                p = q; /* a NaN cell, like an empty one */
                while (p < end && is_blank((unsigned char)*p) && *p != d) p++;
            } else if (p < end && *p != d) {
                q = emgss__io_parse_double(p, end, &v);
                if (!q) return 0;
                while (q < end && is_blank((unsigned char)*q) && *q != d) q++;
                if (q < end && *q != d) return 0;
                nnum++;
                p = q;
            }
            if (p == end) break;
            p++; /* the delimiter */
        }
        if (nf < 2) return 0; /* no delimiter on the line: not this one */
    }
    *n_fields = nf;
    return nnum > 0;
}

static const char *col_label(const emgss_io_reader *r, size_t j, char *tmp, size_t cap)
{
    if (r->names && j < r->n_cols && r->names[j] && r->names[j][0])
        snprintf(tmp, cap, "column %zu '%s'", j + 1, r->names[j]);
    else
        snprintf(tmp, cap, "column %zu", j + 1);
    return tmp;
}

/* Parses one data line into r->row. Blank lines are rows with every field empty. A "nan" cell
 * reads as a gap in a gap column; at open (at_open: the gap columns are not marked yet) as an
 * empty cell, which emgss_io_reader_gaps() revives; elsewhere it is an error. */
static emgss_status parse_row(emgss_io_reader *r, const char *s, size_t n, size_t lineno, int at_open,
                              rowinfo *ri, emgss_io_err *err)
{
    const char *p = s, *end = s + n;
    const char *path = r->path_only.path;
    const char d = r->delim;
    size_t j = 0;
    char lab[128], fld[64];
    memset(ri, 0, sizeof *ri);
    while (p < end && is_blank((unsigned char)*p) && (d == ' ' || *p != d)) p++;
    if (p == end) {
        ri->blank = 1;
        ri->n_fields = r->n_cols;
        ri->n_empty = r->n_cols;
        ri->first_empty_field = 0;
        ri->first_empty_col = 1;
        return EMGSS_OK;
    }
    for (;;) {
        const char *f0;
        if (d != ' ') {
            while (p < end && is_blank((unsigned char)*p) && *p != d) p++;
        }
        f0 = p;
        if (j >= r->n_cols) {
            /* One trailing empty field (a delimiter at the end of the line) is allowed. */
            const char *q = p;
            while (q < end && is_blank((unsigned char)*q)) q++;
            if (q == end && d != ' ') break;
            if (d == ' ') {
                emgss__io_errf(err, path, lineno, (size_t)(p - s) + 1,
                               "ragged row: more than %zu fields where the data has %zu", j, r->n_cols);
            } else {
                size_t nf = j + 1;
                for (const char *t = p; t < end; t++) nf += (*t == d);
                emgss__io_errf(err, path, lineno, (size_t)(p - s) + 1,
                               "ragged row: %zu fields where the data has %zu", nf, r->n_cols);
            }
            return EMGSS_EPARSE;
        }
        const char *nq = NULL;
        const int nan_cell = p < end && *p != d && is_nan_text(p, end, d, &nq);
        if (nan_cell) {
            p = nq; /* past the word: the cell is a gap, or empty at open (the tail rules), or an error */
            while (d != ' ' && p < end && is_blank((unsigned char)*p) && *p != d) p++;
        }
        if ((p == end || *p == d || nan_cell) && r->gap && r->gap[j]) {
            ri->n_gap++; /* a gap */
            r->row[j] = (double)NAN;
        } else if (nan_cell && !at_open) {
            emgss__io_errf(err, path, lineno, (size_t)(f0 - s) + 1,
                           "\"nan\" in %s: not a number (NaN cells are gaps only in angle columns)",
                           col_label(r, j, lab, sizeof lab));
            return EMGSS_EPARSE;
        } else if (nan_cell || p == end || *p == d) {
            /* empty field */
            if (ri->n_empty == 0) {
                ri->first_empty_field = j;
                ri->first_empty_col = (size_t)((nan_cell ? f0 : p) - s) + 1;
                ri->first_empty_nan = nan_cell;
            }
            ri->n_empty++;
            r->row[j] = (double)NAN;
        } else {
            double v;
            const char *q = emgss__io_parse_double(p, end, &v);
            const char *fe = p;
            if (q) {
                fe = q;
                while (fe < end && is_blank((unsigned char)*fe) && (d == ' ' ? 0 : *fe != d)) fe++;
            }
            if (!q || (fe < end && (d == ' ' ? !is_blank((unsigned char)*fe) : *fe != d))) {
                const char *t = p;
                while (t < end && (d == ' ' ? !is_blank((unsigned char)*t) : *t != d)) t++;
                while (t > p && is_blank((unsigned char)t[-1])) t--;
                show_field(fld, sizeof fld, p, (size_t)(t - p));
                emgss__io_errf(err, path, lineno, (size_t)(f0 - s) + 1,
                               "expected a number in %s, found \"%s\"",
                               col_label(r, j, lab, sizeof lab), fld);
                return EMGSS_EPARSE;
            }
            if (!isfinite(v)) {
                show_field(fld, sizeof fld, p, (size_t)(q - p));
                emgss__io_errf(err, path, lineno, (size_t)(f0 - s) + 1,
                               "value \"%s\" in %s is out of range (non-finite values are not accepted)",
                               fld, col_label(r, j, lab, sizeof lab));
                return EMGSS_EPARSE;
            }
            r->row[j] = v;
            p = fe;
        }
        j++;
        if (d == ' ') {
            while (p < end && is_blank((unsigned char)*p)) p++;
            if (p == end) break;
        } else {
            if (p == end) break;
            p++; /* delimiter */
        }
    }
    if (j < r->n_cols) {
        emgss__io_errf(err, path, lineno, n + 1, "ragged row: %zu fields where the data has %zu",
                       j, r->n_cols);
        return EMGSS_EPARSE;
    }
    ri->n_fields = j;
    return EMGSS_OK;
}

/* ------------------------------------------------------------------------ header handling */

static int is_comment(const char *s, size_t n)
{
    while (n && is_blank((unsigned char)*s)) { s++; n--; }
    return n > 0 && (*s == '#' || *s == '%');
}

static int is_blank_line(const char *s, size_t n)
{
    for (size_t i = 0; i < n; i++) if (!is_blank((unsigned char)s[i])) return 0;
    return 1;
}

/* A comment header line's "load_kg=N" word (the `# emgss simulate: ... load_kg=3 ...` line):
 * N (>= 0), or -1 when the line states none. */
static double header_line_load(const char *s, size_t n)
{
    static const char key[] = "load_kg=";
    const size_t kl = sizeof key - 1;
    if (!is_comment(s, n)) return -1;
    for (size_t i = 1; i + kl < n; i++) {
        if (memcmp(s + i, key, kl) != 0 || !is_blank((unsigned char)s[i - 1])) continue;
        char num[32];
        size_t l = 0;
        for (size_t k = i + kl; k < n && !is_blank((unsigned char)s[k]) && l < sizeof num - 1; k++) num[l++] = s[k];
        num[l] = '\0';
        char *end;
        double v = strtod(num, &end);
        return end != num && *end == '\0' && isfinite(v) && v >= 0 ? v : -1;
    }
    return -1;
}

/* A header line's "N samples per second" (UCI DataLOG: "... extrapolated from 50 to 1000
 * samples per second"): N, or 0 when the line states no rate. */
static double header_line_rate(const char *s, size_t n)
{
    static const char key[] = "samples per second";
    const size_t kl = sizeof key - 1;
    for (size_t i = 0; i + kl <= n; i++) {
        if (memcmp(s + i, key, kl) != 0) continue;
        size_t e = i;
        while (e > 0 && is_blank((unsigned char)s[e - 1])) e--;
        size_t b = e;
        while (b > 0 && (is_digit((unsigned char)s[b - 1]) || s[b - 1] == '.')) b--;
        if (b == e) return 0;
        char num[32];
        size_t l = e - b < sizeof num - 1 ? e - b : sizeof num - 1;
        memcpy(num, s + b, l);
        num[l] = '\0';
        double v = strtod(num, NULL);
        return v > 0 ? v : 0;
    }
    return 0;
}

/* UCI DataLOG header: "Channel k: 'NAME', N values, ...". */
static int parse_channel_line(const char *s, char **name, long *count)
{
    const char *p = s, *q;
    while (is_blank((unsigned char)*p)) p++;
    if (strncmp(p, "Channel", 7) != 0) return 0;
    p += 7;
    while (is_blank((unsigned char)*p)) p++;
    if (!is_digit((unsigned char)*p)) return 0;
    while (is_digit((unsigned char)*p)) p++;
    while (is_blank((unsigned char)*p)) p++;
    if (*p != ':') return 0;
    p++;
    while (is_blank((unsigned char)*p)) p++;
    if (*p != '\'') return 0;
    p++;
    q = strchr(p, '\'');
    if (!q) return 0;
    *name = emgss__io_strndup(p, (size_t)(q - p));
    *count = -1;
    p = q + 1;
    while (is_blank((unsigned char)*p) || *p == ',') p++;
    if (is_digit((unsigned char)*p)) {
        char *e;
        long c = strtol(p, &e, 10);
        while (is_blank((unsigned char)*e)) e++;
        if (strncmp(e, "values", 6) == 0) *count = c;
    }
    return 1;
}

/* Splits a names line with delimiter d into exactly n names (trimmed, unquoted). */
static char **split_names(const char *s, size_t len, char d, size_t n)
{
    char **names;
    const char *p = s, *end = s + len;
    size_t j = 0;
    names = calloc(n ? n : 1, sizeof *names);
    if (!names) return NULL;
    for (;;) {
        const char *f, *e;
        if (d == ' ') {
            while (p < end && is_blank((unsigned char)*p)) p++;
            if (p == end) break;
            f = p;
            while (p < end && !is_blank((unsigned char)*p)) p++;
            e = p;
        } else {
            f = p;
            while (p < end && *p != d) p++;
            e = p;
        }
        while (f < e && is_blank((unsigned char)*f)) f++;
        while (e > f && is_blank((unsigned char)e[-1])) e--;
        if (e - f >= 2 && ((*f == '"' && e[-1] == '"') || (*f == '\'' && e[-1] == '\''))) { f++; e--; }
        if (j >= n) goto bad;
        names[j] = emgss__io_strndup(f, (size_t)(e - f));
        if (!names[j]) goto bad;
        j++;
        if (d != ' ') {
            if (p == end) break;
            p++;
        }
    }
    if (j == n) return names;
bad:
    for (size_t i = 0; i < n; i++) free(names[i]);
    free(names);
    return NULL;
}

int emgss_io_is_sto_path(const char *path)
{
    size_t n = path ? strlen(path) : 0;
    if (n < 4) return 0;
    return emgss__io_name_eq(path + n - 4, 4, ".sto") || emgss__io_name_eq(path + n - 4, 4, ".mot");
}

static void free_strv(char **v, size_t n)
{
    if (!v) return;
    for (size_t i = 0; i < n; i++) free(v[i]);
    free(v);
}

static void sto_keyval(emgss_io_reader *r, const char *s)
{
    const char *eq = strchr(s, '=');
    const char *v;
    size_t kn;
    if (!eq) return;
    kn = (size_t)(eq - s);
    v = eq + 1;
    while (is_blank((unsigned char)*v)) v++;
    if (emgss__io_name_eq(s, kn, "nRows")) r->sto_n_rows = strtol(v, NULL, 10);
    else if (emgss__io_name_eq(s, kn, "nColumns")) r->sto_n_cols = strtol(v, NULL, 10);
    else if (emgss__io_name_eq(s, kn, "inDegrees"))
        r->in_degrees = (lower((unsigned char)*v) == 'y') ? 1 : (lower((unsigned char)*v) == 'n') ? 0 : -1;
}

/* What emgss_io_reader_open has gathered from the lines before the first data row. */
typedef struct hdr_scan {
    const char *cands;               /* delimiters to try, in order */
    int sto, sto_end;                /* sto_end: `endheader` seen */
    char *last_hdr;                  /* last non-blank line before the data */
    size_t last_hdr_len, labels_line;
    char **ch_names;                 /* from UCI Channel lines */
    long *ch_counts;
    size_t n_ch, ch_cap;
} hdr_scan;

static void hdr_scan_free(hdr_scan *h)
{
    free(h->last_hdr);
    free_strv(h->ch_names, h->n_ch);
    free(h->ch_counts);
}

static emgss_status oom_error(emgss_io_err *err, const char *path)
{
    emgss__io_errf(err, path, 0, 0, "out of memory");
    return EMGSS_ENOMEM;
}

/* Remembers line as the last header line (the names candidate). */
static emgss_status keep_header_line(hdr_scan *h, const char *line, size_t len, const char *path,
                                     emgss_io_err *err)
{
    free(h->last_hdr);
    h->last_hdr = emgss__io_strndup(line, len);
    h->last_hdr_len = len;
    return h->last_hdr ? EMGSS_OK : oom_error(err, path);
}

/* Appends a UCI Channel line's name (owned) and declared count. */
static emgss_status add_channel(hdr_scan *h, char *nm, long cnt, const char *path, emgss_io_err *err)
{
    if (h->n_ch == h->ch_cap) {
        size_t nc = h->ch_cap ? 2 * h->ch_cap : 8;
        char **a = realloc(h->ch_names, nc * sizeof *a);
        long *b;
        if (!a) { free(nm); return oom_error(err, path); }
        h->ch_names = a;
        b = realloc(h->ch_counts, nc * sizeof *b);
        if (!b) { free(nm); return oom_error(err, path); }
        h->ch_counts = b;
        h->ch_cap = nc;
    }
    h->ch_names[h->n_ch] = nm;
    h->ch_counts[h->n_ch] = cnt;
    h->n_ch++;
    return EMGSS_OK;
}

/* The end of the file came before any data row: why. */
static emgss_status no_data_error(const emgss_io_reader *r, const hdr_scan *h, const char *path,
                                  emgss_io_err *err)
{
    if (r->next_line_no == 1) {
        emgss__io_errf(err, path, 0, 0, "empty file");
    } else if (h->sto && !h->sto_end) {
        emgss__io_errf(err, path, 0, 0, "no 'endheader' line: not an OpenSim .sto/.mot file");
    } else if (h->sto && !h->labels_line) {
        emgss__io_errf(err, path, 0, 0, "no column labels after 'endheader'");
    } else {
        emgss__io_errf(err, path, 0, 0, "no data rows: %zu lines, none of them a row of numbers",
                       r->next_line_no - 1);
    }
    return EMGSS_EPARSE;
}

/* One line before the data. *is_data = 1 (with *d, *nf) when it is the first data row;
 * otherwise it is taken into h (STO header, labels, comment, UCI Channel line, other text). */
static emgss_status scan_line(emgss_io_reader *r, hdr_scan *h, const char *line, size_t len, size_t lineno,
                              int *is_data, char *d, size_t *nf, emgss_io_err *err)
{
    const char *path = r->path_only.path;
    char *nm = NULL;
    long cnt = -1;
    emgss_status st;
    *is_data = 0;
    if (is_blank_line(line, len)) return EMGSS_OK;
    double rate = header_line_rate(line, len);
    if (rate > 0 && r->header_fs_hz == 0) r->header_fs_hz = rate;
    else if (rate > 0 && r->header_fs_hz != rate) r->header_fs_hz = -1;
    double load = header_line_load(line, len);
    if (load >= 0 && r->header_load_kg == -1) r->header_load_kg = load;
    else if (load >= 0 && r->header_load_kg != load) r->header_load_kg = -2;
    if (h->sto && !h->sto_end) {
        if (emgss__io_name_eq(line, len, "endheader")) h->sto_end = 1;
        else sto_keyval(r, line);
        return EMGSS_OK;
    }
    if (!h->sto && emgss__io_name_eq(line, len, "endheader")) {
        /* An OpenSim file under another extension. */
        h->sto = 1;
        h->sto_end = 1;
        return EMGSS_OK;
    }
    if (h->sto && !h->labels_line) {
        h->labels_line = lineno;
        return keep_header_line(h, line, len, path, err);
    }
    if (!h->sto && is_comment(line, len)) return keep_header_line(h, line, len, path, err);
    for (const char *k = h->cands; *k; k++) {
        if (try_numeric(line, len, *k, nf)) { *d = *k; *is_data = 1; return EMGSS_OK; }
    }
    if (h->sto) {
        /* After the labels every line must be data. */
        r->delim = '\t';
        r->n_cols = 1;
        emgss__io_errf(err, path, lineno, 1, "expected a row of numbers after the column labels");
        return EMGSS_EPARSE;
    }
    if (parse_channel_line(line, &nm, &cnt)) {
        if (!nm) return oom_error(err, path);
        if ((st = add_channel(h, nm, cnt, path, err)) != EMGSS_OK) return st;
    }
    return keep_header_line(h, line, len, path, err);
}

/* Column names: UCI Channel lines first, then the last header line if it splits right. */
static emgss_status take_names(emgss_io_reader *r, hdr_scan *h, char d, emgss_io_err *err)
{
    const char *path = r->path_only.path;
    if (!h->sto && h->n_ch == r->n_cols) {
        for (size_t j = 0; j < r->n_cols; j++) {
            r->names[j] = h->ch_names[j];
            h->ch_names[j] = NULL;
            r->declared_count[j] = h->ch_counts[j];
        }
    } else if (h->last_hdr) {
        const char *s = h->last_hdr;
        size_t hl = h->last_hdr_len;
        char **nm;
        if (!h->sto && is_comment(s, hl)) {
            while (hl && (is_blank((unsigned char)*s) || *s == '#' || *s == '%')) { s++; hl--; }
        }
        nm = split_names(s, hl, d, r->n_cols);
        if (!nm && d != ' ' && hl && s[hl - 1] == d) nm = split_names(s, hl - 1, d, r->n_cols);
        if (!nm && d == '\t' && h->sto) nm = split_names(s, hl, ' ', r->n_cols);
        if (nm) {
            free(r->names);
            r->names = nm;
        } else if (h->sto) {
            size_t got = 0;
            for (const char *k = s; k < s + hl; k++) got += (*k == d);
            emgss__io_errf(err, path, h->labels_line, 0, "the labels line has %zu fields but the data rows have %zu",
                           got + 1, r->n_cols);
            return EMGSS_EPARSE;
        }
    }
    for (size_t j = 0; j < r->n_cols; j++) {
        if (!r->names[j]) r->names[j] = emgss__io_strndup("", 0);
        if (!r->names[j]) return oom_error(err, path);
    }
    return EMGSS_OK;
}

/* Does the names line name nf columns, the last one non-empty? Then a first data row ending in
 * a delimiter has an empty last column (a blank angle column), not a trailing delimiter. */
static int names_last_column(const hdr_scan *h, char d, size_t nf)
{
    if (!h->last_hdr || h->n_ch == nf - 1) return 0;
    const char *s = h->last_hdr;
    size_t hl = h->last_hdr_len;
    if (!h->sto && is_comment(s, hl))
        while (hl && (is_blank((unsigned char)*s) || *s == '#' || *s == '%')) { s++; hl--; }
    char **nm = split_names(s, hl, d, nf);
    int yes = nm && nm[nf - 1][0] != '\0';
    free_strv(nm, nm ? nf : 0);
    return yes;
}

/* The first data line (delimiter d, nf fields): the column count, the per-column arrays, the
 * names, the format (STO: the time column and nColumns), then the row itself. */
static emgss_status take_first_row(emgss_io_reader *r, hdr_scan *h, const char *line, size_t len, size_t lineno,
                                   char d, size_t nf, emgss_io_err *err)
{
    const char *path = r->path_only.path;
    emgss_status st;
    rowinfo ri;
    r->delim = d;
    r->n_cols = nf;
    if (d != ' ') {
        /* A delimiter at the very end is not an extra (empty) column. */
        size_t t = len;
        while (t && is_blank((unsigned char)line[t - 1]) && line[t - 1] != d) t--;
        if (t && line[t - 1] == d && nf > 1 && !names_last_column(h, d, nf)) r->n_cols = nf - 1;
    }
    r->n_header_lines = lineno - 1;
    r->row = calloc(r->n_cols, sizeof *r->row);
    r->prev = calloc(r->n_cols, sizeof *r->prev);
    r->req = malloc(r->n_cols);
    r->names = calloc(r->n_cols, sizeof *r->names);
    r->declared_count = malloc(r->n_cols * sizeof *r->declared_count);
    if (!r->row || !r->prev || !r->req || !r->names || !r->declared_count) return oom_error(err, path);
    memset(r->req, 1, r->n_cols);
    for (size_t j = 0; j < r->n_cols; j++) r->declared_count[j] = -1;
    if ((st = take_names(r, h, d, err)) != EMGSS_OK) return st;
    if (h->sto) {
        r->format = EMGSS_IO_FORMAT_STO;
        r->time_col = emgss_io_reader_find(r, "time");
        if (r->time_col == EMGSS_IO_NO_COL) {
            emgss__io_errf(err, path, h->labels_line, 1, "no 'time' column in the labels");
            return EMGSS_EPARSE;
        }
        if (r->sto_n_cols >= 0 && (size_t)r->sto_n_cols != r->n_cols) {
            emgss__io_errf(err, path, lineno, 0, "nColumns=%ld in the header but the rows have %zu fields",
                           r->sto_n_cols, r->n_cols);
            return EMGSS_EPARSE;
        }
    } else {
        r->format = EMGSS_IO_FORMAT_DELIMITED;
    }
    st = parse_row(r, line, len, lineno, 1, &ri, err);
    if (st != EMGSS_OK) return st;
    if (ri.n_empty) {
        r->tail_line = lineno;
        r->tail_col = ri.first_empty_col;
        r->tail_field = ri.first_empty_field + 1;
        r->tail_nan = ri.first_empty_nan;
        r->tail_drop = 1; /* nothing to hold from */
        r->n_tail_dropped++;
        r->pending = 0;
    } else {
        r->pending = 1;
        r->line = lineno;
    }
    return EMGSS_OK;
}

/* A binary biosignal format by extension or magic (EDF, BDF, C3D): its name, else NULL. */
static const char *binary_format(const char *path)
{
    static const char *const ext[][2] = {{".edf", "EDF"}, {".bdf", "BDF"}, {".c3d", "C3D"}};
    size_t n = strlen(path);
    for (size_t i = 0; i < sizeof ext / sizeof ext[0]; i++)
        if (n >= 4 && emgss__io_name_eq(path + n - 4, 4, ext[i][0])) return ext[i][1];
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) return NULL; /* a pipe's bytes are not peeked */
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    unsigned char h[256];
    size_t got = fread(h, 1, sizeof h, f);
    fclose(f);
    if (got >= 8 && h[0] == 0xFF && memcmp(h + 1, "BIOSEMI", 7) == 0) return "BDF";
    if (got >= 2 && h[0] >= 1 && h[0] < 0x20 && h[1] == 0x50) return "C3D";
    if (got == 256 && memcmp(h, "0       ", 8) == 0) {
        /* EDF: the header's byte count (at 184) is 256 (1 + the signal count at 252) */
        char hb[9], ns[5];
        memcpy(hb, h + 184, 8); hb[8] = '\0';
        memcpy(ns, h + 252, 4); ns[4] = '\0';
        long b = strtol(hb, NULL, 10), k = strtol(ns, NULL, 10);
        if (k > 0 && b == 256 * (k + 1)) return "EDF";
    }
    return NULL;
}

emgss_status emgss_io_reader_open(emgss_io_reader *r, const char *path,
                                  const emgss_io_reader_cfg *cfg, emgss_io_err *err)
{
    emgss_io_reader_cfg c;
    emgss_status st;
    hdr_scan h;
    if (!r) return EMGSS_EINVAL;
    memset(&c, 0, sizeof c);
    if (cfg) c = *cfg;
    if (c.format > EMGSS_IO_FORMAT_STO || c.delim > EMGSS_IO_DELIM_WHITESPACE) {
        memset(r, 0, sizeof *r);
        emgss__io_errf(err, path, 0, 0, "invalid reader configuration");
        return EMGSS_EINVAL;
    }
    const char *bin = path && strcmp(path, "-") != 0 ? binary_format(path) : NULL;
    if (bin) {
        memset(r, 0, sizeof *r);
        emgss__io_errf(err, path, 0, 0, "unsupported format (%s): convert to CSV or .sto", bin);
        return EMGSS_EPARSE;
    }
    st = emgss__io_lines_open(r, path, c.max_line_bytes, err);
    r->header_load_kg = -1;
    if (st != EMGSS_OK) return st;
    memset(&h, 0, sizeof h);
    switch (c.delim) {
    case EMGSS_IO_DELIM_COMMA: h.cands = ","; break;
    case EMGSS_IO_DELIM_TAB: h.cands = "\t"; break;
    case EMGSS_IO_DELIM_SEMICOLON: h.cands = ";"; break;
    case EMGSS_IO_DELIM_WHITESPACE: h.cands = " "; break;
    default: h.cands = ",;\t "; break;
    }
    h.sto = c.format == EMGSS_IO_FORMAT_STO ||
            (c.format == EMGSS_IO_FORMAT_AUTO && strcmp(path, "-") != 0 && emgss_io_is_sto_path(path));
    for (;;) {
        char *line, d = 0;
        size_t len, lineno, nf = 0;
        int is_data;
        st = emgss__io_lines_next(r, &line, &len, &lineno, err);
        if (st != EMGSS_OK) break;
        if (!line) { st = no_data_error(r, &h, path, err); break; }
        st = scan_line(r, &h, line, len, lineno, &is_data, &d, &nf, err);
        if (st != EMGSS_OK) break;
        if (!is_data) continue;
        st = take_first_row(r, &h, line, len, lineno, d, nf, err);
        break;
    }
    hdr_scan_free(&h);
    if (st != EMGSS_OK) {
        r->done = 1;
        r->pending = -1; /* sticky failure */
    }
    return st;
}

emgss_status emgss_io_reader_require(emgss_io_reader *r, const size_t *cols, size_t n)
{
    if (!r || !r->req || r->n_rows > 0) return EMGSS_EINVAL;
    for (size_t i = 0; i < n; i++) if (cols[i] >= r->n_cols) return EMGSS_EINVAL;
    memset(r->req, n ? 0 : 1, r->n_cols);
    for (size_t i = 0; i < n; i++) r->req[cols[i]] = 1;
    return EMGSS_OK;
}

emgss_status emgss_io_reader_gaps(emgss_io_reader *r, const size_t *cols, size_t n)
{
    if (!r || !r->req || r->n_rows > 0) return EMGSS_EINVAL;
    for (size_t i = 0; i < n; i++) if (cols[i] >= r->n_cols) return EMGSS_EINVAL;
    if (n == 0) return EMGSS_OK;
    if (!r->gap && !(r->gap = calloc(r->n_cols, 1))) return EMGSS_ENOMEM;
    for (size_t i = 0; i < n; i++) r->gap[cols[i]] = 1;
    /* the first row, parsed at open: empty only in gap columns, it is a row with gaps */
    if (r->pending == 0 && r->tail_line && r->n_tail_dropped == 1) {
        size_t gaps = 0, other = 0;
        for (size_t j = 0; j < r->n_cols; j++)
            if (isnan(r->row[j])) { if (r->gap[j]) gaps++; else other++; }
        if (other == 0) {
            r->line = r->tail_line;
            r->tail_line = r->tail_col = r->tail_field = 0;
            r->tail_drop = 0;
            r->n_tail_dropped = 0;
            r->pending = 1;
            r->n_gaps = gaps;
        }
    }
    return EMGSS_OK;
}

static void tail_error(emgss_io_reader *r, emgss_io_err *err)
{
    char lab[128];
    if (r->tail_nan)
        emgss__io_errf(err, r->path_only.path, r->tail_line, r->tail_col,
                       "\"nan\" in %s: not a number (NaN cells are gaps only in angle columns)",
                       col_label(r, r->tail_field - 1, lab, sizeof lab));
    else
        emgss__io_errf(err, r->path_only.path, r->tail_line, r->tail_col,
                       "empty field in %s; empty fields are allowed only in the rows at the end of the file",
                       col_label(r, r->tail_field - 1, lab, sizeof lab));
}

emgss_status emgss_io_reader_next(emgss_io_reader *r, const double **row, emgss_io_err *err)
{
    char *line;
    size_t len, lineno;
    rowinfo ri;
    emgss_status st;
    *row = NULL;
    if (r->pending < 0) {
        if (err && err->message[0] == '\0')
            emgss__io_errf(err, r->path_only.path, 0, 0, "reader is in a failed state");
        return EMGSS_EPARSE;
    }
    if (r->pending == 1) {
        r->pending = 0;
        memcpy(r->prev, r->row, r->n_cols * sizeof *r->row);
        r->n_rows++;
        *row = r->row;
        return EMGSS_OK;
    }
    if (r->done) return EMGSS_OK;
    for (;;) {
        st = emgss__io_lines_next(r, &line, &len, &lineno, err);
        if (st != EMGSS_OK) { r->pending = -1; return st; }
        if (!line) {
            r->done = 1;
            if (r->n_rows == 0) {
                char lab[128];
                tail_error(r, err);
                if (err) snprintf(err->message, sizeof err->message, "no complete data row: %s is empty from this line on",
                                  col_label(r, r->tail_field - 1, lab, sizeof lab));
                r->pending = -1;
                return EMGSS_EPARSE;
            }
            if (r->format == EMGSS_IO_FORMAT_STO && r->sto_n_rows >= 0 &&
                (size_t)r->sto_n_rows != r->n_rows) {
                emgss__io_errf(err, r->path_only.path, 0, 0,
                               "nRows=%ld in the header but the file has %zu data rows",
                               r->sto_n_rows, r->n_rows);
                r->pending = -1;
                return EMGSS_EPARSE;
            }
            return EMGSS_OK;
        }
        if (r->format != EMGSS_IO_FORMAT_STO && is_comment(line, len)) continue;
        st = parse_row(r, line, len, lineno, 0, &ri, err);
        if (st != EMGSS_OK) { r->pending = -1; return st; }
        if (ri.n_empty == 0) {
            if (r->tail_line) {
                tail_error(r, err);
                r->pending = -1;
                return EMGSS_EPARSE;
            }
            memcpy(r->prev, r->row, r->n_cols * sizeof *r->row);
            r->line = lineno;
            r->n_gaps += ri.n_gap;
            r->n_rows++;
            *row = r->row;
            return EMGSS_OK;
        }
        if (!r->tail_line) {
            r->tail_line = lineno;
            r->tail_col = ri.first_empty_col;
            r->tail_field = ri.first_empty_field + 1;
        }
        if (!r->tail_drop) {
            for (size_t j = 0; j < r->n_cols; j++)
                if (r->req[j] && (ri.blank || isnan(r->row[j]))) { r->tail_drop = 1; break; }
        }
        if (r->tail_drop) {
            r->n_tail_dropped++;
            continue;
        }
        r->n_gaps += ri.n_gap;
        for (size_t j = 0; j < r->n_cols; j++) {
            if (isnan(r->row[j]) && !(r->gap && r->gap[j])) { r->row[j] = r->prev[j]; r->n_tail_held++; }
        }
        memcpy(r->prev, r->row, r->n_cols * sizeof *r->row);
        r->line = lineno;
        r->n_rows++;
        *row = r->row;
        return EMGSS_OK;
    }
}

size_t emgss_io_reader_find(const emgss_io_reader *r, const char *name)
{
    if (!r || !r->names || !name) return EMGSS_IO_NO_COL;
    for (size_t j = 0; j < r->n_cols; j++)
        if (r->names[j] && r->names[j][0] && emgss__io_name_eq(r->names[j], strlen(r->names[j]), name))
            return j;
    return EMGSS_IO_NO_COL;
}

void emgss_io_reader_close(emgss_io_reader *r)
{
    if (!r) return;
    if (r->fp && r->own_fp) fclose(r->fp);
    r->fp = NULL;
    free(r->buf);
    r->buf = NULL;
    free_strv(r->names, r->names ? r->n_cols : 0);
    r->names = NULL;
    free(r->declared_count);
    r->declared_count = NULL;
    free(r->row);
    free(r->prev);
    free(r->req);
    free(r->gap);
    r->gap = NULL;
    r->row = r->prev = NULL;
    r->req = NULL;
    r->done = 1;
    r->pending = -1;
}

/* ------------------------------------------------------------------------------ loading */

void emgss_io_table_free(emgss_io_table *t)
{
    if (!t) return;
    free(t->v);
    free_strv(t->names, t->names ? t->n_cols : 0);
    free(t->declared_count);
    memset(t, 0, sizeof *t);
}

emgss_status emgss_io_load(const char *path, const emgss_io_reader_cfg *cfg,
                           const size_t *require, size_t n_require,
                           emgss_io_table *t, emgss_io_err *err)
{
    emgss_io_reader r;
    emgss_status st;
    size_t cap = 0;
    const double *row;
    memset(t, 0, sizeof *t);
    t->time_col = EMGSS_IO_NO_COL;
    st = emgss_io_reader_open(&r, path, cfg, err);
    if (st != EMGSS_OK) { emgss_io_reader_close(&r); return st; }
    if (n_require && emgss_io_reader_require(&r, require, n_require) != EMGSS_OK) {
        emgss__io_errf(err, path, 0, 0, "required column index out of range (the file has %zu columns)", r.n_cols);
        emgss_io_reader_close(&r);
        return EMGSS_EINVAL;
    }
    t->n_cols = r.n_cols;
    t->time_col = r.time_col;
    t->in_degrees = r.in_degrees;
    t->delim = r.delim;
    for (;;) {
        st = emgss_io_reader_next(&r, &row, err);
        if (st != EMGSS_OK || !row) break;
        if (t->n_rows == cap) {
            size_t nc = cap ? cap * 2 : 1024;
            double *nv = realloc(t->v, nc * t->n_cols * sizeof *nv);
            if (!nv) {
                emgss__io_errf(err, path, 0, 0, "out of memory");
                st = EMGSS_ENOMEM;
                break;
            }
            t->v = nv;
            cap = nc;
        }
        memcpy(t->v + t->n_rows * t->n_cols, row, t->n_cols * sizeof *row);
        t->n_rows++;
    }
    /* Names move to the table at the end: the reader's messages use them. */
    t->names = r.names;
    r.names = NULL;
    t->declared_count = r.declared_count;
    r.declared_count = NULL;
    emgss_io_reader_close(&r);
    return st;
}
