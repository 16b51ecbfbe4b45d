/* SPDX-License-Identifier: MIT */
/* prop_io.c: seeded properties: write-then-read round trips over delimiters/headers/line ends,
 * and the number parser equals strtod bit for bit (random strings, edge cases, numbers inside
 * lines and cut by the end pointer). */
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

/* Parses s[0..n) (s has room for a NUL at n) with emgss__io_parse_double, the number
 * followed by the bytes tail[0..nt) in the same buffer (so a parser that reads past the
 * number's end would see them), against strtod of s[0..n) alone: the same end (n) and the
 * same double, bit for bit. 0 when they agree, else 1 (printed, at most 5 times). */
static size_t check_one(const char *s, size_t n, const char *tail, size_t nt, size_t *bad)
{
    char buf[200], ref[200];
    double a = 0, b;
    const char *end;
    if (n + nt + 1 > sizeof buf) return 0;
    memcpy(buf, s, n);
    memcpy(buf + n, tail, nt);
    buf[n + nt] = '\0';
    memcpy(ref, s, n);
    ref[n] = '\0';
    end = emgss__io_parse_double(buf, buf + n + nt, &a);
    b = strtod(ref, NULL);
    if (end == buf + n && memcmp(&a, &b, sizeof a) == 0) return 0;
    if ((*bad)++ < 5)
        fprintf(stderr, "parse \"%s\" (then %zu bytes): %.17g, end %td; strtod %.17g\n", ref, nt,
                end ? a : (double)NAN, end ? end - buf : -1, b);
    return 1;
}

/* Edge cases of the fast path and its limits: 2^53 and its neighbours, 19 and 20 digits,
 * leading and trailing zeros, exponents at and past 10^22, the ends of the double range,
 * halfway cases, signed zeros; each alone and followed by the bytes around '0'..'9' (a
 * digit test off by one byte, a carry from a byte >= 0xFA). */
static void parser_edges(void)
{
    static const char *const cases[] = {
        "0", "-0", "+0", "0.0", "-0.0e5", "0e999", "-0e-999", ".5", "5.", "+.5", "-.0", "00000000000000000000000",
        "9007199254740991", "9007199254740992", "9007199254740993", "9007199254740994", "9007199254740995",
        "900719925474099.3", "0.9007199254740993", "9007199254740993e-5", "-9007199254740993",
        "1234567890123456789", "9999999999999999999", "12345678901234567890", "18446744073709551615",
        "18446744073709551616", "99999999999999999999", "0.00000000000000000000001234567890123456789",
        "000000000000000000001.5", "1.00000000000000000000", "1.000000000000000000001",
        "100000000000000000000000", "1e22", "1e23", "1e-22", "1e-23", "9007199254740991e22", "9007199254740993e22",
        "123456789e-22", "123456789e-23", "4.9e-324", "2.4703282292062327e-324", "2.4703282292062328e-324",
        "5e-324", "1e-400", "2.2250738585072011e-308", "2.2250738585072014e-308", "1.7976931348623157e308",
        "1.7976931348623158e308", "1.7976931348623159e308", "1e308", "1e309", "1e99999999",
        "0.1", "0.2", "0.3", "1.1", "2.675", "1.005", "0.30000000000000004", "8.5", "-20.2097", "0.00460408",
        "12345678", "123456781", "1234567.8", "12345678.12345678", "0.12345678", "1e0", "1E+5", "1e-0005",
        "3.14159265358979323846264338327950288", "7.0e-10", "4503599627370496.5", "4503599627370497.5",
    };
    static const char tails[][2] = {{'\0', 0}, {',', 0}, {'/', 0}, {':', 0}, {' ', 0}, {'\t', 0}, {';', 0},
                                    {(char)0xFA, 0}, {(char)0xFF, '9'}, {'e', 0}, {'.', 0}, {'-', 0}};
    size_t bad = 0, n_checked = 0;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++)
        for (size_t t = 0; t < sizeof tails / sizeof tails[0]; t++) {
            const size_t nt = tails[t][0] ? 1 + (tails[t][1] != 0) : 0;
            char pad[12];
            /* the tail, then eight more digits: a read past end would take them as digits */
            memcpy(pad, tails[t], nt);
            memcpy(pad + nt, "12345678", 8);
            if (tails[t][0] == 'e' || tails[t][0] == '.') continue; /* strtod would take them */
            check_one(cases[i], strlen(cases[i]), pad, nt + (nt ? 8 : 0), &bad);
            n_checked++;
        }
    XT_CHECK(n_checked > 500);
    XT_EQ_INT(bad, 0);
}

