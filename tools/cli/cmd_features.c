/* SPDX-License-Identifier: MIT */
/* cmd_features.c: `emgss features TRIAL -o OUT.csv`: per-frame features and activations. */
#include <stdlib.h>
#include <string.h>

#include "emgss/model_file.h"
#include "fit.h"

static const char help_head[] =
    "usage: emgss features TRIAL [--model MODEL] [--wc-window N] [trial options] -o OUT.csv\n"
    "\n"
    "Writes, per frame: time_s, then per channel <ch>_rms, <ch>_wc, <ch>_mav (band-passed,\n"
    "in the input's units), and with --model also <ch>_act (the activation: eq. 1 of the MAV\n"
    "normalised at the model's load, or --load) and <ch>_u (the joint model's input while the\n"
    "channel is in use: clip(act, 0, 1) (1 + act_gain_per_kg load); a masked channel drives it\n"
    "with act_rest instead), then the fault flags (flat, saturated, nonfinite bit masks).\n\n";

typedef struct feat_args {
    cli_trial_opts to;
    const char *model, *out, *file;
    unsigned wc_window;
} feat_args;

/* 0: parsed; 2: a usage error (printed); -1: --help printed (exit 0). */
static int parse_args(int argc, char **argv, feat_args *g)
{
    memset(g, 0, sizeof *g);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        int used = 0;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { fputs(help_head, stdout); fputs(cli_trial_help, stdout); return -1; }
        if (!strcmp(a, "-o") || !strcmp(a, "--model")) {
            if (!val) { cli_error("%s needs a value", a); return 2; }
            if (!strcmp(a, "-o")) g->out = val; else g->model = val;
            i++;
            continue;
        }
        if (!strcmp(a, "--wc-window")) {
            double v;
            if (cli_count(a, val, 0, 65536, &v)) return 2;
            g->wc_window = (unsigned)v;
            i++;
            continue;
        }
        if (cli_parse_trial_opt(a, val, &g->to, &used)) return 2;
        if (used) { i += used - 1; continue; }
        if (a[0] == '-' && a[1]) { cli_error("features: unknown option '%s'", a); return 2; }
        if (g->file) { cli_error("features: one TRIAL at a time"); return 2; }
        g->file = a;
    }
    if (!g->file || !g->out) { cli_error("features: give TRIAL -o OUT.csv"); return 2; }
    if (emgss_io_is_sto_path(g->out)) {
        cli_error("features: -o %s: features writes CSV only (name the output .csv)", g->out);
        return 2;
    }
    if (cli_check_out("-o", g->out)) return 1;
    return 0;
}

