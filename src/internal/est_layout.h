/* SPDX-License-Identifier: MIT */
/* est_layout.h: the estimator's buffer for a build other than this one (emgss export-c). */
#ifndef EMGSS_INTERNAL_EST_LAYOUT_H
#define EMGSS_INTERNAL_EST_LAYOUT_H

#include "emgss/estimator.h"

/* emgss_est_buf_len(cfg) in a build without the design code (EMGSS_FILTER_DESIGN 0): the WC
 * then takes cfg->wc_table and the buffer holds only its window ring. 0 as emgss_est_buf_len. */
size_t emgss__est_buf_len_no_design(const emgss_est_cfg *cfg);

#endif
