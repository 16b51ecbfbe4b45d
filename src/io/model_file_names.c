/* SPDX-License-Identifier: MIT */
/* model_file_names.c: the model file's optional name keys (channel_names, joint_names, version 7):
 * the calibration trials' column names beside the configuration. */
#include <stdio.h>
#include <string.h>
#include "io_internal.h"
#include "model_file_internal.h"

static const char *const names_key[2] = {"channel_names", "joint_names"};

static int is_blank(int ch) { return ch == ' ' || ch == '\t'; }
/* A byte written as %XX: blanks, '#' (a comment), '%' (the escape) and all but printable ASCII. */
static int needs_escape(unsigned char ch) { return ch <= ' ' || ch == '#' || ch == '%' || ch >= 0x7f; }
static int hex_val(int ch)
{
    if (ch >= '0' && ch <= '9') return ch - '0';
    if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
    if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
    return -1;
}

int emgss__mf_names_key(const char *q, const char *e, int *which, const char **vals)
{
    for (int k = 0; k < 2; k++) {
        size_t n = strlen(names_key[k]);
        if ((size_t)(e - q) < n || memcmp(q, names_key[k], n) != 0) continue;
        const char *p = q + n;
        while (p < e && is_blank((unsigned char)*p)) p++;
        if (p == e || *p != '=') continue;
        *which = k;
        *vals = p + 1;
        return 1;
    }
    return 0;
}

const char *emgss__mf_names_decode(const char *p, const char *e, char (*dst)[EMGSS_MODEL_NAME_MAX], unsigned cap,
                                   unsigned *n, const char **at, char *msg, size_t msg_cap)
{
    *n = 0;
    for (;;) {
        while (p < e && is_blank((unsigned char)*p)) p++;
        if (p == e) return NULL;
        *at = p;
        if (*n == cap) {
            snprintf(msg, msg_cap, "more than %u names", cap);
            return msg;
        }
        size_t len = 0;
        while (p < e && !is_blank((unsigned char)*p)) {
            int ch = (unsigned char)*p;
            if (ch == '%') {
                int hi = e - p >= 3 ? hex_val((unsigned char)p[1]) : -1;
                int lo = e - p >= 3 ? hex_val((unsigned char)p[2]) : -1;
                if (hi < 0 || lo < 0) { *at = p; return "bad escape: '%' must be followed by two hex digits"; }
                ch = hi * 16 + lo;
                p += 3;
            } else {
                p++;
            }
            if (ch == 0) { *at = p - 3; return "bad escape: %00 (a NUL byte) in a name"; }
            if (len + 1 >= EMGSS_MODEL_NAME_MAX) {
                snprintf(msg, msg_cap, "name longer than %u bytes", EMGSS_MODEL_NAME_MAX - 1u);
                return msg;
            }
            dst[*n][len++] = (char)ch;
        }
        dst[*n][len] = '\0';
        (*n)++;
    }
}

const char *emgss__mf_names_check(const emgss_model_names *names, const emgss_est_cfg *c, char *msg, size_t cap)
{
    if (!names) return NULL;
    const unsigned have[2] = {names->n_ch, names->n_joints}, want[2] = {c->n_ch, c->n_joints};
    for (int k = 0; k < 2; k++) {
        if (have[k] != 0 && have[k] != want[k]) {
            snprintf(msg, cap, "%s: %u names but the model has %u %s", names_key[k], have[k], want[k],
                     k ? "joints" : "channels");
            return msg;
        }
        for (unsigned i = 0; i < have[k]; i++) {
            const char *nm = k ? names->joint[i] : names->ch[i];
            const char *z = memchr(nm, '\0', EMGSS_MODEL_NAME_MAX);
            size_t len = z ? (size_t)(z - nm) : EMGSS_MODEL_NAME_MAX;
            if (len == 0 || len >= EMGSS_MODEL_NAME_MAX) {
                snprintf(msg, cap, "%s: name %u is %s", names_key[k], i + 1, len ? "too long (63 bytes at most)" : "empty");
                return msg;
            }
        }
    }
    return NULL;
}

void emgss__mf_names_write(emgss_io_writer *w, const emgss_model_names *names)
{
    if (!names || (!names->n_ch && !names->n_joints)) return;
    emgss_io_writer_puts(w, "\n# ---- names (the calibration trials' columns, in the model's order; %XX escapes) ----\n");
    for (int k = 0; k < 2; k++) {
        const unsigned n = k ? names->n_joints : names->n_ch;
        if (!n) continue;
        emgss_io_writer_puts(w, names_key[k]);
        emgss_io_writer_puts(w, " =");
        for (unsigned i = 0; i < n; i++) {
            emgss_io_writer_puts(w, " ");
            for (const unsigned char *p = (const unsigned char *)(k ? names->joint[i] : names->ch[i]); *p; p++) {
                char b[4];
                if (needs_escape(*p)) snprintf(b, sizeof b, "%%%02X", (unsigned)*p);
                else { b[0] = (char)*p; b[1] = '\0'; }
                emgss_io_writer_puts(w, b);
            }
        }
        emgss_io_writer_puts(w, "\n");
    }
}
