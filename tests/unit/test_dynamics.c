/* SPDX-License-Identifier: MIT */
/* test_dynamics.c: the joint state-space model: reduction to the paper (eqs. 12, 14, 18-21),
 * golden f/h against the filterpy reference models, regressors, rejection, canaries. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include "emgss/dynamics.h"
#include "xt.h"
#include "ref.h"
#include "rng.h"
#include "tol.h"
XT_MAIN_DEFS

/* Table I of the paper (with load / without load). */
static const double TAB1_S[2][6] = {{5.26, -8.57, -5.37, 0.02, -0.13, 0.58}, {1.88, -1.97, -0.56, 0.08, -0.68, 0.24}};
static const double TAB1_C1[2][6] = {{-2.67, -0.07, 4.43, -0.24, -1.59, 0.02}, {-0.39, 0.01, 1.57, 0.12, -0.29, 0.24}};
static const double TAB1_C2[2][6] = {{-6.43, 0.22, 8.35, 0.03, -2.54, -0.04}, {-2.34, 0.23, 8.69, 0.48, -2.41, -0.15}};

/* A model with the arrays it borrows (emgss_dyn_init keeps pointers to them). */
typedef struct held_model {
    emgss_dyn_model m;
    emgss_dyn_joint J[2];
    emgss_dyn_pair P[4];
    emgss_dyn_channel C[2];
} held_model;

static void paper_model(held_model *h, const double s[6], const double c1[6], const double c2[6],
                        emgss_dyn_integrator integ, double damping)
{
    memset(h, 0, sizeof *h);
    h->J[0].s5 = (emgss_real)s[5];
    h->J[0].damping_per_s = (emgss_real)damping;
    emgss_dyn_pair *P = &h->P[0];
    P->s0 = (emgss_real)s[0]; P->s1 = (emgss_real)s[1]; P->s2 = (emgss_real)s[2];
    P->s3 = (emgss_real)s[3]; P->s4 = (emgss_real)s[4];
    emgss_dyn_channel *C = &h->C[0];
    C->n_joints = 1; C->n_feat = 2;
    for (int i = 0; i < 6; i++) { C->c[0][i] = (emgss_real)c1[i]; C->c[1][i] = (emgss_real)c2[i]; }
    emgss_dyn_cfg cfg = {1, 1, 1, 1, h->J, h->P, h->C, integ};
    XT_REQUIRE(emgss_dyn_init(&h->m, &cfg) == EMGSS_OK);
}

/* Hand-written eqs. 12/14 and 18 (eq. 21), in double, numpy's operation order. */
static void hand_f(const double s[6], const double x[3], double a, double T, double out[3])
{
    const double th = x[2];
    out[0] = (s[0] + s[1] * th + s[2] * (th * th)) * a + s[3] * exp(s[4] * th) - s[5] * sin(th); /* eq. 12 */
    out[1] = x[1] + x[0] * T; /* eq. 14 */
    out[2] = x[2] + x[1] * T;
}
static double hand_h(const double c[6], double v, double q)
{
    return c[0] + c[1] * v + c[2] * q + c[3] * (v * v) + c[4] * (q * q) + c[5] * v * q; /* eq. 18 */
}

/* 1. One joint, one muscle: exactly the paper (bit-identical in double). */
static void test_paper_reduction(void)
{
    xt_rng r = {1u};
    double worst_f = 0.0, worst_h = 0.0;
    for (int set = 0; set < 2; set++) {
        held_model h;
        paper_model(&h, TAB1_S[set], TAB1_C1[set], TAB1_C2[set], EMGSS_DYN_EULER_PAPER, 0.0);
        emgss_dyn_model m = h.m; /* a struct copy: a second view of h's arrays */
        XT_EQ_INT(emgss_dyn_state_len(&m), 3);
        XT_EQ_INT(emgss_dyn_input_len(&m), 1);
        XT_EQ_INT(emgss_dyn_meas_len(&m), 2);
        for (int it = 0; it < 500; it++) {
            emgss_real x[3], u[1], xn[3], z[2];
            double xd[3], xh[3], zh[2];
            for (int i = 0; i < 3; i++) { x[i] = (emgss_real)xt_rng_range(&r, -2.0, 2.0); xd[i] = (double)x[i]; }
            u[0] = (emgss_real)xt_rng_unif(&r);
            const emgss_real T = EMGSS_R(0.01);
            XT_REQUIRE(emgss_dyn_f(&m, x, u, T, xn) == EMGSS_OK);
            hand_f(TAB1_S[set], xd, (double)u[0], (double)T, xh);
            /* float: every term rounds to ~6e-8; 1e-5 of the term scale is generous */
            for (int i = 0; i < 3; i++) {
                const double e = fabs((double)xn[i] - xh[i]);
                if (e > worst_f) worst_f = e;
                XT_CHECK(e <= XT_TOL(0.0, 2e-4)); /* float: 1e-5 of the term scale ~20 */
            }
            XT_REQUIRE(emgss_dyn_h(&m, x, z) == EMGSS_OK);
            zh[0] = hand_h(TAB1_C1[set], xd[1], xd[2]);
            zh[1] = hand_h(TAB1_C2[set], xd[1], xd[2]);
            for (int i = 0; i < 2; i++) {
                const double e = fabs((double)z[i] - zh[i]);
                if (e > worst_h) worst_h = e;
                XT_CHECK(e <= XT_TOL(0.0, 1e-5 * 40.0));
            }
            /* the continuous-time acceleration is eq. 12 */
            emgss_real th = x[2], thd = x[1], acc;
            XT_REQUIRE(emgss_dyn_accel(&m, &th, &thd, u, &acc) == EMGSS_OK);
            XT_CHECK(acc == xn[0]);
        }
    }
    printf("paper reduction: max |f - eq.12/14| %.3g, max |h - eq.18| %.3g\n", worst_f, worst_h);
}

/* A hand-computed point (Table I with load, x = [0.1, -0.2, 0.3], a = 0.5, T = 0.01):
 * thdd' = (5.26 - 8.57*0.3 - 5.37*0.09)*0.5 + 0.02 e^{-0.039} - 0.58 sin 0.3
 *       = 1.10285 + 0.0192350142 - 0.1714017199 = 0.9506832943;
 * thd' = -0.2 + 0.1*0.01 = -0.199; th' = 0.3 - 0.2*0.01 = 0.298. */
