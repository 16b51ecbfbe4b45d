/* SPDX-License-Identifier: MIT */
/* qemu_main.c: the estimator over a trial in flash, built twice by tools/run_qemu.sh: for the
 * Cortex-M4F (mps2-an386 under QEMU, -DFW_TARGET: output through semihosting, SysTick counts
 * per frame) and for the host against the float build (same model header, same trial; given
 * the target's output file it compares frame by frame). Output, one line per frame:
 *   F <frame> <flags> <ch_in_use> <angle_rad, vel_rad_s of each joint: the 8 hex digits of
 *     their float bits>    (the trial as recorded; timed on the target)
 *   G ...                  (the same with channel health on and faults injected: fault_frame)
 * then (target) "T <frames> <sum of SysTick ticks> <max ticks> <calibration ticks> <calibration
 * instructions>" and "S <stack bytes below main's frame in emgss_est_init> <the same in the
 * frame loop: emgss_est_process and the output>". */
#include <math.h>
#include <stdint.h>
#include <string.h>
#include "emgss/estimator.h"
#include "fw_model.h"   /* emgss export-c --real float --name fw_model */
#include "fw_trial.h"   /* csv2c: fw_trial[], FW_TRIAL_ROWS, FW_TRIAL_CH */

#if FW_TRIAL_CH != FW_MODEL_N_CH
#error "the trial's channel count differs from the model's"
#endif

static emgss_est est;
static emgss_real est_buf[FW_MODEL_BUF_LEN];

static void hex8(char *p, uint32_t v)
{
    for (int i = 7; i >= 0; i--, v >>= 4) p[i] = "0123456789abcdef"[v & 15u];
}

static char *put_u(char *p, unsigned long v)
{
    char t[24];
    int n = 0;
    do { t[n++] = (char)('0' + v % 10u); v /= 10u; } while (v);
    while (n) *p++ = t[--n];
    return p;
}

static char *put_hex(char *p, uint32_t v)
{
    *p++ = ' ';
    hex8(p, v);
    return p + 8;
}

static uint32_t float_bits(emgss_real x)
{
    uint32_t b;
    float f = (float)x;
    memcpy(&b, &f, sizeof b);
    return b;
}

/* "<pass> <frame> <flags> <ch_in_use> <angle_rad...> <vel_rad_s...>" (hex: the flag words,
 * then the floats' bits) into line (>= 40 + 18 joints bytes), NUL-terminated. */
static void frame_line(char *line, char pass, const emgss_est_out *o)
{
    char *p = line;
    *p++ = pass; *p++ = ' ';
    p = put_u(p, (unsigned long)o->frame);
    p = put_hex(p, o->flags);
    p = put_hex(p, o->ch_in_use);
    for (unsigned j = 0; j < FW_MODEL_N_JOINTS; j++) p = put_hex(p, float_bits(o->angle_rad[j]));
    for (unsigned j = 0; j < FW_MODEL_N_JOINTS; j++) p = put_hex(p, float_bits(o->vel_rad_s[j]));
    *p++ = '\n';
    *p = '\0';
}

/* The second pass ('G' lines): the model with channel health on (flat_rms 0.002 mV, sat_abs
 * 1 mV: the trial's larger channels reach it) over the trial with faults injected: NaN on
 * channel 0 in frames 100-104, channel 1 at 0 (flat) in frames 200-259, +Inf on channel 3
 * once in frame 300. The fault paths run on both sides and must agree. */
static emgss_est_cfg fault_cfg;
static emgss_real frame_in[FW_MODEL_FRAME_LEN * FW_TRIAL_CH];

static int fault_init(void)
{
    fault_cfg = fw_model;
    fault_cfg.flat_rms = EMGSS_R(0.002);
    fault_cfg.sat_abs = EMGSS_R(1.0);
    /* changed at run time: the export's seal no longer holds (init would refuse it). Checked
     * in full here, then sealed again (docs/firmware.md, "The configuration check on firmware") */
    fault_cfg.seal = 0;
    if (emgss_est_cfg_check(&fault_cfg, NULL) != EMGSS_OK) return -1;
    fault_cfg.seal = emgss_est_cfg_fingerprint(&fault_cfg, EMGSS_REAL_IS_FLOAT);
    return emgss_est_init(&est, &fault_cfg, est_buf, FW_MODEL_BUF_LEN) == EMGSS_OK ? 0 : -1;
}

