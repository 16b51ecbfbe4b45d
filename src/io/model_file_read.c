/* SPDX-License-Identifier: MIT */
/* model_file_read.c: the model-file parser and reader (emgss_model_parse, emgss_model_read). */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "io_internal.h"
#include "model_file_internal.h"

/* ================================================================================== reader */

typedef struct mline {
    size_t line;            /* 1-based line number */
    const char *s;          /* start of the line */
    const char *e;          /* end of its content (comment and trailing blanks removed) */
    const char *key_s;      /* first character of the key */
    const char *idx_s[2];   /* first character of each index */
    const char *vals;       /* after '=' */
    size_t ki;              /* index into emgss__mf_keys */
    size_t i[2];
} mline;

typedef struct parser {
    const char *name;
    emgss_io_err *err;
    mline *lines;
    size_t n_lines;         /* key lines */
    size_t end_line;        /* line of `end` */
    size_t *seen;           /* [n_keys][cap0][cap1]: 1 + index into lines, 0 = not seen */
    size_t cap0, cap1;
    unsigned version;
    emgss_est_cfg *c;
    emgss_model_names names; /* the names keys read */
    size_t names_line[2];    /* their lines (0: absent) */
} parser;

static int is_blank(int ch) { return ch == ' ' || ch == '\t'; }
static int is_digit(int ch) { return ch >= '0' && ch <= '9'; }
static int is_key_start(int ch) { return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || ch == '_'; }
static int is_key_char(int ch) { return is_key_start(ch) || is_digit(ch); }

static size_t col_of(const mline *l, const char *p) { return (size_t)(p - l->s) + 1u; }

static emgss_status perr(parser *P, size_t line, size_t col, const char *fmt, ...) EMGSS__PRINTF(4, 5);
static emgss_status perr(parser *P, size_t line, size_t col, const char *fmt, ...)
{
    va_list ap;
    if (!P->err) return EMGSS_EPARSE;
    snprintf(P->err->path, sizeof P->err->path, "%s", P->name);
    P->err->line = line;
    P->err->column = col;
    va_start(ap, fmt);
    vsnprintf(P->err->message, sizeof P->err->message, fmt, ap);
    va_end(ap);
    return EMGSS_EPARSE;
}

/* Out of memory: EMGSS_ENOMEM, no position. */
static emgss_status perr_oom(parser *P)
{
    perr(P, 0, 0, "out of memory");
    return EMGSS_ENOMEM;
}

/* The printed name of a line's key ("pair.3", "irl_lambda.0.wc") into buf. */
static void line_key(const mline *l, char *buf, size_t cap)
{
    const emgss__mf_key *k = &emgss__mf_keys[l->ki];
    size_t n = (size_t)snprintf(buf, cap, "%s", k->key);
    for (int j = 0; j < 2 && n < cap; j++) {
        if (k->idx[j] == EMGSS__MF_D_NONE) break;
        if (k->idx[j] == EMGSS__MF_D_NF) n += (size_t)snprintf(buf + n, cap - n, ".%s", emgss__mf_feat_names[l->i[j]]);
        else n += (size_t)snprintf(buf + n, cap - n, ".%zu", l->i[j]);
    }
}

/* Index syntax of a key, for messages: "pair.K", "irl_lambda.C.FEAT". */
static void key_shape(const emgss__mf_key *k, char *buf, size_t cap)
{
    size_t n = (size_t)snprintf(buf, cap, "%s", k->key);
    for (int j = 0; j < 2 && n < cap; j++) {
        const char *nm;
        switch (k->idx[j]) {
        case EMGSS__MF_D_NONE: return;
        case EMGSS__MF_D_CH: nm = "C"; break;
        case EMGSS__MF_D_JOINT: nm = "J"; break;
        case EMGSS__MF_D_VJOINT: nm = "J"; break;
        case EMGSS__MF_D_PAIR: nm = "K"; break;
        case EMGSS__MF_D_NF: nm = "FEAT"; break;
        case EMGSS__MF_D_CHFEAT: nm = "F"; break;
        default: nm = "I"; break;
        }
        n += (size_t)snprintf(buf + n, cap - n, ".%s", nm);
    }
}

