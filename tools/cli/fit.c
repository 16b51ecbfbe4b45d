/* SPDX-License-Identifier: MIT */
/* fit.c: calibration and estimation over loaded trials (shared by calibrate, estimate, evaluate). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fit.h"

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
    /* the upper band edge follows emgss_est_init's rule; the frame must hold whole samples */
    double fl = t->fs_hz * base->frame_s;
    if (fabs(fl - floor(fl + 0.5)) > 1e-9) {
        cli_error("%s: %g Hz x %g s is not a whole number of samples per frame", t->path, t->fs_hz, base->frame_s);
        return 1;
    }
    /* channel -> joint: --map "0,0,1,1" (joint index per channel), else consecutive halves */
    for (unsigned ch = 0; ch < t->n_ch; ch++) {
        unsigned j = nj > 1 ? ch * nj / t->n_ch : 0u;
        base->channels[ch].n_joints = 1;
        base->channels[ch].joint[0] = (uint8_t)j;
        base->channels[ch].n_feat = base->n_feat;
    }
    if (map) {
        const char *p = map;
        for (unsigned ch = 0; ch < t->n_ch; ch++) {
            char *end;
            long j = strtol(p, &end, 10);
            if (end == p || j < 0 || j >= (long)nj) {
                cli_error("--map: item %u of '%s' is not a joint index 0..%u", ch + 1, map, nj - 1);
                return 1;
            }
            base->channels[ch].joint[0] = (uint8_t)j;
            p = end;
            if (*p == ',') p++;
            else if (ch + 1 < t->n_ch) { cli_error("--map: '%s' has fewer than %u items", map, t->n_ch); return 1; }
        }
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

int cli_calibrate(const cli_trial *t, size_t n, const emgss_est_cfg *base, emgss_calib_model model, int irl,
                  uint8_t *const *use, emgss_est_cfg *out, emgss_calib_report *rep)
{
    return cli_calibrate_ridge(t, n, base, model, irl, 0, 0, use, out, rep);
}

int cli_calibrate_opts(const cli_trial *t, size_t n, const emgss_est_cfg *base, const emgss_calib_opts *opt,
                       uint8_t *const *use, emgss_est_cfg *out, emgss_calib_report *rep)
{
    emgss_calib_trial *ct = calloc(n, sizeof *ct);
    emgss_real **emg = calloc(n, sizeof *emg);
    int rc = 1;
    if (!ct || !emg) goto done;
    for (size_t i = 0; i < n; i++) {
        if (!t[i].angle_rad) { cli_error("%s: calibration needs an angle column", t[i].path); goto done; }
        emg[i] = cli_emg_real(&t[i]);
        if (!emg[i]) goto done;
        ct[i].emg = emg[i];
        ct[i].n_samples = t[i].n_samples;
        ct[i].angle_rad = t[i].angle_rad;
        ct[i].load_kg = t[i].load_kg;
        ct[i].use_frame = use ? use[i] : NULL;
    }
    emgss_status st = emgss_calib_run(base, opt, ct, n, out, rep);
    if (st != EMGSS_OK) { cli_error("calibration failed: %s", emgss_status_str(st)); goto done; }
    rc = 0;
done:
    if (emg) for (size_t i = 0; i < n; i++) free(emg[i]);
    free(emg);
    free(ct);
    return rc;
}

int cli_calibrate_ridge(const cli_trial *t, size_t n, const emgss_est_cfg *base, emgss_calib_model model, int irl,
                        unsigned ridge_lags, unsigned ridge_step, uint8_t *const *use, emgss_est_cfg *out,
                        emgss_calib_report *rep)
{
    emgss_calib_opts opt;
    emgss_calib_opts_default(&opt, model);
    opt.irl = irl;
    if (ridge_lags) opt.ridge_lags = ridge_lags;
    if (ridge_step) opt.ridge_lag_step = ridge_step;
    return cli_calibrate_opts(t, n, base, &opt, use, out, rep);
}

int cli_run(const emgss_est_cfg *cfg, const cli_trial *t, const size_t *starts, size_t n_starts, int init_measured,
            emgss_est_out **out, size_t *n_frames)
{
    emgss_est *est = malloc(sizeof *est);
    size_t bl = emgss_est_buf_len(cfg);
    emgss_real *buf = malloc((bl ? bl : 1) * sizeof *buf);
    emgss_real *emg = cli_emg_real(t);
    size_t fl = (size_t)(cfg->fs_hz * cfg->frame_s + 0.5), nf = t->n_samples / fl;
    emgss_est_out *o = malloc((nf ? nf : 1) * sizeof *o);
    double *fa = t->angle_rad ? malloc((nf ? nf : 1) * t->n_joints * sizeof *fa) : NULL;
    int rc = 1;
    if (!est || !buf || !emg || !o || (t->angle_rad && !fa)) { cli_error("out of memory"); goto done; }
    emgss_status st = emgss_est_init(est, cfg, buf, bl);
    if (st != EMGSS_OK) { cli_error("model rejected by the estimator: %s", emgss_status_str(st)); goto done; }
    if (t->n_ch != cfg->n_ch) { cli_error("%s has %u EMG channels, the model %u", t->path, t->n_ch, cfg->n_ch); goto done; }
    if (fa) emgss_calib_frame_angle(t->angle_rad, nf * fl, t->n_joints, fl, fa);
    size_t done_frames = 0, si = 0;
    while (done_frames < nf) {
        /* restart the state at each block start (evaluation), from the prior or the measurement */
        if (si < n_starts && starts[si] == done_frames) {
            emgss_real x[EMGSS_UKF_MAX_N];
            memcpy(x, cfg->x0, sizeof x);
            if (init_measured && fa)
                for (unsigned j = 0; j < cfg->n_joints && j < t->n_joints; j++) {
                    double a = fa[done_frames * t->n_joints + j];
                    if (isfinite(a)) x[3 * j + 2] = (emgss_real)a;
                    x[3 * j] = x[3 * j + 1] = 0;
                }
            (void)emgss_est_set_state(est, x, NULL);
            si++;
        }
        size_t next = si < n_starts ? starts[si] : nf;
        if (next <= done_frames) next = done_frames + 1;
        size_t got = emgss_est_process(est, emg + done_frames * fl * t->n_ch, (next - done_frames) * fl, o + done_frames,
                                       nf - done_frames);
        done_frames += got;
        if (got == 0) break;
    }
    *out = o;
    o = NULL;
    *n_frames = done_frames;
    rc = 0;
done:
    free(o);
    free(fa);
    free(emg);
    free(buf);
    free(est);
    return rc;
}
