/* SPDX-License-Identifier: MIT */
/* model_file.h: emgss_io (hosted only): the versioned text model file of an emgss_est_cfg, and its export as a C header. */
#ifndef EMGSS_MODEL_FILE_H
#define EMGSS_MODEL_FILE_H

/**
 * @file
 * A model file stores one ::emgss_est_cfg ("everything a calibration produces") as
 * human-readable text, exactly: every value is printed so that reading it back gives the same
 * bits (the shortest of %.15g..%.17g for double fields, of %.6g..%.9g for float fields in a
 * float build). docs/model-file.md describes the format; in short:
 *
 *     emgss-model 5                      <- magic and format version, always the first line
 *     # provenance lines (free-form comments, e.g. "# fit: dyn_r2 knee 0.71")
 *     fs_hz = 2000                       # Hz, ...
 *     n_ch = 4                           # ...
 *     pair.0 = 0 0 12.5 -3 0 0 0 0 0 0 0 0 0
 *     Q.0 = 1 0 0                        <- row 0 of the n x n matrix
 *     ...
 *     end                                <- required: a file without it is truncated
 *
 * One `key = values` line per field (scalars), per row (Q.I, R.I, P0.I), per record (pair.K,
 * joint.J, channel.C, channel.C.F, feat_ref.C, irl_lambda.C.FEAT, ridge_w.J) or per vector over
 * channels / joints / state (act_rest, theta_min_rad, ..., x0). Every key must be present
 * exactly once; only the meaningful part of each array is stored (n_ch channels, n_joints
 * joints, n_pairs pairs, n x n of Q and P0 with n = 3 n_joints, m x m of R with m =
 * n_ch n_feat + (ridge_n_lags ? n_joints (1 + ridge_vel) : 0), 1 + ridge_n_lags n_ch n_feat
 * ridge weights per joint (and per joint for ridge_wv when ridge_vel = 1), 6 or 12 eq.-18 coefficients per channel feature); everything else reads as zero.
 * Keys may come in any order; '#' starts a comment anywhere; blank lines are ignored; LF or
 * CRLF; an optional UTF-8 BOM.
 *
 * Versioning: the number after `emgss-model` changes only when an existing key changes
 * meaning or a file written by a newer emgss could be misread by an older one. Adding a key
 * (a new cfg field) also bumps it, since an older reader would refuse the unknown key; a
 * reader accepts every version up to its own (EMGSS_MODEL_FILE_VERSION) and gives keys absent
 * from older versions their documented default.
 *
 * The reader checks syntax, counts and each value's documented range (docs/model-file.md);
 * relations between fields that only the estimator knows (P0 positive definite, filter edges
 * below Nyquist, ...) are left to emgss_est_init(), so a file that reads may still be refused
 * there.
 *
 * All functions report problems through ::emgss_io_err (io.h) as `FILE:LINE:COL: message`.
 * Needs the "C" LC_NUMERIC locale (the default). Thread safety: no global state.
 */

#include "emgss/estimator.h"
#include "emgss/io.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The model-file format version this emgss writes (and the newest it reads). */
#define EMGSS_MODEL_FILE_VERSION 9u /* 2: ridge_vel, ridge_vel_var, ridge_wv; 3: ridge_n_quad, ridge_wq;
                                       4: act_gain_per_kg, s5_per_kg, damping_per_kg; 5: ridge_pad;
                                       6: var_scale, var_floor_rad2, unsure_sd_rad;
                                       7: channel_names, joint_names (optional);
                                       8: kread_n_k, kread_n_lags, kread_lag_step, kread_wt,
                                          kread_b, kread_c, kread_y (the kernel read-out);
                                       9: var_cap_rad2 */

/** Longest channel or joint name a model file stores, in bytes, the NUL included. */
#define EMGSS_MODEL_NAME_MAX 64u

/**
 * The names stored beside a configuration (model-file version 7, optional keys
 * `channel_names` and `joint_names`): the calibration trials' EMG column names in the model's
 * channel order, and its joints' names, so that a trial's columns can be checked against the
 * model (or put in its order by name). Not part of ::emgss_est_cfg: firmware never needs them.
 * In the file, names are separated by blanks; a byte that is a blank, '#', '%' or not printable
 * ASCII is written as %XX (two hex digits), so any name of 1..63 bytes round-trips.
 */
typedef struct emgss_model_names {
    unsigned n_ch;       /**< names in ch[]: 0 (none stored) or the cfg's n_ch */
    unsigned n_joints;   /**< names in joint[]: 0 (none stored) or the cfg's n_joints */
    char ch[EMGSS_EST_MAX_CH][EMGSS_MODEL_NAME_MAX];        /**< NUL-terminated, non-empty */
    char joint[EMGSS_EST_MAX_JOINTS][EMGSS_MODEL_NAME_MAX]; /**< NUL-terminated, non-empty */
} emgss_model_names;

