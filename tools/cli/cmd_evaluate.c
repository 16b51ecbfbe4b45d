/* SPDX-License-Identifier: MIT */
/* cmd_evaluate.c: `emgss evaluate`: k-fold cross-validation of the estimator and baselines. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fit.h"

static const char help_head[] =
    "usage: emgss evaluate TRIAL... [--folds K] [--split blocks|trials] [--init prior|measured]\n"
    "                      [--format text|json] [--map J,J,..] [--wc-window N]\n"
    "                      [--input raw|envelope|activation] [--dump FILE.csv] [--blocks]\n"
    "                      [trial options]\n"
    "\n"
    "K-fold cross-validation (default 5 folds, docs/evaluation.md). --split blocks (default):\n"
    "fold f tests the f-th contiguous block of every trial and calibrates on the rest, leaving\n"
    "out every frame whose features or smoothed angle could overlap the test block;\n"
    "--split trials: whole trials are held out. Each test block starts from the training\n"
    "prior (--init prior, default, as a device would) or from the measured angle (--init\n"
    "measured, as the paper's protocol allows). Reported per trial and as mean +- sd over\n"
    "trials, RMSE (deg) and Pearson CC per joint, for:\n"
    "  mean     the training frames' mean angle (the floor any method must beat)\n"
    "  hmm      the paper's Hill model run open loop (no measurement update)\n"
    "  ukf      the paper's sEMG state-space model + UKF (eqs. 12-21, 24-27), no IRL\n"
    "  ukf_irl  the same with IRL normalisation (only when the trials' loads differ)\n"
    "  ridge    ridge regression over the last 200 ms of log-features (lambda chosen by\n"
    "           blocked CV inside the training folds)\n"
    "  emgss    emgss's model: the paper's + damping + the ridge read-out fused as a sensor\n"
    "--dump FILE.csv writes every frame's measured angle and every method's estimate (deg), plus\n"
    "emgss's own ridge read-out (emgss_sensor), for plotting; scored frames have scored=1.\n"
    "--blocks adds, per trial and test block, emgss's RMSE, bias (mean error), the measured\n"
    "angle's range, the training frames' range and the share of scored frames outside it, and\n"
    "the RMSE of emgss's own read-out; per trial the angle's SD and RMSE / SD (where the error\n"
    "is, and whether the block holds postures the calibration never saw).\n\n";

enum { M_MEAN, M_HMM, M_UKF, M_UKF_IRL, M_RIDGE, M_EMGSS, M_N };
static const char *const method_name[M_N] = {"mean", "hmm", "ukf", "ukf_irl", "ridge", "emgss"};

/* Frames around a test block whose training use could leak it: the feature history
 * (ridge lags, WC window, activation delay) after it, the angle smoothing on both sides. */
#define SMOOTH_GUARD_FRAMES 25u
/* the ridge baseline's history: 10 lags 2 frames apart = the last 200 ms at 10 ms frames */
#define RIDGE_LAGS 10u
#define RIDGE_STEP 2u

/* cli_calibrate_ridge with the read-out linear (no quadratic terms) and of the current angle
 * (no lead): the ridge baseline stays the plain ridge regression of log-features it has
 * always been. */
static int calibrate_linear(const cli_trial *t, size_t n, const emgss_est_cfg *base, int irl, unsigned ridge_lags,
                            unsigned ridge_step, uint8_t *const *use, emgss_est_cfg *out)
{
    emgss_calib_opts opt;
    emgss_calib_opts_default(&opt, EMGSS_CALIB_EMGSS);
    opt.irl = irl;
    opt.ridge_lags = ridge_lags;
    opt.ridge_lag_step = ridge_step;
    opt.ridge_quad = 0;
    opt.ridge_lead = 0;
    return cli_calibrate_opts(t, n, base, &opt, use, out, NULL);
}

typedef struct metrics { double rmse, cc; size_t n; } metrics;

