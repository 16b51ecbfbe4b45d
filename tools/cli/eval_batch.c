/* SPDX-License-Identifier: MIT */
/* eval_batch.c: `emgss evaluate --by trial|subject` (each unit on its own, eval_batch.h) and the
 * pooling check of --by pool (CLI). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/eval_batch.h"
#include "evaluate.h"

int cli_eval_prepare(const cli_trial *t, size_t n, emgss_eval_trial **et_out, emgss_real ***emg_out)
{
    emgss_eval_trial *et = calloc(n ? n : 1, sizeof *et);
    emgss_real **emg = calloc(n ? n : 1, sizeof *emg);
    *et_out = NULL;
    *emg_out = NULL;
    if (!et || !emg) goto oom;
    for (size_t i = 0; i < n; i++) {
        if (!(emg[i] = cli_emg_real(&t[i]))) goto oom;
        et[i].emg = emg[i];
        et[i].n_samples = t[i].n_samples;
        et[i].angle_rad = t[i].angle_rad;
        et[i].load_kg = t[i].load_kg;
    }
    *et_out = et;
    *emg_out = emg;
    return 0;
oom:
    cli_error("out of memory");
    cli_eval_prepare_free(et, emg, n);
    return 1;
}

void cli_eval_prepare_free(emgss_eval_trial *et, emgss_real **emg, size_t n)
{
    if (emg) for (size_t i = 0; i < n; i++) free(emg[i]);
    free(emg);
    free(et);
}

long cli_eval_pool_check(const cli_trial *t, const emgss_eval_trial *et, size_t n, const char *unit, char **text)
{
    const unsigned nj = t[0].n_joints;
    double *lo = malloc((n ? n : 1) * CLI_MAX_JOINTS * sizeof *lo), *hi = malloc((n ? n : 1) * CLI_MAX_JOINTS * sizeof *hi);
    long total = 0;
    size_t text_len = 0;
    if (text) *text = NULL;
    if (!lo || !hi) goto oom;
    for (size_t i = 0; i < n; i++)
        for (unsigned j = 0; j < nj; j++)
            if (emgss_eval_angle_range(&et[i], nj, j, &lo[i * nj + j], &hi[i * nj + j]) != EMGSS_OK) goto oom;
    for (unsigned j = 0; j < nj; j++) {
        long pairs = 0;
        size_t a0 = 0, b0 = 0;
        for (size_t a = 0; a < n; a++)
            for (size_t b = a + 1; b < n; b++)
                if (emgss_eval_ranges_disagree(lo[a * nj + j], hi[a * nj + j], lo[b * nj + j], hi[b * nj + j]) && !pairs++) {
                    a0 = a;
                    b0 = b;
                }
        if (!pairs) continue;
        total += pairs;
        const char *jn = t[0].joint_name[j] ? t[0].joint_name[j] : "joint";
        char msg[1024];
        snprintf(msg, sizeof msg, "%s%sthe pooled trials' %s angle ranges disagree (%ld pair(s); e.g. %s %.1f..%.1f deg, "
                 "%s %.1f..%.1f deg: 5-95th percentiles overlapping by less than half the narrower): different "
                 "zeros or signs? One calibration of them all is then wrong; --by trial or --by subject evaluates "
                 "each on its own", unit ? unit : "", unit ? ": " : "", jn, pairs, cli_base_name(t[a0].path),
                 lo[a0 * nj + j] * CLI_R2D, hi[a0 * nj + j] * CLI_R2D, cli_base_name(t[b0].path),
                 lo[b0 * nj + j] * CLI_R2D, hi[b0 * nj + j] * CLI_R2D);
        fprintf(stderr, "emgss: warning: evaluate: %s\n", msg);
        if (text) {
            char *nt = realloc(*text, text_len + strlen(msg) + 11);
            if (!nt) goto oom;
            *text = nt;
            text_len += (size_t)sprintf(nt + text_len, "warning: %s\n", msg);
        }
    }
    free(lo);
    free(hi);
    return total;
oom:
    cli_error("out of memory");
    free(lo);
    free(hi);
    if (text) { free(*text); *text = NULL; }
    return -1;
}

/* The units of a batch: trials in unit order (order[k] indexes t), unit u holding
 * order[first[u] .. first[u + 1]), named name[u]. */