static void test_paper_point(void)
{
    held_model h;
    paper_model(&h, TAB1_S[0], TAB1_C1[0], TAB1_C2[0], EMGSS_DYN_EULER_PAPER, 0.0);
    emgss_dyn_model m = h.m;
    const emgss_real x[3] = {EMGSS_R(0.1), EMGSS_R(-0.2), EMGSS_R(0.3)}, u[1] = {EMGSS_R(0.5)};
    emgss_real xn[3], z[2];
    XT_REQUIRE(emgss_dyn_f(&m, x, u, EMGSS_R(0.01), xn) == EMGSS_OK);
    const double want0 = 0.5 * (5.26 - 8.57 * 0.3 - 5.37 * 0.09) + 0.02 * exp(-0.13 * 0.3) - 0.58 * sin(0.3);
    XT_NEAR(xn[0], want0, XT_TOL(1e-15, 2e-6), 0.0);
    XT_NEAR(xn[0], 0.9506832943193504, XT_TOL(1e-15, 2e-6), 0.0);
    XT_NEAR(xn[1], -0.199, XT_TOL(1e-15, 1e-7), 0.0);
    XT_NEAR(xn[2], 0.298, XT_TOL(1e-15, 1e-7), 0.0);
    XT_REQUIRE(emgss_dyn_h(&m, x, z) == EMGSS_OK);
    /* RMS: -2.67 + 0.014 + 1.329 - 0.0096 - 0.1431 - 0.0012 */
    XT_NEAR(z[0], -2.67 - 0.07 * -0.2 + 4.43 * 0.3 - 0.24 * 0.04 - 1.59 * 0.09 + 0.02 * -0.06, XT_TOL(1e-14, 2e-6), 0.0);
    XT_NEAR(z[0], -1.4809, XT_TOL(1e-12, 1e-6), 0.0);
    XT_NEAR(z[1], -6.43 + 0.22 * -0.2 + 8.35 * 0.3 + 0.03 * 0.04 - 2.54 * 0.09 - 0.04 * -0.06, XT_TOL(1e-14, 4e-6), 0.0);
}

/* ---- golden: the UKF reference models (ukf_joint1/2) f and h on filterpy's sigma points ---- */

/* Copy the list after "name=[" in the params header into out; returns its length. */
static size_t param_list(const char *params, const char *name, double *out, size_t cap)
{
    char key[32];
    snprintf(key, sizeof key, "%s=[", name);
    const char *p = params;
    while ((p = strstr(p, key)) != NULL) {
        if (p == params || p[-1] == ' ' || p[-1] == ';') break;
        p++;
    }
    if (p == NULL) return 0;
    p += strlen(key);
    const char *e = strchr(p, ']');
    if (e == NULL || (size_t)(e - p) >= 1024) return 0;
    char buf[1024];
    memcpy(buf, p, (size_t)(e - p));
    buf[e - p] = '\0';
    return xt_parse_list(buf, out, cap);
}

static double param_T(const char *params)
{
    const char *p = strstr(params, "T=");
    return p ? strtod(p + 2, NULL) : (double)NAN;
}

static void fill_pair(emgss_dyn_pair *P, int muscle, int joint, const double *s5, int n)
{
    memset(P, 0, sizeof *P);
    P->muscle = (uint8_t)muscle; P->joint = (uint8_t)joint;
    emgss_real *dst[5] = {&P->s0, &P->s1, &P->s2, &P->s3, &P->s4};
    for (int i = 0; i < n && i < 5; i++) *dst[i] = (emgss_real)s5[i];
}

/* Build the reference model of a ukf_* case from its `model`/`params` headers. The joint2
 * model's shared muscle (tau_s = as (m0 + m1 th1 + m2 th2), weighted w1, w2) is a coupled
 * pair on each joint; its channel 2 is a two-joint channel (z3 = P(d1; joint 2) + e1 th1,
 * z4 = P(d2; joint 2) + e2 th1 th2). */
static int ref_model(const xt_ref *ref, held_model *h, int *n_joints, double *T)
{
    const char *params = xt_ref_get(ref, "params");
    const char *model = xt_ref_get(ref, "model");
    XT_REQUIRE(params != NULL && model != NULL);
    double s[8], c1[8], c2[8];
    XT_REQUIRE(param_list(params, "s", s, 8) == 6);
    XT_REQUIRE(param_list(params, "c1", c1, 8) == 6);
    XT_REQUIRE(param_list(params, "c2", c2, 8) == 6);
    *T = param_T(params);
    XT_REQUIRE(isfinite(*T));
    memset(h, 0, sizeof *h);
    emgss_dyn_model *m = &h->m;
    emgss_dyn_joint *J = h->J;
    emgss_dyn_pair *P = h->P;
    emgss_dyn_channel *C = h->C;
    J[0].s5 = (emgss_real)s[5];
    fill_pair(&P[0], 0, 0, s, 5);
    C[0].n_joints = 1; C[0].joint[0] = 0; C[0].n_feat = 2;
    for (int i = 0; i < 6; i++) { C[0].c[0][i] = (emgss_real)c1[i]; C[0].c[1][i] = (emgss_real)c2[i]; }
    if (strstr(model, "thdd2") == NULL) {
        *n_joints = 1;
        emgss_dyn_cfg cfg = {1, 1, 1, 1, J, P, C, EMGSS_DYN_EULER_PAPER};
        return emgss_dyn_init(m, &cfg);
    }
    double rr[8], d1[8], d2[8], mm[4], w[4], e[4];
    XT_REQUIRE(param_list(params, "r", rr, 8) == 6);
    XT_REQUIRE(param_list(params, "d1", d1, 8) == 6);
    XT_REQUIRE(param_list(params, "d2", d2, 8) == 6);
    XT_REQUIRE(param_list(params, "m", mm, 4) == 3);
    XT_REQUIRE(param_list(params, "w", w, 4) == 2);
    XT_REQUIRE(param_list(params, "e", e, 4) == 2);
    *n_joints = 2;
    J[1].s5 = (emgss_real)rr[5];
    fill_pair(&P[1], 1, 1, rr, 5);
    /* shared muscle on joint 0: w1 (m0 + m1 th1 + m2 th2) as */
    fill_pair(&P[2], 2, 0, NULL, 0);
    P[2].s0 = (emgss_real)(w[0] * mm[0]); P[2].s1 = (emgss_real)(w[0] * mm[1]);
    P[2].coupled = 1; P[2].other_joint = 1; P[2].sx1 = (emgss_real)(w[0] * mm[2]);
    /* and on joint 1: w2 (m0 + m2 th2 + m1 th1) as */
    fill_pair(&P[3], 2, 1, NULL, 0);
    P[3].s0 = (emgss_real)(w[1] * mm[0]); P[3].s1 = (emgss_real)(w[1] * mm[2]);
    P[3].coupled = 1; P[3].other_joint = 0; P[3].sx1 = (emgss_real)(w[1] * mm[1]);
    C[1].n_joints = 2; C[1].joint[0] = 1; C[1].joint[1] = 0; C[1].n_feat = 2;
    for (int i = 0; i < 6; i++) { C[1].c[0][i] = (emgss_real)d1[i]; C[1].c[1][i] = (emgss_real)d2[i]; }
    C[1].c[0][6 + 1] = (emgss_real)e[0];  /* + e1 th1: the th_b term of joint b = 0 */
    C[1].c[1][11] = (emgss_real)e[1];     /* + e2 th1 th2: the cross term */
    emgss_dyn_cfg cfg = {2, 3, 4, 2, J, P, C, EMGSS_DYN_EULER_PAPER};
    return emgss_dyn_init(m, &cfg);
}

