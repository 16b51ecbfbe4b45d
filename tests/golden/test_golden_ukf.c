/* SPDX-License-Identifier: MIT */
/* test_golden_ukf.c: the UKF against every ukf_* (filterpy) and extra_ukf_* reference case. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "emgss/ukf.h"
#include "internal/math.h"
#include "ref.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

/*
 * The models are written from the `model` and `params` headers of each case (parsed, never
 * hard-coded, so held-out cases with other parameters run unchanged):
 *   joint1: x = [thdd, thd, th], u = [a]
 *     thdd' = (s0 + s1 th + s2 th^2) a + s3 exp(s4 th) - s5 sin th; thd' = thd + thdd T;
 *     th' = th + thd T (right-hand sides use the previous x)
 *     h = [P(c1; thd, th), P(c2; thd, th)], P(c; v, q) = c0 + c1 v + c2 q + c3 v^2 + c4 q^2 + c5 v q
 *   joint2: x = [thdd1, thd1, th1, thdd2, thd2, th2], u = [a1, a2, as], tau_s = as (m0 + m1 th1 + m2 th2)
 *     joint 1 as above plus w1 tau_s, joint 2 with r instead of s plus w2 tau_s;
 *     h = [P(c1; thd1, th1), P(c2; thd1, th1), P(d1; thd2, th2) + e1 th1, P(d2; thd2, th2) + e2 th1 th2]
 *
 * Float build: the filter runs in float against the float64 filterpy reference. alpha < 0.3
 * cases are only reported, not checked: with alpha = 1e-3, Wm0 = -999999 and the weighted sums
 * cancel ~6 decimal digits, which is all float has (docs/ukf.md). For alpha >= 0.3 the float
 * tolerances below leave ~8x margin over the measured worst case (alpha 0.3: 1.3e-4 steps;
 * alpha 0.5: 2.8e-5 steps, 2.4e-5 step-1 K; see docs/ukf.md).
 */
#define F32_TOL_STEPS   1e-3     /* nwstep, x and P, 100-200 steps of a nonlinear model */
#define F32_TOL_STEP1   2.5e-4  /* nwgroup, step-1 internals */
#define F32_TOL_WEIGHTS 1e-6   /* nwcol, weights (rounded once to float) */
#define F32_MIN_ALPHA   0.3

typedef struct model {
    int kind; /* 1 = joint1, 2 = joint2 */
    emgss_real T;
    emgss_real s[6], c1[6], c2[6], r[6], d1[6], d2[6], mm[3], w[2], e[2];
} model;

static emgss_real poly2(const emgss_real *c, emgss_real v, emgss_real q)
{
    return c[0] + c[1] * v + c[2] * q + c[3] * v * v + c[4] * q * q + c[5] * v * q;
}

static emgss_real accel(const emgss_real *s, emgss_real th, emgss_real a)
{
    return (s[0] + s[1] * th + s[2] * th * th) * a + s[3] * emgss_exp(s[4] * th) - s[5] * emgss_sin(th);
}

static emgss_status f_model(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt_s,
                            emgss_real *xn)
{
    const model *md = user;
    (void)dt_s; /* the reference model uses its own T (filterpy's dt is not passed to f) */
    const emgss_real T = md->T;
    if (md->kind == 1) {
        xn[0] = accel(md->s, x[2], u[0]);
        xn[1] = x[1] + x[0] * T;
        xn[2] = x[2] + x[1] * T;
    } else {
        const emgss_real tau = u[2] * (md->mm[0] + md->mm[1] * x[2] + md->mm[2] * x[5]);
        xn[0] = accel(md->s, x[2], u[0]) + md->w[0] * tau;
        xn[1] = x[1] + x[0] * T;
        xn[2] = x[2] + x[1] * T;
        xn[3] = accel(md->r, x[5], u[1]) + md->w[1] * tau;
        xn[4] = x[4] + x[3] * T;
        xn[5] = x[5] + x[4] * T;
    }
    return EMGSS_OK;
}

