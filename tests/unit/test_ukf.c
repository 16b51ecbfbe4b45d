/* SPDX-License-Identifier: MIT */
/* test_ukf.c: UKF API, config rejection, reset determinism, split/copy equality, guard canaries,
 * non-finite and non-positive-definite policy, masks and sigma-point modes. */
#include <string.h>
#include "emgss/ukf.h"
#include "internal/math.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

/* A small nonlinear model: damped pendulum-like joint, x = [th, thd, bias], u = [torque];
 * h = [th, sin th, thd^2 + th, bias + thd]. */
typedef struct tmodel {
    int fail_f, fail_h;      /* return EMGSS_EMODEL when set */
    int nan_f, nan_h;        /* write a NaN when set */
    long calls_f, calls_h;
} tmodel;

static emgss_status f_t(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt,
                        emgss_real *xn)
{
    tmodel *t = user;
    t->calls_f++;
    if (t->fail_f) return EMGSS_EMODEL;
    const emgss_real tq = u ? u[0] : EMGSS_R(0.0);
    xn[0] = x[0] + dt * x[1];
    xn[1] = x[1] + dt * (-EMGSS_R(4.0) * emgss_sin(x[0]) - EMGSS_R(0.5) * x[1] + tq + x[2]);
    xn[2] = EMGSS_R(0.99) * x[2];
    if (t->nan_f) xn[1] = (emgss_real)NAN;
    return EMGSS_OK;
}

static emgss_status h_t(void *user, const emgss_real *x, emgss_real *z)
{
    tmodel *t = user;
    t->calls_h++;
    if (t->fail_h) return EMGSS_EMODEL;
    z[0] = x[0];
    z[1] = emgss_sin(x[0]);
    z[2] = x[1] * x[1] + x[0];
    z[3] = x[2] + x[1];
    if (t->nan_h) z[2] = (emgss_real)NAN;
    return EMGSS_OK;
}

enum { N = 3, M = 4 };
static const emgss_real X0[N] = {EMGSS_R(0.3), EMGSS_R(0.0), EMGSS_R(0.1)};
static const emgss_real P0[N * N] = {EMGSS_R(0.2), EMGSS_R(0.01), 0, EMGSS_R(0.01), EMGSS_R(0.3), 0,
                                     0, 0, EMGSS_R(0.05)};
static const emgss_real Q[N * N] = {EMGSS_R(1e-4), 0, 0, 0, EMGSS_R(1e-3), 0, 0, 0, EMGSS_R(1e-5)};
static const emgss_real R[M * M] = {EMGSS_R(0.01), 0, 0, 0, 0, EMGSS_R(0.02), EMGSS_R(0.001), 0,
                                    0, EMGSS_R(0.001), EMGSS_R(0.03), 0, 0, 0, 0, EMGSS_R(0.01)};
static const emgss_real RD[M] = {EMGSS_R(0.01), EMGSS_R(0.02), EMGSS_R(0.03), EMGSS_R(0.01)};

/* h restricted to channels 0, 2, 3 (for the masked-update comparison). */
static emgss_status h_t3(void *user, const emgss_real *x, emgss_real *z)
{
    emgss_real full[M] = {0};
    emgss_status st = h_t(user, x, full);
    z[0] = full[0]; z[1] = full[2]; z[2] = full[3];
    return st;
}

static emgss_ukf_cfg make_cfg(tmodel *t)
{
    emgss_ukf_cfg c;
    emgss_ukf_cfg_default(&c);
    c.n = N;
    c.m = M;
    c.f = f_t;
    c.h = h_t;
    c.user = t;
    return c;
}

/* Deterministic inputs and measurements for step s. */
static void step_data(int s, emgss_real *u, emgss_real *z)
{
    const double t = 0.01 * s;
    u[0] = (emgss_real)(0.5 * sin(2.0 * t));
    const double th = 0.3 * cos(1.3 * t), thd = -0.39 * sin(1.3 * t);
    z[0] = (emgss_real)(th + 0.05 * sin(17.0 * t));
    z[1] = (emgss_real)(sin(th) - 0.03 * cos(11.0 * t));
    z[2] = (emgss_real)(thd * thd + th + 0.02 * sin(7.0 * t));
    z[3] = (emgss_real)(0.1 + thd + 0.04 * cos(5.0 * t));
}

