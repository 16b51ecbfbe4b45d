/* SPDX-License-Identifier: MIT */
/* cmd_calibrate.c: `emgss calibrate TRIAL... -o MODEL`. */
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/model_file.h"
#include "fit.h"
#include "trial_id.h"

static const char help_head[] =
    "usage: emgss calibrate TRIAL... [--model emgss|paper] [--irl auto|on|off] [--map MAP]\n"
    "                       [--wc-window N] [--input raw|envelope|activation] [--meas-select on|off]\n"
    "                       [trial options] -o MODEL\n"
    "\n"
    "Fits a subject's model from trials with measured angles (docs/calibration.md) and writes\n"
    "a versioned, human-readable MODEL file (docs/model-file.md). --model paper is Xi et al.\n"
    "2021 exactly; --model emgss (default) adds joint damping and fuses a ridge read-out of\n"
    "lagged log-features as an angle sensor. --map gives each EMG channel its joint(s): by\n"
    "position (0,0,1,1 or knee,knee,ankle,ankle) or by name (RF=knee,GA=knee+ankle,..; '+'\n"
    "joins two joints: a two-joint muscle); default: consecutive halves for two joints, said\n"
    "on stderr. The model stores the trials' channel and joint names. --wc-window N: WC window in samples\n"
    "(default: the frame, as the paper). --input envelope|activation: the EMG columns hold\n"
    "normalised envelopes or activations, one row per frame (e.g. OpenSim .sto files; the frame\n"
    "rate is the file's row rate), instead of raw samples. --meas-select on: R's eq. 18 block\n"
    "scaled by 1, 10 or 10^4, whichever the blocked CV of the estimator prefers, each fold with\n"
    "its own held-out eq. 18 fit (docs/calibration.md 2.9; default off).\n\n";

/* The trial's EMG column and joint names for the model file (the model's channel order). 0, or
 * 1 for a channel name too long for the file (printed). */
static int model_names(const cli_trial *t, const emgss_est_cfg *cfg, emgss_model_names *mn)
{
    memset(mn, 0, sizeof *mn);
    for (unsigned c = 0; c < cfg->n_ch; c++) {
        if (strlen(t->ch_name[c]) >= EMGSS_MODEL_NAME_MAX) {
            cli_error("%s: EMG column name '%s' is longer than %u bytes: the model file cannot store it", t->path,
                      t->ch_name[c], EMGSS_MODEL_NAME_MAX - 1u);
            return 1;
        }
        snprintf(mn->ch[c], sizeof mn->ch[c], "%s", t->ch_name[c]);
    }
    mn->n_ch = cfg->n_ch;
    for (unsigned j = 0; j < cfg->n_joints; j++)
        snprintf(mn->joint[j], sizeof mn->joint[j], "%.63s", t->joint_name[j] ? t->joint_name[j] : (j ? "ankle" : "knee"));
    mn->n_joints = cfg->n_joints;
    return 0;
}

/* Append to prov (NUL-terminated, size cap) one CLI_TRIAL_ID_TAG line per trial, so that
 * estimate can tell when it runs on a calibration trial (in-sample); the lines that do not fit
 * are counted instead. */
static void add_trial_ids(const cli_trial *t, size_t n, char *prov, size_t cap)
{
    size_t len = strlen(prov), left_out = 0;
    for (size_t i = 0; i < n; i++) {
        cli_trial_id id;
        cli_trial_id_init(&id);
        for (size_t k = 0; k < t[i].n_samples; k++) cli_trial_id_row(&id, t[i].emg + k * t[i].n_ch, t[i].n_ch);
        char line[512];
        int l = snprintf(line, sizeof line, CLI_TRIAL_ID_TAG "%016" PRIx64 ", %zu rows, %s\n", id.h, id.n_rows,
                         cli_base_name(t[i].path));
        if (l > 0 && (size_t)l < sizeof line && len + (size_t)l + 64 < cap) {
            memcpy(prov + len, line, (size_t)l + 1);
            len += (size_t)l;
        } else {
            left_out++;
        }
    }
    if (left_out) snprintf(prov + len, cap - len, "calibration trials: %zu more, not listed\n", left_out);
}

