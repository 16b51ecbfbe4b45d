/* SPDX-License-Identifier: MIT */
/* test_ukf_struct.c: the UKF's model-structure hook (cfg.f_last_state / f_part, h_last_state /
 * h_part) gives bit-identical results to the filter without it, on random models with the
 * declared sparsity; its config rejection; and the dynamics model's partial f / h
 * (emgss_dyn_f_part, emgss_dyn_h_part) against the full ones. */
#include <math.h>
#include <string.h>
#include "emgss/dynamics.h"
#include "emgss/ukf.h"
#include "internal/math.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

/* The largest random model: 8 states, 12 measurements, or the build's capacity if smaller (at
 * the firmware capacities, EMGSS_UKF_MAX_N = 6, n is capped at 6). A larger n or m is refused by
 * emgss_ukf_init: test_ukf.c, test_config_rejection. */
enum {
    NMAX = EMGSS_UKF_MAX_N < 8 ? EMGSS_UKF_MAX_N : 8,
    MMAX = EMGSS_UKF_MAX_M < 12 ? EMGSS_UKF_MAX_M : 12
};

/* Random model: output i of f reads only the states k <= fl[i], z[j] of h only k <= hl[j]:
 *   f_i(x) = x_i + dt (a_i0 sin x_0 + ... + a_ik sin x_k + b_i x_k^2)  (k up to fl[i])
 *   h_j(x) = c_j0 x_0 + ... + c_jk x_k + d_j x_k^3                   (k up to hl[j]) */
typedef struct rmodel {
    size_t n, m;
    uint8_t fl[NMAX], hl[MMAX];
    double a[NMAX][NMAX], b[NMAX], c[MMAX][NMAX], d[MMAX];
    long calls_f, calls_fp, calls_h, calls_hp;
} rmodel;

static emgss_real f_out(const rmodel *t, const emgss_real *x, emgss_real dt, size_t i)
{
    emgss_real s = EMGSS_R(0.0);
    for (size_t k = 0; k <= t->fl[i]; k++) s += (emgss_real)t->a[i][k] * emgss_sin(x[k]);
    const emgss_real xl = x[t->fl[i]];
    s += (emgss_real)t->b[i] * xl * xl;
    return x[i] + dt * s;
}

static emgss_real h_out(const rmodel *t, const emgss_real *x, size_t j)
{
    emgss_real s = EMGSS_R(0.0);
    for (size_t k = 0; k <= t->hl[j]; k++) s += (emgss_real)t->c[j][k] * x[k];
    const emgss_real xl = x[t->hl[j]];
    return s + (emgss_real)t->d[j] * xl * xl * xl;
}

static emgss_status rf(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt,
                       emgss_real *xn)
{
    rmodel *t = user;
    (void)u;
    t->calls_f++;
    for (size_t i = 0; i < t->n; i++) xn[i] = f_out(t, x, dt, i);
    return EMGSS_OK;
}

/* the partial f writes NaN into the outputs it may skip: the UKF must not use them */
static emgss_status rf_part(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt,
                            size_t first, emgss_real *xn)
{
    rmodel *t = user;
    (void)u;
    t->calls_fp++;
    for (size_t i = 0; i < t->n; i++) xn[i] = t->fl[i] >= first ? f_out(t, x, dt, i) : (emgss_real)NAN;
    return EMGSS_OK;
}

static emgss_status rh(void *user, const emgss_real *x, emgss_real *z)
{
    rmodel *t = user;
    t->calls_h++;
    for (size_t j = 0; j < t->m; j++) z[j] = h_out(t, x, j);
    return EMGSS_OK;
}

static emgss_status rh_part(void *user, const emgss_real *x, size_t first, emgss_real *z)
{
    rmodel *t = user;
    t->calls_hp++;
    for (size_t j = 0; j < t->m; j++) z[j] = t->hl[j] >= first ? h_out(t, x, j) : (emgss_real)NAN;
    return EMGSS_OK;
}

