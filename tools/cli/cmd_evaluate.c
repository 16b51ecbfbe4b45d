/* SPDX-License-Identifier: MIT */
/* cmd_evaluate.c: `emgss evaluate`: options, trials and printing around emgss_eval_run (eval.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/eval_batch.h"
#include "evaluate.h"

static const char help_head[] =
    "usage: emgss evaluate TRIAL... [--by pool|trial|subject] [--folds K] [--split blocks|trials]\n"
    "                      [--init prior|measured] [--format text|json] [--map J,J,..] [--wc-window N]\n"
    "                      [--input raw|envelope|activation] [--dump FILE.csv] [--blocks]\n"
    "                      [--baselines on|off]\n"
    "                      [trial options]\n"
    "\n"
    "K-fold cross-validation (default 5 folds, docs/evaluation.md). --split blocks (default):\n"
    "fold f tests the f-th contiguous block of every trial and calibrates on the rest, leaving\n"
    "out every frame whose features or smoothed angle could overlap the test block;\n"
    "--split trials: whole trials are held out. Each test block starts from the training\n"
    "prior (--init prior, default, as a device would) or from the measured angle (--init\n"
    "measured, as the paper's protocol allows). Reported per trial and as mean +- sd over\n"
    "trials, RMSE (deg) and Pearson CC per joint, for:\n";
static const char help_by[] =
    "--baselines off leaves out grnn, bpnn and narx (on by default; they about double the time).\n"
    "--by pool (the default without subjects): all trials are calibrated together, as one\n"
    "subject's session (the output says so, and warns when the trials' angle ranges disagree:\n"
    "their 5-95th percentiles overlap by less than half the narrower one, a sign of different\n"
    "zeros or signs). --by trial: each trial evaluated on its own (one row per trial, exactly as\n"
    "evaluating it alone). --by subject (the default when a manifest has a `subject` column):\n"
    "the trials of each subject pooled, each subject on its own; a trial without a subject is\n"
    "its own. With trial or subject, the summary is the mean +- sd across the units (a subject's\n"
    "score: the mean of its trials'); with one unit the spread is n/a. --dump needs --by pool.\n"
    "--dump FILE.csv writes per frame (file, trial, frame, time_s, joint) the measured angle and\n"
    "every method's estimate (deg), emgss's own ridge read-out (emgss_sensor), and the SD (deg)\n"
    "of the methods that give one (ukf, ukf_irl, emgss), for plotting; scored frames\n"
    "have scored=1.\n"
    "--blocks adds, per trial and test block, emgss's RMSE, bias (mean error), the measured\n"
    "angle's range, the training frames' range and the share of scored frames outside it, and\n"
    "the RMSE of emgss's own read-out; per trial the angle's SD and RMSE / SD (where the error\n"
    "is, and whether the block holds postures the calibration never saw).\n\n";

#define R2D CLI_R2D

/* 0 parsed, 1 --help printed, 2 usage error (printed). */
static int parse_args(int argc, char **argv, eval_args *a)
{
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        int used = 0, r;
        double folds;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            fputs(help_head, stdout);
            cli_eval_help_methods(stdout);
            fputs(help_by, stdout);
            fputs(cli_trial_help, stdout);
            return 1;
        }
        if (!strcmp(o, "--by")) {
            static const char *const by[] = {"pool", "trial", "subject"};
            a->by = CLI_BY_AUTO;
            for (int k = 0; k < 3 && val; k++) if (!strcmp(val, by[k])) a->by = (cli_eval_by)(CLI_BY_POOL + k);
            if (a->by == CLI_BY_AUTO) { cli_error("--by: bad value '%s' (pool, trial or subject)", val ? val : ""); return 2; }
            i++;
            continue;
        }
        if (!strcmp(o, "--folds")) {
            if (cli_count(o, val, 2, 100, &folds)) return 2;
            a->eo.n_folds = (unsigned)folds;
            i++;
            continue;
        }
        if (!strcmp(o, "--baselines")) {
            if (!val || (strcmp(val, "on") != 0 && strcmp(val, "off") != 0)) {
                cli_error("--baselines: bad value '%s' (on or off)", val ? val : "");
                return 2;
            }
            a->eo.baselines = !strcmp(val, "on");
            i++;
            continue;
        }
        if (!strcmp(o, "--split") || !strcmp(o, "--init") || !strcmp(o, "--format")) {
            int ok = val != NULL;
            if (ok && !strcmp(o, "--split")) {
                ok = !strcmp(val, "blocks") || !strcmp(val, "trials");
                a->eo.split = ok && !strcmp(val, "trials") ? EMGSS_EVAL_SPLIT_TRIALS : EMGSS_EVAL_SPLIT_BLOCKS;
            } else if (ok && !strcmp(o, "--init")) {
                ok = !strcmp(val, "prior") || !strcmp(val, "measured");
                a->eo.init = ok && !strcmp(val, "measured") ? EMGSS_EVAL_INIT_MEASURED : EMGSS_EVAL_INIT_PRIOR;
            } else if (ok) {
                ok = !strcmp(val, "text") || !strcmp(val, "json");
                a->json = ok && !strcmp(val, "json");
            }
            if (!ok) { cli_error("%s: bad value '%s'", o, val ? val : ""); return 2; }
            i++;
            continue;
        }
        if (!strcmp(o, "--blocks")) { a->blocks = 1; continue; }
        if (!strcmp(o, "--dump")) {
            if (!val) { cli_error("--dump: give FILE.csv"); return 2; }
            a->dump = val;
            i++;
            continue;
        }
        r = cli_parse_model_opts(argc, argv, &i, &a->mo);
        if (r == 2) return 2;
        if (r == 0) continue;
        if (cli_parse_trial_opt(o, val, &a->to, &used)) return 2;
        if (used) { i += used - 1; continue; }
        if (o[0] == '-' && o[1]) { cli_error("evaluate: unknown option '%s' (see emgss evaluate --help)", o); return 2; }
        a->files[a->n_files++] = argv[i];
    }
    if (a->n_files == 0) { cli_error("evaluate: give TRIAL..."); return 2; }
    return 0;
}