/* Finds the table entry for a base name with a given number of indices. */
static int find_key(const char *s, size_t n, size_t n_idx, size_t *ki, int *name_known)
{
    *name_known = 0;
    for (size_t i = 0; i < emgss__mf_n_keys; i++) {
        const emgss__mf_key *k = &emgss__mf_keys[i];
        size_t rank = (k->idx[0] != EMGSS__MF_D_NONE) + (k->idx[1] != EMGSS__MF_D_NONE);
        if (strlen(k->key) != n || memcmp(k->key, s, n) != 0) continue;
        *name_known = 1;
        if (rank == n_idx) { *ki = i; return 1; }
    }
    return 0;
}

/* Parses "key[.idx[.idx]] =" of line l. */
static emgss_status parse_key(parser *P, mline *l, const char *p)
{
    const char *ks = p, *seg[3];
    size_t seg_len[3], n_seg = 0, ki = 0;
    int known = 0;
    char shape[64];
    l->key_s = p;
    if (!is_key_start((unsigned char)*p))
        return perr(P, l->line, col_of(l, p), "expected a key (a name such as fs_hz or pair.0), found '%c'", *p);
    for (;;) {
        const char *s = p;
        while (p < l->e && is_key_char((unsigned char)*p)) p++;
        if (n_seg < 3) { seg[n_seg] = s; seg_len[n_seg] = (size_t)(p - s); }
        n_seg++;
        if (p < l->e && *p == '.') { p++; continue; }
        break;
    }
    if (!find_key(seg[0], seg_len[0], n_seg - 1, &ki, &known) || n_seg > 3) {
        if (!known) return perr(P, l->line, col_of(l, ks), "unknown key '%.*s'", (int)seg_len[0], seg[0]);
        /* the name exists with another number of indices: say which */
        {
            size_t msg = 0;
            char shapes[160];
            shapes[0] = '\0';
            for (size_t i = 0; i < emgss__mf_n_keys; i++)
                if (strlen(emgss__mf_keys[i].key) == seg_len[0] && memcmp(emgss__mf_keys[i].key, seg[0], seg_len[0]) == 0) {
                    key_shape(&emgss__mf_keys[i], shape, sizeof shape);
                    msg += (size_t)snprintf(shapes + msg, sizeof shapes - msg, "%s%s", msg ? " or " : "", shape);
                    if (msg >= sizeof shapes) break;
                }
            return perr(P, l->line, col_of(l, ks), "unknown key '%.*s': expected %s", (int)(p - ks), ks, shapes);
        }
    }
    l->ki = ki;
    {
        const emgss__mf_key *k = &emgss__mf_keys[ki];
        key_shape(k, shape, sizeof shape);
        for (size_t j = 0; j + 1 < n_seg; j++) {
            const char *s = seg[j + 1];
            size_t n = seg_len[j + 1], v = 0;
            l->idx_s[j] = s;
            if (k->idx[j] == EMGSS__MF_D_NF) {
                size_t f;
                for (f = 0; f < EMGSS_EST_NF; f++)
                    if (strlen(emgss__mf_feat_names[f]) == n && memcmp(emgss__mf_feat_names[f], s, n) == 0) break;
                if (f == EMGSS_EST_NF)
                    return perr(P, l->line, col_of(l, s), "bad index '%.*s' in %s: FEAT is rms, wc or mav",
                                (int)n, s, shape);
                v = f;
            } else {
                size_t i;
                if (n == 0) return perr(P, l->line, col_of(l, s), "missing index in %s", shape);
                for (i = 0; i < n; i++) {
                    if (!is_digit((unsigned char)s[i]))
                        return perr(P, l->line, col_of(l, s), "bad index '%.*s' in %s: expected a number",
                                    (int)n, s, shape);
                    if (v < 100000u) v = v * 10u + (size_t)(s[i] - '0');
                }
                if (v >= emgss__mf_dim_cap(k->idx[j]))
                    return perr(P, l->line, col_of(l, s), "index %zu out of range in %s: at most %zu", v,
                                shape, emgss__mf_dim_cap(k->idx[j]) - 1u);
            }
            l->i[j] = v;
        }
    }
    {
        const char *key_end = p;
        while (p < l->e && is_blank((unsigned char)*p)) p++;
        if (p >= l->e || *p != '=')
            return perr(P, l->line, col_of(l, p), "expected '=' after the key '%.*s'", (int)(key_end - ks), ks);
    }
    l->vals = p + 1;
    return EMGSS_OK;
}