static void rand_model(xt_rng *g, rmodel *t)
{
    memset(t, 0, sizeof *t);
    t->n = (size_t)xt_rng_int(g, 1, NMAX);
    t->m = (size_t)xt_rng_int(g, 1, MMAX);
    for (size_t i = 0; i < t->n; i++) {
        /* output i depends at least on x_i (the x_i + ... form), so fl[i] >= i; sometimes
         * more (a coupling to later states) */
        t->fl[i] = (uint8_t)(xt_rng_int(g, 0, 3) == 0 ? xt_rng_int(g, (int)i, (int)t->n - 1) : (int)i);
        for (size_t k = 0; k < NMAX; k++) t->a[i][k] = xt_rng_range(g, -0.5, 0.5);
        t->b[i] = xt_rng_range(g, -0.2, 0.2);
    }
    for (size_t j = 0; j < t->m; j++) {   /* any order, any last state */
        t->hl[j] = (uint8_t)xt_rng_int(g, 0, (int)t->n - 1);
        for (size_t k = 0; k < NMAX; k++) t->c[j][k] = xt_rng_range(g, -1, 1);
        t->d[j] = xt_rng_range(g, -0.1, 0.1);
    }
}

static int bits_equal(const emgss_real *a, const emgss_real *b, size_t len)
{
    return memcmp(a, b, len * sizeof *a) == 0;
}

static void test_random_equal(void)
{
    xt_rng g = {20261213u};
    long skipped_f = 0, skipped_h = 0;
    for (int trial = 0; trial < 60; trial++) {
        rmodel ta, tb;
        rand_model(&g, &ta);
        tb = ta;
        const size_t n = ta.n, m = ta.m;
        emgss_real x0[NMAX], P0[NMAX * NMAX] = {0}, Q[NMAX * NMAX] = {0}, R[MMAX * MMAX] = {0};
        for (size_t i = 0; i < n; i++) {
            x0[i] = (emgss_real)xt_rng_range(&g, -0.5, 0.5);
            for (size_t k = 0; k <= i; k++) {
                const emgss_real v = (emgss_real)xt_rng_range(&g, -0.02, 0.02);
                P0[i * n + k] = P0[k * n + i] = v;
            }
            P0[i * n + i] = (emgss_real)xt_rng_range(&g, 0.1, 0.3);
            Q[i * n + i] = (emgss_real)xt_rng_range(&g, 1e-4, 1e-2);
        }
        for (size_t j = 0; j < m; j++) R[j * m + j] = (emgss_real)xt_rng_range(&g, 0.01, 0.1);
        emgss_ukf_cfg ca, cb;
        emgss_ukf_cfg_default(&ca);
        ca.n = n;
        ca.m = m;
        ca.alpha = EMGSS_R(1.0);
        ca.f = rf;
        ca.h = rh;
        ca.sigma_mode = (trial % 5 == 4) ? EMGSS_UKF_SIGMA_REUSE : EMGSS_UKF_SIGMA_REDRAW;
        cb = ca;
        ca.user = &ta;
        cb.user = &tb;
        cb.f_last_state = tb.fl;
        cb.f_part = rf_part;
        cb.h_last_state = tb.hl;
        cb.h_part = rh_part;
        static emgss_ukf ka, kb;
        XT_REQUIRE(emgss_ukf_init(&ka, &ca, x0, P0) == EMGSS_OK);
        XT_REQUIRE(emgss_ukf_init(&kb, &cb, x0, P0) == EMGSS_OK);
        int same = 1;
        for (int step = 0; step < 15; step++) {
            emgss_real z[MMAX];
            uint8_t present[MMAX];
            for (size_t j = 0; j < m; j++) {
                z[j] = (emgss_real)xt_rng_range(&g, -1, 1);
                present[j] = (uint8_t)(xt_rng_int(&g, 0, 4) != 0);
            }
            const emgss_status pa = emgss_ukf_predict(&ka, NULL, Q, EMGSS_R(0.05));
            const emgss_status pb = emgss_ukf_predict(&kb, NULL, Q, EMGSS_R(0.05));
            XT_EQ_INT(pa, pb);
            const uint8_t *mask = (step % 3 == 2) ? present : NULL;
            const emgss_status ua = emgss_ukf_update_masked(&ka, z, R, EMGSS_UKF_R_FULL, mask);
            const emgss_status ub = emgss_ukf_update_masked(&kb, z, R, EMGSS_UKF_R_FULL, mask);
            XT_EQ_INT(ua, ub);
            emgss_real Ka[NMAX * MMAX], Kb[NMAX * MMAX];
            const size_t mka = emgss_ukf_get_gain(&ka, Ka), mkb = emgss_ukf_get_gain(&kb, Kb);
            if (!bits_equal(ka.x, kb.x, n) || !bits_equal(ka.P, kb.P, n * n) || ka.nis != kb.nis ||
                ka.m_used != kb.m_used || !bits_equal(ka.zp, kb.zp, ka.m_used) || mka != mkb ||
                !bits_equal(Ka, Kb, n * mka))
                same = 0;
        }
        XT_CHECK_MSG(same, "trial %d n %zu m %zu: structured filter differs", trial, n, m);
        skipped_f += ta.calls_f - tb.calls_f;
        skipped_h += ta.calls_h - tb.calls_h;
    }
    /* the partial callbacks were used (the full ones called once per step instead of 2n+1) */
    XT_CHECK(skipped_f > 0 && skipped_h > 0);
}

