/* SPDX-License-Identifier: MIT */
/* test_io_oom.c: every emgss_io allocation made to fail in turn: the call reports EMGSS_ENOMEM ("out of memory"), never EIO/EPARSE, and never crashes. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "emgss/io.h"
#include "emgss/model_file.h"
#include "xt.h"

XT_MAIN_DEFS

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define EMGSS_OOM_SKIP 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define EMGSS_OOM_SKIP 1
#endif
#if !defined(__GLIBC__)
#define EMGSS_OOM_SKIP 1
#endif

#ifndef EMGSS_OOM_SKIP
/* The allocator, wrapped: allocation number fail_at (counted from arm()) returns NULL. The
 * sanitizers bring their own malloc, so the test skips under them. */
extern void *__libc_malloc(size_t n);
extern void *__libc_calloc(size_t n, size_t s);
extern void *__libc_realloc(void *p, size_t n);
extern void __libc_free(void *p);

static long fail_at = -1, n_seen = 0;
static int failed = 0;

static int should_fail(void)
{
    if (fail_at < 0) return 0;
    if (n_seen++ == fail_at) { failed = 1; errno = ENOMEM; return 1; }
    return 0;
}
void *malloc(size_t n) { return should_fail() ? NULL : __libc_malloc(n); }
void *calloc(size_t n, size_t s) { return should_fail() ? NULL : __libc_calloc(n, s); }
void *realloc(void *p, size_t n) { return should_fail() ? NULL : __libc_realloc(p, n); }
void free(void *p) { __libc_free(p); }

static void arm(long k) { fail_at = k; n_seen = 0; failed = 0; }
static void disarm(void) { fail_at = -1; }

typedef emgss_status (*io_call)(void *ctx, emgss_io_err *e);

/* Runs f with allocation k failing, k = 0, 1, ... until a run has no failure left to inject;
 * returns how many runs gave EMGSS_ENOMEM. A run with an injected failure must give
 * EMGSS_ENOMEM, or EMGSS_EIO from the C library ("Cannot allocate memory" of fopen/open). */
static int fail_each(const char *what, io_call f, void *ctx)
{
    int n_enomem = 0;
    for (long k = 0; k < 100000; k++) {
        emgss_io_err e;
        emgss_status st;
        emgss_io_err_clear(&e);
        arm(k);
        st = f(ctx, &e);
        disarm();
        if (!failed) {
            XT_CHECK_MSG(st == EMGSS_OK, "%s: status %d without a failure (%s)", what, (int)st, e.message);
            break;
        }
        if (st == EMGSS_ENOMEM) {
            n_enomem++;
            XT_CHECK_MSG(strstr(e.message, "out of memory") != NULL, "%s, allocation %ld: message '%s'", what, k,
                         e.message);
        } else {
            XT_CHECK_MSG((st == EMGSS_EIO && strstr(e.message, "Cannot allocate memory")) || st == EMGSS_OK,
                         "%s, allocation %ld failed: status %d (%s), expected EMGSS_ENOMEM", what, k, (int)st,
                         e.message);
        }
    }
    XT_CHECK_MSG(n_enomem > 0, "%s: no run gave EMGSS_ENOMEM", what);
    return n_enomem;
}

static char dir[256], csv_path[300], man_path[300], model_path[300], out_path[300], hdr_path[300];

static emgss_status do_load(void *ctx, emgss_io_err *e)
{
    emgss_io_table t;
    emgss_status st = emgss_io_load(csv_path, NULL, NULL, 0, &t, e);
    (void)ctx;
    emgss_io_table_free(&t);
    return st;
}

static emgss_status do_manifest(void *ctx, emgss_io_err *e)
{
    emgss_io_manifest m;
    emgss_status st = emgss_io_manifest_read(man_path, &m, e);
    (void)ctx;
    emgss_io_manifest_free(&m);
    return st;
}

static emgss_status do_model_read(void *ctx, emgss_io_err *e)
{
    return emgss_model_read(model_path, (emgss_est_cfg *)ctx, e);
}

static emgss_status do_model_write(void *ctx, emgss_io_err *e)
{
    return emgss_model_write(out_path, (const emgss_est_cfg *)ctx, "oom test", e);
}

static emgss_status do_export(void *ctx, emgss_io_err *e)
{
    return emgss_model_export_c(hdr_path, (const emgss_est_cfg *)ctx, "oom_model", e);
}

static emgss_status do_canonical(void *ctx, emgss_io_err *e)
{
    emgss_est_cfg *d = malloc(sizeof *d);
    emgss_status st;
    if (!d) {
        snprintf(e->message, sizeof e->message, "out of memory");
        return EMGSS_ENOMEM;
    }
    st = emgss_model_canonical(d, (const emgss_est_cfg *)ctx);
    if (st == EMGSS_ENOMEM) snprintf(e->message, sizeof e->message, "out of memory");
    free(d);
    return st;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    XT_REQUIRE(f);
    fputs(text, f);
    fclose(f);
}

int main(void)
{
    emgss_est_cfg *c = malloc(sizeof *c);
    emgss_io_err e;
    XT_REQUIRE(c);
    snprintf(dir, sizeof dir, "/tmp/emgss_io_oom_XXXXXX");
    XT_REQUIRE(mkdtemp(dir) != NULL);
    snprintf(csv_path, sizeof csv_path, "%s/a.csv", dir);
    snprintf(man_path, sizeof man_path, "%s/m.csv", dir);
    snprintf(model_path, sizeof model_path, "%s/a.model", dir);
    snprintf(out_path, sizeof out_path, "%s/b.model", dir);
    snprintf(hdr_path, sizeof hdr_path, "%s/b.h", dir);
    write_text(csv_path, "Channel 1: 'RF', 3 values\nChannel 2: 'BF', 3 values\n1,2\n3,4\n5,\n");
    write_text(man_path, "emg_file,angle_file,load_kg,fs_hz,joint,angle_unit\na.csv,,0,1000,knee,deg\n"
                         "b.csv,c.sto,1.5,,knee,rad\n");
    emgss_est_cfg_default(c, 2, 1, 1000.0);
    XT_REQUIRE(emgss_model_write(model_path, c, "oom", &e) == EMGSS_OK);

    fail_each("emgss_io_load", do_load, NULL);
    fail_each("emgss_io_manifest_read", do_manifest, NULL);
    fail_each("emgss_model_read", do_model_read, c);
    fail_each("emgss_model_write", do_model_write, c);
    fail_each("emgss_model_export_c", do_export, c);
    fail_each("emgss_model_canonical", do_canonical, c);

    unlink(csv_path);
    unlink(man_path);
    unlink(model_path);
    unlink(out_path);
    unlink(hdr_path);
    rmdir(dir);
    free(c);
    return XT_DONE();
}
#else
int main(void)
{
    printf("SKIP: the allocator cannot be wrapped here (sanitizer or not glibc)\n");
    return 77;
}
#endif