typedef struct batch_units {
    size_t n_units;
    size_t *order, *first;
    const char **name;
} batch_units;

static void units_free(batch_units *u)
{
    free(u->order);
    free(u->first);
    free(u->name);
    u->order = u->first = NULL;
    u->name = NULL;
    u->n_units = 0;
}

/* --by trial: a unit per trial; --by subject: a unit per subject (first appearance order), a
 * trial without one its own unit. 0 or 1 (out of memory, printed). */
static int units_of(const cli_trial *t, size_t n, cli_eval_by by, batch_units *u)
{
    memset(u, 0, sizeof *u);
    if (n == 0) { cli_error("evaluate: no trial"); return 1; }
    const size_t n1 = n ? n : 1;
    u->order = malloc(n1 * sizeof *u->order);
    u->first = malloc((n1 + 1) * sizeof *u->first);
    u->name = malloc(n1 * sizeof *u->name);
    unsigned char *done = calloc(n1, 1);
    if (!u->order || !u->first || !u->name || !done) { free(done); units_free(u); cli_error("out of memory"); return 1; }
    size_t k = 0;
    for (size_t i = 0; i < n; i++) {
        if (done[i]) continue;
        const char *s = by == CLI_BY_SUBJECT ? t[i].subject : NULL;
        u->first[u->n_units] = k;
        u->name[u->n_units++] = s ? s : cli_base_name(t[i].path);
        for (size_t j = i; j < n; j++)
            if (j == i || (s && t[j].subject && !done[j] && !strcmp(s, t[j].subject))) {
                done[j] = 1;
                u->order[k++] = j;
            }
    }
    u->first[u->n_units] = k;
    free(done);
    return 0;
}

typedef struct batch_run {
    batch_units u;
    cli_trial *t;              /* [n] the trials in unit order (shallow copies) */
    emgss_eval_trial *et;      /* [n] in unit order */
    emgss_real **emg;
    emgss_est_cfg *base;       /* [n_units] */
    emgss_eval_unit *unit;     /* [n_units] */
    long *disagree;            /* [n_units] pooling check's pairs */
    size_t n;
    cli_progress_t prog;
    size_t frames_done, units_done;
    double data_s_done;
    const char *kind;          /* "trial" or "subject" */
} batch_run;

static void on_unit(void *user, size_t done, size_t n_units, emgss_status st)
{
    batch_run *b = user;
    const size_t u = done - 1;
    (void)st;
    size_t fl = 1;
    if (emgss_eval_frame_len(&b->base[u], &fl) != EMGSS_OK || fl == 0) fl = 1;
    for (size_t k = b->u.first[u]; k < b->u.first[u + 1]; k++) {
        b->data_s_done += (double)b->t[k].n_samples / b->t[k].fs_hz;
        b->frames_done += b->t[k].n_samples / fl;
    }
    char what[96];
    b->units_done = done;
    snprintf(what, sizeof what, "evaluate (%zu of %zu %ss done)", done, n_units, b->kind);
    cli_progress(&b->prog, what, b->frames_done, b->data_s_done);
}

/* Within a unit's run: its folds and methods (eval.h emgss_eval_step_fn). */
static void on_step(void *user, size_t done, size_t n_steps, unsigned fold, emgss_eval_method m)
{
    batch_run *b = user;
    char text[192];
    snprintf(text, sizeof text, "evaluate: %s %zu of %zu, fold %u, %s (%zu of %zu steps)", b->kind, b->units_done + 1,
             b->u.n_units, fold + 1, emgss_eval_method_name(m), done, n_steps);
    cli_progress_text(&b->prog, text);
}

