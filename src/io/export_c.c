/* SPDX-License-Identifier: MIT */
/* export_c.c: an emgss_est_cfg as a C99 header with a const designated initialiser, for firmware. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "io_internal.h"
#include "model_file_internal.h"
#include "internal/est_layout.h"

#define VALUES_PER_LINE 4u

typedef struct export_ctx {
    const emgss_est_cfg *c;
    emgss_io_writer *w;
    int to_float; /* the target's emgss_real: the decimal comments give its shortest form */
} export_ctx;

/* The exact C literal of value v of type t: hex floats (%a is exact), reals inside EMGSS_R(). */
static void c_literal(emgss__mf_vt t, double v, char *buf, size_t cap)
{
    switch (t) {
    case EMGSS__MF_REAL: snprintf(buf, cap, "EMGSS_R(%a)", v); break;
    case EMGSS__MF_F64: snprintf(buf, cap, "%a", v); break;
    case EMGSS__MF_U8:
    case EMGSS__MF_U16: snprintf(buf, cap, "%lu", (unsigned long)v); break;
    case EMGSS__MF_U32: snprintf(buf, cap, "%luu", (unsigned long)v); break;
    case EMGSS__MF_INPUT:
    case EMGSS__MF_INTEG:
    case EMGSS__MF_SIGMA: {
        const char *nm = emgss__mf_enum_cname(t, (size_t)v);
        snprintf(buf, cap, "%s", nm ? nm : "0");
        break;
    }
    }
}

/* The decimal comment: the shortest form of the build's type, or the exact double of a value
 * rounded to the other type. */
static emgss__mf_vt dec_type(const export_ctx *x, emgss__mf_vt t)
{
    return t == EMGSS__MF_REAL && x->to_float != EMGSS_REAL_IS_FLOAT ? EMGSS__MF_F64 : t;
}

static double value_at(const export_ctx *x, const emgss__mf_key *k, size_t i0, size_t i1, size_t v)
{
    return emgss__mf_get(emgss__mf_col_of(k, v)->t, (const char *)x->c + emgss__mf_offset(k, x->c, i0, i1, v));
}

static int export_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    export_ctx *x = vctx;
    emgss_io_writer *w = x->w;
    size_t nv = emgss__mf_n_values(k, x->c, i0);
    char path[128], lit[96], dec[48];
    if (i0 == 0 && i1 == 0 && k->section) {
        emgss_io_writer_puts(w, "    /* ---- ");
        emgss_io_writer_puts(w, k->section);
        emgss_io_writer_puts(w, " ---- */\n");
    }
    if (k->cols) {
        /* a record: one designator per member, with the file's column name as a comment */
        for (size_t v = 0; v < nv; v++) {
            const emgss__mf_col *col = emgss__mf_col_of(k, v);
            double val = value_at(x, k, i0, i1, v);
            emgss__mf_cpath(k, x->c, i0, i1, v, path, sizeof path);
            c_literal(col->t, val, lit, sizeof lit);
            emgss__mf_format(dec_type(x, col->t), val, dec);
            emgss_io_writer_puts(w, "    ");
            emgss_io_writer_puts(w, path);
            emgss_io_writer_puts(w, " = ");
            emgss_io_writer_puts(w, lit);
            emgss_io_writer_puts(w, ",");
            if (col->t == EMGSS__MF_REAL || col->t == EMGSS__MF_F64) {
                emgss_io_writer_puts(w, " /* ");
                emgss_io_writer_puts(w, dec);
                emgss_io_writer_puts(w, " */");
            }
            emgss_io_writer_puts(w, "\n");
        }
    } else if (k->rep == EMGSS__MF_D_NONE) {
        /* a scalar */
        const emgss__mf_col *col = emgss__mf_col_of(k, 0);
        double val = value_at(x, k, 0, 0, 0);
        emgss__mf_cpath(k, x->c, 0, 0, 0, path, sizeof path);
        c_literal(col->t, val, lit, sizeof lit);
        emgss__mf_format(dec_type(x, col->t), val, dec);
        emgss_io_writer_puts(w, "    ");
        emgss_io_writer_puts(w, path);
        emgss_io_writer_puts(w, " = ");
        emgss_io_writer_puts(w, lit);
        emgss_io_writer_puts(w, ",");
        if (col->t == EMGSS__MF_REAL || col->t == EMGSS__MF_F64) {
            emgss_io_writer_puts(w, " /* ");
            emgss_io_writer_puts(w, dec);
            emgss_io_writer_puts(w, " */");
        }
        emgss_io_writer_puts(w, "\n");
    } else {
        /* a run of array elements: the first has a designator, the rest follow in order */
        const emgss__mf_col *col = emgss__mf_col_of(k, 0);
        emgss__mf_cpath(k, x->c, i0, i1, 0, path, sizeof path);
        emgss_io_writer_puts(w, "    ");
        emgss_io_writer_puts(w, path);
        emgss_io_writer_puts(w, " =");
        for (size_t v = 0; v < nv; v++) {
            if (v && v % VALUES_PER_LINE == 0) emgss_io_writer_puts(w, "\n       ");
            c_literal(col->t, value_at(x, k, i0, i1, v), lit, sizeof lit);
            emgss_io_writer_puts(w, " ");
            emgss_io_writer_puts(w, lit);
            emgss_io_writer_puts(w, ",");
        }
        emgss_io_writer_puts(w, "\n");
    }
    return 0;
}

