/* SPDX-License-Identifier: MIT */
/* model_file_internal.h: the one table of emgss_est_cfg fields that the model-file reader, writer, check and C export share (not installed). */
#ifndef EMGSS_MODEL_FILE_INTERNAL_H
#define EMGSS_MODEL_FILE_INTERNAL_H

#include <stddef.h>
#include "emgss/model_file.h"

/* The model file is four sources around this header: model_file_keys.c (the table and its
 * helpers), model_file_check.c (emgss_model_check, emgss_model_canonical), model_file_write.c
 * (emgss_model_write) and model_file_read.c (emgss_model_parse, emgss_model_read); export_c.c
 * (emgss_model_export_c) walks the same table.
 *
 * To add a cfg field: add one entry to emgss__mf_keys[] in model_file_keys.c (key name, C name,
 * type, range, unit) with `since` = the new EMGSS_MODEL_FILE_VERSION; reader, writer, check,
 * canonical form and C export all follow from the table. */

/** Value types. */
typedef enum emgss__mf_vt {
    EMGSS__MF_U8, EMGSS__MF_U16, EMGSS__MF_U32,
    EMGSS__MF_REAL,   /**< emgss_real */
    EMGSS__MF_F64,    /**< double */
    EMGSS__MF_INPUT,  /**< emgss_est_input */
    EMGSS__MF_INTEG,  /**< emgss_dyn_integrator */
    EMGSS__MF_SIGMA   /**< emgss_ukf_sigma_mode */
} emgss__mf_vt;

/** Dimensions: how many indices / values a key has, given the cfg read so far. */
typedef enum emgss__mf_dim {
    EMGSS__MF_D_NONE = 0,
    EMGSS__MF_D_CH,      /**< n_ch */
    EMGSS__MF_D_JOINT,   /**< n_joints */
    EMGSS__MF_D_PAIR,    /**< n_pairs */
    EMGSS__MF_D_STATE,   /**< n = 3 n_joints */
    EMGSS__MF_D_MEAS,    /**< m = n_ch n_feat + (ridge_n_lags ? n_joints (1 + ridge_vel) : 0) */
    EMGSS__MF_D_NF,      /**< EMGSS_EST_NF features (rms, wc, mav), written by name */
    EMGSS__MF_D_PSI,     /**< 3 coefficients of psi(load) */
    EMGSS__MF_D_CHFEAT,  /**< channels[i0].n_feat */
    EMGSS__MF_D_CHCOEF,  /**< 6 or 12 (channels[i0].n_joints) */
    EMGSS__MF_D_RIDGE,   /**< 1 + ridge_n_lags n_ch n_feat */
    EMGSS__MF_D_VJOINT,  /**< n_joints when the velocity read-out is on (ridge_n_lags and
                              ridge_vel), else 0 */
    EMGSS__MF_D_QUAD,    /**< ridge_n_quad n_ch n_feat (quadratic read-out weights) */
    EMGSS__MF_D_QJOINT,  /**< n_joints when the quadratic terms are on (ridge_n_lags and
                              ridge_n_quad), else 0 */
    EMGSS__MF_D_KONE,    /**< 1 when the kernel read-out is on (kread_n_k > 0), else 0 */
    EMGSS__MF_D_KLAG,    /**< kread_n_lags when it is on, else 0 */
    EMGSS__MF_D_KCH,     /**< n_ch n_feat when it is on, else 0 */
    EMGSS__MF_D_KIN,     /**< kread_n_lags n_ch n_feat when it is on, else 0 */
    EMGSS__MF_D_KPROTO   /**< kread_n_k */
} emgss__mf_dim;

/** Range flags. */
#define EMGSS__MF_LO_OPEN  1u  /**< lo excluded */
#define EMGSS__MF_HI_OPEN  2u  /**< hi excluded */
#define EMGSS__MF_HI_CH    4u  /**< hi = n_ch - 1 (a channel / muscle index) */
#define EMGSS__MF_HI_JOINT 8u  /**< hi = n_joints - 1 (a joint index) */

/** One value column of a key. */
typedef struct emgss__mf_col {
    const char *name;   /**< name in the file's comments and messages ("s0") */
    const char *cname;  /**< C designator inside the record (".s0", ".joint[0]") */
    emgss__mf_vt t;
    size_t off;         /**< byte offset inside the record */
    double lo, hi;      /**< closed range unless flagged; +-HUGE_VAL: unbounded (still finite) */
    unsigned flags;
    const char *unit;   /**< unit and meaning, for comments */
} emgss__mf_col;

/** One key (one line kind) of the model file. */
typedef struct emgss__mf_key {
    const char *key;            /**< base name in the file ("pair") */
    const char *cname;          /**< C designator of the record, printf with up to two %u ("pairs[%u]") */
    emgss__mf_dim idx[2];       /**< indices after the name (key.I.J) */
    size_t off;                 /**< offset of record [0][0] in emgss_est_cfg */
    size_t stride[2];           /**< bytes per index step; stride[0] == 0: compact matrix rows of
                                     `rep` values (Q, R, P0) */
    const emgss__mf_col *cols;  /**< record columns, or NULL: the single column `one` */
    unsigned n_cols;
    emgss__mf_col one;          /**< the column when cols == NULL */
    emgss__mf_dim rep;          /**< != NONE: the (single) column repeated this many times */
    unsigned phase;             /**< 0: scalars (the counts), 1: channel headers, 2: the rest */
    unsigned since;             /**< first model-file version with this key */
    const char *section;        /**< written as a section comment before the key, or NULL */
    const char *help;           /**< comment: meaning (and unit) */
} emgss__mf_key;

