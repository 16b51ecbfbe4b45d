/* SPDX-License-Identifier: MIT */
/* trial.c: reading recorded trials (delimited text, .sto, manifests) for the CLI. */
#define _POSIX_C_SOURCE 200809L
#include <ctype.h>
#include <errno.h>
#include <sys/stat.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <unistd.h>

#include "cli.h"

const char cli_trial_help[] =
    "Reading trials (files or manifests; a manifest is a CSV with emg_file,angle_file,load_kg):\n"
    "  --emg COLS         EMG columns by 1-based index, range or name (default: all columns\n"
    "                     but time, angle and *_true_* columns), e.g. 1-4 or RF,BF\n"
    "  --emg-names NAMES  names of the EMG columns, in their order, for every trial (default:\n"
    "                     the file's); pooled trials and a model's channels are matched by name\n"
    "  --angle COLS       angle columns (default: *_angle_deg / *_angle_rad, else the last)\n"
    "  --angles FILE      angles in another file (.sto/.mot/.csv with a time column),\n"
    "                     aligned on time by linear interpolation\n"
    "  --fs HZ            EMG sampling rate (500..4000), or the row rate of --input\n"
    "                     envelope|activation (10..1000) (default: the manifest's fs_hz,\n"
    "                     else the time column, else the header's 'N samples per second';\n"
    "                     estimate and features --model: the model's rate when the file\n"
    "                     states none; a rate other than the model's is an error)\n"
    "  --angle-fs HZ      rate the angle was recorded at (informative; held samples are fine)\n"
    "  --angle-unit U     deg or rad (default: from the column name, else deg)\n"
    "  --joint NAMES      joint names of the angle columns, e.g. knee or knee,ankle\n"
    "  --load KG          external load of the trials (manifests give it per trial;\n"
    "                     else the '# emgss simulate: ... load_kg=N' header line)\n"
    "  --angle-sign S     [JOINT=]1|-1,...: negate a joint's angle on read (and undo it in\n"
    "                     estimate's output), e.g. knee=-1 for OpenSim's knee_angle_r\n"
    "  --angle-offset D   [JOINT=]DEG,...: add DEG to a joint's angle on read (after the\n"
    "                     sign; undone in estimate's output), e.g. knee=10\n";

void cli_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("emgss: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

void cli_print_err(const emgss_io_err *e)
{
    char buf[EMGSS_IO_PATH_MAX + EMGSS_IO_MSG_MAX + 64];
    emgss_io_err_format(e, buf, sizeof buf);
    fprintf(stderr, "emgss: %s\n", buf);
}

void cli_json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; p++) {
        switch (*p) {
        case '"': fputs("\\\"", f); break;
        case '\\': fputs("\\\\", f); break;
        case '\b': fputs("\\b", f); break;
        case '\f': fputs("\\f", f); break;
        case '\n': fputs("\\n", f); break;
        case '\r': fputs("\\r", f); break;
        case '\t': fputs("\\t", f); break;
        default:
            if (*p < 0x20) fprintf(f, "\\u%04x", (unsigned)*p);
            else fputc(*p, f);
        }
    }
    fputc('"', f);
}

const char *cli_base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

int cli_num(const char *opt, const char *val, double lo, double hi, double *out)
{
    char *end;
    if (!val) { cli_error("%s needs a value", opt); return -1; }
    double v = strtod(val, &end);
    if (end == val || *end != '\0' || !isfinite(v) || v < lo || v > hi) {
        cli_error("%s: '%s' is not a number in [%g, %g]", opt, val, lo, hi);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_count(const char *opt, const char *val, double lo, double hi, double *out)
{
    double v;
    if (cli_num(opt, val, lo, hi, &v)) return -1;
    if (v != floor(v)) {
        cli_error("%s: '%s' is not a whole number", opt, val);
        return -1;
    }
    *out = v;
    return 0;
}

int cli_check_out(const char *opt, const char *path)
{
    struct stat st;
    if (!path || !*path) { cli_error("%s: no file name given", opt); return 1; }
    if (!strcmp(path, "-")) return 0;
    if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) { cli_error("%s %s: cannot write: is a folder", opt, path); return 1; }
    const char *slash = strrchr(path, '/');
    char *dir = slash ? strndup(path, slash == path ? 1 : (size_t)(slash - path)) : strdup(".");
    if (!dir) { cli_error("out of memory"); return 1; }
    const char *why = NULL;
    if (stat(dir, &st) != 0) why = strerror(errno);
    else if (!S_ISDIR(st.st_mode)) why = "not a folder";
    else if (access(dir, W_OK | X_OK) != 0) why = strerror(errno);
    if (why) cli_error("%s %s: cannot write: %s (%s)", opt, path, why, dir);
    free(dir);
    return why != NULL;
}

int cli_split_eq(int argc, char **argv, int *out_argc, char ***out_argv)
{
    char **v = calloc((size_t)argc * 2 + 1, sizeof *v);
    int n = 0;
    if (!v) return 1;
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i], *eq = i > 0 && a[0] == '-' && a[1] == '-' ? strchr(a, '=') : NULL;
        if (eq && eq > a + 2) {
            v[n++] = strndup(a, (size_t)(eq - a));
            v[n++] = strdup(eq + 1);
        } else {
            v[n++] = strdup(a);
        }
        if (!v[n - 1] || (eq && eq > a + 2 && !v[n - 2])) {
            for (int k = 0; k < n; k++) free(v[k]);
            free(v);
            return 1;
        }
    }
    *out_argc = n;
    *out_argv = v;
    return 0;
}

int cli_parse_trial_opt(const char *arg, const char *val, cli_trial_opts *o, int *consumed)
{
    *consumed = 0;
    if (!strcmp(arg, "--emg")) o->emg_spec = val;
    else if (!strcmp(arg, "--emg-names")) o->emg_names = val;
    else if (!strcmp(arg, "--angle")) o->angle_spec = val;
    else if (!strcmp(arg, "--angles")) o->angles_file = val;
    else if (!strcmp(arg, "--joint")) o->joints = val;
    else if (!strcmp(arg, "--angle-sign")) o->angle_sign = val;
    else if (!strcmp(arg, "--angle-offset")) o->angle_offset = val;
    else if (!strcmp(arg, "--fs")) { if (cli_num(arg, val, 10, 4000, &o->fs_hz)) return 2; }
    else if (!strcmp(arg, "--angle-fs")) { if (cli_num(arg, val, 1, 100000, &o->angle_fs_hz)) return 2; }
    else if (!strcmp(arg, "--load")) { if (cli_num(arg, val, 0, 1000, &o->load_kg)) return 2; o->has_load = 1; }
    else if (!strcmp(arg, "--angle-unit")) {
        if (val && !strcmp(val, "deg")) o->angle_unit = 1;
        else if (val && !strcmp(val, "rad")) o->angle_unit = 2;
        else { cli_error("--angle-unit: '%s' is not deg or rad", val ? val : ""); return 2; }
    } else return 0;
    if (!val) { cli_error("%s needs a value", arg); return 2; }
    *consumed = 2;
    return 0;
}