/* Every ukf_* public case, and the extra_ukf_* cases (other seeds, parameters) when present. */
static void golden_ukf_models(const char *prefix, size_t min_cases)
{
    char **names = NULL;
    const size_t n = xt_ref_list(prefix, ".step1_sigmas.txt", &names);
    XT_CHECK(n >= min_cases);
    for (size_t f = 0; f < n; f++) {
        xt_ref ref;
        XT_REQUIRE(xt_ref_load(&ref, names[f]) == 0);
        held_model h;
        int nj = 0;
        double T;
        XT_REQUIRE(ref_model(&ref, &h, &nj, &T) == EMGSS_OK);
        emgss_dyn_model m = h.m;
        const size_t ns = emgss_dyn_state_len(&m), nz = emgss_dyn_meas_len(&m);
        XT_REQUIRE((size_t)xt_ref_num(&ref, "n") == ns && (size_t)xt_ref_num(&ref, "m") == nz);
        XT_REQUIRE(ref.cols == 3 * ns + nz);
        /* the step-1 input a_1 from the inputs file (row 0, columns after k and t) */
        xt_ref in;
        XT_REQUIRE(xt_ref_load(&in, xt_ref_get(&ref, "inputs")) == 0);
        emgss_real u[3];
        const size_t nu = emgss_dyn_input_len(&m);
        for (size_t i = 0; i < nu; i++) u[i] = (emgss_real)xt_ref_at(&in, 0, 2 + i);
        const double tol_ref = strtod(xt_ref_get(&ref, "tol"), NULL);
        /* float: f and h in float round each term to ~6e-8 of its size; 1e-5 normwise */
        const double tol = XT_TOL(tol_ref, 1e-5);
        (void)tol_ref;
        double *cf = malloc(ref.rows * ns * sizeof *cf), *rf = malloc(ref.rows * ns * sizeof *rf);
        double *ch = malloc(ref.rows * nz * sizeof *ch), *rh = malloc(ref.rows * nz * sizeof *rh);
        XT_REQUIRE(cf && rf && ch && rh);
        for (size_t i = 0; i < ref.rows; i++) {
            emgss_real x[EMGSS_DYN_MAX_STATE], xn[EMGSS_DYN_MAX_STATE], xp[EMGSS_DYN_MAX_STATE], z[EMGSS_DYN_MAX_MEAS];
            for (size_t k = 0; k < ns; k++) {
                x[k] = (emgss_real)xt_ref_at(&ref, i, k);
                xp[k] = (emgss_real)xt_ref_at(&ref, i, 2 * ns + k);
            }
            XT_REQUIRE(emgss_dyn_f(&m, x, u, (emgss_real)T, xn) == EMGSS_OK);
            XT_REQUIRE(emgss_dyn_h(&m, xp, z) == EMGSS_OK);
            for (size_t k = 0; k < ns; k++) { cf[i * ns + k] = (double)xn[k]; rf[i * ns + k] = xt_ref_at(&ref, i, ns + k); }
            for (size_t k = 0; k < nz; k++) { ch[i * nz + k] = (double)z[k]; rh[i * nz + k] = xt_ref_at(&ref, i, 3 * ns + k); }
        }
        const double ef = xt_nw_err(cf, rf, ref.rows * ns, 1, 1), eh = xt_nw_err(ch, rh, ref.rows * nz, 1, 1);
        printf("%s: f nw err %.3g, h nw err %.3g (tol %.3g)\n", names[f], ef, eh, tol);
        XT_CHECK_MSG(ef <= tol, "%s f", names[f]);
        XT_CHECK_MSG(eh <= tol, "%s h", names[f]);
        /* f and h are direct evaluations (no accumulation): in double they agree with numpy
         * to rounding, so hold them to 1e-13 as well (measured <= 2e-16) */
        XT_CHECK(ef <= XT_TOL(1e-13, 1e-5) && eh <= XT_TOL(1e-13, 1e-5));
        free(cf); free(rf); free(ch); free(rh);
        xt_ref_free(&in);
        xt_ref_free(&ref);
    }
    xt_ref_list_free(names, n);
}

static void test_golden_ukf_models(void)
{
    golden_ukf_models("ukf_", 4);
    golden_ukf_models("extra_ukf_", 0);
}

/* ---- a knee-ankle model with a two-joint muscle (gastrocnemius) ---- */

enum { KNEE = 0, ANKLE = 1, QF = 0, BF = 1, TA = 2, GA = 3 };

/* Knee: QF extends (-), BF flexes (+), GA flexes (+); ankle: TA dorsiflexes (+), GA
 * plantarflexes (-). Signs follow "positive angle = flexion/dorsiflexion". */
static void leg_cfg(emgss_dyn_joint J[2], emgss_dyn_pair P[5], emgss_dyn_channel C[3], emgss_dyn_cfg *cfg)
{
    memset(J, 0, 2 * sizeof J[0]);
    memset(P, 0, 5 * sizeof P[0]);
    memset(C, 0, 3 * sizeof C[0]);
    J[KNEE].s5 = EMGSS_R(0.58); J[ANKLE].s5 = EMGSS_R(0.24);
    const struct { int m, j; double s[5]; } t[5] = {
        {QF, KNEE, {-5.26, 8.57, 5.37, -0.02, 0.13}},
        {BF, KNEE, {4.1, -6.9, -4.2, 0.03, -0.11}},
        {GA, KNEE, {1.2, -0.8, -0.3, 0.01, -0.2}},
        {TA, ANKLE, {1.88, -1.97, -0.56, 0.08, -0.68}},
        {GA, ANKLE, {-2.5, 1.1, 0.4, -0.05, 0.5}},
    };
    for (int i = 0; i < 5; i++) fill_pair(&P[i], t[i].m, t[i].j, t[i].s, 5);
    P[2].coupled = 1; P[2].other_joint = ANKLE; P[2].sx1 = EMGSS_R(0.3); P[2].sx2 = EMGSS_R(-0.1);
    P[2].sx3 = EMGSS_R(0.05); P[2].s4x = EMGSS_R(0.07);
    C[0].n_joints = 1; C[0].joint[0] = KNEE; C[0].n_feat = 2;
    C[1].n_joints = 1; C[1].joint[0] = ANKLE; C[1].n_feat = 1;
    C[2].n_joints = 2; C[2].joint[0] = ANKLE; C[2].joint[1] = KNEE; C[2].n_feat = 2;
    for (int f = 0; f < 2; f++)
        for (int k = 0; k < 12; k++) {
            C[0].c[f][k] = (emgss_real)(0.1 * (k + 1) * (f ? -1.0 : 1.0));
            C[1].c[f][k] = (emgss_real)(0.05 * k - 0.2);
            C[2].c[f][k] = (emgss_real)(0.3 - 0.07 * k + 0.01 * f);
        }
    emgss_dyn_cfg c = {2, 4, 5, 3, J, P, C, EMGSS_DYN_EULER_PAPER};
    *cfg = c;
}