static void test_rejects(void)
{
    rmodel t;
    xt_rng g = {7u};
    rand_model(&g, &t);
    t.n = 3;
    t.m = 4;
    const emgss_real x0[3] = {0}, P0[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    uint8_t fl[3] = {0, 1, 2}, hl[4] = {0, 2, 1, 2};
    emgss_ukf_cfg c;
    static emgss_ukf k;
    emgss_ukf_cfg_default(&c);
    XT_CHECK(c.f_last_state == NULL && c.f_part == NULL && c.h_last_state == NULL && c.h_part == NULL);
    c.n = 3;
    c.m = 4;
    c.f = rf;
    c.h = rh;
    c.user = &t;
    c.f_last_state = fl;
    c.f_part = rf_part;
    c.h_last_state = hl;
    c.h_part = rh_part;
    XT_EQ_INT(emgss_ukf_init(&k, &c, x0, P0), EMGSS_OK);
    emgss_ukf_cfg b = c;
    b.f_last_state = NULL;   /* f_part needs f_last_state */
    XT_EQ_INT(emgss_ukf_init(&k, &b, x0, P0), EMGSS_EINVAL);
    b = c;
    b.h_last_state = NULL;   /* h_part needs h_last_state */
    XT_EQ_INT(emgss_ukf_init(&k, &b, x0, P0), EMGSS_EINVAL);
    uint8_t fl_bad[3] = {0, 1, 3}, hl_bad[4] = {0, 3, 1, 2};
    b = c;
    b.f_last_state = fl_bad;   /* entry >= n */
    XT_EQ_INT(emgss_ukf_init(&k, &b, x0, P0), EMGSS_EINVAL);
    b = c;
    b.h_last_state = hl_bad;
    XT_EQ_INT(emgss_ukf_init(&k, &b, x0, P0), EMGSS_EINVAL);
    /* declarations without the partial callbacks are accepted (and unused) */
    b = c;
    b.f_part = NULL;
    b.h_part = NULL;
    XT_EQ_INT(emgss_ukf_init(&k, &b, x0, P0), EMGSS_OK);
}

/* emgss_dyn_f_part / _h_part: the computed joints / channels bit-identical to the full model,
 * the others untouched; the declared last states are right (changing a later state changes
 * nothing). */
static void test_dyn_part(void)
{
    emgss_dyn_joint J[2] = {{EMGSS_R(3.0), EMGSS_R(0.0)}, {EMGSS_R(2.0), EMGSS_R(0.5)}};
    emgss_dyn_pair P[5];
    memset(P, 0, sizeof P);
    for (unsigned i = 0; i < 5; i++) {
        P[i].muscle = (uint8_t)(i % 4);
        P[i].joint = (uint8_t)(i < 2 ? 0 : 1);
        P[i].s0 = EMGSS_R(1.0) + (emgss_real)i;
        P[i].s1 = EMGSS_R(-0.3);
        P[i].s2 = EMGSS_R(0.1);
        P[i].s3 = EMGSS_R(0.2);
        P[i].s4 = EMGSS_R(0.7);
    }
    P[4].muscle = 0;   /* muscle 0 also acts on joint 1 ... */
    emgss_dyn_channel C[4];
    memset(C, 0, sizeof C);
    for (unsigned c = 0; c < 4; c++) {
        C[c].n_joints = 1;
        C[c].joint[0] = (uint8_t)(c % 2);
        C[c].n_feat = (uint8_t)(1 + c % 2);
        for (unsigned f = 0; f < 2; f++)
            for (unsigned q = 0; q < 12; q++) C[c].c[f][q] = EMGSS_R(0.1) * (emgss_real)(1 + q + f + c);
    }
    C[3].n_joints = 2;   /* a two-joint channel: last state 5 */
    C[3].joint[0] = 1;
    C[3].joint[1] = 0;
    for (int coupled = 0; coupled < 2; coupled++) {
        P[1].coupled = (uint8_t)coupled;   /* ... and joint 0 may be coupled to joint 1 */
        P[1].other_joint = 1;
        P[1].sx1 = EMGSS_R(0.3);
        emgss_dyn_cfg cfg = {2, 4, 5, 4, J, P, C, EMGSS_DYN_EULER_PAPER};
        emgss_dyn_model md;
        XT_REQUIRE(emgss_dyn_init(&md, &cfg) == EMGSS_OK);
        uint8_t fl[6], hl[6];
        emgss_dyn_f_last_state(&md, fl);
        emgss_dyn_meas_last_state(&md, hl);
        XT_EQ_INT(emgss_dyn_meas_len(&md), 6);
        XT_EQ_INT(fl[0], coupled ? 5 : 2);
        XT_EQ_INT(fl[2], coupled ? 5 : 2);
        XT_EQ_INT(fl[3], 5);
        XT_EQ_INT(hl[0], 2);
        XT_EQ_INT(hl[1], 5);
        XT_EQ_INT(hl[3], 2);
        XT_EQ_INT(hl[5], 5);
        const emgss_real x[6] = {EMGSS_R(0.5), EMGSS_R(-0.2), EMGSS_R(0.3), EMGSS_R(-1.0), EMGSS_R(0.4), EMGSS_R(-0.6)};
        const emgss_real u[4] = {EMGSS_R(0.2), EMGSS_R(0.5), EMGSS_R(0.1), EMGSS_R(0.9)};
        emgss_real full_f[6], full_h[6];
        XT_REQUIRE(emgss_dyn_f((void *)&md, x, u, EMGSS_R(0.01), full_f) == EMGSS_OK);
        XT_REQUIRE(emgss_dyn_h((void *)&md, x, full_h) == EMGSS_OK);
        for (size_t first = 0; first < 6; first++) {
            emgss_real pf[6], ph[6];
            const emgss_real CAN = EMGSS_R(-777.25);
            for (size_t i = 0; i < 6; i++) pf[i] = ph[i] = CAN;
            XT_REQUIRE(emgss_dyn_f_part((void *)&md, x, u, EMGSS_R(0.01), first, pf) == EMGSS_OK);
            XT_REQUIRE(emgss_dyn_h_part((void *)&md, x, first, ph) == EMGSS_OK);
            for (size_t i = 0; i < 6; i++) {
                XT_CHECK_MSG(fl[i] >= first ? pf[i] == full_f[i] : pf[i] == CAN, "f first %zu i %zu", first, i);
                XT_CHECK_MSG(hl[i] >= first ? ph[i] == full_h[i] : ph[i] == CAN, "h first %zu j %zu", first, i);
            }
        }
        /* the declaration is true: moving a state k changes no output whose last state < k */
        for (size_t kk = 0; kk < 6; kk++) {
            emgss_real x2[6], f2[6], h2[6];
            memcpy(x2, x, sizeof x2);
            x2[kk] += EMGSS_R(0.25);
            XT_REQUIRE(emgss_dyn_f((void *)&md, x2, u, EMGSS_R(0.01), f2) == EMGSS_OK);
            XT_REQUIRE(emgss_dyn_h((void *)&md, x2, h2) == EMGSS_OK);
            for (size_t i = 0; i < 6; i++) {
                if (fl[i] < kk) XT_CHECK_MSG(f2[i] == full_f[i], "f moved %zu out %zu", kk, i);
                if (hl[i] < kk) XT_CHECK_MSG(h2[i] == full_h[i], "h moved %zu out %zu", kk, i);
            }
        }
    }
}

int main(void)
{
    test_random_equal();
    test_rejects();
    test_dyn_part();
    return XT_DONE();
}