/* Build the units' trials and configurations (after units_of and the pooled trials' match). 0 or
 * 1 (printed). */
static int batch_setup(const eval_args *a, const cli_trial *t, size_t n, cli_eval_by by, batch_run *b)
{
    const size_t nu = b->u.n_units; /* >= 1: n >= 1 */
    if (nu == 0) return 1;
    b->n = n;
    b->kind = by == CLI_BY_SUBJECT ? "subject" : "trial";
    b->t = malloc((n ? n : 1) * sizeof *b->t);
    b->base = malloc((nu ? nu : 1) * sizeof *b->base);
    b->unit = calloc(nu ? nu : 1, sizeof *b->unit);
    b->disagree = calloc(nu ? nu : 1, sizeof *b->disagree);
    if (!b->t || !b->base || !b->unit || !b->disagree) { cli_error("out of memory"); return 1; }
    for (size_t k = 0; k < n; k++) b->t[k] = t[b->u.order[k]];
    if (cli_eval_prepare(b->t, n, &b->et, &b->emg)) return 1;
    for (size_t u = 0; u < nu; u++) {
        const size_t f = b->u.first[u], m = b->u.first[u + 1] - f;
        if (a->eo.split == EMGSS_EVAL_SPLIT_TRIALS && m < 2) {
            cli_error("evaluate: --split trials needs at least 2 trials per unit, and %s %s has 1 (--by %s)", b->kind,
                      b->u.name[u], cli_eval_by_name(by));
            return 1;
        }
        if (cli_base_cfg(&b->t[f], a->mo.map, a->mo.wc_window, a->mo.input, &b->base[u])) return 1;
        b->unit[u].base = &b->base[u];
        b->unit[u].trials = &b->et[f];
        b->unit[u].n_trials = m;
        if (m > 1 && (b->disagree[u] = cli_eval_pool_check(&b->t[f], &b->et[f], m, b->u.name[u], NULL)) < 0) return 1;
    }
    return 0;
}

static void batch_free(batch_run *b)
{
    cli_eval_prepare_free(b->et, b->emg, b->n);
    free(b->t);
    free(b->base);
    free(b->unit);
    free(b->disagree);
    units_free(&b->u);
}

/* One row of the text table: name, then per method that ran anywhere its score (a dash where
 * it did not run in this unit). */
static void text_row(const char *name, const emgss_eval_batch *eb, const int *ran_here, const double *rmse,
                     const double *cc, size_t stride)
{
    printf("%-28.28s", name);
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
        if (!eb->ran[m]) continue;
        if (!ran_here[m]) printf("   %14s", "-");
        else printf("   %6.2f / %5.3f", rmse[(size_t)m * stride] * CLI_R2D, cc[(size_t)m * stride]);
    }
    putchar('\n');
}