/* The file name as a CSV field: always double-quoted, a quote doubled (RFC 4180). */
static void put_csv_quoted(emgss_io_writer *w, const char *s)
{
    emgss_io_writer_puts(w, "\"");
    for (; *s; s++) emgss_io_writer_write(w, s, 1 + (*s == '"')); /* a quote twice */
    emgss_io_writer_puts(w, "\"");
}

/* --dump: every frame of every trial, through the atomic writer (temporary + rename): the
 * trial's file and index, the frame and its end time, then the measured angle and every
 * method's estimate (deg), emgss's read-out, and the SD (deg) of the methods that have one. */
static int write_dump(const char *path, const emgss_eval_result *r, const cli_trial *t, double frame_s)
{
    emgss_io_writer w;
    emgss_io_err err;
    char line[64 * (2 * EMGSS_EVAL_N_METHODS + 6)];
    if (emgss_io_writer_open(&w, path, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    emgss_io_writer_puts(&w, "file,trial,frame,time_s,joint,scored,measured_deg");
    for (int sd = 0; sd < 2; sd++) {
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            if (sd && !r->trial[0].var_rad2[m]) continue;
            emgss_io_writer_puts(&w, ",");
            emgss_io_writer_puts(&w, emgss_eval_method_name((emgss_eval_method)m));
            emgss_io_writer_puts(&w, sd ? "_sd_deg" : "_deg");
        }
        if (!sd) emgss_io_writer_puts(&w, ",emgss_sensor_deg");
    }
    emgss_io_writer_puts(&w, "\n");
    const unsigned nj = r->n_joints;
    for (size_t i = 0; i < r->n_trials; i++) {
        const emgss_eval_trial_result *tr = &r->trial[i];
        for (size_t k = 0; k < tr->n_frames; k++)
            for (unsigned j = 0; j < nj; j++) {
                size_t at = k * nj + j;
                put_csv_quoted(&w, t[i].path);
                int len = snprintf(line, sizeof line, ",%zu,%zu,%.6g,%u,%d,%.4f", i, k, (double)(k + 1) * frame_s, j,
                                   tr->scored[k] ? 1 : 0, tr->angle_rad[at] * R2D);
                for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
                    len += snprintf(line + len, sizeof line - (size_t)len, ",%.4f", tr->pred_rad[m][at] * R2D);
                len += snprintf(line + len, sizeof line - (size_t)len, ",%.4f", tr->sensor_rad[at] * R2D);
                for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
                    if (tr->var_rad2[m])
                        len += snprintf(line + len, sizeof line - (size_t)len, ",%.4f", sqrt(tr->var_rad2[m][at]) * R2D);
                line[len++] = '\n';
                emgss_io_writer_write(&w, line, (size_t)len);
            }
    }
    if (emgss_io_writer_close(&w, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    return 0;
}

static void json_num(double v)
{
    if (isfinite(v)) printf("%.6g", v);
    else fputs("null", stdout);
}

void cli_eval_json_num(double v) { json_num(v); }

void cli_eval_json_joint_open(unsigned j, const char *const *jname)
{
    fputs(j ? "," : "", stdout);
    cli_json_str(stdout, jname[j]);
    fputs(":{", stdout);
}

void cli_eval_json_method_open(int *first, int m)
{
    printf("%s\"%s\":{\"rmse_deg\":", *first ? "" : ",", emgss_eval_method_name((emgss_eval_method)m));
    *first = 0;
}

/* The sd's scores of a method with a variance (eval.h emgss_eval_var_score_of). */
static void json_var(const emgss_eval_score *s)
{
    fputs(",\"coverage_1sd\":", stdout); json_num(s->coverage_1sd);
    fputs(",\"coverage_2sd\":", stdout); json_num(s->coverage_2sd);
    fputs(",\"rms_sd_deg\":", stdout); json_num(s->rms_sd_rad * R2D);
    fputs(",\"nll\":", stdout); json_num(s->nll);
}

/* The --blocks table: bs[(i K + f) nj + j], in degrees. */
static emgss_eval_block *block_table(const emgss_eval_result *r)
{
    const size_t K = r->n_folds, nj = r->n_joints;
    emgss_eval_block *bs = calloc(r->n_trials * K * nj, sizeof *bs);
    if (!bs) return NULL;
    for (size_t i = 0; i < r->n_trials; i++)
        for (unsigned f = 0; f < K; f++)
            for (unsigned j = 0; j < nj; j++) {
                emgss_eval_block *b = &bs[(i * K + f) * nj + j];
                (void)emgss_eval_block_of(r, i, f, j, b);
                b->rmse_rad *= R2D;
                b->bias_rad *= R2D;
                b->lo_rad *= R2D;
                b->hi_rad *= R2D;
                b->train_lo_rad *= R2D;
                b->train_hi_rad *= R2D;
                b->sensor_rmse_rad *= R2D;
            }
    return bs;
}

emgss_eval_block *cli_eval_block_table(const emgss_eval_result *r) { return block_table(r); }

/* mean and sd over trials of a method's RMSE (deg, what = 0) or CC (what = 1); sd NaN (printed
 * n/a, null) when fewer than 2 trials have a value: there is no spread */
/* the mean over trials of a method's sd scores (NaN where a trial has none) */
static emgss_eval_score var_summary_of(const emgss_eval_result *r, int m, unsigned j, double *tmp)
{
    emgss_eval_score out;
    double sd;
    memset(&out, 0, sizeof out);
    for (int q = 0; q < 4; q++) {
        for (size_t i = 0; i < r->n_trials; i++) {
            const emgss_eval_score *s = &r->trial[i].score[m][j];
            tmp[i] = q == 0 ? s->coverage_1sd : q == 1 ? s->coverage_2sd : q == 2 ? s->rms_sd_rad : s->nll;
        }
        emgss_eval_mean_sd(tmp, r->n_trials, q == 0 ? &out.coverage_1sd : q == 1 ? &out.coverage_2sd
                                             : q == 2 ? &out.rms_sd_rad : &out.nll, &sd);
    }
    return out;
}

/* mean and sd over trials of a method's RMSE (deg, what = 0) or CC (what = 1) */
static void summary_of(const emgss_eval_result *r, int m, unsigned j, int what, double *tmp, double *mean, double *sd)
{
    size_t n = 0;
    for (size_t i = 0; i < r->n_trials; i++) {
        tmp[i] = what ? r->trial[i].score[m][j].cc : r->trial[i].score[m][j].rmse_rad * R2D;
        n += isfinite(tmp[i]) != 0;
    }
    emgss_eval_mean_sd(tmp, r->n_trials, mean, sd);
    if (n < 2) *sd = CLI_NAN;
}

static void print_json_blocks(const emgss_eval_result *r, const emgss_eval_block *bs, size_t i, unsigned j)
{
    const unsigned K = r->n_folds, nj = r->n_joints;
    printf(",\"angle_sd_deg\":");
    json_num(emgss_eval_angle_sd(r, i, j) * R2D);
    fputs(",\"blocks\":[", stdout);
    int fb = 1;
    for (unsigned f = 0; f < K; f++) {
        const emgss_eval_block b = bs[(i * K + f) * nj + j];
        if (!b.len) continue;
        printf("%s{\"fold\":%u,\"first_frame\":%zu,\"n_frames\":%zu,\"n_scored\":%zu,\"rmse_deg\":", fb ? "" : ",",
               f + 1, b.first, b.len, b.n);
        json_num(b.rmse_rad);
        fputs(",\"bias_deg\":", stdout); json_num(b.bias_rad);
        fputs(",\"min_deg\":", stdout); json_num(b.lo_rad);
        fputs(",\"max_deg\":", stdout); json_num(b.hi_rad);
        fputs(",\"train_min_deg\":", stdout); json_num(b.train_lo_rad);
        fputs(",\"train_max_deg\":", stdout); json_num(b.train_hi_rad);
        fputs(",\"outside_share\":", stdout); json_num(b.outside);
        fputs(",\"sensor_rmse_deg\":", stdout); json_num(b.sensor_rmse_rad);
        fputs("}", stdout);
        fb = 0;
    }
    fputs("]", stdout);
}

/* Folds a method lost (not scored there) and the calibrations' fallbacks, on stderr: a fold
 * left out of a method's score is never silent. */
void cli_eval_fold_notes(const emgss_eval_result *r, const char *unit)
{
    const char *sep = unit ? ": " : "";
    if (!unit) unit = "";
    for (unsigned f = 0; r->fold_info && f < r->n_folds; f++)
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            const emgss_eval_fold_info *fi = &r->fold_info[f * EMGSS_EVAL_N_METHODS + m];
            if (!r->ran[m]) continue;
            const char *name = emgss_eval_method_name((emgss_eval_method)m);
            if (fi->status != EMGSS_OK)
                fprintf(stderr, "emgss: warning: evaluate: %s%sfold %u, %s: %s (%s); that fold's test blocks are not "
                        "scored for %s\n", unit, sep, f + 1, name, fi->why ? fi->why : "failed",
                        emgss_status_str(fi->status), name);
            for (unsigned k = 0; k < fi->n_fallback && k < EMGSS_CALIB_MAX_FALLBACK; k++)
                fprintf(stderr, "emgss: note: evaluate: %s%sfold %u, %s: calibration fallback: %s\n", unit, sep, f + 1,
                        name, fi->fallback[k]);
        }
}

/* The same in the JSON: "fold_notes":[{"fold":F,"method":"M","status":"...","why":...,"fallbacks":[...]}]
 * for every (fold, method) that failed or fell back. */
void cli_eval_json_fold_notes(const emgss_eval_result *r)
{
    int first = 1;
    fputs(",\n\"fold_notes\":[", stdout);
    for (unsigned f = 0; r->fold_info && f < r->n_folds; f++)
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            const emgss_eval_fold_info *fi = &r->fold_info[f * EMGSS_EVAL_N_METHODS + m];
            if (!r->ran[m] || (fi->status == EMGSS_OK && fi->n_fallback == 0)) continue;
            printf("%s{\"fold\":%u,\"method\":\"%s\",\"scored\":%s,\"why\":", first ? "" : ",", f + 1,
                   emgss_eval_method_name((emgss_eval_method)m), fi->status == EMGSS_OK ? "true" : "false");
            if (fi->status != EMGSS_OK && fi->why) cli_json_str(stdout, fi->why);
            else fputs("null", stdout);
            fputs(",\"fallbacks\":[", stdout);
            for (unsigned k = 0; k < fi->n_fallback && k < EMGSS_CALIB_MAX_FALLBACK; k++) {
                if (k) putchar(',');
                cli_json_str(stdout, fi->fallback[k]);
            }
            fputs("]}", stdout);
            first = 0;
        }
    putchar(']');
}

void cli_eval_json_trial(const emgss_eval_result *r, size_t i, const cli_trial *t, const emgss_eval_block *bs,
                         const char *const *jname)
{
    const unsigned nj = r->n_joints;
    fputs("{\"file\":", stdout);
    cli_json_str(stdout, t[i].path);
    printf(",\"load_kg\":%g,\"angle_gaps\":%zu,\"joints\":{", t[i].load_kg, t[i].n_gaps);
    for (unsigned j = 0; j < nj; j++) {
        cli_eval_json_joint_open(j, jname);
        int first = 1;
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            if (!r->ran[m]) continue;
            cli_eval_json_method_open(&first, m);
            json_num(r->trial[i].score[m][j].rmse_rad * R2D);
            fputs(",\"cc\":", stdout);
            json_num(r->trial[i].score[m][j].cc);
            if (emgss_eval_has_var((emgss_eval_method)m)) json_var(&r->trial[i].score[m][j]);
            fputs("}", stdout);
        }
        if (bs) print_json_blocks(r, bs, i, j);
        fputs("}", stdout);
    }
    fputs("}}", stdout);
}