static int valid_ident(const char *s)
{
    size_t n = strlen(s);
    if (n == 0 || n > 63) return 0;
    if (!((s[0] >= 'a' && s[0] <= 'z') || (s[0] >= 'A' && s[0] <= 'Z') || s[0] == '_')) return 0;
    for (size_t i = 1; i < n; i++)
        if (!((s[i] >= 'a' && s[i] <= 'z') || (s[i] >= 'A' && s[i] <= 'Z') || s[i] == '_' ||
              (s[i] >= '0' && s[i] <= '9')))
            return 0;
    return 1;
}

/* Rounds every emgss_real value of the cfg being visited to the target type (float: refused
 * when out of float range, so no value silently becomes infinite). */
typedef struct round_ctx {
    emgss_est_cfg *c;
    int to_float;
    char bad[128];
} round_ctx;

static int round_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    round_ctx *r = vctx;
    size_t nv = emgss__mf_n_values(k, r->c, i0);
    for (size_t v = 0; v < nv; v++) {
        const emgss__mf_col *col = emgss__mf_col_of(k, v);
        char *p = (char *)r->c + emgss__mf_offset(k, r->c, i0, i1, v);
        double val;
        if (col->t != EMGSS__MF_REAL || !r->to_float) continue;
        val = emgss__mf_get(col->t, p);
        if (fabs(val) > (double)FLT_MAX) {
            emgss__mf_cpath(k, r->c, i0, i1, v, r->bad, sizeof r->bad);
            return 1;
        }
        emgss__mf_set(col->t, p, (double)(float)val);
    }
    return 0;
}

/* Copies every value the header writes from src into the cfg being visited (the seal's input:
 * what the constant holds, zero elsewhere). */
typedef struct copy_ctx {
    emgss_est_cfg *dst;
    const emgss_est_cfg *src;
} copy_ctx;

static int copy_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    copy_ctx *x = vctx;
    size_t nv = emgss__mf_n_values(k, x->src, i0);
    for (size_t v = 0; v < nv; v++) {
        const emgss__mf_col *col = emgss__mf_col_of(k, v);
        size_t off = emgss__mf_offset(k, x->src, i0, i1, v);
        emgss__mf_set(col->t, (char *)x->dst + off, emgss__mf_get(col->t, (const char *)x->src + off));
    }
    return 0;
}

/* The seal of what the header holds (estimator.h, emgss_est_cfg.seal): the fingerprint of a
 * cfg made of exactly the written values (src rounded, with its filters), hashed in the
 * target's type, when emgss_est_cfg_check accepts them; else 0 (no seal: a model file may hold
 * a cfg the estimator refuses, and a float build cannot hash for double). EMGSS_ENOMEM. */
