#include <math.h>
#include <stdio.h>
#include "emgss/emgss.h"

/* 4 EMG channels at 2 kHz, one joint. In firmware the configuration comes from
 * `emgss export-c MODEL -o config.h` (a const in flash); here it is the default. */
static emgss_est_cfg cfg;
static emgss_real buf[4096];   /* >= emgss_est_buf_len(&cfg) */
static emgss_est est;

int main(void)
{
    emgss_est_cfg_default(&cfg, 4, 1, 2000.0);
    if (emgss_est_init(&est, &cfg, buf, EMGSS_ARRAY_LEN(buf)) != EMGSS_OK) return 1;
    emgss_real raw[20 * 4] = {0};  /* 10 ms of raw EMG, interleaved: the DMA buffer */
    emgss_est_out out[1];
    for (int tick = 0; tick < 100; tick++) {
        if (emgss_est_process(&est, raw, 20, out, 1) == 1 && tick % 50 == 49)
            printf("frame %llu: angle %.3f rad, sd %.3f rad, channels in use 0x%x\n",
                   (unsigned long long)out[0].frame, (double)out[0].angle_rad[0],
                   sqrt((double)out[0].angle_var[0]), (unsigned)out[0].ch_in_use);
    }
    return 0;
}