static emgss_status h_model(void *user, const emgss_real *x, emgss_real *z)
{
    const model *md = user;
    z[0] = poly2(md->c1, x[1], x[2]);
    z[1] = poly2(md->c2, x[1], x[2]);
    if (md->kind == 2) {
        z[2] = poly2(md->d1, x[4], x[5]) + md->e[0] * x[2];
        z[3] = poly2(md->d2, x[4], x[5]) + md->e[1] * x[2] * x[5];
    }
    return EMGSS_OK;
}

/* "T=0.01; s=[...]; c1=[...]" -> the list after "key=" (exact key match). */
static size_t param(const char *params, const char *key, emgss_real *out, size_t cap)
{
    const char *p = params;
    size_t kl = strlen(key);
    while (p && *p) {
        while (*p == ' ' || *p == ';') p++;
        if (strncmp(p, key, kl) == 0 && p[kl] == '=') {
            const char *end = strchr(p, ';');
            size_t len = end ? (size_t)(end - p) : strlen(p);
            char buf[512];
            if (len - kl - 1 >= sizeof buf) return 0;
            memcpy(buf, p + kl + 1, len - kl - 1);
            buf[len - kl - 1] = '\0';
            double tmp[64];
            size_t cnt = xt_parse_list(buf, tmp, cap < 64 ? cap : 64);
            for (size_t i = 0; i < cnt; i++) out[i] = (emgss_real)tmp[i];
            return cnt;
        }
        p = strchr(p, ';');
    }
    return 0;
}

static int load_model(const xt_ref *r, model *md)
{
    const char *mod = xt_ref_get(r, "model"), *par = xt_ref_get(r, "params");
    if (!mod || !par) return -1;
    memset(md, 0, sizeof *md);
    if (strncmp(mod, "x=[thdd,thd,th]", 15) == 0) md->kind = 1;
    else if (strncmp(mod, "x=[thdd1,thd1,th1,thdd2,thd2,th2]", 33) == 0) md->kind = 2;
    else return -1;
    int ok = param(par, "T", &md->T, 1) == 1 && param(par, "s", md->s, 6) == 6 &&
             param(par, "c1", md->c1, 6) == 6 && param(par, "c2", md->c2, 6) == 6;
    if (md->kind == 2)
        ok = ok && param(par, "r", md->r, 6) == 6 && param(par, "d1", md->d1, 6) == 6 &&
             param(par, "d2", md->d2, 6) == 6 && param(par, "m", md->mm, 3) == 3 &&
             param(par, "w", md->w, 2) == 2 && param(par, "e", md->e, 2) == 2;
    return ok ? 0 : -1;
}

/* "[a, b]" -> n values; "diag[a, b]" -> n x n diagonal; otherwise n*n row-major values. */
static int load_vec(const xt_ref *r, const char *key, emgss_real *out, size_t n)
{
    const char *v = xt_ref_get(r, key);
    double tmp[EMGSS_UKF_MAX_M * EMGSS_UKF_MAX_M];
    if (!v) return -1;
    size_t cnt = xt_parse_list(v, tmp, EMGSS_ARRAY_LEN(tmp));
    if (cnt != n) return -1;
    for (size_t i = 0; i < n; i++) out[i] = (emgss_real)tmp[i];
    return 0;
}

static int load_mat(const xt_ref *r, const char *key, emgss_real *out, size_t n)
{
    const char *v = xt_ref_get(r, key);
    double tmp[EMGSS_UKF_MAX_M * EMGSS_UKF_MAX_M];
    if (!v) return -1;
    size_t cnt = xt_parse_list(v, tmp, EMGSS_ARRAY_LEN(tmp));
    memset(out, 0, n * n * sizeof *out);
    if (strncmp(v, "diag", 4) == 0) {
        if (cnt != n) return -1;
        for (size_t i = 0; i < n; i++) out[i * n + i] = (emgss_real)tmp[i];
    } else {
        if (cnt != n * n) return -1;
        for (size_t i = 0; i < n * n; i++) out[i] = (emgss_real)tmp[i];
    }
    return 0;
}