static void print_json(const eval_args *args, const emgss_eval_result *r, const emgss_est_cfg *base, const cli_trial *t,
                       const emgss_eval_block *bs, const char *const *jname, double *tmp, long disagree)
{
    const unsigned nj = r->n_joints;
    cli_eval_json_head(args, CLI_BY_POOL);
    printf("\"protocol\":{\"by\":\"pool\",\"range_disagreements\":%ld,\"folds\":%u,\"split\":\"%s\",\"init\":\"%s\",\"frame_s\":%g,\"fs_hz\":%g,"
           "\"n_trials\":%zu,\"loads_differ\":%s,\"guard_frames_after\":%zu,\"guard_frames_before\":%zu,"
           "\"skipped_start_frames\":%zu},\n\"trials\":[",
           disagree, r->n_folds, r->split == EMGSS_EVAL_SPLIT_TRIALS ? "trials" : "blocks",
           r->init == EMGSS_EVAL_INIT_MEASURED ? "measured" : "prior", base->frame_s, base->fs_hz, r->n_trials,
           r->loads_differ ? "true" : "false", r->guard.after, r->guard.before, r->guard.skip_start);
    for (size_t i = 0; i < r->n_trials; i++) {
        fputs(i ? ",\n" : "\n", stdout);
        cli_eval_json_trial(r, i, t, bs, jname);
    }
    fputs("],\n\"summary\":{", stdout);
    for (unsigned j = 0; j < nj; j++) {
        cli_eval_json_joint_open(j, jname);
        int first = 1;
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            if (!r->ran[m]) continue;
            double a, b, c2, d;
            summary_of(r, m, j, 0, tmp, &a, &b);
            summary_of(r, m, j, 1, tmp, &c2, &d);
            cli_eval_json_method_open(&first, m);
            fputs("{\"mean\":", stdout);
            json_num(a); fputs(",\"sd\":", stdout); json_num(b);
            fputs("},\"cc\":{\"mean\":", stdout);
            json_num(c2); fputs(",\"sd\":", stdout); json_num(d);
            fputs("}", stdout);
            if (emgss_eval_has_var((emgss_eval_method)m)) {
                const emgss_eval_score vs = var_summary_of(r, m, j, tmp);
                json_var(&vs);
            }
            fputs("}", stdout);
        }
        fputs("}", stdout);
    }
    fputs("}", stdout);
    cli_eval_json_fold_notes(r);
    fputs("}\n", stdout);
}