/* Dynamic index bounds: indices that fit the capacity but not this model's counts. */
static emgss_status check_index(parser *P, const mline *l)
{
    const emgss__mf_key *k = &emgss__mf_keys[l->ki];
    char shape[64];
    for (int j = 0; j < 2; j++) {
        size_t n;
        if (k->idx[j] == EMGSS__MF_D_NONE) break;
        n = emgss__mf_dim_count(k->idx[j], P->c, l->i[0]);
        if (l->i[j] >= n) {
            key_shape(k, shape, sizeof shape);
            if (n == 0)
                return perr(P, l->line, col_of(l, l->idx_s[j]), "index %zu out of range in %s: there are none (%s = 0)",
                            l->i[j], shape, emgss__mf_dim_what(k->idx[j]));
            return perr(P, l->line, col_of(l, l->idx_s[j]), "index %zu out of range in %s: 0..%zu (%s = %zu)",
                        l->i[j], shape, n - 1u, emgss__mf_dim_what(k->idx[j]), n);
        }
    }
    return EMGSS_OK;
}

/* v rounded to emgss_real (and back), +-inf when it does not fit (no undefined conversion). */
static double round_to_real(double v)
{
#if EMGSS_REAL_IS_FLOAT
    if (fabs(v) > (double)FLT_MAX) return v > 0 ? HUGE_VAL : -HUGE_VAL;
#endif
    return (double)(emgss_real)v;
}

/* First value of a line (after '=' and blanks). */
static const char *first_value(const mline *l)
{
    const char *q = l->vals;
    while (q < l->e && is_blank((unsigned char)*q)) q++;
    return q;
}

/* The phrase for "the value of field X". */
static void value_name(const emgss__mf_key *k, const emgss__mf_col *col, char *buf, size_t cap)
{
    if (k->cols) snprintf(buf, cap, "%s", col->name);
    else snprintf(buf, cap, "%s", k->key);
}

