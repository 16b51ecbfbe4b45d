/* SPDX-License-Identifier: MIT */
/* cmd_simulate.c: `emgss simulate`: a synthetic session with ground truth as CSV. */
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "emgss/sim.h"

static const char help[] =
    "usage: emgss simulate [--joint knee|ankle|both] [--load KG] [--seed N] [--duration S]\n"
    "                      [--fs HZ] [--mocap-fs HZ] [--cycle S] [--no-hum] [--envelope]\n"
    "                      -o FILE.csv|FILE.sto\n"
    "\n"
    "Writes a synthetic session from the forward model (docs/simulator.md): scripted\n"
    "flexion-extension cycles, inverse dynamics to activations, raw sEMG (mV) at --fs\n"
    "(default 2000 Hz), and the angle as motion capture records it (--mocap-fs, default\n"
    "100 Hz, held between samples). Columns: time_s, one <MUSCLE>_mV per channel,\n"
    "<joint>_angle_deg (recorded), <joint>_true_deg (ground truth). Deterministic per seed.\n"
    "-o FILE.sto writes an OpenSim .sto (header, endheader, tabs, a `time` column).\n"
    "--envelope writes, instead, an OpenSim-style envelope session: one row per frame, each\n"
    "muscle's normalised linear envelope (its excitation, 0..1), the gastrocnemius as two heads\n"
    "GA_med and GA_lat (independent 10 %% noise; --joint both: nine muscles, both heads crossing\n"
    "knee and ankle), then knee_angle_r (OpenSim's sign: negative in flexion) and/or\n"
    "ankle_angle_r (recorded, deg). Evaluate it with --input envelope --angle-sign knee=-1.\n";

static int has_ga(const emgss_sim_layout *lay)
{
    for (unsigned ch = 0; ch < lay->n_ch; ch++) if (!strcmp(lay->ch_name[ch], "GA")) return 1;
    return 0;
}

/* The labels line: raw (time_s, <M>_mV, <j>_angle_deg, <j>_true_deg) or envelope (time, <M>
 * with GA as GA_med and GA_lat, <j>_angle_r). */
static void write_labels(emgss_io_writer *w, const emgss_sim_layout *lay, char d, int envelope)
{
    const char ds[2] = {d, '\0'};
    emgss_io_writer_puts(w, d == '\t' ? "time" : "time_s");
    for (unsigned ch = 0; ch < lay->n_ch; ch++) {
        int ga = envelope && !strcmp(lay->ch_name[ch], "GA");
        for (int h = 0; h < (ga ? 2 : 1); h++) {
            emgss_io_writer_puts(w, ds);
            emgss_io_writer_puts(w, lay->ch_name[ch]);
            emgss_io_writer_puts(w, ga ? (h ? "_lat" : "_med") : envelope ? "" : "_mV");
        }
    }
    for (int k = 0; k < (envelope ? 1 : 2); k++)
        for (unsigned j = 0; j < lay->n_joints; j++) {
            emgss_io_writer_puts(w, ds);
            emgss_io_writer_puts(w, lay->joint_name[j]);
            emgss_io_writer_puts(w, envelope ? "_angle_r" : k ? "_true_deg" : "_angle_deg");
        }
    emgss_io_writer_puts(w, "\n");
}

/* A uniform number in [-1, 1) (xorshift64*: the envelope noise, deterministic per seed). */
static double uniform_pm1(uint64_t *s)
{
    *s ^= *s >> 12; *s ^= *s << 25; *s ^= *s >> 27;
    return (double)((*s * 2685821657736338717ull) >> 11) / 4503599627370496.0 - 1.0;
}

/* One envelope row (tab-separated: --envelope writes .sto only) at time t; returns the end of
 * the line. */
