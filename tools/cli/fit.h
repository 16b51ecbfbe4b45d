/* SPDX-License-Identifier: MIT */
/* fit.h: calibration and estimation over loaded trials (CLI internal). */
#ifndef EMGSS_CLI_FIT_H
#define EMGSS_CLI_FIT_H

#include "cli.h"
#include "emgss/calib.h"

/** The base configuration of a set of trials: preprocessing defaults, channel-to-joint map
 *  (`map`: joint index per channel, "0,0,1,1"; NULL = consecutive halves), the input kind
 *  (RAW samples, or ENVELOPE / ACTIVATION rows at the frame rate, which is then the trial's
 *  row rate). 0 or 1 (error). */
int cli_base_cfg(const cli_trial *t, const char *map, unsigned wc_window, emgss_est_input input, emgss_est_cfg *base);
/** A trial's EMG as emgss_real (malloc'd). */
emgss_real *cli_emg_real(const cli_trial *t);
/** Calibrate on the trials (use: per-trial frame masks or NULL). 0 or 1 (error printed). */
int cli_calibrate(const cli_trial *t, size_t n, const emgss_est_cfg *base, emgss_calib_model model, int irl,
                  uint8_t *const *use, emgss_est_cfg *out, emgss_calib_report *rep);
/** As cli_calibrate with the ridge sensor's lags and lag step given (0: the defaults). */
int cli_calibrate_ridge(const cli_trial *t, size_t n, const emgss_est_cfg *base, emgss_calib_model model, int irl,
                        unsigned ridge_lags, unsigned ridge_step, uint8_t *const *use, emgss_est_cfg *out,
                        emgss_calib_report *rep);
/** As cli_calibrate with every calibration option given. */
int cli_calibrate_opts(const cli_trial *t, size_t n, const emgss_est_cfg *base, const emgss_calib_opts *opt,
                       uint8_t *const *use, emgss_est_cfg *out, emgss_calib_report *rep);
/** Run the estimator over a whole trial, causally; at each frame index in starts[] the state
 *  restarts from the prior (or the measured angle when init_measured). *out is malloc'd. */
int cli_run(const emgss_est_cfg *cfg, const cli_trial *t, const size_t *starts, size_t n_starts, int init_measured,
            emgss_est_out **out, size_t *n_frames);

#endif