static void run(emgss_ukf *k, int from, int to)
{
    for (int s = from; s < to; s++) {
        emgss_real u[1], z[M];
        step_data(s, u, z);
        XT_REQUIRE(emgss_ukf_predict(k, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_update(k, z, R) == EMGSS_OK);
    }
}

static int same_state(const emgss_ukf *a, const emgss_ukf *b)
{
    return memcmp(a->x, b->x, N * sizeof a->x[0]) == 0 &&
           memcmp(a->P, b->P, N * N * sizeof a->P[0]) == 0 &&
           memcmp(&a->nis, &b->nis, sizeof a->nis) == 0;
}

static void test_config_rejection(void)
{
    tmodel t = {0};
    static emgss_ukf k;
    emgss_ukf_cfg c = make_cfg(&t);
    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_OK);
    XT_EQ_INT(emgss_ukf_init(NULL, &c, X0, P0), EMGSS_EINVAL);
    XT_EQ_INT(emgss_ukf_init(&k, NULL, X0, P0), EMGSS_EINVAL);
    XT_EQ_INT(emgss_ukf_init(&k, &c, NULL, P0), EMGSS_EINVAL);
    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, NULL), EMGSS_EINVAL);
    c = make_cfg(&t); c.n = 0;                    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.n = EMGSS_UKF_MAX_N + 1;  XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.m = 0;                    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.m = EMGSS_UKF_MAX_M + 1;  XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.alpha = 0;                XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.alpha = EMGSS_R(-0.5);    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.alpha = (emgss_real)NAN;  XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.beta = (emgss_real)INFINITY; XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.kappa = (emgss_real)NAN;  XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.kappa = EMGSS_R(-3.0);    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL); /* n + kappa = 0 */
    c = make_cfg(&t); c.kappa = EMGSS_R(-2.5);    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_OK);     /* n + kappa > 0 */
    c = make_cfg(&t); c.f = NULL;                 XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.h = NULL;                 XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t); c.sigma_mode = (emgss_ukf_sigma_mode)7; XT_EQ_INT(emgss_ukf_init(&k, &c, X0, P0), EMGSS_EINVAL);
    c = make_cfg(&t);
    const emgss_real notpd[N * N] = {1, 0, 0, 0, 0, 0, 0, 0, 1};
    const emgss_real indef[N * N] = {1, 2, 0, 2, 1, 0, 0, 0, 1};
    const emgss_real negd[N * N] = {1, 0, 0, 0, -1, 0, 0, 0, 1};
    const emgss_real nanP[N * N] = {1, 0, 0, (emgss_real)NAN, 1, 0, 0, 0, 1};
    const emgss_real nanx[N] = {0, (emgss_real)NAN, 0};
    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, notpd), EMGSS_ENUMERIC);
    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, indef), EMGSS_ENUMERIC);
    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, negd), EMGSS_ENUMERIC);
    XT_EQ_INT(emgss_ukf_init(&k, &c, X0, nanP), EMGSS_ENUMERIC);
    XT_EQ_INT(emgss_ukf_init(&k, &c, nanx, P0), EMGSS_ENUMERIC);
    /* capacity limits are accepted */
    c = make_cfg(&t); c.n = EMGSS_UKF_MAX_N; c.m = EMGSS_UKF_MAX_M;
    emgss_real xb[EMGSS_UKF_MAX_N] = {0}, Pb[EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N] = {0};
    for (size_t i = 0; i < EMGSS_UKF_MAX_N; i++) Pb[i * EMGSS_UKF_MAX_N + i] = 1;
    XT_EQ_INT(emgss_ukf_init(&k, &c, xb, Pb), EMGSS_OK);
}