void cli_eval_text_blocks(const emgss_eval_result *r, const cli_trial *t, const emgss_eval_block *bs,
                              const char *jname, unsigned j)
{
    const unsigned K = r->n_folds, nj = r->n_joints;
    printf("\n%s: emgss per test block (deg; outside = share of scored frames outside the training "
           "range; sensor = emgss's own read-out)\n", jname);
    printf("%-28s %5s %7s %7s %7s %17s %17s %8s %7s\n", "trial", "fold", "scored", "rmse", "bias",
           "measured range", "training range", "outside", "sensor");
    for (size_t i = 0; i < r->n_trials; i++) {
        const char *bn = cli_base_name(t[i].path);
        for (unsigned f = 0; f < K; f++) {
            const emgss_eval_block b = bs[(i * K + f) * nj + j];
            if (!b.len) continue;
            printf("%-28.28s %5u %7zu %7.2f %+7.2f %7.1f .. %6.1f %7.1f .. %6.1f %7.0f%% %7.2f\n", bn, f + 1, b.n,
                   b.rmse_rad, b.bias_rad, b.lo_rad, b.hi_rad, b.train_lo_rad, b.train_hi_rad, 100.0 * b.outside,
                   b.sensor_rmse_rad);
        }
        const emgss_eval_score *s = &r->trial[i].score[EMGSS_EVAL_EMGSS][j];
        double sd = emgss_eval_angle_sd(r, i, j) * R2D, rmse = s->rmse_rad * R2D;
        printf("%-28.28s %5s %7zu %7.2f   angle SD %.1f, RMSE / SD %.2f\n", bn, "all", s->n, rmse, sd, rmse / sd);
    }
}