int cmd_calibrate(int argc, char **argv)
{
    cli_trial_opts to;
    memset(&to, 0, sizeof to);
    to.need_angle = 1;
    cli_model_opts mo;
    cli_model_opts_default(&mo);
    const char *out = NULL;
    char **files = calloc((size_t)argc, sizeof *files);
    size_t n_files = 0;
    if (!files) { cli_error("out of memory"); return 1; }
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        int used = 0, r;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { fputs(help_head, stdout); fputs(cli_trial_help, stdout); free(files); return 0; }
        if (!strcmp(a, "-o")) { if (!val) { cli_error("-o needs a file"); free(files); return 2; } out = val; i++; continue; }
        r = cli_parse_model_opts(argc, argv, &i, &mo);
        if (r == 2) { free(files); return 2; }
        if (r == 0) continue;
        if (cli_parse_trial_opt(a, val, &to, &used)) { free(files); return 2; }
        if (used) { i += used - 1; continue; }
        if (a[0] == '-' && a[1]) { cli_error("calibrate: unknown option '%s' (see emgss calibrate --help)", a); free(files); return 2; }
        files[n_files++] = argv[i];
    }
    if (!out || n_files == 0) { cli_error("calibrate: give TRIAL... and -o MODEL"); free(files); return 2; }
    if (cli_check_out("-o", out)) { free(files); return 1; }
    cli_trial *t = NULL;
    size_t n = 0;
    if (cli_load_trials(files, n_files, &to, &t, &n)) { free(files); return 1; }
    free(files);
    emgss_est_cfg *base = malloc(sizeof *base), *cfg = malloc(sizeof *cfg);
    emgss_model_names *names = malloc(sizeof *names);
    emgss_calib_report rep;
    int rc = 1;
    if (!base || !cfg || !names) { cli_error("out of memory"); goto done; }
    if (cli_match_pooled(t, NULL, n)) goto done;
    if (cli_base_cfg(&t[0], mo.map, mo.wc_window, mo.input, base)) goto done;
    if (cli_calibrate(t, n, base, mo.model, mo.irl, mo.meas_select, cfg, &rep)) goto done;
    char prov[16384]; /* the fit report, then the trials' ids */
    int len = snprintf(prov, sizeof prov,
                       "calibrated by emgss %s from %zu trial(s), %zu frames; model %s; IRL %s\n"
                       "fit: activation A %g, g1 = g2 = %g, delay %u frames; passive exponent s4 %g\n",
                       EMGSS_VERSION, n, rep.n_frames, mo.model == EMGSS_CALIB_PAPER ? "paper" : "emgss",
                       rep.irl_used ? "on" : "off", rep.act_shape, rep.act_g, rep.act_delay_frames, rep.s4);
    for (unsigned j = 0; j < cfg->n_joints && len > 0 && (size_t)len < sizeof prov; j++)
        len += snprintf(prov + len, sizeof prov - (size_t)len,
                        "fit: joint %u (%s): dynamics R^2 %.3f, acceleration RMSE %.3g rad/s^2; ridge CV RMSE %.2f deg\n", j,
                        t[0].joint_name[j] ? t[0].joint_name[j] : "?", rep.dyn_r2[j], rep.dyn_rmse_rad_s2[j],
                        rep.ridge_cv_rmse_rad[j] * 57.29577951308232);
    for (unsigned j = 0; j < cfg->n_joints && len > 0 && (size_t)len < sizeof prov; j++)
        if (rep.act_gain_per_kg[j] != 0.0 || cfg->s5_per_kg[j] != 0 || cfg->damping_per_kg[j] != 0)
            len += snprintf(prov + len, sizeof prov - (size_t)len,
                            "fit: joint %u load terms: activation gain %+.3g /kg, s5 %+.3g rad/s^2 /kg, damping %+.3g 1/s /kg\n",
                            j, rep.act_gain_per_kg[j], (double)cfg->s5_per_kg[j], (double)cfg->damping_per_kg[j]);
    if (rep.kread_k && len > 0 && (size_t)len < sizeof prov)
        len += snprintf(prov + len, sizeof prov - (size_t)len,
                        "fit: angle read-out: kernel, %u prototypes, spread %g sqrt(dim) (its CV RMSE above)\n",
                        rep.kread_k, rep.kread_sigma);
    for (unsigned ch = 0; ch < cfg->n_ch && len > 0 && (size_t)len < sizeof prov; ch++)
        len += snprintf(prov + len, sizeof prov - (size_t)len, "fit: channel %u (%s): eq. 18 R^2 RMS %.3f WC %.3f\n", ch,
                        t[0].ch_name[ch], rep.meas_r2[ch][0], rep.meas_r2[ch][1]);
    emgss_io_err err;
    if (model_names(&t[0], cfg, names)) goto done;
    size_t shown = (size_t)len < sizeof prov ? (size_t)len : sizeof prov - 1;
    add_trial_ids(t, n, prov, sizeof prov);
    if (emgss_model_write_names(out, cfg, names, prov, &err) != EMGSS_OK) { cli_print_err(&err); goto done; }
    fwrite(prov, 1, shown, stderr); /* the fit report, not the trials' ids */
    rc = 0;
done:
    free(names);
    free(base);
    free(cfg);
    cli_free_trials(t, n);
    return rc;
}