extern const emgss__mf_key emgss__mf_keys[];
extern const size_t emgss__mf_n_keys;

/** Count of a dimension for cfg (i0: the first index, for per-channel dimensions). */
size_t emgss__mf_dim_count(emgss__mf_dim d, const emgss_est_cfg *cfg, size_t i0);
/** Number of value columns of k's line [i0][i1]. */
size_t emgss__mf_n_values(const emgss__mf_key *k, const emgss_est_cfg *cfg, size_t i0);
/** Column of value v. */
const emgss__mf_col *emgss__mf_col_of(const emgss__mf_key *k, size_t v);
/** Byte offset of value v of k's line [i0][i1] in emgss_est_cfg. */
size_t emgss__mf_offset(const emgss__mf_key *k, const emgss_est_cfg *cfg, size_t i0, size_t i1, size_t v);
/** Size in bytes of a value type. */
size_t emgss__mf_size(emgss__mf_vt t);
/** The value at p as a double (enums as their int value). */
double emgss__mf_get(emgss__mf_vt t, const void *p);
/** Enum names: file name (lower case) and C constant of value i; NULL past the end. */
const char *emgss__mf_enum_name(emgss__mf_vt t, size_t i);
const char *emgss__mf_enum_cname(emgss__mf_vt t, size_t i);
/** C designator of value v of k's line [i0][i1] (".pairs[2].s0", ".Q[13]"), into buf[cap]. */
void emgss__mf_cpath(const emgss__mf_key *k, const emgss_est_cfg *cfg, size_t i0, size_t i1, size_t v,
                     char *buf, size_t cap);
/** Calls fn(ctx, k, i0, i1) for every stored line of the keys of `phase` (all phases if
 *  phase < 0), in table order (the file's order), with counts taken from c; stops at and
 *  returns the first non-zero return of fn. */
typedef int (*emgss__mf_visit_fn)(void *ctx, const emgss__mf_key *k, size_t i0, size_t i1);
int emgss__mf_visit(const emgss_est_cfg *c, int phase, emgss__mf_visit_fn fn, void *ctx);
/** Formats v of type t as the file writes it ("2000", "0.10000000000000001", "raw"). buf >= 48. */
void emgss__mf_format(emgss__mf_vt t, double v, char *buf);

/** Capacity of a dimension: an index at or beyond it is never valid, whatever the counts. */
size_t emgss__mf_dim_cap(emgss__mf_dim d);
/** What a dimension counts, for messages ("n_ch", "1 + ridge_n_lags n_ch n_feat"); "" for NONE. */
const char *emgss__mf_dim_what(emgss__mf_dim d);
/** File names of the EMGSS__MF_D_NF index: "rms", "wc", "mav". */
extern const char *const emgss__mf_feat_names[EMGSS_EST_NF];
/** Stores v (already checked to fit: integer, in range, valid enum) at p as type t. */
void emgss__mf_set(emgss__mf_vt t, void *p, double v);
/** 1 for the enum types (INPUT, INTEG, SIGMA). */
int emgss__mf_is_enum(emgss__mf_vt t);
/** 1 for the unsigned integer types (U8, U16, U32). */
int emgss__mf_is_int(emgss__mf_vt t);
/** Number of values of enum type t (0 for a non-enum). */
size_t emgss__mf_enum_count(emgss__mf_vt t);
/** Parses exactly [s, e) as a decimal number (no inf/nan); 1 on success. */
int emgss__mf_parse_num(const char *s, const char *e, double *out);
/** col's range for cfg c as text ("1..16", "(-1, 1)", ">= 0", "any finite number"), into buf[cap]. */
void emgss__mf_range_text(const emgss__mf_col *col, const emgss_est_cfg *c, char *buf, size_t cap);
/** 1 when v (as stored in type col->t) is finite and inside col's range for cfg c. */
int emgss__mf_in_range(const emgss__mf_col *col, const emgss_est_cfg *c, double v);
/** Cross-field checks that guard the array sizes (state and measurement lengths against the UKF
 *  capacities, ridge sizes, fs_hz of raw input), made by emgss_model_check and by the reader
 *  after the scalars. Returns msg (filled, cap bytes) or NULL when c passes; *key_name gets the
 *  key to blame. */
const char *emgss__mf_check_dims(const emgss_est_cfg *c, char *msg, size_t cap, const char **key_name);

/* ---- the names keys (model_file_names.c): channel_names, joint_names (version 6) */

/** 1 when the key line content [q, e) is a names key: *which = 0 channel_names, 1 joint_names,
 *  *vals = just past its '='. */
int emgss__mf_names_key(const char *q, const char *e, int *which, const char **vals);
/** Decodes the blank-separated %XX-escaped names of [p, e) into dst[cap] (NUL-terminated,
 *  EMGSS_MODEL_NAME_MAX bytes each); *n their number. NULL on success, else a message (static
 *  or in msg[msg_cap]) and *at the byte where it went wrong. */
const char *emgss__mf_names_decode(const char *p, const char *e, char (*dst)[EMGSS_MODEL_NAME_MAX], unsigned cap,
                                   unsigned *n, const char **at, char *msg, size_t msg_cap);
/** Checks names against c (counts 0 or c's, names non-empty and short enough): NULL, or a
 *  message in msg[cap]. */
const char *emgss__mf_names_check(const emgss_model_names *names, const emgss_est_cfg *c, char *msg, size_t cap);
/** Writes the names lines (none when names is NULL or its counts are 0). */
void emgss__mf_names_write(emgss_io_writer *w, const emgss_model_names *names);

#endif
