/* SPDX-License-Identifier: MIT */
/* test_golden_activation.c: every act_* and extra_act_* reference case (Lloyd & Besier
 * recursion u and eq. 1 nonlinearity a), through rectification and normalisation. */
#include <float.h>
#include <stdlib.h>
#include <string.h>
#include "emgss/activation.h"
#include "ref.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

#define N_CH 3
#define MAX_A 16

/* Parse "g1=.. g2=.. d=.." (Python repr, so exact) from the params header. */
static double param(const char *s, const char *key)
{
    const char *p = strstr(s, key);
    XT_REQUIRE(p != NULL);
    return strtod(p + strlen(key), NULL);
}

static double worst_u_seen = 0.0, worst_a_seen = 0.0;

static void one_case(const char *name)
{
    xt_ref r, in;
    XT_REQUIRE(xt_ref_load(&r, name) == 0);
    const char *fam = xt_ref_get(&r, "family");
    if (!fam || strcmp(fam, "activation") != 0) { xt_ref_free(&r); return; }
    XT_CHECK(strcmp(xt_ref_get(&r, "tol"), "1e-12 nwcol (u), 1e-9 nwcol (a columns)") == 0);
    const char *params = xt_ref_get(&r, "params");
    XT_REQUIRE(params != NULL);
    const double g1 = param(params, "g1="), g2 = param(params, "g2=");
    const uint32_t d = (uint32_t)param(params, " d=");
    /* the A values, exactly, from "... for A in [-0.01, -1.0, ...]" */
    const char *fa = strstr(xt_ref_get(&r, "formula_a"), "for A in ");
    XT_REQUIRE(fa != NULL);
    const char *close = strchr(fa, ']');
    XT_REQUIRE(close != NULL && (size_t)(close - fa) < 1000);
    char list[1024];
    memcpy(list, fa + 9, (size_t)(close - fa) - 8);
    list[(size_t)(close - fa) - 8] = '\0';
    double As[MAX_A];
    const size_t n_a = xt_parse_list(list, As, MAX_A);
    XT_REQUIRE(n_a >= 1 && r.cols == 2 + n_a);

    XT_REQUIRE(xt_ref_load(&in, xt_ref_get(&r, "input")) == 0);
    const size_t n = in.rows;
    XT_REQUIRE(in.cols == 1 && r.rows == n);

    /* Three channels that must all give the reference: e itself with no reference (NULL is
     * tried on a separate run below), -2e with reference 2, 0.5e with reference 0.5; powers
     * of two make |x|/ref == e exactly, so rectification and normalisation are exercised
     * without changing a bit. */
    static const emgss_real refs[N_CH] = {EMGSS_R(1), EMGSS_R(2), EMGSS_R(0.5)};
    static const double mul[N_CH] = {1.0, -2.0, 0.5};
    emgss_real *x = malloc(n * N_CH * sizeof *x), *a = malloc(n * N_CH * sizeof *a);
    emgss_real *u = malloc(n * N_CH * sizeof *u);
    const size_t slen = EMGSS_ACT_STATE_LEN(N_CH, d);
    emgss_real *st = malloc(slen * sizeof *st);
    double *cu = malloc(n * sizeof *cu), *ca = malloc(n * sizeof *ca), *rc = malloc(n * sizeof *rc);
    XT_REQUIRE(x && a && u && st && cu && ca && rc);
    for (size_t k = 0; k < n; k++)
        for (size_t c = 0; c < N_CH; c++)
            x[k * N_CH + c] = (emgss_real)(mul[c] * (double)(emgss_real)in.data[k]);

    /* Float tolerances. u: the recursion's rounding (a few eps_f per step on terms of size
     * up to (1 + |beta1| + |beta2|) max|u|) is amplified by the filter's gain from an
     * additive error to the output, at most sum|h| <= 1/((1-|g1|)(1-|g2|)); we allow
     * 4 eps_f times that product, floored at 1e-5 (the 2.6e-6 measured on the public cases
     * sits well inside). a: |da/du| <= |A|/(1 - e^A) <= 3.2 on [0, 1], plus the rounding of
     * expm1f and the division: 4 tol_u + 1e-6. */
    const double gain = (1.0 + fabs(g1 + g2) + fabs(g1 * g2)) / ((1.0 - fabs(g1)) * (1.0 - fabs(g2)));
    (void)gain;
    double tol_u = XT_TOL(1e-12, 4.0 * (double)FLT_EPSILON * gain);
    if (XT_IS_FLOAT && tol_u < 1e-5) tol_u = 1e-5;
    const double tol_a = XT_TOL(1e-9, 4.0 * tol_u + 1e-6);

    double worst_u = 0.0, worst_a = 0.0;
    xt_ref_col(&r, 1, rc);
    for (size_t j = 0; j < n_a; j++) {
        emgss_act_cfg cfg;
        emgss_act_cfg_default(&cfg);
        cfg.n_ch = N_CH;
        cfg.ref = refs;
        cfg.g1 = g1;
        cfg.g2 = g2;
        cfg.delay_samples = d;
        cfg.shape = As[j];
        emgss_act obj;
        XT_REQUIRE(emgss_act_init(&obj, &cfg, st, slen) == EMGSS_OK);
        emgss_act_process(&obj, x, a, u, n);
        int same = 1;
        for (size_t k = 0; k < n; k++)
            for (size_t c = 1; c < N_CH; c++)
                if (u[k * N_CH + c] != u[k * N_CH] || a[k * N_CH + c] != a[k * N_CH]) same = 0;
        XT_CHECK_MSG(same, "%s: channels differ", name);
        for (size_t k = 0; k < n; k++) { cu[k] = (double)u[k * N_CH]; ca[k] = (double)a[k * N_CH]; }
        const double eu = xt_nw_err(cu, rc, n, 1, 1);
        if (eu > worst_u) worst_u = eu;
        double *ra = malloc(n * sizeof *ra);
        XT_REQUIRE(ra);
        xt_ref_col(&r, 2 + j, ra);
        const double ea = xt_nw_err(ca, ra, n, 1, 1);
        if (ea > worst_a) worst_a = ea;
        XT_CHECK_MSG(ea <= tol_a, "%s A=%g: a nw err %.3g > %.3g", name, As[j], ea, tol_a);
        /* a(k) == emgss_act_nonlin(u(k), A), bit for bit */
        int pure = 1;
        for (size_t k = 0; k < n; k++)
            if (emgss_act_nonlin(u[k * N_CH], obj.shape) != a[k * N_CH]) pure = 0;
        XT_CHECK_MSG(pure, "%s A=%g: object differs from emgss_act_nonlin", name, As[j]);
        free(ra);
    }
    XT_CHECK_MSG(worst_u <= tol_u, "%s: u nw err %.3g > %.3g", name, worst_u, tol_u);

    /* ref == NULL (unit references) on the first channel's signal alone gives the same u. */
    {
        emgss_act_cfg cfg;
        emgss_act_cfg_default(&cfg);
        cfg.g1 = g1; cfg.g2 = g2; cfg.delay_samples = d; cfg.shape = As[0];
        emgss_act obj;
        XT_REQUIRE(emgss_act_init(&obj, &cfg, st, slen) == EMGSS_OK);
        emgss_real *x1 = malloc(n * sizeof *x1), *a1 = malloc(n * sizeof *a1), *u1 = malloc(n * sizeof *u1);
        XT_REQUIRE(x1 && a1 && u1);
        for (size_t k = 0; k < n; k++) x1[k] = (emgss_real)in.data[k];
        emgss_act_process(&obj, x1, a1, u1, n);
        int same = 1;
        for (size_t k = 0; k < n; k++) if (u1[k] != (emgss_real)cu[k]) same = 0;
        XT_CHECK_MSG(same, "%s: ref = NULL differs", name);
        free(x1); free(a1); free(u1);
    }
    printf("%-34s g=(%g,%g) d=%-3u n_A=%zu  u nw %.3g (tol %.3g)  a nw %.3g (tol %.3g)\n", name, g1,
           g2, (unsigned)d, n_a, worst_u, tol_u, worst_a, tol_a);
    if (worst_u > worst_u_seen) worst_u_seen = worst_u;
    if (worst_a > worst_a_seen) worst_a_seen = worst_a;
    free(x); free(a); free(u); free(st); free(cu); free(ca); free(rc);
    xt_ref_free(&in);
    xt_ref_free(&r);
}

int main(void)
{
    char **names;
    const char *prefixes[] = {"act_", "extra_act_"};
    for (size_t p = 0; p < 2; p++) {
        const size_t m = xt_ref_list(prefixes[p], ".txt", &names);
        if (p == 0) XT_CHECK(m >= 4);  /* the four public cases at least */
        for (size_t i = 0; i < m; i++) one_case(names[i]);
        xt_ref_list_free(names, m);
    }
    printf("worst u nw %.3g, worst a nw %.3g\n", worst_u_seen, worst_a_seen);
    return XT_DONE();
}
