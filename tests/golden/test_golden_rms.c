/* SPDX-License-Identifier: MIT */
/* test_golden_rms.c: every rms_* and extra_rms_* reference case (N-1 RMS per frame, eq. 15). */
#include <float.h>
#include <stdlib.h>
#include <string.h>
#include "emgss/rms.h"
#include "ref.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

/* Tolerance: the manifest's 1e-13 relative per value in double. In float the input itself is
 * rounded to float (relative eps/2 per sample, at most eps/2 on the RMS), the recursive sum
 * of N squares adds up to about N/2 eps relative, the division and sqrt about eps: the bound
 * is (N/2 + 2) eps_f, and we allow twice that, (N + 4) eps_f (2.9e-6 for N = 20). */
static double tol_rel(size_t N)
{
    (void)N;
    return XT_TOL(1e-13, (double)(N + 4) * (double)FLT_EPSILON);
}

static double worst_seen = 0.0;

static void one_case(const char *name)
{
    xt_ref r, in;
    XT_REQUIRE(xt_ref_load(&r, name) == 0);
    const char *fam = xt_ref_get(&r, "family");
    if (!fam || strcmp(fam, "rms") != 0) { xt_ref_free(&r); return; }  /* an input file */
    XT_CHECK(strcmp(xt_ref_get(&r, "tol"), "1e-13 rel") == 0);
    const size_t N = (size_t)xt_ref_num(&r, "frame");
    XT_REQUIRE(N >= 2);
    XT_REQUIRE(xt_ref_load(&in, xt_ref_get(&r, "input")) == 0);
    const size_t n = in.rows, n_ch = in.cols;
    XT_REQUIRE(r.cols == 1 + n_ch);
    XT_REQUIRE(r.rows == n / N);  /* trailing partial frame dropped */

    emgss_real *x = malloc(n * n_ch * sizeof *x);
    emgss_real *out = malloc((r.rows + 1) * n_ch * sizeof *out);
    emgss_real *frame = malloc(N * sizeof *frame);
    emgss_real *st = malloc(n_ch * sizeof *st);
    XT_REQUIRE(x && out && frame && st);
    for (size_t i = 0; i < n * n_ch; i++) x[i] = (emgss_real)in.data[i];

    emgss_rms_cfg cfg;
    emgss_rms_cfg_default(&cfg);
    cfg.n_ch = (uint16_t)n_ch;
    cfg.frame_len = N;
    emgss_rms_win w;
    XT_REQUIRE(emgss_rms_init(&w, &cfg, st, n_ch) == EMGSS_OK);
    const size_t rows = emgss_rms_process(&w, x, n, out, r.rows + 1);
    XT_EQ_INT(rows, r.rows);

    const double tol = tol_rel(N);
    double worst = 0.0;
    int pure_same = 1;
    for (size_t k = 0; k < r.rows && k < rows; k++) {
        XT_CHECK(xt_ref_at(&r, k, 0) == (double)k);
        for (size_t c = 0; c < n_ch; c++) {
            const double ref = xt_ref_at(&r, k, 1 + c), got = (double)out[k * n_ch + c];
            const double e = fabs(got - ref) / fabs(ref);
            if (!(e <= worst)) worst = e;
            /* the pure function over the same frame gives the same bits */
            for (size_t i = 0; i < N; i++) frame[i] = x[(k * N + i) * n_ch + c];
            if (emgss_rms(frame, N) != out[k * n_ch + c]) pure_same = 0;
        }
    }
    XT_CHECK_MSG(worst <= tol, "%s: max rel err %.3g > %.3g", name, worst, tol);
    XT_CHECK_MSG(pure_same, "%s: emgss_rms() differs from the streaming rows", name);
    printf("%-36s N=%-3zu n_ch=%zu rows=%zu  max rel err %.3g (tol %.3g)\n", name, N, n_ch, rows,
           worst, tol);
    if (worst > worst_seen) worst_seen = worst;
    free(x); free(out); free(frame); free(st);
    xt_ref_free(&in);
    xt_ref_free(&r);
}

int main(void)
{
    char **names;
    size_t n_cases = 0;
    const char *prefixes[] = {"rms_", "extra_rms_"};
    for (size_t p = 0; p < 2; p++) {
        const size_t m = xt_ref_list(prefixes[p], ".txt", &names);
        if (p == 0) XT_CHECK(m >= 1);  /* the public rms_frame20.txt at least */
        for (size_t i = 0; i < m; i++) { one_case(names[i]); n_cases++; }
        xt_ref_list_free(names, m);
    }
    printf("%zu files, worst relative error %.3g\n", n_cases, worst_seen);
    return XT_DONE();
}
