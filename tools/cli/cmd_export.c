/* SPDX-License-Identifier: MIT */
/* cmd_export.c: `emgss export-c MODEL -o config.h [--name VAR] [--real float|double] [--channels A,B,..]`. */
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fit.h"
#include "emgss/model_file.h"

static const char help[] =
    "usage: emgss export-c MODEL -o config.h [--name VAR] [--real float|double]\n"
    "                      [--channels A,B,..]\n"
    "\n"
    "Writes MODEL as a C header holding `static const emgss_est_cfg VAR` (default\n"
    "emgss_model), for firmware: pass &VAR to emgss_est_init; VAR_BUF_LEN (upper case) is\n"
    "the buffer length it needs.\n"
    "  --real T   the emgss_real of the firmware build: float (-DEMGSS_REAL_FLOAT=ON, the\n"
    "             Cortex-M4F build) or double; default: this emgss's own type. Values are\n"
    "             rounded to T as that build reads the model file.\n"
    "The header refuses to compile against a build whose emgss_real differs from T, or\n"
    "whose capacities (EMGSS_UKF_MAX_N, EMGSS_UKF_MAX_M) are smaller than the model needs;\n"
    "its comment says the CMake options that fit. When MODEL stores its channel names, the\n"
    "header defines VAR_CHANNEL_NAMES (and VAR_JOINT_NAMES) in the model's order;\n"
    "  --channels A,B,..  checks that this is the firmware's input order (an error otherwise).\n";

/* --channels A,B,..: the firmware's input channel order, which must be the model's (by name). */
static int check_channels(const char *model, const char *channels, const emgss_model_names *names)
{
    if (names->n_ch == 0) {
        cli_error("export-c --channels: %s stores no channel names (calibrated by an older emgss): recalibrate it", model);
        return 1;
    }
    char list[1024] = "";
    size_t ll = 0;
    for (unsigned i = 0; i < names->n_ch && ll < sizeof list; i++)
        ll += (size_t)snprintf(list + ll, sizeof list - ll, "%s%s", i ? "," : "", names->ch[i]);
    if (strcasecmp(list, channels) != 0) {
        cli_error("export-c --channels: '%s' is not the model's channel order '%s' (%s): the firmware must feed "
                  "the channels in the model's order", channels, list, model);
        return 1;
    }
    return 0;
}

int cmd_export_c(int argc, char **argv)
{
    const char *model = NULL, *out = NULL, *name = "emgss_model", *channels = NULL;
    emgss_model_real real = EMGSS_MODEL_REAL_BUILD;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { fputs(help, stdout); return 0; }
        if (!strcmp(a, "-o") || !strcmp(a, "--name") || !strcmp(a, "--real") || !strcmp(a, "--channels")) {
            if (!val) { cli_error("%s needs a value", a); return 2; }
            if (!strcmp(a, "-o")) out = val;
            else if (!strcmp(a, "--name")) name = val;
            else if (!strcmp(a, "--channels")) channels = val;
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
    emgss_model_names *names = malloc(sizeof *names);
    emgss_io_err err;
    int rc = 1;
    if (!cfg || !names) { cli_error("out of memory"); free(cfg); free(names); return 1; }
    if (emgss_model_read_names(model, cfg, names, &err) != EMGSS_OK) cli_print_err(&err);
    else if (cli_model_check(model, cfg)) { /* printed */ }
    else if (channels && check_channels(model, channels, names)) { /* printed */ }
    else if (emgss_model_export_c_names(out, cfg, names, name, real, &err) != EMGSS_OK) cli_print_err(&err);
    else rc = 0;
    free(names);
    free(cfg);
    return rc;
}