/* Parses and stores the values of line l into P->c. */
static emgss_status parse_values(parser *P, const mline *l)
{
    const emgss__mf_key *k = &emgss__mf_keys[l->ki];
    size_t nv = emgss__mf_n_values(k, P->c, l->i[0]), got = 0;
    const char *p = l->vals;
    char kname[64];
    line_key(l, kname, sizeof kname);
    for (;;) {
        const char *s, *e;
        const emgss__mf_col *col;
        char vname[48], rng[96];
        double v;
        while (p < l->e && is_blank((unsigned char)*p)) p++;
        if (p >= l->e) break;
        s = p;
        while (p < l->e && !is_blank((unsigned char)*p)) p++;
        e = p;
        if (got >= nv) {
            if (k->rep != EMGSS__MF_D_NONE)
                return perr(P, l->line, col_of(l, s), "too many values for '%s': expected %zu (%s)", kname, nv,
                            emgss__mf_dim_what(k->rep));
            return perr(P, l->line, col_of(l, s), "too many values for '%s': expected %zu", kname, nv);
        }
        col = emgss__mf_col_of(k, got);
        value_name(k, col, vname, sizeof vname);
        if (emgss__mf_is_enum(col->t)) {
            size_t i, ne = emgss__mf_enum_count(col->t);
            for (i = 0; i < ne; i++) {
                const char *nm = emgss__mf_enum_name(col->t, i);
                if (strlen(nm) == (size_t)(e - s) && memcmp(nm, s, (size_t)(e - s)) == 0) break;
            }
            if (i == ne) {
                char opts[128];
                size_t o = 0;
                opts[0] = '\0';
                for (size_t j = 0; j < ne; j++)
                    o += (size_t)snprintf(opts + o, sizeof opts - o, "%s%s", j ? ", " : "", emgss__mf_enum_name(col->t, j));
                return perr(P, l->line, col_of(l, s), "bad value '%.*s' for %s: expected one of %s", (int)(e - s), s,
                            vname, opts);
            }
            v = (double)i;
        } else {
            if (!emgss__mf_parse_num(s, e, &v))
                return perr(P, l->line, col_of(l, s), "non-numeric value '%.*s' for %s%s%s", (int)(e - s), s, vname,
                            k->cols ? " of " : "", k->cols ? kname : "");
            if (emgss__mf_is_int(col->t) && v != floor(v))
                return perr(P, l->line, col_of(l, s), "%s = %.*s: expected an integer", vname, (int)(e - s), s);
            if (col->t == EMGSS__MF_REAL) v = round_to_real(v); /* the stored value is what is checked */
            if (!emgss__mf_in_range(col, P->c, v)) {
                emgss__mf_range_text(col, P->c, rng, sizeof rng);
                if (!isfinite(v))
                    return perr(P, l->line, col_of(l, s), "%s = %.*s out of range: not a finite %s", vname,
                                (int)(e - s), s, col->t == EMGSS__MF_REAL && EMGSS_REAL_IS_FLOAT ? "float" : "double");
                return perr(P, l->line, col_of(l, s), "%s = %.*s out of range %s", vname, (int)(e - s), s, rng);
            }
        }
        emgss__mf_set(col->t, (char *)P->c + emgss__mf_offset(k, P->c, l->i[0], l->i[1], got), v);
        got++;
    }
    if (got < nv) {
        if (k->rep != EMGSS__MF_D_NONE)
            return perr(P, l->line, col_of(l, l->e), "too few values for '%s': %zu of %zu (%s)", kname, got, nv,
                        emgss__mf_dim_what(k->rep));
        {
            const emgss__mf_col *col = emgss__mf_col_of(k, got);
            return perr(P, l->line, col_of(l, l->e), "too few values for '%s': %zu of %zu (missing %s)", kname, got,
                        nv, col->name);
        }
    }
    return EMGSS_OK;
}

static size_t *seen_at(parser *P, size_t ki, size_t i0, size_t i1)
{
    return &P->seen[(ki * P->cap0 + i0) * P->cap1 + i1];
}

/* Missing keys of a phase (after its lines are read). */
static emgss_status check_missing(parser *P, unsigned phase)
{
    for (size_t ki = 0; ki < emgss__mf_n_keys; ki++) {
        const emgss__mf_key *k = &emgss__mf_keys[ki];
        size_t n0, n1;
        if (k->phase != phase || k->since > P->version) continue;
        n0 = k->idx[0] == EMGSS__MF_D_NONE ? 1 : emgss__mf_dim_count(k->idx[0], P->c, 0);
        for (size_t i0 = 0; i0 < n0; i0++) {
            n1 = k->idx[1] == EMGSS__MF_D_NONE ? 1 : emgss__mf_dim_count(k->idx[1], P->c, i0);
            for (size_t i1 = 0; i1 < n1; i1++) {
                if (*seen_at(P, ki, i0, i1)) continue;
                {
                    mline tmp;
                    char kname[64], why[96];
                    memset(&tmp, 0, sizeof tmp);
                    tmp.ki = ki;
                    tmp.i[0] = i0;
                    tmp.i[1] = i1;
                    line_key(&tmp, kname, sizeof kname);
                    why[0] = '\0';
                    if (k->idx[1] == EMGSS__MF_D_CHFEAT)
                        snprintf(why, sizeof why, " (the channel's n_feat = %zu)", n1);
                    else if (k->idx[1] == EMGSS__MF_D_NF)
                        snprintf(why, sizeof why, " (one line per channel C < n_ch = %zu and feature rms, wc, mav)", n0);
                    else if (k->idx[0] != EMGSS__MF_D_NONE)
                        snprintf(why, sizeof why, " (%s = %zu)", emgss__mf_dim_what(k->idx[0]), n0);
                    return perr(P, P->end_line, 1, "missing key '%s'%s", kname, why);
                }
            }
        }
    }
    return EMGSS_OK;
}