static void test_weights_and_init(void)
{
    tmodel t = {0};
    static emgss_ukf k;
    emgss_ukf_cfg c = make_cfg(&t);
    c.alpha = EMGSS_R(1.0); c.beta = EMGSS_R(2.0); c.kappa = EMGSS_R(1.0);
    XT_REQUIRE(emgss_ukf_init(&k, &c, X0, P0) == EMGSS_OK);
    /* lambda = 1*(3+1) - 3 = 1; n + lambda = 4; Wm0 = 1/4, Wc0 = 1/4 + 2, Wi = 1/8 */
    XT_NEAR(k.lambda, 1.0, 0, 1e-15);
    XT_NEAR(k.Wm[0], 0.25, 0, 1e-7);
    XT_NEAR(k.Wc[0], 2.25, 0, 1e-7);
    double sm = 0, sc = 0;
    for (size_t i = 0; i < 2 * N + 1; i++) sm += (double)k.Wm[i];
    for (size_t i = 1; i < 2 * N + 1; i++) { XT_NEAR(k.Wm[i], 0.125, 0, 1e-7); XT_NEAR(k.Wc[i], 0.125, 0, 1e-7); sc += (double)k.Wc[i]; }
    XT_NEAR(sm, 1.0, 1e-7, 0);
    XT_NEAR(sc + (double)k.Wc[0], 1.0 + 2.0 - 1.0 + 1.0, 1e-7, 0);
    XT_NEAR(k.gamma, 2.0, 0, 1e-7);
    XT_CHECK(memcmp(k.x, X0, sizeof X0) == 0);
    XT_CHECK(memcmp(k.P, P0, sizeof P0) == 0);
    XT_CHECK(k.nis == 0 && k.m_used == 0);
    /* Only the lower triangle of P0 is read: garbage above the diagonal is ignored. */
    emgss_real Pg[N * N];
    memcpy(Pg, P0, sizeof Pg);
    Pg[1] = EMGSS_R(99.0); Pg[2] = (emgss_real)NAN;
    static emgss_ukf k2;
    XT_REQUIRE(emgss_ukf_init(&k2, &c, X0, Pg) == EMGSS_OK);
    XT_CHECK(memcmp(k2.P, P0, sizeof P0) == 0);
}

