/* SPDX-License-Identifier: MIT */
/* export_c.c: an emgss_est_cfg as a C99 header with a const designated initialiser, for firmware. */
#include <stdio.h>
#include <string.h>
#include "io_internal.h"
#include "model_file_internal.h"

#define VALUES_PER_LINE 4u

typedef struct export_ctx {
    const emgss_est_cfg *c;
    emgss_io_writer *w;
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
            emgss__mf_format(col->t, val, dec);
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
        emgss__mf_format(col->t, val, dec);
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

/* A names macro: "#define <UPPER>_<WHAT> \"a\", \"b\"" (C string literals, escaped). */
static void put_names_macro(emgss_io_writer *w, const char *upper, const char *what, const char (*nm)[EMGSS_MODEL_NAME_MAX],
                            unsigned n)
{
    emgss_io_writer_puts(w, "#define ");
    emgss_io_writer_puts(w, upper);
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

emgss_status emgss_model_export_c(const char *path, const emgss_est_cfg *cfg, const char *var_name,
                                  emgss_io_err *err)
{
    return emgss_model_export_c_names(path, cfg, NULL, var_name, err);
}

emgss_status emgss_model_export_c_names(const char *path, const emgss_est_cfg *cfg, const emgss_model_names *names,
                                        const char *var_name, emgss_io_err *err)
{
    emgss_io_writer w;
    export_ctx x;
    char guard[80], buf[4096], bname[201];
    const char *base;
    emgss_status st;
    if (!var_name) var_name = "emgss_model";
    if (!path || !*path) {
        emgss__io_errf(err, "", 0, 0, "no output file name given");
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
    const char *why = emgss__mf_names_check(names, cfg, buf, sizeof buf);
    if (why) {
        emgss__io_errf(err, path, 0, 0, "%s", why);
        return EMGSS_EINVAL;
    }
    {
        size_t i = 0;
        for (const char *p = var_name; *p && i + 3 < sizeof guard; p++, i++)
            guard[i] = (*p >= 'a' && *p <= 'z') ? (char)(*p - 'a' + 'A') : *p;
        memcpy(guard + i, "_H", 3);
    }
    base = strrchr(path, '/');
    base = base ? base + 1 : path;
    {   /* the file name goes into comments and #error strings: keep it plain */
        size_t i = 0;
        for (; base[i] && i + 1 < sizeof bname; i++) {
            char ch = base[i];
            int ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '.' ||
                     ch == '_' || ch == '-';
            bname[i] = ok ? ch : '_';
        }
        bname[i] = '\0';
        base = bname;
    }
    st = emgss_io_writer_open(&w, path, err);
    if (st != EMGSS_OK) return st;
    snprintf(buf, sizeof buf,
             "/* %.200s: generated by emgss %s (emgss export-c / emgss_model_export_c); do not edit. */\n"
             "/*\n"
             " * An emgss estimator configuration (emgss_est_cfg) as a const initialiser for firmware: the\n"
             " * same model as its model file (docs/model-file.md), values exact (hex floats). Use:\n"
             " *\n"
             " *     #include \"%.200s\"\n"
             " *     static emgss_est est;\n"
             " *     static emgss_real est_buf[N];   (N >= emgss_est_buf_len(&%s))\n"
             " *     if (emgss_est_init(&est, &%s, est_buf, N) != EMGSS_OK) fault();\n"
             " *\n"
             " * Exported from a build with emgss_real = %s (EMGSS_REAL_IS_FLOAT %d); only the meaningful\n"
             " * parts are listed, the rest is zero. Include it from one .c file (it defines a static const).\n"
             " */\n"
             "#ifndef %s\n"
             "#define %s\n"
             "\n"
             "#include \"emgss/estimator.h\"\n"
             "\n"
             "#if EMGSS_REAL_IS_FLOAT != %d\n"
             "#error \"%.200s was exported with emgss_real = %s (EMGSS_REAL_IS_FLOAT %d) but this build uses the other type: re-export it (emgss export-c) with an emgss built like this one\"\n"
             "#endif\n"
             "#if EMGSS_EST_CFG_VERSION != %u\n"
             "#error \"%.200s holds an emgss_est_cfg of version %u: re-export it with this emgss\"\n"
             "#endif\n"
             "#if EMGSS_UKF_MAX_N < %zu || EMGSS_UKF_MAX_M < %zu\n"
             "#error \"%.200s needs EMGSS_UKF_MAX_N >= %zu and EMGSS_UKF_MAX_M >= %zu\"\n"
             "#endif\n"
             "\n",
             base, EMGSS_VERSION, base, var_name, var_name, EMGSS_REAL_IS_FLOAT ? "float" : "double",
             (int)EMGSS_REAL_IS_FLOAT, guard, guard, (int)EMGSS_REAL_IS_FLOAT, base,
             EMGSS_REAL_IS_FLOAT ? "float" : "double", (int)EMGSS_REAL_IS_FLOAT, (unsigned)EMGSS_EST_CFG_VERSION,
             base, (unsigned)EMGSS_EST_CFG_VERSION, emgss__mf_dim_count(EMGSS__MF_D_STATE, cfg, 0),
             emgss__mf_dim_count(EMGSS__MF_D_MEAS, cfg, 0), base, emgss__mf_dim_count(EMGSS__MF_D_STATE, cfg, 0),
             emgss__mf_dim_count(EMGSS__MF_D_MEAS, cfg, 0));
    emgss_io_writer_puts(&w, buf);
    if (names && (names->n_ch || names->n_joints)) {
        char upper[72];
        memcpy(upper, guard, strlen(guard) - 2); /* guard = UPPER(var_name) "_H" */
        upper[strlen(guard) - 2] = '\0';
        emgss_io_writer_puts(&w, "/* The calibration trials' EMG column names in the model's channel order (the order of\n"
                                 " * emgss_est_process's input channels) and the joint names, as C string lists:\n"
                                 " * static const char *const names[] = { X_CHANNEL_NAMES }; */\n");
        if (names->n_ch) put_names_macro(&w, upper, "_CHANNEL_NAMES", names->ch, names->n_ch);
        if (names->n_joints) put_names_macro(&w, upper, "_JOINT_NAMES", names->joint, names->n_joints);
        emgss_io_writer_puts(&w, "\n");
    }
    emgss_io_writer_puts(&w, "static const emgss_est_cfg ");
    emgss_io_writer_puts(&w, var_name);
    emgss_io_writer_puts(&w, " = {\n");
    x.c = cfg;
    x.w = &w;
    emgss__mf_visit(cfg, -1, export_line, &x);
    emgss_io_writer_puts(&w, "};\n\n#endif /* ");
    emgss_io_writer_puts(&w, guard);
    emgss_io_writer_puts(&w, " */\n");
    return emgss_io_writer_close(&w, err);
}