static void test_two_joint_muscle(void)
{
    emgss_dyn_joint J[2]; emgss_dyn_pair P[5]; emgss_dyn_channel C[3]; emgss_dyn_cfg cfg;
    leg_cfg(J, P, C, &cfg);
    emgss_dyn_model m;
    XT_REQUIRE(emgss_dyn_init(&m, &cfg) == EMGSS_OK);
    XT_EQ_INT(emgss_dyn_state_len(&m), 6);
    XT_EQ_INT(emgss_dyn_input_len(&m), 4);
    XT_EQ_INT(emgss_dyn_meas_len(&m), 5);
    xt_rng r = {99u};
    for (int it = 0; it < 300; it++) {
        double th[2], thd[2], a[4];
        emgss_real thr[2], thdr[2], ar[4], acc[2];
        for (int j = 0; j < 2; j++) { thr[j] = (emgss_real)xt_rng_range(&r, -1, 1.5); thdr[j] = (emgss_real)xt_rng_range(&r, -3, 3); th[j] = (double)thr[j]; thd[j] = (double)thdr[j]; }
        for (int i = 0; i < 4; i++) { ar[i] = (emgss_real)xt_rng_unif(&r); a[i] = (double)ar[i]; }
        XT_REQUIRE(emgss_dyn_accel(&m, thr, thdr, ar, acc) == EMGSS_OK);
        /* by hand: knee = QF + BF + GA(coupled) - grav; ankle = TA + GA - grav */
        double want[2] = {0.0, 0.0};
        for (int i = 0; i < 5; i++) {
            const emgss_dyn_pair *p = &P[i];
            const double t = th[p->joint], to = p->coupled ? th[p->other_joint] : 0.0;
            double poly = (double)p->s0 + (double)p->s1 * t + (double)p->s2 * t * t;
            if (p->coupled) poly += (double)p->sx1 * to + (double)p->sx2 * to * to + (double)p->sx3 * t * to;
            want[p->joint] += poly * a[p->muscle] + (double)p->s3 * exp((double)p->s4 * t + (double)p->s4x * to);
        }
        for (int j = 0; j < 2; j++) want[j] -= (double)J[j].s5 * sin(th[j]);
        for (int j = 0; j < 2; j++) XT_NEAR(acc[j], want[j], XT_TOL(1e-13, 1e-5), XT_TOL(1e-13, 1e-5));
        /* GA activation moves both joints, in opposite directions here */
        emgss_real a2[4] = {ar[0], ar[1], ar[2], ar[3] + EMGSS_R(0.5)}, acc2[2];
        XT_REQUIRE(emgss_dyn_accel(&m, thr, thdr, a2, acc2) == EMGSS_OK);
        XT_CHECK(acc2[KNEE] != acc[KNEE] && acc2[ANKLE] != acc[ANKLE]);
        /* measurement: channel 2 is c0 + eq.18(ankle) + eq.18(knee) + cx th_ankle th_knee */
        emgss_real x[6], z[5];
        for (int j = 0; j < 2; j++) { x[3 * j] = EMGSS_R(0.0); x[3 * j + 1] = thdr[j]; x[3 * j + 2] = thr[j]; }
        XT_REQUIRE(emgss_dyn_h(&m, x, z) == EMGSS_OK);
        double row[12];
        emgss_dyn_meas_regressor2(thd[ANKLE], th[ANKLE], thd[KNEE], th[KNEE], row);
        for (int f = 0; f < 2; f++) {
            double w = 0.0;
            for (int k = 0; k < 12; k++) w += row[k] * (double)C[2].c[f][k];
            XT_NEAR(z[3 + f], w, XT_TOL(1e-12, 1e-5), XT_TOL(1e-12, 1e-5));
        }
        double row6[6], w1 = 0.0;
        emgss_dyn_meas_regressor(thd[ANKLE], th[ANKLE], row6);
        for (int k = 0; k < 6; k++) w1 += row6[k] * (double)C[1].c[0][k];
        XT_NEAR(z[2], w1, XT_TOL(1e-12, 1e-5), XT_TOL(1e-12, 1e-5));
    }
}

