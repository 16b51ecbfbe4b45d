/* SPDX-License-Identifier: MIT */
/* fuzz_sto.c: arbitrary bytes as an OpenSim .sto/.mot file through emgss_io_reader (format by
 * extension and forced), its header keys, and the time aligner on its time column. */
#define FZ_GEN_HEADER "emg\nversion=1\nnColumns=2\ninDegrees=yes\nendheader\ntime\tx\n"
#include "emgss/io.h"
#include "fuzz_common.h"

/* a 64 KiB line cap keeps the read buffer off ASan's slow mmap path */
static const emgss_io_reader_cfg cfg64k = {EMGSS_IO_FORMAT_AUTO, EMGSS_IO_DELIM_AUTO, 65536};

static void read_sto(const char *path, const emgss_io_reader_cfg *cfg)
{
    emgss_io_reader r;
    emgss_io_err e;
    memset(&r, 0, sizeof r);
    emgss_status st = emgss_io_reader_open(&r, path, cfg, &e);
    if (st == EMGSS_OK) {
        FZ_CHECK(r.n_cols >= 1);
        FZ_CHECK(r.in_degrees >= -1 && r.in_degrees <= 1);
        if (r.format == EMGSS_IO_FORMAT_STO) {
            FZ_CHECK(r.time_col < r.n_cols);
            FZ_CHECK(r.sto_n_cols < 0 || (size_t)r.sto_n_cols == r.n_cols);
        }
        const double *row;
        size_t n = 0;
        while ((st = emgss_io_reader_next(&r, &row, &e)) == EMGSS_OK && row) {
            for (size_t c = 0; c < r.n_cols; c++) FZ_CHECK(isfinite(row[c]));
            n++;
        }
        if (st == EMGSS_OK && r.format == EMGSS_IO_FORMAT_STO && r.sto_n_rows >= 0)
            FZ_CHECK((size_t)r.sto_n_rows == n); /* checked at the end */
        if (st != EMGSS_OK) FZ_CHECK(e.message[0] != '\0');
    } else {
        FZ_CHECK(e.message[0] != '\0');
    }
    emgss_io_reader_close(&r);
}

static void align_sto(const char *path)
{
    emgss_io_reader r;
    emgss_io_align a;
    memset(&r, 0, sizeof r);
    memset(&a, 0, sizeof a);
    if (emgss_io_reader_open(&r, path, &cfg64k, NULL) == EMGSS_OK && r.time_col < r.n_cols &&
        emgss_io_align_init(&a, &r, r.time_col, NULL) == EMGSS_OK) {
        double *out = malloc(r.n_cols * sizeof *out);
        FZ_CHECK(out != NULL);
        double t = -0.5;
        for (int k = 0; k < 64; k++, t += 0.05 * (k % 7)) {
            int inside;
            if (emgss_io_align_at(&a, t, out, &inside, NULL) != EMGSS_OK) break;
            if (inside) {
                FZ_CHECK(out[r.time_col] == t);
                for (size_t c = 0; c < r.n_cols; c++) FZ_CHECK(isfinite(out[c]));
            }
        }
        /* decreasing time is refused */
        int inside;
        if (t > 0) FZ_CHECK(emgss_io_align_at(&a, -1e9, out, &inside, NULL) != EMGSS_OK);
        free(out);
    }
    emgss_io_align_free(&a);
    emgss_io_reader_close(&r);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fz_write_tmp("in.sto", data, size);
    /* AUTO: by the extension; NULL cfg (1 MiB buffer, slow under ASan) on one input in 8 */
    read_sto(path, size % 8u ? &cfg64k : NULL);
    static const size_t caps[] = {128, 512, 4096};
    emgss_io_reader_cfg cfg = {EMGSS_IO_FORMAT_STO, (emgss_io_delim)(size % 5u), caps[(size / 5u) % 3u]};
    read_sto(path, &cfg);
    if (size < 65536 && size % 3u == 0) align_sto(path);
    unlink(path);
    return 0;
}