/** Largest model file the reader accepts, in bytes. Far above any model: `emgss calibrate` writes
 *  about 20 kB for 4 channels and 1 joint, 53 kB for 8 channels and 2 joints (`wc -c` of the
 *  file; docs/model-file.md "Size" has the commands). */
#define EMGSS_MODEL_FILE_MAX_BYTES (16u << 20)

/**
 * Writes cfg to path as a model file, atomically (emgss_io_writer: a temporary file renamed
 * over path only on success; on any failure path is left as it was). path "-" is stdout.
 * @param[in] path        destination file name.
 * @param[in] cfg         the configuration; only its meaningful parts are written (file comment).
 * @param[in] provenance  free-form text (may be NULL or ""): each of its lines is written after
 *                        the magic line as a comment ("# " is prepended unless the line already
 *                        starts with '#'). E.g. "fit: dyn_r2 knee 0.71\ntrials: a.csv b.csv".
 * @param[out] err        filled on failure (may be NULL).
 * @return EMGSS_OK;
 *         EMGSS_EINVAL (NULL path/cfg; a value the reader would refuse, so that the file could
 *           not be read back: a count out of range such as n_ch = 17, a measurement length over
 *           EMGSS_UKF_MAX_M, a NaN, a value outside its documented range; err->message names
 *           the field, e.g. "pairs[2].s0 = nan: not a finite number"; nothing is written);
 *         EMGSS_EIO (cannot create or write the file: "cannot create ...: Permission denied");
 *         EMGSS_ENOMEM (out of memory).
 * Cost: O(size of the meaningful cfg), a few ms.
 */
emgss_status emgss_model_write(const char *path, const emgss_est_cfg *cfg, const char *provenance,
                               emgss_io_err *err);

/**
 * As emgss_model_write(), with the channel and joint names (names may be NULL: none written;
 * n_ch / n_joints of 0 write no channel_names / joint_names line).
 * @return as emgss_model_write(); EMGSS_EINVAL also when names->n_ch is neither 0 nor
 *         cfg->n_ch (n_joints likewise), or a name is empty or longer than
 *         EMGSS_MODEL_NAME_MAX - 1 bytes (err->message names it).
 */
emgss_status emgss_model_write_names(const char *path, const emgss_est_cfg *cfg, const emgss_model_names *names,
                                     const char *provenance, emgss_io_err *err);

/**
 * As emgss_model_read(), with the stored names into *names (may be NULL). A file without the
 * keys (any version up to 5, or a version-6 file written without names) gives n_ch = n_joints
 * = 0. Errors as emgss_model_read(), and: a names key in a file of version < 7; a names line
 * whose count is not n_ch (n_joints); a bad %XX escape; a name over EMGSS_MODEL_NAME_MAX - 1
 * bytes; a names key given twice.
 */
emgss_status emgss_model_read_names(const char *path, emgss_est_cfg *cfg, emgss_model_names *names,
                                    emgss_io_err *err);

/** As emgss_model_parse(), with the names (names may be NULL). */
emgss_status emgss_model_parse_names(const char *text, size_t len, const char *name, emgss_est_cfg *cfg,
                                     emgss_model_names *names, emgss_io_err *err);

/**
 * Reads a model file into *cfg.
 * @param[in]  path  file name ("-" is stdin).
 * @param[out] cfg   on success the stored configuration, every part not stored set to zero
 *                   (padding included); untouched on failure.
 * @param[out] err   filled on failure (may be NULL): `FILE:LINE:COL: message`, e.g.
 *                   "m.model:1:1: not an emgss model file: expected 'emgss-model 1'",
 *                   "m.model:7:8: n_ch = 17 out of range 1..16",
 *                   "m.model:40:1: missing key 'pair.2' (n_pairs = 3)".
 * @return EMGSS_OK;
 *         EMGSS_EIO (cannot open or read; line 0); EMGSS_ENOMEM (out of memory);
 *         EMGSS_EPARSE (wrong magic or a newer version; an empty or binary file; a file over
 *           EMGSS_MODEL_FILE_MAX_BYTES; a malformed line; an unknown key; a duplicate key; an
 *           index out of range; a missing key; too few or too many values; a non-numeric value;
 *           a value out of range for its field; a truncated file (no closing `end` line);
 *           text after `end`);
 *         EMGSS_EINVAL (NULL cfg or path).
 * Cost: O(file size); allocates about 2x the file size plus one cfg, freed before return.
 */
emgss_status emgss_model_read(const char *path, emgss_est_cfg *cfg, emgss_io_err *err);

/**
 * As emgss_model_read(), from text in memory (for tests, fuzzing and embedded resources).
 * @param[in] text  [len] bytes (need not be NUL-terminated; a NUL byte inside is an error).
 * @param[in] name  used as err->path (may be NULL: "<memory>").
 * @return as emgss_model_read() (never EMGSS_EIO).
 */
emgss_status emgss_model_parse(const char *text, size_t len, const char *name, emgss_est_cfg *cfg,
                               emgss_io_err *err);