static void test_reset_and_copy(void)
{
    tmodel t = {0};
    static emgss_ukf a, b, c2;
    emgss_ukf_cfg c = make_cfg(&t);
    XT_REQUIRE(emgss_ukf_init(&a, &c, X0, P0) == EMGSS_OK);
    XT_REQUIRE(emgss_ukf_init(&b, &c, X0, P0) == EMGSS_OK);
    run(&a, 0, 50);
    emgss_ukf_reset(&a);
    XT_CHECK(same_state(&a, &b));
    run(&a, 0, 80);
    run(&b, 0, 80);
    XT_CHECK(same_state(&a, &b));  /* reset then run == fresh then run, bit for bit */
    /* Re-init determinism: init over a used object equals a fresh one. */
    XT_REQUIRE(emgss_ukf_init(&a, &c, X0, P0) == EMGSS_OK);
    run(&a, 0, 80);
    XT_CHECK(same_state(&a, &b));

    /* Split runs: 0..37 then a struct copy continues 37..80: equals one run 0..80. */
    XT_REQUIRE(emgss_ukf_init(&a, &c, X0, P0) == EMGSS_OK);
    run(&a, 0, 37);
    c2 = a;  /* a struct copy is a complete, independent copy */
    run(&c2, 37, 80);
    run(&a, 37, 80);
    XT_CHECK(same_state(&c2, &b));
    XT_CHECK(same_state(&a, &b));

    /* Several predicts without update (no measurement) and an update after them. */
    static emgss_ukf p1, p2;
    XT_REQUIRE(emgss_ukf_init(&p1, &c, X0, P0) == EMGSS_OK);
    p2 = p1;
    emgss_real u[1], z[M];
    step_data(3, u, z);
    for (int i = 0; i < 5; i++) XT_CHECK(emgss_ukf_predict(&p1, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
    for (int i = 0; i < 5; i++) XT_CHECK(emgss_ukf_predict(&p2, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
    XT_CHECK(same_state(&p1, &p2));
    XT_CHECK(emgss_ukf_update(&p1, z, R) == EMGSS_OK);
    XT_CHECK(emgss_ukf_update(&p1, z, R) == EMGSS_OK);  /* two updates in a row are allowed */
    XT_CHECK(emgss_isfinite(p1.x[0]) && p1.P[0] > 0);
}

static void test_masks_and_forms(void)
{
    tmodel t = {0};
    static emgss_ukf a, b;
    emgss_ukf_cfg c = make_cfg(&t);
    const emgss_real Rdiag_full[M * M] = {RD[0], 0, 0, 0, 0, RD[1], 0, 0, 0, 0, RD[2], 0, 0, 0, 0, RD[3]};
    const uint8_t all[M] = {1, 1, 1, 1};
    XT_REQUIRE(emgss_ukf_init(&a, &c, X0, P0) == EMGSS_OK);
    XT_REQUIRE(emgss_ukf_init(&b, &c, X0, P0) == EMGSS_OK);
    for (int s = 0; s < 40; s++) {
        emgss_real u[1], z[M];
        step_data(s, u, z);
        XT_REQUIRE(emgss_ukf_predict(&a, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_predict(&b, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        /* full mask + full R == plain update; diagonal form == full R with zero off-diagonals */
        XT_REQUIRE(emgss_ukf_update_masked(&a, z, Rdiag_full, EMGSS_UKF_R_FULL, all) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_update_masked(&b, z, RD, EMGSS_UKF_R_DIAG, NULL) == EMGSS_OK);
        XT_CHECK(same_state(&a, &b));
        XT_EQ_INT(a.m_used, M);
    }

    /* A masked channel: its z may be NaN; the result equals a 3-measurement filter. */
    const uint8_t mask[M] = {1, 0, 1, 1};
    emgss_real u[1], z[M];
    step_data(41, u, z);
    XT_REQUIRE(emgss_ukf_predict(&a, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
    b = a;
    z[1] = (emgss_real)NAN;
    XT_CHECK(emgss_ukf_update_masked(&a, z, R, EMGSS_UKF_R_FULL, mask) == EMGSS_OK);
    XT_EQ_INT(a.m_used, 3);
    XT_EQ_INT(a.idx[0], 0); XT_EQ_INT(a.idx[1], 2); XT_EQ_INT(a.idx[2], 3);
    XT_CHECK(emgss_isfinite(a.x[0]) && emgss_isfinite(a.nis));
    /* Compare with a 3-measurement filter on channels 0, 2, 3 with R's sub-matrix. */
    {
        static emgss_ukf k3;
        emgss_ukf_cfg c3 = make_cfg(&t);
        c3.m = 3;
        c3.h = h_t3;
        XT_REQUIRE(emgss_ukf_init(&k3, &c3, X0, P0) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_set_state(&k3, b.x, b.P) == EMGSS_OK);
        const emgss_real z3[3] = {z[0], z[2], z[3]};
        const emgss_real R3[9] = {R[0], R[2], R[3], R[8], R[10], R[11], R[12], R[14], R[15]};
        XT_REQUIRE(emgss_ukf_update(&k3, z3, R3) == EMGSS_OK);
        XT_ARRAY_NEAR(k3.x, a.x, N, 0.0, XT_TOL(1e-13, 1e-5));
        XT_ARRAY_NEAR(k3.P, a.P, N * N, 1e-15, XT_TOL(1e-12, 1e-4));
        XT_NEAR(k3.nis, a.nis, 1e-15, XT_TOL(1e-12, 1e-4));
    }
    {
        emgss_real S[3 * 3], K[N * 3];
        emgss_ukf_get_S(&a, S);
        emgss_ukf_get_gain(&a, K);
        /* S = Sh + R_sub: its R part shows in the off-diagonal (0,2) <-> R[1][2] is dropped */
        XT_CHECK(S[0 * 3 + 1] == S[1 * 3 + 0]);
        /* K S = Pxz = sum_i Wc_i (X_i - x-)(Z_i - zp)^T (the update's points and h, the
         * prior x- = b.x; formed here in double: the filter does not keep Pxz) */
        for (size_t r = 0; r < N; r++)
            for (size_t j = 0; j < 3; j++) {
                double ks = 0, pxz = 0;
                for (size_t l = 0; l < 3; l++) ks += (double)K[r * 3 + l] * (double)S[l * 3 + j];
                for (size_t i = 0; i < 2 * N + 1; i++)
                    pxz += (double)a.Wc[i] * ((double)a.sigmas[i * N + r] - (double)b.x[r]) *
                           ((double)a.sigmas_fh[i * 3 + j] - (double)a.zp[j]);
                XT_NEAR(ks, pxz, XT_TOL(1e-14, 1e-6), XT_TOL(1e-10, 1e-4));
            }
    }
    /* No channel present: nothing changes. */
    const uint8_t none[M] = {0, 0, 0, 0};
    static emgss_ukf keep;
    keep = b;
    XT_CHECK(emgss_ukf_update_masked(&b, z, R, EMGSS_UKF_R_FULL, none) == EMGSS_OK);
    XT_CHECK(memcmp(keep.x, b.x, sizeof b.x) == 0 && memcmp(keep.P, b.P, sizeof b.P) == 0);
    XT_EQ_INT(b.m_used, 0);
}

/* EMGSS_UKF_R_SYM (an exactly symmetric R, upper triangle read) gives R_FULL's results bit
 * for bit; R_FULL reads only the lower triangle (its upper one is garbage here), with all
 * channels and with a mask. */
static void test_r_sym(void)
{
    tmodel t = {0};
    static emgss_ukf a, b;
    emgss_ukf_cfg c = make_cfg(&t);
    emgss_real Rlow[M * M];
    for (size_t i = 0; i < M; i++)
        for (size_t j = 0; j < M; j++) Rlow[i * M + j] = j <= i ? R[i * M + j] : EMGSS_R(-1e30);
    XT_REQUIRE(emgss_ukf_init(&a, &c, X0, P0) == EMGSS_OK);
    XT_REQUIRE(emgss_ukf_init(&b, &c, X0, P0) == EMGSS_OK);
    const uint8_t mask[M] = {1, 0, 1, 1};
    for (int s = 0; s < 40; s++) {
        emgss_real u[1], z[M];
        step_data(s, u, z);
        XT_REQUIRE(emgss_ukf_predict(&a, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_predict(&b, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        const uint8_t *pr = (s % 3 == 2) ? mask : NULL;
        XT_REQUIRE(emgss_ukf_update_masked(&a, z, Rlow, EMGSS_UKF_R_FULL, pr) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_update_masked(&b, z, R, EMGSS_UKF_R_SYM, pr) == EMGSS_OK);
        XT_CHECK_MSG(same_state(&a, &b), "step %d", s);
    }
}

static void test_reuse_mode(void)
{
    tmodel t = {0};
    static emgss_ukf a, r;
    emgss_ukf_cfg c = make_cfg(&t);
    XT_REQUIRE(emgss_ukf_init(&a, &c, X0, P0) == EMGSS_OK);
    c.sigma_mode = EMGSS_UKF_SIGMA_REUSE;
    XT_REQUIRE(emgss_ukf_init(&r, &c, X0, P0) == EMGSS_OK);
    double maxdiff = 0;
    for (int s = 0; s < 200; s++) {
        emgss_real u[1], z[M];
        step_data(s, u, z);
        XT_REQUIRE(emgss_ukf_predict(&a, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_predict(&r, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        long hc = t.calls_h;
        XT_REQUIRE(emgss_ukf_update(&a, z, R) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_update(&r, z, R) == EMGSS_OK);
        XT_CHECK(t.calls_h - hc == 2 * (2 * N + 1));
        for (size_t i = 0; i < N; i++) {
            double d = fabs((double)a.x[i] - (double)r.x[i]);
            if (d > maxdiff) maxdiff = d;
        }
        /* P stays exactly symmetric */
        for (size_t i = 0; i < N; i++)
            for (size_t j = 0; j < i; j++) XT_CHECK(r.P[i * N + j] == r.P[j * N + i]);
    }
    /* Same estimator up to the (small) effect of Q on S and Pxz. */
    printf("reuse vs redraw: max |dx| = %.3g over 200 steps\n", maxdiff);
    XT_CHECK(maxdiff < 0.05);
    XT_CHECK(maxdiff > 0.0);
    /* update without predict in REUSE mode falls back to re-drawing */
    emgss_real u[1], z[M];
    step_data(7, u, z);
    XT_CHECK(emgss_ukf_update(&r, z, R) == EMGSS_OK);
}

/* Everything a failing call could touch, for "unchanged" checks. */
static int state_equal(const emgss_ukf *a, const emgss_ukf *b)
{
    return same_state(a, b) && a->m_used == b->m_used;
}

static void test_nonfinite_and_failures(void)
{
    tmodel t = {0};
    static emgss_ukf k, before, fresh;
    emgss_ukf_cfg c = make_cfg(&t);
    XT_REQUIRE(emgss_ukf_init(&k, &c, X0, P0) == EMGSS_OK);
    run(&k, 0, 10);
    emgss_real u[1], z[M];
    step_data(10, u, z);

    /* NaN / Inf measurement: EMGSS_ENUMERIC, x and P untouched. */
    XT_REQUIRE(emgss_ukf_predict(&k, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
    before = k;
    emgss_real zb[M];
    memcpy(zb, z, sizeof zb); zb[2] = (emgss_real)NAN;
    XT_EQ_INT(emgss_ukf_update(&k, zb, R), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));
    memcpy(zb, z, sizeof zb); zb[0] = (emgss_real)INFINITY;
    XT_EQ_INT(emgss_ukf_update(&k, zb, R), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));

    /* h writes a NaN: non-finite innovation -> ENUMERIC; h fails -> EMODEL. */
    t.nan_h = 1;
    XT_EQ_INT(emgss_ukf_update(&k, z, R), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));
    t.nan_h = 0; t.fail_h = 1;
    XT_EQ_INT(emgss_ukf_update(&k, z, R), EMGSS_EMODEL);
    XT_CHECK(state_equal(&k, &before));
    t.fail_h = 0;

    /* NaN or Inf in R: S is not PD / not finite -> ENUMERIC. */
    emgss_real Rb[M * M];
    memcpy(Rb, R, sizeof Rb); Rb[1 * M + 1] = (emgss_real)NAN;
    XT_EQ_INT(emgss_ukf_update(&k, z, Rb), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));
    memcpy(Rb, R, sizeof Rb); Rb[3 * M + 3] = -EMGSS_R(10.0);  /* not positive definite */
    XT_EQ_INT(emgss_ukf_update(&k, z, Rb), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));
    XT_EQ_INT(emgss_ukf_update(&k, z, R), EMGSS_OK);  /* the filter goes on */

    /* f fails / writes NaN: predict returns EMODEL / ENUMERIC and leaves x, P alone. */
    before = k;
    t.fail_f = 1;
    XT_EQ_INT(emgss_ukf_predict(&k, u, Q, EMGSS_R(0.01)), EMGSS_EMODEL);
    XT_CHECK(state_equal(&k, &before));
    t.fail_f = 0; t.nan_f = 1;
    XT_EQ_INT(emgss_ukf_predict(&k, u, Q, EMGSS_R(0.01)), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));
    t.nan_f = 0;
    /* NaN dt reaches f and gives a non-finite prior. */
    XT_EQ_INT(emgss_ukf_predict(&k, u, Q, (emgss_real)NAN), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));

    /* A non-positive-definite covariance: Q with a large negative entry makes P- indefinite. */
    emgss_real Qbad[N * N];
    memcpy(Qbad, Q, sizeof Qbad); Qbad[1 * N + 1] = -EMGSS_R(100.0);
    XT_EQ_INT(emgss_ukf_predict(&k, u, Qbad, EMGSS_R(0.01)), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));
    /* ... and the filter works on afterwards, bit for bit as if the refused calls had not
     * happened (a refused candidate's factor is not kept: the next step factorises P again). */
    {
        static emgss_ukf ref;
        ref = before;
        XT_EQ_INT(emgss_ukf_predict(&k, u, Q, EMGSS_R(0.01)), EMGSS_OK);
        XT_EQ_INT(emgss_ukf_update(&k, z, R), EMGSS_OK);
        XT_REQUIRE(emgss_ukf_predict(&ref, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_update(&ref, z, R) == EMGSS_OK);
        XT_CHECK(state_equal(&k, &ref));
    }

    /* set_state rejects a non-PD P and a NaN x, unchanged; accepts an inflated P. */
    before = k;
    const emgss_real Pbad[N * N] = {1, 0, 0, 0, -1, 0, 0, 0, 1};
    const emgss_real xbad[N] = {(emgss_real)NAN, 0, 0};
    XT_EQ_INT(emgss_ukf_set_state(&k, NULL, Pbad), EMGSS_ENUMERIC);
    XT_EQ_INT(emgss_ukf_set_state(&k, xbad, NULL), EMGSS_ENUMERIC);
    XT_EQ_INT(emgss_ukf_set_state(&k, xbad, P0), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));
    {   /* the rejected P's factor is not kept either */
        static emgss_ukf kk, ref;
        kk = k;
        ref = before;
        XT_REQUIRE(emgss_ukf_predict(&kk, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_predict(&ref, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
        XT_CHECK(state_equal(&kk, &ref));
    }
    emgss_real Pinf[N * N];
    for (size_t i = 0; i < N * N; i++) Pinf[i] = EMGSS_R(10.0) * k.P[i];
    XT_EQ_INT(emgss_ukf_set_state(&k, NULL, Pinf), EMGSS_OK);
    XT_CHECK(memcmp(k.P, Pinf, sizeof Pinf) == 0 && memcmp(k.x, before.x, N * sizeof k.x[0]) == 0);
    run(&k, 11, 30);
    XT_CHECK(emgss_isfinite(k.x[0]));

    /* Recovery by reset: identical to a fresh filter afterwards. */
    XT_EQ_INT(emgss_ukf_predict(&k, u, Qbad, EMGSS_R(0.01)), EMGSS_ENUMERIC);
    emgss_ukf_reset(&k);
    XT_REQUIRE(emgss_ukf_init(&fresh, &c, X0, P0) == EMGSS_OK);
    run(&k, 0, 20);
    run(&fresh, 0, 20);
    XT_CHECK(same_state(&k, &fresh));

    /* REUSE mode: a failing predict also leaves the state alone. */
    c.sigma_mode = EMGSS_UKF_SIGMA_REUSE;
    XT_REQUIRE(emgss_ukf_init(&k, &c, X0, P0) == EMGSS_OK);
    before = k;
    XT_EQ_INT(emgss_ukf_predict(&k, u, Qbad, EMGSS_R(0.01)), EMGSS_ENUMERIC);
    XT_CHECK(state_equal(&k, &before));
}

/* Guard canaries: outputs written into caller buffers stop at their length; inputs are const
 * and stay unchanged; the object itself never writes outside its struct. */
#define CAN EMGSS_R(-12345.5)
static void test_canaries(void)
{
    tmodel t = {0};
    static struct { emgss_real pre[8]; emgss_ukf k; emgss_real post[8]; } g;
    for (int i = 0; i < 8; i++) g.pre[i] = g.post[i] = CAN;
    emgss_ukf_cfg c = make_cfg(&t);
    emgss_real x0[N + 8], p0[N * N + 8], q[N * N + 8], r[M * M + 8], z[M + 8], u[1 + 8];
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(x0); i++) x0[i] = i < N ? X0[i] : CAN;
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(p0); i++) p0[i] = i < N * N ? P0[i] : CAN;
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(q); i++) q[i] = i < N * N ? Q[i] : CAN;
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(r); i++) r[i] = i < M * M ? R[i] : CAN;
    XT_REQUIRE(emgss_ukf_init(&g.k, &c, x0, p0) == EMGSS_OK);
    emgss_real S[M * M + 8], K[N * M + 8];
    for (int s = 0; s < 20; s++) {
        for (size_t i = 0; i < EMGSS_ARRAY_LEN(z); i++) z[i] = CAN;
        for (size_t i = 0; i < EMGSS_ARRAY_LEN(u); i++) u[i] = CAN;
        step_data(s, u, z);
        XT_REQUIRE(emgss_ukf_predict(&g.k, u, q, EMGSS_R(0.01)) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_update(&g.k, z, r) == EMGSS_OK);
        for (size_t i = M; i < EMGSS_ARRAY_LEN(z); i++) XT_CHECK(z[i] == CAN);
        for (size_t i = 1; i < EMGSS_ARRAY_LEN(u); i++) XT_CHECK(u[i] == CAN);
    }
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(S); i++) S[i] = CAN;
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(K); i++) K[i] = CAN;
    emgss_ukf_get_S(&g.k, S);
    emgss_ukf_get_gain(&g.k, K);
    for (size_t i = 0; i < M * M; i++) XT_CHECK(S[i] != CAN && emgss_isfinite(S[i]));
    for (size_t i = M * M; i < EMGSS_ARRAY_LEN(S); i++) XT_CHECK(S[i] == CAN);
    for (size_t i = 0; i < N * M; i++) XT_CHECK(K[i] != CAN && emgss_isfinite(K[i]));
    for (size_t i = N * M; i < EMGSS_ARRAY_LEN(K); i++) XT_CHECK(K[i] == CAN);
    /* inputs unchanged */
    XT_CHECK(memcmp(x0, X0, sizeof X0) == 0 && memcmp(p0, P0, sizeof P0) == 0);
    XT_CHECK(memcmp(q, Q, sizeof Q) == 0 && memcmp(r, R, sizeof R) == 0);
    for (size_t i = N; i < EMGSS_ARRAY_LEN(x0); i++) XT_CHECK(x0[i] == CAN);
    for (int i = 0; i < 8; i++) XT_CHECK(g.pre[i] == CAN && g.post[i] == CAN);
    /* the read-only arrays past n (resp. m_used) are untouched by the steps */
    for (size_t i = N; i < EMGSS_UKF_MAX_N; i++) XT_CHECK(g.k.x[i] == 0);
    for (size_t i = N * N; i < EMGSS_UKF_MAX_N * EMGSS_UKF_MAX_N; i++) XT_CHECK(g.k.P[i] == 0);
    for (size_t i = 2 * N + 1; i < EMGSS_UKF_MAX_SIGMA; i++) XT_CHECK(g.k.Wm[i] == 0 && g.k.Wc[i] == 0);
}

/* After a refused update, get_S / get_gain never return a mix of two updates: either the last
 * successful update's S and K, or nothing (S_out / K_out untouched). Regression: they read the
 * refused update's partial factor with the last good update's m_used. */
static void test_diag_after_refused_update(void)
{
    tmodel t = {0};
    static emgss_ukf k;
    emgss_ukf_cfg c = make_cfg(&t);
    XT_REQUIRE(emgss_ukf_init(&k, &c, X0, P0) == EMGSS_OK);
    run(&k, 0, 5);
    emgss_real u[1], z[M];
    step_data(5, u, z);
    const uint8_t mask[M] = {1, 0, 1, 1};
    XT_REQUIRE(emgss_ukf_predict(&k, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
    XT_REQUIRE(emgss_ukf_update_masked(&k, z, R, EMGSS_UKF_R_FULL, mask) == EMGSS_OK);
    emgss_real S_good[3 * 3], K_good[N * 3], S[M * M], K[N * M];
    XT_EQ_INT(emgss_ukf_get_S(&k, S_good), 3);
    XT_EQ_INT(emgss_ukf_get_gain(&k, K_good), 3);
    /* a refused update that fails before forming S (non-finite z) keeps them */
    emgss_real zb[M];
    memcpy(zb, z, sizeof zb);
    zb[0] = (emgss_real)NAN;
    XT_EQ_INT(emgss_ukf_update(&k, zb, R), EMGSS_ENUMERIC);
    XT_EQ_INT(emgss_ukf_get_S(&k, S), 3);
    XT_CHECK(memcmp(S, S_good, sizeof S_good) == 0);
    XT_EQ_INT(emgss_ukf_get_gain(&k, K), 3);
    XT_CHECK(memcmp(K, K_good, sizeof K_good) == 0);
    /* one refused while forming S (R not positive definite), with all 4 channels */
    step_data(6, u, z);
    XT_REQUIRE(emgss_ukf_predict(&k, u, Q, EMGSS_R(0.01)) == EMGSS_OK);
    emgss_real Rb[M * M];
    memcpy(Rb, R, sizeof Rb);
    Rb[3 * M + 3] = -EMGSS_R(10.0);
    XT_EQ_INT(emgss_ukf_update(&k, z, Rb), EMGSS_ENUMERIC);
    XT_EQ_INT(k.m_used, 3);   /* transactional: the last good update's m_used */
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(S); i++) S[i] = CAN;
    for (size_t i = 0; i < EMGSS_ARRAY_LEN(K); i++) K[i] = CAN;
    const size_t ms = emgss_ukf_get_S(&k, S), mk = emgss_ukf_get_gain(&k, K);
    XT_EQ_INT(ms, mk);
    int untouched = 1, good = 1;
    for (size_t i = 0; i < 9; i++) {
        untouched &= S[i] == CAN;
        good &= S[i] == S_good[i];
    }
    XT_CHECK(untouched || good);
    XT_CHECK(ms == (good ? 3u : 0u));
    untouched = good = 1;
    for (size_t i = 0; i < N * 3; i++) {
        untouched &= K[i] == CAN;
        good &= K[i] == K_good[i];
    }
    XT_CHECK(untouched || good);
    /* the next successful update gives its own S again */
    XT_EQ_INT(emgss_ukf_update(&k, z, R), EMGSS_OK);
    XT_EQ_INT(emgss_ukf_get_S(&k, S), M);
    XT_CHECK(S[0] != CAN && S[M * M - 1] != CAN);
    /* reset and an update with no channel: nothing */
    emgss_ukf_reset(&k);
    XT_EQ_INT(emgss_ukf_get_S(&k, S), 0);
    XT_EQ_INT(emgss_ukf_get_gain(&k, K), 0);
}

/* The callbacks see n-element state vectors (the UKF never hands them a longer row). */
static void test_callback_counts(void)
{
    tmodel t = {0};
    static emgss_ukf k;
    emgss_ukf_cfg c = make_cfg(&t);
    XT_REQUIRE(emgss_ukf_init(&k, &c, X0, P0) == EMGSS_OK);
    run(&k, 0, 3);
    XT_EQ_INT(t.calls_f, 3 * (2 * N + 1));
    XT_EQ_INT(t.calls_h, 3 * (2 * N + 1));
    XT_EQ_INT(k.m_used, M);
    XT_CHECK(k.nis > 0);
}

int main(void)
{
    test_config_rejection();
    test_weights_and_init();
    test_reset_and_copy();
    test_masks_and_forms();
    test_r_sym();
    test_reuse_mode();
    test_nonfinite_and_failures();
    test_canaries();
    test_callback_counts();
    test_diag_after_refused_update();
    return XT_DONE();
}