static emgss_status run_phase(parser *P, unsigned phase)
{
    emgss_status st;
    for (size_t i = 0; i < P->n_lines; i++) {
        const mline *l = &P->lines[i];
        if (emgss__mf_keys[l->ki].phase != phase) continue;
        if ((st = check_index(P, l)) != EMGSS_OK) return st;
        if ((st = parse_values(P, l)) != EMGSS_OK) return st;
    }
    return check_missing(P, phase);
}

/* Line of the (first) key line with base name `key` and no index, for cross-field messages. */
static const mline *find_line(const parser *P, const char *key)
{
    for (size_t i = 0; i < P->n_lines; i++)
        if (strcmp(emgss__mf_keys[P->lines[i].ki].key, key) == 0) return &P->lines[i];
    return NULL;
}

/* Content end of a line: before a '#' comment, without trailing blanks. */
static const char *content_end(const char *s, const char *e)
{
    const char *h;
    if (e <= s) return s;
    h = memchr(s, '#', (size_t)(e - s));
    if (h) e = h;
    while (e > s && is_blank((unsigned char)e[-1])) e--;
    return e;
}

/* Is there an `end` line after line 1? (Checked before the keys, so that a cut-off file is
 * reported as truncated rather than by whatever its last partial line looks like.) */
static int has_end_line(const char *p, const char *end)
{
    const char *nl = memchr(p, '\n', (size_t)(end - p));
    while (nl) {
        const char *q = nl + 1, *le, *ce;
        nl = memchr(q, '\n', (size_t)(end - q));
        le = nl ? nl : end;
        if (le > q && le[-1] == '\r') le--;
        ce = content_end(q, le);
        while (q < ce && is_blank((unsigned char)*q)) q++;
        if (ce - q == 3 && memcmp(q, "end", 3) == 0) return 1;
    }
    return 0;
}

/* Line and column of the byte at q (or just past the text when q == text + len), counting
 * from the first byte of the text (a BOM counts as three columns, as on line 1's messages). */
static void text_pos(const char *text, const char *q, size_t *line, size_t *col)
{
    size_t ln = 1, cl = 1;
    for (const char *t = text; t < q; t++) {
        if (*t == '\n') { ln++; cl = 1; } else cl++;
    }
    *line = ln;
    *col = cl;
}

/* The whole text: not empty, no NUL byte. */
static emgss_status check_bytes(parser *P, const char *text, size_t len)
{
    const char *nul;
    size_t ln, cl;
    if (len == 0) return perr(P, 0, 0, "empty file: not an emgss model file (expected 'emgss-model %u')",
                              (unsigned)EMGSS_MODEL_FILE_VERSION);
    nul = memchr(text, '\0', len);
    if (nul) {
        text_pos(text, nul, &ln, &cl);
        return perr(P, ln, cl, "NUL byte: not a text file");
    }
    return EMGSS_OK;
}

/* Line 1, content [q, ce): "emgss-model N" exactly (a comment may follow); sets P->version.
 * Then the whole text [text, end) must have an `end` line. */