static emgss_status seal_of(const emgss_est_cfg *src, int to_float, uint32_t *seal)
{
    copy_ctx x;
    x.src = src;
    x.dst = calloc(1, sizeof *x.dst);
    if (!x.dst) return EMGSS_ENOMEM;
    /* the visitor sizes arrays from the cfg it visits (src); the offsets are the same in both */
    emgss__mf_visit(src, -1, copy_line, &x);
    x.dst->bp_n_sec = src->bp_n_sec;
    x.dst->notch_designed = src->notch_designed;
    memcpy(x.dst->bp_sos, src->bp_sos, sizeof src->bp_sos);
    memcpy(x.dst->notch_sos, src->notch_sos, sizeof src->notch_sos);
    x.dst->wc_table_len = src->wc_table_len;
    memcpy(x.dst->wc_table, src->wc_table, sizeof src->wc_table);
    *seal = emgss_est_cfg_check(x.dst, NULL) == EMGSS_OK ? emgss_est_cfg_fingerprint(x.dst, to_float) : 0u;
    free(x.dst);
    return EMGSS_OK;
}

/* The fixed part of the header: what it is, how to use it, and the checks that refuse a build
 * it does not fit (real type, cfg version, capacities). */
static void write_preamble(emgss_io_writer *w, const emgss_est_cfg *c, const char *base, const char *var,
                           const char *guard, int to_float)
{
    char buf[5120];
    const char *rt = to_float ? "float" : "double";
    size_t n = emgss__mf_dim_count(EMGSS__MF_D_STATE, c, 0), m = emgss__mf_dim_count(EMGSS__MF_D_MEAS, c, 0);
    size_t nr = emgss__mf_dim_count(EMGSS__MF_D_RIDGE, c, 0) - 1u, nq = emgss__mf_dim_count(EMGSS__MF_D_QUAD, c, 0);
    const unsigned np = c->n_pairs;   /* >= 1: the model was checked */
    /* the guard without its _H: the prefix of the size macros */
    int gl = (int)strlen(guard) - 2;
    /* the CMake options of a build at exactly this model's capacities (each >= 1) */
    char caps[320];
    const size_t kk = emgss__mf_dim_count(EMGSS__MF_D_KPROTO, c, 0), kd = emgss__mf_dim_count(EMGSS__MF_D_KIN, c, 0);
    const unsigned wt = c->wc_table_len ? c->wc_table_len : 1u;   /* the WC matrix's values */
    snprintf(caps, sizeof caps,
             "-DEMGSS_UKF_MAX_N=%zu -DEMGSS_UKF_MAX_M=%zu -DEMGSS_MAX_CH=%u -DEMGSS_MAX_JOINTS=%u "
             "-DEMGSS_RIDGE_MAX=%zu -DEMGSS_RIDGE_QMAX=%zu -DEMGSS_MAX_PAIRS=%u -DEMGSS_KREAD_MAX_K=%zu "
             "-DEMGSS_KREAD_MAX_DIM=%zu -DEMGSS_WC_TABLE_MAX=%u", n, m, (unsigned)c->n_ch, (unsigned)c->n_joints,
             nr ? nr : (size_t)1, nq ? nq : (size_t)1, np, kk, kd, wt);
    snprintf(buf, sizeof buf,
             "/* %.200s: generated by emgss %s (emgss export-c / emgss_model_export_c); do not edit. */\n"
             "/*\n"
             " * An emgss estimator configuration (emgss_est_cfg) as a const initialiser for firmware: the\n"
             " * same model as its model file (docs/model-file.md), values exact (hex floats). Use:\n"
             " *\n"
             " *     #include \"%.200s\"\n"
             " *     static emgss_est est;\n"
             " *     static emgss_real est_buf[%.*s_BUF_LEN];   (= emgss_est_buf_len(&%s))\n"
             " *     if (emgss_est_init(&est, &%s, est_buf, %.*s_BUF_LEN) != EMGSS_OK) fault();\n"
             " *\n"
             " * For a build with emgss_real = %s (EMGSS_REAL_IS_FLOAT %d; emgss_real values rounded to\n"
             " * it at export) and capacities at least this model's; with exactly its capacities the\n"
             " * constant and the estimator object carry no unused room. CMake:\n"
             " *   -DEMGSS_REAL_FLOAT=%s %s\n"
             " * The checks below refuse any other build. Only the meaningful parts are listed, the rest\n"
             " * is zero. Include it from one .c file (it defines a static const).\n"
             " */\n"
             "#ifndef %s\n#define %s\n\n#include \"emgss/estimator.h\"\n\n"
             "#if EMGSS_REAL_IS_FLOAT != %d\n"
             "#error \"%.200s was exported for emgss_real = %s (EMGSS_REAL_IS_FLOAT %d) but this build uses the other type: build emgss with -DEMGSS_REAL_FLOAT=%s or re-export it (emgss export-c --real %s)\"\n"
             "#endif\n"
             "#if EMGSS_EST_CFG_VERSION != %u\n"
             "#error \"%.200s holds an emgss_est_cfg of version %u: re-export it with this emgss\"\n"
             "#endif\n"
             "#if EMGSS_UKF_MAX_N < %zu || EMGSS_UKF_MAX_M < %zu\n"
             "#error \"%.200s needs EMGSS_UKF_MAX_N >= %zu and EMGSS_UKF_MAX_M >= %zu (cmake -DEMGSS_UKF_MAX_N=%zu -DEMGSS_UKF_MAX_M=%zu)\"\n"
             "#endif\n"
             "#if EMGSS_EST_MAX_CH < %u || EMGSS_EST_MAX_JOINTS < %u || EMGSS_EST_RIDGE_MAX < %zu || EMGSS_EST_RIDGE_QMAX < %zu || EMGSS_EST_MAX_PAIRS < %u || EMGSS_EST_WC_TABLE_MAX < %u\n"
             "#error \"%.200s needs EMGSS_EST_MAX_CH >= %u, EMGSS_EST_MAX_JOINTS >= %u, EMGSS_EST_RIDGE_MAX >= %zu, EMGSS_EST_RIDGE_QMAX >= %zu, EMGSS_EST_MAX_PAIRS >= %u, EMGSS_EST_WC_TABLE_MAX >= %u\"\n"
             "#endif\n\n"
             "/* Sizes of this model, in elements (emgss_est_buf_len, emgss_est_frame_len, n = 3 n_joints,\n"
             " * m = emgss_est_meas_len): static arrays in firmware can use them. */\n"
             "#if EMGSS_FILTER_DESIGN\n#define %.*s_BUF_LEN %zuu\n#else /* the WC matrix from the constant: no room to build it */\n"
             "#define %.*s_BUF_LEN %zuu\n#endif\n#define %.*s_FRAME_LEN %zuu\n#define %.*s_N_CH %uu\n"
             "#define %.*s_N_JOINTS %uu\n#define %.*s_N_STATE %zuu\n#define %.*s_N_MEAS %zuu\n"
             "/* The capacities it needs (emgss_config.h): EMGSS_UKF_MAX_N, _M, EMGSS_MAX_CH, _JOINTS,\n"
             " * EMGSS_RIDGE_MAX, _QMAX, EMGSS_MAX_PAIRS, EMGSS_KREAD_MAX_K, _DIM (0: no kernel read-out),\n"
             " * EMGSS_WC_TABLE_MAX. */\n"
             "#define %.*s_CAPS \"%s\"\n\n",
             base, EMGSS_VERSION, base, gl, guard, var, var, gl, guard, rt, to_float,
             to_float ? "ON" : "OFF", caps, guard, guard, to_float, base, rt, to_float, to_float ? "ON" : "OFF", rt,
             (unsigned)EMGSS_EST_CFG_VERSION, base, (unsigned)EMGSS_EST_CFG_VERSION, n, m, base, n, m, n, m,
             (unsigned)c->n_ch, (unsigned)c->n_joints, nr, nq, np, wt, base, (unsigned)c->n_ch, (unsigned)c->n_joints, nr,
             nq, np, wt,
             gl, guard, emgss_est_buf_len(c), gl, guard, emgss__est_buf_len_no_design(c), gl, guard, emgss_est_frame_len(c), gl, guard, (unsigned)c->n_ch, gl,
             guard, (unsigned)c->n_joints, gl, guard, n, gl, guard, m, gl, guard, caps);
    emgss_io_writer_puts(w, buf);
    if (kk) {   /* the kernel read-out's capacities (kread.h) */
        snprintf(buf, sizeof buf,
                 "#if EMGSS_KREAD_MAX_K < %zu || EMGSS_KREAD_MAX_DIM < %zu\n"
                 "#error \"%.200s needs EMGSS_KREAD_MAX_K >= %zu and EMGSS_KREAD_MAX_DIM >= %zu (its kernel read-out)\"\n"
                 "#endif\n\n", kk, kd, base, kk, kd);
        emgss_io_writer_puts(w, buf);
    }
}

