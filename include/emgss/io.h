/* SPDX-License-Identifier: MIT */
/* io.h: emgss_io (hosted only): delimited-text / OpenSim .sto reader, column selection,
 * time alignment, trial manifests, a crash-safe output writer and a fast %.Ng formatter. */
#ifndef EMGSS_IO_H
#define EMGSS_IO_H

/**
 * emgss_io is the hosted half of emgss: it uses stdio, POSIX and malloc, and is never linked
 * into firmware. Values are always `double` here, whatever `emgss_real` is; the caller
 * converts at its edge.
 *
 * Input (docs/file-formats.md has the full description):
 *  - delimited numeric text: comma, tab, semicolon or runs of blanks, detected from the first
 *    data line; LF or CRLF; an optional UTF-8 BOM; header and comment lines before the data
 *    (lines starting with '#' or '%', and any line that is not a row of numbers); column names
 *    from the UCI "Channel k: 'NAME', N values, ..." lines or from the last header line when it
 *    has as many fields as the data. Streaming: one row in memory, lines up to a cap.
 *  - OpenSim .sto / .mot: header up to `endheader`, a line of labels, then rows; a `time` column.
 *
 * Errors are reported through ::emgss_io_err, printed as `FILE:LINE:COL: message` (1-based line
 * and byte column; `FILE: message` when the error concerns the whole file, line == 0).
 *
 * Rows with empty fields: inside the data an empty field is an error. At the end of a file a
 * run of rows that each have at least one empty field (the "tail", e.g. the UCI recordings'
 * `\t\t\t\t` rows, or an angle channel that ends a few samples before or after the EMG) is
 * tolerated: a tail row whose required columns (see emgss_io_reader_require(); default: all)
 * are all present is delivered with its other empty fields holding the previous row's value
 * (counted in `n_tail_held`); from the first tail row that misses a required column on, the
 * tail is dropped (counted in `n_tail_dropped`). Tail rows are delivered as they are read (no
 * look-ahead); if a complete row follows them, the reader then fails with the position of the
 * first empty field, so a caller that stops on any error never uses them.
 *
 * Thread safety: objects are independent; nothing global is modified (strtod needs the "C"
 * LC_NUMERIC locale, the default unless the program calls setlocale).
 */

#include <stddef.h>
#include <stdio.h>
#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

#define EMGSS_IO_PATH_MAX 1024u               /**< bytes kept of a path in ::emgss_io_err */
#define EMGSS_IO_MSG_MAX 512u                 /**< bytes of an error message */
#define EMGSS_IO_MAX_LINE_DEFAULT (8u << 20)  /**< default line-length cap: 8 MiB */
#define EMGSS_IO_NO_COL ((size_t)-1)          /**< "no such column" */

/** Where and what went wrong. line/column are 1-based; line == 0: the whole file (cannot open,
 *  empty, no data); column == 0: the whole line. */
typedef struct emgss_io_err {
    char   path[EMGSS_IO_PATH_MAX];
    size_t line;
    size_t column;
    char   message[EMGSS_IO_MSG_MAX];
} emgss_io_err;

/** Formats `PATH:LINE:COL: message` (or `PATH:LINE: message`, `PATH: message`, `message` when
 *  fields are 0 / empty) into buf[len] (NUL-terminated, truncated to fit).
 *  @return the length it wanted (as snprintf). */
int emgss_io_err_format(const emgss_io_err *e, char *buf, size_t len);

/** Clears e (empty path, line = column = 0, empty message). e may be NULL. */
void emgss_io_err_clear(emgss_io_err *e);

/* ------------------------------------------------------------------------------------------ */
/* Reader                                                                                      */

typedef enum emgss_io_format {
    EMGSS_IO_FORMAT_AUTO = 0,   /**< .sto/.mot extension (any case) -> STO, else DELIMITED */
    EMGSS_IO_FORMAT_DELIMITED,  /**< numeric rows after optional header lines */
    EMGSS_IO_FORMAT_STO         /**< OpenSim: header up to `endheader`, labels, rows */
} emgss_io_format;

typedef enum emgss_io_delim {
    EMGSS_IO_DELIM_AUTO = 0,    /**< detect from the first data line: ',' then ';' then tab then blanks */
    EMGSS_IO_DELIM_COMMA,
    EMGSS_IO_DELIM_TAB,
    EMGSS_IO_DELIM_SEMICOLON,
    EMGSS_IO_DELIM_WHITESPACE   /**< runs of spaces/tabs; no empty fields possible */
} emgss_io_delim;

