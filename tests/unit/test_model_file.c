/* SPDX-License-Identifier: MIT */
/* test_model_file.c: model file round trip (bit-exact), every rejection with its line:column, atomic replace, export-c compiled and run. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <float.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include "emgss/model_file.h"
#include "io/model_file_internal.h"
#include "rng.h"
#include "xt.h"

XT_MAIN_DEFS

#define DATA_DIR EMGSS_SOURCE_DIR "/tests/data/model/"

static char dir[256];

static char *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    char *b;
    long n;
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    n = ftell(f);
    fseek(f, 0, SEEK_SET);
    b = malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) { free(b); b = NULL; }
    if (b) b[n] = '\0';
    if (len) *len = (size_t)n;
    fclose(f);
    return b;
}

static int n_entries(void)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    int n = 0;
    if (!d) return -1;
    while ((e = readdir(d)) != NULL)
        if (strcmp(e->d_name, ".") && strcmp(e->d_name, "..")) n++;
    closedir(d);
    return n;
}

/* First differing byte of two cfgs, -1 if equal (for diagnostics). */
static long first_diff(const emgss_est_cfg *a, const emgss_est_cfg *b)
{
    const unsigned char *p = (const unsigned char *)a, *q = (const unsigned char *)b;
    for (size_t i = 0; i < sizeof *a; i++)
        if (p[i] != q[i]) return (long)i;
    return -1;
}

/* ------------------------------------------------------------------ random configurations */

static int col_ok(const emgss__mf_col *col, const emgss_est_cfg *c, double v)
{
    double hi = col->hi;
    if (col->flags & EMGSS__MF_HI_CH) hi = c->n_ch - 1.0;
    if (col->flags & EMGSS__MF_HI_JOINT) hi = c->n_joints - 1.0;
    if (!isfinite(v)) return 0;
    if ((col->flags & EMGSS__MF_LO_OPEN) ? !(v > col->lo) : !(v >= col->lo)) return 0;
    if ((col->flags & EMGSS__MF_HI_OPEN) ? !(v < hi) : !(v <= hi)) return 0;
    return 1;
}

static double rnd_real(xt_rng *r, const emgss__mf_col *col, const emgss_est_cfg *c, int is_real)
{
    for (int tries = 0; tries < 50; tries++) {
        double v;
        double lo = col->lo > -1e3 ? col->lo : -1e3, hi = col->hi < 1e3 ? col->hi : 1e3;
        switch (xt_rng_int(r, 0, 7)) {
        case 0: v = xt_rng_int(r, 0, 1) ? col->lo : col->hi; break;                 /* endpoints */
        case 1: v = xt_rng_range(r, lo, hi); break;                                  /* anything */
        case 2: { uint64_t u = xt_rng_u64(r); memcpy(&v, &u, sizeof v); break; }     /* any bits */
        case 3: v = (double)xt_rng_int(r, -100000, 100000) / 100.0; break;           /* decimals */
        case 4: v = xt_rng_int(r, 0, 1) ? -0.0 : 0.0; break;
        case 5: v = xt_rng_range(r, -1, 1) * (is_real && EMGSS_REAL_IS_FLOAT ? 1e-40 : 1e-310); break; /* subnormal */
        case 6: v = xt_rng_normal(r) * pow(10.0, xt_rng_range(r, -30, 30)); break;
        default: v = xt_rng_range(r, lo, hi) * 1e-3; break;
        }
        if (is_real) {
#if EMGSS_REAL_IS_FLOAT
            if (!(fabs(v) <= (double)FLT_MAX)) continue;
#endif
            v = (double)(emgss_real)v;
        }
        if (col_ok(col, c, v)) return v;
    }
    return col_ok(col, c, 0.0) ? 0.0 : col->lo + 0.5;
}

