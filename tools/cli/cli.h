/* SPDX-License-Identifier: MIT */
/* cli.h: shared pieces of the emgss command-line tool (argument parsing, trial loading). */
#ifndef EMGSS_CLI_H
#define EMGSS_CLI_H

#include <stddef.h>
#include <stdio.h>

#include "emgss/estimator.h"
#include "emgss/io.h"
#include "emgss/model_file.h"

#define CLI_MAX_JOINTS EMGSS_EST_MAX_JOINTS
/* NAN and INFINITY are float constants: spelled as doubles to keep -Wdouble-promotion quiet */
#define CLI_NAN ((double)NAN)
#define CLI_INF ((double)INFINITY)

/** Options that say how to read a trial (shared by calibrate, estimate, evaluate, features). */
typedef struct cli_trial_opts {
    const char *emg_spec;     /**< --emg: columns (default: all but time and angle columns) */
    const char *emg_names;    /**< --emg-names: the EMG columns' names in their order (NULL: the file's) */
    const char *angle_spec;   /**< --angle: columns (default: *_angle_deg/_rad, else the last) */
    const char *angles_file;  /**< --angles FILE: angles in another file, aligned on time */
    double fs_hz;             /**< --fs (0: the manifest's, else the time column, else the header) */
    double model_fs_hz;       /**< the rate assumed when the file states none (estimate and
                                   features with a model: the model's row rate; 0: an error) */
    double angle_fs_hz;       /**< --angle-fs: rate the angle was sampled at (held between) */
    int angle_unit;           /**< --angle-unit: 0 auto (column name; deg otherwise), 1 deg, 2 rad */
    const char *joints;       /**< --joint knee|ankle|knee,ankle (names of the angle columns) */
    double load_kg;           /**< --load */
    int has_load;
    const char *angle_sign;   /**< --angle-sign [JOINT=]-1|1,...: the file's angle times this on read */
    const char *angle_offset; /**< --angle-offset [JOINT=]DEG,...: added on read, after the sign */
    int need_angle;           /**< 1: an angle column is required */
} cli_trial_opts;

/** One loaded trial: everything in memory, double. */
typedef struct cli_trial {
    char *path;
    size_t n_samples;
    unsigned n_ch, n_joints;
    double fs_hz;
    const char *fs_from; /**< where fs_hz came from: "--fs", "the time column", ... (static) */
    double load_kg;
    const char *load_from; /**< "--load", "the manifest", "its header"; NULL: none stated (0 kg) */
    size_t n_gaps;       /**< angle cells that were empty or NaN (gaps: NaN in angle_rad) */
    double *emg;         /**< [n_samples * n_ch] */
    double *angle_rad;   /**< [n_samples * n_joints] (NaN where missing), NULL if no angle */
    char *ch_name[EMGSS_EST_MAX_CH];
    char *joint_name[CLI_MAX_JOINTS];
    char *subject;       /**< the manifest's subject column (NULL: none or empty) */
    char *coord_name[CLI_MAX_JOINTS]; /**< the file's angle column name ("knee_angle_r"), or NULL */
    double angle_sign[CLI_MAX_JOINTS], angle_off_deg[CLI_MAX_JOINTS]; /**< applied on read (cli_angle_conv) */
} cli_trial;

/** Parse the trial options in argv (removing them); returns 0, or prints an error and returns 2. */
int cli_parse_trial_opt(const char *arg, const char *val, cli_trial_opts *o, int *consumed);

/** Load trials named on the command line (files or manifests, a manifest ending in
 *  `.manifest.csv` or having a header with emg_file). Errors are printed as FILE:LINE:COL. */
int cli_load_trials(char **files, size_t n_files, const cli_trial_opts *o, cli_trial **out, size_t *n_out);
void cli_free_trials(cli_trial *t, size_t n);

/** Row-by-row reading of one trial (memory independent of its length), with the same column
 *  rules as cli_load_trials; angles only from the same file. */