/* A names macro: "#define <UPPER>_<WHAT> \"a\", \"b\"" (C string literals, escaped). */
static void put_names_macro(emgss_io_writer *w, const char *guard, const char *what,
                            const char (*nm)[EMGSS_MODEL_NAME_MAX], unsigned n)
{
    emgss_io_writer_puts(w, "#define ");
    emgss_io_writer_write(w, guard, strlen(guard) - 2); /* the guard without its _H */
    emgss_io_writer_puts(w, what);
    for (unsigned i = 0; i < n; i++) {
        emgss_io_writer_puts(w, i ? ", \"" : " \"");
        for (const unsigned char *p = (const unsigned char *)nm[i]; *p; p++) {
            char b[8];
            if (*p == '"' || *p == '\\') snprintf(b, sizeof b, "\\%c", *p);
            else if (*p < 0x20 || *p >= 0x7f || *p == '?') snprintf(b, sizeof b, "\\%03o", (unsigned)*p);
            else { b[0] = (char)*p; b[1] = '\0'; }
            emgss_io_writer_puts(w, b);
        }
        emgss_io_writer_puts(w, "\"");
    }
    emgss_io_writer_puts(w, "\n");
}

/* The stored names as macros (none when names holds none). */
static void write_names(emgss_io_writer *w, const emgss_model_names *names, const char *guard)
{
    if (!names || (!names->n_ch && !names->n_joints)) return;
    emgss_io_writer_puts(w, "/* The calibration trials' EMG column names in the model's channel order (the order of\n"
                            " * emgss_est_process's input channels) and the joint names, as C string lists:\n"
                            " * static const char *const names[] = { X_CHANNEL_NAMES }; */\n");
    if (names->n_ch) put_names_macro(w, guard, "_CHANNEL_NAMES", names->ch, names->n_ch);
    if (names->n_joints) put_names_macro(w, guard, "_JOINT_NAMES", names->joint, names->n_joints);
    emgss_io_writer_puts(w, "\n");
}

