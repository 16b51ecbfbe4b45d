/* SPDX-License-Identifier: MIT */
/* cmd_export.c: `emgss export-c MODEL -o config.h [--name VAR]`. */
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "fit.h"
#include "emgss/model_file.h"

static const char help[] =
    "usage: emgss export-c MODEL -o config.h [--name VAR] [--channels A,B,..]\n"
    "\n"
    "Writes MODEL as a C header holding `static const emgss_est_cfg VAR` (default\n"
    "emgss_model), for firmware: pass &VAR to emgss_est_init. The header refuses to compile\n"
    "against a build whose emgss_real differs from the one it was exported for. When MODEL\n"
    "stores its channel names, the header defines VAR_CHANNEL_NAMES (and VAR_JOINT_NAMES) in\n"
    "the model's order; --channels A,B,.. checks that this is the firmware's input order.\n";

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
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { fputs(help, stdout); return 0; }
        if (!strcmp(a, "-o") || !strcmp(a, "--name") || !strcmp(a, "--channels")) {
            if (!val) { cli_error("%s needs a value", a); return 2; }
            if (!strcmp(a, "-o")) out = val; else if (!strcmp(a, "--name")) name = val; else channels = val;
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
    else if (emgss_model_export_c_names(out, cfg, names, name, &err) != EMGSS_OK) cli_print_err(&err);
    else rc = 0;
    free(names);
    free(cfg);
    return rc;
}
