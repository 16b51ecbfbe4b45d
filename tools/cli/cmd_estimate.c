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
    cli_trial *t = NULL;
    size_t n = 0, nf = 0;
    char *files[1] = {(char *)file};
    if (cli_load_trials(files, 1, &to, &t, &n)) { free(cfg); return 1; }
    emgss_est_out *o = NULL;
    int rc = 1;
    if (t[0].fs_hz != cfg->fs_hz) { cli_error("%s is at %g Hz, the model at %g Hz", file, t[0].fs_hz, cfg->fs_hz); goto done; }
    size_t start = 0;
    if (cli_run(cfg, &t[0], &start, 1, init_measured, &o, &nf)) goto done;
    emgss_io_writer w;
    if (emgss_io_writer_open(&w, out, &err) != EMGSS_OK) { cli_print_err(&err); goto done; }
    const double r2d = 57.29577951308232;
    emgss_io_writer_puts(&w, "time_s");
    for (unsigned j = 0; j < cfg->n_joints; j++) {
        const char *jn = j < t[0].n_joints && t[0].joint_name[j] ? t[0].joint_name[j] : (j == 0 ? "knee" : "ankle");
        const char *suf[] = {"_angle_deg", "_vel_deg_s", "_angle_sd_deg", "_vel_sd_deg_s"};
        for (int s = 0; s < 4; s++) { emgss_io_writer_puts(&w, ","); emgss_io_writer_puts(&w, jn); emgss_io_writer_puts(&w, suf[s]); }
    }
    emgss_io_writer_puts(&w, ",ch_in_use,flags\n");
    char line[1024];
    for (size_t k = 0; k < nf; k++) {
        char *p = line;
        p += emgss_io_fmt_g(p, (double)(k + 1) * cfg->frame_s, 9);
        for (unsigned j = 0; j < cfg->n_joints; j++) {
            double v[4] = {(double)o[k].angle_rad[j] * r2d, (double)o[k].vel_rad_s[j] * r2d,
                           sqrt((double)o[k].angle_var[j]) * r2d, sqrt((double)o[k].vel_var[j]) * r2d};
            for (int s = 0; s < 4; s++) { *p++ = ','; p += emgss_io_fmt_g(p, v[s], 7); }
        }
        p += snprintf(p, 64, ",%lu,%u\n", (unsigned long)o[k].ch_in_use, (unsigned)o[k].flags);
        emgss_io_writer_write(&w, line, (size_t)(p - line));
    }
    if (emgss_io_writer_close(&w, &err) != EMGSS_OK) { cli_print_err(&err); goto done; }
    if (plot) {
        size_t fl = (size_t)(cfg->fs_hz * cfg->frame_s + 0.5);
        double *meas = NULL, *est = malloc((nf ? nf : 1) * cfg->n_joints * sizeof *est);
        if (!est) goto done;
        for (size_t k = 0; k < nf; k++)
            for (unsigned j = 0; j < cfg->n_joints; j++) est[k * cfg->n_joints + j] = (double)o[k].angle_rad[j] * r2d;
        if (t[0].angle_rad && t[0].n_joints == cfg->n_joints) {
            meas = malloc((nf ? nf : 1) * cfg->n_joints * sizeof *meas);
            if (meas) {
                emgss_calib_frame_angle(t[0].angle_rad, nf * fl, cfg->n_joints, fl, meas);
                for (size_t i = 0; i < nf * cfg->n_joints; i++) meas[i] *= r2d;
            }
        }
        int prc = cli_plot_svg(plot, file, cfg->frame_s, nf, cfg->n_joints, (const char *const *)t[0].joint_name, est, meas);
        free(meas);
        free(est);
        if (prc) goto done;
    }
    rc = 0;
done:
    free(o);
    free(cfg);
    cli_free_trials(t, n);
    return rc;
}