/* One --angle-sign / --angle-offset spec into v[n] (left as they are for joints it does not
 * name). is_sign: values 1 or -1, else degrees in [-360, 360] (stored in rad). 0 or 1. */
static int angle_spec(const char *opt, const char *spec, int is_sign, const char *where, const char *const *jn,
                      const char *const *coord, unsigned n, double *v)
{
    for (const char *p = spec; p && *p;) {
        const char *c = strchr(p, ','), *e = c ? c : p + strlen(p), *eq = memchr(p, '=', (size_t)(e - p));
        char name[128] = "", num[64] = "";
        if (eq) snprintf(name, sizeof name, "%.*s", (int)(eq - p), p);
        snprintf(num, sizeof num, "%.*s", (int)(e - (eq ? eq + 1 : p)), eq ? eq + 1 : p);
        char *end;
        double x = strtod(num, &end);
        if (end == num || *end || !isfinite(x) || (is_sign ? (x != 1 && x != -1) : fabs(x) > 360)) {
            cli_error("%s: '%.*s' is not %s", opt, (int)(e - p), p,
                      is_sign ? "[JOINT=]1 or [JOINT=]-1" : "[JOINT=]DEGREES (-360..360)");
            return 1;
        }
        int hit = 0;
        for (unsigned j = 0; j < n; j++)
            if (!eq || (jn[j] && !strcasecmp(jn[j], name)) || (coord && coord[j] && !strcasecmp(coord[j], name))) {
                v[j] = x;
                hit = 1;
            }
        if (!hit && eq) {
            char list[256] = "";
            for (unsigned j = 0, len = 0; j < n && len < sizeof list; j++)
                len += (unsigned)snprintf(list + len, sizeof list - len, "%s%s", j ? ", " : "", jn[j] ? jn[j] : "?");
            cli_error("%s: '%s' is not a joint of %s (its joints: %s)", opt, name, where, n ? list : "none");
            return 1;
        }
        p = c ? c + 1 : NULL;
    }
    return 0;
}

double cli_angle_in(double v, double to_rad, double sign, double off_deg)
{
    const double d2r = 3.14159265358979323846 / 180.0;
    /* in the file's unit first: (v - 10) + 10 is v again, so an offset file reads as the original */
    return to_rad == 1.0 ? sign * v + off_deg * d2r : (sign * v + off_deg) * to_rad;
}

int cli_angle_conv(const cli_trial_opts *o, const char *where, const char *const *jn, const char *const *coord,
                   unsigned n, double *sign, double *off_deg)
{
    for (unsigned j = 0; j < n; j++) { sign[j] = 1; off_deg[j] = 0; }
    if (angle_spec("--angle-sign", o->angle_sign, 1, where, jn, coord, n, sign)) return 1;
    return angle_spec("--angle-offset", o->angle_offset, 0, where, jn, coord, n, off_deg);
}

static int ends_with_ci(const char *s, const char *suf)
{
    size_t ls = strlen(s), lf = strlen(suf);
    return ls >= lf && strcasecmp(s + ls - lf, suf) == 0;
}
static int is_time_name(const char *s) { return !strcasecmp(s, "time") || !strcasecmp(s, "time_s") || !strcasecmp(s, "t"); }
static int is_angle_name(const char *s) { return ends_with_ci(s, "_angle_deg") || ends_with_ci(s, "_angle_rad"); }
static int is_truth_name(const char *s) { return ends_with_ci(s, "_true_deg") || ends_with_ci(s, "_true_rad"); }

static char *xstrdup(const char *s)
{
    char *d = strdup(s ? s : "");
    if (!d) cli_error("out of memory");
    return d;
}

/* Joint name from an angle column name: "knee_angle_deg" -> "knee" (NULL: out of memory). */
static char *joint_from_col(const char *col)
{
    const char *p = strstr(col, "_angle");
    size_t n = p ? (size_t)(p - col) : strlen(col);
    char *d = malloc(n + 1);
    if (!d) { cli_error("out of memory"); return NULL; }
    memcpy(d, col, n);
    d[n] = '\0';
    return d;
}

/* An angle column named JOINT_angle...: "knee_angle_deg", OpenSim's "knee_angle_r". */
static int has_joint_prefix(const char *nm) { return nm && strstr(nm, "_angle") && strstr(nm, "_angle") != nm; }

/* Split "a,b" joint names into names[] (at most cap), their number into *n. 0 or 1 (out of
 * memory: the names split so far stay in names[] for the caller to free). */
static int split_names(const char *s, char **names, unsigned cap, unsigned *n)
{
    *n = 0;
    while (s && *s && *n < cap) {
        const char *c = strchr(s, ',');
        size_t l = c ? (size_t)(c - s) : strlen(s);
        char *d = malloc(l + 1);
        if (!d) { cli_error("out of memory"); return 1; }
        memcpy(d, s, l);
        d[l] = '\0';
        names[(*n)++] = d;
        s = c ? c + 1 : NULL;
    }
    return 0;
}

typedef struct grow { double *v; size_t n, cap; } grow;
/* Append k values; 0 or 1 (out of memory, printed; g keeps what it had). */
static int grow_push(grow *g, const double *x, size_t k)
{
    if (k == 0) return 0;
    if (g->n + k > g->cap) {
        size_t cap = g->cap ? 2 * g->cap : 65536;
        while (cap < g->n + k) cap *= 2;
        double *v = realloc(g->v, cap * sizeof *v);
        if (!v) { cli_error("out of memory"); return 1; }
        g->v = v;
        g->cap = cap;
    }
    memcpy(g->v + g->n, x, k * sizeof *x);
    g->n += k;
    return 0;
}

/* The time, angle and EMG columns of an open reader from the options (shared by whole-file
 * loading and streaming). Returns 0, or prints the error and returns 1. */
