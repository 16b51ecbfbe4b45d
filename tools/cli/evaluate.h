/* SPDX-License-Identifier: MIT */
/* evaluate.h: the pieces of `emgss evaluate` shared by cmd_evaluate.c (one pooled evaluation),
 * eval_batch.c (--by trial|subject) and eval_explain.c (what the output means; CLI internal). */
#ifndef EMGSS_CLI_EVALUATE_H
#define EMGSS_CLI_EVALUATE_H

#include "emgss/eval.h"
#include "fit.h"

#define CLI_R2D 57.29577951308232

/** --by: what is evaluated on its own. AUTO: SUBJECT when a trial has a manifest subject, else POOL. */
typedef enum cli_eval_by { CLI_BY_AUTO = 0, CLI_BY_POOL, CLI_BY_TRIAL, CLI_BY_SUBJECT } cli_eval_by;

typedef struct eval_args {
    cli_trial_opts to;
    emgss_eval_opts eo;
    cli_model_opts mo;
    int json, blocks;
    cli_eval_by by;
    const char *dump;
    char **files;
    size_t n_files;
    int argc;               /**< the command line as given (for the JSON's "command") */
    char **argv;
} eval_args;

/* cmd_evaluate.c */
/** The folds a method lost and the calibrations' fallbacks, on stderr ("emgss: warning:
 *  evaluate: [UNIT: ]fold F, M: ..."); unit NULL: no prefix. */
void cli_eval_fold_notes(const emgss_eval_result *r, const char *unit);
/** ",\n\"fold_notes\":[...]" of r on stdout. */
void cli_eval_json_fold_notes(const emgss_eval_result *r);
/** Trial i's JSON object ({"file":...,"load_kg":...,"joints":{...}}) on stdout. bs: --blocks
 *  table (cli_eval_block_table) or NULL. */
void cli_eval_json_trial(const emgss_eval_result *r, size_t i, const cli_trial *t, const emgss_eval_block *bs,
                         const char *const *jname);
/** The --blocks table of r (malloc'd, degrees; NULL when out of memory). */
emgss_eval_block *cli_eval_block_table(const emgss_eval_result *r);
/** The --blocks text of joint j of r (trials t[0..r->n_trials)). */
void cli_eval_text_blocks(const emgss_eval_result *r, const cli_trial *t, const emgss_eval_block *bs,
                          const char *jname, unsigned j);
/** One number of a JSON document: %.6g, or null when not finite. */
void cli_eval_json_num(double v);
/** The key of joint j's object, jname[j] ("\"knee\":{"), after a comma unless j == 0. */
void cli_eval_json_joint_open(unsigned j, const char *const *jname);
/** The key of method m's object and its first field ("\"emgss\":{\"rmse_deg\":"), after a
 *  comma unless *first (then cleared). */
void cli_eval_json_method_open(int *first, int m);

/* eval_explain.c */
/** The method lines of --help (every method, with what it is). */
void cli_eval_help_methods(FILE *f);
/** Under the text table: each method that ran (ran[m]) and what it is, then the protocol of r
 *  (folds, split, guards, init, unscored start, frame length); `across`: "trials" or "subjects". */
void cli_eval_explain(const int *ran, const emgss_eval_result *r, const emgss_est_cfg *base, const char *across);
/** The JSON's opening: {"emgss_version":"...","command":[...],"options":{...}, (a newline
 *  follows) with the options as parsed; by: the mode used. */
void cli_eval_json_head(const eval_args *a, cli_eval_by by);
/** The name of a --by mode ("pool", "trial", "subject"). */
const char *cli_eval_by_name(cli_eval_by by);
/** A spread for the text table: "+- %*.*f", or "+-  n/a" (padded to the same width) when sd is
 *  not finite (fewer than 2 values). */
void cli_eval_print_spread(double sd, int width, int prec);

/* eval_batch.c */
/** The trials t[0..n) as the protocol's (EMG converted to emgss_real in *emg[i]). 0, or 1 out
 *  of memory (printed; nothing to free). Free with cli_eval_prepare_free. */
int cli_eval_prepare(const cli_trial *t, size_t n, emgss_eval_trial **et, emgss_real ***emg);
void cli_eval_prepare_free(emgss_eval_trial *et, emgss_real **emg, size_t n);
/** The pooling check over trials t[0..n) (all of one evaluation): for each joint, the pairs of
 *  trials whose angle ranges disagree (eval_batch.h's rule), a warning on stderr and, when text
 *  is not NULL, the same as "warning: ...\n" lines in *text (malloc'd; NULL when none). unit:
 *  the unit's name or NULL. Returns the number of disagreeing pairs, -1 when out of memory
 *  (printed; *text NULL). */
long cli_eval_pool_check(const cli_trial *t, const emgss_eval_trial *et, size_t n, const char *unit, char **text);
/** --by trial|subject: evaluate each unit on its own and print; a subject's trials are first
 *  matched by channel name (cli_match_pooled: t's channels may be put in order). 0 or 1 (errors
 *  printed). */
int cli_eval_batch(const eval_args *a, cli_trial *t, size_t n, cli_eval_by by);

#endif