/* Column indices of u (names other than k, t, z*, xtrue*) and z (z*) in the inputs file. */
static void input_columns(const xt_ref *in, size_t *ucol, size_t *nu, size_t *zcol, size_t *nz)
{
    const char *cols = xt_ref_get(in, "columns");
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", cols ? cols : "");
    *nu = *nz = 0;
    size_t idx = 0;
    for (char *tok = strtok(buf, " "); tok; tok = strtok(NULL, " "), idx++) {
        if (!strcmp(tok, "k") || !strcmp(tok, "t") || !strncmp(tok, "xtrue", 5)) continue;
        if (tok[0] == 'z') zcol[(*nz)++] = idx;
        else ucol[(*nu)++] = idx;
    }
}

static double to_d[EMGSS_UKF_MAX_SIGMA * EMGSS_UKF_MAX_M];
static const double *dbl(const emgss_real *v, size_t len)
{
    for (size_t i = 0; i < len; i++) to_d[i] = (double)v[i];
    return to_d;
}

/* nw error of len values c (stride 1) against column block r[row*cols + col0 + j]. */
static double nw_block(const emgss_real *c, size_t c_stride, const xt_ref *r, size_t col0,
                       size_t width)
{
    double md = 0.0, mr = 0.0;
    for (size_t i = 0; i < r->rows; i++)
        for (size_t j = 0; j < width; j++) {
            double ref = xt_ref_at(r, i, col0 + j), got = (double)c[i * c_stride + j];
            double d = fabs(got - ref);
            if (!(d <= md)) md = d;
            if (fabs(ref) > mr) mr = fabs(ref);
        }
    if (isnan(md)) return (double)INFINITY;
    return mr > 0 ? md / mr : md;
}

#if !XT_IS_FLOAT /* the float build's XT_TOL() drops its double argument: tol_of unused */
static double tol_of(const xt_ref *r)
{
    const char *t = xt_ref_get(r, "tol");
    return t ? strtod(t, NULL) : 0.0;
}
#endif

static int checked_in_this_build(double alpha) { return !XT_IS_FLOAT || alpha >= F32_MIN_ALPHA; }

