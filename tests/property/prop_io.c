/* SPDX-License-Identifier: MIT */
/* prop_io.c: seeded properties: write-then-read round trips over delimiters/headers/line ends,
 * and the number parser equals strtod bit for bit. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "emgss/io.h"
#include "io/io_internal.h"
#include "rng.h"
#include "xt.h"

XT_MAIN_DEFS

static double rand_value(xt_rng *r)
{
    switch (xt_rng_int(r, 0, 4)) {
    case 0: return xt_rng_normal(r) * 0.01;
    case 1: return round(xt_rng_normal(r) * 1e4) / 1e4;
    case 2: return xt_rng_normal(r) * pow(10.0, xt_rng_range(r, -30, 30));
    case 3: return (double)xt_rng_int(r, -1000, 1000);
    default: { uint64_t u = xt_rng_u64(r) & ~(UINT64_C(0x7ff) << 52); double v; /* finite */
               u |= (uint64_t)xt_rng_int(r, 1, 2046) << 52; memcpy(&v, &u, sizeof v); return v; }
    }
}

/* One round trip: random shape, delimiter, header, precision, line ends. */
static void round_trip(xt_rng *r, const char *path, unsigned seed)
{
    size_t n_rows = (size_t)xt_rng_int(r, 1, 300), n_cols = (size_t)xt_rng_int(r, 1, 9);
    static const char delims[4] = {',', '\t', ';', ' '};
    char d = delims[xt_rng_int(r, 0, 3)];
    int prec = xt_rng_int(r, 0, 1) ? 17 : 9, header = xt_rng_int(r, 0, 2), crlf = xt_rng_int(r, 0, 1);
    int trailing_blank = xt_rng_int(r, 0, 2);
    double *v = malloc(n_rows * n_cols * sizeof *v);
    emgss_io_writer w;
    emgss_io_err e;
    emgss_io_table t;
    const char *eol = crlf ? "\r\n" : "\n";
    char nm[32];
    XT_REQUIRE(v != NULL);
    XT_REQUIRE(emgss_io_writer_open(&w, path, &e) == EMGSS_OK);
    if (xt_rng_int(r, 0, 3) == 0) emgss_io_writer_write(&w, "\xEF\xBB\xBF", 3);
    if (header >= 1) { emgss_io_writer_puts(&w, "# generated"); emgss_io_writer_puts(&w, eol); }
    if (header == 2) {
        for (size_t j = 0; j < n_cols; j++) {
            snprintf(nm, sizeof nm, "%sch%zu", j ? (char[]){d, 0} : "", j + 1);
            emgss_io_writer_puts(&w, nm);
        }
        emgss_io_writer_puts(&w, eol);
    }
    for (size_t i = 0; i < n_rows; i++) {
        for (size_t j = 0; j < n_cols; j++) {
            double x = rand_value(r);
            char buf[40];
            v[i * n_cols + j] = x;
            if (j) emgss_io_writer_write(&w, &d, 1);
            emgss_io_fmt_g(buf, x, prec);
            emgss_io_writer_puts(&w, buf);
        }
        emgss_io_writer_puts(&w, eol);
    }
    for (int k = 0; k < trailing_blank; k++) emgss_io_writer_puts(&w, eol);
    XT_REQUIRE(emgss_io_writer_close(&w, &e) == EMGSS_OK);

    if (emgss_io_load(path, NULL, NULL, 0, &t, &e) != EMGSS_OK) {
        char msg[1024];
        emgss_io_err_format(&e, msg, sizeof msg);
        fprintf(stderr, "seed %u: %s\n", seed, msg);
        xt_failures++;
        emgss_io_table_free(&t);
        free(v);
        return;
    }
    XT_CHECK_MSG(t.n_rows == n_rows && t.n_cols == n_cols, "seed %u: %zux%zu vs %zux%zu", seed,
                 t.n_rows, t.n_cols, n_rows, n_cols);
    if (n_cols > 1) XT_CHECK_MSG(t.delim == d, "seed %u: delim %d vs %d", seed, t.delim, d);
    if (header == 2 && n_cols > 1) XT_CHECK_MSG(strcmp(t.names[n_cols - 1], nm + (n_cols > 1)) == 0, "seed %u names", seed);
    if (t.n_rows == n_rows && t.n_cols == n_cols) {
        size_t bad = 0;
        for (size_t k = 0; k < n_rows * n_cols; k++) {
            double want = v[k];
            if (prec < 17) { char buf[40]; emgss_io_fmt_g(buf, v[k], prec); want = strtod(buf, NULL); }
            if (memcmp(&want, &t.v[k], sizeof want) != 0 && bad++ < 3)
                fprintf(stderr, "seed %u: [%zu] %.17g read as %.17g\n", seed, k, want, t.v[k]);
        }
        XT_EQ_INT(bad, 0);
    }
    emgss_io_table_free(&t);
    free(v);
}

/* emgss__io_parse_double == strtod, bit for bit, on random decimal strings. */
static void parser_vs_strtod(xt_rng *r)
{
    char s[128];
    size_t bad = 0;
    for (int it = 0; it < 1000000; it++) {
        size_t k = 0;
        double a, b;
        const char *end;
        if (it % 3 == 0) {
            k = (size_t)snprintf(s, sizeof s, "%.*g", xt_rng_int(r, 1, 17), rand_value(r));
        } else {
            int nd = xt_rng_int(r, 1, 25), dot = xt_rng_int(r, -1, nd);
            if (xt_rng_int(r, 0, 3) == 0) s[k++] = xt_rng_int(r, 0, 1) ? '-' : '+';
            for (int i = 0; i < nd; i++) {
                if (i == dot) s[k++] = '.';
                s[k++] = (char)('0' + xt_rng_int(r, 0, 9));
            }
            if (xt_rng_int(r, 0, 2) == 0)
                k += (size_t)snprintf(s + k, sizeof s - k, "e%d", xt_rng_int(r, -330, 330));
            s[k] = '\0';
        }
        end = emgss__io_parse_double(s, s + k, &a);
        b = strtod(s, NULL);
        if (!end || end != s + k || memcmp(&a, &b, sizeof a) != 0) {
            if (bad++ < 5) fprintf(stderr, "parse \"%s\": %.17g vs strtod %.17g\n", s, end ? a : (double)NAN, b);
        }
    }
    XT_EQ_INT(bad, 0);
}

int main(void)
{
    char dir[64], path[128];
    xt_rng r = {20240611u};
    snprintf(dir, sizeof dir, "/tmp/emgss_prop_io_XXXXXX");
    XT_REQUIRE(mkdtemp(dir) != NULL);
    snprintf(path, sizeof path, "%s/rt.csv", dir);
    for (unsigned i = 0; i < 300; i++) {
        xt_rng ri = {r.s + i * 7919u};
        round_trip(&ri, path, i);
    }
    parser_vs_strtod(&r);
    unlink(path);
    rmdir(dir);
    return XT_DONE();
}
