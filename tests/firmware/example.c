/* Firmware-style use of the streaming estimator: 8 channels at 2 kHz, static memory only. */
#include <math.h>
#include <stdio.h>
#include "emgss/estimator.h"

#define N_CH 8u
#define BLOCK_FRAMES 20u                    /* one DMA half-buffer: 10 ms at 2 kHz */
#define EST_BUF_LEN 1024u                   /* >= emgss_est_buf_len(&cfg) (544 here) */
#define EST_MAX_ROWS (BLOCK_FRAMES / 20u + 1u)

static emgss_est_cfg cfg;   /* or a static const from `emgss export-c` (borrowed: must outlive est) */
static emgss_est est;
static emgss_real est_buf[EST_BUF_LEN];

static int est_setup(void)
{
    emgss_est_cfg_default(&cfg, N_CH, 2, 2000.0);   /* placeholder model: calibrate first */
    cfg.notch_hz = 50.0;
    cfg.flat_rms = EMGSS_R(0.002);                  /* mV: below this the electrode is off */
    cfg.sat_abs = EMGSS_R(2.4);                     /* mV: the ADC's rail */
    if (emgss_est_buf_len(&cfg) == 0 || emgss_est_buf_len(&cfg) > EST_BUF_LEN) return -1;
    return emgss_est_init(&est, &cfg, est_buf, EST_BUF_LEN) == EMGSS_OK ? 0 : -1;
}

/* DMA callback: n frames of N_CH interleaved raw samples (mV). Returns the last angle. */
static emgss_real est_on_block(const emgss_real *emg, size_t n)
{
    emgss_est_out out[EST_MAX_ROWS];
    size_t rows = emgss_est_process(&est, emg, n, out, EST_MAX_ROWS);
    emgss_real angle = EMGSS_R(0.0);
    for (size_t r = 0; r < rows; r++) angle = out[r].angle_rad[0];   /* rad, flexion positive */
    return angle;
}

int main(void)
{
    static emgss_real block[BLOCK_FRAMES * N_CH];
    if (est_setup() != 0) return 1;
    emgss_real angle = EMGSS_R(0.0);
    for (unsigned b = 0; b < 100; b++) {             /* 1 s of a synthetic 80 Hz tone */
        for (unsigned i = 0; i < BLOCK_FRAMES * N_CH; i++) {
            unsigned t = b * BLOCK_FRAMES + i / N_CH;
            block[i] = EMGSS_R(0.1) * (emgss_real)sin(2.0 * 3.14159265358979 * 80.0 * t / 2000.0);
        }
        angle = est_on_block(block, BLOCK_FRAMES);
    }
    printf("after 100 frames: angle %.4f rad\n", (double)angle);
    return isfinite((double)angle) ? 0 : 1;
}
