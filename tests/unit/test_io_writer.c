/* SPDX-License-Identifier: MIT */
/* test_io_writer.c: safe writer (old file intact on abort/failure), %.Ng formatter vs printf. */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <signal.h>
#include <unistd.h>
#include "emgss/io.h"
#include "rng.h"
#include "xt.h"

XT_MAIN_DEFS

static char dir[64];

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    static char buf[4096];
    size_t n;
    if (!f) return NULL;
    n = fread(buf, 1, sizeof buf - 1, f);
    buf[n] = '\0';
    fclose(f);
    return buf;
}

static int n_entries(void)
{
    DIR *d = opendir(dir);
    struct dirent *de;
    int n = 0;
    XT_REQUIRE(d != NULL);
    while ((de = readdir(d)) != NULL) if (strcmp(de->d_name, ".") && strcmp(de->d_name, "..")) n++;
    closedir(d);
    return n;
}

static void test_safe_writer(void)
{
    char path[128];
    emgss_io_writer w;
    emgss_io_err e;
    const double row[3] = {0.001, -2.5, 1e-7};
    char *s;
    snprintf(path, sizeof path, "%s/out.csv", dir);

    XT_REQUIRE(emgss_io_writer_open(&w, path, &e) == EMGSS_OK);
    emgss_io_writer_puts(&w, "time_s,knee_angle_deg,x\n");
    emgss_io_writer_row(&w, row, 3, ',', 9);
    XT_CHECK(slurp(path) == NULL);           /* nothing at the destination before close */
    XT_EQ_INT(n_entries(), 1);               /* only the temporary */
    XT_REQUIRE(emgss_io_writer_close(&w, &e) == EMGSS_OK);
    s = slurp(path);
    XT_REQUIRE(s != NULL);
    XT_CHECK(strcmp(s, "time_s,knee_angle_deg,x\n0.001,-2.5,1e-07\n") == 0);
    XT_EQ_INT(n_entries(), 1);

    /* Abort: the good file stays, the temporary goes. */
    XT_REQUIRE(emgss_io_writer_open(&w, path, &e) == EMGSS_OK);
    for (int i = 0; i < 100000; i++) emgss_io_writer_row(&w, row, 3, ',', 9); /* > buffer: real writes */
    XT_EQ_INT(n_entries(), 2);
    emgss_io_writer_abort(&w);
    emgss_io_writer_abort(&w);               /* idempotent */
    s = slurp(path);
    XT_CHECK(s && strcmp(s, "time_s,knee_angle_deg,x\n0.001,-2.5,1e-07\n") == 0);
    XT_EQ_INT(n_entries(), 1);

    /* A killed writer (SIGKILL mid-run) leaves the old file intact. */
    {
        pid_t pid = fork();
        XT_REQUIRE(pid >= 0);
        if (pid == 0) {
            emgss_io_writer cw;
            if (emgss_io_writer_open(&cw, path, NULL) != EMGSS_OK) _exit(2);
            for (int i = 0; i < 200000; i++) emgss_io_writer_row(&cw, row, 3, ',', 9);
            raise(SIGKILL);
            _exit(3);
        }
        {
            int status;
            XT_REQUIRE(waitpid(pid, &status, 0) == pid);
            XT_CHECK(WIFSIGNALED(status));
        }
        s = slurp(path);
        XT_CHECK(s && strcmp(s, "time_s,knee_angle_deg,x\n0.001,-2.5,1e-07\n") == 0);
        /* the killed run's temporary is left (nobody could remove it); clean it up */
        {
            DIR *d = opendir(dir);
            struct dirent *de;
            char p2[400];
            while ((de = readdir(d)) != NULL) {
                if (strncmp(de->d_name, ".out.csv.tmp-", 13) == 0) {
                    snprintf(p2, sizeof p2, "%s/%s", dir, de->d_name);
                    unlink(p2);
                }
            }
            closedir(d);
        }
    }

    /* A destination that cannot be replaced (a directory): error, nothing left behind. */
    {
        char sub[160];
        snprintf(sub, sizeof sub, "%s/adir", dir);
        XT_REQUIRE(mkdir(sub, 0700) == 0);
        XT_REQUIRE(emgss_io_writer_open(&w, sub, &e) == EMGSS_OK);
        emgss_io_writer_puts(&w, "x\n");
        XT_CHECK(emgss_io_writer_close(&w, &e) == EMGSS_EIO);
        XT_CHECK(strstr(e.message, "unchanged") != NULL);
        XT_EQ_INT(n_entries(), 2);
        rmdir(sub);
    }
    /* A folder that does not exist. */
    {
        char bad[160];
        snprintf(bad, sizeof bad, "%s/nope/out.csv", dir);
        XT_CHECK(emgss_io_writer_open(&w, bad, &e) == EMGSS_EIO);
        XT_CHECK(strstr(e.message, "cannot create") != NULL);
    }
    /* A write that fails half-way (file size limit, as on a full disk): close reports it, the
     * temporary is removed and the previous file is intact. Run in a child: it lowers a limit. */
    {
        pid_t pid = fork();
        XT_REQUIRE(pid >= 0);
        if (pid == 0) {
            struct rlimit rl = {4096, 4096};
            emgss_io_writer cw;
            emgss_io_err ce;
            signal(SIGXFSZ, SIG_IGN);
            if (setrlimit(RLIMIT_FSIZE, &rl) != 0) _exit(2);
            if (emgss_io_writer_open(&cw, path, &ce) != EMGSS_OK) _exit(3);
            for (int i = 0; i < 100000; i++) emgss_io_writer_row(&cw, row, 3, ',', 9);
            if (emgss_io_writer_close(&cw, &ce) != EMGSS_EIO) _exit(4);
            if (!strstr(ce.message, "File too large")) _exit(5);
            _exit(0);
        }
        {
            int status;
            XT_REQUIRE(waitpid(pid, &status, 0) == pid);
            XT_CHECK_MSG(WIFEXITED(status) && WEXITSTATUS(status) == 0, "child status %d", status);
        }
        s = slurp(path);
        XT_CHECK(s && strcmp(s, "time_s,knee_angle_deg,x\n0.001,-2.5,1e-07\n") == 0);
        XT_EQ_INT(n_entries(), 1);
    }
    {   /* abort on a zeroed, never-opened writer does nothing */
        emgss_io_writer z;
        memset(&z, 0, sizeof z);
        emgss_io_writer_abort(&z);
    }
    unlink(path);
}

