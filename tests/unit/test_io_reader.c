/* SPDX-License-Identifier: MIT */
/* test_io_reader.c: delimited-text reader: delimiters, headers, BOM/CRLF, tails, exact error positions. */
#define _POSIX_C_SOURCE 200809L
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include "emgss/io.h"
#include "xt.h"

XT_MAIN_DEFS

#define DATA EMGSS_SOURCE_DIR "/tests/data/io/"

static char tmpdir[64];

static void write_file(const char *path, const char *s, size_t n)
{
    FILE *f = fopen(path, "wb");
    XT_REQUIRE(f != NULL);
    XT_REQUIRE(fwrite(s, 1, n, f) == n);
    fclose(f);
}

/* Loads a file that must fail with status st at line:col, message containing sub. */
static void expect_err(const char *path, const emgss_io_reader_cfg *cfg, emgss_status st,
                       size_t line, size_t col, const char *sub)
{
    emgss_io_table t;
    emgss_io_err e;
    char msg[2048];
    emgss_status got;
    emgss_io_err_clear(&e);
    got = emgss_io_load(path, cfg, NULL, 0, &t, &e);
    emgss_io_err_format(&e, msg, sizeof msg);
    XT_CHECK_MSG(got == st, "%s: status %d, want %d (%s)", path, (int)got, (int)st, msg);
    XT_CHECK_MSG(e.line == line && e.column == col, "%s: at %zu:%zu, want %zu:%zu (%s)", path,
                 e.line, e.column, line, col, msg);
    XT_CHECK_MSG(strstr(e.message, sub) != NULL, "%s: message \"%s\" lacks \"%s\"", path, e.message, sub);
    XT_CHECK_MSG(strcmp(e.path, path) == 0, "path in error: %s", e.path);
    emgss_io_table_free(&t);
}

static void load_ok(const char *path, emgss_io_table *t, const size_t *req, size_t n_req)
{
    emgss_io_err e;
    char msg[2048];
    emgss_status st = emgss_io_load(path, NULL, req, n_req, t, &e);
    if (st != EMGSS_OK) {
        emgss_io_err_format(&e, msg, sizeof msg);
        fprintf(stderr, "unexpected error: %s\n", msg);
    }
    XT_REQUIRE(st == EMGSS_OK);
}

static void test_uci_style(void)
{
    emgss_io_table t;
    const size_t emg[4] = {0, 1, 2, 3};
    const char *names[5] = {"RF", "BF", "VM", "ST", "FX"};
    load_ok(DATA "uci_style.txt", &t, NULL, 0);   /* all columns required: last row dropped */
    XT_EQ_INT(t.n_cols, 5);
    XT_EQ_INT(t.n_rows, 5);
    XT_EQ_INT(t.delim, '\t');
    for (int j = 0; j < 5; j++) XT_CHECK(strcmp(t.names[j], names[j]) == 0);
    XT_EQ_INT(t.declared_count[0], 6);
    XT_EQ_INT(t.declared_count[4], 1);
    XT_CHECK(t.v[0] == 0.0011 && t.v[1] == -0.0012 && t.v[4] == 64.2);
    XT_CHECK(t.v[4 * 5 + 4] == 65.0);
    emgss_io_table_free(&t);

    load_ok(DATA "uci_style.txt", &t, emg, 4);    /* EMG required: the angle is held */
    XT_EQ_INT(t.n_rows, 6);
    XT_CHECK(t.v[5 * 5 + 0] == 0.0011 && t.v[5 * 5 + 3] == -0.0026);
    XT_CHECK(t.v[5 * 5 + 4] == 65.0);
    emgss_io_table_free(&t);

    {   /* counters on the streaming reader */
        emgss_io_reader r;
        const double *row;
        emgss_io_err e;
        XT_REQUIRE(emgss_io_reader_open(&r, DATA "uci_style.txt", NULL, &e) == EMGSS_OK);
        XT_EQ_INT(r.n_header_lines, 7);
        XT_CHECK(emgss_io_reader_require(&r, emg, 4) == EMGSS_OK);
        while (emgss_io_reader_next(&r, &row, &e) == EMGSS_OK && row) {}
        XT_EQ_INT(r.n_rows, 6);
        XT_EQ_INT(r.n_tail_held, 1);
        XT_EQ_INT(r.n_tail_dropped, 1);
        XT_EQ_INT(r.line, 13);
        XT_CHECK(emgss_io_reader_require(&r, emg, 4) == EMGSS_EINVAL); /* too late */
        XT_EQ_INT(emgss_io_reader_find(&r, "vm"), 2);
        XT_EQ_INT(emgss_io_reader_find(&r, " fx "), 4);
        XT_CHECK(emgss_io_reader_find(&r, "XX") == EMGSS_IO_NO_COL);
        emgss_io_reader_close(&r);
        emgss_io_reader_close(&r); /* idempotent */
    }
}