/* One designed array: a count line, then its n values (rounded to the target's type). */
static void export_sos(export_ctx *x, const char *count, unsigned cnt, const char *arr, const emgss_real *sos,
                       size_t n)
{
    char lit[96];
    snprintf(lit, sizeof lit, "    .%s = %u,\n    .%s[0] =", count, cnt, arr);
    emgss_io_writer_puts(x->w, lit);
    for (size_t v = 0; v < n; v++) {
        if (v && v % VALUES_PER_LINE == 0) emgss_io_writer_puts(x->w, "\n       ");
        double val = x->to_float ? (double)(float)sos[v] : (double)sos[v];
        c_literal(EMGSS__MF_REAL, val, lit, sizeof lit);
        emgss_io_writer_puts(x->w, " ");
        emgss_io_writer_puts(x->w, lit);
        emgss_io_writer_puts(x->w, ",");
    }
    emgss_io_writer_puts(x->w, "\n");
}

/* The band-pass and notch designed at export (d: the model after
 * emgss_est_cfg_design_filters, in the build's emgss_real), rounded to the target's type like
 * every other value: the firmware's init uses them and needs no design code. A model that
 * designs nothing (no filter, frame-rate input) gets no lines. */
static void export_filters(export_ctx *x, const emgss_est_cfg *d)
{
    if (d->bp_n_sec || d->notch_designed || d->wc_table_len)
        emgss_io_writer_puts(x->w, "    /* ---- filters and the WC matrix designed at export ---- */\n");
    if (d->bp_n_sec) export_sos(x, "bp_n_sec", d->bp_n_sec, "bp_sos", d->bp_sos, EMGSS_SOS_COEF_LEN(d->bp_n_sec));
    if (d->notch_designed) export_sos(x, "notch_designed", 1u, "notch_sos", d->notch_sos, EMGSS_SOS_COEF_LEN(1));
    if (d->wc_table_len) export_sos(x, "wc_table_len", d->wc_table_len, "wc_table", d->wc_table, d->wc_table_len);
}