static emgss_status read_magic(parser *P, const mline *l, const char *q, const char *ce, const char *text,
                               const char *end)
{
    static const char magic[] = "emgss-model";
    const char *v, *d;
    unsigned long ver = 0;
    size_t ln, cl;
    if (l->line != 1 || (size_t)(ce - q) < sizeof magic - 1 || memcmp(q, magic, sizeof magic - 1) != 0 ||
        (q + sizeof magic - 1 < ce && !is_blank((unsigned char)q[sizeof magic - 1])))
        return perr(P, 1, 1, "not an emgss model file: expected 'emgss-model %u' as the first line",
                    (unsigned)EMGSS_MODEL_FILE_VERSION);
    v = q + sizeof magic - 1;
    while (v < ce && is_blank((unsigned char)*v)) v++;
    if (v == ce) return perr(P, 1, col_of(l, v), "missing model-file version after 'emgss-model'");
    for (d = v; d < ce && is_digit((unsigned char)*d); d++)
        if (ver < 100000ul) ver = ver * 10ul + (unsigned long)(*d - '0');
    if (d == v || d != ce)
        return perr(P, 1, col_of(l, v), "bad model-file version '%.*s': expected a whole number", (int)(ce - v), v);
    if (ver == 0 || ver > EMGSS_MODEL_FILE_VERSION)
        return perr(P, 1, col_of(l, v), "unsupported model-file version %lu: this emgss reads versions 1..%u%s", ver,
                    (unsigned)EMGSS_MODEL_FILE_VERSION, ver > EMGSS_MODEL_FILE_VERSION ? " (a newer emgss wrote it)" : "");
    P->version = (unsigned)ver;
    if (!has_end_line(q, end)) {
        text_pos(text, end, &ln, &cl); /* the position just past the last byte */
        return perr(P, ln, cl, "truncated file: no closing 'end' line (the file ends at line %zu)",
                    cl == 1 && ln > 1 ? ln - 1 : ln);
    }
    return EMGSS_OK;
}

/* A key line (content starting at q): parsed, checked for a duplicate, appended to P->lines. */
static emgss_status add_key_line(parser *P, mline *l, const char *q, size_t *n_alloc)
{
    emgss_status st;
    size_t *s;
    if (P->n_lines == *n_alloc) {
        size_t nn = *n_alloc ? 2 * *n_alloc : 256;
        mline *nl2 = realloc(P->lines, nn * sizeof *nl2);
        if (!nl2) return perr_oom(P);
        P->lines = nl2;
        *n_alloc = nn;
    }
    if ((st = parse_key(P, l, q)) != EMGSS_OK) return st;
    s = seen_at(P, l->ki, l->i[0], l->i[1]);
    if (*s) {
        char kname[64];
        line_key(l, kname, sizeof kname);
        return perr(P, l->line, col_of(l, q), "duplicate key '%s' (first given on line %zu)", kname,
                    P->lines[*s - 1].line);
    }
    *s = P->n_lines + 1;
    P->lines[P->n_lines++] = *l;
    return EMGSS_OK;
}

/* A channel_names / joint_names line (content [q, ce)) into P->names: EMGSS_OK or an error. */
static emgss_status names_line(parser *P, const mline *l, const char *q, const char *ce, int which, const char *vals)
{
    const char *at = q;
    char msg[96];
    const char *key = which ? "joint_names" : "channel_names";
    if (P->version < 7)
        return perr(P, l->line, col_of(l, q), "'%s' needs model-file version 7 (the file says %u)", key, P->version);
    if (P->names_line[which])
        return perr(P, l->line, col_of(l, q), "duplicate key '%s' (first given on line %zu)", key, P->names_line[which]);
    P->names_line[which] = l->line;
    const char *why = which ? emgss__mf_names_decode(vals, ce, P->names.joint, EMGSS_EST_MAX_JOINTS, &P->names.n_joints,
                                                     &at, msg, sizeof msg)
                            : emgss__mf_names_decode(vals, ce, P->names.ch, EMGSS_EST_MAX_CH, &P->names.n_ch, &at, msg,
                                                     sizeof msg);
    if (why) return perr(P, l->line, col_of(l, at), "%s: %s", key, why);
    if ((which ? P->names.n_joints : P->names.n_ch) == 0)
        return perr(P, l->line, col_of(l, vals), "%s: no names after '='", key);
    return EMGSS_OK;
}

/* After the keys: each names line holds as many names as the model has channels / joints. */
static emgss_status check_names(parser *P)
{
    char msg[160];
    const char *why = emgss__mf_names_check(&P->names, P->c, msg, sizeof msg);
    if (!why) return EMGSS_OK;
    const int which = P->names.n_ch != 0 && P->names.n_ch != P->c->n_ch ? 0 : 1;
    return perr(P, P->names_line[which], 1, "%s", why);
}

/* Splits the text into lines: line 1 is the magic, then key lines (kept in P->lines) up to the
 * `end` line; blank and comment lines are skipped, and nothing may follow `end`. */
