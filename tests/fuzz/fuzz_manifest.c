/* SPDX-License-Identifier: MIT */
/* fuzz_manifest.c: arbitrary bytes as a trial manifest through emgss_io_manifest_read. */
#define FZ_GEN_HEADER "emg_file,angle_file,load_kg\n"
#include "emgss/io.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fz_write_tmp("manifest.csv", data, size);
    emgss_io_manifest m;
    emgss_io_err e;
    memset(&m, 0, sizeof m);
    emgss_status st = emgss_io_manifest_read(path, &m, &e);
    if (st == EMGSS_OK) {
        FZ_CHECK(m.n_trials >= 1 && m.n_cols >= 3 && m.dir != NULL);
        for (size_t i = 0; i < m.n_trials; i++) {
            const emgss_io_trial *t = &m.trials[i];
            FZ_CHECK(t->emg_path != NULL && t->emg_path[0] != '\0');
            FZ_CHECK(isfinite(t->load_kg) && t->load_kg >= 0);
            FZ_CHECK(t->fs_hz == 0 || (isfinite(t->fs_hz) && t->fs_hz > 0));
            FZ_CHECK(!t->angle_unit || !strcmp(t->angle_unit, "deg") || !strcmp(t->angle_unit, "rad"));
            FZ_CHECK(t->line >= 1);
            for (size_t c = 0; c < m.n_cols; c++) {
                FZ_CHECK(t->fields[c] != NULL);
                FZ_CHECK(emgss_io_manifest_get(&m, i, m.names[c]) != NULL);
            }
            FZ_CHECK(emgss_io_manifest_get(&m, i, "emg_file") != NULL);
        }
    } else {
        FZ_CHECK(st == EMGSS_EPARSE || st == EMGSS_EIO);
        FZ_CHECK(e.message[0] != '\0');
    }
    emgss_io_manifest_free(&m);
    unlink(path);
    return 0;
}
