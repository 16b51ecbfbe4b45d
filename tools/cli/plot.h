/* SPDX-License-Identifier: MIT */
/* plot.h: an SVG figure of estimated (and measured) joint angles, one panel per joint. */
#ifndef EMGSS_CLI_PLOT_H
#define EMGSS_CLI_PLOT_H

#include <stddef.h>

/** What one figure shows. Arrays are [n * n_joints], frame-major, in degrees; NaN = no value
 *  (the line is broken there). */
typedef struct cli_plot {
    const char *path;               /**< the trial's file: its base name is the title */
    const char *subtitle;           /**< one line under the title (model, in-sample note); NULL: none */
    double frame_s;                 /**< s per frame; frame k ends at (k + 1) frame_s */
    size_t n;                       /**< frames */
    unsigned n_joints;              /**< panels, 1..CLI_MAX_JOINTS */
    const char *const *joint_names; /**< [n_joints] panel names (NULL or a NULL entry: "joint") */
    const double *est;              /**< the estimate (required) */
    const double *est_sd;           /**< its SD: a +-2 SD band (NULL: none) */
    const double *meas;             /**< the measured angle (NULL: none, no scores shown) */
    size_t skip_start;              /**< the first frames, not scored: shaded and labelled */
    const double *rmse_deg, *cc;    /**< [n_joints] scores printed in each panel's corner (NULL: none) */
} cli_plot;

/** Write p as an SVG file, atomically (temporary + rename; path "-" is stdout). The y-range of
 *  each panel covers the estimate, its +-2 SD band and the measured angle over the scored
 *  frames, rounded out to round tick values (what lies beyond, in the unscored start, is
 *  clipped). @return 0, or 1 with the error printed. */
int cli_plot_svg(const char *path, const cli_plot *p);

#endif
