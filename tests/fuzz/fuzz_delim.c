/* SPDX-License-Identifier: MIT */
/* fuzz_delim.c: arbitrary bytes as a delimited-text file through emgss_io_reader (auto-detected
 * and forced delimiters, a small line cap), emgss_io_load and the streaming time aligner. */
#include "emgss/io.h"
#include "fuzz_common.h"

/* a 64 KiB line cap keeps the read buffer off ASan's slow mmap path */
static const emgss_io_reader_cfg cfg64k = {EMGSS_IO_FORMAT_AUTO, EMGSS_IO_DELIM_AUTO, 65536};

/* Every row: n_cols finite values (the reader refuses nan/inf/overflow); names non-NULL. */
static void read_all(const char *path, const emgss_io_reader_cfg *cfg, int require_first)
{
    emgss_io_reader r;
    emgss_io_err e;
    memset(&r, 0, sizeof r);
    emgss_status st = emgss_io_reader_open(&r, path, cfg, &e);
    if (st == EMGSS_OK) {
        FZ_CHECK(r.n_cols >= 1);
        FZ_CHECK(r.delim == ',' || r.delim == '\t' || r.delim == ';' || r.delim == ' ');
        for (size_t c = 0; c < r.n_cols; c++) FZ_CHECK(r.names[c] != NULL);
        (void)emgss_io_reader_find(&r, r.names[r.n_cols - 1]);
        (void)emgss_io_reader_find(&r, "time");
        if (require_first) {
            size_t cols[2] = {0, r.n_cols - 1};
            FZ_CHECK(emgss_io_reader_require(&r, cols, 2) == EMGSS_OK);
            size_t badc = r.n_cols;
            FZ_CHECK(emgss_io_reader_require(&r, &badc, 1) == EMGSS_EINVAL);
        }
        const double *row;
        size_t n = 0;
        for (;;) {
            st = emgss_io_reader_next(&r, &row, &e);
            if (st != EMGSS_OK) {
                FZ_CHECK(st == EMGSS_EPARSE || st == EMGSS_EIO);
                FZ_CHECK(e.message[0] != '\0');
                /* sticky */
                FZ_CHECK(emgss_io_reader_next(&r, &row, NULL) == st);
                break;
            }
            if (!row) break;
            for (size_t c = 0; c < r.n_cols; c++) FZ_CHECK(isfinite(row[c]));
            n++;
        }
        FZ_CHECK(r.n_rows == n);
    } else {
        FZ_CHECK(st == EMGSS_EPARSE || st == EMGSS_EIO || st == EMGSS_EINVAL);
        FZ_CHECK(e.message[0] != '\0');
        char msg[64];
        (void)emgss_io_err_format(&e, msg, sizeof msg);
    }
    emgss_io_reader_close(&r);
    emgss_io_reader_close(&r); /* idempotent */
}

/* Streaming alignment over column 0 as time: values stay finite inside, NaN outside. */
static void align_all(const char *path)
{
    emgss_io_reader r;
    emgss_io_align a;
    memset(&r, 0, sizeof r);
    memset(&a, 0, sizeof a);
    if (emgss_io_reader_open(&r, path, &cfg64k, NULL) != EMGSS_OK) {
        emgss_io_reader_close(&r);
        return;
    }
    if (emgss_io_align_init(&a, &r, 0, NULL) == EMGSS_OK) {
        double *out = malloc(r.n_cols * sizeof *out);
        FZ_CHECK(out != NULL);
        for (int k = 0; k < 64; k++) {
            int inside = -1;
            double t = -1.0 + 0.37 * k;
            emgss_status st = emgss_io_align_at(&a, t, out, &inside, NULL);
            if (st != EMGSS_OK) break;
            FZ_CHECK(inside == 0 || inside == 1);
            if (inside)
                for (size_t c = 0; c < r.n_cols; c++) FZ_CHECK(isfinite(out[c]));
        }
        free(out);
    }
    emgss_io_align_free(&a);
    emgss_io_reader_close(&r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fz_write_tmp("in.csv", data, size);
    /* defaults (NULL cfg) on one input in 8: the default cap means a 1 MiB read buffer per
     * open, an mmap under ASan that costs ~10 ms; the others use a 64 KiB cap */
    read_all(path, size % 8u ? &cfg64k : NULL, 0);
    /* a forced delimiter and a smaller line cap, chosen from the size so the bytes stay the
     * file (the default cap means a 1 MiB read buffer per open: slow under ASan) */
    static const size_t caps[] = {64, 256, 4096};
    emgss_io_reader_cfg cfg = {EMGSS_IO_FORMAT_DELIMITED, (emgss_io_delim)(size % 5u), caps[(size / 5u) % 3u]};
    read_all(path, &cfg, 1);
    if (size < 65536 && size % 4u == 0) {
        emgss_io_table t;
        memset(&t, 0, sizeof t);
        if (emgss_io_load(path, &cfg64k, NULL, 0, &t, NULL) == EMGSS_OK) {
            FZ_CHECK(t.n_cols >= 1);
            for (size_t i = 0; i < t.n_rows * t.n_cols; i++) FZ_CHECK(isfinite(t.v[i]));
        }
        emgss_io_table_free(&t);
        align_all(path);
    }
    unlink(path);
    return 0;
}