/* The sd's table of one joint: per trial and method with a variance the share of scored
 * frames inside +-1 sd and +-2 sd, the RMS sd and the mean NLL per frame; then their means. */
static void print_text_var(const emgss_eval_result *r, const cli_trial *t, const char *jname, unsigned j, double *tmp)
{
    printf("\n%s: the sd per trial (share inside +-1 sd / +-2 sd, RMS sd deg, mean NLL per frame)\n%-28s", jname,
           "trial");
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
        if (r->ran[m] && emgss_eval_has_var((emgss_eval_method)m)) printf(" %26s", emgss_eval_method_name((emgss_eval_method)m));
    putchar('\n');
    for (size_t i = 0; i <= r->n_trials; i++) {
        printf("%-28.28s", i < r->n_trials ? cli_base_name(t[i].path) : "mean");
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            if (!r->ran[m] || !emgss_eval_has_var((emgss_eval_method)m)) continue;
            const emgss_eval_score s = i < r->n_trials ? r->trial[i].score[m][j] : var_summary_of(r, m, j, tmp);
            printf("   %4.0f%% / %3.0f%% %6.2f %7.2f", 100.0 * s.coverage_1sd, 100.0 * s.coverage_2sd,
                   s.rms_sd_rad * R2D, s.nll);
        }
        putchar('\n');
    }
}