static void set_val(emgss__mf_vt t, void *p, double v)
{
    switch (t) {
    case EMGSS__MF_U8: { uint8_t x = (uint8_t)v; memcpy(p, &x, 1); break; }
    case EMGSS__MF_U16: { uint16_t x = (uint16_t)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_U32: { uint32_t x = (uint32_t)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_REAL: { emgss_real x = (emgss_real)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_F64: memcpy(p, &v, sizeof v); break;
    case EMGSS__MF_INPUT: { emgss_est_input x = (emgss_est_input)(int)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_INTEG: { emgss_dyn_integrator x = (emgss_dyn_integrator)(int)v; memcpy(p, &x, sizeof x); break; }
    case EMGSS__MF_SIGMA: { emgss_ukf_sigma_mode x = (emgss_ukf_sigma_mode)(int)v; memcpy(p, &x, sizeof x); break; }
    }
}

typedef struct fill_ctx { emgss_est_cfg *c; xt_rng *r; } fill_ctx;

static int is_dim_key(const char *k)
{
    static const char *const dims[] = {"n_ch", "n_joints", "n_pairs", "n_feat", "ridge_n_lags", "ridge_vel", "ridge_n_quad", "input", "fs_hz",
                                       "version", "channel", "kread_n_k", "kread_n_lags"};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(dims); i++)
        if (strcmp(k, dims[i]) == 0) return 1;
    return 0;
}

static int fill_line(void *vctx, const emgss__mf_key *k, size_t i0, size_t i1)
{
    fill_ctx *x = vctx;
    size_t nv = emgss__mf_n_values(k, x->c, i0);
    if (is_dim_key(k->key) && k->phase < 2) return 0; /* set by hand */
    for (size_t v = 0; v < nv; v++) {
        const emgss__mf_col *col = emgss__mf_col_of(k, v);
        double val;
        if (col->t == EMGSS__MF_INPUT || col->t == EMGSS__MF_INTEG || col->t == EMGSS__MF_SIGMA) {
            val = (double)xt_rng_int(x->r, 0, col->t == EMGSS__MF_INPUT ? 2 : 1);
        } else if (col->t == EMGSS__MF_U8 || col->t == EMGSS__MF_U16 || col->t == EMGSS__MF_U32) {
            double hi = col->hi;
            if (col->flags & EMGSS__MF_HI_CH) hi = x->c->n_ch - 1.0;
            if (col->flags & EMGSS__MF_HI_JOINT) hi = x->c->n_joints - 1.0;
            val = (double)xt_rng_int(x->r, (int)col->lo, (int)hi);
        } else {
            val = rnd_real(x->r, col, x->c, col->t == EMGSS__MF_REAL);
        }
        set_val(col->t, (char *)x->c + emgss__mf_offset(k, x->c, i0, i1, v), val);
    }
    return 0;
}

/* The most joints a model can have at this build's capacity: EMGSS_EST_MAX_JOINTS, or fewer when
 * the state 3 n_joints would exceed EMGSS_UKF_MAX_N (at the firmware capacity 6: 2 joints). A
 * larger count is refused (test_write_checks). */
#define MAX_JOINTS_FIT (3u * EMGSS_EST_MAX_JOINTS <= EMGSS_UKF_MAX_N ? EMGSS_EST_MAX_JOINTS : EMGSS_UKF_MAX_N / 3u)
/* The most channels emgss_est_cfg_default's two features per channel allow: EMGSS_EST_MAX_CH, or
 * EMGSS_UKF_MAX_M / 2 when smaller (8 at the firmware capacity 16). */
#define MAX_CH_FIT (2u * EMGSS_EST_MAX_CH <= EMGSS_UKF_MAX_M ? EMGSS_EST_MAX_CH : EMGSS_UKF_MAX_M / 2u)

/* A random cfg that passes emgss_model_check, with garbage in every part the file does not store. */
static void random_cfg(xt_rng *r, emgss_est_cfg *c)
{
    fill_ctx x;
    unsigned char *b = (unsigned char *)c;
    for (size_t i = 0; i < sizeof *c; i++) b[i] = (unsigned char)xt_rng_u64(r);
    c->version = EMGSS_EST_CFG_VERSION;
    c->input = (emgss_est_input)xt_rng_int(r, 0, 2);
    c->fs_hz = c->input == EMGSS_EST_RAW ? xt_rng_range(r, 500, 4000) : xt_rng_range(r, 0, 1e5);
    c->n_joints = (uint8_t)xt_rng_int(r, 1, (int)MAX_JOINTS_FIT);
    c->n_ch = (uint16_t)xt_rng_int(r, 1, (int)EMGSS_EST_MAX_CH);
    c->n_feat = (uint8_t)xt_rng_int(r, 1, 2);
    c->n_pairs = (uint8_t)xt_rng_int(r, 1, (int)EMGSS_EST_MAX_PAIRS);
    c->ridge.n_lags = (uint8_t)(xt_rng_int(r, 0, 2) ? xt_rng_int(r, 0, 8) : 0);
    c->ridge.vel = (uint8_t)xt_rng_int(r, 0, 1);
    while ((size_t)c->n_ch * c->n_feat + (c->ridge.n_lags ? c->n_joints * (1u + c->ridge.vel) : 0u) > EMGSS_UKF_MAX_M ||
           (size_t)c->ridge.n_lags * c->n_ch * c->n_feat > EMGSS_EST_RIDGE_MAX) {
        if (c->ridge.n_lags) c->ridge.n_lags--;
        else c->n_ch--;
    }
    c->ridge.n_quad = (uint8_t)xt_rng_int(r, 0, c->ridge.n_lags);
    while ((size_t)c->ridge.n_quad * c->n_ch * c->n_feat > EMGSS_EST_RIDGE_QMAX) c->ridge.n_quad--;
    /* the kernel read-out: at most 8 prototypes, or this build's capacity (the reader's
     * duplicate-key table once held 32 indices per key: prototype 32's kread_c read as
     * kread_y.0), and 4 lags, within this build's capacities */
    const int kl_max = (int)(EMGSS_KREAD_MAX_DIM / ((size_t)c->n_ch * c->n_feat));
    c->kread.n_lags = (uint8_t)(kl_max > 0 ? xt_rng_int(r, 1, kl_max < 4 ? kl_max : 4) : 0);
    const int k_full = xt_rng_int(r, 0, 3) == 0;
    c->kread.n_k = (uint8_t)(c->kread.n_lags && xt_rng_int(r, 0, 1)
                                 ? (k_full ? (int)EMGSS_KREAD_MAX_K
                                           : xt_rng_int(r, 1, EMGSS_KREAD_MAX_K < 8 ? (int)EMGSS_KREAD_MAX_K : 8))
                                 : 0);
    for (unsigned ch = 0; ch < c->n_ch; ch++) {
        emgss_dyn_channel *d = &c->channels[ch];
        d->n_joints = (uint8_t)(c->n_joints >= 2 ? xt_rng_int(r, 1, 2) : 1);
        d->joint[0] = (uint8_t)xt_rng_int(r, 0, c->n_joints - 1);
        d->joint[1] = (uint8_t)xt_rng_int(r, 0, c->n_joints - 1);
        d->n_feat = c->n_feat;
    }
    x.c = c;
    x.r = r;
    emgss__mf_visit(c, -1, fill_line, &x);
}

/* -------------------------------------------------------------------------------- round trip */

/* The angle variance's cap (version 9): written and read back; a version-8 file (no
 * var_cap_rad2 line) reads with no cap and is otherwise the same; a version-9 file without the
 * line is refused, by line and key. */
static void test_var_cap_version(void)
{
    xt_rng r = {9u};
    char path[300];
    emgss_io_err e;
    emgss_est_cfg *a = malloc(sizeof *a), *b = malloc(sizeof *b);
    XT_REQUIRE(a && b);
    snprintf(path, sizeof path, "%s/cap.model", dir);
    random_cfg(&r, a);
    for (unsigned j = 0; j < a->n_joints; j++) a->var_cap_rad2[j] = (emgss_real)(0.0625 * (j + 1));
    XT_REQUIRE(emgss_model_canonical(a, a) == EMGSS_OK);
    XT_REQUIRE(emgss_model_write(path, a, NULL, &e) == EMGSS_OK);
    XT_REQUIRE(emgss_model_read(path, b, &e) == EMGSS_OK);
    XT_CHECK(b->var_cap_rad2[0] == EMGSS_R(0.0625) && first_diff(b, a) < 0);
    size_t n;
    char *t = slurp(path, &n);
    XT_REQUIRE(t != NULL && strncmp(t, "emgss-model 9", 13) == 0);
    char *l = strstr(t, "\nvar_cap_rad2 = "), *le = l ? strchr(l + 1, '\n') : NULL;
    XT_REQUIRE(l && le);
    memmove(l, le, strlen(le) + 1); /* the line removed */
    n = strlen(t);
    XT_EQ_INT(emgss_model_parse(t, n, "v9", b, &e), EMGSS_EPARSE);
    XT_CHECK_MSG(strstr(e.message, "var_cap_rad2") != NULL && e.line > 1, "%zu: %s", e.line, e.message);
    t[12] = '8';
    XT_EQ_INT(emgss_model_parse(t, n, "v8", b, &e), EMGSS_OK);
    for (unsigned j = 0; j < a->n_joints; j++) a->var_cap_rad2[j] = 0;
    XT_CHECK(first_diff(b, a) < 0);
    free(t);
    free(a);
    free(b);
    remove(path);
}

static void test_round_trip(void)
{
    xt_rng r = {20240611u};
    char path[300], path2[300];
    emgss_io_err e;
    emgss_est_cfg *a = malloc(sizeof *a), *canon = malloc(sizeof *canon), *b = malloc(sizeof *b);
    int bad = 0;
    XT_REQUIRE(a && b && canon);
    snprintf(path, sizeof path, "%s/rt.model", dir);
    snprintf(path2, sizeof path2, "%s/rt2.model", dir);
    for (int it = 0; it < 300; it++) {
        uint64_t seed = r.s;
        char *t1, *t2;
        random_cfg(&r, a);
        XT_REQUIRE(emgss_model_check(a, &e) == EMGSS_OK || (fprintf(stderr, "%s\n", e.message), 0));
        XT_REQUIRE(emgss_model_canonical(canon, a) == EMGSS_OK);
        XT_REQUIRE(emgss_model_write(path, a, it % 2 ? "fit: dyn_r2 knee 0.71\n# already a comment\n\nlast" : NULL,
                                     &e) == EMGSS_OK);
        memset(b, 0xA5, sizeof *b);
        if (emgss_model_read(path, b, &e) != EMGSS_OK) {
            char m[1200];
            emgss_io_err_format(&e, m, sizeof m);
            if (bad++ < 3) fprintf(stderr, "seed %llu: read back failed: %s\n", (unsigned long long)seed, m);
            continue;
        }
        if (first_diff(b, canon) >= 0) {
            if (bad++ < 3) fprintf(stderr, "seed %llu: cfg differs at byte %ld\n", (unsigned long long)seed, first_diff(b, canon));
            continue;
        }
        /* the canonical form is a fixed point, and writing what was read gives the same file */
        XT_REQUIRE(emgss_model_canonical(b, b) == EMGSS_OK);
        XT_CHECK(first_diff(b, canon) < 0);
        XT_REQUIRE(emgss_model_write(path2, b, it % 2 ? "fit: dyn_r2 knee 0.71\n# already a comment\n\nlast" : NULL,
                                     &e) == EMGSS_OK);
        t1 = slurp(path, NULL);
        t2 = slurp(path2, NULL);
        if (!t1 || !t2 || strcmp(t1, t2) != 0) {
            if (bad++ < 3) fprintf(stderr, "seed %llu: rewrite differs\n", (unsigned long long)seed);
        }
        if (it == 1) {
            XT_CHECK(t1 && strstr(t1, "\n# provenance:\n# fit: dyn_r2 knee 0.71\n# already a comment\n#\n# last\n"));
            XT_CHECK(t1 && strncmp(t1, "emgss-model 9\n", 14) == 0);
            XT_CHECK(t1 && strstr(t1, "\nend\n") && t1[strlen(t1) - 1] == '\n');
        }
        free(t1);
        free(t2);
    }
    XT_EQ_INT(bad, 0);

    /* the library's default configuration round-trips, and the estimator treats both alike */
    emgss_est_cfg_default(a, 4, 2, 2000.0);
    XT_REQUIRE(emgss_model_write(path, a, "default", &e) == EMGSS_OK);
    XT_REQUIRE(emgss_model_read(path, b, &e) == EMGSS_OK);
    XT_REQUIRE(emgss_model_canonical(canon, a) == EMGSS_OK);
    XT_CHECK(first_diff(b, canon) < 0);
    XT_CHECK(memcmp(a, b, sizeof *a) == 0); /* cfg_default zero-fills: nothing is lost */
    {
        size_t n = emgss_est_buf_len(a);
        emgss_real *buf = calloc(n ? n : 1, sizeof *buf);
        emgss_est *est = malloc(sizeof *est);
        XT_REQUIRE(buf && est);
        XT_EQ_INT(emgss_est_init(est, b, buf, n), emgss_est_init(est, a, buf, n));
        free(buf);
        free(est);
    }
    /* readable: shortest round-trip numbers */
    {
        char *t = slurp(path, NULL);
        XT_CHECK(t && strstr(t, "\nframe_s = 0.01 "));
        XT_CHECK(t && strstr(t, "\nfs_hz = 2000 "));
        XT_CHECK(t && strstr(t, "\ninput = raw "));
        free(t);
    }
    free(a);
    free(b);
    free(canon);
    unlink(path);
    unlink(path2);
}

/* A hand-written file: out of order, comments, blank lines; exact values. */
static void test_good_file(void)
{
    emgss_est_cfg c, d;
    emgss_io_err e;
    char m[1200];
    emgss_status st = emgss_model_read(DATA_DIR "good.model", &c, &e);
    emgss_io_err_format(&e, m, sizeof m);
    XT_CHECK_MSG(st == EMGSS_OK, "%s", m);
    if (st != EMGSS_OK) return;
    XT_EQ_INT(c.n_ch, 2);
    XT_EQ_INT(c.n_joints, 1);
    XT_EQ_INT(c.n_pairs, 2);
    XT_CHECK(c.fs_hz == 2000.0 && c.frame_s == 0.01 && c.notch_hz == 50.0 && c.load_kg == 1.5);
    XT_CHECK(c.input == EMGSS_EST_RAW && c.integrator == EMGSS_DYN_EULER_PAPER && c.sigma_mode == EMGSS_UKF_SIGMA_REDRAW);
    XT_CHECK(c.feat_ref[1][2] == EMGSS_R(0.06) && c.feat_ref[0][1] == EMGSS_R(0.02));
    XT_CHECK(c.irl_lambda[1][0][2] == -0.001 && c.irl_lambda[1][0][1] == 0.1);
    XT_CHECK(c.act_delay_frames == 2 && c.act_rest[1] == EMGSS_R(0.01));
    XT_CHECK(c.pairs[0].s0 == EMGSS_R(12.5) && c.pairs[1].s0 == EMGSS_R(-9.75) && c.pairs[1].s4 == EMGSS_R(-2.0));
    XT_CHECK(c.pairs[1].muscle == 1 && c.pairs[1].joint == 0 && c.pairs[1].coupled == 0);
    XT_CHECK(c.joints[0].s5 == EMGSS_R(4.905) && c.joints[0].damping_per_s == EMGSS_R(0.5));
    XT_CHECK(c.channels[1].n_feat == 1 && c.channels[1].c[0][2] == EMGSS_R(-0.1) && c.channels[1].c[0][1] == EMGSS_R(0.01));
    XT_CHECK(c.x0[2] == EMGSS_R(0.1) && c.P0[4] == EMGSS_R(0.1) && c.Q[8] == EMGSS_R(0.0001));
    XT_CHECK(c.R[1] == EMGSS_R(0.001) && c.R[2] == EMGSS_R(0.001) && c.R[3] == EMGSS_R(0.02) && c.R[4] == 0);
    XT_CHECK(c.theta_min_rad[0] == EMGSS_R(-0.1) && c.theta_max_rad[0] == EMGSS_R(2.2));
    XT_CHECK(c.sat_abs == EMGSS_R(2.4) && c.fault_hold_frames == 20);
    /* keys newer than the file's version read as 0 (version 1 here: e.g. ridge_pad, version 5) */
    XT_CHECK(c.ridge.pad == 0 && c.ridge.gate == 0 && c.act_gain_per_kg[0] == 0 && c.var_cap_rad2[0] == 0);
    /* unstored parts are zero */
    XT_CHECK(c.pairs[2].s0 == 0 && c.channels[2].n_feat == 0 && c.Q[9] == 0 && c.feat_ref[2][0] == 0);
    /* CRLF line ends, a BOM and trailing blanks read the same */
    {
        size_t n, k = 0;
        char *t = slurp(DATA_DIR "good.model", &n), *u = malloc(2 * n + 8);
        XT_REQUIRE(t && u);
        memcpy(u, "\xEF\xBB\xBF", 3);
        k = 3;
        for (size_t i = 0; i < n; i++) {
            if (t[i] == '\n') { u[k++] = ' '; u[k++] = '\r'; }
            u[k++] = t[i];
        }
        XT_CHECK(emgss_model_parse(u, k, "crlf", &d, &e) == EMGSS_OK);
        XT_CHECK(memcmp(&c, &d, sizeof c) == 0);
        free(t);
        free(u);
    }
    {   /* the estimator accepts it */
        size_t n = emgss_est_buf_len(&c);
        emgss_real *buf = calloc(n ? n : 1, sizeof *buf);
        emgss_est *est = malloc(sizeof *est);
        XT_REQUIRE(buf && est);
        XT_EQ_INT(emgss_est_init(est, &c, buf, n), EMGSS_OK);
        free(buf);
        free(est);
    }
}

/* ------------------------------------------------------------------------------- rejections */

typedef struct bad_case { const char *file; size_t line, col; const char *msg; } bad_case;

static const bad_case bad_cases[] = {
    {"bad_magic.model", 1, 1, "not an emgss model file"},
    {"bad_version.model", 1, 13, "unsupported model-file version 99"},
    {"empty.model", 0, 0, "empty file"},
    {"unknown_key.model", 13, 1, "unknown key 'frame_ms'"},
    {"duplicate_key.model", 20, 1, "duplicate key 'notch_q' (first given on line 19)"},
    {"missing_key.model", 76, 1, "missing key 'notch_q'"},
    {"missing_pair.model", 77, 1, "missing key 'pair.2' (n_pairs = 3)"},
    {"too_few.model", 59, 13, "too few values for 'Q.1': 2 of 3"},
    {"too_many.model", 54, 14, "too many values for 'x0': expected 3"},
    {"non_numeric.model", 13, 12, "non-numeric value '0.0l' for frame_s"},
    {"nch_range.model", 6, 12, "n_ch = 17 out of range 1..16"},
    {"fs_negative.model", 12, 12, "fs_hz = -2000 out of range [0, 1000000]"},
    {"truncated.model", 60, 15, "truncated file"},
    {"truncated_nl.model", 76, 1, "truncated file"},
    {"index_range.model", 42, 6, "index 2 out of range in pair.K: 0..1 (n_pairs = 2)"},
    {"after_end.model", 79, 1, "text after 'end'"},
    {"bad_enum.model", 11, 12, "bad value 'rax' for input: expected one of raw, envelope, activation"},
    {"not_integer.model", 35, 20, "act_delay_frames = 2.5: expected an integer"},
    {"nan_value.model", 41, 23, "non-numeric value 'nan' for s0 of pair.0"},
    {"meas_too_long.model", 64, 16, "exceeds EMGSS_UKF_MAX_M"},
    {"act_range.model", 33, 10, "act_g1 = 1 out of range (-1, 1)"},
    {"channel_joint.model", 46, 15, "joint_a = 1 out of range 0..0 (n_joints = 1)"},
    {"bad_shape.model", 42, 1, "unknown key 'pair': expected pair.K"},
    {"missing_row.model", 76, 1, "missing key 'channel.1.0' (the channel's n_feat = 1)"},
    {"bad_feature.model", 27, 14, "bad index 'wcx' in irl_lambda.C.FEAT: FEAT is rms, wc or mav"},
    {"no_equals.model", 16, 10, "expected '=' after the key 'bp_lo_hz'"},
    {"overflow.model", 17, 12, "bp_hi_hz = 1e999 out of range: not a finite double"},
};

static void test_rejections(void)
{
    emgss_est_cfg c, sentinel;
    emgss_io_err e;
    memset(&sentinel, 0x5A, sizeof sentinel);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(bad_cases); i++) {
        const bad_case *b = &bad_cases[i];
        char path[512], m[1200];
        emgss_status st;
        snprintf(path, sizeof path, DATA_DIR "%s", b->file);
        memcpy(&c, &sentinel, sizeof c);
        st = emgss_model_read(path, &c, &e);
        emgss_io_err_format(&e, m, sizeof m);
        XT_CHECK_MSG(st == EMGSS_EPARSE, "%s: status %d (%s)", b->file, (int)st, m);
        XT_CHECK_MSG(e.line == b->line && e.column == b->col, "%s: at %zu:%zu, expected %zu:%zu (%s)", b->file,
                     e.line, e.column, b->line, b->col, m);
        XT_CHECK_MSG(strstr(e.message, b->msg) != NULL, "%s: message '%s' lacks '%s'", b->file, e.message, b->msg);
        XT_CHECK_MSG(strcmp(e.path, path) == 0, "%s: path '%s'", b->file, e.path);
        XT_CHECK_MSG(memcmp(&c, &sentinel, sizeof c) == 0, "%s: cfg modified on failure", b->file);
    }
    /* a file that does not exist; a directory */
    XT_EQ_INT(emgss_model_read(DATA_DIR "no_such.model", &c, &e), EMGSS_EIO);
    XT_CHECK(strstr(e.message, "cannot open") != NULL && e.line == 0);
    XT_EQ_INT(emgss_model_read(DATA_DIR, &c, &e), EMGSS_EIO);
    /* a NUL byte */
    {
        static const char t[] = "emgss-model 1\nn_ch = 2\0\nend\n";
        XT_EQ_INT(emgss_model_parse(t, sizeof t - 1, "nul", &c, &e), EMGSS_EPARSE);
        XT_CHECK(e.line == 2 && e.column == 9 && strstr(e.message, "NUL byte"));
    }
    /* a truncated one-line file after a BOM: the position just past the last byte counts the BOM's
     * three bytes, as every other line-1 column does (it used to say 1:14, the BOM left out) */
    {
        static const char t[] = "\xEF\xBB\xBF" "emgss-model 7";
        XT_EQ_INT(emgss_model_parse(t, sizeof t - 1, "bom", &c, &e), EMGSS_EPARSE);
        XT_CHECK_MSG(e.line == 1 && e.column == 17 && strstr(e.message, "truncated file"), "%zu:%zu: %s", e.line,
                     e.column, e.message);
        XT_EQ_INT(emgss_model_parse(t, 15, "bom", &c, &e), EMGSS_EPARSE); /* "...emgss-model" */
        XT_CHECK_MSG(e.line == 1 && e.column == 15 && strstr(e.message, "missing model-file version"), "%zu:%zu: %s",
                     e.line, e.column, e.message);
    }
    XT_EQ_INT(emgss_model_read(NULL, &c, &e), EMGSS_EINVAL);
    XT_EQ_INT(emgss_model_read(DATA_DIR "good.model", NULL, &e), EMGSS_EINVAL);
    XT_CHECK(memcmp(&c, &sentinel, sizeof c) == 0);
}

/* Mutations of a written file: every key line deleted, duplicated; every prefix (truncation). */
static void test_mutations(void)
{
    emgss_est_cfg *a = malloc(sizeof *a), *c = malloc(sizeof *c), *sentinel = malloc(sizeof *sentinel);
    char path[300], m[1200];
    emgss_io_err e;
    char *t;
    size_t len, n_lines = 0, end_line = 0, n_keys = 0, *ls;
    xt_rng r = {777u};
    XT_REQUIRE(a && c && sentinel);
    memset(sentinel, 0x3C, sizeof *sentinel);
    random_cfg(&r, a);
    a->n_ch = 3;
    a->n_feat = 2;
    a->n_joints = 2;
    a->n_pairs = 4;
    a->ridge.n_lags = 2;
    a->ridge.n_quad = 1; /* random_cfg drew it for its own ridge_n_lags */
    for (unsigned ch = 0; ch < 3; ch++) {
        a->channels[ch].n_feat = 2;
        a->channels[ch].n_joints = (uint8_t)(1 + ch % 2);
        a->channels[ch].joint[0] = 0;
        a->channels[ch].joint[1] = 1;
    }
    {   /* refill the values for the new counts */
        fill_ctx x;
        x.c = a;
        x.r = &r;
        emgss__mf_visit(a, -1, fill_line, &x);
    }
    for (unsigned k = 0; k < 4; k++) {
        a->pairs[k].muscle = (uint8_t)(k % 3);
        a->pairs[k].joint = (uint8_t)(k % 2);
        a->pairs[k].other_joint = (uint8_t)((k + 1) % 2);
        a->pairs[k].coupled = (uint8_t)(k == 3);
    }
    XT_REQUIRE(emgss_model_check(a, &e) == EMGSS_OK || (fprintf(stderr, "%s\n", e.message), 0));
    snprintf(path, sizeof path, "%s/mut.model", dir);
    XT_REQUIRE(emgss_model_write(path, a, "mutations", &e) == EMGSS_OK);
    t = slurp(path, &len);
    XT_REQUIRE(t);
    XT_REQUIRE(emgss_model_parse(t, len, "mut", c, &e) == EMGSS_OK);
    ls = malloc((len + 1) * sizeof *ls);
    XT_REQUIRE(ls);
    ls[n_lines++] = 0; /* line starts */
    for (size_t i = 0; i < len; i++)
        if (t[i] == '\n' && i + 1 < len) ls[n_lines++] = i + 1;
    for (size_t i = 0; i < n_lines; i++)
        if (strncmp(t + ls[i], "end\n", 4) == 0) end_line = i + 1;
    XT_REQUIRE(end_line > 0);
    {
        char *u = malloc(2 * len + 2);
        XT_REQUIRE(u);
        for (size_t i = 1; i < end_line - 1; i++) { /* line i+1 (1-based) */
            size_t s = ls[i], e2 = ls[i + 1], kl = 0;
            char key[64], want[160];
            if (t[s] == '#' || t[s] == '\n') continue;
            while (t[s + kl] != ' ') kl++;
            snprintf(key, sizeof key, "%.*s", (int)kl, t + s);
            n_keys++;
            /* deleted: "missing key" at the end line (which moved up by one) */
            memcpy(u, t, s);
            memcpy(u + s, t + e2, len - e2);
            memcpy(c, sentinel, sizeof *c);
            XT_EQ_INT(emgss_model_parse(u, len - (e2 - s), "mut", c, &e), EMGSS_EPARSE);
            snprintf(want, sizeof want, "missing key '%s'", key);
            emgss_io_err_format(&e, m, sizeof m);
            XT_CHECK_MSG(strstr(e.message, want) && e.line == end_line - 1 && e.column == 1, "delete %s: %s", key, m);
            XT_CHECK(memcmp(c, sentinel, sizeof *c) == 0);
            /* duplicated right after itself: "duplicate key" on the copy */
            memcpy(u, t, e2);
            memcpy(u + e2, t + s, e2 - s);
            memcpy(u + e2 + (e2 - s), t + e2, len - e2);
            XT_EQ_INT(emgss_model_parse(u, len + (e2 - s), "mut", c, &e), EMGSS_EPARSE);
            snprintf(want, sizeof want, "duplicate key '%s' (first given on line %zu)", key, i + 1);
            emgss_io_err_format(&e, m, sizeof m);
            XT_CHECK_MSG(strstr(e.message, want) && e.line == i + 2 && e.column == 1, "duplicate %s: %s", key, m);
        }
        free(u);
    }
    XT_CHECK(n_keys > 60);
    /* every prefix that cuts off `end` is refused as truncated (or as a bad first line), with the
     * position of the end of the text; cfg untouched */
    {
        size_t end_off = ls[end_line - 1];
        int bad = 0;
        for (size_t L = 0; L < end_off + 2; L++) {
            emgss_status st;
            size_t ln = 1, cl = 1;
            memcpy(c, sentinel, sizeof *c);
            st = emgss_model_parse(t, L, "cut", c, &e);
            for (size_t i = 0; i < L; i++) {
                if (t[i] == '\n') { ln++; cl = 1; } else cl++;
            }
            if (st != EMGSS_EPARSE || memcmp(c, sentinel, sizeof *c) != 0) bad++;
            else if (L + 1 >= ls[1] && (!strstr(e.message, "truncated file") || e.line != ln || e.column != cl)) bad++;
            else if (L > 0 && L + 1 < ls[1] && !strstr(e.message, "emgss-model")) bad++;
            if (bad == 1) {
                emgss_io_err_format(&e, m, sizeof m);
                fprintf(stderr, "prefix %zu: %s (want %zu:%zu)\n", L, m, ln, cl);
                bad++;
            }
        }
        XT_EQ_INT(bad, 0);
        /* "end" without the final newline is complete */
        XT_EQ_INT(emgss_model_parse(t, end_off + 3, "cut", c, &e), EMGSS_OK);
    }
    free(ls);
    free(t);
    free(a);
    free(c);
    free(sentinel);
    unlink(path);
}

/* The writer refuses what the reader would refuse, and writes nothing. */
static void test_write_checks(void)
{
    emgss_est_cfg c;
    emgss_io_err e;
    char path[300];
    snprintf(path, sizeof path, "%s/w.model", dir);
    emgss_est_cfg_default(&c, 2, 1, 1000.0);
    c.n_ch = 17;
    XT_EQ_INT(emgss_model_write(path, &c, NULL, &e), EMGSS_EINVAL);
    XT_CHECK(strstr(e.message, "n_ch = 17: out of range 1..16") != NULL);
    emgss_est_cfg_default(&c, 2, 1, 1000.0);
    c.pairs[1].s0 = (emgss_real)NAN;
    XT_EQ_INT(emgss_model_write(path, &c, NULL, &e), EMGSS_EINVAL);
    XT_CHECK_MSG(strstr(e.message, "pairs[1].s0 = nan: not a finite number") != NULL, "%s", e.message);
    emgss_est_cfg_default(&c, 2, 1, 1000.0);
    c.channels[1].n_feat = 1;
    XT_EQ_INT(emgss_model_write(path, &c, NULL, &e), EMGSS_EINVAL);
    XT_CHECK(strstr(e.message, "channels[1].n_feat = 1: must equal n_feat = 2") != NULL);
    emgss_est_cfg_default(&c, 16, 1, 1000.0);
    c.ridge.n_lags = 1;
    XT_EQ_INT(emgss_model_write(path, &c, NULL, &e), EMGSS_EINVAL);
    XT_CHECK(strstr(e.message, "exceeds EMGSS_UKF_MAX_M") != NULL);
    if (MAX_JOINTS_FIT < EMGSS_EST_MAX_JOINTS) {   /* a joint count in range but past EMGSS_UKF_MAX_N */
        emgss_est_cfg_default(&c, 2, (uint8_t)(MAX_JOINTS_FIT + 1u), 1000.0);
        XT_EQ_INT(emgss_model_write(path, &c, NULL, &e), EMGSS_EINVAL);
        XT_CHECK_MSG(strstr(e.message, "n_joints") && strstr(e.message, "exceeds EMGSS_UKF_MAX_N"), "%s", e.message);
    }
    emgss_est_cfg_default(&c, 2, 1, 1000.0);
    c.input = (emgss_est_input)7;
    XT_EQ_INT(emgss_model_write(path, &c, NULL, &e), EMGSS_EINVAL);
    emgss_est_cfg_default(&c, 2, 1, 1000.0);
    c.Q[4] = (emgss_real)INFINITY;
    XT_EQ_INT(emgss_model_write(path, &c, NULL, &e), EMGSS_EINVAL);
    XT_CHECK_MSG(strstr(e.message, "Q[4] = inf") != NULL, "%s", e.message);
    XT_EQ_INT(emgss_model_export_c(path, &c, "x", &e), EMGSS_EINVAL);
    emgss_est_cfg_default(&c, 2, 1, 1000.0);
    XT_EQ_INT(emgss_model_export_c(path, &c, "2bad", &e), EMGSS_EINVAL);
    XT_EQ_INT(emgss_model_export_c(path, &c, "bad-name", &e), EMGSS_EINVAL);
    XT_EQ_INT(emgss_model_write(path, NULL, NULL, &e), EMGSS_EINVAL);
    XT_CHECK(access(path, F_OK) != 0);
    XT_EQ_INT(n_entries(), 0);
    {   /* canonical refuses too, and zeroes dst */
        emgss_est_cfg d;
        c.n_joints = 0;
        memset(&d, 1, sizeof d);
        XT_EQ_INT(emgss_model_canonical(&d, &c), EMGSS_EINVAL);
        XT_CHECK(d.n_ch == 0 && d.fs_hz == 0.0);
    }
}

/* Atomic replace: a failed write leaves the previous file as it was and no temporary. */
static void test_atomic(void)
{
    emgss_est_cfg c, d;
    emgss_io_err e;
    char path[300], *before, *after;
    snprintf(path, sizeof path, "%s/keep.model", dir);
    emgss_est_cfg_default(&c, 3, 1, 1000.0);
    XT_REQUIRE(emgss_model_write(path, &c, "first", &e) == EMGSS_OK);
    before = slurp(path, NULL);
    XT_REQUIRE(before);
    /* refused cfg */
    c.n_joints = 9;
    XT_EQ_INT(emgss_model_write(path, &c, "second", &e), EMGSS_EINVAL);
    XT_EQ_INT(emgss_model_export_c(path, &c, "v", &e), EMGSS_EINVAL);
    /* an I/O failure half-way (file size limit, as a full disk), in a child; the largest default
     * cfg the capacities allow (16 channels, 4 joints at the default ones) */
    emgss_est_cfg_default(&c, (uint16_t)MAX_CH_FIT, (uint8_t)MAX_JOINTS_FIT, 1000.0);
    {
        pid_t pid = fork();
        XT_REQUIRE(pid >= 0);
        if (pid == 0) {
            struct rlimit rl = {1024, 1024};
            emgss_io_err ce;
            signal(SIGXFSZ, SIG_IGN);
            if (setrlimit(RLIMIT_FSIZE, &rl) != 0) _exit(2);
            if (emgss_model_write(path, &c, "big", &ce) != EMGSS_EIO) _exit(3);
            if (!strstr(ce.message, "File too large")) _exit(4);
            if (emgss_model_export_c(path, &c, "big", &ce) != EMGSS_EIO) _exit(5);
            _exit(0);
        }
        {
            int status;
            XT_REQUIRE(waitpid(pid, &status, 0) == pid);
            XT_CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 0, "child status %d", status);
        }
    }
    after = slurp(path, NULL);
    XT_CHECK(after && strcmp(before, after) == 0);
    XT_EQ_INT(n_entries(), 1);
    XT_CHECK(emgss_model_read(path, &d, &e) == EMGSS_OK && d.n_ch == 3);
    /* a folder that does not exist */
    {
        char bad[320];
        snprintf(bad, sizeof bad, "%s/nope/x.model", dir);
        XT_EQ_INT(emgss_model_write(bad, &c, NULL, &e), EMGSS_EIO);
        XT_CHECK(strstr(e.message, "cannot create") != NULL);
    }
    free(before);
    free(after);
    unlink(path);
}

/* ------------------------------------------------------------------------------- export-c */

/* The compiler and include folders for the generated header: compile definitions if the build
 * passes them, else the environment (EMGSS_TEST_CC, EMGSS_TEST_INCLUDE = "dir1:dir2"), else
 * `cc` with the source include/ and the build's include/ found next to this executable. */
static int find_toolchain(char *cc, size_t cc_cap, char *inc, size_t inc_cap)
{
    const char *env;
#ifdef EMGSS_TEST_C_COMPILER
    snprintf(cc, cc_cap, "%s", EMGSS_TEST_C_COMPILER);
#else
    env = getenv("EMGSS_TEST_CC");
    if (!env || !*env) env = getenv("CC");
    snprintf(cc, cc_cap, "%s", env && *env ? env : "cc");
#endif
#ifdef EMGSS_TEST_INCLUDE_DIRS
    {   /* "a:b" (':' separated, as PATH) */
        const char *p = EMGSS_TEST_INCLUDE_DIRS;
        size_t n = 0;
        inc[0] = '\0';
        while (*p) {
            const char *q = strchr(p, ':');
            size_t l = q ? (size_t)(q - p) : strlen(p);
            n += (size_t)snprintf(inc + n, inc_cap - n, " -I'%.*s'", (int)l, p);
            if (!q || n >= inc_cap) break;
            p = q + 1;
        }
        (void)env;
        return 1;
    }
#else
    env = getenv("EMGSS_TEST_INCLUDE");
    if (env && *env) {
        size_t n = 0;
        const char *p = env;
        inc[0] = '\0';
        while (*p) {
            const char *q = strchr(p, ':');
            size_t l = q ? (size_t)(q - p) : strlen(p);
            n += (size_t)snprintf(inc + n, inc_cap - n, " -I'%.*s'", (int)l, p);
            if (!q || n >= inc_cap) break;
            p = q + 1;
        }
        return 1;
    }
    {
        char exe[1024], probe[1200];
        ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
        char *slash;
        if (n <= 0) return 0;
        exe[n] = '\0';
        slash = strrchr(exe, '/');
        if (!slash) return 0;
        *slash = '\0'; /* build/tests */
        snprintf(probe, sizeof probe, "%s/../include/emgss/emgss_config.h", exe);
        if (access(probe, R_OK) != 0) return 0;
        snprintf(inc, inc_cap, " -I'%s/include' -I'%s/../include'", EMGSS_SOURCE_DIR, exe);
        return 1;
    }
#endif
}

static const char prog[] =
    "#include <stdio.h>\n"
    "#include \"model.h\"\n"
    "int main(int argc, char **argv)\n"
    "{\n"
    "    FILE *f;\n"
    "    if (argc != 2 || !(f = fopen(argv[1], \"wb\"))) return 2;\n"
    "    if (fwrite(&the_model, sizeof the_model, 1, f) != 1) return 3;\n"
    "    return fclose(f) == 0 ? 0 : 4;\n"
    "}\n";

#define WARN_FLAGS "-Wall -Wextra -Wpedantic -Wshadow -Wvla -Wstrict-prototypes -Wmissing-prototypes " \
                   "-Wcast-align -Wdouble-promotion -Wfloat-conversion -Wconversion -Werror"

/* 1: ran; 0: toolchain missing (skip). */
static int test_export_c(void)
{
    char cc[512], inc[4096], cmd[8192], hdr[320], src[320], exe[320], bin[320], log[320];
    emgss_est_cfg *a = malloc(sizeof *a), *b = malloc(sizeof *b), *canon = malloc(sizeof *canon);
    emgss_io_err e;
    xt_rng r = {4242u};
    int ran = 0;
    XT_REQUIRE(a && b && canon);
    if (!find_toolchain(cc, sizeof cc, inc, sizeof inc)) {
        printf("SKIP export-c compile test: no include folder for emgss_config.h (set EMGSS_TEST_INCLUDE)\n");
        free(a); free(b); free(canon);
        return 0;
    }
    snprintf(hdr, sizeof hdr, "%s/model.h", dir);
    snprintf(src, sizeof src, "%s/prog.c", dir);
    snprintf(exe, sizeof exe, "%s/prog", dir);
    snprintf(bin, sizeof bin, "%s/cfg.bin", dir);
    snprintf(log, sizeof log, "%s/cc.log", dir);
    {
        FILE *f = fopen(src, "w");
        XT_REQUIRE(f && fputs(prog, f) >= 0 && fclose(f) == 0);
    }
    for (int it = 0; it < 8; it++) {
        const char *std = it % 2 ? "c11" : "c99";
        size_t n;
        char *bytes;
        int rc;
        if (it == 0) emgss_est_cfg_default(a, 4, 2, 2000.0);
        else random_cfg(&r, a);
        XT_REQUIRE(emgss_model_export_c(hdr, a, "the_model", &e) == EMGSS_OK);
        snprintf(cmd, sizeof cmd, "'%s' -std=%s " WARN_FLAGS "%s -I'%s' '%s' -o '%s' > '%s' 2>&1", cc, std, inc, dir,
                 src, exe, log);
        rc = system(cmd);
        if (rc != 0) {
            char *l = slurp(log, NULL);
            if (it == 0 && l && strstr(l, "not found")) {
                printf("SKIP export-c compile test: compiler '%s' not found\n", cc);
                free(l);
                break;
            }
            XT_CHECK_MSG(0, "compile failed (%s):\n%s", cmd, l ? l : "");
            free(l);
            break;
        }
        snprintf(cmd, sizeof cmd, "'%s' '%s'", exe, bin);
        XT_EQ_INT(system(cmd), 0);
        bytes = slurp(bin, &n);
        XT_REQUIRE(bytes);
        XT_EQ_INT(n, sizeof *b);
        memcpy(b, bytes, sizeof *b < n ? sizeof *b : n);
        free(bytes);
        /* sealed when emgss_est_cfg_check accepts it (the default cfg: always), with the
         * fingerprint of exactly the values it holds (estimator.h); else no seal */
        if (emgss_est_cfg_check(b, NULL) == EMGSS_OK)
            XT_CHECK_MSG(b->seal != 0u && b->seal == emgss_est_cfg_fingerprint(b, EMGSS_REAL_IS_FLOAT),
                         "iteration %d: seal %08lx", it, (unsigned long)b->seal);
        else
            XT_CHECK_MSG(b->seal == 0u, "iteration %d: a cfg the check refuses has seal %08lx", it,
                         (unsigned long)b->seal);
        XT_CHECK(it != 0 || b->seal != 0u);
        XT_REQUIRE(emgss_model_canonical(canon, a) == EMGSS_OK);
        XT_CHECK_MSG(emgss_model_canonical(b, b) == EMGSS_OK, "iteration %d: compiled cfg fails the check", it);
        XT_CHECK_MSG(first_diff(b, canon) < 0, "iteration %d: compiled cfg differs at byte %ld", it, first_diff(b, canon));
        ran = 1;
    }
    /* The header refuses a build with the other real type. */
    if (ran) {
        char fake[320], cfgh[400], *real_cfg = NULL, *p;
        int rc_other;
        /* find this build's emgss_config.h via the compiler's include path: compile a probe */
        snprintf(fake, sizeof fake, "%s/fake/emgss", dir);
        snprintf(cmd, sizeof cmd, "mkdir -p '%s'", fake);
        XT_REQUIRE(system(cmd) == 0);
        snprintf(cmd, sizeof cmd, "echo '#include \"emgss/emgss_config.h\"' | '%s' -E -H -x c - %s 2>&1 >/dev/null | "
                 "grep 'emgss_config.h' | head -1 | sed 's/^[. ]*//' > '%s'", cc, inc, log);
        if (system(cmd) == 0 && (p = slurp(log, NULL)) != NULL) {
            p[strcspn(p, "\n")] = '\0';
            real_cfg = slurp(p, NULL);
            free(p);
        }
        if (real_cfg && (p = strstr(real_cfg, "#define EMGSS_REAL_IS_FLOAT ")) != NULL) {
            FILE *f;
            p += strlen("#define EMGSS_REAL_IS_FLOAT ");
            *p = *p == '1' ? '0' : '1';
            snprintf(cfgh, sizeof cfgh, "%s/emgss_config.h", fake);
            f = fopen(cfgh, "w");
            XT_REQUIRE(f && fputs(real_cfg, f) >= 0 && fclose(f) == 0);
            snprintf(cmd, sizeof cmd, "'%s' -std=c99 -I'%s/fake'%s -I'%s' -c '%s' -o '%s.o' > '%s' 2>&1", cc, dir, inc, dir,
                     src, exe, log);
            XT_CHECK(system(cmd) != 0);
            p = slurp(log, NULL);
            XT_CHECK_MSG(p && strstr(p, "was exported for emgss_real"), "%s", p ? p : "");
            free(p);
            /* exported for the other type (export-c --real), it compiles warning-free there ...
             * (a model of sensible values: the random ones span the double range) */
            emgss_est_cfg_default(a, 8, 2, 2000.0);
            a->ridge.n_lags = 2;
            a->ridge.w[1][3] = EMGSS_R(0.1);
            rc_other = emgss_model_export_c_real(hdr, a, "the_model", EMGSS_REAL_IS_FLOAT ? EMGSS_MODEL_REAL_DOUBLE
                                                 : EMGSS_MODEL_REAL_FLOAT, &e);
            XT_CHECK_MSG(rc_other == EMGSS_OK, "export for the other type: %s", e.message);
            snprintf(cmd, sizeof cmd, "'%s' -std=c99 " WARN_FLAGS " -I'%s/fake'%s -I'%s' -c '%s' -o '%s.o' > '%s' 2>&1",
                     cc, dir, inc, dir, src, exe, log);
            rc_other = system(cmd);
            p = slurp(log, NULL);
            XT_CHECK_MSG(rc_other == 0, "header for the other type: %s", p ? p : "");
            free(p);
            /* ... and not in this build's, nor in one whose capacities are smaller than it needs */
            snprintf(cmd, sizeof cmd, "'%s' -std=c99%s -I'%s' -c '%s' -o '%s.o' > '%s' 2>&1", cc, inc, dir, src, exe, log);
            XT_CHECK(system(cmd) != 0);
            p = strstr(real_cfg, "#define EMGSS_UKF_MAX_M ");
            XT_REQUIRE(p);
            {   /* "#define EMGSS_UKF_MAX_M 32" -> "... 0": no model fits */
                char *digits = p + strlen("#define EMGSS_UKF_MAX_M "), *eol = strchr(digits, '\n');
                XT_REQUIRE(eol && eol > digits);
                digits[0] = '0';
                memmove(digits + 1, eol, strlen(eol) + 1);
            }
            f = fopen(cfgh, "w");
            XT_REQUIRE(f && fputs(real_cfg, f) >= 0 && fclose(f) == 0);
            snprintf(cmd, sizeof cmd, "'%s' -std=c99 -I'%s/fake'%s -I'%s' -c '%s' -o '%s.o' > '%s' 2>&1", cc, dir, inc,
                     dir, src, exe, log);
            XT_CHECK(system(cmd) != 0);
            p = slurp(log, NULL);
            XT_CHECK_MSG(p && strstr(p, "needs EMGSS_UKF_MAX_N >= "), "%s", p ? p : "");
            free(p);
            unlink(cfgh);
            snprintf(cmd, sizeof cmd, "rm -rf '%s/fake' '%s.o'", dir, exe);
            XT_CHECK(system(cmd) == 0);
        } else {
            XT_CHECK_MSG(0, "could not locate emgss_config.h through '%s'", inc);
        }
        free(real_cfg);
    }
    /* header shape */
    {
        char *h;
        emgss_est_cfg_default(a, 2, 1, 1000.0);
        XT_REQUIRE(emgss_model_export_c(hdr, a, "knee_model", &e) == EMGSS_OK);
        h = slurp(hdr, NULL);
        XT_REQUIRE(h);
        XT_CHECK(strstr(h, "#ifndef KNEE_MODEL_H\n#define KNEE_MODEL_H\n"));
        XT_CHECK(strstr(h, "#include \"emgss/estimator.h\""));
        XT_CHECK(strstr(h, EMGSS_REAL_IS_FLOAT ? "#if EMGSS_REAL_IS_FLOAT != 1\n#error" : "#if EMGSS_REAL_IS_FLOAT != 0\n#error"));
        XT_CHECK(strstr(h, "static const emgss_est_cfg knee_model = {\n"));
        XT_CHECK(strstr(h, "    .fs_hz = 0x1.f4p+9, /* 1000 */\n"));
        XT_CHECK(strstr(h, "    .input = EMGSS_EST_RAW,\n"));
        XT_CHECK(strstr(h, "    .pairs[1].muscle = 1,\n"));
        XT_CHECK(strstr(h, "emgss " EMGSS_VERSION));
        XT_CHECK(strstr(h, "#define KNEE_MODEL_N_CH 2u\n"));
        /* the pairs capacity: in the capacities macro and checked (cfg_default: one per channel) */
        XT_CHECK(strstr(h, " -DEMGSS_MAX_PAIRS=2 -DEMGSS_KREAD_MAX_K=0 -DEMGSS_KREAD_MAX_DIM=0 -DEMGSS_WC_TABLE_MAX=60\"\n"));
        XT_CHECK(!strstr(h, "EMGSS_KREAD_MAX_K <"));   /* no kernel read-out: no check */
        /* the WC matrix's capacity: the 10 ms frame at 1 kHz has 60 values */
        XT_CHECK(strstr(h, "|| EMGSS_EST_MAX_PAIRS < 2 || EMGSS_EST_WC_TABLE_MAX < 60\n#error"));
        {
            char want[64];
            snprintf(want, sizeof want, "#define KNEE_MODEL_BUF_LEN %zuu\n", emgss_est_buf_len(a));
            XT_CHECK_MSG(strstr(h, want), "no '%s'", want);
        }
        free(h);
        /* --real float: the values a float build holds (0.1 rounded to float), from any build */
        a->act_rest[0] = EMGSS_R(0.1);
        XT_REQUIRE(emgss_model_export_c_real(hdr, a, "knee_model", EMGSS_MODEL_REAL_FLOAT, &e) == EMGSS_OK);
        h = slurp(hdr, NULL);
        XT_REQUIRE(h);
        XT_CHECK(strstr(h, "#if EMGSS_REAL_IS_FLOAT != 1\n#error"));
        XT_CHECK_MSG(strstr(h, ".act_rest[0] = EMGSS_R(0x1.99999ap-4),"), "%s", h);
        free(h);
        XT_EQ_INT(emgss_model_export_c_real(hdr, a, "knee_model", (emgss_model_real)7, &e), EMGSS_EINVAL);
#if !EMGSS_REAL_IS_FLOAT
        XT_REQUIRE(emgss_model_export_c_real(hdr, a, "knee_model", EMGSS_MODEL_REAL_DOUBLE, &e) == EMGSS_OK);
        h = slurp(hdr, NULL);
        XT_REQUIRE(h);
        XT_CHECK(strstr(h, ".act_rest[0] = EMGSS_R(0x1.999999999999ap-4),"));
        free(h);
        /* a value beyond the float range is refused, and nothing is written */
        unlink(hdr);
        a->theta_max_rad[0] = 1e39;
        XT_EQ_INT(emgss_model_export_c_real(hdr, a, "knee_model", EMGSS_MODEL_REAL_FLOAT, &e), EMGSS_EINVAL);
        XT_CHECK_MSG(strstr(e.message, "theta_max_rad[0] does not fit a float"), "%s", e.message);
        XT_CHECK(access(hdr, F_OK) != 0);
#endif
    }
    unlink(hdr);
    unlink(src);
    unlink(exe);
    unlink(bin);
    unlink(log);
    free(a);
    free(b);
    free(canon);
    return ran;
}

int main(void)
{
    int exported;
    snprintf(dir, sizeof dir, "/tmp/emgss_model_file_XXXXXX");
    XT_REQUIRE(mkdtemp(dir) != NULL);
    test_good_file();
    test_rejections();
    test_round_trip();
    test_var_cap_version();
    test_mutations();
    test_write_checks();
    test_atomic();
    exported = test_export_c();
    rmdir(dir);
    if (!exported && xt_failures == 0) {
        printf("%d checks, 0 failed; export-c compile part skipped\n", xt_checks);
        return 77;
    }
    return XT_DONE();
}