static emgss_status split_lines(parser *P, const char *text, size_t len)
{
    const char *p = text, *end = text + len;
    size_t line_no = 0, n_alloc = 0;
    int have_magic = 0, have_end = 0, which = 0;
    const char *vals = NULL;
    emgss_status st;
    if (len >= 3 && memcmp(p, "\xEF\xBB\xBF", 3) == 0) p += 3; /* UTF-8 BOM */
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        const char *le = nl ? nl : end, *ce, *q;
        mline l;
        line_no++;
        if (le > p && le[-1] == '\r') le--;
        memset(&l, 0, sizeof l);
        l.line = line_no;
        l.s = (line_no == 1 && p != text) ? text : p; /* columns count the BOM bytes */
        ce = content_end(p, le);
        l.e = ce;
        q = p;
        while (q < ce && is_blank((unsigned char)*q)) q++;
        if (!have_magic) {
            if ((st = read_magic(P, &l, q, ce, text, end)) != EMGSS_OK) return st;
            have_magic = 1;
        } else if (q == ce) {
            /* blank or comment line */
        } else if (have_end) {
            return perr(P, line_no, col_of(&l, q), "text after 'end' (the model ends at line %zu)", P->end_line);
        } else if ((size_t)(ce - q) == 3 && memcmp(q, "end", 3) == 0) {
            have_end = 1;
            P->end_line = line_no;
        } else if (emgss__mf_names_key(q, ce, &which, &vals)) {
            if ((st = names_line(P, &l, q, ce, which, vals)) != EMGSS_OK) return st;
        } else if ((st = add_key_line(P, &l, q, &n_alloc)) != EMGSS_OK) {
            return st;
        }
        if (!nl) break;
        p = nl + 1;
    }
    if (!have_end) return perr(P, line_no, 1, "truncated file: no closing 'end' line"); /* not reached */
    return EMGSS_OK;
}

/* After phase 1: every channel header's n_feat equals the cfg's n_feat. */
static emgss_status check_channel_feat(parser *P)
{
    for (size_t i = 0; i < P->n_lines; i++) {
        const mline *l = &P->lines[i];
        const emgss__mf_key *k = &emgss__mf_keys[l->ki];
        if (k->phase == 1 && P->c->channels[l->i[0]].n_feat != P->c->n_feat) {
            /* column of the 4th value (n_feat) */
            const char *q = l->vals;
            for (int t = 0; t < 4; t++) {
                while (q < l->e && is_blank((unsigned char)*q)) q++;
                if (t < 3) while (q < l->e && !is_blank((unsigned char)*q)) q++;
            }
            return perr(P, l->line, col_of(l, q), "n_feat = %u of channel.%zu must equal n_feat = %u",
                        (unsigned)P->c->channels[l->i[0]].n_feat, l->i[0], (unsigned)P->c->n_feat);
        }
    }
    return EMGSS_OK;
}

static emgss_status parse_text(parser *P, const char *text, size_t len)
{
    emgss_status st;
    char msg[256];
    const char *kn = NULL;
    if ((st = check_bytes(P, text, len)) != EMGSS_OK) return st;
    if ((st = split_lines(P, text, len)) != EMGSS_OK) return st;
    /* phase 0: the scalars, which give every count */
    if ((st = run_phase(P, 0)) != EMGSS_OK) return st;
    if (emgss__mf_check_dims(P->c, msg, sizeof msg, &kn)) {
        const mline *l = find_line(P, kn);
        return perr(P, l ? l->line : P->end_line, l ? col_of(l, first_value(l)) : 1u, "%s", msg);
    }
    /* phase 1: channel headers (they size the channels' coefficient rows) */
    if ((st = run_phase(P, 1)) != EMGSS_OK) return st;
    if ((st = check_channel_feat(P)) != EMGSS_OK) return st;
    /* phase 2: everything else */
    if ((st = run_phase(P, 2)) != EMGSS_OK) return st;
    return check_names(P);
}

emgss_status emgss_model_parse(const char *text, size_t len, const char *name, emgss_est_cfg *cfg,
                               emgss_io_err *err)
{
    return emgss_model_parse_names(text, len, name, cfg, NULL, err);
}