/* The acceleration regressors reproduce A_j + d_j thd_j, and the eq.-18 regressor h. */
static void test_regressors(void)
{
    emgss_dyn_joint J[2]; emgss_dyn_pair P[5]; emgss_dyn_channel C[3]; emgss_dyn_cfg cfg;
    leg_cfg(J, P, C, &cfg);
    J[KNEE].damping_per_s = EMGSS_R(0.7);
    emgss_dyn_model m;
    XT_REQUIRE(emgss_dyn_init(&m, &cfg) == EMGSS_OK);
    XT_EQ_INT(emgss_dyn_accel_reg_len(&m, KNEE), 4 + 4 + 7 + 1);
    XT_EQ_INT(emgss_dyn_accel_reg_len(&m, ANKLE), 4 + 4 + 1);
    XT_EQ_INT(emgss_dyn_accel_reg_len(&m, 2), 0);
    /* the parameter vectors in the documented order */
    const double pk[16] = {(double)P[0].s0, (double)P[0].s1, (double)P[0].s2, (double)P[0].s3,
                           (double)P[1].s0, (double)P[1].s1, (double)P[1].s2, (double)P[1].s3,
                           (double)P[2].s0, (double)P[2].s1, (double)P[2].s2, (double)P[2].s3,
                           (double)P[2].sx1, (double)P[2].sx2, (double)P[2].sx3, (double)J[KNEE].s5};
    const double pa[9] = {(double)P[3].s0, (double)P[3].s1, (double)P[3].s2, (double)P[3].s3,
                          (double)P[4].s0, (double)P[4].s1, (double)P[4].s2, (double)P[4].s3, (double)J[ANKLE].s5};
    xt_rng r = {5u};
    for (int it = 0; it < 300; it++) {
        emgss_real thr[2], thdr[2], ar[4], acc[2];
        double th[2], a[4];
        for (int j = 0; j < 2; j++) { thr[j] = (emgss_real)xt_rng_range(&r, -1, 1.5); thdr[j] = (emgss_real)xt_rng_range(&r, -3, 3); th[j] = (double)thr[j]; }
        for (int i = 0; i < 4; i++) { ar[i] = (emgss_real)xt_rng_unif(&r); a[i] = (double)ar[i]; }
        XT_REQUIRE(emgss_dyn_accel(&m, thr, thdr, ar, acc) == EMGSS_OK);
        double row[EMGSS_DYN_MAX_REG + 8];
        for (size_t i = 0; i < EMGSS_ARRAY_LEN(row); i++) row[i] = -777.0;
        size_t nc = 0;
        XT_REQUIRE(emgss_dyn_accel_regressor(&m, KNEE, th, a, row, 16, &nc) == EMGSS_OK);
        XT_EQ_INT(nc, 16);
        for (size_t i = 16; i < EMGSS_ARRAY_LEN(row); i++) XT_CHECK(row[i] == -777.0); /* canary */
        double w = 0.0;
        for (int k = 0; k < 16; k++) w += row[k] * pk[k];
        XT_NEAR(w, (double)acc[KNEE] + 0.7 * (double)thdr[KNEE], XT_TOL(1e-12, 1e-5), XT_TOL(1e-12, 1e-5));
        XT_REQUIRE(emgss_dyn_accel_regressor(&m, ANKLE, th, a, row, EMGSS_ARRAY_LEN(row), &nc) == EMGSS_OK);
        XT_EQ_INT(nc, 9);
        w = 0.0;
        for (int k = 0; k < 9; k++) w += row[k] * pa[k];
        XT_NEAR(w, (double)acc[ANKLE], XT_TOL(1e-12, 1e-5), XT_TOL(1e-12, 1e-5));
    }
    double th[2] = {0.1, 0.2}, a[4] = {0.1, 0.2, 0.3, 0.4}, row[32];
    XT_EQ_INT(emgss_dyn_accel_regressor(&m, KNEE, th, a, row, 15, NULL), EMGSS_ESIZE);
    XT_EQ_INT(emgss_dyn_accel_regressor(&m, 2, th, a, row, 32, NULL), EMGSS_EINVAL);
    XT_EQ_INT(emgss_dyn_accel_regressor(&m, KNEE, th, a, NULL, 32, NULL), EMGSS_ESIZE);
    double r6[6];
    emgss_dyn_meas_regressor(2.0, 3.0, r6);
    const double w6[6] = {1.0, 2.0, 3.0, 4.0, 9.0, 6.0};
    XT_ARRAY_NEAR(r6, w6, 6, 0.0, 0.0);
}

/* Eq. 14 and the semi-implicit option, by hand, with damping. */
static void test_integrators(void)
{
    const double s[6] = {5.26, -8.57, -5.37, 0.02, -0.13, 0.58};
    held_model hp, hs;
    paper_model(&hp, s, TAB1_C1[0], TAB1_C2[0], EMGSS_DYN_EULER_PAPER, 0.4);
    paper_model(&hs, s, TAB1_C1[0], TAB1_C2[0], EMGSS_DYN_SEMI_IMPLICIT, 0.4);
    emgss_dyn_model mp = hp.m, ms = hs.m;
    const emgss_real x[3] = {EMGSS_R(0.7), EMGSS_R(-0.3), EMGSS_R(0.5)}, u[1] = {EMGSS_R(0.25)}, T = EMGSS_R(0.02);
    emgss_real xp[3], xs[3];
    XT_REQUIRE(emgss_dyn_f(&mp, x, u, T, xp) == EMGSS_OK);
    XT_REQUIRE(emgss_dyn_f(&ms, x, u, T, xs) == EMGSS_OK);
    const double th = 0.5, A = (5.26 - 8.57 * th - 5.37 * th * th) * 0.25 + 0.02 * exp(-0.13 * th) - 0.58 * sin(th) - 0.4 * -0.3;
    const double tol = XT_TOL(1e-14, 1e-6);
    XT_NEAR(xp[0], A, tol, 0.0);
    XT_NEAR(xp[1], -0.3 + 0.7 * 0.02, tol, 0.0);
    XT_NEAR(xp[2], 0.5 + -0.3 * 0.02, tol, 0.0);
    XT_NEAR(xs[0], A, tol, 0.0);
    XT_NEAR(xs[1], -0.3 + A * 0.02, tol, 0.0);
    XT_NEAR(xs[2], 0.5 + (-0.3 + A * 0.02) * 0.02, tol, 0.0);
    /* aliasing x == x_next gives the same */
    emgss_real xa[3] = {x[0], x[1], x[2]};
    XT_REQUIRE(emgss_dyn_f(&ms, xa, u, T, xa) == EMGSS_OK);
    XT_CHECK(memcmp(xa, xs, sizeof xs) == 0);
}

/* Split-block equality (process in chunks == one run, bit for bit) and reset determinism
 * (a re-initialised model, or a struct copy, gives bit-identical results). */
static void test_split_and_determinism(void)
{
    emgss_dyn_joint J[2]; emgss_dyn_pair P[5]; emgss_dyn_channel C[3]; emgss_dyn_cfg cfg;
    leg_cfg(J, P, C, &cfg);
    cfg.integrator = EMGSS_DYN_SEMI_IMPLICIT;
    J[0].damping_per_s = EMGSS_R(1.0);
    J[1].damping_per_s = EMGSS_R(1.0);
    emgss_dyn_model m, m2;
    XT_REQUIRE(emgss_dyn_init(&m, &cfg) == EMGSS_OK);
    enum { N = 400 };
    static emgss_real u[N * 4], whole[N * 6], parts[N * 6 + 8];
    xt_rng r = {31u};
    for (size_t i = 0; i < N * 4; i++) u[i] = (emgss_real)xt_rng_unif(&r);
    emgss_real x0[6] = {0, 0, EMGSS_R(0.3), 0, 0, EMGSS_R(0.2)}, x[6];
    memcpy(x, x0, sizeof x);
    XT_REQUIRE(emgss_dyn_process(&m, x, u, N, EMGSS_R(0.01), whole) == EMGSS_OK);
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(parts); i++) parts[i] = EMGSS_R(-999.0);
    for (int trial = 0; trial < 5; trial++) {
        emgss_real y[6];
        memcpy(y, x0, sizeof y);
        size_t k = 0;
        while (k < N) {
            size_t c = (size_t)xt_rng_int(&r, 0, 37);
            if (c > N - k) c = N - k;
            XT_REQUIRE(emgss_dyn_process(&m, y, u + 4 * k, c, EMGSS_R(0.01), parts + 6 * k) == EMGSS_OK);
            k += c;
        }
        XT_CHECK(memcmp(parts, whole, sizeof whole) == 0);
        XT_CHECK(memcmp(y, x, sizeof y) == 0);
    }
    for (size_t i = N * 6; i < EMGSS_ARRAY_LEN(parts); i++) XT_CHECK(parts[i] == EMGSS_R(-999.0));
    /* re-init and copy */
    XT_REQUIRE(emgss_dyn_init(&m2, &cfg) == EMGSS_OK);
    emgss_dyn_model m3 = m;
    emgss_real y2[6], y3[6];
    memcpy(y2, x0, sizeof y2);
    memcpy(y3, x0, sizeof y3);
    XT_REQUIRE(emgss_dyn_process(&m2, y2, u, N, EMGSS_R(0.01), NULL) == EMGSS_OK);
    XT_REQUIRE(emgss_dyn_process(&m3, y3, u, N, EMGSS_R(0.01), NULL) == EMGSS_OK);
    XT_CHECK(memcmp(y2, x, sizeof x) == 0 && memcmp(y3, x, sizeof x) == 0);
    /* n_steps = 0 leaves x alone */
    XT_REQUIRE(emgss_dyn_process(&m, y2, NULL, 0, EMGSS_R(0.01), NULL) == EMGSS_OK);
    XT_CHECK(memcmp(y2, x, sizeof x) == 0);
}

