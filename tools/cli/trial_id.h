/* SPDX-License-Identifier: MIT */
/* trial_id.h: a trial's fingerprint (its EMG samples), recorded by calibrate, checked by estimate. */
#ifndef EMGSS_CLI_TRIAL_ID_H
#define EMGSS_CLI_TRIAL_ID_H

#include <stddef.h>
#include <stdint.h>

/** FNV-1a (64 bit) over the bit patterns of a trial's EMG samples, row by row, and the rows
 *  counted: the same samples read from any file name or format give the same id; a part, a
 *  resampled or re-scaled copy does not. Not a cryptographic hash. */
typedef struct cli_trial_id {
    uint64_t h;
    size_t n_rows;
} cli_trial_id;

void cli_trial_id_init(cli_trial_id *id);
/** Add one row of n_ch EMG samples. */
void cli_trial_id_row(cli_trial_id *id, const double *emg, unsigned n_ch);

/** The provenance line calibrate writes into the model for one trial (no newline):
 *  "calibration trial: emg-fnv1a64 0123456789abcdef, N rows, NAME". */
#define CLI_TRIAL_ID_TAG "calibration trial: emg-fnv1a64 "

/** Scan the model file at path for CLI_TRIAL_ID_TAG comment lines. *n_ids gets their number;
 *  when one has id's hash and rows, its NAME is copied to match (size match_len, NUL-ended)
 *  and 1 is returned; 0 when none matches (or the file cannot be read: *n_ids 0). */
int cli_trial_id_find(const char *path, const cli_trial_id *id, size_t *n_ids, char *match, size_t match_len);

#endif
