/* SPDX-License-Identifier: MIT */
/* plot.h: a small SVG line plot of estimated (and measured) joint angles. */
#ifndef EMGSS_CLI_PLOT_H
#define EMGSS_CLI_PLOT_H

#include <stddef.h>

/** est, est_sd, meas: [n * n_joints] degrees (est_sd and meas may be NULL): the estimate with
 *  its +-2 sigma band and the measured angle, one panel per joint. Written atomically. 0 or 1. */
int cli_plot_svg(const char *path, const char *title, double frame_s, size_t n, unsigned n_joints,
                 const char *const *joint_names, const double *est, const double *est_sd, const double *meas);

#endif