typedef struct cli_stream {
    emgss_io_reader r;
    size_t emg_idx[EMGSS_EST_MAX_CH + 1], n_emg;
    size_t ang_idx[CLI_MAX_JOINTS + 1], n_ang;
    size_t tcol;
    double t_first, t_last;      /**< time column of the first and the last row read */
    size_t n_read;               /**< rows read */
    double fs_opt, fs_header;    /**< --fs (0: none); the header's stated rate (0 none, -1 several) */
    double angle_scale;          /**< to rad */
    char *path;
    char *ch_name[EMGSS_EST_MAX_CH];
    char *joint_name[CLI_MAX_JOINTS];
    char *coord_name[CLI_MAX_JOINTS];   /**< as cli_trial */
    double angle_sign[CLI_MAX_JOINTS], angle_off_deg[CLI_MAX_JOINTS];
} cli_stream;
int cli_stream_open(const char *path, const cli_trial_opts *o, cli_stream *s);
/** 1 row read (emg[n_emg], angle_rad[n_ang]), 0 end, -1 error (printed as FILE:LINE:COL). */
int cli_stream_next(cli_stream *s, double *emg, double *angle_rad);
/** As cli_stream_next, but an error is left in *err, not printed (for a reader thread). */
int cli_stream_read(cli_stream *s, double *emg, double *angle_rad, emgss_io_err *err);
void cli_stream_close(cli_stream *s);
/** The stream's sampling rate so far: --fs, else the time column over the rows read (two or
 *  more), else the header's; 0 when none is known (*from: where it came from). */
double cli_stream_fs(const cli_stream *s, const char **from);
/** Check a trial's rate (fs_hz, from `from`) against the model's row rate: 0 when they agree
 *  (within 0.5 %), else prints "FILE: sampled at A Hz (from ...) but MODEL is for B Hz" and
 *  returns 1. */
int cli_check_rate(const char *file, double fs_hz, const char *from, const char *model, double model_hz);
int cli_is_manifest(const char *path);

/** Channel order by name: the model's channel names mn->ch[mn->n_ch] (mn NULL or n_ch == 0:
 *  the model stores none, the trial's order is taken as it is) against a trial's EMG column names
 *  ch_name[n_ch] (auto names "chK" when the file has none: order taken, with a note). Fills
 *  perm[i] = the trial channel that feeds model channel i. The same names in another order:
 *  a note on stderr. 0, or prints "FILE: EMG columns A, B are not in MODEL (its channels: ...)"
 *  (or the count mismatch) and returns 1. */
int cli_match_channels(const char *file, const char *model, char *const *ch_name, unsigned n_ch,
                       const emgss_model_names *mn, unsigned *perm);
/** 1 when the channel name a and b[lb] (not NUL-terminated) are the same muscle: equal, ASCII
 *  case-insensitive, once a unit suffix (_mV, _uV, _V) is set aside ("RF" is "RF_mV"). */
int cli_same_channel_n(const char *a, const char *b, size_t lb);
/** Trials pooled into one calibration (t[idx[0..n)], idx NULL: t[0..n)) against the first of
 *  them, as cli_match_channels against a model: the same EMG column names in another order are
 *  put in the first trial's order by name (data and names, a note on stderr); a name the first
 *  trial does not have is an error naming both files and the column. Nothing is checked when
 *  the first trial names no columns; a trial without names is taken in order (a note). The
 *  joints likewise by name (the angle columns, their names and conventions put in order; a joint
 *  the first trial does not have is an error).
 *  0, or 1 (printed). */
int cli_match_pooled(cli_trial *t, const size_t *idx, size_t n);
/** Joint order by name: a trial's joints joint_name[n] (coord_name[n] its angle columns' names,
 *  for messages) against reference names ref[n_ref] (n <= n_ref; the model's, or the first
 *  pooled trial's; ref_what names them in errors, "the model M" or "F, the first trial", and
 *  ref_order in the note, "the model's" or "F's").
 *  Fills perm[j] = the trial joint that holds reference joint j (j < n). The same names in
 *  another order: a note. 0, or prints the error (a name that is no reference joint; with
 *  n < n_ref a joint that is not in its place) and returns 1. */
int cli_match_joints(const char *file, const char *ref_what, const char *ref_order, const char *const *ref,
                     unsigned n_ref, char *const *joint_name, char *const *coord_name, unsigned n, unsigned *perm);
/** Reorder a loaded trial's joints (angles, names, sign and offset): new joint j = old perm[j].
 *  Returns 0. */