static void text_joint(const batch_run *b, const emgss_eval_batch *eb, const char *jname, unsigned j)
{
    const unsigned nj = eb->n_joints;
    printf("\n%s: RMSE (deg) / CC per %s\n%-28s", jname, b->kind, b->kind);
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
        if (eb->ran[m]) printf(" %15s", emgss_eval_method_name((emgss_eval_method)m));
    putchar('\n');
    for (size_t u = 0; u < eb->n_units; u++) {
        const emgss_eval_result *r = &eb->unit[u];
        if (eb->status[u] != EMGSS_OK) {
            printf("%-28.28s   failed: %s (see the messages above)\n", b->u.name[u], emgss_status_str(eb->status[u]));
            continue;
        }
        const size_t at = u * EMGSS_EVAL_N_METHODS * nj + j;
        text_row(b->u.name[u], eb, r->ran, eb->rmse_rad + at, eb->cc + at, nj);
        if (r->n_trials < 2) continue;
        for (size_t i = 0; i < r->n_trials; i++) {
            double rm[EMGSS_EVAL_N_METHODS], cc[EMGSS_EVAL_N_METHODS];
            char nm[64];
            for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
                rm[m] = r->trial[i].score[m][j].rmse_rad;
                cc[m] = r->trial[i].score[m][j].cc;
            }
            snprintf(nm, sizeof nm, "  %s", cli_base_name(b->t[b->u.first[u] + i].path));
            text_row(nm, eb, r->ran, rm, cc, 1);
        }
    }
    char label[64];
    snprintf(label, sizeof label, "mean +- sd (%zu %ss)", eb->n_units - eb->n_failed, b->kind);
    for (int what = 0; what < 2; what++) {
        printf(what ? "\n%-28s" : "%-28s", what ? "CC mean +- sd" : label);
        for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++) {
            if (!eb->ran[m]) continue;
            const emgss_eval_summary *s = &eb->summary[m][j];
            printf(what ? "   %6.3f " : "   %6.2f ", what ? s->cc_mean : s->rmse_mean_rad * CLI_R2D);
            cli_eval_print_spread(what ? s->cc_sd : s->rmse_sd_rad * CLI_R2D, what ? 5 : 4, what ? 3 : 2);
        }
    }
    putchar('\n');
    for (int m = 0; m < EMGSS_EVAL_N_METHODS; m++)
        if (eb->ran[m] && eb->summary[m][j].n < eb->n_units - eb->n_failed)
            printf("note: %s is summarised over the %zu of %zu %ss where it ran\n",
                   emgss_eval_method_name((emgss_eval_method)m), eb->summary[m][j].n, eb->n_units - eb->n_failed,
                   b->kind);
}

static const emgss_eval_result *first_ok(const emgss_eval_batch *eb, size_t *u_out)
{
    for (size_t u = 0; u < eb->n_units; u++)
        if (eb->status[u] == EMGSS_OK) { *u_out = u; return &eb->unit[u]; }
    *u_out = 0;
    return NULL;
}

/* 0 or 1 (out of memory, printed) */
static int print_text(const eval_args *a, const batch_run *b, const emgss_eval_batch *eb, const char *const *jname)
{
    size_t u0;
    const emgss_eval_result *r0 = first_ok(eb, &u0);
    printf("emgss evaluate: %zu trial(s)", b->n);
    if (!strcmp(b->kind, "subject")) printf(" of %zu subject(s)", eb->n_units);
    printf(", each %s evaluated on its own (--by %s), %u folds, split %s, init %s\n", b->kind, b->kind, r0->n_folds,
           r0->split == EMGSS_EVAL_SPLIT_TRIALS ? "trials" : "blocks",
           r0->init == EMGSS_EVAL_INIT_MEASURED ? "measured" : "prior");
    for (size_t u = 0; u < eb->n_units; u++)
        if (b->disagree[u])
            printf("warning: %s %s: its trials' angle ranges disagree (%ld pair(s); see stderr)\n", b->kind,
                   b->u.name[u], b->disagree[u]);
    for (unsigned j = 0; j < eb->n_joints; j++) {
        text_joint(b, eb, jname[j], j);
        for (size_t u = 0; a->blocks && u < eb->n_units; u++) {
            if (eb->status[u] != EMGSS_OK) continue;
            emgss_eval_block *bs = cli_eval_block_table(&eb->unit[u]);
            if (!bs) { cli_error("out of memory"); return 1; }
            cli_eval_text_blocks(&eb->unit[u], b->t + b->u.first[u], bs, jname[j], j);
            free(bs);
        }
    }
    cli_eval_explain(eb->ran, r0, &b->base[u0], !strcmp(b->kind, "subject") ? "subjects" : "trials");
    if (!strcmp(b->kind, "subject"))
        printf("          A subject's trials are calibrated together; its row is the mean of its trials' RMSE and CC.\n");
    return 0;
}

