/* SPDX-License-Identifier: MIT */
/* test_io_sto.c: OpenSim .sto/.mot reading, time alignment, trial manifests. */
#include <math.h>
#include <string.h>
#include "emgss/io.h"
#include "xt.h"

XT_MAIN_DEFS

#define DATA EMGSS_SOURCE_DIR "/tests/data/io/"

static void expect_err(const char *path, emgss_status st, size_t line, size_t col, const char *sub)
{
    emgss_io_table t;
    emgss_io_err e;
    char msg[2048];
    emgss_status got = emgss_io_load(path, NULL, NULL, 0, &t, &e);
    emgss_io_err_format(&e, msg, sizeof msg);
    XT_CHECK_MSG(got == st && e.line == line && e.column == col && strstr(e.message, sub),
                 "%s: got %d at %zu:%zu \"%s\", want %d at %zu:%zu \"%s\"", path, (int)got, e.line,
                 e.column, msg, (int)st, line, col, sub);
    emgss_io_table_free(&t);
}

static void test_sto(void)
{
    emgss_io_table t;
    emgss_io_err e;
    XT_REQUIRE(emgss_io_load(DATA "angles.mot", NULL, NULL, 0, &t, &e) == EMGSS_OK);
    XT_EQ_INT(t.n_cols, 3);
    XT_EQ_INT(t.n_rows, 4);
    XT_EQ_INT(t.time_col, 0);
    XT_EQ_INT(t.in_degrees, 1);
    XT_CHECK(strcmp(t.names[1], "knee_angle_r") == 0);
    XT_CHECK(t.v[3 * 3 + 1] == 40.0);
    emgss_io_table_free(&t);

    XT_REQUIRE(emgss_io_load(DATA "envelopes.sto", NULL, NULL, 0, &t, &e) == EMGSS_OK);
    XT_EQ_INT(t.in_degrees, 0);
    XT_EQ_INT(t.n_rows, 5);
    emgss_io_table_free(&t);

    expect_err(DATA "no_endheader.sto", EMGSS_EPARSE, 0, 0, "no 'endheader'");
    expect_err(DATA "no_time.sto", EMGSS_EPARSE, 3, 1, "no 'time' column");
    expect_err(DATA "bad_nrows.sto", EMGSS_EPARSE, 0, 0, "nRows=3 in the header but the file has 2");
    expect_err(DATA "bad_labels.sto", EMGSS_EPARSE, 2, 0, "labels line has 3 fields but the data rows have 2");
}

static void test_interp(void)
{
    const double ts[4] = {0.0, 0.1, 0.2, 0.3};
    const double ys[8] = {10, -5, 20, -4, 30, -3, 40, -2};
    const double td[6] = {-0.05, 0.0, 0.05, 0.25, 0.3, 0.35};
    double yd[12];
    size_t first, count;
    emgss_io_err e;
    XT_REQUIRE(emgss_io_interp(ts, ys, 4, 2, td, 6, yd, &first, &count, &e) == EMGSS_OK);
    XT_EQ_INT(first, 1);
    XT_EQ_INT(count, 4);
    XT_CHECK(isnan(yd[0]) && isnan(yd[1]) && isnan(yd[10]));
    XT_CHECK(yd[2] == 10.0 && yd[3] == -5.0);
    XT_NEAR(yd[4], 15.0, 1e-12, 0);
    XT_NEAR(yd[6], 35.0, 1e-12, 0);
    XT_NEAR(yd[7], -2.5, 1e-12, 0);
    XT_CHECK(yd[8] == 40.0);
    {
        const double far[2] = {5.0, 6.0};
        double y2[4];
        XT_CHECK(emgss_io_interp(ts, ys, 4, 2, far, 2, y2, &first, &count, &e) == EMGSS_EINVAL);
        XT_CHECK(strstr(e.message, "do not overlap") != NULL);
        XT_EQ_INT(count, 0);
    }
    {
        const double bad_t[3] = {0.0, 0.2, 0.1};
        XT_CHECK(emgss_io_interp(bad_t, ys, 3, 2, td, 6, yd, &first, &count, &e) == EMGSS_EINVAL);
        XT_CHECK(strstr(e.message, "row 3") != NULL);
    }
}