static void test_uci_angle_longer(void)
{
    emgss_io_table t;
    const size_t emg[2] = {0, 1};
    load_ok(DATA "uci_angle_longer.txt", &t, emg, 2);
    XT_EQ_INT(t.n_cols, 3);
    XT_EQ_INT(t.n_rows, 3);
    XT_CHECK(strcmp(t.names[0], "Recto Femoral") == 0);
    XT_CHECK(strcmp(t.names[2], "Flexo-Extension") == 0);
    XT_EQ_INT(t.declared_count[2], 5);
    XT_CHECK(t.v[8] == 9.0);
    emgss_io_table_free(&t);
}

static void test_events_column(void)
{
    emgss_io_table t;
    load_ok(DATA "uci_events.txt", &t, NULL, 0);
    XT_EQ_INT(t.n_cols, 6);
    XT_EQ_INT(t.n_rows, 3);
    XT_CHECK(strcmp(t.names[5], "Events") == 0);
    XT_CHECK(t.v[1 * 6 + 5] == 1.0);
    emgss_io_table_free(&t);
}

static void test_delimiters_and_headers(void)
{
    emgss_io_table t;
    load_ok(DATA "names_comma.csv", &t, NULL, 0);
    XT_EQ_INT(t.delim, ',');
    XT_EQ_INT(t.n_cols, 4);
    XT_EQ_INT(t.n_rows, 3);
    XT_CHECK(strcmp(t.names[0], "time_s") == 0 && strcmp(t.names[3], "knee_angle_deg") == 0);
    XT_CHECK(t.v[4 + 1] == 1e-3 && t.v[4 + 2] == 200.0 && t.v[4 + 3] == 11.5);
    XT_CHECK(t.v[8 + 1] == 0.5 && t.v[8 + 2] == -0.25 && t.v[8 + 3] == 12.0);
    XT_CHECK(t.time_col == EMGSS_IO_NO_COL);
    emgss_io_table_free(&t);

    load_ok(DATA "semicolon.csv", &t, NULL, 0);
    XT_EQ_INT(t.delim, ';');
    XT_EQ_INT(t.n_cols, 3);
    XT_EQ_INT(t.n_rows, 2);
    XT_CHECK(t.names[0][0] == '\0');
    XT_CHECK(t.v[5] == 6.0);
    emgss_io_table_free(&t);

    load_ok(DATA "whitespace.txt", &t, NULL, 0);
    XT_EQ_INT(t.delim, ' ');
    XT_EQ_INT(t.n_cols, 3);
    XT_EQ_INT(t.n_rows, 2);
    XT_CHECK(strcmp(t.names[1], "b") == 0); /* from the '#' comment line */
    XT_CHECK(t.v[2] == 3.0 && t.v[5] == 6.0);
    emgss_io_table_free(&t);

    load_ok(DATA "bom_crlf.csv", &t, NULL, 0);
    XT_EQ_INT(t.n_cols, 2);
    XT_EQ_INT(t.n_rows, 2);
    XT_CHECK(strcmp(t.names[0], "time") == 0 && strcmp(t.names[1], "emg1") == 0);
    XT_CHECK(t.v[2] == 0.5 && t.v[3] == 2.0);
    emgss_io_table_free(&t);

    load_ok(DATA "trailing_delim.csv", &t, NULL, 0);
    XT_EQ_INT(t.n_cols, 2);
    XT_EQ_INT(t.n_rows, 2);
    XT_CHECK(strcmp(t.names[1], "b") == 0);
    XT_CHECK(t.v[3] == 4.0);
    emgss_io_table_free(&t);

    {   /* a forced delimiter that does not fit is a parse error on the first data line */
        emgss_io_reader_cfg c;
        memset(&c, 0, sizeof c);
        c.delim = EMGSS_IO_DELIM_COMMA;
        expect_err(DATA "semicolon.csv", &c, EMGSS_EPARSE, 0, 0, "no data rows");
    }
}

