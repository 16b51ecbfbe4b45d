/* SPDX-License-Identifier: MIT */
/* cmd_export.c: `emgss export-c MODEL -o config.h [--name VAR] [--real float|double]`. */
#include <stdlib.h>
#include <string.h>

#include "fit.h"
#include "emgss/model_file.h"

static const char help[] =
    "usage: emgss export-c MODEL -o config.h [--name VAR] [--real float|double]\n"
    "\n"
    "Writes MODEL as a C header holding `static const emgss_est_cfg VAR` (default\n"
    "emgss_model), for firmware: pass &VAR to emgss_est_init; VAR_BUF_LEN (upper case) is\n"
    "the buffer length it needs.\n"
    "  --real T   the emgss_real of the firmware build: float (-DEMGSS_REAL_FLOAT=ON, the\n"
    "             Cortex-M4F build) or double; default: this emgss's own type. Values are\n"
    "             rounded to T as that build reads the model file.\n"
    "The header refuses to compile against a build whose emgss_real differs from T, or\n"
    "whose capacities (EMGSS_UKF_MAX_N, EMGSS_UKF_MAX_M) are smaller than the model needs;\n"
    "its comment says the CMake options that fit.\n";

int cmd_export_c(int argc, char **argv)
{
    const char *model = NULL, *out = NULL, *name = "emgss_model";
    emgss_model_real real = EMGSS_MODEL_REAL_BUILD;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { fputs(help, stdout); return 0; }
        if (!strcmp(a, "-o") || !strcmp(a, "--name") || !strcmp(a, "--real")) {
            if (!val) { cli_error("%s needs a value", a); return 2; }
            if (!strcmp(a, "-o")) out = val;
            else if (!strcmp(a, "--name")) name = val;
            else if (!strcmp(val, "float")) real = EMGSS_MODEL_REAL_FLOAT;
            else if (!strcmp(val, "double")) real = EMGSS_MODEL_REAL_DOUBLE;
            else { cli_error("export-c: --real '%s': expected float or double", val); return 2; }
            i++;
        } else if (a[0] == '-' && a[1]) { cli_error("export-c: unknown option '%s'", a); return 2; }
        else if (model) { cli_error("export-c: one MODEL at a time"); return 2; }
        else model = a;
    }
    if (!model || !out) { cli_error("export-c: give MODEL -o config.h"); return 2; }
    if (cli_check_out("-o", out)) return 1;
    emgss_est_cfg *cfg = malloc(sizeof *cfg);
    emgss_io_err err;
    int rc = 1;
    if (!cfg) return 1;
    if (emgss_model_read(model, cfg, &err) != EMGSS_OK) cli_print_err(&err);
    else if (cli_model_check(model, cfg)) { /* printed */ }
    else if (emgss_model_export_c_real(out, cfg, name, real, &err) != EMGSS_OK) cli_print_err(&err);
    else rc = 0;
    free(cfg);
    return rc;
}
