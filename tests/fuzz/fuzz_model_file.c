/* SPDX-License-Identifier: MIT */
/* fuzz_model_file.c: arbitrary bytes as a model file through emgss_model_parse; an accepted
 * file must pass emgss_model_check, be canonical, round-trip through emgss_model_write
 * bit-exactly, and give an estimator that is refused by init or runs with finite output.
 * `fuzz_model_file --write-seeds DIR` writes the seed corpus (default and calibrated models). */
#define FZ_GEN_HEADER "emgss-model 1\n"
#define FZ_EXTRA_MAIN 1
#include "emgss/model_file.h"
#include "fuzz_common.h"
#include "fuzz_est.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static emgss_est_cfg cfg, canon, back;
    emgss_io_err e;
    memset(&cfg, 0x5A, sizeof cfg);
    emgss_status st = emgss_model_parse((const char *)data, size, "fuzz.model", &cfg, &e);
    if (st != EMGSS_OK) {
        FZ_CHECK(st == EMGSS_EPARSE);
        FZ_CHECK(e.message[0] != '\0');
        /* untouched on failure */
        const unsigned char *p = (const unsigned char *)&cfg;
        for (size_t i = 0; i < sizeof cfg; i++) FZ_CHECK(p[i] == 0x5A);
        return 0;
    }
    FZ_CHECK(emgss_model_check(&cfg, &e) == EMGSS_OK);
    FZ_CHECK(emgss_model_canonical(&canon, &cfg) == EMGSS_OK);
    FZ_CHECK(memcmp(&canon, &cfg, sizeof cfg) == 0);
    /* write and read back: the same bits */
    char path[512];
    snprintf(path, sizeof path, "%s/emgss-fuzz-%ld-rt.model", fz_tmpdir(), (long)getpid());
    FZ_CHECK(emgss_model_write(path, &cfg, "fuzz\nround trip", &e) == EMGSS_OK);
    memset(&back, 0, sizeof back);
    FZ_CHECK(emgss_model_read(path, &back, &e) == EMGSS_OK);
    FZ_CHECK(memcmp(&back, &cfg, sizeof cfg) == 0);
    unlink(path);
    /* the estimator either refuses it or runs it with finite output */
    fz_bytes b = {data, size};
    (void)fz_run_est(&cfg, &b, 4, 2.0);
    return 0;
}

#ifndef EMGSS_LIBFUZZER
#include "simdata.h"

static void write_seed(const char *dir, const char *name, const emgss_est_cfg *c, const char *prov)
{
    char p[4096];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    emgss_io_err e;
    if (emgss_model_write(p, c, prov, &e) != EMGSS_OK) {
        fprintf(stderr, "%s: %s\n", p, e.message);
        exit(1);
    }
}

static int fz_extra_main(int argc, char **argv)
{
    if (argc != 3 || strcmp(argv[1], "--write-seeds") != 0) {
        fprintf(stderr, "usage: %s [--generated] [FILE|DIR]... | --write-seeds DIR\n", argv[0]);
        return 2;
    }
    static emgss_est_cfg c;
    emgss_est_cfg_default(&c, 4, 1, 2000.0);
    write_seed(argv[2], "default_4ch_1j.model", &c, "emgss_est_cfg_default(4, 1, 2000)");
    emgss_est_cfg_default(&c, 8, 2, 1000.0);
    c.notch_hz = 50.0;
    c.irl_enabled = 1;
    c.ridge.n_lags = 1;
    c.ridge.lag_step = 1;
    c.ridge.var_rad2[0] = c.ridge.var_rad2[1] = EMGSS_R(0.01);
    write_seed(argv[2], "default_8ch_2j_notch_irl.model", &c, "default 8 ch, 2 joints, notch, irl");
    emgss_est_cfg_default(&c, 3, 1, 500.0);
    c.input = EMGSS_EST_ENVELOPE;
    c.n_feat = 1;
    for (unsigned ch = 0; ch < 3; ch++) c.channels[ch].n_feat = 1;
    write_seed(argv[2], "envelope_3ch.model", &c, "envelope input");
    xt_session s;
    if (xt_session_make(&s, EMGSS_SIM_KNEE, 0.0, 1, 12.0) != 0) return 1;
    if (xt_calibrate(&s, 1, EMGSS_CALIB_EMGSS, &c, NULL) != EMGSS_OK) return 1;
    write_seed(argv[2], "calibrated_knee_emgss.model", &c, "xt_calibrate knee seed 1, EMGSS");
    if (xt_calibrate(&s, 1, EMGSS_CALIB_PAPER, &c, NULL) != EMGSS_OK) return 1;
    write_seed(argv[2], "calibrated_knee_paper.model", &c, "xt_calibrate knee seed 1, PAPER");
    xt_session_free(&s);
    return 0;
}
#endif