/* The file name goes into comments and #error strings: keep it plain. */
static void plain_base(const char *path, char *bname, size_t cap)
{
    const char *base = strrchr(path, '/');
    size_t i = 0;
    base = base ? base + 1 : path;
    for (; base[i] && i + 1 < cap; i++) {
        char ch = base[i];
        int ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '.' ||
                 ch == '_' || ch == '-';
        bname[i] = ok ? ch : '_';
    }
    bname[i] = '\0';
}

emgss_status emgss_model_export_c_real(const char *path, const emgss_est_cfg *cfg, const char *var_name,
                                       emgss_model_real real, emgss_io_err *err)
{
    return emgss_model_export_c_names(path, cfg, NULL, var_name, real, err);
}

emgss_status emgss_model_export_c_names(const char *path, const emgss_est_cfg *cfg, const emgss_model_names *names,
                                        const char *var_name, emgss_model_real real, emgss_io_err *err)
{
    emgss_io_writer w;
    export_ctx x;
    round_ctx r;
    char guard[80], bname[201];
    emgss_status st;
    uint32_t seal = 0;
    int to_float = real == EMGSS_MODEL_REAL_BUILD ? EMGSS_REAL_IS_FLOAT : real == EMGSS_MODEL_REAL_FLOAT;
    if (!var_name) var_name = "emgss_model";
    if (!path || !*path) {
        emgss__io_errf(err, "", 0, 0, "no output file name given");
        return EMGSS_EINVAL;
    }
    if (real != EMGSS_MODEL_REAL_BUILD && real != EMGSS_MODEL_REAL_DOUBLE && real != EMGSS_MODEL_REAL_FLOAT) {
        emgss__io_errf(err, path, 0, 0, "bad real type %d: expected EMGSS_MODEL_REAL_BUILD, _DOUBLE or _FLOAT", (int)real);
        return EMGSS_EINVAL;
    }
    if (!valid_ident(var_name)) {
        emgss__io_errf(err, path, 0, 0, "bad variable name '%s': expected a C identifier of at most 63 characters",
                       var_name);
        return EMGSS_EINVAL;
    }
    st = emgss_model_check(cfg, err);
    if (st != EMGSS_OK) {
        if (err) snprintf(err->path, sizeof err->path, "%s", path);
        return st;
    }
    {
        char msg[160];
        const char *why = emgss__mf_names_check(names, cfg, msg, sizeof msg);
        if (why) {
            emgss__io_errf(err, path, 0, 0, "%s", why);
            return EMGSS_EINVAL;
        }
    }
    /* the values the target build holds: emgss_real ones rounded to its type, then checked again */
    r.c = malloc(sizeof *r.c);
    if (!r.c) {
        emgss__io_errf(err, path, 0, 0, "out of memory");
        return EMGSS_ENOMEM;
    }
    memcpy(r.c, cfg, sizeof *r.c);
    r.to_float = to_float;
    r.bad[0] = '\0';
    if (emgss__mf_visit(r.c, -1, round_line, &r)) {
        emgss__io_errf(err, path, 0, 0, "%s does not fit a float (|value| > %g): cannot export for --real float",
                       r.bad + 1, (double)FLT_MAX);
        free(r.c);
        return EMGSS_EINVAL;
    }
    st = emgss_model_check(r.c, err);
    if (st != EMGSS_OK) {
        if (err) snprintf(err->path, sizeof err->path, "%s", path);
        free(r.c);
        return st;
    }
    {
        size_t i = 0;
        for (const char *p = var_name; *p && i + 3 < sizeof guard; p++, i++)
            guard[i] = (*p >= 'a' && *p <= 'z') ? (char)(*p - 'a' + 'A') : *p;
        memcpy(guard + i, "_H", 3);
    }
    plain_base(path, bname, sizeof bname);
    /* the filters, designed in this build from the model as given (before the rounding) */
    {
        emgss_est_cfg *d = malloc(sizeof *d);
        if (!d) {
            emgss__io_errf(err, path, 0, 0, "out of memory");
            free(r.c);
            return EMGSS_ENOMEM;
        }
        memcpy(d, cfg, sizeof *d);
        /* a model init cannot design for (it would refuse it the same way) is exported
         * without designed filters: a build without the design code refuses it at init */
        if (emgss_est_cfg_design_filters(d) != EMGSS_OK) d->bp_n_sec = d->notch_designed = 0, d->wc_table_len = 0;
        r.c->bp_n_sec = d->bp_n_sec;
        r.c->notch_designed = d->notch_designed;
        memcpy(r.c->bp_sos, d->bp_sos, sizeof d->bp_sos);
        memcpy(r.c->notch_sos, d->notch_sos, sizeof d->notch_sos);
        r.c->wc_table_len = d->wc_table_len;
        memcpy(r.c->wc_table, d->wc_table, sizeof d->wc_table);
        free(d);
    }
    if (seal_of(r.c, to_float, &seal) != EMGSS_OK) {
        emgss__io_errf(err, path, 0, 0, "out of memory");
        free(r.c);
        return EMGSS_ENOMEM;
    }
    st = emgss_io_writer_open(&w, path, err);
    if (st != EMGSS_OK) {
        free(r.c);
        return st;
    }
    write_preamble(&w, r.c, bname, var_name, guard, to_float);
    write_names(&w, names, guard);
    emgss_io_writer_puts(&w, "static const emgss_est_cfg ");
    emgss_io_writer_puts(&w, var_name);
    emgss_io_writer_puts(&w, " = {\n");
    x.c = r.c;
    x.w = &w;
    x.to_float = to_float;
    emgss__mf_visit(r.c, -1, export_line, &x);
    export_filters(&x, r.c);
    {
        /* the seal: emgss_est_cfg_check accepted these values; init verifies it */
        char lit[96];
        snprintf(lit, sizeof lit, "    /* ---- checked by emgss_est_cfg_check at export ---- */\n"
                                  "    .seal = 0x%08lxu,\n", (unsigned long)seal);
        if (seal) emgss_io_writer_puts(&w, lit);
        else emgss_io_writer_puts(&w, "    /* not sealed (.seal 0): emgss_est_cfg_check refuses it, or this build cannot hash\n"
                                      "     * the target's type; a build with EMGSS_FULL_CFG_CHECK OFF refuses it */\n");
    }
    emgss_io_writer_puts(&w, "};\n\n#endif /* ");
    emgss_io_writer_puts(&w, guard);
    emgss_io_writer_puts(&w, " */\n");
    free(r.c);
    return emgss_io_writer_close(&w, err);
}

emgss_status emgss_model_export_c(const char *path, const emgss_est_cfg *cfg, const char *var_name,
                                  emgss_io_err *err)
{
    return emgss_model_export_c_real(path, cfg, var_name, EMGSS_MODEL_REAL_BUILD, err);
}