/**
 * Checks that cfg can be written (every count in range, every stored value inside its
 * documented range): the checks emgss_model_write() makes before writing.
 * @return EMGSS_OK; EMGSS_EINVAL with err->message naming the field (line 0).
 */
emgss_status emgss_model_check(const emgss_est_cfg *cfg, emgss_io_err *err);

/**
 * The stored part of src in a zero-filled dst (padding included): exactly what writing src and
 * reading it back gives, so two configurations that store the same model compare equal with
 * memcmp after this. src must pass emgss_model_check() (otherwise dst is zeroed and the
 * function returns EMGSS_EINVAL). dst and src may be the same object.
 * @return EMGSS_OK; EMGSS_EINVAL; EMGSS_ENOMEM (out of memory for the scratch copy of
 *         sizeof(emgss_est_cfg) bytes: 43,528 in the double build, 22,416 in the float build).
 */
emgss_status emgss_model_canonical(emgss_est_cfg *dst, const emgss_est_cfg *src);

/**
 * Writes cfg as a C99 header for firmware, atomically (as emgss_model_write):
 *
 *     #ifndef <VAR>_H ... #define <VAR>_H
 *     #include "emgss/estimator.h"
 *     #if EMGSS_REAL_IS_FLOAT != 0      (the value of this build)
 *     #error "..."
 *     #endif
 *     static const emgss_est_cfg <var_name> = { .version = 1u, .fs_hz = 0x1.f4p+10, ... };
 *
 * Values are exact hex-float literals (emgss_real ones inside EMGSS_R(), so the float build
 * gets float constants with no -Wdouble-promotion / -Wfloat-conversion warning), each scalar
 * with its decimal value in a comment; enums by their constant names; only the meaningful
 * parts (the rest is zero, as in the file). The header also checks EMGSS_EST_CFG_VERSION,
 * EMGSS_UKF_MAX_N and EMGSS_UKF_MAX_M against the values at export.
 * @param[in] var_name  a C identifier ([A-Za-z_][A-Za-z0-9_]*, at most 63 characters); NULL
 *                      gives "emgss_model".
 * @return EMGSS_OK; EMGSS_EINVAL (bad var_name, or cfg fails emgss_model_check); EMGSS_EIO;
 *         EMGSS_ENOMEM (out of memory).
 */
emgss_status emgss_model_export_c(const char *path, const emgss_est_cfg *cfg, const char *var_name,
                                  emgss_io_err *err);

/** The real type an exported header is written for. */
typedef enum emgss_model_real {
    EMGSS_MODEL_REAL_BUILD = -1,  /**< this build's emgss_real (emgss_model_export_c) */
    EMGSS_MODEL_REAL_DOUBLE = 0,  /**< emgss_real = double (EMGSS_REAL_IS_FLOAT 0) */
    EMGSS_MODEL_REAL_FLOAT = 1    /**< emgss_real = float (EMGSS_REAL_IS_FLOAT 1, the firmware build) */
} emgss_model_real;

/**
 * As emgss_model_export_c(), for a build with the given real type, from any build: the
 * emgss_real values are rounded to it (round to nearest, as a build of that type reads the
 * model file) and the rounded cfg is checked again (emgss_model_check), so a double build can
 * export a float firmware's header. The header's checks name the type, EMGSS_EST_CFG_VERSION
 * and the capacities the model needs (EMGSS_UKF_MAX_N >= n, EMGSS_UKF_MAX_M >= m, and the
 * channel, joint and read-out capacities), and it defines <VAR>_BUF_LEN (emgss_est_buf_len),
 * <VAR>_FRAME_LEN, <VAR>_N_CH, <VAR>_N_JOINTS, <VAR>_N_STATE, <VAR>_N_MEAS (VAR upper case).
 * @return as emgss_model_export_c(); also EMGSS_EINVAL for a bad `real` or an emgss_real value
 *         beyond the float range when exporting for float.
 */
emgss_status emgss_model_export_c_real(const char *path, const emgss_est_cfg *cfg, const char *var_name,
                                       emgss_model_real real, emgss_io_err *err);

/**
 * As emgss_model_export_c_real(), with the stored names (names may be NULL): when it holds some, the
 * header also defines `<VAR>_CHANNEL_NAMES` and `<VAR>_JOINT_NAMES` (VAR upper-cased) as lists
 * of C string literals, in the model's channel / joint order, e.g.
 * `#define EMGSS_MODEL_CHANNEL_NAMES "RF_mV", "VM_mV", "BF_mV", "ST_mV"`.
 * @return as emgss_model_export_c_real(); EMGSS_EINVAL also for names that do not fit cfg
 *         (see emgss_model_write_names()).
 */
emgss_status emgss_model_export_c_names(const char *path, const emgss_est_cfg *cfg, const emgss_model_names *names,
                                        const char *var_name, emgss_model_real real, emgss_io_err *err);

#ifdef __cplusplus
}
#endif
#endif