static void test_align_stream(void)
{
    /* EMG envelopes at 0.05..0.25 s, angles at 0..0.3 s: interpolate the angles at EMG times. */
    emgss_io_reader emg, ang;
    emgss_io_align al;
    emgss_io_err e;
    const double *row;
    double out[3];
    int inside;
    size_t n = 0;
    XT_REQUIRE(emgss_io_reader_open(&emg, DATA "envelopes.sto", NULL, &e) == EMGSS_OK);
    XT_REQUIRE(emgss_io_reader_open(&ang, DATA "angles.mot", NULL, &e) == EMGSS_OK);
    XT_REQUIRE(emgss_io_align_init(&al, &ang, ang.time_col, &e) == EMGSS_OK);
    while (emgss_io_reader_next(&emg, &row, &e) == EMGSS_OK && row) {
        double t = row[emg.time_col];
        XT_REQUIRE(emgss_io_align_at(&al, t, out, &inside, &e) == EMGSS_OK);
        XT_CHECK(inside == 1);
        XT_NEAR(out[0], t, 0, 0);
        XT_NEAR(out[1], 10.0 + 100.0 * t, 1e-9, 0);
        XT_NEAR(out[2], -5.0 + 10.0 * t, 1e-9, 0);
        n++;
    }
    XT_EQ_INT(n, 5);
    XT_CHECK(emgss_io_align_at(&al, 0.31, out, &inside, &e) == EMGSS_OK && inside == 0 && isnan(out[1]));
    XT_CHECK(emgss_io_align_at(&al, 0.1, out, &inside, &e) == EMGSS_EINVAL); /* decreasing */
    emgss_io_align_free(&al);
    emgss_io_reader_close(&ang);
    emgss_io_reader_close(&emg);

    /* Before the first sample: outside; equal times in the source: error with the line. */
    XT_REQUIRE(emgss_io_reader_open(&ang, DATA "nonmonotonic.mot", NULL, &e) == EMGSS_OK);
    XT_REQUIRE(emgss_io_align_init(&al, &ang, 0, &e) == EMGSS_OK);
    XT_CHECK(emgss_io_align_at(&al, -1.0, out, &inside, &e) == EMGSS_OK && inside == 0);
    XT_CHECK(emgss_io_align_at(&al, 0.05, out, &inside, &e) == EMGSS_OK && inside == 1);
    XT_NEAR(out[1], 1.5, 1e-12, 0);
    XT_CHECK(emgss_io_align_at(&al, 0.2, out, &inside, &e) == EMGSS_EPARSE);
    XT_EQ_INT(e.line, 5);
    XT_CHECK(strstr(e.message, "not after the previous row") != NULL);
    emgss_io_align_free(&al);
    emgss_io_reader_close(&ang);
}

static void man_err(const char *name, emgss_status st, size_t line, size_t col, const char *sub)
{
    emgss_io_manifest m;
    emgss_io_err e;
    char msg[2048];
    emgss_status got = emgss_io_manifest_read(name, &m, &e);
    emgss_io_err_format(&e, msg, sizeof msg);
    XT_CHECK_MSG(got == st && e.line == line && e.column == col && strstr(e.message, sub),
                 "%s: got %d \"%s\", want %d at %zu:%zu \"%s\"", name, (int)got, msg, (int)st, line, col, sub);
    emgss_io_manifest_free(&m);
}

static void test_manifest(void)
{
    emgss_io_manifest m;
    emgss_io_err e;
    char msg[1024];
    emgss_status st = emgss_io_manifest_read(DATA "manifest.csv", &m, &e);
    emgss_io_err_format(&e, msg, sizeof msg);
    XT_REQUIRE(st == EMGSS_OK || (fprintf(stderr, "%s\n", msg), 0));
    XT_EQ_INT(m.n_trials, 3);
    XT_CHECK(strcmp(m.trials[0].emg_path, DATA "trials/t1.txt") == 0);
    XT_CHECK(m.trials[0].angle_path == NULL);
    XT_CHECK(m.trials[0].load_kg == 0.0 && m.trials[0].fs_hz == 1000.0);
    XT_CHECK(strcmp(m.trials[0].joint, "knee") == 0 && strcmp(m.trials[0].angle_unit, "deg") == 0);
    XT_EQ_INT(m.trials[0].line, 3);
    XT_CHECK(strcmp(m.trials[1].emg_path, DATA "trials/t 2.sto") == 0);
    XT_CHECK(strcmp(m.trials[1].angle_path, DATA "angles/t2.mot") == 0);
    XT_CHECK(m.trials[1].load_kg == 3.5 && m.trials[1].fs_hz == 0.0);
    XT_CHECK(strcmp(m.trials[1].angle_unit, "rad") == 0);
    XT_CHECK(strcmp(emgss_io_manifest_get(&m, 1, "NOTE"), "says \"hi\", ok") == 0);
    XT_CHECK(emgss_io_manifest_get(&m, 1, "nope") == NULL);
    XT_CHECK(strcmp(m.trials[2].emg_path, "/abs/t3.csv") == 0 && strcmp(m.trials[2].angle_path, "/abs/t3.mot") == 0);
    XT_CHECK(m.trials[2].joint == NULL && m.trials[2].angle_unit == NULL);
    emgss_io_manifest_free(&m);

    man_err(DATA "manifest_missing_col.csv", EMGSS_EPARSE, 1, 1, "missing: angle_file");
    man_err(DATA "manifest_bad_load.csv", EMGSS_EPARSE, 3, 8, "load_kg must be a finite number >= 0, found \"heavy\"");
    man_err(DATA "manifest_ragged.csv", EMGSS_EPARSE, 2, 10, "ragged row: 4 fields where the header (line 1) has 3");
    man_err(DATA "manifest_empty_emg.csv", EMGSS_EPARSE, 2, 1, "empty emg_file");
    man_err(DATA "manifest_bad_unit.csv", EMGSS_EPARSE, 2, 10, "angle_unit must be deg or rad");
    man_err(DATA "empty.csv", EMGSS_EPARSE, 0, 0, "empty file");
    man_err(DATA "missing_manifest.csv", EMGSS_EIO, 0, 0, "cannot open");

    {
        char *p = emgss_io_path_join("a/b", "c.txt");
        XT_CHECK(strcmp(p, "a/b/c.txt") == 0);
        free(p);
        p = emgss_io_path_join(".", "c.txt");
        XT_CHECK(strcmp(p, "c.txt") == 0);
        free(p);
        p = emgss_io_path_join("a/", "/x");
        XT_CHECK(strcmp(p, "/x") == 0);
        free(p);
    }
}

int main(void)
{
    test_sto();
    test_interp();
    test_align_stream();
    test_manifest();
    return XT_DONE();
}