static void print_text(const emgss_eval_result *r, const emgss_est_cfg *base, const cli_trial *t,
                       const emgss_eval_block *bs, const char *const *jname, double *tmp, const char *warn)
{
    printf("emgss evaluate: %zu trial(s), %u folds, split %s, init %s\n", r->n_trials, r->n_folds,
           r->split == EMGSS_EVAL_SPLIT_TRIALS ? "trials" : "blocks", r->init == EMGSS_EVAL_INIT_MEASURED ? "measured" : "prior");
    if (r->n_trials > 1)
        printf("pooled (--by pool): the %zu trials are calibrated together, as one subject's (--by trial or\n"
               "--by subject evaluates each on its own)\n", r->n_trials);
    if (warn) fputs(warn, stdout);
    for (size_t i = 0; i < r->n_trials; i++)
        if (t[i].n_gaps) printf("%s: %zu angle gaps (empty or NaN cells), not scored\n", cli_base_name(t[i].path), t[i].n_gaps);
    for (unsigned j = 0; j < r->n_joints; j++) {
        printf("\n%s: RMSE (deg) / CC per trial\n%-28s", jname[j], "trial");
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
            if (r->ran[m]) printf(" %15s", emgss_eval_method_name((emgss_eval_method)m));
        putchar('\n');
        for (size_t i = 0; i < r->n_trials; i++) {
            printf("%-28.28s", cli_base_name(t[i].path));
            for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
                if (r->ran[m]) printf("   %6.2f / %5.3f", r->trial[i].score[m][j].rmse_rad * R2D, r->trial[i].score[m][j].cc);
            putchar('\n');
        }
        for (int what = 0; what < 2; what++) {
            printf(what ? "\n%-28s" : "%-28s", what ? "CC mean +- sd" : "mean +- sd");
            for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
                if (!r->ran[m]) continue;
                double a, b;
                summary_of(r, m, j, what, tmp, &a, &b);
                printf(what ? "   %6.3f " : "   %6.2f ", a);
                cli_eval_print_spread(b, what ? 5 : 4, what ? 3 : 2);
            }
        }
        putchar('\n');
        print_text_var(r, t, jname[j], j, tmp);
        if (bs) cli_eval_text_blocks(r, t, bs, jname[j], j);
    }
    cli_eval_explain(r->ran, r, base, "trials");
}

