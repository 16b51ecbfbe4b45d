/* SPDX-License-Identifier: MIT */
/* main.c: the emgss command-line tool: subcommand dispatch, --help, --version. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"

#ifndef EMGSS_VERSION_STRING
#define EMGSS_VERSION_STRING EMGSS_VERSION
#endif

static const char usage[] =
    "usage: emgss COMMAND [options] ...\n"
    "\n"
    "Joint angles from surface EMG (Hill-model state space + UKF, Xi et al. 2021, and beyond).\n"
    "\n"
    "Commands:\n"
    "  simulate    make a synthetic session with ground truth (CSV)\n"
    "  calibrate   fit a subject's model from recorded trials -> MODEL file\n"
    "  estimate    run a trial through the streaming estimator -> angles CSV (and SVG plot)\n"
    "  evaluate    k-fold cross-validation: RMSE and CC of UKF, open-loop HMM, ridge\n"
    "  features    per-frame features and activations of a trial, for inspection\n"
    "  export-c    write a MODEL as a C header holding a const estimator configuration\n"
    "\n"
    "`emgss COMMAND --help` describes each; `emgss --version` prints the version.\n"
    "Options take their value as `--opt value` or `--opt=value`.\n"
    "Exit status: 0 success; 1 bad input or a failed run (the message names FILE:LINE:COL), or\n"
    "out of memory (\"emgss: out of memory\"); 2 usage error. Outputs (-o, --dump, --plot) go\n"
    "to a temporary renamed over the destination when complete: a failure leaves no partial file.\n";

int main(int argc, char **argv)
{
    if (argc < 2) { fputs(usage, stderr); return 2; }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "version")) {
        printf("emgss %s (emgss_real = %s)\n", EMGSS_VERSION_STRING, EMGSS_REAL_IS_FLOAT ? "float" : "double");
        return 0;
    }
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) { fputs(usage, stdout); return 0; }
    static const struct { const char *name; int (*fn)(int, char **); } cmds[] = {
        {"simulate", cmd_simulate}, {"calibrate", cmd_calibrate}, {"estimate", cmd_estimate},
        {"evaluate", cmd_evaluate}, {"features", cmd_features},   {"export-c", cmd_export_c},
    };
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        if (strcmp(cmd, cmds[i].name) != 0) continue;
        /* --opt=value is --opt value, for every command */
        int n;
        char **v;
        if (cli_split_eq(argc - 1, argv + 1, &n, &v)) { cli_error("out of memory"); return 1; }
        int rc = cmds[i].fn(n, v);
        for (int k = 0; k < n; k++) free(v[k]);
        free(v);
        return rc;
    }
    fprintf(stderr, "emgss: unknown command '%s'\n\n%s", cmd, usage);
    return 2;
}
