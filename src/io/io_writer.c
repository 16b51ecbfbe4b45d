/* SPDX-License-Identifier: MIT */
/* io_writer.c: crash-safe output (temporary file + fsync + rename) and a fast %.Ng formatter. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <fcntl.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include "io_internal.h"

/* ------------------------------------------------------------------------------ formatting */

static const double p10[23] = {
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
static const uint64_t p10u[17] = {
    UINT64_C(1), UINT64_C(10), UINT64_C(100), UINT64_C(1000), UINT64_C(10000), UINT64_C(100000),
    UINT64_C(1000000), UINT64_C(10000000), UINT64_C(100000000), UINT64_C(1000000000),
    UINT64_C(10000000000), UINT64_C(100000000000), UINT64_C(1000000000000),
    UINT64_C(10000000000000), UINT64_C(100000000000000), UINT64_C(1000000000000000),
    UINT64_C(10000000000000000)};

static int fmt_slow(char *buf, double v, int prec)
{
    int n = snprintf(buf, 32, "%.*g", prec, v);
    return n < 0 ? 0 : (n > 31 ? 31 : n);
}

/* a * 10^k correctly rounded, for |k| <= 22. */
static double scale10(double a, int k) { return k >= 0 ? a * p10[k] : a / p10[-k]; }

/* printf's %.Pg, byte for byte. The digits are the exact binary value a·10^k rounded to P
 * digits; a·10^k is computed in double (one correctly rounded operation, relative error at
 * most 2^-53), and when the fraction is so close to one half that this error could change the
 * rounding, the value goes to snprintf instead. So the fast path never disagrees with printf. */
int emgss_io_fmt_g(char *buf, double v, int prec)
{
    char dig[20];
    char *o = buf;
    double a, s, f, fr;
    uint64_t m;
    int e2, x, k;
    if (prec < 1) prec = 1;
    if (prec > 17) prec = 17;
#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
    return fmt_slow(buf, v, prec);
#endif
    if (!isfinite(v) || prec > 15) return fmt_slow(buf, v, prec);
    if (v == 0.0) {
        if (signbit(v)) *o++ = '-';
        *o++ = '0';
        *o = '\0';
        return (int)(o - buf);
    }
    a = fabs(v);
    (void)frexp(a, &e2);
    x = (int)floor((double)(e2 - 1) * 0.30102999566398120); /* floor(log10(a)), maybe 1 low */
    k = prec - 1 - x;
    if (k < -22 || k > 22) return fmt_slow(buf, v, prec);
    s = scale10(a, k);
    if (s >= p10[prec]) {
        x++;
        k--;
        if (k < -22) return fmt_slow(buf, v, prec);
        s = scale10(a, k);
    } else if (s < p10[prec - 1]) {
        x--;
        k++;
        if (k > 22) return fmt_slow(buf, v, prec);
        s = scale10(a, k);
    }
    f = floor(s);
    fr = s - f; /* exact: s < 2^53 */
    if (fabs(fr - 0.5) <= s * 0x1p-51) return fmt_slow(buf, v, prec);
    m = (uint64_t)f + (fr > 0.5 ? 1u : 0u);
    if (m >= p10u[prec]) { m /= 10; x++; }
    if (m < p10u[prec - 1]) return fmt_slow(buf, v, prec);
    for (int i = prec - 1; i >= 0; i--) { dig[i] = (char)('0' + (int)(m % 10)); m /= 10; }
    {
        int nd = prec;
        while (nd > 1 && dig[nd - 1] == '0') nd--; /* %g drops trailing zeros */
        if (v < 0) *o++ = '-';
        if (x < -4 || x >= prec) {
            int ex = x < 0 ? -x : x;
            *o++ = dig[0];
            if (nd > 1) {
                *o++ = '.';
                memcpy(o, dig + 1, (size_t)(nd - 1));
                o += nd - 1;
            }
            *o++ = 'e';
            *o++ = x < 0 ? '-' : '+';
            if (ex >= 100) { *o++ = (char)('0' + ex / 100); ex %= 100; *o++ = (char)('0' + ex / 10); }
            else *o++ = (char)('0' + ex / 10);
            *o++ = (char)('0' + ex % 10);
        } else if (x >= 0) {
            memcpy(o, dig, (size_t)x + 1);
            o += x + 1;
            if (nd > x + 1) {
                *o++ = '.';
                memcpy(o, dig + x + 1, (size_t)(nd - x - 1));
                o += nd - x - 1;
            }
        } else {
            *o++ = '0';
            *o++ = '.';
            for (int i = 0; i < -x - 1; i++) *o++ = '0';
            memcpy(o, dig, (size_t)nd);
            o += nd;
        }
    }
    *o = '\0';
    return (int)(o - buf);
}

/* ---------------------------------------------------------------------------------- writer */

#define WBUF ((size_t)1 << 16)

static int write_all(int fd, const char *s, size_t n)
{
    while (n) {
        ssize_t w = write(fd, s, n);
        if (w < 0) {
            if (errno == EINTR) continue;
            return errno ? errno : EIO;
        }
        s += w;
        n -= (size_t)w;
    }
    return 0;
}

static void flush_buf(emgss_io_writer *w)
{
    if (w->len && !w->failed) {
        int e = write_all(w->fd, w->buf, w->len);
        if (e) { w->failed = 1; w->errnum = e; }
    }
    w->len = 0;
}

emgss_status emgss_io_writer_open(emgss_io_writer *w, const char *path, emgss_io_err *err)
{
    const char *slash;
    size_t dl, n;
    memset(w, 0, sizeof *w);
    w->fd = -1;
    if (!path || !*path) {
        emgss__io_errf(err, "", 0, 0, "no output file name given");
        return EMGSS_EINVAL;
    }
    w->buf = malloc(WBUF);
    w->cap = WBUF;
    if (!w->buf) goto oom;
    if (strcmp(path, "-") == 0) {
        w->to_stdout = 1;
        w->fd = STDOUT_FILENO;
        return EMGSS_OK;
    }
    w->dst_path = emgss__io_strndup(path, strlen(path));
    if (!w->dst_path) goto oom;
    slash = strrchr(path, '/');
    dl = slash ? (size_t)(slash - path) + 1 : 0; /* folder part, with its '/' */
    n = strlen(path) + 48;
    w->tmp_path = malloc(n);
    if (!w->tmp_path) goto oom;
    for (int i = 0; i < 1000; i++) {
        snprintf(w->tmp_path, n, "%.*s.%s.tmp-%ld-%d", (int)dl, path, path + dl, (long)getpid(), i);
        w->fd = open(w->tmp_path, O_WRONLY | O_CREAT | O_EXCL | O_TRUNC, 0666);
        if (w->fd >= 0 || errno != EEXIST) break;
    }
    if (w->fd < 0) {
        emgss__io_errf(err, path, 0, 0, "cannot create a temporary file in the output folder: %s",
                       strerror(errno));
        free(w->tmp_path);
        w->tmp_path = NULL;
        emgss_io_writer_abort(w);
        return EMGSS_EIO;
    }
    return EMGSS_OK;
oom:
    emgss__io_errf(err, path, 0, 0, "out of memory");
    emgss_io_writer_abort(w);
    return EMGSS_ENOMEM;
}

void emgss_io_writer_write(emgss_io_writer *w, const char *s, size_t n)
{
    if (w->fd < 0 || w->failed) return;
    if (w->len + n > w->cap) {
        flush_buf(w);
        if (n >= w->cap) {
            int e = w->failed ? 0 : write_all(w->fd, s, n);
            if (e) { w->failed = 1; w->errnum = e; }
            return;
        }
    }
    memcpy(w->buf + w->len, s, n);
    w->len += n;
}

void emgss_io_writer_puts(emgss_io_writer *w, const char *s) { emgss_io_writer_write(w, s, strlen(s)); }

void emgss_io_writer_put_g(emgss_io_writer *w, double v, int prec)
{
    if (w->fd < 0 || w->failed) return;
    if (w->len + 32 > w->cap) flush_buf(w);
    w->len += (size_t)emgss_io_fmt_g(w->buf + w->len, v, prec);
}

void emgss_io_writer_sto_header(emgss_io_writer *w, const char *name, size_t n_cols, int in_degrees)
{
    char line[64];
    emgss_io_writer_puts(w, name && *name && !strchr(name, '\n') ? name : "emgss");
    snprintf(line, sizeof line, "\nversion=1\nnColumns=%zu\ninDegrees=%s\nendheader\n", n_cols, in_degrees ? "yes" : "no");
    emgss_io_writer_puts(w, line);
}

void emgss_io_writer_row(emgss_io_writer *w, const double *v, size_t n, char delim, int prec)
{
    for (size_t i = 0; i < n; i++) {
        if (w->fd < 0 || w->failed) return;
        if (w->len + 34 > w->cap) flush_buf(w);
        if (i) w->buf[w->len++] = delim;
        w->len += (size_t)emgss_io_fmt_g(w->buf + w->len, v[i], prec);
    }
    if (w->fd >= 0 && !w->failed) {
        if (w->len + 1 > w->cap) flush_buf(w);
        w->buf[w->len++] = '\n';
    }
}

emgss_status emgss_io_writer_close(emgss_io_writer *w, emgss_io_err *err)
{
    const char *path = w->dst_path ? w->dst_path : "-";
    int e = 0;
    if (w->fd < 0) {
        emgss__io_errf(err, path, 0, 0, "output is not open");
        emgss_io_writer_abort(w);
        return EMGSS_EIO;
    }
    flush_buf(w);
    if (w->failed) e = w->errnum;
    if (w->to_stdout) {
        free(w->buf);
        w->buf = NULL;
        w->fd = -1;
        if (e) {
            emgss__io_errf(err, path, 0, 0, "write error: %s", strerror(e));
            return EMGSS_EIO;
        }
        return EMGSS_OK;
    }
    if (!e && fsync(w->fd) != 0 && errno != EINVAL) e = errno;
    if (close(w->fd) != 0 && !e) e = errno;
    w->fd = -1;
    if (!e && rename(w->tmp_path, w->dst_path) != 0) e = errno;
    if (e) {
        emgss__io_errf(err, path, 0, 0, "write error: %s (the previous file, if any, is unchanged)",
                       strerror(e));
        emgss_io_writer_abort(w);
        return EMGSS_EIO;
    }
    {
        /* Make the rename itself durable. */
        char *slash = strrchr(w->dst_path, '/');
        int dfd;
        if (slash) {
            *slash = '\0';
            dfd = open(slash == w->dst_path ? "/" : w->dst_path, O_RDONLY);
            *slash = '/';
        } else {
            dfd = open(".", O_RDONLY);
        }
        if (dfd >= 0) {
            (void)fsync(dfd);
            close(dfd);
        }
    }
    free(w->tmp_path);
    w->tmp_path = NULL;
    emgss_io_writer_abort(w); /* frees the rest; nothing left to unlink */
    return EMGSS_OK;
}

void emgss_io_writer_abort(emgss_io_writer *w)
{
    if (!w || (!w->buf && !w->tmp_path && !w->dst_path)) return; /* not open */
    if (w->fd >= 0 && !w->to_stdout) close(w->fd);
    w->fd = -1;
    if (w->tmp_path) unlink(w->tmp_path);
    free(w->tmp_path);
    free(w->dst_path);
    free(w->buf);
    w->tmp_path = w->dst_path = w->buf = NULL;
    w->len = w->cap = 0;
}