static void run_case(const char *steps_name)
{
    char stem[256], name[300];
    size_t sl = strlen(steps_name) - strlen(".steps.txt");
    snprintf(stem, sizeof stem, "%.*s", (int)sl, steps_name);

    xt_ref st, in;
    XT_REQUIRE(xt_ref_load(&st, steps_name) == 0);
    model md;
    XT_REQUIRE(load_model(&st, &md) == 0);
    const size_t n = (size_t)xt_ref_num(&st, "n"), m = (size_t)xt_ref_num(&st, "m");
    XT_REQUIRE(n == (md.kind == 1 ? 3u : 6u) && m == (md.kind == 1 ? 2u : 4u));
    XT_REQUIRE(xt_ref_get(&st, "inputs") && xt_ref_load(&in, xt_ref_get(&st, "inputs")) == 0);

    emgss_ukf_cfg cfg;
    emgss_ukf_cfg_default(&cfg);
    cfg.n = n;
    cfg.m = m;
    const double alpha = xt_ref_num(&st, "alpha");
    cfg.alpha = (emgss_real)alpha;
    cfg.beta = (emgss_real)xt_ref_num(&st, "beta");
    cfg.kappa = (emgss_real)xt_ref_num(&st, "kappa");
    cfg.f = f_model;
    cfg.h = h_model;
    cfg.user = &md;
    emgss_real x0[EMGSS_UKF_MAX_N], P0[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N];
    emgss_real Q[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N], R[EMGSS_UKF_MAX_M * EMGSS_UKF_MAX_M];
    XT_REQUIRE(load_vec(&st, "x0", x0, n) == 0 && load_mat(&st, "P0", P0, n) == 0 &&
               load_mat(&st, "Q", Q, n) == 0 && load_mat(&st, "R", R, m) == 0);
    static emgss_ukf k;
    XT_REQUIRE(emgss_ukf_init(&k, &cfg, x0, P0) == EMGSS_OK);
    const int check = checked_in_this_build(alpha);

    /* lambda and weights */
    XT_NEAR(k.lambda, xt_ref_num(&st, "lambda"), 0.0, XT_TOL(1e-12, 1e-6));
    snprintf(name, sizeof name, "%s.weights.txt", stem);
    xt_ref wr;
    if (xt_ref_load(&wr, name) == 0) {
        XT_EQ_INT(wr.rows, 2 * n + 1);
        double ew = nw_block(k.Wm, 1, &wr, 1, 1), ec = nw_block(k.Wc, 1, &wr, 2, 1);
        double tw = XT_TOL(tol_of(&wr), F32_TOL_WEIGHTS);
        printf("%-44s weights  Wm %.2e Wc %.2e (tol %.0e)\n", stem, ew, ec, tw);
        XT_CHECK_MSG(ew <= tw && ec <= tw, "%s weights", stem);
        xt_ref_free(&wr);
    }

    size_t ucol[8], nu, zcol[EMGSS_UKF_MAX_M], nz;
    input_columns(&in, ucol, &nu, zcol, &nz);
    XT_REQUIRE(nz == m && nu == (md.kind == 1 ? 1u : 3u));

    xt_ref s1 = {0}, un = {0}, um = {0};
    snprintf(name, sizeof name, "%s.step1_sigmas.txt", stem);
    int have_s1 = xt_ref_load(&s1, name) == 0;
    snprintf(name, sizeof name, "%s.step1_update_n.txt", stem);
    int have_un = xt_ref_load(&un, name) == 0;
    snprintf(name, sizeof name, "%s.step1_update_m.txt", stem);
    int have_um = xt_ref_load(&um, name) == 0;

    const size_t N = st.rows;
    XT_REQUIRE(in.rows >= N && st.cols == 1 + 2 * (n + n * n));
    double worst[4] = {0, 0, 0, 0};
    const double tol_st = XT_TOL(tol_of(&st), F32_TOL_STEPS);
    int failed_steps = 0;
    size_t fail_at = 0;
    emgss_status fail_rc = EMGSS_OK;
    for (size_t s = 0; s < N; s++) {
        emgss_real u[8], z[EMGSS_UKF_MAX_M];
        for (size_t j = 0; j < nu; j++) u[j] = (emgss_real)xt_ref_at(&in, s, ucol[j]);
        for (size_t j = 0; j < m; j++) z[j] = (emgss_real)xt_ref_at(&in, s, zcol[j]);
        emgss_status rc = emgss_ukf_predict(&k, u, Q, md.T);
        if (rc != EMGSS_OK) { failed_steps++; fail_at = s + 1; fail_rc = rc; break; }
        /* nwstep: row s only, each quantity normwise */
        double ex = xt_nw_err(dbl(k.x, n), &st.data[s * st.cols + 1], n, 1, 1);
        double eP = xt_nw_err(dbl(k.P, n * n), &st.data[s * st.cols + 1 + n], n * n, 1, 1);
        if (s == 0 && have_s1) {
            double e_sig = nw_block(k.sigmas, n, &s1, 0, n);
            double e_f = nw_block(k.sigmas_fh, n, &s1, n, n);
            double t1 = XT_TOL(tol_of(&s1), F32_TOL_STEP1);
            printf("%-44s step1    sigmas %.2e f %.2e", stem, e_sig, e_f);
            if (check) XT_CHECK_MSG(e_sig <= t1 && e_f <= t1, "%s step1 sigmas/f", stem);
        }
        emgss_real x_prior[EMGSS_UKF_MAX_N];
        memcpy(x_prior, k.x, n * sizeof x_prior[0]);
        rc = emgss_ukf_update(&k, z, R);
        if (rc != EMGSS_OK) { failed_steps++; fail_at = s + 1; fail_rc = rc; break; }
        double ex2 = xt_nw_err(dbl(k.x, n), &st.data[s * st.cols + 1 + n + n * n], n, 1, 1);
        double eP2 = xt_nw_err(dbl(k.P, n * n), &st.data[s * st.cols + 1 + 2 * n + n * n], n * n, 1, 1);
        const double e[4] = {ex, eP, ex2, eP2};
        for (int q = 0; q < 4; q++)
            if (!(e[q] <= worst[q])) worst[q] = e[q];
        if (s == 0) {
            double t1 = XT_TOL(have_s1 ? tol_of(&s1) : 1e-8, F32_TOL_STEP1);
            if (have_s1) {
                double e_pr = nw_block(k.sigmas, n, &s1, 2 * n, n);
                double e_h = nw_block(k.sigmas_fh, m, &s1, 3 * n, m);
                printf(" prior %.2e h %.2e", e_pr, e_h);
                if (check) XT_CHECK_MSG(e_pr <= t1 && e_h <= t1, "%s step1 prior/h", stem);
            }
            if (have_un) {
                emgss_real K[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_M];
                emgss_ukf_get_gain(&k, K);
                /* the filter keeps no Pxz: filterpy's formula on its update's points and h
                 * (the gain K, compared next, is what the filter formed from its Pxz) */
                emgss_real Pxz[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_M];
                for (size_t r = 0; r < n; r++)
                    for (size_t j = 0; j < m; j++) {
                        double sum = 0;
                        for (size_t i = 0; i < 2 * n + 1; i++)
                            sum += (double)k.Wc[i] * ((double)k.sigmas[i * n + r] - (double)x_prior[r]) *
                                   ((double)k.sigmas_fh[i * m + j] - (double)k.zp[j]);
                        Pxz[r * m + j] = (emgss_real)sum;
                    }
                double e_pxz = nw_block(Pxz, m, &un, 0, m), e_k = nw_block(K, m, &un, m, m);
                printf(" Pxz %.2e K %.2e", e_pxz, e_k);
                if (check) XT_CHECK_MSG(e_pxz <= t1 && e_k <= t1, "%s step1 Pxz/K", stem);
            }
            if (have_um) {
                emgss_real S[EMGSS_UKF_MAX_M * EMGSS_UKF_MAX_M];
                emgss_ukf_get_S(&k, S);
                double e_zp = nw_block(k.zp, 1, &um, 0, 1), e_y = nw_block(k.y, 1, &um, 1, 1);
                double e_S = nw_block(S, m, &um, 2, m);
                printf(" zp %.2e y %.2e S %.2e", e_zp, e_y, e_S);
                if (check) XT_CHECK_MSG(e_zp <= t1 && e_y <= t1 && e_S <= t1, "%s step1 zp/y/S", stem);
            }
            printf(" (tol %.0e)\n", t1);
        }
    }
    printf("%-44s %zu steps  x- %.2e P- %.2e x+ %.2e P+ %.2e (tol %.0e)%s\n", stem, N,
           worst[0], worst[1], worst[2], worst[3], tol_st,
           check ? "" : "  [float, alpha < 0.3: reported only]");
    if (failed_steps)
        printf("%-44s stopped at step %zu: %s\n", stem, fail_at, emgss_status_str(fail_rc));
    if (check) {
        XT_CHECK_MSG(failed_steps == 0, "%s: a step failed", stem);
        for (int q = 0; q < 4; q++) XT_CHECK_MSG(worst[q] <= tol_st, "%s quantity %d", stem, q);
    }
    if (have_s1) xt_ref_free(&s1);
    if (have_un) xt_ref_free(&un);
    if (have_um) xt_ref_free(&um);
    xt_ref_free(&in);
    xt_ref_free(&st);
}

int main(void)
{
    const char *prefixes[] = {"ukf_", "extra_ukf_"};
    size_t total = 0;
    for (size_t p = 0; p < 2; p++) {
        char **names;
        size_t cnt = xt_ref_list(prefixes[p], ".steps.txt", &names);
        for (size_t i = 0; i < cnt; i++) run_case(names[i]);
        total += cnt;
        xt_ref_list_free(names, cnt);
    }
    printf("%zu UKF reference runs\n", total);
    XT_CHECK(total >= 4);
    return XT_DONE();
}