/* Guard canaries: f, h and accel write exactly their lengths. */
static void test_canaries(void)
{
    emgss_dyn_joint J[2]; emgss_dyn_pair P[5]; emgss_dyn_channel C[3]; emgss_dyn_cfg cfg;
    leg_cfg(J, P, C, &cfg);
    emgss_dyn_model m;
    XT_REQUIRE(emgss_dyn_init(&m, &cfg) == EMGSS_OK);
    const emgss_real S = EMGSS_R(-12345.0);
    emgss_real x[6] = {EMGSS_R(0.1), EMGSS_R(0.2), EMGSS_R(0.3), EMGSS_R(0.4), EMGSS_R(0.5), EMGSS_R(0.6)};
    emgss_real u[4] = {EMGSS_R(0.1), EMGSS_R(0.2), EMGSS_R(0.3), EMGSS_R(0.4)};
    emgss_real xn[6 + 8], z[5 + 8], acc[2 + 8];
    for (int i = 0; i < 14; i++) xn[i] = S;
    for (int i = 0; i < 13; i++) z[i] = S;
    for (int i = 0; i < 10; i++) acc[i] = S;
    XT_REQUIRE(emgss_dyn_f(&m, x, u, EMGSS_R(0.01), xn) == EMGSS_OK);
    XT_REQUIRE(emgss_dyn_h(&m, x, z) == EMGSS_OK);
    const emgss_real th[2] = {x[2], x[5]}, thd[2] = {x[1], x[4]};
    XT_REQUIRE(emgss_dyn_accel(&m, th, thd, u, acc) == EMGSS_OK);
    for (int i = 0; i < 6; i++) XT_CHECK(xn[i] != S);
    for (int i = 6; i < 14; i++) XT_CHECK(xn[i] == S);
    for (int i = 0; i < 5; i++) XT_CHECK(z[i] != S);
    for (int i = 5; i < 13; i++) XT_CHECK(z[i] == S);
    for (int i = 2; i < 10; i++) XT_CHECK(acc[i] == S);
    XT_CHECK(acc[0] == xn[0] && acc[1] == xn[3]);
}

/* Config rejection: each invalid field gives its specific status. */
static void test_rejection(void)
{
    emgss_dyn_joint J[2]; emgss_dyn_pair P[5]; emgss_dyn_channel C[3]; emgss_dyn_cfg good;
    leg_cfg(J, P, C, &good);
    emgss_dyn_model m;
    XT_EQ_INT(emgss_dyn_init(&m, &good), EMGSS_OK);
    XT_EQ_INT(emgss_dyn_init(NULL, &good), EMGSS_EINVAL);
    XT_EQ_INT(emgss_dyn_init(&m, NULL), EMGSS_EINVAL);
    emgss_dyn_joint J2[2]; emgss_dyn_pair P2[5]; emgss_dyn_channel C2[3]; emgss_dyn_cfg c;
#define RESET() do { memcpy(J2, J, sizeof J); memcpy(P2, P, sizeof P); memcpy(C2, C, sizeof C); \
    c = good; c.joints = J2; c.pairs = P2; c.channels = C2; } while (0)
#define REJ(stmt, want) do { RESET(); stmt; XT_EQ_INT(emgss_dyn_init(&m, &c), want); } while (0)
    REJ((void)0, EMGSS_OK);
    REJ(c.n_joints = 0, EMGSS_EINVAL);
    REJ(c.n_joints = 5, EMGSS_EINVAL);
    REJ(c.n_joints = 1, EMGSS_EINVAL);       /* pairs then reference joint 1 */
    REJ(c.n_muscles = 0, EMGSS_EINVAL);
    REJ(c.n_muscles = 17, EMGSS_EINVAL);
    REJ(c.n_muscles = 5, EMGSS_EINVAL);      /* muscle 4 acts on no joint */
    REJ(c.n_muscles = 3, EMGSS_EINVAL);      /* pair with muscle 3 out of range */
    REJ(c.n_pairs = 0, EMGSS_EINVAL);
    REJ(c.n_pairs = 33, EMGSS_EINVAL);
    REJ(c.n_pairs = 4, EMGSS_OK);            /* drops GA-ankle: GA still acts on the knee */
    REJ((P2[3] = P2[4], c.n_pairs = 4), EMGSS_EINVAL); /* TA then acts on no joint */
    REJ(c.n_channels = 17, EMGSS_EINVAL);
    REJ(c.joints = NULL, EMGSS_EINVAL);
    REJ(c.pairs = NULL, EMGSS_EINVAL);
    REJ(c.channels = NULL, EMGSS_EINVAL);
    REJ((c.channels = NULL, c.n_channels = 0), EMGSS_OK);
    REJ(c.integrator = (emgss_dyn_integrator)2, EMGSS_EINVAL);
    REJ(P2[1].muscle = 9, EMGSS_EINVAL);
    REJ(P2[1].joint = 2, EMGSS_EINVAL);
    REJ(P2[1].muscle = QF, EMGSS_EINVAL);    /* duplicate (QF, knee) */
    REJ(P2[2].coupled = 2, EMGSS_EINVAL);
    REJ(P2[2].other_joint = KNEE, EMGSS_EINVAL); /* coupled to itself */
    REJ(P2[2].other_joint = 3, EMGSS_EINVAL);
    REJ((P2[1].coupled = 0, P2[1].other_joint = 3), EMGSS_OK); /* ignored when not coupled */
    REJ(C2[0].n_joints = 0, EMGSS_EINVAL);
    REJ(C2[0].n_joints = 3, EMGSS_EINVAL);
    REJ(C2[0].joint[0] = 2, EMGSS_EINVAL);
    REJ(C2[2].joint[1] = 2, EMGSS_EINVAL);
    REJ(C2[2].joint[1] = ANKLE, EMGSS_EINVAL); /* same joint twice */
    REJ(C2[1].joint[1] = 7, EMGSS_OK);        /* unused for a one-joint channel */
    REJ(C2[0].n_feat = 0, EMGSS_EINVAL);
    REJ(C2[0].n_feat = 3, EMGSS_EINVAL);
    REJ(J2[1].damping_per_s = EMGSS_R(-0.1), EMGSS_EINVAL);
    /* non-finite coefficients that are read -> ENUMERIC; unread ones are ignored */
    REJ(J2[0].s5 = (emgss_real)NAN, EMGSS_ENUMERIC);
    REJ(J2[0].damping_per_s = (emgss_real)INFINITY, EMGSS_ENUMERIC);
    REJ(P2[0].s0 = (emgss_real)NAN, EMGSS_ENUMERIC);
    REJ(P2[3].s2 = (emgss_real)INFINITY, EMGSS_ENUMERIC);
    REJ(P2[4].s4 = (emgss_real)-INFINITY, EMGSS_ENUMERIC);
    REJ(P2[2].sx3 = (emgss_real)NAN, EMGSS_ENUMERIC);
    REJ(P2[2].s4x = (emgss_real)INFINITY, EMGSS_ENUMERIC);
    REJ(P2[0].sx1 = (emgss_real)NAN, EMGSS_OK); /* not coupled: unread */
    REJ(C2[0].c[1][5] = (emgss_real)NAN, EMGSS_ENUMERIC);
    REJ(C2[2].c[0][11] = (emgss_real)INFINITY, EMGSS_ENUMERIC);
    REJ(C2[0].c[0][11] = (emgss_real)NAN, EMGSS_OK); /* one-joint channel reads 0..5 */
    REJ(C2[1].c[1][0] = (emgss_real)NAN, EMGSS_OK);  /* channel 1 has one feature */
    /* a structural fault wins over a non-finite one */
    REJ((P2[0].s0 = (emgss_real)NAN, P2[1].joint = 2), EMGSS_EINVAL);
