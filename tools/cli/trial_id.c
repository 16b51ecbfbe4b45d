/* SPDX-License-Identifier: MIT */
/* trial_id.c: FNV-1a fingerprint of a trial's EMG samples, and its look-up in a model file. */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "trial_id.h"

void cli_trial_id_init(cli_trial_id *id)
{
    id->h = 0xcbf29ce484222325u; /* FNV-1a 64 offset basis */
    id->n_rows = 0;
}

void cli_trial_id_row(cli_trial_id *id, const double *emg, unsigned n_ch)
{
    for (unsigned c = 0; c < n_ch; c++) {
        double v = emg[c] == 0 ? 0.0 : emg[c]; /* -0 and 0 alike */
        unsigned char b[sizeof v];
        memcpy(b, &v, sizeof v);
        for (size_t i = 0; i < sizeof b; i++) id->h = (id->h ^ b[i]) * 0x100000001b3u; /* FNV prime */
    }
    id->n_rows++;
}

int cli_trial_id_find(const char *path, const cli_trial_id *id, size_t *n_ids, char *match, size_t match_len)
{
    FILE *f = fopen(path, "r");
    char line[4096];
    int found = 0;
    *n_ids = 0;
    if (!f) return 0;
    while (fgets(line, sizeof line, f)) {
        const char *p = line;
        if (*p++ != '#') continue;
        while (*p == ' ') p++;
        if (strncmp(p, CLI_TRIAL_ID_TAG, strlen(CLI_TRIAL_ID_TAG)) != 0) continue;
        uint64_t h;
        size_t rows;
        int used = 0;
        if (sscanf(p + strlen(CLI_TRIAL_ID_TAG), "%" SCNx64 ", %zu rows, %n", &h, &rows, &used) != 2 || !used) continue;
        (*n_ids)++;
        if (found || h != id->h || rows != id->n_rows) continue;
        found = 1;
        snprintf(match, match_len, "%s", p + strlen(CLI_TRIAL_ID_TAG) + used);
        match[strcspn(match, "\r\n")] = '\0';
    }
    fclose(f);
    return found;
}