static int pick_columns(emgss_io_reader *r, const char *path, const char *angles_path, const cli_trial_opts *o,
                        size_t *emg_idx, size_t *n_emg, size_t *ang_idx, size_t *n_ang, size_t *tcol_out)
{
    emgss_io_err err;
    const size_t nc = r->n_cols;
    const char *const *names = (const char *const *)r->names;
    *n_emg = *n_ang = 0;
    size_t tcol = r->time_col;
    if (tcol == EMGSS_IO_NO_COL)
        for (size_t c = 0; c < nc; c++) if (names[c] && is_time_name(names[c])) { tcol = c; break; }
    unsigned char *taken = calloc(nc ? nc : 1, 1);
    if (!taken) { cli_error("out of memory"); return 1; }
    if (tcol != EMGSS_IO_NO_COL) taken[tcol] = 1;
    /* angle columns */
    if (!angles_path) {
        if (o->angle_spec) {
            if (emgss_io_select(o->angle_spec, "--angle", names, nc, ang_idx, CLI_MAX_JOINTS, n_ang, &err) != EMGSS_OK) {
                cli_print_err(&err);
                goto fail;
            }
        } else {
            for (size_t c = 0; c < nc && *n_ang < CLI_MAX_JOINTS; c++)
                if (names[c] && is_angle_name(names[c])) ang_idx[(*n_ang)++] = c;
            if (*n_ang == 0 && !o->emg_spec && nc >= 2 && (int)(nc - 1) != (int)tcol) ang_idx[(*n_ang)++] = nc - 1;
        }
        for (size_t i = 0; i < *n_ang; i++) taken[ang_idx[i]] = 1;
    }
    /* EMG columns */
    if (o->emg_spec) {
        if (emgss_io_select(o->emg_spec, "--emg", names, nc, emg_idx, EMGSS_EST_MAX_CH, n_emg, &err) != EMGSS_OK) {
            cli_print_err(&err);
            goto fail;
        }
    } else {
        for (size_t c = 0; c < nc; c++) {
            if (taken[c] || (names[c] && (is_truth_name(names[c]) || is_angle_name(names[c])))) continue;
            if (*n_emg == EMGSS_EST_MAX_CH) {
                cli_error("%s: more than %u EMG columns; choose them with --emg", path, EMGSS_EST_MAX_CH);
                goto fail;
            }
            emg_idx[(*n_emg)++] = c;
        }
    }
    if (*n_emg == 0) { cli_error("%s: no EMG columns (choose them with --emg)", path); goto fail; }
    if (o->need_angle && *n_ang == 0 && !angles_path) {
        cli_error("%s: no angle column (choose it with --angle, or give --angles FILE)", path);
        goto fail;
    }
    *tcol_out = tcol;
    free(taken);
    return 0;
fail:
    free(taken);
    return 1;
}

/* What load_one gathers before it hands it to the trial. */
typedef struct load_state {
    grow emg, ang, tim;        /* rows: EMG [n n_emg], angles [n n_ang], times [n] */
    size_t emg_idx[EMGSS_EST_MAX_CH + 1], ang_idx[CLI_MAX_JOINTS + 1], n_emg, n_ang, tcol;
    char *jn[CLI_MAX_JOINTS];  /* joint names */
    char *coord[CLI_MAX_JOINTS]; /* the angle columns' names */
    unsigned n_jn;
    int angle_unit;            /* 0 auto, 1 deg, 2 rad */
} load_state;

static void load_state_free(load_state *s)
{
    free(s->emg.v);
    free(s->ang.v);
    free(s->tim.v);
    for (unsigned i = 0; i < CLI_MAX_JOINTS; i++) { free(s->jn[i]); free(s->coord[i]); }
}