/** Reader options. Zero-initialised means all defaults. */
typedef struct emgss_io_reader_cfg {
    emgss_io_format format;     /**< default AUTO */
    emgss_io_delim  delim;      /**< default AUTO */
    size_t max_line_bytes;      /**< 0: EMGSS_IO_MAX_LINE_DEFAULT; longer lines are an error */
} emgss_io_reader_cfg;

/** A streaming reader. Fields marked read-only may be read after a successful open; the
 *  others are private. */
typedef struct emgss_io_reader {
    /* read-only */
    size_t  n_cols;             /**< columns per data row (>= 1) */
    char  **names;              /**< [n_cols] column names, "" when the file gives none */
    long   *declared_count;     /**< [n_cols] "N values" of UCI Channel lines, -1 when unknown */
    char    delim;              /**< ',', '\t', ';' or ' ' (blank runs) */
    emgss_io_format format;     /**< DELIMITED or STO */
    size_t  time_col;           /**< STO: index of the `time` column; else EMGSS_IO_NO_COL */
    int     in_degrees;         /**< STO `inDegrees=`: 1 yes, 0 no, -1 absent */
    long    sto_n_rows;         /**< STO `nRows=` (-1 absent); checked at the end */
    long    sto_n_cols;         /**< STO `nColumns=` (-1 absent); checked at open */
    size_t  n_header_lines;     /**< lines before the first data row (blank lines included) */
    double  header_fs_hz;       /**< sampling rate the header states as "N samples per second"
                                     (the UCI DataLOG header), in Hz; 0 when none, -1 when
                                     header lines state different rates */
    double  header_load_kg;     /**< external load a comment header line states as a word
                                     "load_kg=N" (the `emgss simulate` header), in kg; -1 when
                                     none, -2 when lines state different loads */
    size_t  line;               /**< line number of the row last returned */
    size_t  n_rows;             /**< rows returned so far */
    size_t  n_tail_held;        /**< values held from the previous row in the tail */
    size_t  n_tail_dropped;     /**< tail rows dropped */
    size_t  n_gaps;             /**< gap cells (emgss_io_reader_gaps) in the rows returned */
    /* private */
    FILE   *fp;
    int     own_fp;
    char   *buf;
    size_t  buf_cap, buf_pos, buf_end, max_line;
    int     eof, pending;       /**< pending: the first data line is parsed but not returned */
    size_t  next_line_no;
    double *row, *prev;
    unsigned char *req;         /**< [n_cols] 1: required in the tail */
    unsigned char *gap;         /**< [n_cols] 1: empty cells are gaps (NULL: none) */
    size_t  tail_line, tail_col, tail_field; /**< first empty field seen in the tail (0: none) */
    int     tail_drop;          /**< a tail row missed a required column: drop the rest */
    int     tail_nan;           /**< the first row's first empty field was a "nan" cell */
    int     done;
    emgss_io_err path_only;     /**< path copy for messages */
} emgss_io_reader;

/**
 * Opens path ("-" is stdin) and reads up to and including the first data row, detecting the
 * format, delimiter, names and column count.
 * @param[out] r    reader; close it with emgss_io_reader_close() even after a failed open.
 * @param[in]  cfg  options, or NULL for defaults.
 * @param[out] err  filled on failure (may be NULL).
 * @return EMGSS_OK; EMGSS_EIO (cannot open or read: "cannot open: No such file or directory");
 *         EMGSS_EPARSE (empty file, no data rows, binary data, "unsupported format (EDF):
 *         convert to CSV or .sto" for EDF, BDF and C3D files by extension or, for regular
 *         files, magic, a line over the cap, a first data row that does not parse, a .sto without `endheader`/labels/time column, ...);
 *         EMGSS_EINVAL (bad cfg, NULL argument); EMGSS_ENOMEM (out of memory).
 *         Cost: O(bytes of the header and first row).
 */
emgss_status emgss_io_reader_open(emgss_io_reader *r, const char *path,
                                  const emgss_io_reader_cfg *cfg, emgss_io_err *err);