static void test_errors(void)
{
    emgss_io_reader_cfg c;
    char path[128], *big;
    expect_err(DATA "bad_number.csv", NULL, EMGSS_EPARSE, 3, 3, "expected a number in column 2 'b', found \"x5\"");
    expect_err(DATA "ragged_short.csv", NULL, EMGSS_EPARSE, 2, 4, "ragged row: 2 fields where the data has 3");
    expect_err(DATA "ragged_long.csv", NULL, EMGSS_EPARSE, 2, 7, "ragged row: 4 fields where the data has 3");
    expect_err(DATA "empty_field.csv", NULL, EMGSS_EPARSE, 2, 3, "empty field in column 2");
    expect_err(DATA "empty_field_tail_then_data.txt", NULL, EMGSS_EPARSE, 2, 3, "empty field in column 2");
    expect_err(DATA "blank_middle.csv", NULL, EMGSS_EPARSE, 2, 1, "empty field in column 1");
    expect_err(DATA "nan.csv", NULL, EMGSS_EPARSE, 2, 3, "\"nan\" in column 2: not a number");
    expect_err(DATA "overflow.csv", NULL, EMGSS_EPARSE, 2, 3, "non-finite");
    expect_err(DATA "empty.csv", NULL, EMGSS_EPARSE, 0, 0, "empty file");
    expect_err(DATA "header_only.csv", NULL, EMGSS_EPARSE, 0, 0, "no data rows");
    expect_err(DATA "binary.bin", NULL, EMGSS_EPARSE, 2, 1, "binary data");
    expect_err(DATA "utf16.csv", NULL, EMGSS_EPARSE, 1, 1, "UTF-16");
    expect_err(DATA "does_not_exist.csv", NULL, EMGSS_EIO, 0, 0, "cannot open: No such file");

    /* A line over a small cap: line 3, column cap + 1. */
    memset(&c, 0, sizeof c);
    c.max_line_bytes = 1000;
    snprintf(path, sizeof path, "%s/long.csv", tmpdir);
    big = malloc(4000);
    XT_REQUIRE(big != NULL);
    {
        size_t k = 0;
        k += (size_t)sprintf(big + k, "1,2\n3,4\n");
        while (k < 2500) big[k++] = '5';
        big[k++] = '\n';
        write_file(path, big, k);
    }
    expect_err(path, &c, EMGSS_EPARSE, 3, 1001, "line longer than the limit of 1000 bytes");
    free(big);

    /* The default cap (8 MiB): a 9 MiB line fails, a 1 MiB line of 2^17 columns is read. */
    {
        size_t n = (size_t)9 << 20, k = 0;
        big = malloc(n + 16);
        XT_REQUIRE(big != NULL);
        k += (size_t)sprintf(big, "1\n");
        memset(big + k, '7', n);
        k += n;
        big[k++] = '\n';
        write_file(path, big, k);
        expect_err(path, NULL, EMGSS_EPARSE, 2, EMGSS_IO_MAX_LINE_DEFAULT + 1, "line longer");

        k = 0;
        for (int r = 0; r < 2; r++) {
            for (int j = 0; j < (1 << 17); j++) { big[k++] = (char)('0' + j % 10); big[k++] = j + 1 < (1 << 17) ? '\t' : '\n'; }
        }
        write_file(path, big, k);
        {
            emgss_io_table t;
            load_ok(path, &t, NULL, 0);
            XT_EQ_INT(t.n_cols, 1 << 17);
            XT_EQ_INT(t.n_rows, 2);
            XT_CHECK(t.v[(1 << 17) + 12345] == 5.0);
            emgss_io_table_free(&t);
        }
        free(big);
    }
    /* An error deep inside a long file is reported with its position. */
    {
        size_t n = 0, cap = 200001u * 24u;
        big = malloc(cap);
        XT_REQUIRE(big != NULL);
        n += (size_t)sprintf(big, "time_s,emg_mv\n");
        for (int i = 0; i < 200000; i++)
            n += (size_t)sprintf(big + n, i == 150000 ? "%d.5,0.0x1\n" : "%d.5,0.001\n", i);
        write_file(path, big, n);
        free(big);
        expect_err(path, NULL, EMGSS_EPARSE, 150002, 10, "expected a number in column 2 'emg_mv', found \"0.0x1\"");
    }
    unlink(path);

    /* Errors are sticky; a NULL err is allowed. */
    {
        emgss_io_reader r;
        const double *row;
        XT_CHECK(emgss_io_reader_open(&r, DATA "bad_number.csv", NULL, NULL) == EMGSS_OK);
        XT_CHECK(emgss_io_reader_next(&r, &row, NULL) == EMGSS_OK && row);
        XT_CHECK(emgss_io_reader_next(&r, &row, NULL) == EMGSS_EPARSE && !row);
        XT_CHECK(emgss_io_reader_next(&r, &row, NULL) == EMGSS_EPARSE && !row);
        emgss_io_reader_close(&r);
    }
    {   /* bad cfg */
        emgss_io_reader r;
        emgss_io_err e;
        memset(&c, 0, sizeof c);
        c.delim = (emgss_io_delim)99;
        XT_CHECK(emgss_io_reader_open(&r, DATA "semicolon.csv", &c, &e) == EMGSS_EINVAL);
        emgss_io_reader_close(&r);
    }
}