static metrics score(const double *pred, const double *ref, const uint8_t *valid, size_t n, unsigned nj, unsigned j)
{
    double se = 0, sp = 0, sr = 0, spp = 0, srr = 0, spr = 0;
    size_t m = 0;
    for (size_t k = 0; k < n; k++) {
        double p = pred[k * nj + j], r = ref[k * nj + j];
        if (!valid[k] || !isfinite(p) || !isfinite(r)) continue;
        se += (p - r) * (p - r);
        sp += p; sr += r; spp += p * p; srr += r * r; spr += p * r;
        m++;
    }
    metrics out = {CLI_NAN, CLI_NAN, m};
    if (m < 2) return out;
    out.rmse = sqrt(se / (double)m);
    double cp = spp - sp * sp / (double)m, cr = srr - sr * sr / (double)m, c = spr - sp * sr / (double)m;
    out.cc = (cp > 0 && cr > 0) ? c / sqrt(cp * cr) : CLI_NAN;
    return out;
}

static void mean_sd(const double *v, size_t n, double *mean, double *sd)
{
    double s = 0, s2 = 0;
    size_t m = 0;
    for (size_t i = 0; i < n; i++) if (isfinite(v[i])) { s += v[i]; s2 += v[i] * v[i]; m++; }
    *mean = m ? s / (double)m : CLI_NAN;
    *sd = m > 1 ? sqrt(fmax(0.0, (s2 - s * s / (double)m) / (double)(m - 1))) : 0.0;
}

static void json_num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.6g", v);
    else fputs("null", f);
}

/* --blocks: emgss's error in one test block [first, first + len) of a trial (len 0: none in
 * that fold), against the training range of its fold, over the scored frames. */
typedef struct block_stats {
    size_t first, len, n;
    double rmse, bias, lo_deg, hi_deg, train_lo_deg, train_hi_deg, outside, sensor_rmse;
} block_stats;

static block_stats block_of(const double *pred, const double *sens, const double *ref, const uint8_t *valid, size_t lo,
                            size_t hi, unsigned nj, unsigned j, double tmin, double tmax)
{
    const double r2d = 57.29577951308232;
    block_stats b = {lo, hi - lo, 0, CLI_NAN, CLI_NAN, CLI_NAN, CLI_NAN, tmin * r2d, tmax * r2d, CLI_NAN, CLI_NAN};
    double se = 0, sb = 0, ss = 0, mn = HUGE_VAL, mx = -HUGE_VAL;
    size_t out = 0, ns = 0;
    for (size_t k = lo; k < hi; k++) {
        double p = pred[k * nj + j], r = ref[k * nj + j], q = sens[k * nj + j];
        if (!valid[k] || !isfinite(p) || !isfinite(r)) continue;
        se += (p - r) * (p - r);
        sb += p - r;
        if (r < mn) mn = r;
        if (r > mx) mx = r;
        out += r < tmin || r > tmax;
        if (isfinite(q)) { ss += (q - r) * (q - r); ns++; }
        b.n++;
    }
    if (!b.n) return b;
    b.rmse = sqrt(se / (double)b.n) * r2d;
    b.bias = sb / (double)b.n * r2d;
    b.lo_deg = mn * r2d;
    b.hi_deg = mx * r2d;
    b.outside = (double)out / (double)b.n;
    if (ns) b.sensor_rmse = sqrt(ss / (double)ns) * r2d;
    return b;
}

/* the SD of the scored measured angle of a trial */
static double angle_sd(const double *ref, const uint8_t *valid, size_t n, unsigned nj, unsigned j)
{
    double s = 0, s2 = 0;
    size_t m = 0;
    for (size_t k = 0; k < n; k++) {
        double r = ref[k * nj + j];
        if (!valid[k] || !isfinite(r)) continue;
        s += r; s2 += r * r; m++;
    }
    return m > 1 ? sqrt(fmax(0.0, (s2 - s * s / (double)m) / (double)(m - 1))) * 57.29577951308232 : CLI_NAN;
}

