/* SPDX-License-Identifier: MIT */
/* bench_io.c: the CSV reader alone (emgss_io_reader: lines, fields, numbers) on a file, the
 * parse half of `emgss estimate`: bench_io FILE [REPS] prints rows, MB/s and ns per row
 * (median, p10, p90 over REPS reads after one warm-up read), by wall and by CPU time. */
#include "bench.h"
#include "emgss/io.h"

/* CPU seconds of this process (the machine may be shared: wall time then measures the others) */
static double cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One read of the whole file: rows read and a checksum of every value (so nothing is skipped),
 * or 1 on an error (printed). */
static int read_all(const char *path, size_t *rows, double *sum)
{
    emgss_io_reader r;
    emgss_io_err err;
    const double *row;
    emgss_status st = emgss_io_reader_open(&r, path, NULL, &err);
    *rows = 0;
    *sum = 0;
    while (st == EMGSS_OK && (st = emgss_io_reader_next(&r, &row, &err)) == EMGSS_OK && row) {
        for (size_t j = 0; j < r.n_cols; j++) *sum += row[j];
        (*rows)++;
    }
    emgss_io_reader_close(&r);
    if (st != EMGSS_OK) {
        char msg[1600];
        emgss_io_err_format(&err, msg, sizeof msg);
        fprintf(stderr, "bench_io: %s\n", msg);
        return 1;
    }
    return 0;
}

int main(int argc, char **argv)
{
    if (argc < 2) { fprintf(stderr, "usage: bench_io FILE.csv [REPS]\n"); return 2; }
    const int reps = argc > 2 ? atoi(argv[2]) : 5;
    double t[100], c[100], sum;
    (void)bench_header;
    size_t rows;
    FILE *f = fopen(argv[1], "rb");
    if (!f) { perror(argv[1]); return 1; }
    fseek(f, 0, SEEK_END);
    const double mb = (double)ftell(f) / 1e6;
    fclose(f);
    if (read_all(argv[1], &rows, &sum)) return 1; /* warm-up: the page cache */
    int n = reps < 1 ? 1 : reps > 100 ? 100 : reps;
    for (int i = 0; i < n; i++) {
        const double t0 = bench_now_ns(), c0 = cpu_s();
        if (read_all(argv[1], &rows, &sum)) return 1;
        t[i] = bench_now_ns() - t0;
        c[i] = (cpu_s() - c0) * 1e9;
    }
    qsort(t, (size_t)n, sizeof t[0], bench_cmp_d);
    qsort(c, (size_t)n, sizeof c[0], bench_cmp_d);
    const double med = bench_pct(t, (size_t)n, 0.5), nr = rows ? (double)rows : 1.0;
    const double cmed = bench_pct(c, (size_t)n, 0.5);
    printf("file,MB,rows,reps,wall_s_median,MB_per_wall_s,wall_ns_per_row_median,p10,p90,cpu_s_median,MB_per_cpu_s,"
           "cpu_ns_per_row_median,p10,p90,checksum\n");
    printf("%s,%.1f,%zu,%d,%.3f,%.0f,%.0f,%.0f,%.0f,%.3f,%.0f,%.0f,%.0f,%.0f,%.17g\n", argv[1], mb, rows, n, med * 1e-9,
           mb / (med * 1e-9), med / nr, bench_pct(t, (size_t)n, 0.1) / nr, bench_pct(t, (size_t)n, 0.9) / nr,
           cmed * 1e-9, mb / (cmed * 1e-9), cmed / nr, bench_pct(c, (size_t)n, 0.1) / nr,
           bench_pct(c, (size_t)n, 0.9) / nr, sum);
    return 0;
}