static const emgss_real *fault_frame(size_t f)
{
    memcpy(frame_in, fw_trial + f * FW_MODEL_FRAME_LEN * FW_TRIAL_CH, sizeof frame_in);
    for (size_t i = 0; i < FW_MODEL_FRAME_LEN; i++) {
        emgss_real *row = frame_in + i * FW_TRIAL_CH;
        if (f >= 100 && f < 105) row[0] = (emgss_real)NAN;
        if (f >= 200 && f < 260 && FW_TRIAL_CH > 1) row[1] = EMGSS_R(0.0);
        if (f == 300 && i == 3 && FW_TRIAL_CH > 3) row[3] = (emgss_real)INFINITY;
    }
    return frame_in;
}

#define N_FRAMES (FW_TRIAL_ROWS / FW_MODEL_FRAME_LEN)

#ifdef FW_TARGET
#include "semihost.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

/* Ticks of the 24-bit down-counter between two reads. */
static uint32_t ticks(uint32_t from, uint32_t to) { return (from - to) & 0xFFFFFFu; }

/* A loop of exactly 2 n + 3 instructions between the two counter reads (subs, bne per pass):
 * the ticks per instruction of this QEMU (-icount), measured rather than assumed. */
static uint32_t calib_ticks(uint32_t n)
{
    uint32_t t0, t1;
    __asm__ volatile("ldr %0, [%2]\n"
                     "1: subs %1, %1, #1\n"
                     "bne 1b\n"
                     "ldr %1, [%2]\n"
                     : "=&r"(t0), "+r"(n), "=&r"(t1)
                     : "2"(&SYST_CVR)
                     : "cc", "memory");
    t1 = n;
    return ticks(t0, t1);
}

int main(void)
{
    char line[160], *p;
    unsigned long frames = 0, sum = 0, mx = 0;
    emgss_est_out out[2];
    size_t base, init_stack, run_stack;
    base = stack_refill();
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0u;
    SYST_CSR = 5u; /* enable, processor clock, no interrupt */
    if (emgss_est_init(&est, &fw_model, est_buf, FW_MODEL_BUF_LEN) != EMGSS_OK) {
        semi_puts("init refused the model\n");
        return 2;
    }
    init_stack = stack_used_bytes() - base;
    (void)stack_refill();
    for (size_t r = 0; r + FW_MODEL_FRAME_LEN <= FW_TRIAL_ROWS; r += FW_MODEL_FRAME_LEN) {
        uint32_t t0 = SYST_CVR;
        size_t n = emgss_est_process(&est, fw_trial + r * FW_TRIAL_CH, FW_MODEL_FRAME_LEN, out, 2);
        uint32_t dt = ticks(t0, SYST_CVR);
        for (size_t k = 0; k < n; k++) {
            frame_line(line, 'F', &out[k]);
            semi_puts(line);
        }
        frames += n;
        sum += dt;
        if (dt > mx) mx = dt;
    }
    run_stack = stack_used_bytes() - base;
    if (fault_init() != 0) {
        semi_puts("init refused the model with channel health on\n");
        return 2;
    }
    for (size_t fr = 0; fr < N_FRAMES; fr++) {
        size_t n = emgss_est_process(&est, fault_frame(fr), FW_MODEL_FRAME_LEN, out, 2);
        for (size_t k = 0; k < n; k++) {
            frame_line(line, 'G', &out[k]);
            semi_puts(line);
        }
    }
    p = line;
    *p++ = 'T'; *p++ = ' ';
    p = put_u(p, frames); *p++ = ' ';
    p = put_u(p, sum); *p++ = ' ';
    p = put_u(p, mx); *p++ = ' ';
    p = put_u(p, calib_ticks(100000u)); *p++ = ' ';
    p = put_u(p, 2u * 100000u + 3u); *p++ = '\n'; *p = '\0';
    semi_puts(line);
    p = line;
    *p++ = 'S'; *p++ = ' ';
    p = put_u(p, (unsigned long)init_stack); *p++ = ' ';
    p = put_u(p, (unsigned long)run_stack); *p++ = '\n'; *p = '\0';
    semi_puts(line);
    return 0;
}

