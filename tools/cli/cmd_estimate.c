/* SPDX-License-Identifier: MIT */
/* cmd_estimate.c: `emgss estimate --model MODEL TRIAL -o OUT.csv [--plot OUT.svg]`. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "emgss/calib.h"
#include "emgss/eval.h"
#include "emgss/model_file.h"
#include "fit.h"
#include "plot.h"
#include "trial_id.h"

static const char help_head[] =
    "usage: emgss estimate --model MODEL TRIAL [trial options] [--init prior|measured]\n"
    "                      -o OUT.csv|OUT.sto [--plot OUT.svg]\n"
    "\n"
    "Runs TRIAL through the streaming estimator exactly as firmware would (causal, frame by\n"
    "frame) and writes per frame: time_s, then per joint <j>_angle_deg, <j>_vel_deg_s,\n"
    "<j>_angle_sd_deg, <j>_vel_sd_deg_s, then ch_in_use (bit mask) and flags (see\n"
    "docs/estimator.md), then, when the trial has a measured angle, per joint\n"
    "<j>_measured_deg (its mean over the frame) and a summary on stderr: RMSE and CC per\n"
    "joint over the frames evaluate scores (the first ones, while the read-out's history\n"
    "fills, are not). --plot draws it all as SVG, one panel per joint. -o OUT.sto writes an\n"
    "OpenSim .sto (tab-separated, `time` first). The load is --load, else the manifest's or\n"
    "the header's load_kg=; the EMG columns are matched to the model's channel names;\n"
    "--angle-sign / --angle-offset are undone in the output.\n\n";

#define R2D 57.29577951308232
enum { BLOCK_FRAMES = 100, N_SLOTS = 3 };

typedef struct est_args {
    cli_trial_opts to;
    const char *model, *out, *plot, *file;
    int init_measured;
} est_args;

/* 0 parsed, 1 --help printed, 2 usage error, 3 an output path cannot be written (printed). */
static int parse_args(int argc, char **argv, est_args *a)
{
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        int used = 0;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) { fputs(help_head, stdout); fputs(cli_trial_help, stdout); return 1; }
        if (!strcmp(o, "-o") || !strcmp(o, "--model") || !strcmp(o, "--plot") || !strcmp(o, "--init")) {
            if (!val) { cli_error("%s needs a value", o); return 2; }
            if (!strcmp(o, "-o")) a->out = val;
            else if (!strcmp(o, "--model")) a->model = val;
            else if (!strcmp(o, "--plot")) a->plot = val;
            else if (!strcmp(val, "measured")) a->init_measured = 1;
            else if (!strcmp(val, "prior")) a->init_measured = 0;
            else { cli_error("--init: '%s' is not prior or measured", val); return 2; }
            i++;
            continue;
        }
        if (cli_parse_trial_opt(o, val, &a->to, &used)) return 2;
        if (used) { i += used - 1; continue; }
        if (o[0] == '-' && o[1]) { cli_error("estimate: unknown option '%s' (see emgss estimate --help)", o); return 2; }
        if (a->file) { cli_error("estimate: one TRIAL at a time ('%s' and '%s')", a->file, o); return 2; }
        a->file = o;
    }
    if (!a->model || !a->file || !a->out) { cli_error("estimate: give --model MODEL TRIAL -o OUT.csv"); return 2; }
    if (cli_check_out("-o", a->out) || (a->plot && cli_check_out("--plot", a->plot))) return 3;
    return 0;
}

/* One block of input rows (BLOCK_FRAMES frames; fewer only at the end of the input), as the
 * reader filled it. */
typedef struct est_blk {
    emgss_real *emg;           /* [BLOCK_FRAMES fl n_ch] */
    double *ang;               /* [BLOCK_FRAMES fl CLI_MAX_JOINTS] the rows' angles, rad (NaN: none) */
    size_t rows;
    int failed;                /* the input failed after these rows: err, not printed yet */
    emgss_io_err err;
    double fs_hz;              /* streaming: the rate the rows read so far show (0: none) */
    const char *fs_from;       /* where fs_hz comes from */
} est_blk;

