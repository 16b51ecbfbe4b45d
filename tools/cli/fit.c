/* SPDX-License-Identifier: MIT */
/* fit.c: model options, base configuration and calibration over loaded trials (calibrate, evaluate). */
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "emgss/eval.h"
#include "fit.h"

void cli_model_opts_default(cli_model_opts *o)
{
    o->model = EMGSS_CALIB_EMGSS;
    o->irl = -1;
    o->map = NULL;
    o->wc_window = 0;
    o->input = EMGSS_EST_RAW;
    o->meas_select = 0;
}

int cli_parse_model_opts(int argc, char **argv, int *i, cli_model_opts *o)
{
    const char *a = argv[*i], *val = *i + 1 < argc ? argv[*i + 1] : NULL;
    if (!strcmp(a, "--input")) {
        if (val && !strcmp(val, "raw")) o->input = EMGSS_EST_RAW;
        else if (val && !strcmp(val, "envelope")) o->input = EMGSS_EST_ENVELOPE;
        else if (val && !strcmp(val, "activation")) o->input = EMGSS_EST_ACTIVATION;
        else { cli_error("--input: '%s' is not raw, envelope or activation", val ? val : ""); return 2; }
    } else if (!strcmp(a, "--model")) {
        if (val && !strcmp(val, "paper")) o->model = EMGSS_CALIB_PAPER;
        else if (val && !strcmp(val, "emgss")) o->model = EMGSS_CALIB_EMGSS;
        else { cli_error("--model: '%s' is not emgss or paper", val ? val : ""); return 2; }
    } else if (!strcmp(a, "--irl")) {
        if (val && !strcmp(val, "auto")) o->irl = -1;
        else if (val && !strcmp(val, "on")) o->irl = 1;
        else if (val && !strcmp(val, "off")) o->irl = 0;
        else { cli_error("--irl: '%s' is not auto, on or off", val ? val : ""); return 2; }
    } else if (!strcmp(a, "--meas-select")) {
        if (val && !strcmp(val, "on")) o->meas_select = 1;
        else if (val && !strcmp(val, "off")) o->meas_select = 0;
        else { cli_error("--meas-select: '%s' is not on or off", val ? val : ""); return 2; }
    } else if (!strcmp(a, "--map")) {
        if (!val) { cli_error("--map needs a value"); return 2; }
        o->map = val;
    } else if (!strcmp(a, "--wc-window")) {
        double v;
        if (cli_count(a, val, 0, 65536, &v)) return 2;
        o->wc_window = (unsigned)v;
    } else {
        return -1;
    }
    (*i)++;
    return 0;
}

int cli_model_check(const char *model, const emgss_est_cfg *cfg)
{
    emgss_est_cfg_error e;
    if (emgss_est_cfg_check(cfg, &e) == EMGSS_OK) return 0;
    char at[48] = "";
    if (e.index >= 0 && e.col >= 0) snprintf(at, sizeof at, "[%d][%d]", e.index, e.col);
    else if (e.index >= 0) snprintf(at, sizeof at, "[%d]", e.index);
    cli_error("%s: rejected by the estimator: %s%s: %s (%s)", model, e.field ? e.field : "?", at,
              e.msg ? e.msg : "invalid", emgss_status_str(e.status));
    return 1;
}

double cli_model_row_hz(const emgss_est_cfg *cfg)
{
    return cfg->input == EMGSS_EST_RAW ? cfg->fs_hz : 1.0 / cfg->frame_s;
}

void cli_model_load(const char *file, const char *model, emgss_est_cfg *cfg, double kg, const char *from)
{
    if (from) { cfg->load_kg = kg; return; }
    int dep = cfg->irl_enabled != 0;
    for (unsigned ch = 0; ch < cfg->n_ch; ch++) dep = dep || cfg->act_gain_per_kg[ch] != 0;
    for (unsigned j = 0; j < cfg->n_joints; j++) dep = dep || cfg->s5_per_kg[j] != 0 || cfg->damping_per_kg[j] != 0;
    cfg->load_kg = 0;
    if (dep)
        fprintf(stderr, "emgss: warning: %s: the model %s depends on the load (IRL or load terms) but the trial "
                "states none: assuming 0 kg; give --load KG (or a manifest with load_kg)\n", file, model);
}

