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

int cmd_features(int argc, char **argv)
{
    cli_trial_opts to;
    memset(&to, 0, sizeof to);
    const char *model = NULL, *out = NULL, *file = NULL;
    unsigned wc_window = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        int used = 0;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { fputs(help_head, stdout); fputs(cli_trial_help, stdout); return 0; }
        if (!strcmp(a, "-o") || !strcmp(a, "--model")) {
            if (!val) { cli_error("%s needs a value", a); return 2; }
            if (!strcmp(a, "-o")) out = val; else model = val;
            i++;
            continue;
        }
        if (!strcmp(a, "--wc-window")) {
            double v;
            if (cli_num(a, val, 0, 65536, &v)) return 2;
            wc_window = (unsigned)v;
            i++;
            continue;
        }
        if (cli_parse_trial_opt(a, val, &to, &used)) return 2;
        if (used) { i += used - 1; continue; }
        if (a[0] == '-' && a[1]) { cli_error("features: unknown option '%s'", a); return 2; }
        if (file) { cli_error("features: one TRIAL at a time"); return 2; }
        file = a;
    }
    if (!file || !out) { cli_error("features: give TRIAL -o OUT.csv"); return 2; }
    emgss_est_cfg *cfg = malloc(sizeof *cfg);
    emgss_io_err err;
    int rc = 1;
    cli_trial *t = NULL;
    size_t n = 0;
    char *files[1] = {(char *)file};
    if (!cfg) return 1;
    if (model) {
        if (emgss_model_read(model, cfg, &err) != EMGSS_OK) { cli_print_err(&err); free(cfg); return 1; }
        if (!(to.fs_hz > 0)) to.fs_hz = cfg->fs_hz;
    }
    if (model && cfg->input != EMGSS_EST_RAW) {
        cli_error("features: %s reads envelopes or activations, one row per frame: features are computed from raw EMG", model);
        free(cfg);
        return 1;
    }
    if (model && to.has_load) cfg->load_kg = to.load_kg;
    if (model && cli_model_check(model, cfg)) { free(cfg); return 1; }
    if (cli_load_trials(files, 1, &to, &t, &n)) { free(cfg); return 1; }
    if (!model && cli_base_cfg(&t[0], NULL, wc_window, EMGSS_EST_RAW, cfg)) goto done;
    if (t[0].n_ch != cfg->n_ch || t[0].fs_hz != cfg->fs_hz) {
        cli_error("%s: %u channels at %g Hz, the model wants %u at %g Hz", file, t[0].n_ch, t[0].fs_hz, cfg->n_ch, cfg->fs_hz);
        goto done;
    }
    {
        emgss_est *est = malloc(sizeof *est);
        size_t bl = emgss_est_buf_len(cfg);
        emgss_real *buf = malloc((bl ? bl : 1) * sizeof *buf), *emg = cli_emg_real(&t[0]);
        int ok = est && buf && emg && emgss_est_init(est, cfg, buf, bl) == EMGSS_OK;
        /* the estimator's frame length (est.frame_len), not a copy of its rule */
        size_t fl = ok ? est->frame_len : 1, nf = t[0].n_samples / fl;
        emgss_est_feat *fr = malloc((nf ? nf : 1) * sizeof *fr);
        emgss_act act;
        emgss_real *act_state = NULL;
        ok = ok && fr;
        if (ok) nf = emgss_est_features(est, emg, nf * fl, fr, nf);
        emgss_real *a = NULL;
        if (ok && model) {
            /* activations exactly as the estimator computes them: normalised MAV through the
             * activation dynamics (features of masked channels included) */
            emgss_act_cfg ac;
            emgss_act_cfg_default(&ac);
            ac.n_ch = cfg->n_ch;
            ac.g1 = cfg->act_g1;
            ac.g2 = cfg->act_g2;
            ac.delay_samples = cfg->act_delay_frames;
            ac.shape = cfg->act_shape;
            size_t sl = EMGSS_ACT_STATE_LEN(cfg->n_ch, cfg->act_delay_frames);
            act_state = malloc(sl * sizeof *act_state);
            a = malloc((nf ? nf : 1) * cfg->n_ch * sizeof *a);
            ok = act_state && a && emgss_act_init(&act, &ac, act_state, sl) == EMGSS_OK;
            for (size_t k = 0; ok && k < nf; k++) {
                emgss_real e[EMGSS_EST_MAX_CH];
                for (unsigned ch = 0; ch < cfg->n_ch; ch++) e[ch] = fr[k].mav[ch] * emgss_est_feat_scale(est, ch, EMGSS_EST_F_MAV);
                emgss_act_process(&act, e, a + k * cfg->n_ch, NULL, 1);
            }
        }
        emgss_io_writer w;
        if (ok && emgss_io_writer_open(&w, out, &err) == EMGSS_OK) {
            emgss_io_writer_puts(&w, "time_s");
            const char *suf[] = {"_rms", "_wc", "_mav"};
            for (unsigned ch = 0; ch < cfg->n_ch; ch++)
                for (int s = 0; s < 3; s++) { emgss_io_writer_puts(&w, ","); emgss_io_writer_puts(&w, t[0].ch_name[ch]); emgss_io_writer_puts(&w, suf[s]); }
            for (int s = 0; model && s < 2; s++)
                for (unsigned ch = 0; ch < cfg->n_ch; ch++) {
                    emgss_io_writer_puts(&w, ",");
                    emgss_io_writer_puts(&w, t[0].ch_name[ch]);
                    emgss_io_writer_puts(&w, s ? "_u" : "_act");
                }
            emgss_io_writer_puts(&w, ",flat,saturated,nonfinite\n");
            char line[8192];
            for (size_t k = 0; k < nf; k++) {
                char *p = line;
                p += emgss_io_fmt_g(p, (double)(k + 1) * cfg->frame_s, 9);
                for (unsigned ch = 0; ch < cfg->n_ch; ch++) {
                    double v[3] = {(double)fr[k].rms[ch], (double)fr[k].wc[ch], (double)fr[k].mav[ch]};
                    for (int s = 0; s < 3; s++) { *p++ = ','; p += emgss_io_fmt_g(p, v[s], 7); }
                }
                if (model) for (unsigned ch = 0; ch < cfg->n_ch; ch++) { *p++ = ','; p += emgss_io_fmt_g(p, (double)a[k * cfg->n_ch + ch], 7); }
                for (unsigned ch = 0; model && ch < cfg->n_ch; ch++) {
                    const emgss_real ak = a[k * cfg->n_ch + ch];
                    const emgss_real u = (ak < 0 ? EMGSS_R(0.0) : ak > 1 ? EMGSS_R(1.0) : ak) * emgss_est_act_gain(est, ch);
                    *p++ = ',';
                    p += emgss_io_fmt_g(p, (double)u, 7);
                }
                p += snprintf(p, 64, ",%lu,%lu,%lu\n", (unsigned long)fr[k].flat, (unsigned long)fr[k].saturated,
                              (unsigned long)fr[k].nonfinite);
                emgss_io_writer_write(&w, line, (size_t)(p - line));
            }
            if (emgss_io_writer_close(&w, &err) == EMGSS_OK) rc = 0;
            else cli_print_err(&err);
        } else if (ok) {
            cli_print_err(&err);
        } else {
            cli_error("features: cannot set up the front end for %s", file);
        }
        free(a); free(act_state); free(fr); free(emg); free(buf); free(est);
    }
done:
    free(cfg);
    cli_free_trials(t, n);
    return rc;
}
