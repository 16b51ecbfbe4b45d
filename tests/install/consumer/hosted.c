/* SPDX-License-Identifier: MIT */
/* An installed-package consumer of the hosted libraries: reads a model file (emgss_io),
 * simulates a 10 s knee session at the model's rate (emgss_offline) and runs the streaming
 * estimator (emgss_core) on it. Usage: hosted MODEL. Prints the knee RMSE; fails if the
 * model does not track the session (RMSE over 15 deg, the training-mean floor is ~25). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <emgss/emgss.h>
#include <emgss/model_file.h>
#include <emgss/sim.h>

int main(int argc, char **argv)
{
    static emgss_est_cfg cfg;
    static emgss_est est;
    emgss_io_err err;
    emgss_io_err_clear(&err);
    if (argc != 2 || emgss_model_read(argv[1], &cfg, &err) != EMGSS_OK) {
        char msg[512];
        emgss_io_err_format(&err, msg, sizeof msg);
        fprintf(stderr, "hosted: %s\n", argc == 2 ? msg : "usage: hosted MODEL");
        return 1;
    }
    emgss_sim_cfg sc;
    emgss_sim_cfg_default(&sc, EMGSS_SIM_KNEE);
    sc.fs_hz = cfg.fs_hz;
    sc.frame_s = cfg.frame_s;
    emgss_sim_layout lay;
    if (emgss_sim_layout_of(&sc, &lay) != EMGSS_OK || lay.n_ch != cfg.n_ch) return 1;
    size_t buf_len = emgss_est_buf_len(&cfg), n = lay.n_samples * lay.n_ch;
    double *emg = malloc(n * sizeof *emg), *ang = malloc(lay.n_samples * sizeof *ang);
    emgss_real *raw = malloc(n * sizeof *raw), *buf = malloc((buf_len + 1) * sizeof *buf);
    emgss_est_out *out = malloc(lay.n_frames * sizeof *out);
    if (!emg || !ang || !raw || !buf || !out) return 1;
    const emgss_sim_out so = { .emg_mv = emg, .angle_rad = ang };
    if (emgss_sim_run(&sc, &so) != EMGSS_OK) return 1;
    for (size_t i = 0; i < n; i++) raw[i] = (emgss_real)emg[i];
    if (emgss_est_init(&est, &cfg, buf, buf_len) != EMGSS_OK) return 1;
    size_t rows = emgss_est_process(&est, raw, lay.n_samples, out, lay.n_frames);
    double se = 0.0;
    for (size_t r = 0; r < rows; r++) {
        double e = (double)out[r].angle_rad[0] - ang[(out[r].frame + 1) * lay.frame_len - 1];
        se += e * e;
    }
    double rmse_deg = rows ? sqrt(se / (double)rows) * 180.0 / 3.14159265358979 : INFINITY;
    printf("hosted: %zu frames, knee RMSE %.2f deg\n", rows, rmse_deg);
    free(emg); free(ang); free(raw); free(buf); free(out);
    return rows == lay.n_frames && rmse_deg < 15.0 ? 0 : 1;
}