/* Joint j's name for messages and --map. */
static const char *jname(const cli_trial *t, unsigned j)
{
    return t->joint_name[j] ? t->joint_name[j] : (j == 0 ? "knee" : "ankle");
}

/* One --map item's joints [s, e): "knee", "1", "knee+ankle", "0+1" into ch (1 or 2 joints).
 * 0 or 1 (printed). */
static int map_joints(const char *map, const char *s, const char *e, const cli_trial *t, unsigned nj,
                      emgss_dyn_channel *ch)
{
    unsigned n = 0;
    for (const char *p = s; p <= e;) {
        const char *q = memchr(p, '+', (size_t)(e - p));
        if (!q) q = e;
        unsigned j = nj;
        char *end;
        long v = strtol(p, &end, 10);
        if (end == q && end > p && v >= 0 && v < (long)nj) j = (unsigned)v;
        for (unsigned k = 0; k < nj && j == nj; k++)
            if (strlen(jname(t, k)) == (size_t)(q - p) && !strncasecmp(jname(t, k), p, (size_t)(q - p))) j = k;
        if (j == nj || n == 2 || (n == 1 && ch->joint[0] == j)) {
            char list[256] = "";
            for (unsigned k = 0, l = 0; k < nj && l < sizeof list; k++)
                l += (unsigned)snprintf(list + l, sizeof list - l, "%s%u %s", k ? ", " : "", k, jname(t, k));
            cli_error("--map '%s': '%.*s' is not a joint or two different joints joined by '+' (joints: %s)", map,
                      (int)(e - s), s, list);
            return 1;
        }
        ch->joint[n++] = (uint8_t)j;
        p = q + 1;
    }
    ch->n_joints = (uint8_t)n;
    return 0;
}

/* --map: "J,J,.." by position or "CH=J,.." by channel name (every channel once); J a joint
 * index or name, or two joined by '+' (a two-joint muscle: a pair on each joint). 0 or 1. */
static int parse_map(const char *map, const cli_trial *t, unsigned nj, emgss_est_cfg *base)
{
    const int named = strchr(map, '=') != NULL;
    unsigned char seen[EMGSS_EST_MAX_CH] = {0};
    unsigned pos = 0;
    for (const char *p = map; *p;) {
        const char *c = strchr(p, ',');
        const char *e = c ? c : p + strlen(p), *eq = memchr(p, '=', (size_t)(e - p));
        unsigned ch = pos;
        if (named) {
            ch = t->n_ch;
            for (unsigned k = 0; eq && k < t->n_ch && ch == t->n_ch; k++)
                if (cli_same_channel_n(t->ch_name[k], p, (size_t)(eq - p))) ch = k;
            if (ch == t->n_ch) {
                cli_error("--map '%s': '%.*s' is not an EMG channel of %s (write CHANNEL=JOINT for every channel)", map,
                          (int)((eq ? eq : e) - p), p, t->path);
                return 1;
            }
            if (seen[ch]++) { cli_error("--map '%s': channel %s is mapped twice", map, t->ch_name[ch]); return 1; }
        } else if (pos >= t->n_ch) {
            cli_error("--map '%s': more items than the %u EMG channels", map, t->n_ch);
            return 1;
        }
        if (map_joints(map, named ? eq + 1 : p, e, t, nj, &base->channels[ch])) return 1;
        pos++;
        p = c ? c + 1 : e;
    }
    if (pos < t->n_ch) {
        cli_error("--map '%s': %u items for %u EMG channels (every channel needs its joint)", map, pos, t->n_ch);
        return 1;
    }
    return 0;
}

/* No --map with several joints: the default (consecutive halves) said on stderr. */
static void map_note(const cli_trial *t, const emgss_est_cfg *base)
{
    char list[1024] = "";
    size_t l = 0;
    for (unsigned ch = 0; ch < t->n_ch && l < sizeof list; ch++)
        l += (size_t)snprintf(list + l, sizeof list - l, "%s%s=%s", ch ? "," : "", t->ch_name[ch],
                              jname(t, base->channels[ch].joint[0]));
    fprintf(stderr, "emgss: note: no --map: each channel drives one joint, consecutive halves: --map %s "
            "(a two-joint muscle needs --map, e.g. GA=knee+ankle)\n", list);
}