static void test_format_err(void)
{
    emgss_io_err e;
    char buf[256];
    emgss_io_err_clear(&e);
    snprintf(e.path, sizeof e.path, "a.csv");
    e.line = 3;
    e.column = 7;
    snprintf(e.message, sizeof e.message, "bad");
    emgss_io_err_format(&e, buf, sizeof buf);
    XT_CHECK(strcmp(buf, "a.csv:3:7: bad") == 0);
    e.column = 0;
    emgss_io_err_format(&e, buf, sizeof buf);
    XT_CHECK(strcmp(buf, "a.csv:3: bad") == 0);
    e.line = 0;
    emgss_io_err_format(&e, buf, sizeof buf);
    XT_CHECK(strcmp(buf, "a.csv: bad") == 0);
}

static void test_stdin_path(void)
{
    /* "-" reads stdin: redirect a file onto fd 0. */
    FILE *f = freopen(DATA "semicolon.csv", "rb", stdin);
    emgss_io_table t;
    XT_REQUIRE(f != NULL);
    load_ok("-", &t, NULL, 0);
    XT_EQ_INT(t.n_rows, 2);
    XT_EQ_INT(t.n_cols, 3);
    emgss_io_table_free(&t);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/emgss_io_reader_XXXXXX");
    XT_REQUIRE(mkdtemp(tmpdir) != NULL);
    test_uci_style();
    test_uci_angle_longer();
    test_events_column();
    test_delimiters_and_headers();
    test_errors();
    test_format_err();
    test_stdin_path();
    rmdir(tmpdir);
    return XT_DONE();
}