/* The model (its load set from --load, checked by the estimator) or, without one, NULL. 0 or 1. */
static int read_model(feat_args *g, emgss_est_cfg *cfg, emgss_model_names *names)
{
    emgss_io_err err;
    if (!g->model) return 0;
    if (emgss_model_read_names(g->model, cfg, names, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    g->to.model_fs_hz = cfg->fs_hz;
    if (cfg->input != EMGSS_EST_RAW) {
        cli_error("features: %s reads envelopes or activations, one row per frame: features are computed from raw EMG",
                  g->model);
        return 1;
    }
    if (g->to.has_load) cfg->load_kg = g->to.load_kg;
    return cli_model_check(g->model, cfg);
}

/* Activations exactly as the estimator computes them: normalised MAV through the activation
 * dynamics (features of masked channels included); nf x n_ch, malloc'd, NULL on failure. */
static emgss_real *activations(const emgss_est *est, const emgss_est_cfg *cfg, const emgss_est_feat *fr, size_t nf)
{
    emgss_act_cfg ac;
    emgss_act act;
    emgss_act_cfg_default(&ac);
    ac.n_ch = cfg->n_ch;
    ac.g1 = cfg->act_g1;
    ac.g2 = cfg->act_g2;
    ac.delay_samples = cfg->act_delay_frames;
    ac.shape = cfg->act_shape;
    size_t sl = EMGSS_ACT_STATE_LEN(cfg->n_ch, cfg->act_delay_frames);
    emgss_real *state = malloc(sl * sizeof *state), *a = malloc((nf ? nf : 1) * cfg->n_ch * sizeof *a);
    if (!state || !a || emgss_act_init(&act, &ac, state, sl) != EMGSS_OK) { free(state); free(a); return NULL; }
    for (size_t k = 0; k < nf; k++) {
        emgss_real e[EMGSS_EST_MAX_CH];
        for (unsigned ch = 0; ch < cfg->n_ch; ch++) e[ch] = fr[k].mav[ch] * emgss_est_feat_scale(est, ch, EMGSS_EST_F_MAV);
        emgss_act_process(&act, e, a + k * cfg->n_ch, NULL, 1);
    }
    free(state);
    return a;
}

static void write_header(emgss_io_writer *w, const cli_trial *t, unsigned n_ch, int with_act)
{
    static const char *const suf[] = {"_rms", "_wc", "_mav", "_act", "_u"};
    emgss_io_writer_puts(w, "time_s");
    for (unsigned ch = 0; ch < n_ch; ch++)
        for (int s = 0; s < 3; s++) { emgss_io_writer_puts(w, ","); emgss_io_writer_puts(w, t->ch_name[ch]); emgss_io_writer_puts(w, suf[s]); }
    for (int s = 3; with_act && s < 5; s++)
        for (unsigned ch = 0; ch < n_ch; ch++) {
            emgss_io_writer_puts(w, ",");
            emgss_io_writer_puts(w, t->ch_name[ch]);
            emgss_io_writer_puts(w, suf[s]);
        }
    emgss_io_writer_puts(w, ",flat,saturated,nonfinite\n");
}

/* One frame's row: features, then (a != NULL) activations and the joint model's inputs. */
static void write_row(emgss_io_writer *w, const emgss_est *est, const emgss_est_cfg *cfg, const emgss_est_feat *f,
                      const emgss_real *a, size_t k)
{
    char line[8192];
    char *p = line;
    p += emgss_io_fmt_g(p, (double)(k + 1) * cfg->frame_s, 9);
    for (unsigned ch = 0; ch < cfg->n_ch; ch++) {
        double v[3] = {(double)f->rms[ch], (double)f->wc[ch], (double)f->mav[ch]};
        for (int s = 0; s < 3; s++) { *p++ = ','; p += emgss_io_fmt_g(p, v[s], 7); }
    }
    for (unsigned ch = 0; a && ch < cfg->n_ch; ch++) { *p++ = ','; p += emgss_io_fmt_g(p, (double)a[ch], 7); }
    for (unsigned ch = 0; a && ch < cfg->n_ch; ch++) {
        const emgss_real u = (a[ch] < 0 ? EMGSS_R(0.0) : a[ch] > 1 ? EMGSS_R(1.0) : a[ch]) * emgss_est_act_gain(est, ch);
        *p++ = ',';
        p += emgss_io_fmt_g(p, (double)u, 7);
    }
    p += snprintf(p, 64, ",%lu,%lu,%lu\n", (unsigned long)f->flat, (unsigned long)f->saturated,
                  (unsigned long)f->nonfinite);
    emgss_io_writer_write(w, line, (size_t)(p - line));
}

/* Front end over the trial, activations with a model, the CSV. 0 or 1 (printed). */
static int run(const feat_args *g, const emgss_est_cfg *cfg, const cli_trial *t)
{
    int rc = 1;
    emgss_io_err err;
    emgss_est *est = malloc(sizeof *est);
    size_t bl = emgss_est_buf_len(cfg);
    emgss_real *buf = malloc((bl ? bl : 1) * sizeof *buf), *emg = cli_emg_real(t), *a = NULL;
    int ok = est && buf && emg && emgss_est_init(est, cfg, buf, bl) == EMGSS_OK;
    /* the estimator's frame length (est.frame_len), not a copy of its rule */
    size_t fl = ok ? est->frame_len : 1, nf = t->n_samples / fl;
    emgss_est_feat *fr = malloc((nf ? nf : 1) * sizeof *fr);
    ok = ok && fr;
    if (ok) nf = emgss_est_features(est, emg, nf * fl, fr, nf);
    if (ok && g->model) ok = (a = activations(est, cfg, fr, nf)) != NULL;
    emgss_io_writer w;
    if (ok && emgss_io_writer_open(&w, g->out, &err) == EMGSS_OK) {
        write_header(&w, t, cfg->n_ch, g->model != NULL);
        for (size_t k = 0; k < nf; k++) write_row(&w, est, cfg, &fr[k], a ? a + k * cfg->n_ch : NULL, k);
        if (emgss_io_writer_close(&w, &err) == EMGSS_OK) rc = 0;
        else cli_print_err(&err);
    } else if (ok) {
        cli_print_err(&err);
    } else {
        cli_error("features: cannot set up the front end for %s", g->file);
    }
    free(a); free(fr); free(emg); free(buf); free(est);
    return rc;
}

int cmd_features(int argc, char **argv)
{
    feat_args g;
    int rc = parse_args(argc, argv, &g);
    if (rc) return rc < 0 ? 0 : rc;
    emgss_est_cfg *cfg = malloc(sizeof *cfg);
    emgss_model_names *names = calloc(1, sizeof *names);
    cli_trial *t = NULL;
    size_t n = 0;
    char *files[1] = {(char *)g.file};
    unsigned perm[EMGSS_EST_MAX_CH];
    rc = 1;
    if (!cfg || !names) { cli_error("out of memory"); goto done; }
    if (read_model(&g, cfg, names) || cli_load_trials(files, 1, &g.to, &t, &n)) goto done;
    if (!g.model && cli_base_cfg(&t[0], NULL, g.wc_window, EMGSS_EST_RAW, cfg)) goto done;
    if (t[0].n_ch != cfg->n_ch) {
        cli_error("%s: %u EMG channels, the model %s wants %u", g.file, t[0].n_ch, g.model, cfg->n_ch);
        goto done;
    }
    /* the model's channel order by name, and the trial's load (manifest, header) */
    if (g.model && (cli_match_channels(g.file, g.model, t[0].ch_name, t[0].n_ch, names, perm) ||
                    cli_trial_permute(&t[0], perm)))
        goto done;
    if (g.model && !g.to.has_load) {
        cli_model_load(g.file, g.model, cfg, t[0].load_kg, t[0].load_from);
        if (cli_model_check(g.model, cfg)) goto done;
    }
    if (g.model && cli_check_rate(g.file, t[0].fs_hz, t[0].fs_from, g.model, cfg->fs_hz)) goto done;
    rc = run(&g, cfg, &t[0]);
done:
    free(names);
    free(cfg);
    cli_free_trials(t, n);
    return rc;
}