#else /* host */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static float bits_float(uint32_t b)
{
    float f;
    memcpy(&f, &b, sizeof f);
    return f;
}

/* 1 when the target's line t differs from the host's h beyond tol (angles, rad; velocities
 * 10 tol, rad/s) or in the flags or channels in use; updates the largest differences. */
static int compare_line(const char *h, const char *t, double tol, double *worst, double *worst_vel)
{
    enum { NV = 3 + 2 * FW_MODEL_N_JOINTS };
    unsigned long vh[NV], vt[NV];
    const char *ph = h + 2, *pt = t + 2;
    int bad = 0;
    for (int i = 0; i < NV; i++) {
        char *e;
        vh[i] = strtoul(ph, &e, i ? 16 : 10);
        ph = e;
        vt[i] = strtoul(pt, &e, i ? 16 : 10);
        if (e == pt) return 1; /* truncated line */
        pt = e;
    }
    if (vh[0] != vt[0] || vh[1] != vt[1] || vh[2] != vt[2]) return 1;
    for (int i = 3; i < NV; i++) {
        int is_vel = i >= 3 + (int)FW_MODEL_N_JOINTS;
        double d = fabs((double)bits_float((uint32_t)vh[i]) - (double)bits_float((uint32_t)vt[i]));
        double *w = is_vel ? worst_vel : worst;
        if (!(d <= (is_vel ? 10.0 * tol : tol))) bad = 1; /* NaN too */
        if (!(d <= *w)) *w = d;
    }
    return bad;
}

/* Without arguments: prints the frames of both passes; with --clean, of the first only. With the target's output file and a
 * tolerance in rad: compares every frame's angles, prints the largest difference, fails beyond the tolerance
 * or when the frame counts differ. */
int main(int argc, char **argv)
{
    FILE *f = NULL;
    char line[160], tl[256];
    unsigned long frames = 0, same = 0;
    double tol = argc > 2 ? strtod(argv[2], NULL) : 0.0, worst = 0.0, worst_vel = 0.0;
    emgss_est_out out[2];
    int bad = 0, passes = 2;
    if (argc > 1 && !strcmp(argv[1], "--clean")) passes = 1; /* the first pass only (callgrind) */
    else if (argc > 1 && !(f = fopen(argv[1], "r"))) { perror(argv[1]); return 2; }
    if (emgss_est_init(&est, &fw_model, est_buf, FW_MODEL_BUF_LEN) != EMGSS_OK) {
        fputs("init refused the model\n", stderr);
        return 2;
    }
    for (int pass = 0; pass < passes; pass++) {
        char want = pass ? 'G' : 'F';
        if (pass && fault_init() != 0) { fputs("init refused the model with channel health on\n", stderr); return 2; }
        for (size_t fr = 0; fr < N_FRAMES; fr++) {
            const emgss_real *in = pass ? fault_frame(fr) : fw_trial + fr * FW_MODEL_FRAME_LEN * FW_TRIAL_CH;
            size_t n = emgss_est_process(&est, in, FW_MODEL_FRAME_LEN, out, 2);
            for (size_t k = 0; k < n; k++, frames++) {
                frame_line(line, want, &out[k]);
                if (!f) { fputs(line, stdout); continue; }
                do {
                    if (!fgets(tl, sizeof tl, f)) { fprintf(stderr, "target output ends at %c frame %lu\n", want, frames); return 1; }
                } while (tl[0] != want);
                if (!strcmp(tl, line)) { same++; continue; }
                if (compare_line(line, tl, tol, &worst, &worst_vel)) {
                    if (!bad) fprintf(stderr, "first difference beyond the tolerance:\n host   %s target %s", line, tl);
                    bad = 1;
                }
            }
        }
    }
    if (!f) return 0;
    while (fgets(tl, sizeof tl, f))
        if (tl[0] == 'F' || tl[0] == 'G') { fputs("target output has extra frames\n", stderr); bad = 1; }
    fclose(f);
    printf("compare: %lu frames, %lu bit-identical, max |angle difference| %.3g rad (tolerance %.3g rad), "
           "max |velocity difference| %.3g rad/s (tolerance %.3g rad/s), flags and channels in use equal: %s\n",
           frames, same, worst, tol, worst_vel, 10.0 * tol, bad ? "FAIL" : "OK");
    return bad || frames == 0;
}
#endif