int cli_parse_model_opts(int argc, char **argv, int *i, emgss_calib_model *model, int *irl, const char **map,
                         unsigned *wc_window, emgss_est_input *input);

int cmd_evaluate(int argc, char **argv)
{
    cli_trial_opts to;
    memset(&to, 0, sizeof to);
    to.need_angle = 1;
    double folds_d = 5;
    int split_trials = 0, init_measured = 0, json = 0, irl_opt = -1, blocks = 0;
    emgss_calib_model model_unused = EMGSS_CALIB_EMGSS;
    const char *map = NULL, *dump = NULL;
    unsigned wc_window = 0;
    emgss_est_input input = EMGSS_EST_RAW;
    char **files = calloc((size_t)argc, sizeof *files);
    size_t n_files = 0;
    if (!files) return 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        int used = 0, r;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { fputs(help_head, stdout); fputs(cli_trial_help, stdout); free(files); return 0; }
        if (!strcmp(a, "--folds")) { if (cli_num(a, val, 2, 100, &folds_d)) { free(files); return 2; } i++; continue; }
        if (!strcmp(a, "--split") || !strcmp(a, "--init") || !strcmp(a, "--format")) {
            int ok = val != NULL;
            if (ok && !strcmp(a, "--split")) { ok = !strcmp(val, "blocks") || !strcmp(val, "trials"); split_trials = ok && !strcmp(val, "trials"); }
            else if (ok && !strcmp(a, "--init")) { ok = !strcmp(val, "prior") || !strcmp(val, "measured"); init_measured = ok && !strcmp(val, "measured"); }
            else if (ok) { ok = !strcmp(val, "text") || !strcmp(val, "json"); json = ok && !strcmp(val, "json"); }
            if (!ok) { cli_error("%s: bad value '%s'", a, val ? val : ""); free(files); return 2; }
            i++;
            continue;
        }
        if (!strcmp(a, "--blocks")) { blocks = 1; continue; }
        if (!strcmp(a, "--dump")) {
            if (!val) { cli_error("--dump: give FILE.csv"); free(files); return 2; }
            dump = val;
            i++;
            continue;
        }
        r = cli_parse_model_opts(argc, argv, &i, &model_unused, &irl_opt, &map, &wc_window, &input);
        if (r == 2) { free(files); return 2; }
        if (r == 0) continue;
        if (cli_parse_trial_opt(a, val, &to, &used)) { free(files); return 2; }
        if (used) { i += used - 1; continue; }
        if (a[0] == '-' && a[1]) { cli_error("evaluate: unknown option '%s' (see emgss evaluate --help)", a); free(files); return 2; }
        files[n_files++] = argv[i];
    }
    if (n_files == 0) { cli_error("evaluate: give TRIAL..."); free(files); return 2; }
    cli_trial *t = NULL;
    size_t n = 0;
    if (cli_load_trials(files, n_files, &to, &t, &n)) { free(files); return 1; }
    free(files);
    unsigned K = (unsigned)folds_d;
    if (split_trials && K > n) K = (unsigned)n;
    if (split_trials && K < 2) { cli_error("evaluate: --split trials needs at least 2 trials"); cli_free_trials(t, n); return 1; }

    int rc = 1;
    const unsigned nj = t[0].n_joints;
    int loads_differ = 0;
    for (size_t i = 1; i < n; i++) if (fabs(t[i].load_kg - t[0].load_kg) > 1e-9) loads_differ = 1;
    emgss_est_cfg *base = malloc(sizeof *base), *cfg = malloc(sizeof *cfg);
    double **pred[M_N], **ref = calloc(n, sizeof *ref), **sensor = calloc(n, sizeof *sensor);
    uint8_t **use = calloc(n, sizeof *use), **valid = calloc(n, sizeof *valid);
    cli_trial *tt = calloc(n, sizeof *tt);   /* training copies: test-block angles masked */
    size_t *nf = calloc(n, sizeof *nf);
    double (*trange)[CLI_MAX_JOINTS][2] = calloc(K, sizeof *trange); /* per fold: training angle min, max */
    for (int m = 0; m < M_N; m++) pred[m] = calloc(n, sizeof **pred);
    if (!base || !cfg || !ref || !use || !valid || !tt || !nf || !sensor || !trange) goto done;
    for (int m = 0; m < M_N; m++) if (!pred[m]) goto done;
    if (cli_base_cfg(&t[0], map, wc_window, input, base)) goto done;
    const size_t fl = (size_t)(base->fs_hz * base->frame_s + 0.5);
    emgss_calib_opts dopt;
    emgss_calib_opts_default(&dopt, EMGSS_CALIB_EMGSS);
    const size_t wc_frames = (wc_window + fl - 1) / fl;
    const size_t guard_after = (size_t)(dopt.ridge_lags - 1) * dopt.ridge_lag_step + wc_frames + 8u + SMOOTH_GUARD_FRAMES;
    const size_t skip_start = (size_t)(dopt.ridge_lags - 1) * dopt.ridge_lag_step + wc_frames + 20u;
    for (size_t i = 0; i < n; i++) {
        nf[i] = t[i].n_samples / fl;
        ref[i] = malloc(nf[i] * nj * sizeof **ref);
        use[i] = malloc(nf[i]);
        valid[i] = malloc(nf[i]);
        tt[i] = t[i];
        tt[i].angle_rad = malloc(t[i].n_samples * nj * sizeof *tt[i].angle_rad);
        if (!ref[i] || !use[i] || !valid[i] || !tt[i].angle_rad) goto done;
        emgss_calib_frame_angle(t[i].angle_rad, nf[i] * fl, nj, fl, ref[i]);
        for (size_t k = 0; k < nf[i]; k++) valid[i][k] = k >= skip_start;
        sensor[i] = malloc(nf[i] * nj * sizeof **sensor);
        if (!sensor[i]) goto done;
        for (size_t k = 0; k < nf[i] * nj; k++) sensor[i][k] = CLI_NAN;
        for (int m = 0; m < M_N; m++) {
            pred[m][i] = malloc(nf[i] * nj * sizeof ***pred);
            if (!pred[m][i]) goto done;
            for (size_t k = 0; k < nf[i] * nj; k++) pred[m][i][k] = CLI_NAN;
        }
    }
    for (unsigned f = 0; f < K; f++) {
        /* training masks and masked angles for fold f */
        size_t lo[1024], hi[1024];
        for (size_t i = 0; i < n && i < 1024; i++) {
            if (split_trials) {
                int test = (unsigned)(i % K) == f;
                lo[i] = test ? 0 : nf[i]; /* an empty [nf, nf) block: not tested in this fold */
                hi[i] = nf[i];
            } else {
                lo[i] = f * nf[i] / K;
                hi[i] = (f + 1) * nf[i] / K;
            }
            memcpy(tt[i].angle_rad, t[i].angle_rad, t[i].n_samples * nj * sizeof *tt[i].angle_rad);
            for (size_t s = lo[i] * fl; s < hi[i] * fl && s < t[i].n_samples; s++)
                for (unsigned j = 0; j < nj; j++) tt[i].angle_rad[s * nj + j] = CLI_NAN;
            for (size_t k = 0; k < nf[i]; k++) {
                size_t a = lo[i] > SMOOTH_GUARD_FRAMES ? lo[i] - SMOOTH_GUARD_FRAMES : 0;
                use[i][k] = !(k >= a && k < hi[i] + guard_after) || lo[i] == hi[i];
            }
        }
        /* the trials that have training frames in this fold */
        cli_trial *trn = calloc(n, sizeof *trn);
        uint8_t **trn_use = calloc(n, sizeof *trn_use);
        size_t n_trn = 0;
        if (!trn || !trn_use) { free(trn); free(trn_use); goto done; }
        for (size_t i = 0; i < n; i++) {
            size_t cnt = 0;
            for (size_t k = 0; k < nf[i]; k++) cnt += use[i][k];
            if (cnt * base->frame_s < 2.0) continue;
            trn[n_trn] = tt[i];
            trn_use[n_trn++] = use[i];
        }
        /* the ridge baseline is a separate calibration over the last 200 ms (10 lags, 2 frames
         * apart) of log-features; emgss fuses its own, longer read-out (calib.h defaults) */
        /* the training mean, per joint */
        {
            double sm[CLI_MAX_JOINTS] = {0};
            size_t cnt = 0;
            for (size_t i = 0; i < n; i++)
                for (size_t k = 0; k < nf[i]; k++) {
                    if (!use[i][k]) continue;
                    if (k >= lo[i] && k < hi[i]) continue;
                    int ok = 1;
                    for (unsigned j = 0; j < nj; j++) if (!isfinite(ref[i][k * nj + j])) ok = 0;
                    if (!ok) continue;
                    for (unsigned j = 0; j < nj; j++) {
                        double v = ref[i][k * nj + j];
                        sm[j] += v;
                        if (!cnt || v < trange[f][j][0]) trange[f][j][0] = v;
                        if (!cnt || v > trange[f][j][1]) trange[f][j][1] = v;
                    }
                    cnt++;
                }
            if (!cnt) for (unsigned j = 0; j < nj; j++) trange[f][j][0] = trange[f][j][1] = CLI_NAN;
            for (size_t i = 0; i < n; i++)
                for (size_t k = lo[i]; k < hi[i]; k++)
                    for (unsigned j = 0; j < nj; j++) pred[M_MEAN][i][k * nj + j] = cnt ? sm[j] / (double)cnt : CLI_NAN;
        }
        struct { int method; emgss_calib_model model; int irl; int open_loop; unsigned lags, step; } runs[] = {
            {M_UKF, EMGSS_CALIB_PAPER, 0, 0, 0, 0}, {M_HMM, EMGSS_CALIB_PAPER, 0, 1, 0, 0},
            {M_UKF_IRL, EMGSS_CALIB_PAPER, 1, 0, 0, 0}, {M_RIDGE, EMGSS_CALIB_EMGSS, irl_opt, 0, RIDGE_LAGS, RIDGE_STEP},
            {M_EMGSS, EMGSS_CALIB_EMGSS, irl_opt, 0, 0, 0}};
        int fail = n_trn == 0;
        for (size_t r = 0; r < sizeof runs / sizeof runs[0] && !fail; r++) {
            if (runs[r].method == M_UKF_IRL && !loads_differ) continue;
            emgss_calib_report rep;
            if (runs[r].method == M_RIDGE) {
                if (calibrate_linear(trn, n_trn, base, runs[r].irl, runs[r].lags, runs[r].step, trn_use, cfg)) {
                    fail = 1;
                    break;
                }
            } else if (runs[r].method != M_HMM) {
                if (cli_calibrate_ridge(trn, n_trn, base, runs[r].model, runs[r].irl, runs[r].lags, runs[r].step, trn_use,
                                        cfg, &rep)) { fail = 1; break; }
            }
            emgss_est_cfg run_cfg = *cfg;
            run_cfg.open_loop = (uint8_t)runs[r].open_loop;
            for (size_t i = 0; i < n; i++) {
                if (lo[i] == hi[i]) continue;
                run_cfg.load_kg = t[i].load_kg;
                emgss_est_out *o = NULL;
                size_t got = 0, start = lo[i];
                if (cli_run(&run_cfg, &t[i], &start, 1, init_measured, &o, &got)) { fail = 1; break; }
                for (size_t k = lo[i]; k < hi[i] && k < got; k++)
                    for (unsigned j = 0; j < nj; j++) {
                        if (runs[r].method == M_RIDGE)
                            pred[M_RIDGE][i][k * nj + j] = (o[k].flags & EMGSS_EST_FLAG_RIDGE_VALID) ? (double)o[k].ridge_angle_rad[j] : CLI_NAN;
                        else
                            pred[runs[r].method][i][k * nj + j] = (double)o[k].angle_rad[j];
                        if (runs[r].method == M_EMGSS && (o[k].flags & EMGSS_EST_FLAG_RIDGE_VALID))
                            sensor[i][k * nj + j] = (double)o[k].ridge_angle_rad[j];
                    }
                free(o);
            }
        }
        free(trn);
        free(trn_use);
        if (fail) { cli_error("evaluate: fold %u failed", f + 1); goto done; }
    }
    if (dump) {
        FILE *df = fopen(dump, "w");
        if (!df) { cli_error("%s: cannot write", dump); goto done; }
        fputs("trial,frame,joint,scored,measured_deg", df);
        for (int m = 0; m < M_N; m++) fprintf(df, ",%s_deg", method_name[m]);
        fputs(",emgss_sensor_deg\n", df);
        for (size_t i = 0; i < n; i++)
            for (size_t k = 0; k < nf[i]; k++)
                for (unsigned j = 0; j < nj; j++) {
                    fprintf(df, "%zu,%zu,%u,%d,%.4f", i, k, j, valid[i][k] ? 1 : 0, ref[i][k * nj + j] * 57.29577951308232);
                    for (int m = 0; m < M_N; m++) fprintf(df, ",%.4f", pred[m][i][k * nj + j] * 57.29577951308232);
                    fprintf(df, ",%.4f\n", sensor[i][k * nj + j] * 57.29577951308232);
                }
        if (fclose(df) != 0) { cli_error("%s: write failed", dump); goto done; }
    }
    /* metrics */
    {
        const double r2d = 57.29577951308232;
        double *rm = malloc(n * sizeof *rm), *cc = malloc(n * sizeof *cc);
        metrics (*per)[M_N][CLI_MAX_JOINTS] = calloc(n, sizeof *per);
        if (!rm || !cc || !per) { free(rm); free(cc); free(per); goto done; }
        for (size_t i = 0; i < n; i++)
            for (int m = 0; m < M_N; m++)
                for (unsigned j = 0; j < nj; j++) {
                    per[i][m][j] = score(pred[m][i], ref[i], valid[i], nf[i], nj, j);
                    per[i][m][j].rmse *= r2d;
                }
        /* --blocks: every trial's test block of every fold (split trials: the whole trial in its
         * fold), bs[(i K + f) nj + j] */
        block_stats *bs = blocks ? calloc(n * K * nj, sizeof *bs) : NULL;
        if (blocks && !bs) { free(rm); free(cc); free(per); goto done; }
        for (size_t i = 0; i < n && bs; i++)
            for (unsigned f = 0; f < K; f++) {
                size_t lo = split_trials ? ((unsigned)(i % K) == f ? 0 : nf[i]) : f * nf[i] / K;
                size_t hi = split_trials ? nf[i] : (f + 1) * nf[i] / K;
                for (unsigned j = 0; j < nj && lo < hi; j++)
                    bs[(i * K + f) * nj + j] = block_of(pred[M_EMGSS][i], sensor[i], ref[i], valid[i], lo, hi, nj, j,
                                                        trange[f][j][0], trange[f][j][1]);
            }
        const char *jname[CLI_MAX_JOINTS];
        for (unsigned j = 0; j < nj; j++) jname[j] = t[0].joint_name[j] ? t[0].joint_name[j] : "joint";
        if (json) {
            printf("{\"protocol\":{\"folds\":%u,\"split\":\"%s\",\"init\":\"%s\",\"frame_s\":%g,\"fs_hz\":%g,"
                   "\"n_trials\":%zu,\"loads_differ\":%s,\"guard_frames_after\":%zu,\"guard_frames_before\":%u,"
                   "\"skipped_start_frames\":%zu},\n\"trials\":[",
                   K, split_trials ? "trials" : "blocks", init_measured ? "measured" : "prior", base->frame_s, base->fs_hz,
                   n, loads_differ ? "true" : "false", guard_after, SMOOTH_GUARD_FRAMES, skip_start);
            for (size_t i = 0; i < n; i++) {
                printf("%s\n{\"file\":\"%s\",\"load_kg\":%g,\"joints\":{", i ? "," : "", t[i].path, t[i].load_kg);
                for (unsigned j = 0; j < nj; j++) {
                    printf("%s\"%s\":{", j ? "," : "", jname[j]);
                    int first = 1;
                    for (int m = 0; m < M_N; m++) {
                        if (m == M_UKF_IRL && !loads_differ) continue;
                        printf("%s\"%s\":{\"rmse_deg\":", first ? "" : ",", method_name[m]);
                        json_num(stdout, per[i][m][j].rmse);
                        fputs(",\"cc\":", stdout);
                        json_num(stdout, per[i][m][j].cc);
                        fputs("}", stdout);
                        first = 0;
                    }
                    if (blocks) {
                        printf(",\"angle_sd_deg\":");
                        json_num(stdout, angle_sd(ref[i], valid[i], nf[i], nj, j));
                        fputs(",\"blocks\":[", stdout);
                        int fb = 1;
                        for (unsigned f = 0; f < K; f++) {
                            const block_stats b = bs[(i * K + f) * nj + j];
                            if (!b.len) continue;
                            printf("%s{\"fold\":%u,\"first_frame\":%zu,\"n_frames\":%zu,\"n_scored\":%zu,\"rmse_deg\":",
                                   fb ? "" : ",", f + 1, b.first, b.len, b.n);
                            json_num(stdout, b.rmse);
                            fputs(",\"bias_deg\":", stdout); json_num(stdout, b.bias);
                            fputs(",\"min_deg\":", stdout); json_num(stdout, b.lo_deg);
                            fputs(",\"max_deg\":", stdout); json_num(stdout, b.hi_deg);
                            fputs(",\"train_min_deg\":", stdout); json_num(stdout, b.train_lo_deg);
                            fputs(",\"train_max_deg\":", stdout); json_num(stdout, b.train_hi_deg);
                            fputs(",\"outside_share\":", stdout); json_num(stdout, b.outside);
                            fputs(",\"sensor_rmse_deg\":", stdout); json_num(stdout, b.sensor_rmse);
                            fputs("}", stdout);
                            fb = 0;
                        }
                        fputs("]", stdout);
                    }
                    fputs("}", stdout);
                }
                fputs("}}", stdout);
            }
            fputs("],\n\"summary\":{", stdout);
            for (unsigned j = 0; j < nj; j++) {
                printf("%s\"%s\":{", j ? "," : "", jname[j]);
                int first = 1;
                for (int m = 0; m < M_N; m++) {
                    if (m == M_UKF_IRL && !loads_differ) continue;
                    double a, b, c2, d;
                    for (size_t i = 0; i < n; i++) { rm[i] = per[i][m][j].rmse; cc[i] = per[i][m][j].cc; }
                    mean_sd(rm, n, &a, &b);
                    mean_sd(cc, n, &c2, &d);
                    printf("%s\"%s\":{\"rmse_deg\":{\"mean\":", first ? "" : ",", method_name[m]);
                    json_num(stdout, a); fputs(",\"sd\":", stdout); json_num(stdout, b);
                    fputs("},\"cc\":{\"mean\":", stdout);
                    json_num(stdout, c2); fputs(",\"sd\":", stdout); json_num(stdout, d);
                    fputs("}}", stdout);
                    first = 0;
                }
                fputs("}", stdout);
            }
            fputs("}}\n", stdout);
        } else {
            printf("emgss evaluate: %zu trial(s), %u folds, split %s, init %s\n", n, K, split_trials ? "trials" : "blocks",
                   init_measured ? "measured" : "prior");
            for (unsigned j = 0; j < nj; j++) {
                printf("\n%s: RMSE (deg) / CC per trial\n%-28s", jname[j], "trial");
                for (int m = 0; m < M_N; m++) if (m != M_UKF_IRL || loads_differ) printf(" %15s", method_name[m]);
                putchar('\n');
                for (size_t i = 0; i < n; i++) {
                    const char *base_name = strrchr(t[i].path, '/');
                    printf("%-28.28s", base_name ? base_name + 1 : t[i].path);
                    for (int m = 0; m < M_N; m++)
                        if (m != M_UKF_IRL || loads_differ) printf("   %6.2f / %5.3f", per[i][m][j].rmse, per[i][m][j].cc);
                    putchar('\n');
                }
                printf("%-28s", "mean +- sd");
                for (int m = 0; m < M_N; m++) {
                    if (m == M_UKF_IRL && !loads_differ) continue;
                    double a, b;
                    for (size_t i = 0; i < n; i++) rm[i] = per[i][m][j].rmse;
                    mean_sd(rm, n, &a, &b);
                    printf("   %6.2f +- %4.2f", a, b);
                }
                printf("\n%-28s", "CC mean +- sd");
                for (int m = 0; m < M_N; m++) {
                    if (m == M_UKF_IRL && !loads_differ) continue;
                    double a, b;
                    for (size_t i = 0; i < n; i++) cc[i] = per[i][m][j].cc;
                    mean_sd(cc, n, &a, &b);
                    printf("   %6.3f +- %4.3f", a, b);
                }
                putchar('\n');
                if (!blocks) continue;
                printf("\n%s: emgss per test block (deg; outside = share of scored frames outside the training "
                       "range; sensor = emgss's own read-out)\n", jname[j]);
                printf("%-28s %5s %7s %7s %7s %17s %17s %8s %7s\n", "trial", "fold", "scored", "rmse", "bias",
                       "measured range", "training range", "outside", "sensor");
                for (size_t i = 0; i < n; i++) {
                    const char *base_name = strrchr(t[i].path, '/');
                    for (unsigned f = 0; f < K; f++) {
                        const block_stats b = bs[(i * K + f) * nj + j];
                        if (!b.len) continue;
                        printf("%-28.28s %5u %7zu %7.2f %+7.2f %7.1f .. %6.1f %7.1f .. %6.1f %7.0f%% %7.2f\n",
                               base_name ? base_name + 1 : t[i].path, f + 1, b.n, b.rmse, b.bias, b.lo_deg, b.hi_deg,
                               b.train_lo_deg, b.train_hi_deg, 100.0 * b.outside, b.sensor_rmse);
                    }
                    double sd = angle_sd(ref[i], valid[i], nf[i], nj, j);
                    printf("%-28.28s %5s %7zu %7.2f   angle SD %.1f, RMSE / SD %.2f\n", base_name ? base_name + 1 : t[i].path,
                           "all", per[i][M_EMGSS][j].n, per[i][M_EMGSS][j].rmse, sd, per[i][M_EMGSS][j].rmse / sd);
                }
            }
        }
        free(bs);
        free(rm);
        free(cc);
        free(per);
    }
    rc = 0;
done:
    for (size_t i = 0; i < n; i++) {
        if (ref) free(ref[i]);
        if (use) free(use[i]);
        if (valid) free(valid[i]);
        if (sensor) free(sensor[i]);
        if (tt) free(tt[i].angle_rad);
        for (int m = 0; m < M_N; m++) if (pred[m]) free(pred[m][i]);
    }
    for (int m = 0; m < M_N; m++) free(pred[m]);
    free(ref); free(use); free(valid); free(sensor); free(tt); free(nf); free(trange);
    free(base); free(cfg);
    cli_free_trials(t, n);
    return rc;
}