/* Random numbers inside a line: the number, then a delimiter or a byte next to the digits, then
 * more digits; and numbers whose end cuts a run of digits (the end pointer must be obeyed even
 * when eight bytes after it are digits). 2,000,000 strings. */
static void parser_in_lines(xt_rng *r)
{
    static const char delims[] = {',', ';', '\t', ' ', '/', ':', (char)0xFA, (char)0xFF, '\0'};
    size_t bad = 0;
    for (int it = 0; it < 2000000; it++) {
        char s[64], tail[40];
        size_t k = 0, nt = 0;
        const int nd = xt_rng_int(r, 1, 24), dot = xt_rng_int(r, -1, nd);
        if (xt_rng_int(r, 0, 3) == 0) s[k++] = xt_rng_int(r, 0, 1) ? '-' : '+';
        const int lead = xt_rng_int(r, 0, 2) == 0 ? xt_rng_int(r, 1, 12) : 0;
        for (int i = 0; i < nd; i++) {
            if (i == dot) s[k++] = '.';
            s[k++] = (char)('0' + (i < lead ? 0 : xt_rng_int(r, 0, 9)));
        }
        if (xt_rng_int(r, 0, 4) == 0) k += (size_t)snprintf(s + k, sizeof s - k, "e%d", xt_rng_int(r, -30, 30));
        if (it & 1) {
            tail[nt++] = delims[xt_rng_int(r, 0, (int)sizeof delims - 1)];
        } else if (s[k - 1] >= '0' && s[k - 1] <= '9' && !memchr(s, 'e', k)) {
            /* cut: the end falls inside the digits; what follows are more digits */
            size_t cut = (size_t)xt_rng_int(r, 1, (int)k);
            while (cut > 1 && (s[cut - 1] < '0' || s[cut - 1] > '9')) cut--;
            if (s[cut - 1] >= '0' && s[cut - 1] <= '9') {
                nt = k - cut;
                memcpy(tail, s + cut, nt);
                k = cut;
            }
        }
        const int more = xt_rng_int(r, 0, 20);
        for (int i = 0; i < more && nt < sizeof tail; i++) tail[nt++] = (char)('0' + xt_rng_int(r, 0, 9));
        /* a cut number's tail is not part of it: compare with strtod of the cut text only */
        check_one(s, k, tail, (it & 1) ? nt : 0, &bad);
        if (!(it & 1)) {
            /* the parser is given the end at k, the digits beyond it in the buffer */
            char buf[128], ref[64];
            double a = 0, b;
            memcpy(buf, s, k);
            memcpy(buf + k, tail, nt);
            buf[k + nt] = '\0';
            memcpy(ref, s, k);
            ref[k] = '\0';
            const char *end = emgss__io_parse_double(buf, buf + k, &a);
            b = strtod(ref, NULL);
            if ((end != buf + k || memcmp(&a, &b, sizeof a) != 0) && bad++ < 5)
                fprintf(stderr, "parse \"%s\" cut before \"%.*s\": %.17g vs strtod %.17g\n", ref, (int)nt, tail,
                        end ? a : (double)NAN, b);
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
    parser_edges();
    parser_in_lines(&r);
    unlink(path);
    rmdir(dir);
    return XT_DONE();
}