/* Streaming input is parsed by a reader thread into a ring of N_SLOTS blocks while this thread
 * estimates and writes: slot (k mod N_SLOTS) holds block k; blocks [tail, head) are filled. */
typedef struct est_ring {
    est_blk slot[N_SLOTS];
    pthread_t th;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    size_t head, tail;
    int threaded, stop;        /* stop: the estimator is done, the reader ends at its next block */
} est_ring;

/* The run's state: the estimator, the input (streamed rows or a loaded trial), the blocks. */
typedef struct est_run {
    const est_args *a;
    emgss_est_cfg *cfg;
    emgss_est *est;
    emgss_real *buf;           /* estimator buffer */
    est_ring q;
    double *meas_blk;          /* the block's frame-mean angles [BLOCK_FRAMES CLI_MAX_JOINTS] */
    emgss_est_out *o;          /* [BLOCK_FRAMES] */
    size_t fl, n_ang, row_total, nf;
    int streaming;
    cli_stream st;
    cli_trial *t;
    size_t nt;
    const char *const *jnames;
    double *keep_est, *keep_meas, *keep_sd; /* per frame [nf n_joints], deg: --plot only */
    size_t keep_cap;
    size_t skip;                /* frames not scored (emgss_eval_guard_of: as evaluate scores) */
    emgss_eval_score_acc score[CLI_MAX_JOINTS]; /* running scores (deg): memory flat without --plot */
    emgss_model_names *mnames;  /* the model's stored channel / joint names */
    const char *const *cnames;  /* the trial's angle column names (NULL entries: none) */
    const char *ojn[CLI_MAX_JOINTS]; /* output joint names */
    double osign[CLI_MAX_JOINTS], ooff_deg[CLI_MAX_JOINTS]; /* --angle-sign / -offset, undone on output */
    char delim;                 /* ',' CSV, '\t' .sto */
    cli_trial_id id;           /* of the EMG rows read: in-sample when the model lists it */
    char sample_note[384];     /* in-sample or not, for the summary */
    char sample_short[128];    /* ... and its short form, for the plot */
} est_run;

