/* SPDX-License-Identifier: MIT */
/* emgss.h: umbrella header for the emgss core library. */
#ifndef EMGSS_H
#define EMGSS_H

#include "emgss/emgss_config.h"
#include "emgss/types.h"

#endif