/**
 * Marks which columns must be present in tail rows (see the file comment); by default all.
 * Call after open and before the first emgss_io_reader_next().
 * @param[in] cols  [n] 0-based column indices (< n_cols); n == 0 restores the default.
 * @return EMGSS_OK; EMGSS_EINVAL (index out of range, or rows already read).
 */
emgss_status emgss_io_reader_require(emgss_io_reader *r, const size_t *cols, size_t n);

/**
 * Marks columns whose empty cells and "nan" cells (the word in any case, e.g. `NaN`) are gaps
 * (e.g. an angle track with dropouts): anywhere in the file they read as NaN, are not held from the previous row and do not make a row incomplete;
 * they are counted in `n_gaps`. Call after open, before the first emgss_io_reader_next().
 * @param cols  [n] column indices (< n_cols).
 * @return EMGSS_OK; EMGSS_EINVAL (index out of range, or rows already read); EMGSS_ENOMEM.
 */
emgss_status emgss_io_reader_gaps(emgss_io_reader *r, const size_t *cols, size_t n);

/**
 * Reads the next data row.
 * @param[out] row  set to an internal array of n_cols values (valid until the next call), or
 *                  NULL at the end of the data.
 * @return EMGSS_OK (row or end); EMGSS_EPARSE with file:line:column for a non-numeric field,
 *         a non-finite value ("inf", 1e999; "nan" outside a gap column), a ragged row, an empty field inside the
 *         data, a NUL byte, a line over the cap, an STO row count not matching nRows;
 *         EMGSS_EIO on a read error; EMGSS_ENOMEM when the line buffer cannot grow. After an error, further calls return the same status.
 *         Cost: O(bytes of the row); no allocation except growing the line buffer.
 */
emgss_status emgss_io_reader_next(emgss_io_reader *r, const double **row, emgss_io_err *err);

/** Index of the column whose name equals name (ASCII case-insensitive, surrounding blanks
 *  ignored), or EMGSS_IO_NO_COL. */
size_t emgss_io_reader_find(const emgss_io_reader *r, const char *name);

/** Closes the file and frees everything; r may be zeroed or half-opened. Idempotent. */
void emgss_io_reader_close(emgss_io_reader *r);

/** A whole file in memory (row-major, n_rows * n_cols values). */
typedef struct emgss_io_table {
    size_t  n_rows, n_cols;
    double *v;                  /**< [n_rows * n_cols] */
    char  **names;              /**< [n_cols] */
    long   *declared_count;     /**< [n_cols] */
    size_t  time_col;           /**< as emgss_io_reader */
    int     in_degrees;
    char    delim;
} emgss_io_table;

/**
 * Reads a whole file into a malloc'd table (convenience for small files and tests).
 * @param[in] require  [n_require] columns required in the tail (see emgss_io_reader_require),
 *                     NULL/0 for all.
 * @return as emgss_io_reader_open / _next; free with emgss_io_table_free even on failure.
 */
emgss_status emgss_io_load(const char *path, const emgss_io_reader_cfg *cfg,
                           const size_t *require, size_t n_require,
                           emgss_io_table *t, emgss_io_err *err);
void emgss_io_table_free(emgss_io_table *t);

/* ------------------------------------------------------------------------------------------ */
/* Column selection                                                                            */

/**
 * Parses a user column list against a file's column names: comma-separated items, each a
 * 1-based index ("5"), an inclusive range ("1-4"), or a name ("RF", ASCII case-insensitive,
 * may contain '-' or spaces: "Flexo-Extension"). Example: "2,4-6", "RF,BF".
 * @param[in]  spec      the user string (e.g. the argument of --emg).
 * @param[in]  label     used as err->path, e.g. "--emg" (may be NULL).
 * @param[in]  names     [n_cols] column names ("" or NULL entries for unnamed columns); may be
 *                       NULL when the file has no names.
 * @param[out] idx       [cap] 0-based column indices in the order given.
 * @param[out] n_idx     number written.
 * @return EMGSS_OK; EMGSS_EINVAL with err->column = 1-based position in spec, for an empty
 *         item, a bad range ("4-1"), an index out of 1..n_cols, an unknown name (the message
 *         lists the available columns), a column given twice; EMGSS_ESIZE (more than cap).
 */
emgss_status emgss_io_select(const char *spec, const char *label, const char *const *names,
                             size_t n_cols, size_t *idx, size_t cap, size_t *n_idx,
                             emgss_io_err *err);