/* Every row of the reader into s (EMG, angle and time columns). 0 or 1 (printed). */
static int read_rows(emgss_io_reader *r, load_state *s)
{
    emgss_io_err err;
    const double *row;
    for (;;) {
        if (emgss_io_reader_next(r, &row, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
        if (!row) return 0;
        double e[EMGSS_EST_MAX_CH], a[CLI_MAX_JOINTS];
        for (size_t i = 0; i < s->n_emg; i++) e[i] = row[s->emg_idx[i]];
        for (size_t i = 0; i < s->n_ang; i++) a[i] = row[s->ang_idx[i]];
        if (grow_push(&s->emg, e, s->n_emg) || grow_push(&s->ang, a, s->n_ang)) return 1;
        if (s->tcol != EMGSS_IO_NO_COL && grow_push(&s->tim, &row[s->tcol], 1)) return 1;
    }
}

/* The angle columns of an --angles table (by --angle, else by name, else the one beside the
 * time column) into aidx[*na]; its time column into *atc. 0 or 1 (printed). */
static int angles_columns(const emgss_io_table *at, const char *angles_path, const cli_trial_opts *o, size_t *atc,
                          size_t *aidx, size_t *na)
{
    emgss_io_err err;
    *na = 0;
    *atc = at->time_col;
    if (*atc == EMGSS_IO_NO_COL)
        for (size_t c = 0; c < at->n_cols; c++) if (at->names[c] && is_time_name(at->names[c])) { *atc = c; break; }
    if (*atc == EMGSS_IO_NO_COL) {
        cli_error("%s: no time column: an --angles file needs one to be aligned", angles_path);
        return 1;
    }
    if (o->angle_spec) {
        if (emgss_io_select(o->angle_spec, "--angle", (const char *const *)at->names, at->n_cols, aidx, CLI_MAX_JOINTS,
                            na, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    } else {
        for (size_t c = 0; c < at->n_cols && *na < CLI_MAX_JOINTS; c++)
            if (c != *atc && at->names[c] && (strstr(at->names[c], "angle") || is_angle_name(at->names[c]))) aidx[(*na)++] = c;
        if (*na == 0 && at->n_cols == 2) aidx[(*na)++] = *atc == 0 ? 1 : 0;
    }
    if (*na == 0) { cli_error("%s: cannot tell the angle column; choose it with --angle", angles_path); return 1; }
    return 0;
}

/* Angles from another file, interpolated at the EMG rows' times (the time column, else
 * i / fs_hz), into s->ang; joint names from its columns unless --joint gave them. 0 or 1. */
static int load_angles_file(const char *angles_path, const cli_trial_opts *o, size_t n_samples, double fs_hz,
                            load_state *s)
{
    emgss_io_table at;
    emgss_io_err err;
    size_t atc, aidx[CLI_MAX_JOINTS + 1], na = 0;
    if (emgss_io_load(angles_path, NULL, NULL, 0, &at, &err) != EMGSS_OK) {
        cli_print_err(&err);
        emgss_io_table_free(&at);
        return 1;
    }
    int rc = 1;
    double *ts = NULL, *ys = NULL, *td = NULL;
    if (angles_columns(&at, angles_path, o, &atc, aidx, &na)) goto done;
    ts = malloc((at.n_rows ? at.n_rows : 1) * sizeof *ts);
    ys = malloc((at.n_rows ? at.n_rows : 1) * na * sizeof *ys);
    td = malloc((n_samples ? n_samples : 1) * sizeof *td);
    double *av = realloc(s->ang.v, (n_samples ? n_samples : 1) * na * sizeof *av);
    if (av) s->ang.v = av;
    if (!ts || !ys || !td || !av) { cli_error("out of memory"); goto done; }
    for (size_t i = 0; i < at.n_rows; i++) {
        ts[i] = at.v[i * at.n_cols + atc];
        for (size_t j = 0; j < na; j++) ys[i * na + j] = at.v[i * at.n_cols + aidx[j]];
    }
    for (size_t i = 0; i < n_samples; i++) td[i] = s->tim.n == n_samples ? s->tim.v[i] : (double)i / fs_hz;
    size_t first = 0, count = 0;
    if (emgss_io_interp(ts, ys, at.n_rows, na, td, n_samples, s->ang.v, &first, &count, &err) != EMGSS_OK) {
        cli_print_err(&err);
        goto done;
    }
    if (s->angle_unit == 0 && at.in_degrees == 0) s->angle_unit = 2;
    if (s->angle_unit == 0 && at.in_degrees == 1) s->angle_unit = 1;
    s->n_ang = na;
    for (size_t j = 0; j < na; j++)
        if (!(s->coord[j] = xstrdup(at.names[aidx[j]] ? at.names[aidx[j]] : ""))) goto done;
    /* joint names from the angle columns unless --joint gave them */
    if (s->n_jn == 0) {
        for (size_t j = 0; j < na; j++)
            if (!(s->jn[j] = joint_from_col(at.names[aidx[j]] ? at.names[aidx[j]] : "joint"))) goto done;
        s->n_jn = (unsigned)na;
    }
    rc = 0;
done:
    free(ts); free(ys); free(td);
    emgss_io_table_free(&at);
    return rc;
}

/* Joint names of same-file angle columns when --joint gave none. 0 or 1 (out of memory). */
static int joint_names_of(const char *const *names, load_state *s)
{
    for (size_t j = 0; j < s->n_ang; j++)
        if (!(s->coord[j] = xstrdup(names[s->ang_idx[j]]))) return 1;
    if (!s->n_ang || s->n_jn) return 0;
    for (size_t j = 0; j < s->n_ang; j++) {
        const char *nm = names[s->ang_idx[j]];
        s->jn[j] = has_joint_prefix(nm) ? joint_from_col(nm) : xstrdup(j == 0 ? "knee" : "ankle");
        if (!s->jn[j]) return 1;
    }
    s->n_jn = (unsigned)s->n_ang;
    return 0;
}

/* The names of the EMG columns emg_idx[n_emg] of names[] into out[] (malloc'd): --emg-names
 * in their order, else the file's, else "chK". 0, or 1 (printed: --emg-names naming another
 * number of channels or an empty name, out of memory; out[] holds what was named so far). */
static int emg_names_of(const char *path, const cli_trial_opts *o, const char *const *names, const size_t *emg_idx,
                        size_t n_emg, char **out)
{
    char *given[EMGSS_EST_MAX_CH + 1] = {NULL};
    unsigned n_given = 0;
    int rc = 1;
    if (o->emg_names) {
        if (split_names(o->emg_names, given, EMGSS_EST_MAX_CH + 1, &n_given)) goto done;
        if (n_given != n_emg) {
            cli_error("%s: --emg-names names %u channel(s) but there are %zu EMG columns", path, n_given, n_emg);
            goto done;
        }
        for (unsigned i = 0; i < n_given; i++)
            if (!*given[i]) { cli_error("--emg-names: an empty name in '%s'", o->emg_names); goto done; }
    }
    for (size_t i = 0; i < n_emg; i++) {
        const char *nm = names[emg_idx[i]];
        char tmpn[32];
        snprintf(tmpn, sizeof tmpn, "ch%zu", i + 1);
        if (n_given) { out[i] = given[i]; given[i] = NULL; }
        else if (!(out[i] = xstrdup(nm && *nm ? nm : tmpn))) goto done;
    }
    rc = 0;
done:
    for (unsigned i = 0; i <= EMGSS_EST_MAX_CH; i++) free(given[i]);
    return rc;
}

/* The loaded rows into the trial t (it takes the arrays); angles to radians. 0 or 1. */
static int fill_trial(const char *path, const char *const *names, int same_file_angles, const cli_trial_opts *o,
                      load_state *s, cli_trial *t)
{
    t->n_ch = (unsigned)s->n_emg;
    if (emg_names_of(path, o, names, s->emg_idx, s->n_emg, t->ch_name)) return 1;
    if (s->n_ang && s->n_jn != s->n_ang) {
        cli_error("%s: --joint names %u joints but there are %zu angle columns", path, s->n_jn, s->n_ang);
        return 1;
    }
    t->n_joints = (unsigned)s->n_ang;
    for (unsigned j = 0; j < s->n_jn && j < CLI_MAX_JOINTS; j++) { t->joint_name[j] = s->jn[j]; s->jn[j] = NULL; }
    if (s->n_ang) {
        int unit = s->angle_unit;
        if (unit == 0 && same_file_angles && names[s->ang_idx[0]] && ends_with_ci(names[s->ang_idx[0]], "_rad")) unit = 2;
        double k = unit == 2 ? 1.0 : 3.14159265358979323846 / 180.0;
        for (size_t j = 0; j < s->n_ang; j++) { t->coord_name[j] = s->coord[j]; s->coord[j] = NULL; }
        if (cli_angle_conv(o, path, (const char *const *)t->joint_name, (const char *const *)t->coord_name,
                           t->n_joints, t->angle_sign, t->angle_off_deg))
            return 1;
        for (size_t i = 0; i < t->n_samples * s->n_ang; i++) {
            const size_t j = i % s->n_ang;
            s->ang.v[i] = cli_angle_in(s->ang.v[i], k, t->angle_sign[j], t->angle_off_deg[j]);
        }
        t->angle_rad = s->ang.v;
        s->ang.v = NULL;
    }
    t->emg = s->emg.v;
    s->emg.v = NULL;
    if (!(t->path = xstrdup(path))) return 1;
    return 0;
}

/* An angle column with no finite value, or the same value in every row, is no recorded angle:
 * 1 (printed, naming it), else 0. */
static int angles_usable(const char *path, const char *const *names, int same_file, size_t n_samples,
                         const load_state *s)
{
    for (size_t j = 0; j < s->n_ang; j++) {
        double lo = CLI_INF, hi = -CLI_INF;
        for (size_t i = 0; i < n_samples; i++) {
            double v = s->ang.v[i * s->n_ang + j];
            if (isfinite(v)) { lo = v < lo ? v : lo; hi = v > hi ? v : hi; }
        }
        char what[160];
        if (same_file) snprintf(what, sizeof what, "angle column %zu '%s'", s->ang_idx[j] + 1, names[s->ang_idx[j]]);
        else snprintf(what, sizeof what, "angle '%s' (from --angles)", s->jn[j] ? s->jn[j] : "?");
        if (lo > hi) {
            cli_error("%s: %s has no values (empty or NaN in every row): choose the angle with --angle", path, what);
            return 1;
        }
        if (lo == hi) {
            cli_error("%s: %s is constant (%g in every row): not a recorded angle; choose it with --angle", path, what,
                      lo);
            return 1;
        }
    }
    return 0;
}

static void trial_free(cli_trial *t);

/* One trial file (angles from it or from angles_path). 0, or 1 (printed; *t left empty). */
static int load_one(const char *path, const char *angles_path, const cli_trial_opts *o, double fs_hz,
                    double load_kg, const char *joint_names, int angle_unit, cli_trial *t)
{
    emgss_io_reader r;
    emgss_io_err err;
    load_state s;
    memset(t, 0, sizeof *t);
    memset(&r, 0, sizeof r);
    memset(&s, 0, sizeof s);
    s.angle_unit = angle_unit;
    int rc = 1;
    if (emgss_io_reader_open(&r, path, NULL, &err) != EMGSS_OK) { cli_print_err(&err); goto out; }
    const char *const *names = (const char *const *)r.names;
    if (pick_columns(&r, path, angles_path, o, s.emg_idx, &s.n_emg, s.ang_idx, &s.n_ang, &s.tcol)) goto out;
    emgss_io_reader_require(&r, s.emg_idx, s.n_emg);
    if (!angles_path && emgss_io_reader_gaps(&r, s.ang_idx, s.n_ang) != EMGSS_OK) { cli_error("out of memory"); goto out; }
    if (read_rows(&r, &s)) goto out;
    if (r.n_gaps && o->need_angle)
        fprintf(stderr, "emgss: note: %s: %zu angle cells are empty or NaN: gaps, skipped in fitting and scoring\n",
                path, r.n_gaps);
    t->n_gaps = r.n_gaps;
    t->n_samples = s.emg.n / s.n_emg; /* n_emg >= 1 (pick_columns) */
    /* sampling rate: the option or manifest, else the time column, else the header */
    const char *from = o->fs_hz > 0 ? "--fs" : "the manifest's fs_hz";
    if (!(fs_hz > 0) && s.tim.n >= 2) {
        double dt = (s.tim.v[s.tim.n - 1] - s.tim.v[0]) / (double)(s.tim.n - 1);
        if (dt > 0) { fs_hz = floor(1.0 / dt + 0.5); from = "its time column"; }
    }
    if (!(fs_hz > 0) && r.header_fs_hz < 0) {
        cli_error("%s: the header states different sampling rates: give --fs HZ", path);
        goto out;
    }
    if (!(fs_hz > 0) && r.header_fs_hz > 0) { fs_hz = r.header_fs_hz; from = "its header"; }
    if (!(fs_hz > 0) && o->model_fs_hz > 0) { fs_hz = o->model_fs_hz; from = "the model's: the file states none"; }
    if (!(fs_hz > 0)) {
        cli_error("%s: sampling rate unknown: give --fs HZ (no time column, no rate in the header, no manifest fs_hz)",
                  path);
        goto out;
    }
    t->fs_from = from;
    t->fs_hz = fs_hz;
    t->load_kg = load_kg;
    t->load_from = o->has_load ? "--load" : "the manifest";
    if (load_kg < 0) { /* a file named on the command line, no --load: its header's, else none */
        t->load_kg = r.header_load_kg >= 0 ? r.header_load_kg : 0.0;
        t->load_from = r.header_load_kg >= 0 ? "its header" : NULL;
        if (r.header_load_kg == -2) {
            cli_error("%s: the header states different loads (load_kg=): give --load KG", path);
            goto out;
        }
    }
    if (split_names(joint_names, s.jn, CLI_MAX_JOINTS, &s.n_jn)) goto out;
    if (angles_path ? load_angles_file(angles_path, o, t->n_samples, fs_hz, &s) : joint_names_of(names, &s)) goto out;
    if (o->need_angle && angles_usable(path, names, !angles_path, t->n_samples, &s)) goto out;
    rc = fill_trial(path, names, !angles_path, o, &s, t);
out:
    if (rc) trial_free(t);
    load_state_free(&s);
    emgss_io_reader_close(&r);
    return rc;
}

static int is_manifest(const char *path)
{
    if (ends_with_ci(path, ".manifest.csv") || ends_with_ci(path, "manifest.csv")) return 1;
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    char line[4096];
    int yes = 0;
    while (fgets(line, sizeof line, f)) {
        if (line[0] == '#' || line[0] == '\n' || line[0] == '\r') continue;
        for (char *p = line; *p; p++) *p = (char)tolower((unsigned char)*p);
        yes = strstr(line, "emg_file") != NULL;
        break;
    }
    fclose(f);
    return yes;
}

/* Room for one more trial in *t (of *cap). 0 or 1 (out of memory, printed). */
static int trials_reserve(cli_trial **t, size_t n, size_t *cap)
{
    if (n < *cap) return 0;
    size_t c = *cap ? 2 * *cap : 16;
    cli_trial *nt = realloc(*t, c * sizeof *nt);
    if (!nt) { cli_error("out of memory"); return 1; }
    *t = nt;
    *cap = c;
    return 0;
}

static void trial_free(cli_trial *t)
{
    free(t->path);
    free(t->emg);
    free(t->angle_rad);
    for (unsigned c = 0; c < EMGSS_EST_MAX_CH; c++) free(t->ch_name[c]);
    for (unsigned j = 0; j < CLI_MAX_JOINTS; j++) { free(t->joint_name[j]); free(t->coord_name[j]); }
    free(t->subject);
    memset(t, 0, sizeof *t);
}

/* The trials of one manifest appended to *t. 0 or 1 (printed). */
static int load_manifest(const char *file, const cli_trial_opts *o, cli_trial **t, size_t *n, size_t *cap)
{
    emgss_io_manifest m;
    emgss_io_err err;
    int rc = 1;
    if (emgss_io_manifest_read(file, &m, &err) != EMGSS_OK) { cli_print_err(&err); goto done; }
    for (size_t i = 0; i < m.n_trials; i++) {
        const emgss_io_trial *mt = &m.trials[i];
        if (trials_reserve(t, *n, cap)) goto done;
        int unit = o->angle_unit;
        if (mt->angle_unit) unit = !strcmp(mt->angle_unit, "rad") ? 2 : 1;
        double fs = o->fs_hz > 0 ? o->fs_hz : mt->fs_hz;
        if (load_one(mt->emg_path, mt->angle_path ? mt->angle_path : o->angles_file, o, fs,
                     o->has_load ? o->load_kg : mt->load_kg, mt->joint ? mt->joint : o->joints, unit, &(*t)[*n])) {
            fprintf(stderr, "emgss: (trial on line %zu of %s)\n", mt->line, file);
            goto done;
        }
        const char *subj = emgss_io_manifest_get(&m, i, "subject");
        (*n)++;
        if (subj && *subj && !((*t)[*n - 1].subject = xstrdup(subj))) goto done;
    }
    rc = 0;
done:
    emgss_io_manifest_free(&m);
    return rc;
}

int cli_load_trials(char **files, size_t n_files, const cli_trial_opts *o, cli_trial **out, size_t *n_out)
{
    size_t cap = 0, n = 0;
    cli_trial *t = NULL;
    for (size_t f = 0; f < n_files; f++) {
        if (is_manifest(files[f])) {
            if (load_manifest(files[f], o, &t, &n, &cap)) { cli_free_trials(t, n); return 1; }
            continue;
        }
        if (trials_reserve(&t, n, &cap) ||
            load_one(files[f], o->angles_file, o, o->fs_hz, o->has_load ? o->load_kg : -1.0, o->joints, o->angle_unit,
                     &t[n])) {
            cli_free_trials(t, n);
            return 1;
        }
        n++;
    }
    /* all trials must agree on channels and joints */
    for (size_t i = 1; i < n; i++)
        if (t[i].n_ch != t[0].n_ch || t[i].n_joints != t[0].n_joints || t[i].fs_hz != t[0].fs_hz) {
            cli_error("%s has %u EMG channels, %u joints at %g Hz but %s has %u, %u at %g Hz", t[i].path, t[i].n_ch,
                      t[i].n_joints, t[i].fs_hz, t[0].path, t[0].n_ch, t[0].n_joints, t[0].fs_hz);
            cli_free_trials(t, n);
            return 1;
        }
    *out = t;
    *n_out = n;
    return 0;
}

void cli_free_trials(cli_trial *t, size_t n)
{
    if (!t) return;
    for (size_t i = 0; i < n; i++) trial_free(&t[i]);
    free(t);
}

int cli_stream_open(const char *path, const cli_trial_opts *o, cli_stream *s)
{
    emgss_io_err err;
    memset(s, 0, sizeof *s);
    if (emgss_io_reader_open(&s->r, path, NULL, &err) != EMGSS_OK) {
        cli_print_err(&err);
        emgss_io_reader_close(&s->r);
        return 1;
    }
    if (pick_columns(&s->r, path, NULL, o, s->emg_idx, &s->n_emg, s->ang_idx, &s->n_ang, &s->tcol)) {
        emgss_io_reader_close(&s->r);
        return 1;
    }
    emgss_io_reader_require(&s->r, s->emg_idx, s->n_emg);
    if (emgss_io_reader_gaps(&s->r, s->ang_idx, s->n_ang) != EMGSS_OK) {
        cli_error("out of memory");
        emgss_io_reader_close(&s->r);
        return 1;
    }
    const char *const *names = (const char *const *)s->r.names;
    int unit = o->angle_unit;
    if (unit == 0 && s->n_ang && names[s->ang_idx[0]] && ends_with_ci(names[s->ang_idx[0]], "_rad")) unit = 2;
    s->angle_scale = unit == 2 ? 1.0 : 3.14159265358979323846 / 180.0;
    unsigned n_jn = 0;
    int oom = split_names(o->joints, s->joint_name, CLI_MAX_JOINTS, &n_jn);
    for (size_t j = 0; j < s->n_ang && n_jn == 0 && !oom; j++) {
        const char *nm = names[s->ang_idx[j]];
        s->joint_name[j] = has_joint_prefix(nm) ? joint_from_col(nm) : xstrdup(j == 0 ? "knee" : "ankle");
        oom = !s->joint_name[j];
    }
    for (size_t j = 0; j < s->n_ang && !oom; j++) oom = !(s->coord_name[j] = xstrdup(names[s->ang_idx[j]]));
    if (!oom) oom = emg_names_of(path, o, names, s->emg_idx, s->n_emg, s->ch_name);
    if (!oom) oom = !(s->path = xstrdup(path));
    if (oom || cli_angle_conv(o, path, (const char *const *)s->joint_name, (const char *const *)s->coord_name,
                              (unsigned)s->n_ang, s->angle_sign, s->angle_off_deg)) {
        cli_stream_close(s);
        return 1;
    }
    s->fs_opt = o->fs_hz;
    s->fs_header = s->r.header_fs_hz;
    return 0;
}

double cli_stream_fs(const cli_stream *s, const char **from)
{
    *from = "--fs";
    if (s->fs_opt > 0) return s->fs_opt;
    if (s->tcol != EMGSS_IO_NO_COL && s->n_read >= 2) {
        double dt = (s->t_last - s->t_first) / (double)(s->n_read - 1);
        *from = "its time column";
        if (dt > 0) return floor(1.0 / dt + 0.5);
    }
    *from = "its header";
    return s->fs_header;
}

int cli_check_rate(const char *file, double fs_hz, const char *from, const char *model, double model_hz)
{
    if (fabs(fs_hz - model_hz) <= 0.005 * model_hz) return 0;
    if (fs_hz < 0) cli_error("%s: the header states different sampling rates: give --fs HZ", file);
    else cli_error("%s: sampled at %g Hz (from %s) but the model %s is for %g Hz: resample the trial or "
                   "recalibrate at its rate", file, fs_hz, from, model, model_hz);
    return 1;
}

int cli_stream_next(cli_stream *s, double *emg, double *angle_rad)
{
    emgss_io_err err;
    const int got = cli_stream_read(s, emg, angle_rad, &err);
    if (got < 0) cli_print_err(&err);
    return got;
}

int cli_stream_read(cli_stream *s, double *emg, double *angle_rad, emgss_io_err *err)
{
    const double *row;
    if (emgss_io_reader_next(&s->r, &row, err) != EMGSS_OK) return -1;
    if (!row) return 0;
    if (s->tcol != EMGSS_IO_NO_COL) {
        if (s->n_read == 0) s->t_first = row[s->tcol];
        s->t_last = row[s->tcol];
    }
    s->n_read++;
    for (size_t i = 0; i < s->n_emg; i++) emg[i] = row[s->emg_idx[i]];
    for (size_t j = 0; j < s->n_ang; j++)
        angle_rad[j] = cli_angle_in(row[s->ang_idx[j]], s->angle_scale, s->angle_sign[j], s->angle_off_deg[j]);
    return 1;
}

void cli_stream_close(cli_stream *s)
{
    emgss_io_reader_close(&s->r);
    free(s->path);
    for (unsigned c = 0; c < EMGSS_EST_MAX_CH; c++) free(s->ch_name[c]);
    for (unsigned j = 0; j < CLI_MAX_JOINTS; j++) { free(s->joint_name[j]); free(s->coord_name[j]); }
    memset(s, 0, sizeof *s);
}

int cli_is_manifest(const char *path) { return is_manifest(path); }

/* Is name the "chK" the CLI gives column K of a file without names? */
static int is_auto_name(const char *name, unsigned k)
{
    char a[32];
    snprintf(a, sizeof a, "ch%u", k + 1);
    return !strcmp(name, a);
}

int cli_same_channel_n(const char *a, const char *b, size_t lb)
{
    static const char *const units[] = {"_mv", "_uv", "_v"};
    size_t la = strlen(a);
    char bb[256];
    if (lb >= sizeof bb) return 0;
    memcpy(bb, b, lb);
    bb[lb] = '\0';
    b = bb;
    for (int k = 0; k < 3; k++) {
        size_t lu = strlen(units[k]);
        if (la > lu && ends_with_ci(a, units[k])) { la -= lu; break; }
    }
    for (int k = 0; k < 3; k++) {
        size_t lu = strlen(units[k]);
        if (lb > lu && ends_with_ci(b, units[k])) { lb -= lu; break; }
    }
    return la == lb && strncasecmp(a, b, la) == 0;
}

/* Channel order by name against reference names ref[n] (the model's, or the first pooled
 * trial's): perm[i] = the channel of ch_name[n] that feeds reference channel i. ref_what names
 * the reference in the error ("the model M"), ref_order in the notes ("the model's"), hint ends
 * the error. 0, or 1 (printed). */
static int match_names(const char *file, const char *ref_what, const char *ref_order, const char *hint,
                       const char *const *ref, char *const *ch_name, unsigned n, unsigned *perm)
{
    int autos = 1, moved = 0;
    for (unsigned i = 0; i < n; i++) autos = autos && is_auto_name(ch_name[i], i);
    char list[1024] = "", bad[1024] = "";
    size_t ll = 0, bl = 0;
    for (unsigned i = 0; i < n && ll < sizeof list; i++)
        ll += (size_t)snprintf(list + ll, sizeof list - ll, "%s%s", i ? ", " : "", ref[i]);
    if (autos) {
        fprintf(stderr, "emgss: note: %s names no EMG columns: taken in %s order (%s)\n", file, ref_order, list);
        return 0;
    }
    unsigned char used[EMGSS_EST_MAX_CH] = {0};
    for (unsigned i = 0; i < n; i++) {
        unsigned k = n;
        for (unsigned c = 0; c < n; c++) if (!used[c] && !strcasecmp(ch_name[c], ref[i])) { k = c; break; }
        for (unsigned c = 0; c < n && k == n; c++) if (!used[c] && cli_same_channel_n(ch_name[c], ref[i], strlen(ref[i]))) k = c;
        if (k == n) continue;
        used[k] = 1;
        perm[i] = k;
        moved = moved || k != i;
    }
    for (unsigned c = 0; c < n && bl < sizeof bad; c++)
        if (!used[c]) bl += (size_t)snprintf(bad + bl, sizeof bad - bl, "%s%s", bl ? ", " : "", ch_name[c]);
    if (bl) {
        cli_error("%s: EMG column(s) %s are not channels of %s (its channels: %s); %s", file, bad, ref_what, list, hint);
        return 1;
    }
    if (moved) fprintf(stderr, "emgss: note: %s: EMG columns taken by name in %s order (%s)\n", file, ref_order, list);
    return 0;
}

int cli_match_channels(const char *file, const char *model, char *const *ch_name, unsigned n_ch,
                       const emgss_model_names *mn, unsigned *perm)
{
    const unsigned n_model = mn ? mn->n_ch : 0;
    for (unsigned i = 0; i < n_ch; i++) perm[i] = i;
    if (n_model == 0) return 0;
    if (n_model != n_ch) {
        cli_error("%s has %u EMG channels, the model %s %u", file, n_ch, model, n_model);
        return 1;
    }
    const char *ref[EMGSS_EST_MAX_CH];
    char what[EMGSS_IO_PATH_MAX + 16];
    for (unsigned i = 0; i < n_ch; i++) ref[i] = mn->ch[i];
    snprintf(what, sizeof what, "the model %s", model);
    return match_names(file, what, "the model's", "choose the columns with --emg", ref, ch_name, n_ch, perm);
}

int cli_match_joints(const char *file, const char *ref_what, const char *ref_order, const char *const *ref,
                     unsigned n_ref, char *const *joint_name, char *const *coord_name, unsigned n, unsigned *perm)
{
    unsigned char used[CLI_MAX_JOINTS] = {0};
    int moved = 0;
    for (unsigned k = 0; k < n; k++) perm[k] = k;
    for (unsigned k = 0; k < n; k++) {
        const char *nm = joint_name[k] ? joint_name[k] : "";
        unsigned j = n_ref;
        for (unsigned c = 0; c < n_ref && j == n_ref; c++) if (!used[c] && !strcasecmp(ref[c], nm)) j = c;
        if (j == n_ref || (n < n_ref && j != k)) {
            char list[512] = "";
            for (unsigned c = 0, len = 0; c < n_ref && len < sizeof list; c++)
                len += (unsigned)snprintf(list + len, sizeof list - len, "%s%s", c ? ", " : "", ref[c]);
            if (j == n_ref)
                cli_error("%s: joint '%s' (angle column '%s') is not a joint of %s (its joints: %s); --joint NAMES "
                          "names the angle columns", file, nm, coord_name[k] ? coord_name[k] : "?", ref_what, list);
            else
                cli_error("%s: joint '%s' (angle column '%s') is joint %u of %s (its joints: %s): with fewer angle "
                          "columns than joints they must be its first; choose them with --angle", file, nm,
                          coord_name[k] ? coord_name[k] : "?", j + 1, ref_what, list);
            return 1;
        }
        used[j] = 1;
        perm[j] = k;
        moved |= j != k;
    }
    if (moved) fprintf(stderr, "emgss: note: %s: angle columns taken by joint name in %s order\n", file, ref_order);
    return 0;
}

int cli_trial_permute_joints(cli_trial *t, const unsigned *perm)
{
    const unsigned nj = t->n_joints;
    cli_trial old = *t;
    for (unsigned j = 0; j < nj; j++) {
        t->joint_name[j] = old.joint_name[perm[j]];
        t->coord_name[j] = old.coord_name[perm[j]];
        t->angle_sign[j] = old.angle_sign[perm[j]];
        t->angle_off_deg[j] = old.angle_off_deg[perm[j]];
    }
    double row[CLI_MAX_JOINTS];
    for (size_t s = 0; t->angle_rad && s < t->n_samples; s++) {
        for (unsigned j = 0; j < nj; j++) row[j] = t->angle_rad[s * nj + perm[j]];
        memcpy(t->angle_rad + s * nj, row, nj * sizeof *row);
    }
    return 0;
}

void cli_stream_permute_joints(cli_stream *s, const unsigned *perm)
{
    const cli_stream old = *s;
    for (size_t j = 0; j < s->n_ang; j++) {
        s->ang_idx[j] = old.ang_idx[perm[j]];
        s->joint_name[j] = old.joint_name[perm[j]];
        s->coord_name[j] = old.coord_name[perm[j]];
        s->angle_sign[j] = old.angle_sign[perm[j]];
        s->angle_off_deg[j] = old.angle_off_deg[perm[j]];
    }
}

/* A pooled trial's joints against the first trial's, by name (cli_match_joints). 0 or 1. */
static int match_pooled_joints(const cli_trial *t0, cli_trial *ti)
{
    const unsigned nj = t0->n_joints;
    unsigned perm[CLI_MAX_JOINTS];
    const char *ref[CLI_MAX_JOINTS];
    char what[EMGSS_IO_PATH_MAX + 32], order[EMGSS_IO_PATH_MAX + 8];
    if (ti->n_joints != nj) {
        cli_error("%s has %u joints but %s has %u", ti->path, ti->n_joints, t0->path, nj);
        return 1;
    }
    for (unsigned j = 0; j < nj; j++) ref[j] = t0->joint_name[j] ? t0->joint_name[j] : "";
    snprintf(what, sizeof what, "%s, the first trial", t0->path);
    snprintf(order, sizeof order, "%s's", cli_base_name(t0->path));
    if (cli_match_joints(ti->path, what, order, ref, nj, ti->joint_name, ti->coord_name, nj, perm)) return 1;
    return cli_trial_permute_joints(ti, perm);
}

int cli_match_pooled(cli_trial *t, const size_t *idx, size_t n)
{
    if (n < 2) return 0;
    cli_trial *t0 = &t[idx ? idx[0] : 0];
    const unsigned nc = t0->n_ch;
    for (size_t k = 1; k < n; k++)
        if (match_pooled_joints(t0, &t[idx ? idx[k] : k])) return 1;
    int autos = 1;
    for (unsigned c = 0; c < nc; c++) autos = autos && is_auto_name(t0->ch_name[c], c);
    if (autos) return 0;
    char what[EMGSS_IO_PATH_MAX + 32], order[EMGSS_IO_PATH_MAX + 8];
    snprintf(what, sizeof what, "%s, the first trial", t0->path);
    snprintf(order, sizeof order, "%s's", cli_base_name(t0->path));
    for (size_t k = 1; k < n; k++) {
        cli_trial *ti = &t[idx ? idx[k] : k];
        unsigned perm[EMGSS_EST_MAX_CH], moved = 0;
        for (unsigned c = 0; c < nc; c++) perm[c] = c;
        if (ti->n_ch != nc) { /* cli_load_trials refuses this: kept for a caller that did not load them */
            cli_error("%s has %u EMG channels but %s has %u", ti->path, ti->n_ch, t0->path, nc);
            return 1;
        }
        if (match_names(ti->path, what, order,
                        "pooled trials must name the same channels (--emg-names NAMES names them, the same for "
                        "every trial)",
                        (const char *const *)t0->ch_name, ti->ch_name, nc, perm))
            return 1;
        for (unsigned c = 0; c < nc; c++) moved |= perm[c] != c;
        if (moved && cli_trial_permute(ti, perm)) return 1;
    }
    return 0;
}

int cli_trial_permute(cli_trial *t, const unsigned *perm)
{
    const unsigned n = t->n_ch;
    double *e = malloc((t->n_samples ? t->n_samples : 1) * n * sizeof *e);
    if (!e) { cli_error("out of memory"); return 1; }
    char *names[EMGSS_EST_MAX_CH] = {NULL};
    for (size_t k = 0; k < t->n_samples; k++)
        for (unsigned i = 0; i < n; i++) e[k * n + i] = t->emg[k * n + perm[i]];
    for (unsigned i = 0; i < n; i++) names[i] = t->ch_name[perm[i]];
    memcpy(t->ch_name, names, n * sizeof *names);
    free(t->emg);
    t->emg = e;
    return 0;
}

void cli_stream_permute(cli_stream *s, const unsigned *perm)
{
    size_t idx[EMGSS_EST_MAX_CH] = {0};
    char *names[EMGSS_EST_MAX_CH] = {NULL};
    for (size_t i = 0; i < s->n_emg; i++) { idx[i] = s->emg_idx[perm[i]]; names[i] = s->ch_name[perm[i]]; }
    memcpy(s->emg_idx, idx, s->n_emg * sizeof *idx);
    memcpy(s->ch_name, names, s->n_emg * sizeof *names);
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void cli_progress_start(cli_progress_t *p)
{
    p->t0 = p->last = now_s();
    p->tty = isatty(fileno(stderr));
    p->shown = 0;
}

void cli_progress_text(cli_progress_t *p, const char *text)
{
    if (!p->tty) return;
    double t = now_s();
    if (t - p->t0 < 2.0 || t - p->last < 0.5) return;
    p->last = t;
    p->shown = 1;
    /* ESC [ K clears the rest of the line: a shorter text leaves nothing of a longer one */
    fprintf(stderr, "\remgss %s, %.1f s elapsed \033[K", text, t - p->t0);
}

void cli_progress(cli_progress_t *p, const char *what, size_t frames, double data_s)
{
    char text[256];
    if (!p->tty) return;
    snprintf(text, sizeof text, "%s: %zu frames, %.1f s of data", what, frames, data_s);
    cli_progress_text(p, text);
}

void cli_progress_end(cli_progress_t *p)
{
    if (p->shown) fputc('\n', stderr);
    p->shown = 0;
}
