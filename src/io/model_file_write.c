/* SPDX-License-Identifier: MIT */
/* model_file_write.c: the model-file writer (emgss_model_write): one commented key line per table entry. */
#include <stdio.h>
#include <string.h>
#include "io_internal.h"
#include "model_file_internal.h"

/* ================================================================================== writer */

#define COMMENT_COL 40u

typedef struct write_ctx {
    const emgss_est_cfg *c;
    emgss_io_writer *w;
} write_ctx;

/* Writes text as comment lines, each prefixed with prefix. */
static void put_comment_lines(emgss_io_writer *w, const char *prefix, const char *text)
{
    const char *p = text;
    while (*p) {
        const char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n && p[n - 1] == '\r') n--;
        if (n == 0) emgss_io_writer_puts(w, "#");
        else if (p[0] != '#') emgss_io_writer_puts(w, prefix);
        emgss_io_writer_write(w, p, n);
        emgss_io_writer_puts(w, "\n");
        if (!e) break;
        p = e + 1;
    }
}

static size_t put_index(emgss_io_writer *w, emgss__mf_dim d, size_t i)
{
    char b[32];
    int n;
    if (d == EMGSS__MF_D_NF) n = snprintf(b, sizeof b, ".%s", emgss__mf_feat_names[i]);
    else n = snprintf(b, sizeof b, ".%zu", i);
    emgss_io_writer_write(w, b, (size_t)n);
    return (size_t)n;
}

static int write_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    write_ctx *x = vctx;
    emgss_io_writer *w = x->w;
    size_t nv = emgss__mf_n_values(k, x->c, i0), len;
    int single = k->idx[0] == EMGSS__MF_D_NONE; /* scalars and vectors: comment on the line */
    if (i0 == 0 && i1 == 0) {
        if (k->section) {
            emgss_io_writer_puts(w, "\n# ---- ");
            emgss_io_writer_puts(w, k->section);
            emgss_io_writer_puts(w, " ----\n");
        }
        if (!single) {
            put_comment_lines(w, "# ", k->help);
            if (k->cols) {
                for (unsigned ci = 0; ci < k->n_cols; ci++) {
                    emgss_io_writer_puts(w, "#   ");
                    emgss_io_writer_puts(w, k->cols[ci].name);
                    emgss_io_writer_puts(w, ": ");
                    emgss_io_writer_puts(w, k->cols[ci].unit);
                    emgss_io_writer_puts(w, "\n");
                }
            }
        }
    }
    emgss_io_writer_puts(w, k->key);
    len = strlen(k->key);
    if (k->idx[0] != EMGSS__MF_D_NONE) len += put_index(w, k->idx[0], i0);
    if (k->idx[1] != EMGSS__MF_D_NONE) len += put_index(w, k->idx[1], i1);
    emgss_io_writer_puts(w, " =");
    len += 2;
    for (size_t v = 0; v < nv; v++) {
        const emgss__mf_col *col = emgss__mf_col_of(k, v);
        char b[48];
        emgss__mf_format(col->t, emgss__mf_get(col->t, (const char *)x->c + emgss__mf_offset(k, x->c, i0, i1, v)), b);
        emgss_io_writer_puts(w, " ");
        emgss_io_writer_puts(w, b);
        len += 1 + strlen(b);
    }
    if (single) {
        char pad[COMMENT_COL];
        memset(pad, ' ', sizeof pad);
        emgss_io_writer_write(w, pad, len < COMMENT_COL ? COMMENT_COL - len : 1u);
        emgss_io_writer_puts(w, "# ");
        emgss_io_writer_puts(w, k->help);
    }
    emgss_io_writer_puts(w, "\n");
    return 0;
}

emgss_status emgss_model_write(const char *path, const emgss_est_cfg *cfg, const char *provenance,
                               emgss_io_err *err)
{
    return emgss_model_write_names(path, cfg, NULL, provenance, err);
}

emgss_status emgss_model_write_names(const char *path, const emgss_est_cfg *cfg, const emgss_model_names *names,
                                     const char *provenance, emgss_io_err *err)
{
    emgss_io_writer w;
    write_ctx x;
    char head[256];
    emgss_status st;
    if (!path || !*path) {
        emgss__io_errf(err, "", 0, 0, "no output file name given");
        return EMGSS_EINVAL;
    }
    st = emgss_model_check(cfg, err);
    if (st != EMGSS_OK) {
        if (err) snprintf(err->path, sizeof err->path, "%s", path);
        return st;
    }
    const char *why = emgss__mf_names_check(names, cfg, head, sizeof head);
    if (why) {
        emgss__io_errf(err, path, 0, 0, "%s", why);
        return EMGSS_EINVAL;
    }
    st = emgss_io_writer_open(&w, path, err);
    if (st != EMGSS_OK) return st;
    snprintf(head, sizeof head,
             "emgss-model %u\n"
             "# emgss %s model file (format: docs/model-file.md); written with emgss_real = %s.\n"
             "# Units: SI; angles rad, velocities rad/s; EMG in the units of the calibration (mV for the CLI).\n",
             (unsigned)EMGSS_MODEL_FILE_VERSION, EMGSS_VERSION, EMGSS_REAL_IS_FLOAT ? "float" : "double");
    emgss_io_writer_puts(&w, head);
    if (provenance && *provenance) {
        emgss_io_writer_puts(&w, "#\n# provenance:\n");
        put_comment_lines(&w, "# ", provenance);
    }
    x.c = cfg;
    x.w = &w;
    emgss__mf_visit(cfg, -1, write_line, &x);
    emgss__mf_names_write(&w, names);
    emgss_io_writer_puts(&w, "\nend\n");
    return emgss_io_writer_close(&w, err);
}
