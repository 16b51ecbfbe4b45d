/* SPDX-License-Identifier: MIT */
/* bench_calib.c: wall time of emgss_calib_run on a 10 s, 8-channel, 2-joint trial at 2 kHz
 * (issue 6 target: < 0.5 s), both calibration models. Rows: module,case,ms_median,ms_p10,ms_p90. */
#include "bench.h"

int main(int argc, char **argv)
{
    bench_opts o = bench_parse(argc, argv);
    int reps = o.reps > 7 ? 7 : o.reps;
    static bench_session s;
    bench_session_make(&s, EMGSS_SIM_BOTH, 2000.0, 1, 10.0);
    printf("module,case,ms_median,ms_p10,ms_p90,status\n");
    const struct { const char *name; emgss_calib_model model; } cases[] = {
        {"8ch_2j_2khz_10s_paper", EMGSS_CALIB_PAPER}, {"8ch_2j_2khz_10s_emgss", EMGSS_CALIB_EMGSS}};
    for (size_t i = 0; i < 2; i++) {
        static emgss_est_cfg out;
        double ms[16];
        emgss_status st = EMGSS_OK;
        for (int r = 0; r < reps; r++) {
            double t0 = bench_now_ns();
            st = bench_calibrate(&s, cases[i].model, &out);
            ms[r] = (bench_now_ns() - t0) / 1e6;
        }
        qsort(ms, (size_t)reps, sizeof ms[0], bench_cmp_d);
        printf("calib,%s,%.1f,%.1f,%.1f,%s\n", cases[i].name, bench_pct(ms, (size_t)reps, 0.5),
               bench_pct(ms, (size_t)reps, 0.1), bench_pct(ms, (size_t)reps, 0.9), emgss_status_str(st));
    }
    bench_session_free(&s);
    return 0;
}
