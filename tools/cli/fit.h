/* SPDX-License-Identifier: MIT */
/* fit.h: model options, base configuration and calibration over loaded trials (CLI internal). */
#ifndef EMGSS_CLI_FIT_H
#define EMGSS_CLI_FIT_H

#include "cli.h"
#include "emgss/calib.h"

/** The model options shared by calibrate and evaluate. */
typedef struct cli_model_opts {
    emgss_calib_model model;  /**< --model emgss|paper (evaluate parses and ignores it) */
    int irl;                  /**< --irl auto|on|off: -1, 1, 0 */
    const char *map;          /**< --map J,J,..: joint index per channel (NULL: halves) */
    unsigned wc_window;       /**< --wc-window N: samples (0: the frame) */
    emgss_est_input input;    /**< --input raw|envelope|activation */
    int meas_select;          /**< --meas-select on|off: emgss_calib_opts.meas_select (off) */
} cli_model_opts;

/** Defaults: model emgss, IRL auto, no map, WC window 0, raw input. */
void cli_model_opts_default(cli_model_opts *o);
/** Parse the model option at argv[*i] (advancing *i past its value): 0 parsed, -1 not a model
 *  option, 2 a bad value (printed). */
int cli_parse_model_opts(int argc, char **argv, int *i, cli_model_opts *o);

/** The base configuration of a set of trials: preprocessing defaults, channel-to-joint map
 *  (`map`: joint index per channel, "0,0,1,1"; NULL = consecutive halves), the input kind
 *  (RAW samples, or ENVELOPE / ACTIVATION rows at the frame rate, which is then the trial's
 *  row rate). The estimator must accept it (its frame-length rule: a whole number of samples
 *  per frame). 0 or 1 (error printed). */
/** 0 if the estimator accepts cfg (emgss_est_cfg_check); else prints "MODEL: rejected by the
 *  estimator: FIELD[i][j]: what" and returns 1. */
int cli_model_check(const char *model, const emgss_est_cfg *cfg);

/** The rate of a model's input rows in Hz: fs_hz for RAW input, 1 / frame_s otherwise (a row
 *  per frame; the model's fs_hz is then ignored). */
double cli_model_row_hz(const emgss_est_cfg *cfg);

/** The trial's load into cfg->load_kg when it states one (from != NULL: "its header", "the
 *  manifest", ...); when it states none and the model depends on the load (IRL normalisation
 *  or load terms), a warning on stderr that 0 kg is assumed (cfg->load_kg = 0). */
void cli_model_load(const char *file, const char *model, emgss_est_cfg *cfg, double kg, const char *from);

int cli_base_cfg(const cli_trial *t, const char *map, unsigned wc_window, emgss_est_input input, emgss_est_cfg *base);
/** A trial's EMG as emgss_real (malloc'd; NULL when out of memory). */
emgss_real *cli_emg_real(const cli_trial *t);
/** Calibrate on every frame of the trials. 0 or 1 (error printed). */
int cli_calibrate(const cli_trial *t, size_t n, const emgss_est_cfg *base, emgss_calib_model model, int irl, int meas_select,
                  emgss_est_cfg *out, emgss_calib_report *rep);

#endif