#undef REJ
#undef RESET
    /* the unread fields do not leak into results */
    memcpy(P2, P, sizeof P); memcpy(C2, C, sizeof C);
    c = good; c.pairs = P2; c.channels = C2;
    P2[0].sx1 = (emgss_real)NAN; C2[0].c[0][11] = (emgss_real)NAN; C2[1].c[1][0] = (emgss_real)NAN;
    emgss_dyn_model mg, mb;
    XT_REQUIRE(emgss_dyn_init(&mg, &good) == EMGSS_OK);
    XT_REQUIRE(emgss_dyn_init(&mb, &c) == EMGSS_OK);
    const emgss_real x[6] = {EMGSS_R(0.1), EMGSS_R(0.2), EMGSS_R(0.3), EMGSS_R(0.4), EMGSS_R(0.5), EMGSS_R(0.6)};
    const emgss_real u[4] = {EMGSS_R(0.1), EMGSS_R(0.2), EMGSS_R(0.3), EMGSS_R(0.4)};
    emgss_real a1[6], a2[6], z1[5], z2[5];
    XT_REQUIRE(emgss_dyn_f(&mg, x, u, EMGSS_R(0.01), a1) == EMGSS_OK);
    XT_REQUIRE(emgss_dyn_f(&mb, x, u, EMGSS_R(0.01), a2) == EMGSS_OK);
    XT_REQUIRE(emgss_dyn_h(&mg, x, z1) == EMGSS_OK);
    XT_REQUIRE(emgss_dyn_h(&mb, x, z2) == EMGSS_OK);
    XT_CHECK(memcmp(a1, a2, sizeof a1) == 0 && memcmp(z1, z2, sizeof z1) == 0);
}

/* Non-finite policy: a NaN/Inf state, input or step, or an overflowing exp, gives
 * EMGSS_EMODEL and leaves the output untouched. */
static void test_nonfinite(void)
{
    held_model h;
    paper_model(&h, TAB1_S[0], TAB1_C1[0], TAB1_C2[0], EMGSS_DYN_EULER_PAPER, 0.0);
    emgss_dyn_model m = h.m;
    const emgss_real S = EMGSS_R(4321.0);
    emgss_real out[3] = {S, S, S}, z[2] = {S, S};
    const emgss_real good[3] = {EMGSS_R(0.1), EMGSS_R(0.2), EMGSS_R(0.3)}, u[1] = {EMGSS_R(0.5)};
    for (int i = 0; i < 3; i++) {
        emgss_real x[3] = {good[0], good[1], good[2]};
        x[i] = (emgss_real)NAN;
        XT_EQ_INT(emgss_dyn_f(&m, x, u, EMGSS_R(0.01), out), EMGSS_EMODEL);
        x[i] = (emgss_real)INFINITY;
        XT_EQ_INT(emgss_dyn_f(&m, x, u, EMGSS_R(0.01), out), EMGSS_EMODEL);
        if (i > 0) XT_EQ_INT(emgss_dyn_h(&m, x, z), EMGSS_EMODEL); /* h reads thd, th only */
    }
    const emgss_real un[1] = {(emgss_real)NAN};
    XT_EQ_INT(emgss_dyn_f(&m, good, un, EMGSS_R(0.01), out), EMGSS_EMODEL);
    XT_EQ_INT(emgss_dyn_f(&m, good, u, (emgss_real)NAN, out), EMGSS_EMODEL);
    /* overflow: exp(s4 th) with th = -1e3 (s4 = -0.13): e^130 = 3e56 fits a double but
     * overflows a float; th = -1e4 overflows both */
    const emgss_real big[3] = {EMGSS_R(0.0), EMGSS_R(0.0), EMGSS_R(-1e4)};
    XT_EQ_INT(emgss_dyn_f(&m, big, u, EMGSS_R(0.01), out), EMGSS_EMODEL);
    const emgss_real hz[3] = {EMGSS_R(0.0), EMGSS_R(1e30), EMGSS_R(1e30)};
    XT_EQ_INT(emgss_dyn_h(&m, hz, z), XT_IS_FLOAT ? EMGSS_EMODEL : EMGSS_OK);
    if (XT_IS_FLOAT) XT_CHECK(z[0] == S && z[1] == S);
    for (int i = 0; i < 3; i++) XT_CHECK(out[i] == S);
    emgss_real th = (emgss_real)NAN, thd = EMGSS_R(0.0), acc = S;
    XT_EQ_INT(emgss_dyn_accel(&m, &th, &thd, u, &acc), EMGSS_EMODEL);
    XT_CHECK(acc == S);
    /* process stops at the failing step: earlier rows written, later ones untouched */
    emgss_real x[3] = {EMGSS_R(0.0), EMGSS_R(0.0), EMGSS_R(0.3)}, traj[9];
    const emgss_real us[3] = {EMGSS_R(0.5), (emgss_real)NAN, EMGSS_R(0.5)};
    for (int i = 0; i < 9; i++) traj[i] = S;
    XT_EQ_INT(emgss_dyn_process(&m, x, us, 3, EMGSS_R(0.01), traj), EMGSS_EMODEL);
    XT_CHECK(traj[0] != S && traj[3] == S && traj[8] == S);
    XT_CHECK(memcmp(x, traj, sizeof(emgss_real) * 3) == 0);
}