/* Print the result; 0 or 1 (out of memory). */
static int print_result(const eval_args *a, const emgss_eval_result *r, const emgss_est_cfg *base, const cli_trial *t,
                        long disagree, const char *warn)
{
    const char *jname[CLI_MAX_JOINTS];
    for (unsigned j = 0; j < r->n_joints; j++) jname[j] = t[0].joint_name[j] ? t[0].joint_name[j] : "joint";
    double *tmp = malloc(r->n_trials * sizeof *tmp);
    emgss_eval_block *bs = a->blocks ? block_table(r) : NULL;
    int rc = 1;
    if (!tmp || (a->blocks && !bs)) { cli_error("out of memory"); goto done; }
    if (a->json) print_json(a, r, base, t, bs, jname, tmp, disagree);
    else print_text(r, base, t, bs, jname, tmp, warn);
    rc = 0;
done:
    free(bs);
    free(tmp);
    return rc;
}

/* The progress of one pooled run (eval.h emgss_eval_step_fn), on stderr when it is a terminal. */
static void on_step(void *user, size_t done, size_t n_steps, unsigned fold, emgss_eval_method m)
{
    char text[128];
    snprintf(text, sizeof text, "evaluate: fold %u, %s (%zu of %zu steps done)", fold + 1, emgss_eval_method_name(m),
             done, n_steps);
    cli_progress_text(user, text);
}

