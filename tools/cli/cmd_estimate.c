/* SPDX-License-Identifier: MIT */
/* cmd_estimate.c: `emgss estimate --model MODEL TRIAL -o OUT.csv [--plot OUT.svg]`. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/model_file.h"
#include "fit.h"
#include "plot.h"

static const char help_head[] =
    "usage: emgss estimate --model MODEL TRIAL [trial options] [--init prior|measured]\n"
    "                      -o OUT.csv [--plot OUT.svg]\n"
    "\n"
    "Runs TRIAL through the streaming estimator exactly as firmware would (causal, frame by\n"
    "frame) and writes per frame: time_s, then per joint <j>_angle_deg, <j>_vel_deg_s,\n"
    "<j>_angle_sd_deg, <j>_vel_sd_deg_s, then ch_in_use (bit mask) and flags (see\n"
    "docs/estimator.md). --plot draws the estimate (and the measured angle, when the trial\n"
    "has one) as SVG.\n\n";

int cmd_estimate(int argc, char **argv)
{
    cli_trial_opts to;
    memset(&to, 0, sizeof to);
    const char *model = NULL, *out = NULL, *plot = NULL, *file = NULL;
    int init_measured = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        int used = 0;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { fputs(help_head, stdout); fputs(cli_trial_help, stdout); return 0; }
        if (!strcmp(a, "-o") || !strcmp(a, "--model") || !strcmp(a, "--plot") || !strcmp(a, "--init")) {
            if (!val) { cli_error("%s needs a value", a); return 2; }
            if (!strcmp(a, "-o")) out = val;
            else if (!strcmp(a, "--model")) model = val;
            else if (!strcmp(a, "--plot")) plot = val;
            else if (!strcmp(val, "measured")) init_measured = 1;
            else if (!strcmp(val, "prior")) init_measured = 0;
            else { cli_error("--init: '%s' is not prior or measured", val); return 2; }
            i++;
            continue;
        }
        if (cli_parse_trial_opt(a, val, &to, &used)) return 2;
        if (used) { i += used - 1; continue; }
        if (a[0] == '-' && a[1]) { cli_error("estimate: unknown option '%s' (see emgss estimate --help)", a); return 2; }
        if (file) { cli_error("estimate: one TRIAL at a time ('%s' and '%s')", file, a); return 2; }
        file = a;
    }
    if (!model || !file || !out) { cli_error("estimate: give --model MODEL TRIAL -o OUT.csv"); return 2; }
    emgss_est_cfg *cfg = malloc(sizeof *cfg);
    emgss_io_err err;
    if (!cfg) return 1;
    if (emgss_model_read(model, cfg, &err) != EMGSS_OK) { cli_print_err(&err); free(cfg); return 1; }
    if (!(to.fs_hz > 0)) to.fs_hz = cfg->fs_hz;
    if (to.has_load) cfg->load_kg = to.load_kg;
    int rc = 1;
    emgss_io_writer w;
    int w_open = 0;
    const double r2d = 57.29577951308232;
    const unsigned nj = cfg->n_joints, nch = cfg->n_ch;
    const size_t fl = (size_t)(cfg->fs_hz * cfg->frame_s + 0.5);
    enum { BLOCK_FRAMES = 100 };
    emgss_est *est = malloc(sizeof *est);
    size_t bl = emgss_est_buf_len(cfg);
    emgss_real *buf = malloc((bl ? bl : 1) * sizeof *buf);
    emgss_real *blk = malloc(BLOCK_FRAMES * fl * nch * sizeof *blk);
    double *ang_blk = malloc(BLOCK_FRAMES * fl * CLI_MAX_JOINTS * sizeof *ang_blk);
    emgss_est_out *o = malloc(BLOCK_FRAMES * sizeof *o);
    double *plot_est = NULL, *plot_meas = NULL, *plot_sd = NULL;
    size_t plot_cap = 0, nf = 0;
    cli_trial *t = NULL;
    size_t nt = 0;
    cli_stream st;
    int streaming = !to.angles_file && !cli_is_manifest(file);
    memset(&st, 0, sizeof st);
    if (!est || !buf || !blk || !ang_blk || !o) { cli_error("out of memory"); goto done; }
    if (emgss_est_init(est, cfg, buf, bl) != EMGSS_OK) { cli_error("%s: model rejected by the estimator", model); goto done; }
    /* Rows stream from the file in blocks of 1 s: memory does not grow with the file (only
     * --plot keeps one value per frame). --angles and manifests load the trial first. */
    size_t n_ang = 0;
    const char *const *jnames;
    if (streaming) {
        if (cli_stream_open(file, &to, &st)) goto done;
        if (st.n_emg != nch) { cli_error("%s has %zu EMG channels, the model %u", file, st.n_emg, nch); goto done; }
        n_ang = st.n_ang;
        jnames = (const char *const *)st.joint_name;
    } else {
        char *files[1] = {(char *)file};
        if (cli_load_trials(files, 1, &to, &t, &nt)) goto done;
        if (t[0].n_ch != nch || t[0].fs_hz != cfg->fs_hz) {
            cli_error("%s: %u channels at %g Hz, the model wants %u at %g Hz", file, t[0].n_ch, t[0].fs_hz, nch, cfg->fs_hz);
            goto done;
        }
        n_ang = t[0].angle_rad ? t[0].n_joints : 0;
        jnames = (const char *const *)t[0].joint_name;
    }
    if (emgss_io_writer_open(&w, out, &err) != EMGSS_OK) { cli_print_err(&err); goto done; }
    w_open = 1;
    emgss_io_writer_puts(&w, "time_s");
    for (unsigned j = 0; j < nj; j++) {
        const char *jn = j < n_ang && jnames[j] ? jnames[j] : (j == 0 ? "knee" : "ankle");
        const char *suf[] = {"_angle_deg", "_vel_deg_s", "_angle_sd_deg", "_vel_sd_deg_s"};
        for (int sfx = 0; sfx < 4; sfx++) { emgss_io_writer_puts(&w, ","); emgss_io_writer_puts(&w, jn); emgss_io_writer_puts(&w, suf[sfx]); }
    }
    emgss_io_writer_puts(&w, ",ch_in_use,flags\n");
    size_t row_total = 0;
    cli_progress_t prog;
    cli_progress_start(&prog);
    for (int first = 1;; first = 0) {
        /* fill one block of whole frames */
        size_t rows = 0;
        double e[EMGSS_EST_MAX_CH], a[CLI_MAX_JOINTS];
        while (rows < BLOCK_FRAMES * fl) {
            int got;
            if (streaming) {
                got = cli_stream_next(&st, e, a);
                if (got < 0) goto done;
            } else {
                got = row_total + rows < t[0].n_samples;
                if (got) {
                    size_t r = row_total + rows;
                    for (unsigned c = 0; c < nch; c++) e[c] = t[0].emg[r * nch + c];
                    for (size_t j = 0; j < n_ang; j++) a[j] = t[0].angle_rad[r * n_ang + j];
                }
            }
            if (!got) break;
            for (unsigned c = 0; c < nch; c++) blk[rows * nch + c] = (emgss_real)e[c];
            for (size_t j = 0; j < n_ang; j++) ang_blk[rows * CLI_MAX_JOINTS + j] = a[j];
            rows++;
        }
        row_total += rows;
        if (first && init_measured && n_ang && rows >= fl) {
            /* start from the measured angle of the first frame (the paper's protocol) */
            emgss_real x[EMGSS_UKF_MAX_N];
            memcpy(x, cfg->x0, sizeof x);
            for (unsigned j = 0; j < nj && j < n_ang; j++) {
                double m = 0;
                for (size_t i = 0; i < fl; i++) m += ang_blk[i * CLI_MAX_JOINTS + j];
                x[3 * j + 2] = (emgss_real)(m / (double)fl);
            }
            (void)emgss_est_set_state(est, x, NULL);
        }
        size_t got = emgss_est_process(est, blk, rows, o, BLOCK_FRAMES);
        char line[1024];
        for (size_t k = 0; k < got; k++) {
            char *p = line;
            p += emgss_io_fmt_g(p, (double)(nf + k + 1) * cfg->frame_s, 9);
            for (unsigned j = 0; j < nj; j++) {
                double v[4] = {(double)o[k].angle_rad[j] * r2d, (double)o[k].vel_rad_s[j] * r2d,
                               sqrt((double)o[k].angle_var[j]) * r2d, sqrt((double)o[k].vel_var[j]) * r2d};
                for (int sfx = 0; sfx < 4; sfx++) { *p++ = ','; p += emgss_io_fmt_g(p, v[sfx], 7); }
            }
            p += snprintf(p, 64, ",%lu,%u\n", (unsigned long)o[k].ch_in_use, (unsigned)o[k].flags);
            emgss_io_writer_write(&w, line, (size_t)(p - line));
        }
        if (plot && got) {
            if (nf + got > plot_cap) {
                plot_cap = 2 * (nf + got) + 1024;
                double *pe = realloc(plot_est, plot_cap * nj * sizeof *pe);
                if (pe) plot_est = pe;
                double *pm = realloc(plot_meas, plot_cap * nj * sizeof *pm);
                if (pm) plot_meas = pm;
                double *ps = realloc(plot_sd, plot_cap * nj * sizeof *ps);
                if (ps) plot_sd = ps;
                if (!pe || !pm || !ps) { cli_error("out of memory"); goto done; }
            }
            for (size_t k = 0; k < got; k++)
                for (unsigned j = 0; j < nj; j++) {
                    plot_est[(nf + k) * nj + j] = (double)o[k].angle_rad[j] * r2d;
                    plot_sd[(nf + k) * nj + j] = sqrt((double)o[k].angle_var[j]) * r2d;
                    double m = 0;
                    for (size_t i = 0; i < fl && j < n_ang; i++) m += ang_blk[(k * fl + i) * CLI_MAX_JOINTS + j];
                    plot_meas[(nf + k) * nj + j] = j < n_ang ? m / (double)fl * r2d : CLI_NAN;
                }
        }
        nf += got;
        cli_progress(&prog, "estimate", nf, (double)nf * cfg->frame_s);
        if (rows < BLOCK_FRAMES * fl) break;
    }
    cli_progress_end(&prog);
    if (emgss_io_writer_close(&w, &err) != EMGSS_OK) { w_open = 0; cli_print_err(&err); goto done; }
    w_open = 0;
    if (plot && cli_plot_svg(plot, file, cfg->frame_s, nf, nj, jnames, plot_est, plot_sd,
                             n_ang == nj ? plot_meas : NULL)) goto done;
    rc = 0;
done:
    if (w_open) emgss_io_writer_abort(&w);
    if (streaming) cli_stream_close(&st);
    cli_free_trials(t, nt);
    free(plot_est);
    free(plot_meas);
    free(plot_sd);
    free(o);
    free(ang_blk);
    free(blk);
    free(buf);
    free(est);
    free(cfg);
    return rc;
}