/* ------------------------------------------------------------------------------------------ */
/* Time alignment                                                                              */

/**
 * Linear interpolation of a source series (e.g. angles) at destination times (e.g. the EMG
 * rows), for in-memory arrays.
 * @param[in]  t_src   [n_src] strictly increasing times (s).
 * @param[in]  y_src   [n_src * n_ch] row-major values.
 * @param[in]  t_dst   [n_dst] non-decreasing times (s).
 * @param[out] y_dst   [n_dst * n_ch]; rows outside [t_src[0], t_src[n_src-1]] are NaN.
 * @param[out] first   index of the first destination row inside the source range.
 * @param[out] count   number of consecutive destination rows inside it.
 * @return EMGSS_OK (count >= 1); EMGSS_EINVAL when the ranges do not overlap (message gives
 *         both ranges), t_src not strictly increasing or t_dst decreasing (message gives the
 *         row), n_src < 1, non-finite times. Cost: O(n_src + n_dst).
 */
emgss_status emgss_io_interp(const double *t_src, const double *y_src, size_t n_src, size_t n_ch,
                             const double *t_dst, size_t n_dst, double *y_dst,
                             size_t *first, size_t *count, emgss_io_err *err);

/** Streaming aligner: interpolates an open reader's rows (all columns) at increasing times. */
typedef struct emgss_io_align {
    emgss_io_reader *src;       /* private */
    size_t  tcol, n_cols;
    double *a, *b;              /* two bracketing rows */
    int     have_a, have_b, started;
    double  t_first, t_last;
} emgss_io_align;

/**
 * @param[in] src   an open reader positioned before its first row (it is borrowed).
 * @param[in] tcol  index of the time column (seconds) in src.
 * @return EMGSS_OK; EMGSS_EINVAL (tcol out of range); EMGSS_EPARSE / EMGSS_EIO from src.
 */
emgss_status emgss_io_align_init(emgss_io_align *a, emgss_io_reader *src, size_t tcol,
                                 emgss_io_err *err);
/**
 * Values of all source columns at time t_s (linear interpolation; the time column returns
 * t_s). Successive calls must have non-decreasing t_s.
 * @param[out] out     [src->n_cols]; NaN when t_s is outside the source's time range.
 * @param[out] inside  1 when t_s is inside [first time, last time], 0 otherwise.
 * @return EMGSS_OK; EMGSS_EINVAL (t_s decreasing or non-finite); EMGSS_EPARSE when the source
 *         times are not strictly increasing (with file:line:column) or a source error.
 */
emgss_status emgss_io_align_at(emgss_io_align *a, double t_s, double *out, int *inside,
                               emgss_io_err *err);
void emgss_io_align_free(emgss_io_align *a);

/* ------------------------------------------------------------------------------------------ */
/* Trial manifest                                                                              */

/** One trial (one manifest row). Paths are resolved against the manifest's folder. */
typedef struct emgss_io_trial {
    char  *emg_path;            /**< never NULL */
    char  *angle_path;          /**< NULL: the angle is a column of the EMG file */
    double load_kg;             /**< >= 0 */
    double fs_hz;               /**< 0 when absent/empty */
    char  *joint;               /**< NULL when absent/empty */
    char  *angle_unit;          /**< NULL when absent/empty; else "deg" or "rad" */
    size_t line;                /**< manifest line of this row */
    char **fields;              /**< [n_cols of the manifest] raw (unquoted) fields */
} emgss_io_trial;

typedef struct emgss_io_manifest {
    size_t n_trials;
    emgss_io_trial *trials;     /**< [n_trials] */
    size_t n_cols;
    char **names;               /**< [n_cols] header names as written */
    char  *dir;                 /**< folder of the manifest ("." when none) */
} emgss_io_manifest;

/**
 * Reads a trial manifest: CSV (',' or ';' or tab, detected from the header), a header row with
 * at least emg_file, angle_file, load_kg (any order, case-insensitive, other columns kept);
 * '#' comment lines and blank lines skipped; fields may be "double-quoted" ("" for a quote).
 * Known optional columns: fs_hz (> 0), joint, angle_unit (deg|rad).
 * @return EMGSS_OK; EMGSS_EIO (cannot open); EMGSS_ENOMEM (out of memory); EMGSS_EPARSE with file:line:column (missing
 *         required column, ragged row, empty emg_file, bad load_kg/fs_hz/angle_unit, no rows).
 *         Free with emgss_io_manifest_free even on failure.
 */