static char *envelope_row(char *line, const emgss_sim_layout *lay, double t, const double *exc, const double *held,
                          uint64_t *rng)
{
    const double r2d = 180.0 / 3.14159265358979323846;
    char *p = line;
    p += emgss_io_fmt_g(p, t, 9);
    for (unsigned ch = 0; ch < lay->n_ch; ch++) {
        int ga = !strcmp(lay->ch_name[ch], "GA");
        for (int h = 0; h < (ga ? 2 : 1); h++) {
            double e = exc[ch] * (ga ? (h ? 0.8 : 1.0) * (1.0 + 0.1 * uniform_pm1(rng)) : 1.0);
            *p++ = '\t';
            p += emgss_io_fmt_g(p, e < 0 ? 0 : e > 1 ? 1 : e, 6);
        }
    }
    for (unsigned j = 0; j < lay->n_joints; j++) {
        /* OpenSim's knee_angle_r is negative in flexion */
        const double sgn = !strcmp(lay->joint_name[j], "knee") ? -1.0 : 1.0;
        *p++ = '\t';
        p += emgss_io_fmt_g(p, sgn * held[j] * r2d, 6);
    }
    *p++ = '\n';
    return p;
}

int cmd_simulate(int argc, char **argv)
{
    emgss_sim_cfg c;
    emgss_sim_motion motion = EMGSS_SIM_KNEE;
    const char *out = NULL;
    double v;
    emgss_sim_cfg_default(&c, motion);
    emgss_sim_cfg set = c;
    int set_fs = 0, set_mocap = 0, set_dur = 0, set_cycle = 0, no_hum = 0, envelope = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { fputs(help, stdout); return 0; }
        else if (!strcmp(a, "-o")) { if (!val) { cli_error("-o needs a file"); return 2; } out = val; i++; }
        else if (!strcmp(a, "--joint")) {
            if (val && !strcmp(val, "knee")) motion = EMGSS_SIM_KNEE;
            else if (val && !strcmp(val, "ankle")) motion = EMGSS_SIM_ANKLE;
            else if (val && !strcmp(val, "both")) motion = EMGSS_SIM_BOTH;
            else { cli_error("--joint: '%s' is not knee, ankle or both", val ? val : ""); return 2; }
            i++;
        }
        else if (!strcmp(a, "--load")) { if (cli_num(a, val, 0, 20, &set.load_kg)) return 2; i++; }
        else if (!strcmp(a, "--seed")) { if (cli_count(a, val, 0, 1e15, &v)) return 2; set.seed = (uint64_t)v; i++; }
        else if (!strcmp(a, "--duration")) { if (cli_num(a, val, 1, 86400, &set.duration_s)) return 2; set_dur = 1; i++; }
        else if (!strcmp(a, "--fs")) { if (cli_num(a, val, 500, 4000, &set.fs_hz)) return 2; set_fs = 1; i++; }
        else if (!strcmp(a, "--mocap-fs")) { if (cli_num(a, val, 10, 4000, &set.mocap_fs_hz)) return 2; set_mocap = 1; i++; }
        else if (!strcmp(a, "--cycle")) { if (cli_num(a, val, 0.5, 60, &set.cycle_s)) return 2; set_cycle = 1; i++; }
        else if (!strcmp(a, "--no-hum")) no_hum = 1;
        else if (!strcmp(a, "--envelope")) envelope = 1;
        else { cli_error("simulate: unknown option '%s' (see emgss simulate --help)", a); return 2; }
    }
    if (!out) { cli_error("simulate: -o FILE.csv is required"); return 2; }
    if (envelope && !emgss_io_is_sto_path(out)) { cli_error("simulate --envelope: -o must name a .sto file"); return 2; }
    if (cli_check_out("-o", out)) return 1;
    emgss_sim_cfg_default(&c, motion);
    c.load_kg = set.load_kg;
    c.seed = set.seed;
    if (set_dur) c.duration_s = set.duration_s;
    if (set_fs) c.fs_hz = set.fs_hz;
    if (set_mocap) c.mocap_fs_hz = set.mocap_fs_hz;
    if (set_cycle) c.cycle_s = set.cycle_s;
    if (no_hum) c.mains_mv = 0.0;
    emgss_sim_layout lay;
    if (emgss_sim_layout_of(&c, &lay) != EMGSS_OK) { cli_error("simulate: invalid settings (fs, mocap-fs, duration)"); return 2; }
    emgss_sim sim;
    if (emgss_sim_init(&sim, &c) != EMGSS_OK) { cli_error("simulate: cannot start the simulator"); return 1; }

    emgss_io_writer w;
    emgss_io_err err;
    if (emgss_io_writer_open(&w, out, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    char line[4096];
    int n = snprintf(line, sizeof line, "# emgss simulate: motion=%s load_kg=%g seed=%llu fs_hz=%g mocap_fs_hz=%g duration_s=%g\n",
                     motion == EMGSS_SIM_KNEE ? "knee" : motion == EMGSS_SIM_ANKLE ? "ankle" : "both",
                     c.load_kg, (unsigned long long)c.seed, c.fs_hz, c.mocap_fs_hz, c.duration_s);
    const char d = emgss_io_is_sto_path(out) ? '\t' : ',';
    const size_t n_cols = 1 + (envelope ? lay.n_ch + (has_ga(&lay) ? 1u : 0u) + lay.n_joints : lay.n_ch + 2u * lay.n_joints);
    if (d == '\t') { /* the comment line (its load_kg= is read back) as the .sto name line */
        line[n - 1] = '\0';
        emgss_io_writer_sto_header(&w, line, n_cols, 1);
    } else {
        emgss_io_writer_write(&w, line, (size_t)n);
    }
    write_labels(&w, &lay, d, envelope);
    /* generate in chunks of 100 frames: memory flat in the duration */
    const size_t chunk = 100, fl = lay.frame_len, nj = lay.n_joints, nch = lay.n_ch;
    double *emg = malloc(chunk * fl * nch * sizeof *emg), *ang = malloc(chunk * fl * nj * sizeof *ang);
    double *moc = malloc((chunk * fl + 2) * nj * sizeof *moc), *exc = malloc(chunk * nch * sizeof *exc);
    uint64_t rng = c.seed * 2654435761u + 1u;
    size_t *mi = malloc((chunk * fl + 2) * sizeof *mi);
    if (!emg || !ang || !moc || !mi || !exc) {
        cli_error("out of memory");
        free(emg); free(ang); free(moc); free(mi); free(exc);
        emgss_io_writer_abort(&w);
        return 1;
    }
    double held[2] = {0, 0};
    const double r2d = 180.0 / 3.14159265358979323846;
    size_t next_moc = 0, nm = 0, mpos = 0;
    for (size_t f0 = 0; f0 < lay.n_frames; f0 += chunk) {
        size_t nf = f0 + chunk <= lay.n_frames ? chunk : lay.n_frames - f0;
        emgss_sim_out o = {emg, ang, moc, NULL, exc};
        emgss_sim_generate(&sim, nf, &o, &nm, mi);
        mpos = 0;
        for (size_t i = 0; i < nf * fl; i++) {
            size_t s = f0 * fl + i;
            double t = (double)s / c.fs_hz;
            /* the recorded angle is held from its latest sample (as a goniometer log is) */
            while (mpos < nm && (double)mi[mpos] / c.mocap_fs_hz <= t + 0.5 / c.fs_hz) {
                for (size_t j = 0; j < nj; j++) held[j] = moc[mpos * nj + j];
                mpos++;
                next_moc++;
            }
            if (next_moc == 0) for (size_t j = 0; j < nj; j++) held[j] = ang[i * nj + j];
            char *p = line;
            if (envelope) {
                if ((i + 1) % fl == 0) { /* a row per frame, at its end */
                    p = envelope_row(line, &lay, t + 1.0 / c.fs_hz, exc + (i / fl) * nch, held, &rng);
                    emgss_io_writer_write(&w, line, (size_t)(p - line));
                }
                continue;
            }
            p += emgss_io_fmt_g(p, t, 9);
            for (size_t ch = 0; ch < nch; ch++) { *p++ = d; p += emgss_io_fmt_g(p, emg[i * nch + ch], 6); }
            for (size_t j = 0; j < nj; j++) { *p++ = d; p += emgss_io_fmt_g(p, held[j] * r2d, 6); }
            for (size_t j = 0; j < nj; j++) { *p++ = d; p += emgss_io_fmt_g(p, ang[i * nj + j] * r2d, 8); }
            *p++ = '\n';
            emgss_io_writer_write(&w, line, (size_t)(p - line));
        }
    }
    free(emg); free(ang); free(moc); free(mi); free(exc);
    if (emgss_io_writer_close(&w, &err) != EMGSS_OK) { cli_print_err(&err); return 1; }
    return 0;
}