static void json_unit_scores(const emgss_eval_batch *eb, size_t u, const char *const *jname)
{
    const unsigned nj = eb->n_joints;
    fputs(",\"joints\":{", stdout);
    for (unsigned j = 0; j < nj; j++) {
        cli_eval_json_joint_open(j, jname);
        for (int m = 0, first = 1; m < EMGSS_EVAL_N_METHODS; m++) {
            if (!eb->unit[u].ran[m]) continue;
            const size_t at = (u * EMGSS_EVAL_N_METHODS + (size_t)m) * nj + j;
            cli_eval_json_method_open(&first, m);
            cli_eval_json_num(eb->rmse_rad[at] * CLI_R2D);
            fputs(",\"cc\":", stdout);
            cli_eval_json_num(eb->cc[at]);
            fputs("}", stdout);
        }
        fputs("}", stdout);
    }
    fputs("}", stdout);
}

static void json_summary(const emgss_eval_batch *eb, const char *const *jname)
{
    fputs(",\n\"summary\":{", stdout);
    for (unsigned j = 0; j < eb->n_joints; j++) {
        cli_eval_json_joint_open(j, jname);
        for (int m = 0, first = 1; m < EMGSS_EVAL_N_METHODS; m++) {
            if (!eb->ran[m]) continue;
            const emgss_eval_summary *s = &eb->summary[m][j];
            cli_eval_json_method_open(&first, m);
            fputs("{\"mean\":", stdout);
            cli_eval_json_num(s->rmse_mean_rad * CLI_R2D);
            fputs(",\"sd\":", stdout);
            cli_eval_json_num(s->rmse_sd_rad * CLI_R2D);
            fputs("},\"cc\":{\"mean\":", stdout);
            cli_eval_json_num(s->cc_mean);
            fputs(",\"sd\":", stdout);
            cli_eval_json_num(s->cc_sd);
            printf("},\"n_units\":%zu}", s->n);
        }
        fputs("}", stdout);
    }
    fputs("}", stdout);
}

/* 0 or 1 (out of memory, printed) */
static int print_json(const eval_args *a, const batch_run *b, const emgss_eval_batch *eb, const char *const *jname,
                      cli_eval_by by)
{
    size_t u0;
    const emgss_eval_result *r0 = first_ok(eb, &u0);
    cli_eval_json_head(a, by);
    printf("\"protocol\":{\"by\":\"%s\",\"n_units\":%zu,\"n_failed\":%zu,\"folds\":%u,\"split\":\"%s\",\"init\":\"%s\","
           "\"frame_s\":%g,\"fs_hz\":%g,\"n_trials\":%zu,\"guard_frames_after\":%zu,\"guard_frames_before\":%zu,"
           "\"skipped_start_frames\":%zu},\n\"units\":[",
           cli_eval_by_name(by), eb->n_units, eb->n_failed, r0->n_folds,
           r0->split == EMGSS_EVAL_SPLIT_TRIALS ? "trials" : "blocks",
           r0->init == EMGSS_EVAL_INIT_MEASURED ? "measured" : "prior", b->base[u0].frame_s, b->base[u0].fs_hz, b->n,
           r0->guard.after, r0->guard.before, r0->guard.skip_start);
    for (size_t u = 0; u < eb->n_units; u++) {
        const emgss_eval_result *r = &eb->unit[u];
        const size_t f = b->u.first[u], m = b->u.first[u + 1] - f;
        printf("%s\n{\"unit\":", u ? "," : "");
        cli_json_str(stdout, b->u.name[u]);
        printf(",\"n_trials\":%zu,\"status\":", m);
        cli_json_str(stdout, emgss_status_str(eb->status[u]));
        printf(",\"range_disagreements\":%ld", b->disagree[u]);
        if (eb->status[u] != EMGSS_OK) {
            fputs(",\"files\":[", stdout);
            for (size_t i = 0; i < m; i++) {
                if (i) putchar(',');
                cli_json_str(stdout, b->t[f + i].path);
            }
            fputs("]}", stdout);
            continue;
        }
        printf(",\"loads_differ\":%s", r->loads_differ ? "true" : "false");
        json_unit_scores(eb, u, jname);
        emgss_eval_block *bs = a->blocks ? cli_eval_block_table(r) : NULL;
        if (a->blocks && !bs) { cli_error("out of memory"); return 1; }
        fputs(",\"trials\":[", stdout);
        for (size_t i = 0; i < r->n_trials; i++) {
            fputs(i ? ",\n" : "\n", stdout);
            cli_eval_json_trial(r, i, b->t + f, bs, jname);
        }
        free(bs);
        putchar(']');
        cli_eval_json_fold_notes(r);
        putchar('}');
    }
    putchar(']');
    json_summary(eb, jname);
    fputs("}\n", stdout);
    return 0;
}

