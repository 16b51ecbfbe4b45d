/* SPDX-License-Identifier: MIT */
/* export_c.c: an emgss_est_cfg as a C99 header with a const designated initialiser, for firmware. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "io_internal.h"
#include "model_file_internal.h"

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

/* The fixed part of the header: what it is, how to use it, and the checks that refuse a build
 * it does not fit (real type, cfg version, capacities). */
static void write_preamble(emgss_io_writer *w, const emgss_est_cfg *c, const char *base, const char *var,
                           const char *guard, int to_float)
{
    char buf[4096];
    const char *rt = to_float ? "float" : "double";
    size_t n = emgss__mf_dim_count(EMGSS__MF_D_STATE, c, 0), m = emgss__mf_dim_count(EMGSS__MF_D_MEAS, c, 0);
    size_t nr = emgss__mf_dim_count(EMGSS__MF_D_RIDGE, c, 0) - 1u, nq = emgss__mf_dim_count(EMGSS__MF_D_QUAD, c, 0);
    /* the guard without its _H: the prefix of the size macros */
    int gl = (int)strlen(guard) - 2;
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
             " * it at export) and capacities EMGSS_UKF_MAX_N >= %zu, EMGSS_UKF_MAX_M >= %zu (CMake:\n"
             " * -DEMGSS_REAL_FLOAT=%s -DEMGSS_UKF_MAX_N=%zu -DEMGSS_UKF_MAX_M=%zu); the checks below refuse\n"
             " * any other build. Only the meaningful parts are listed, the rest is zero. Include it from\n"
             " * one .c file (it defines a static const).\n"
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
             "#if EMGSS_EST_MAX_CH < %u || EMGSS_EST_MAX_JOINTS < %u || EMGSS_EST_RIDGE_MAX < %zu || EMGSS_EST_RIDGE_QMAX < %zu\n"
             "#error \"%.200s needs EMGSS_EST_MAX_CH >= %u, EMGSS_EST_MAX_JOINTS >= %u, EMGSS_EST_RIDGE_MAX >= %zu, EMGSS_EST_RIDGE_QMAX >= %zu\"\n"
             "#endif\n\n"
             "/* Sizes of this model, in elements (emgss_est_buf_len, emgss_est_frame_len, n = 3 n_joints,\n"
             " * m = emgss_est_meas_len): static arrays in firmware can use them. */\n"
             "#define %.*s_BUF_LEN %zuu\n#define %.*s_FRAME_LEN %zuu\n#define %.*s_N_CH %uu\n"
             "#define %.*s_N_JOINTS %uu\n#define %.*s_N_STATE %zuu\n#define %.*s_N_MEAS %zuu\n\n"
             "static const emgss_est_cfg %s = {\n",
             base, EMGSS_VERSION, base, gl, guard, var, var, gl, guard, rt, to_float, n, m,
             to_float ? "ON" : "OFF", n, m, guard, guard, to_float, base, rt, to_float, to_float ? "ON" : "OFF", rt,
             (unsigned)EMGSS_EST_CFG_VERSION, base, (unsigned)EMGSS_EST_CFG_VERSION, n, m, base, n, m, n, m,
             (unsigned)c->n_ch, (unsigned)c->n_joints, nr, nq, base, (unsigned)c->n_ch, (unsigned)c->n_joints, nr, nq,
             gl, guard, emgss_est_buf_len(c), gl, guard, emgss_est_frame_len(c), gl, guard, (unsigned)c->n_ch, gl,
             guard, (unsigned)c->n_joints, gl, guard, n, gl, guard, m, var);
    emgss_io_writer_puts(w, buf);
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
    emgss_io_writer w;
    export_ctx x;
    round_ctx r;
    char guard[80], bname[201];
    emgss_status st;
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
    st = emgss_io_writer_open(&w, path, err);
    if (st != EMGSS_OK) {
        free(r.c);
        return st;
    }
    write_preamble(&w, r.c, bname, var_name, guard, to_float);
    x.c = r.c;
    x.w = &w;
    x.to_float = to_float;
    emgss__mf_visit(r.c, -1, export_line, &x);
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