int cli_trial_permute_joints(cli_trial *t, const unsigned *perm);
/** Reorder a stream's angle columns as cli_trial_permute_joints. */
void cli_stream_permute_joints(cli_stream *s, const unsigned *perm);
/** Reorder a loaded trial's EMG channels (data and names): new channel i = old perm[i]. 0 or 1
 *  (out of memory, printed). */
int cli_trial_permute(cli_trial *t, const unsigned *perm);
/** Reorder a stream's EMG columns as cli_trial_permute. */
void cli_stream_permute(cli_stream *s, const unsigned *perm);

/** The sign and offset of --angle-sign / --angle-offset (o->angle_sign, o->angle_offset) for n
 *  joints named jn[j] (or, when coord is not NULL and coord[j] not NULL, the file's angle
 *  column name coord[j]): the angle used is sign[j] * file angle + off_deg[j] (degrees; see
 *  cli_angle_in); output undoes it (file angle = (angle in deg - off_deg) * sign). An item is JOINT=VALUE or a bare VALUE (every joint);
 *  a sign is 1 or -1, an offset degrees in [-360, 360]. `where` names the file in messages.
 *  0, or prints the error (a name that is no joint, naming the joints) and returns 1. */
/** A file's angle v (to_rad: its unit in rad, 1 for rad, pi/180 for deg) with --angle-sign
 *  and --angle-offset applied, in rad: (sign v + off_deg) to_rad for degrees (exact when the
 *  file was offset by -off_deg), sign v + off_deg pi/180 for radians. */
double cli_angle_in(double v, double to_rad, double sign, double off_deg);
int cli_angle_conv(const cli_trial_opts *o, const char *where, const char *const *jn, const char *const *coord,
                   unsigned n, double *sign, double *off_deg);

/** The file name of path without its folders (after the last '/'; path itself when it has none). */
const char *cli_base_name(const char *path);

/** Print an emgss_io_err as "emgss: FILE:LINE:COL: message". */
void cli_print_err(const emgss_io_err *e);
/** printf-style error "emgss: ..." to stderr. */
void cli_error(const char *fmt, ...);

/** Print s as a JSON string (RFC 8259): quoted, with '"', '\\' and the control characters
 *  U+0000..U+001F escaped (\n, \t, ... or \u00XX); other bytes as they are (UTF-8 passes). */
void cli_json_str(FILE *f, const char *s);

/** Parse a double / unsigned option value; prints an error and returns -1 when invalid. */
int cli_num(const char *opt, const char *val, double lo, double hi, double *out);
/** As cli_num, for an option that counts: a whole number in [lo, hi] ("2.5" is refused). */
int cli_count(const char *opt, const char *val, double lo, double hi, double *out);
/** Check before a run that the output path of option opt can be written: its folder exists
 *  and is writable, and it is not a folder. 0, or prints "OPT PATH: cannot write: why" and
 *  returns 1. */
int cli_check_out(const char *opt, const char *path);
/** Split every "--opt=value" of argv[1..] into "--opt" "value" (a new argv, malloc'd with its
 *  strings, NULL-terminated, in *out_argv; *out_argc its length). 0, or 1 out of memory. */
int cli_split_eq(int argc, char **argv, int *out_argc, char ***out_argv);

/* subcommands */
int cmd_simulate(int argc, char **argv);
int cmd_calibrate(int argc, char **argv);
int cmd_estimate(int argc, char **argv);
int cmd_evaluate(int argc, char **argv);
int cmd_features(int argc, char **argv);
int cmd_export_c(int argc, char **argv);

/** A one-line progress display on stderr, only when stderr is a terminal and the run has
 *  lasted more than 2 s; refreshed at most twice a second. */
typedef struct cli_progress_t { double t0, last; int tty, shown; } cli_progress_t;
void cli_progress_start(cli_progress_t *p);
void cli_progress(cli_progress_t *p, const char *what, size_t frames, double data_s);
/** The same display with a text of the caller's ("emgss TEXT, S s elapsed"). */
void cli_progress_text(cli_progress_t *p, const char *text);
void cli_progress_end(cli_progress_t *p);

/** Trial-reading options' help text (shared by the subcommands' --help). */
extern const char cli_trial_help[];

#endif
