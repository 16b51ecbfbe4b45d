/* SPDX-License-Identifier: MIT */
/* emgss.h: umbrella header for the emgss core library (emgss_core: libc + libm, no heap). */
#ifndef EMGSS_H
#define EMGSS_H

#include "emgss/emgss_config.h"
#include "emgss/types.h"

/* signal modules */
#include "emgss/filter.h"
#include "emgss/rms.h"
#include "emgss/wavelet.h"
#include "emgss/activation.h"
/* model modules */
#include "emgss/hill.h"
#include "emgss/dynamics.h"
#include "emgss/irl.h"
#include "emgss/ukf.h"
/* the streaming estimator */
#include "emgss/estimator.h"

/* Hosted libraries have their own headers: emgss/io.h and emgss/model_file.h (emgss_io),
 * emgss/sim.h and emgss/calib.h (emgss_offline). */

#endif