emgss_status emgss_io_manifest_read(const char *path, emgss_io_manifest *m, emgss_io_err *err);
/** Raw field of trial i in the column named name (case-insensitive), NULL when no such column. */
const char *emgss_io_manifest_get(const emgss_io_manifest *m, size_t i, const char *name);
void emgss_io_manifest_free(emgss_io_manifest *m);

/** Joins dir and rel ("dir/rel"; rel unchanged when absolute or dir is "" or "."); malloc'd,
 *  NULL on allocation failure. */
char *emgss_io_path_join(const char *dir, const char *rel);

/* ------------------------------------------------------------------------------------------ */
/* Safe output writer and number formatting                                                    */

/**
 * Formats v exactly as printf("%.*g", prec, v) would, byte for byte, 4-10x faster.
 * @param[out] buf   at least 32 bytes; NUL-terminated.
 * @param[in]  prec  significant digits, clamped to 1..17 (9 round-trips a float, 17 a double).
 * Fast path for finite values with prec <= 15 and 1e-22 < |v| < 1e22-ish (double arithmetic
 * with an exactness check that hands near-ties to snprintf); everything else uses snprintf.
 * @return number of characters written (excluding the NUL). Needs the "C" locale.
 */
int emgss_io_fmt_g(char *buf, double v, int prec);

/** Buffered writer to a temporary file that replaces the destination only on success. */
typedef struct emgss_io_writer {
    int    fd;                  /* private */
    int    failed;
    int    to_stdout;
    char  *tmp_path, *dst_path;
    char  *buf;
    size_t len, cap;
    int    errnum;
} emgss_io_writer;

/**
 * Creates a temporary file next to path (".NAME.tmp-PID-N", mode 0666 & ~umask, O_EXCL).
 * path "-" writes to stdout directly (no atomicity).
 * @return EMGSS_OK; EMGSS_EIO ("cannot create ...: reason"); EMGSS_EINVAL (NULL/empty path);
 *         EMGSS_ENOMEM (out of memory).
 */
emgss_status emgss_io_writer_open(emgss_io_writer *w, const char *path, emgss_io_err *err);
/** Appends n bytes. Errors are sticky and reported by close. */
void emgss_io_writer_write(emgss_io_writer *w, const char *s, size_t n);
/** Appends a NUL-terminated string. */
void emgss_io_writer_puts(emgss_io_writer *w, const char *s);
/** Appends emgss_io_fmt_g(v, prec). */
void emgss_io_writer_put_g(emgss_io_writer *w, double v, int prec);
/** 1 when path names an OpenSim table by its extension (.sto or .mot, any case), else 0. */
int emgss_io_is_sto_path(const char *path);
/** Appends an OpenSim .sto header (version 1): the name line (name, or "emgss" when NULL, empty
 *  or multi-line), `version=1`, `nColumns=n_cols` (the time column included), `inDegrees=yes`
 *  or `no`, `endheader`. nRows is not written: a streamed table's length is unknown when its
 *  header is written, and OpenSim and emgss_io_reader_open() count the rows. The caller then
 *  writes the tab-separated labels line (`time` first) and the rows. */
void emgss_io_writer_sto_header(emgss_io_writer *w, const char *name, size_t n_cols, int in_degrees);
/** Appends n values formatted with prec digits, separated by delim, then '\n'. */
void emgss_io_writer_row(emgss_io_writer *w, const double *v, size_t n, char delim, int prec);
/**
 * Flushes, fsyncs, closes and renames the temporary over the destination (then fsyncs the
 * folder). On any failure (including an earlier write error) the temporary is removed and the
 * destination is left as it was.
 * @return EMGSS_OK; EMGSS_EIO with the reason ("No space left on device", ...).
 */
emgss_status emgss_io_writer_close(emgss_io_writer *w, emgss_io_err *err);
/** Discards the output: closes and unlinks the temporary; the destination is untouched.
 *  Idempotent; safe after close or after a failed open. A process killed by a signal cannot
 *  run this: its hidden temporary (".NAME.tmp-PID-N") stays beside the untouched destination. */
void emgss_io_writer_abort(emgss_io_writer *w);

#ifdef __cplusplus
}
#endif
#endif