static void test_fmt(void)
{
    static const double cases[] = {0.0, -0.0, 1.0, -1.0, 0.1, 1e-7, 1.5e-5, 0.0001, 0.00012345678912,
                                   123456789.0, 1234567890.0, 999999999.5, 9.9999999996, 0.5, 70.1,
                                   -0.0053, 1e21, 1e22, 1e-22, 5e-324, 1.7976931348623157e308,
                                   2.5, 0.125, 1e100, 123.456, 1e15, 1e16};
    char a[64], b[64];
    xt_rng r = {12345u};
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(cases); i++) {
        for (int p = 1; p <= 17; p++) {
            emgss_io_fmt_g(a, cases[i], p);
            snprintf(b, sizeof b, "%.*g", p, cases[i]);
            XT_CHECK_MSG(strcmp(a, b) == 0, "%.17g prec %d: %s vs %s", cases[i], p, a, b);
        }
    }
    {
        int bad = 0;
        for (int i = 0; i < 2000000; i++) {
            double v;
            int p = 1 + (int)(xt_rng_u64(&r) % 17);
            switch (i % 4) {
            case 0: v = xt_rng_normal(&r) * pow(10.0, xt_rng_range(&r, -12, 12)); break;
            case 1: { uint64_t u = xt_rng_u64(&r); memcpy(&v, &u, sizeof v); break; } /* any bits */
            case 2: v = (double)(xt_rng_u64(&r) % 100000) / 1000.0; break;           /* ties */
            default: v = round(xt_rng_normal(&r) * 1e6) * 1e-4; break;
            }
            emgss_io_fmt_g(a, v, p);
            snprintf(b, sizeof b, "%.*g", p, v);
            if (strcmp(a, b) != 0 && bad++ < 5) fprintf(stderr, "seed 12345: %a prec %d: %s vs %s\n", v, p, a, b);
        }
        XT_EQ_INT(bad, 0);
    }
    XT_CHECK(emgss_io_fmt_g(a, (double)NAN, 9) == (int)strlen(a));
    snprintf(b, sizeof b, "%.9g", (double)INFINITY);
    emgss_io_fmt_g(a, (double)INFINITY, 9);
    XT_CHECK(strcmp(a, b) == 0);
}

int main(void)
{
    snprintf(dir, sizeof dir, "/tmp/emgss_io_writer_XXXXXX");
    XT_REQUIRE(mkdtemp(dir) != NULL);
    test_safe_writer();
    test_fmt();
    rmdir(dir);
    return XT_DONE();
}
