/* SPDX-License-Identifier: MIT */
/* eval_explain.c: what `emgss evaluate`'s output means: the methods, the protocol, the options (CLI). */
#include <math.h>
#include <string.h>

#include "evaluate.h"

#ifndef EMGSS_VERSION_STRING
#define EMGSS_VERSION_STRING EMGSS_VERSION
#endif

/* What each method is, by its printed name (eval.h's emgss_eval_method_name): the one text
 * behind --help and the lines under the table. A method without a line here is printed with
 * a pointer to docs/evaluation.md. */
static const struct { const char *name, *what; } method_what[] = {
    {"mean", "the training frames' mean angle (the floor any method must beat)"},
    {"hmm", "the paper's Hill model run open loop (no measurement update)"},
    {"ukf", "the paper's sEMG state-space model + UKF (eqs. 12-21, 24-27), no IRL"},
    {"ukf_irl", "the same with IRL normalisation (only when the trials' loads differ)"},
    {"ridge", "ridge regression over the last 200 ms of log-features (lambda by blocked CV in training)"},
    {"emgss", "emgss's model: the paper's + damping + the ridge read-out fused as a sensor"},
    {"grnn", "the paper's Table IV baseline: a general regression neural network (baselines.h)"},
    {"bpnn", "Table IV: a one-hidden-layer network trained by back-propagation (baselines.h)"},
    {"narx", "Table IV: the same network fed its own past estimates, run closed loop (baselines.h)"},
};

static const char *what_of(const char *name)
{
    for (size_t k = 0; k < sizeof method_what / sizeof method_what[0]; k++)
        if (!strcmp(method_what[k].name, name)) return method_what[k].what;
    return "(see docs/evaluation.md)";
}

void cli_eval_help_methods(FILE *f)
{
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
        const char *name = emgss_eval_method_name((emgss_eval_method)m);
        fprintf(f, "  %-8s %s\n", name, what_of(name));
    }
}

void cli_eval_print_spread(double sd, int width, int prec)
{
    if (isfinite(sd)) printf("+- %*.*f", width, prec, sd);
    else printf("+- %*s", width, "n/a");
}

/* text after `lead` (padded to 10 columns), wrapped at 100 columns under the same indent */
static void print_wrapped(const char *lead, const char *text)
{
    const int width = 100, indent = 10;
    int col = printf("%-*s", indent, lead);
    while (*text) {
        while (*text == ' ') text++;
        size_t w = strcspn(text, " ");
        if (!w) break;
        if (col > indent && col + 1 + (int)w > width) col = printf("\n%*s", indent, "") - 1;
        else if (col > indent) col += printf(" ");
        col += printf("%.*s", (int)w, text);
        text += w;
    }
    putchar('\n');
}

void cli_eval_explain(const int *ran, const emgss_eval_result *r, const emgss_est_cfg *base, const char *across)
{
    const double fs = base->frame_s;
    char text[1024];
    int len;
    putchar('\n');
    for (int m = 0, first = 1; m < EMGSS_EVAL_N_METHODS; m++) {
        if (!ran[m]) continue;
        const char *name = emgss_eval_method_name((emgss_eval_method)m);
        printf("%-9s %-8s %s\n", first ? "methods:" : "", name, what_of(name));
        first = 0;
    }
    if (r->split == EMGSS_EVAL_SPLIT_TRIALS)
        len = snprintf(text, sizeof text, "%u-fold cross-validation (--split trials): fold f tests the trials i "
                       "with i mod %u = f, whole, and calibrates on the others;", r->n_folds, r->n_folds);
    else
        len = snprintf(text, sizeof text, "%u-fold cross-validation (--split blocks): fold f tests the f-th of %u "
                       "contiguous blocks of every trial and calibrates on the rest, less %zu frames before and %zu "
                       "after the block (guards: no training frame's features or smoothed angle overlap it);",
                       r->n_folds, r->n_folds, r->guard.before, r->guard.after);
    snprintf(text + len, sizeof text - (size_t)len,
             " each test block starts from %s (--init %s); the first %zu frames (%.2f s) of each trial are not "
             "scored. RMSE (deg) and Pearson CC of every %g ms frame's estimate against the frame-mean measured "
             "angle; mean +- sd across %s (n/a: fewer than 2).",
             r->init == EMGSS_EVAL_INIT_MEASURED ? "the measured angle of its first frame" : "the training prior",
             r->init == EMGSS_EVAL_INIT_MEASURED ? "measured" : "prior", r->guard.skip_start,
             (double)r->guard.skip_start * fs, 1000.0 * fs, across);
    print_wrapped("protocol:", text);
}

const char *cli_eval_by_name(cli_eval_by by)
{
    return by == CLI_BY_TRIAL ? "trial" : by == CLI_BY_SUBJECT ? "subject" : by == CLI_BY_POOL ? "pool" : "auto";
}

static void json_opt_str(const char *key, const char *v)
{
    printf(",\"%s\":", key);
    if (v) cli_json_str(stdout, v);
    else fputs("null", stdout);
}

void cli_eval_json_head(const eval_args *a, cli_eval_by by)
{
    static const char *const input[] = {"raw", "envelope", "activation"};
    static const char *const unit[] = {"auto", "deg", "rad"};
    printf("{\"emgss_version\":\"%s\",\"command\":[", EMGSS_VERSION_STRING);
    for (int i = 0; i < a->argc; i++) {
        if (i) putchar(',');
        cli_json_str(stdout, a->argv[i]);
    }
    printf("],\n\"options\":{\"by\":\"%s\",\"by_given\":%s,\"folds\":%u,\"split\":\"%s\",\"init\":\"%s\",\"irl\":\"%s\"",
           cli_eval_by_name(by), a->by == CLI_BY_AUTO ? "false" : "true", a->eo.n_folds,
           a->eo.split == EMGSS_EVAL_SPLIT_TRIALS ? "trials" : "blocks",
           a->eo.init == EMGSS_EVAL_INIT_MEASURED ? "measured" : "prior",
           a->mo.irl < 0 ? "auto" : a->mo.irl ? "on" : "off");
    printf(",\"input\":\"%s\",\"wc_window\":%u", (unsigned)a->mo.input < 3 ? input[a->mo.input] : "?", a->mo.wc_window);
    json_opt_str("map", a->mo.map);
    json_opt_str("emg", a->to.emg_spec);
    json_opt_str("emg_names", a->to.emg_names);
    json_opt_str("angle", a->to.angle_spec);
    json_opt_str("angles", a->to.angles_file);
    json_opt_str("joint", a->to.joints);
    json_opt_str("angle_sign", a->to.angle_sign);
    json_opt_str("angle_offset", a->to.angle_offset);
    printf(",\"angle_unit\":\"%s\",\"fs_hz\":", (unsigned)a->to.angle_unit < 3 ? unit[a->to.angle_unit] : "?");
    cli_eval_json_num(a->to.fs_hz > 0 ? a->to.fs_hz : CLI_NAN);
    fputs(",\"angle_fs_hz\":", stdout);
    cli_eval_json_num(a->to.angle_fs_hz > 0 ? a->to.angle_fs_hz : CLI_NAN);
    fputs(",\"load_kg\":", stdout);
    cli_eval_json_num(a->to.has_load ? a->to.load_kg : CLI_NAN);
    printf(",\"block_table\":%s", a->blocks ? "true" : "false");
    printf(",\"baselines\":%s", a->eo.baselines ? "true" : "false");
    json_opt_str("dump", a->dump);
    fputs("},\n", stdout);
}