int cli_base_cfg(const cli_trial *t, const char *map, unsigned wc_window, emgss_est_input input, emgss_est_cfg *base)
{
    const unsigned nj = t->n_joints ? t->n_joints : 1u;
    emgss_est_cfg_default(base, (uint16_t)t->n_ch, (uint8_t)nj, t->fs_hz);
    base->wc_window = wc_window;
    if (input != EMGSS_EST_RAW) {
        /* frame-rate rows (envelopes, activations): a frame per row, one feature per channel */
        base->input = input;
        base->n_feat = 1;
        base->frame_s = 1.0 / t->fs_hz;
        if (!(base->frame_s >= 0.001 && base->frame_s <= 0.1)) {
            cli_error("%s: %g rows per second is not a frame rate of 10..1000 Hz", t->path, t->fs_hz);
            return 1;
        }
    }
    /* channel -> joint: --map "0,0,1,1" (joint index per channel), else consecutive halves */
    for (unsigned ch = 0; ch < t->n_ch; ch++) {
        unsigned j = nj > 1 ? ch * nj / t->n_ch : 0u;
        base->channels[ch].n_joints = 1;
        base->channels[ch].joint[0] = (uint8_t)j;
        base->channels[ch].n_feat = base->n_feat;
    }
    if (map && parse_map(map, t, nj, base)) return 1;
    if (!map && nj > 1) map_note(t, base);
    /* the estimator's own frame-length rule (est.frame_len), not a copy of it */
    size_t fl;
    emgss_status st = emgss_eval_frame_len(base, &fl);
    if (st == EMGSS_ENOMEM) { cli_error("out of memory"); return 1; }
    if (st != EMGSS_OK) {
        cli_error("%s: the estimator rejects %g Hz with %g s frames (%s): a frame must hold a whole number of "
                  "samples, raw EMG 500..4000 Hz", t->path, t->fs_hz, base->frame_s, emgss_status_str(st));
        return 1;
    }
    return 0;
}

emgss_real *cli_emg_real(const cli_trial *t)
{
    size_t n = t->n_samples * t->n_ch;
    emgss_real *e = malloc((n ? n : 1) * sizeof *e);
    if (!e) return NULL;
    for (size_t i = 0; i < n; i++) e[i] = (emgss_real)t->emg[i];
    return e;
}

int cli_calibrate(const cli_trial *t, size_t n, const emgss_est_cfg *base, emgss_calib_model model, int irl, int meas_select,
                  emgss_est_cfg *out, emgss_calib_report *rep)
{
    emgss_calib_opts opt;
    emgss_calib_opts_default(&opt, model);
    opt.irl = irl;
    opt.meas_select = meas_select;
    emgss_calib_trial *ct = calloc(n, sizeof *ct);
    emgss_real **emg = calloc(n, sizeof *emg);
    int rc = 1;
    if (!ct || !emg) { cli_error("out of memory"); goto done; }
    for (size_t i = 0; i < n; i++) {
        if (!t[i].angle_rad) { cli_error("%s: calibration needs an angle column", t[i].path); goto done; }
        emg[i] = cli_emg_real(&t[i]);
        if (!emg[i]) { cli_error("out of memory"); goto done; }
        ct[i].emg = emg[i];
        ct[i].n_samples = t[i].n_samples;
        ct[i].angle_rad = t[i].angle_rad;
        ct[i].load_kg = t[i].load_kg;
        ct[i].use_frame = NULL;
    }
    emgss_status st = emgss_calib_run(base, &opt, ct, n, out, rep);
    if (st == EMGSS_ENOMEM) { cli_error("out of memory"); goto done; }
    if (st != EMGSS_OK) { cli_error("calibration failed: %s", emgss_status_str(st)); goto done; }
    rc = 0;
done:
    if (emg) for (size_t i = 0; i < n; i++) free(emg[i]);
    free(emg);
    free(ct);
    return rc;
}