emgss_status emgss_model_parse_names(const char *text, size_t len, const char *name, emgss_est_cfg *cfg,
                                     emgss_model_names *names, emgss_io_err *err)
{
    parser P;
    emgss_status st;
    memset(&P, 0, sizeof P);
    P.name = name ? name : "<memory>";
    P.err = err;
    if (!cfg || (!text && len)) {
        emgss__io_errf(err, P.name, 0, 0, "no configuration or text given");
        return EMGSS_EINVAL;
    }
    P.cap0 = EMGSS_UKF_MAX_M > EMGSS_DYN_MAX_PAIRS ? EMGSS_UKF_MAX_M : EMGSS_DYN_MAX_PAIRS;
    if (P.cap0 < EMGSS_UKF_MAX_N) P.cap0 = EMGSS_UKF_MAX_N;
    if (P.cap0 < EMGSS_EST_MAX_CH) P.cap0 = EMGSS_EST_MAX_CH;
    if (P.cap0 < EMGSS_KREAD_K_LEN) P.cap0 = EMGSS_KREAD_K_LEN;   /* kread_c.K, kread_y.K */
    P.cap1 = EMGSS_EST_NF > EMGSS_DYN_MAX_FEAT ? EMGSS_EST_NF : EMGSS_DYN_MAX_FEAT;
    P.seen = calloc(emgss__mf_n_keys * P.cap0 * P.cap1, sizeof *P.seen);
    P.c = calloc(1, sizeof *P.c);
    if (!P.seen || !P.c) {
        st = perr_oom(&P);
    } else {
        st = parse_text(&P, text, len);
        if (st == EMGSS_OK) memcpy(cfg, P.c, sizeof *cfg);
        if (st == EMGSS_OK && names) *names = P.names;
    }
    free(P.seen);
    free(P.c);
    free(P.lines);
    return st;
}

emgss_status emgss_model_read(const char *path, emgss_est_cfg *cfg, emgss_io_err *err)
{
    return emgss_model_read_names(path, cfg, NULL, err);
}

emgss_status emgss_model_read_names(const char *path, emgss_est_cfg *cfg, emgss_model_names *names,
                                    emgss_io_err *err)
{
    FILE *fp;
    char *buf = NULL;
    size_t len = 0, cap = 0;
    emgss_status st;
    int is_stdin;
    if (!path || !*path || !cfg) {
        emgss__io_errf(err, path ? path : "", 0, 0, "no model file name or configuration given");
        return EMGSS_EINVAL;
    }
    is_stdin = strcmp(path, "-") == 0;
    fp = is_stdin ? stdin : fopen(path, "rb");
    if (!fp) {
        emgss__io_errf(err, path, 0, 0, "cannot open: %s", strerror(errno));
        return EMGSS_EIO;
    }
    for (;;) {
        size_t n;
        if (len == cap) {
            size_t nc = cap ? 2 * cap : 65536;
            char *nb;
            if (cap >= EMGSS_MODEL_FILE_MAX_BYTES) {
                emgss__io_errf(err, path, 0, 0, "file larger than %u bytes: not a model file",
                               (unsigned)EMGSS_MODEL_FILE_MAX_BYTES);
                free(buf);
                if (!is_stdin) fclose(fp);
                return EMGSS_EPARSE;
            }
            nb = realloc(buf, nc);
            if (!nb) {
                emgss__io_errf(err, path, 0, 0, "out of memory");
                free(buf);
                if (!is_stdin) fclose(fp);
                return EMGSS_ENOMEM;
            }
            buf = nb;
            cap = nc;
        }
        n = fread(buf + len, 1, cap - len, fp);
        len += n;
        if (n == 0) break;
    }
    if (ferror(fp)) {
        emgss__io_errf(err, path, 0, 0, "read error: %s", strerror(errno));
        free(buf);
        if (!is_stdin) fclose(fp);
        return EMGSS_EIO;
    }
    if (!is_stdin) fclose(fp);
    st = emgss_model_parse_names(buf, len, path, cfg, names, err);
    free(buf);
    return st;
}