int cli_eval_batch(const eval_args *a, cli_trial *t, size_t n, cli_eval_by by)
{
    batch_run b;
    emgss_eval_batch eb;
    memset(&b, 0, sizeof b);
    memset(&eb, 0, sizeof eb);
    int rc = 1;
    if (a->dump) {
        cli_error("evaluate: --dump writes one evaluation: give it with --by pool, or evaluate the trial alone");
        return 1;
    }
    if (by == CLI_BY_SUBJECT) {
        size_t k = 0;
        while (k < n && !t[k].subject) k++;
        if (k == n)
            fprintf(stderr, "emgss: note: evaluate: --by subject: no trial has a subject (a manifest column "
                    "`subject`): each trial is its own subject\n");
    }
    if (units_of(t, n, by, &b.u)) goto done;
    /* a subject's trials are pooled: their channels by name, in t (batch_setup copies them) */
    for (size_t u = 0; u < b.u.n_units; u++)
        if (cli_match_pooled(t, b.u.order + b.u.first[u], b.u.first[u + 1] - b.u.first[u])) goto done;
    if (batch_setup(a, t, n, by, &b)) goto done;
    emgss_eval_opts eo = a->eo;
    eo.irl = a->mo.irl;
    eo.progress = on_step;
    eo.progress_user = &b;
    cli_progress_start(&b.prog);
    emgss_status st = emgss_eval_batch_run(b.unit, b.u.n_units, &eo, on_unit, &b, &eb);
    cli_progress_end(&b.prog);
    for (size_t u = 0; st == EMGSS_OK && u < eb.n_units; u++) {
        cli_eval_fold_notes(&eb.unit[u], b.u.name[u]);
        if (eb.status[u] == EMGSS_OK) continue;
        if (eb.unit[u].failed_fold)
            cli_error("evaluate: %s %s: fold %u failed (%s: %s); it is not in the summary", b.kind, b.u.name[u],
                      eb.unit[u].failed_fold, emgss_eval_method_name(eb.unit[u].failed_method),
                      emgss_status_str(eb.status[u]));
        else
            cli_error("evaluate: %s %s: %s; it is not in the summary", b.kind, b.u.name[u], emgss_status_str(eb.status[u]));
    }
    if (st != EMGSS_OK) {
        if (st == EMGSS_ENOMEM) cli_error("out of memory");
        else cli_error("evaluate: every %s failed (%s)", b.kind, emgss_status_str(st));
        goto done;
    }
    const char *jname[CLI_MAX_JOINTS];
    for (unsigned j = 0; j < eb.n_joints; j++) jname[j] = t[0].joint_name[j] ? t[0].joint_name[j] : "joint";
    if (a->json ? print_json(a, &b, &eb, jname, by) : print_text(a, &b, &eb, jname)) goto done;
    rc = eb.n_failed ? 1 : 0;
done:
    emgss_eval_batch_free(&eb);
    batch_free(&b);
    return rc;
}