/* The model (names, --load). 0 or 1 (printed). */
static int run_setup(est_run *r)
{
    emgss_io_err err;
    if (!(r->cfg = malloc(sizeof *r->cfg)) || !(r->mnames = malloc(sizeof *r->mnames))) {
        cli_error("out of memory");
        return 1;
    }
    if (emgss_model_read_names(r->a->model, r->cfg, r->mnames, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    if (r->a->to.has_load) r->cfg->load_kg = r->a->to.load_kg;
    return cli_model_check(r->a->model, r->cfg);
}

/* The estimator (at the trial's load, apply_load) and the block buffers. 0 or 1 (printed). */
static int run_init(est_run *r)
{
    if (cli_model_check(r->a->model, r->cfg)) return 1;
    size_t bl = emgss_est_buf_len(r->cfg);
    r->est = malloc(sizeof *r->est);
    r->buf = malloc((bl ? bl : 1) * sizeof *r->buf);
    if (!r->est || !r->buf) { cli_error("out of memory"); return 1; }
    if (emgss_est_init(r->est, r->cfg, r->buf, bl) != EMGSS_OK) { cli_error("%s: model rejected by the estimator", r->a->model); return 1; }
    r->fl = r->est->frame_len;
    const size_t n_ang = BLOCK_FRAMES * r->fl * CLI_MAX_JOINTS;
    for (int k = 0; k < N_SLOTS; k++) {
        est_blk *b = &r->q.slot[k];
        b->emg = malloc(BLOCK_FRAMES * r->fl * r->cfg->n_ch * sizeof *b->emg);
        b->ang = malloc(n_ang * sizeof *b->ang);
        if (!b->emg || !b->ang) { cli_error("out of memory"); return 1; }
        for (size_t i = 0; i < n_ang; i++) b->ang[i] = CLI_NAN;
    }
    r->meas_blk = malloc(BLOCK_FRAMES * CLI_MAX_JOINTS * sizeof *r->meas_blk);
    r->o = malloc(BLOCK_FRAMES * sizeof *r->o);
    if (!r->meas_blk || !r->o) { cli_error("out of memory"); return 1; }
    return 0;
}

/* The trial's measured joints jn[n] (angle columns cn[n]) against the model's stored joint
 * names, by name (cli_match_joints): perm as it fills it (identity when the model stores none
 * or the trial has more angle columns than the model joints). 0 or 1 (printed). */
static int joints_of_model(const est_run *r, char *const *jn, char *const *cn, unsigned n, unsigned *perm)
{
    const char *ref[CLI_MAX_JOINTS];
    const unsigned nj = r->mnames->n_joints;
    char what[EMGSS_IO_PATH_MAX + 16];
    for (unsigned j = 0; j < CLI_MAX_JOINTS; j++) perm[j] = j;
    if (nj == 0 || nj != r->cfg->n_joints || n == 0 || n > nj) return 0;
    for (unsigned j = 0; j < nj; j++) ref[j] = r->mnames->joint[j];
    snprintf(what, sizeof what, "the model %s", r->a->model);
    return cli_match_joints(r->a->file, what, "the model's", ref, nj, jn, cn, n, perm);
}

/* Rows stream from the file in blocks of 1 s: memory does not grow with the file (only --plot
 * and the scores of a trial with a measured angle keep three values per frame and joint). --angles and manifests load the trial first. The rate is --fs,
 * else the time column, else the header, else (the file states none) the model's; any other
 * than the model's is an error. 0 or 1 (printed). */
static int open_input(est_run *r)
{
    cli_trial_opts to = r->a->to;
    const emgss_est_cfg *cfg = r->cfg;
    to.model_fs_hz = cli_model_row_hz(cfg);
    r->streaming = !to.angles_file && !cli_is_manifest(r->a->file);
    if (r->streaming) {
        if (cli_stream_open(r->a->file, &to, &r->st)) { r->streaming = 0; return 1; }
        if (r->st.n_emg != cfg->n_ch) { cli_error("%s has %zu EMG channels, the model %u", r->a->file, r->st.n_emg, cfg->n_ch); return 1; }
        unsigned perm[EMGSS_EST_MAX_CH];
        if (cli_match_channels(r->a->file, r->a->model, r->st.ch_name, cfg->n_ch, r->mnames, perm))
            return 1;
        cli_stream_permute(&r->st, perm);
        if (joints_of_model(r, r->st.joint_name, r->st.coord_name, (unsigned)r->st.n_ang, perm)) return 1;
        cli_stream_permute_joints(&r->st, perm);
        r->n_ang = r->st.n_ang;
        r->jnames = (const char *const *)r->st.joint_name;
        r->cnames = (const char *const *)r->st.coord_name;
        return 0;
    }
    char *files[1] = {(char *)r->a->file};
    if (cli_load_trials(files, 1, &to, &r->t, &r->nt)) return 1;
    if (r->t[0].n_ch != cfg->n_ch) {
        cli_error("%s: %u EMG channels, the model %s wants %u", r->a->file, r->t[0].n_ch, r->a->model, cfg->n_ch);
        return 1;
    }
    unsigned perm[EMGSS_EST_MAX_CH];
    if (cli_match_channels(r->a->file, r->a->model, r->t[0].ch_name, cfg->n_ch, r->mnames, perm) ||
        cli_trial_permute(&r->t[0], perm))
        return 1;
    const unsigned n_ang = r->t[0].angle_rad ? r->t[0].n_joints : 0;
    if (joints_of_model(r, r->t[0].joint_name, r->t[0].coord_name, n_ang, perm)) return 1;
    if (n_ang) cli_trial_permute_joints(&r->t[0], perm);
    r->n_ang = n_ang;
    r->jnames = (const char *const *)r->t[0].joint_name;
    r->cnames = (const char *const *)r->t[0].coord_name;
    return cli_check_rate(r->a->file, r->t[0].fs_hz, r->t[0].fs_from, r->a->model, to.model_fs_hz);
}

/* Streaming: the rate the rows read up to block b show (--fs, time column, header) against the
 * model's. 0 or 1 (printed). */
static int stream_rate_ok(const est_run *r, const est_blk *b)
{
    if (b->fs_hz == 0) return 0; /* the file states none: the model's */
    return cli_check_rate(r->a->file, b->fs_hz, b->fs_from, r->a->model, cli_model_row_hz(r->cfg));
}

/* The load: --load (set before init), else the manifest's or the file header's; a
 * load-dependent model given none is warned about. 0 or 1 (printed). */
static int apply_load(est_run *r)
{
    if (r->a->to.has_load) return 0;
    double kg = 0;
    const char *from = NULL;
    if (r->streaming && r->st.r.header_load_kg == -2) {
        cli_error("%s: the header states different loads (load_kg=): give --load KG", r->a->file);
        return 1;
    }
    if (r->streaming && r->st.r.header_load_kg >= 0) { kg = r->st.r.header_load_kg; from = "its header"; }
    if (!r->streaming) { kg = r->t[0].load_kg; from = r->t[0].load_from; }
    cli_model_load(r->a->file, r->a->model, r->cfg, kg, from); /* before the estimator starts */
    return 0;
}

/* Output joint names (the trial's, else the model's, else knee / ankle) and the angle
 * conventions to undo. 0 or 1 (printed). */
static int output_names(est_run *r)
{
    const char *cn[CLI_MAX_JOINTS] = {NULL};
    for (unsigned j = 0; j < r->cfg->n_joints; j++) {
        r->ojn[j] = j < r->n_ang && r->jnames[j] ? r->jnames[j]
                    : j < r->mnames->n_joints ? r->mnames->joint[j] : (j == 0 ? "knee" : "ankle");
        cn[j] = j < r->n_ang && r->cnames ? r->cnames[j] : NULL;
    }
    r->delim = emgss_io_is_sto_path(r->a->out) ? '\t' : ',';
    return cli_angle_conv(&r->a->to, r->a->file, r->ojn, cn, r->cfg->n_joints, r->osign, r->ooff_deg);
}

/* The file's own name for joint j's angle column when it is not JOINT_angle_deg/_rad
 * (OpenSim's knee_angle_r), else NULL. */
static const char *coord_of(const est_run *r, unsigned j)
{
    const char *c = j < r->n_ang && r->cnames ? r->cnames[j] : NULL;
    size_t n = c ? strlen(c) : 0;
    if (!c || !*c || (n > 4 && (!strcmp(c + n - 4, "_deg") || !strcmp(c + n - 4, "_rad")))) return NULL;
    return c;
}

/* Output name of joint j (output_names). */
static const char *joint_name(const est_run *r, unsigned j) { return r->ojn[j]; }

/* Joints with a measured angle in the trial (the first n_meas of the model's). */
static unsigned n_meas(const est_run *r)
{
    return r->n_ang < r->cfg->n_joints ? (unsigned)r->n_ang : r->cfg->n_joints;
}

static void write_header(const est_run *r, emgss_io_writer *w)
{
    const char d[2] = {r->delim, '\0'};
    if (r->delim == '\t') {
        emgss_io_writer_sto_header(w, cli_base_name(r->a->file), 1 + 4u * r->cfg->n_joints + 2 + n_meas(r), 1);
    }
    emgss_io_writer_puts(w, r->delim == '\t' ? "time" : "time_s");
    for (unsigned j = 0; j < r->cfg->n_joints; j++) {
        const char *co = coord_of(r, j), *jn = co ? co : joint_name(r, j);
        const char *suf[] = {co ? "" : "_angle_deg", "_vel_deg_s", "_angle_sd_deg", "_vel_sd_deg_s"};
        for (int sfx = 0; sfx < 4; sfx++) { emgss_io_writer_puts(w, d); emgss_io_writer_puts(w, jn); emgss_io_writer_puts(w, suf[sfx]); }
    }
    emgss_io_writer_puts(w, d);
    emgss_io_writer_puts(w, "ch_in_use");
    emgss_io_writer_puts(w, d);
    emgss_io_writer_puts(w, "flags");
    for (unsigned j = 0; j < n_meas(r); j++) {
        const char *co = coord_of(r, j);
        emgss_io_writer_puts(w, d);
        emgss_io_writer_puts(w, co ? co : joint_name(r, j));
        emgss_io_writer_puts(w, co ? "_measured" : "_measured_deg");
    }
    emgss_io_writer_puts(w, "\n");
}

/* Fill block b with up to BLOCK_FRAMES frames of rows (b->rows); a failed input sets b->failed
 * with its message in b->err. Touches only b and the input (r->st or r->t, r->row_total), so
 * it may run on the reader thread. */
static void fill_block(est_run *r, est_blk *b)
{
    const unsigned nch = r->cfg->n_ch;
    double e[EMGSS_EST_MAX_CH], a[CLI_MAX_JOINTS];
    for (unsigned j = 0; j < CLI_MAX_JOINTS; j++) a[j] = CLI_NAN; /* what no row gave */
    size_t rows = 0;
    b->failed = 0;
    while (rows < BLOCK_FRAMES * r->fl) {
        int got;
        if (r->streaming) {
            if ((got = cli_stream_read(&r->st, e, a, &b->err)) < 0) { b->failed = 1; break; }
        } else if ((got = r->row_total + rows < r->t[0].n_samples)) {
            size_t k = r->row_total + rows;
            for (unsigned c = 0; c < nch; c++) e[c] = r->t[0].emg[k * nch + c];
            for (size_t j = 0; j < r->n_ang; j++) a[j] = r->t[0].angle_rad[k * r->n_ang + j];
        }
        if (!got) break;
        cli_trial_id_row(&r->id, e, nch);
        for (unsigned c = 0; c < nch; c++) b->emg[rows * nch + c] = (emgss_real)e[c];
        for (size_t j = 0; j < r->n_ang; j++) b->ang[rows * CLI_MAX_JOINTS + j] = a[j];
        rows++;
    }
    b->rows = rows;
    r->row_total += rows;
    b->fs_hz = r->streaming ? cli_stream_fs(&r->st, &b->fs_from) : 0;
}

/* The reader thread: fills the ring's free slots until the input ends or fails, or stop. */
static void *reader_main(void *arg)
{
    est_run *r = arg;
    est_ring *q = &r->q;
    for (int last = 0; !last;) {
        pthread_mutex_lock(&q->mu);
        while (q->head - q->tail == N_SLOTS && !q->stop) pthread_cond_wait(&q->cv, &q->mu);
        est_blk *b = q->stop ? NULL : &q->slot[q->head % N_SLOTS];
        pthread_mutex_unlock(&q->mu);
        if (!b) break;
        fill_block(r, b);
        last = b->failed || b->rows < BLOCK_FRAMES * r->fl;
        pthread_mutex_lock(&q->mu);
        q->head++;
        pthread_cond_broadcast(&q->cv);
        pthread_mutex_unlock(&q->mu);
    }
    return NULL;
}

/* Streaming: start the reader thread (when it cannot start, blocks are read in turn). */
static void ring_start(est_run *r)
{
    est_ring *q = &r->q;
    if (!r->streaming || pthread_mutex_init(&q->mu, NULL) != 0) return;
    if (pthread_cond_init(&q->cv, NULL) != 0) { pthread_mutex_destroy(&q->mu); return; }
    q->threaded = pthread_create(&q->th, NULL, reader_main, r) == 0;
    if (!q->threaded) { pthread_cond_destroy(&q->cv); pthread_mutex_destroy(&q->mu); }
}

/* The next block in input order: the reader thread's, or read now. */
static est_blk *ring_next(est_run *r)
{
    est_ring *q = &r->q;
    if (!q->threaded) {
        fill_block(r, &q->slot[0]);
        return &q->slot[0];
    }
    pthread_mutex_lock(&q->mu);
    while (q->head == q->tail) pthread_cond_wait(&q->cv, &q->mu);
    est_blk *b = &q->slot[q->tail % N_SLOTS];
    pthread_mutex_unlock(&q->mu);
    return b;
}

/* Block ring_next gave is used up: its slot goes back to the reader. */
static void ring_release(est_ring *q)
{
    if (!q->threaded) return;
    pthread_mutex_lock(&q->mu);
    q->tail++;
    pthread_cond_broadcast(&q->cv);
    pthread_mutex_unlock(&q->mu);
}

/* Stop the reader thread (it ends after the block it is filling) and wait for it. */
static void ring_stop(est_ring *q)
{
    if (!q->threaded) return;
    pthread_mutex_lock(&q->mu);
    q->stop = 1;
    pthread_cond_broadcast(&q->cv);
    pthread_mutex_unlock(&q->mu);
    pthread_join(q->th, NULL);
    pthread_cond_destroy(&q->cv);
    pthread_mutex_destroy(&q->mu);
    q->threaded = 0;
}

/* Start from the measured angle of the first frame (the paper's protocol). */
static void init_measured(est_run *r, const est_blk *b)
{
    emgss_real x[EMGSS_UKF_MAX_N];
    memcpy(x, r->cfg->x0, sizeof x);
    for (unsigned j = 0; j < r->cfg->n_joints && j < r->n_ang; j++) {
        double m = 0;
        size_t n = 0;
        for (size_t i = 0; i < r->fl; i++) {
            const double v = b->ang[i * CLI_MAX_JOINTS + j];
            if (isfinite(v)) { m += v; n++; }
        }
        if (n) x[3 * j + 2] = (emgss_real)(m / (double)n); /* a gap: the prior's angle */
    }
    (void)emgss_est_set_state(r->est, x, NULL);
}

static void write_rows(const est_run *r, emgss_io_writer *w, size_t got)
{
    char line[1024];
    for (size_t k = 0; k < got; k++) {
        const emgss_est_out *o = &r->o[k];
        char *p = line;
        p += emgss_io_fmt_g(p, (double)(r->nf + k + 1) * r->cfg->frame_s, 9);
        for (unsigned j = 0; j < r->cfg->n_joints; j++) {
            /* --angle-sign / --angle-offset undone: the file's convention */
            double v[4] = {((double)o->angle_rad[j] * R2D - r->ooff_deg[j]) * r->osign[j],
                           (double)o->vel_rad_s[j] * r->osign[j] * R2D, sqrt((double)o->angle_var[j]) * R2D,
                           sqrt((double)o->vel_var[j]) * R2D};
            for (int sfx = 0; sfx < 4; sfx++) { *p++ = r->delim; p += emgss_io_fmt_g(p, v[sfx], 7); }
        }
        p += snprintf(p, 64, "%c%lu%c%u", r->delim, (unsigned long)o->ch_in_use, r->delim, (unsigned)o->flags);
        for (unsigned j = 0; j < n_meas(r); j++) {
            const double m = r->meas_blk[k * CLI_MAX_JOINTS + j];
            *p++ = r->delim;
            if (isfinite(m)) p += emgss_io_fmt_g(p, (m * R2D - r->ooff_deg[j]) * r->osign[j], 7); /* a gap: empty, as read */
        }
        *p++ = '\n';
        emgss_io_writer_write(w, line, (size_t)(p - line));
    }
}

/* *p grown to n doubles (never a zero-size realloc, which may free); *p kept on failure. */
static int grow(double **p, size_t n)
{
    double *q = realloc(*p, (n ? n : 1) * sizeof *q);
    if (!q) return 1;
    *p = q;
    return 0;
}

/* The scores: add the block's scored frames (estimate against the frame-mean measured angle,
 * deg); --plot: keep the estimate, its SD and the measured angle. 0 or 1. */
static int keep_append(est_run *r, size_t got)
{
    const unsigned nj = r->cfg->n_joints;
    for (size_t k = 0; k < got; k++)
        for (unsigned j = 0; r->nf + k >= r->skip && j < n_meas(r); j++)
            emgss_eval_score_add(&r->score[j], ((double)r->o[k].angle_rad[j] * R2D - r->ooff_deg[j]) * r->osign[j],
                                 (r->meas_blk[k * CLI_MAX_JOINTS + j] * R2D - r->ooff_deg[j]) * r->osign[j]);
    if (!r->a->plot) return 0;
    if (r->nf + got > r->keep_cap) {
        r->keep_cap = 2 * (r->nf + got) + 1024;
        const size_t n = r->keep_cap * nj;
        if (grow(&r->keep_est, n) || grow(&r->keep_meas, n) || grow(&r->keep_sd, n)) {
            cli_error("out of memory");
            return 1;
        }
    }
    for (size_t k = 0; k < got; k++)
        for (unsigned j = 0; j < nj; j++) {
            size_t at = (r->nf + k) * nj + j;
            r->keep_est[at] = ((double)r->o[k].angle_rad[j] * R2D - r->ooff_deg[j]) * r->osign[j];
            r->keep_sd[at] = sqrt((double)r->o[k].angle_var[j]) * R2D;
            r->keep_meas[at] = j < n_meas(r) ? (r->meas_blk[k * CLI_MAX_JOINTS + j] * R2D - r->ooff_deg[j]) * r->osign[j]
                                             : CLI_NAN;
        }
    return 0;
}

/* One block through the estimator into the writer: 0, 1 (failed: printed), 2 (the last). */
static int run_block(est_run *r, const est_blk *b, int first, emgss_io_writer *w)
{
    const size_t rows = b->rows;
    if (b->failed) { cli_print_err(&b->err); return 1; }
    if (r->streaming && stream_rate_ok(r, b)) return 1;
    if (first && r->a->init_measured && r->n_ang && rows >= r->fl) init_measured(r, b);
    /* the output holds every row the estimator will give (never dropped in Release) */
    const size_t need = emgss_est_rows_for(r->est, rows);
    if (need > BLOCK_FRAMES) {
        cli_error("estimate: %zu rows would give %zu frames, more than the block's %d", rows, need, BLOCK_FRAMES);
        return 1;
    }
    size_t got = emgss_est_process(r->est, b->emg, rows, r->o, BLOCK_FRAMES);
    /* frame k of the block is rows [k fl, (k + 1) fl): blocks are whole frames */
    emgss_calib_frame_angle(b->ang, got * r->fl, CLI_MAX_JOINTS, r->fl, r->meas_blk);
    write_rows(r, w, got);
    if ((r->a->plot || n_meas(r)) && got && keep_append(r, got)) return 1;
    r->nf += got;
    return rows < BLOCK_FRAMES * r->fl ? 2 : 0;
}

/* Every block through the estimator into the writer; streaming input is parsed meanwhile on
 * the reader thread (the output is the same, byte for byte). 0 or 1 (printed). */
static int run_blocks(est_run *r, emgss_io_writer *w)
{
    cli_progress_t prog;
    int rc;
    cli_progress_start(&prog);
    ring_start(r);
    for (int first = 1;; first = 0) {
        rc = run_block(r, ring_next(r), first, w);
        ring_release(&r->q);
        if (rc) break;
        cli_progress(&prog, "estimate", r->nf, (double)r->nf * r->cfg->frame_s);
    }
    ring_stop(&r->q);
    if (rc == 1) return 1;
    cli_progress(&prog, "estimate", r->nf, (double)r->nf * r->cfg->frame_s);
    cli_progress_end(&prog);
    return 0;
}

/* In-sample or not: the model's provenance lists its calibration trials' ids (calibrate);
 * an older model does not. */
static void sample_note(est_run *r)
{
    char name[256];
    size_t n_ids;
    const char *model = cli_base_name(r->a->model);
    if (cli_trial_id_find(r->a->model, &r->id, &n_ids, name, sizeof name)) {
        snprintf(r->sample_note, sizeof r->sample_note, "IN-SAMPLE: %s was calibrated on this trial's EMG (%s): "
                 "a fit, not a prediction", model, name);
        snprintf(r->sample_short, sizeof r->sample_short, "IN-SAMPLE: one of its calibration trials (a fit, not a "
                 "prediction)");
    } else if (n_ids) {
        snprintf(r->sample_note, sizeof r->sample_note, "not one of the %zu trial(s) %s was calibrated on (by their "
                 "EMG samples; a part or a resampled copy of one is not recognised)", n_ids, model);
        snprintf(r->sample_short, sizeof r->sample_short, "not one of its %zu calibration trial(s)", n_ids);
    } else {
        snprintf(r->sample_note, sizeof r->sample_note, "in-sample if this trial was used to calibrate %s (it does "
                 "not list its calibration trials)", model);
        snprintf(r->sample_short, sizeof r->sample_short, "in-sample if used to calibrate it (it lists no trials)");
    }
}

/* RMSE (deg) and CC per joint with a measured angle over the frames evaluate scores (from
 * skip on), on stderr: "emgss: estimate: FILE: knee: RMSE 3.10 deg, CC 0.950 over N frames".
 */
static void print_scores(const est_run *r, size_t skip, double *rmse, double *cc)
{
    for (unsigned j = 0; j < n_meas(r); j++) {
        emgss_eval_score s = emgss_eval_score_done(&r->score[j]);
        rmse[j] = s.rmse_rad; /* the arrays are in degrees */
        cc[j] = s.cc;
        if (s.n < 2)
            fprintf(stderr, "emgss: estimate: %s: %s: not scored: %zu scored frames with a measured angle\n",
                    r->a->file, joint_name(r, j), s.n);
        else
            fprintf(stderr, "emgss: estimate: %s: %s: RMSE %.2f deg, CC %.3f over %zu frames\n", r->a->file,
                    joint_name(r, j), rmse[j], cc[j], s.n);
    }
    fprintf(stderr, "emgss: estimate: scored as evaluate scores: the frame-mean measured angle, from frame %zu "
            "(%.2f s; the read-out's history fills before); %s\n", skip + 1, (double)skip * r->cfg->frame_s,
            r->sample_note);
}

/* --plot: the kept frames; the measured angle and scores when every joint has one. 0 or 1. */
static int write_plot(const est_run *r, size_t skip, const double *rmse, const double *cc)
{
    char sub[512];
    const int meas = n_meas(r) == r->cfg->n_joints;
    snprintf(sub, sizeof sub, "estimated by %s (causal, streaming; init %s)%s%s", cli_base_name(r->a->model),
             r->a->init_measured ? "measured" : "prior", meas ? "; " : "", meas ? r->sample_short : "");
    const char *jn[CLI_MAX_JOINTS];
    for (unsigned j = 0; j < r->cfg->n_joints; j++) jn[j] = joint_name(r, j);
    cli_plot p = {r->a->file, sub, r->cfg->frame_s, r->nf, r->cfg->n_joints, jn, r->keep_est, r->keep_sd,
                  meas ? r->keep_meas : NULL, skip, meas ? rmse : NULL, meas ? cc : NULL};
    return cli_plot_svg(r->a->plot, &p);
}

static void run_free(est_run *r)
{
    if (r->streaming) cli_stream_close(&r->st);
    cli_free_trials(r->t, r->nt);
    free(r->keep_est); free(r->keep_meas); free(r->keep_sd);
    for (int k = 0; k < N_SLOTS; k++) { free(r->q.slot[k].emg); free(r->q.slot[k].ang); }
    free(r->o); free(r->meas_blk); free(r->buf); free(r->est); free(r->cfg);
    free(r->mnames);
}

int cmd_estimate(int argc, char **argv)
{
    est_args a;
    est_run r;
    emgss_io_writer w;
    emgss_io_err err;
    memset(&a, 0, sizeof a);
    memset(&r, 0, sizeof r);
    int rc = parse_args(argc, argv, &a);
    if (rc) return rc == 1 ? 0 : rc == 3 ? 1 : 2; /* 3: an output cannot be written */
    r.a = &a;
    cli_trial_id_init(&r.id);
    rc = 1;
    int w_open = 0;
    if (run_setup(&r) || open_input(&r) || apply_load(&r) || run_init(&r) || output_names(&r)) goto done;
    r.skip = emgss_eval_guard_of(r.cfg, r.fl).skip_start;
    if (emgss_io_writer_open(&w, a.out, &err) != EMGSS_OK) { cli_print_err(&err); goto done; }
    w_open = 1;
    write_header(&r, &w);
    if (run_blocks(&r, &w)) goto done;
    w_open = 0;
    if (emgss_io_writer_close(&w, &err) != EMGSS_OK) { cli_print_err(&err); goto done; }
    double rmse[CLI_MAX_JOINTS], cc[CLI_MAX_JOINTS];
    sample_note(&r);
    if (n_meas(&r)) print_scores(&r, r.skip, rmse, cc);
    if (a.plot && write_plot(&r, r.skip, rmse, cc)) goto done;
    rc = 0;
done:
    if (w_open) emgss_io_writer_abort(&w);
    run_free(&r);
    return rc;
}