/* Extra reference (tools/ref/gen_model.py): a float64 numpy twin of this module, 3 joints,
 * 5 muscles, coupled pairs, damping, a two-joint channel; 300 steps of f then h, for both
 * integrators. The model is read from the file's headers. */
static void test_golden_twin(void)
{
    const char *files[2] = {"extra_model_dyn_paper.txt", "extra_model_dyn_semi.txt"};
    for (int fi = 0; fi < 2; fi++) {
        xt_ref r;
        XT_REQUIRE(xt_ref_load(&r, files[fi]) == 0);
        double pv[13 * EMGSS_DYN_MAX_PAIRS], jv[2 * EMGSS_DYN_MAX_JOINTS], cv[28 * EMGSS_DYN_MAX_CHANNELS];
        const size_t np = xt_parse_list(xt_ref_get(&r, "pairs"), pv, EMGSS_ARRAY_LEN(pv)) / 13;
        const size_t nj = xt_parse_list(xt_ref_get(&r, "joints"), jv, EMGSS_ARRAY_LEN(jv)) / 2;
        const size_t nc = xt_parse_list(xt_ref_get(&r, "channels"), cv, EMGSS_ARRAY_LEN(cv)) / 28;
        const size_t nm = (size_t)xt_ref_num(&r, "n_muscles");
        const double T = xt_ref_num(&r, "T");
        emgss_dyn_pair P[EMGSS_DYN_MAX_PAIRS];
        emgss_dyn_joint J[EMGSS_DYN_MAX_JOINTS];
        emgss_dyn_channel C[EMGSS_DYN_MAX_CHANNELS];
        memset(P, 0, sizeof P); memset(J, 0, sizeof J); memset(C, 0, sizeof C);
        for (size_t i = 0; i < np; i++) {
            const double *v = pv + 13 * i;
            fill_pair(&P[i], (int)v[0], (int)v[1], v + 2, 5);
            P[i].coupled = (uint8_t)v[7]; P[i].other_joint = (uint8_t)v[8];
            P[i].sx1 = (emgss_real)v[9]; P[i].sx2 = (emgss_real)v[10]; P[i].sx3 = (emgss_real)v[11]; P[i].s4x = (emgss_real)v[12];
        }
        for (size_t j = 0; j < nj; j++) { J[j].s5 = (emgss_real)jv[2 * j]; J[j].damping_per_s = (emgss_real)jv[2 * j + 1]; }
        for (size_t c = 0; c < nc; c++) {
            const double *v = cv + 28 * c;
            C[c].n_joints = (uint8_t)v[0]; C[c].joint[0] = (uint8_t)v[1]; C[c].joint[1] = (uint8_t)v[2];
            C[c].n_feat = (uint8_t)v[3];
            for (int f = 0; f < 2; f++)
                for (int k = 0; k < 12; k++) C[c].c[f][k] = (emgss_real)v[4 + 12 * f + k];
        }
        const int semi = strcmp(xt_ref_get(&r, "integrator"), "semi") == 0;
        emgss_dyn_cfg cfg = {(uint8_t)nj, (uint8_t)nm, (uint8_t)np, (uint8_t)nc, J, P, C,
                             semi ? EMGSS_DYN_SEMI_IMPLICIT : EMGSS_DYN_EULER_PAPER};
        emgss_dyn_model m;
        XT_REQUIRE(emgss_dyn_init(&m, &cfg) == EMGSS_OK);
        const size_t ns = emgss_dyn_state_len(&m), nz = emgss_dyn_meas_len(&m);
        XT_REQUIRE(r.cols == 1 + nm + ns + nz);
        double x0v[EMGSS_DYN_MAX_STATE];
        XT_REQUIRE(xt_parse_list(xt_ref_get(&r, "x0"), x0v, EMGSS_DYN_MAX_STATE) == ns);
        emgss_real x[EMGSS_DYN_MAX_STATE], u[EMGSS_DYN_MAX_MUSCLES], z[EMGSS_DYN_MAX_MEAS];
        for (size_t i = 0; i < ns; i++) x[i] = (emgss_real)x0v[i];
        double *cx = malloc(r.rows * ns * sizeof *cx), *rx = malloc(r.rows * ns * sizeof *rx);
        double *cz = malloc(r.rows * nz * sizeof *cz), *rz = malloc(r.rows * nz * sizeof *rz);
        XT_REQUIRE(cx && rx && cz && rz);
        for (size_t k = 0; k < r.rows; k++) {
            for (size_t i = 0; i < nm; i++) u[i] = (emgss_real)xt_ref_at(&r, k, 1 + i);
            XT_REQUIRE(emgss_dyn_process(&m, x, u, 1, (emgss_real)T, NULL) == EMGSS_OK);
            XT_REQUIRE(emgss_dyn_h(&m, x, z) == EMGSS_OK);
            for (size_t i = 0; i < ns; i++) { cx[k * ns + i] = (double)x[i]; rx[k * ns + i] = xt_ref_at(&r, k, 1 + nm + i); }
            for (size_t i = 0; i < nz; i++) { cz[k * nz + i] = (double)z[i]; rz[k * nz + i] = xt_ref_at(&r, k, 1 + nm + ns + i); }
        }
        const double ex = xt_nw_err(cx, rx, r.rows * ns, 1, 1), ez = xt_nw_err(cz, rz, r.rows * nz, 1, 1);
        /* double: the file's 1e-12 (rounding order differs from numpy; measured <= 6e-16).
         * float: 300 steps of float rounding through the recursion, measured <= 1.3e-6
         * normwise; 2e-5 leaves a factor 16 */
        const double tol = XT_TOL(1e-12, 2e-5);
        printf("%s: x nw err %.3g, z nw err %.3g (tol %.3g)\n", files[fi], ex, ez, tol);
        XT_CHECK(ex <= tol && ez <= tol);
        free(cx); free(rx); free(cz); free(rz);
        xt_ref_free(&r);
    }
}

int main(void)
{
    test_golden_twin();
    test_paper_reduction();
    test_paper_point();
    test_golden_ukf_models();
    test_two_joint_muscle();
    test_regressors();
    test_integrators();
    test_split_and_determinism();
    test_canaries();
    test_rejection();
    test_nonfinite();
    return XT_DONE();
}