/* The protocol over the loaded trials; prints its errors. 0 or 1. */
static int evaluate(const eval_args *a, const cli_trial *t, size_t n)
{
    emgss_est_cfg *base = malloc(sizeof *base);
    emgss_eval_trial *et = NULL;
    emgss_real **emg = NULL;
    emgss_eval_result res;
    int rc = 1;
    long disagree = 0;
    char *warn = NULL;
    memset(&res, 0, sizeof res);
    if (!base) { cli_error("out of memory"); goto done; }
    if (cli_base_cfg(&t[0], a->mo.map, a->mo.wc_window, a->mo.input, base)) goto done;
    if (cli_eval_prepare(t, n, &et, &emg)) goto done;
    if (n > 1 && (disagree = cli_eval_pool_check(t, et, n, NULL, &warn)) < 0) goto done;
    emgss_eval_opts eo = a->eo;
    cli_progress_t prog;
    eo.irl = a->mo.irl;
    eo.progress = on_step;
    eo.progress_user = &prog;
    cli_progress_start(&prog);
    emgss_status st = emgss_eval_run(base, &eo, et, n, &res);
    cli_progress_end(&prog);
    cli_eval_fold_notes(&res, NULL);
    if (st != EMGSS_OK) {
        if (st == EMGSS_ENOMEM) cli_error("out of memory");
        else if (res.failed_fold) {
            const emgss_eval_fold_info *fi =
                &res.fold_info[(res.failed_fold - 1) * EMGSS_EVAL_N_METHODS + res.failed_method];
            cli_error("evaluate: no method could be calibrated in any fold (first: fold %u, %s: %s: %s)",
                      res.failed_fold, emgss_eval_method_name(res.failed_method), fi->why ? fi->why : "failed",
                      emgss_status_str(st));
        }
        else cli_error("evaluate: %s", emgss_status_str(st));
        goto done;
    }
    if (a->dump && write_dump(a->dump, &res, t, base->frame_s)) goto done;
    rc = print_result(a, &res, base, t, disagree, warn);
done:
    free(warn);
    emgss_eval_free(&res);
    cli_eval_prepare_free(et, emg, n);
    free(base);
    return rc;
}

int cmd_evaluate(int argc, char **argv)
{
    eval_args a;
    memset(&a, 0, sizeof a);
    a.to.need_angle = 1;
    emgss_eval_opts_default(&a.eo);
    cli_model_opts_default(&a.mo);
    a.argc = argc;
    a.argv = argv;
    a.files = calloc((size_t)argc, sizeof *a.files);
    if (!a.files) { cli_error("out of memory"); return 1; }
    int rc = parse_args(argc, argv, &a);
    if (rc) { free(a.files); return rc == 1 ? 0 : 2; }
    if (a.dump && cli_check_out("--dump", a.dump)) { free(a.files); return 1; }
    cli_trial *t = NULL;
    size_t n = 0;
    rc = cli_load_trials(a.files, a.n_files, &a.to, &t, &n);
    free(a.files);
    if (rc) return 1;
    cli_eval_by by = a.by;
    for (size_t i = 0; by == CLI_BY_AUTO && i < n; i++) if (t[i].subject) by = CLI_BY_SUBJECT;
    if (by == CLI_BY_AUTO) by = CLI_BY_POOL;
    if (by != CLI_BY_POOL) {
        rc = cli_eval_batch(&a, t, n, by);
    } else if (cli_match_pooled(t, NULL, n)) {
        rc = 1;
    } else if (a.eo.split == EMGSS_EVAL_SPLIT_TRIALS && n < 2) {
        cli_error("evaluate: --split trials needs at least 2 trials");
        rc = 1;
    } else {
        rc = evaluate(&a, t, n);
    }
    cli_free_trials(t, n);
    return rc;
}
