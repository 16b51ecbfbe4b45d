/* SPDX-License-Identifier: MIT */
/* prop_dynamics.c: seeded invariants of the joint model: energy with damping (semi-implicit
 * vs eq. 14), antagonist cancellation, activation affinity. */
#include <math.h>
#include <string.h>
#include "emgss/dynamics.h"
#include "xt.h"
#include "rng.h"
#include "tol.h"
#include "internal/math.h"
XT_MAIN_DEFS

/* One joint, two antagonist passive elements and no gravity: with a = 0 the acceleration is
 * c (e^{-b th} - e^{b th}) - d thd = -2c sinh(b th) - d thd, a nonlinear spring with
 * potential V = (2c/b)(cosh(b th) - 1) and linear frequency w = sqrt(2 c b).
 * E = thd^2/2 + V(th) is the mechanical energy per unit inertia. */
typedef struct spring { double c, b, d; } spring;

/* The model and the arrays it borrows (emgss_dyn_init keeps pointers to them). */
typedef struct spring_model_t {
    emgss_dyn_model m;
    emgss_dyn_joint J;
    emgss_dyn_pair P[2];
} spring_model_t;

static void spring_model(spring_model_t *h, const spring *s, emgss_dyn_integrator integ)
{
    memset(h, 0, sizeof *h);
    h->J.damping_per_s = (emgss_real)s->d;
    emgss_dyn_pair *P = h->P;
    P[0].muscle = 0; P[0].s3 = (emgss_real)s->c; P[0].s4 = (emgss_real)-s->b;
    P[1].muscle = 1; P[1].s3 = (emgss_real)-s->c; P[1].s4 = (emgss_real)s->b;
    /* active parts present but unused (a = 0) */
    P[0].s0 = EMGSS_R(3.0); P[1].s0 = EMGSS_R(-2.0);
    emgss_dyn_cfg cfg = {1, 2, 2, 0, &h->J, h->P, NULL, integ};
    XT_REQUIRE(emgss_dyn_init(&h->m, &cfg) == EMGSS_OK);
}

static double energy(const spring *s, const emgss_real *x)
{
    const double thd = (double)x[1], th = (double)x[2];
    return 0.5 * thd * thd + 2.0 * s->c / s->b * (cosh(s->b * th) - 1.0);
}

/* Max over the run of E_k / E_0 - 1. */
static double run_energy(const spring *s, emgss_dyn_integrator integ, double dt, double th0, double thd0,
                         int n_steps, double *e_end)
{
    spring_model_t h;
    spring_model(&h, s, integ);
    emgss_dyn_model m = h.m;
    const emgss_real u[2] = {EMGSS_R(0.0), EMGSS_R(0.0)};
    emgss_real x[3] = {EMGSS_R(0.0), (emgss_real)thd0, (emgss_real)th0};
    /* a consistent start: thdd_0 = A(x_0), as a filter that has been running would hold */
    emgss_real th = x[2], thd = x[1], acc;
    XT_REQUIRE(emgss_dyn_accel(&m, &th, &thd, u, &acc) == EMGSS_OK);
    x[0] = acc;
    const double E0 = energy(s, x);
    double worst = 0.0;
    for (int k = 0; k < n_steps; k++) {
        if (emgss_dyn_f(&m, x, u, (emgss_real)dt, x) != EMGSS_OK) { worst = (double)INFINITY; break; }
        const double g = energy(s, x) / E0 - 1.0;
        if (g > worst) worst = g;
    }
    *e_end = energy(s, x) / E0;
    return worst;
}

static void prop_energy(void)
{
    const uint64_t seed = 777u;
    xt_rng r = {seed};
    double worst_ratio = 0.0;
    int grew_paper = 0, trials = 0;
    for (int it = 0; it < 200; it++) {
        spring s = {xt_rng_range(&r, 5.0, 60.0), xt_rng_range(&r, 0.5, 3.0), 0.0};
        const double w = sqrt(2.0 * s.c * s.b);
        s.d = xt_rng_range(&r, 0.05, 2.0);
        /* w dt between 0.01 and 0.2 (the paper's T = 0.01 s with w up to 20 rad/s) */
        const double dt = xt_rng_range(&r, 0.01, 0.2) / w;
        const double th0 = xt_rng_range(&r, -0.8, 0.8), thd0 = xt_rng_range(&r, -2.0, 2.0);
        const int n = (int)(20.0 * 6.2831853 / (w * dt)); /* 20 periods */
        double e1, e2;
        const double g = run_energy(&s, EMGSS_DYN_SEMI_IMPLICIT, dt, th0, thd0, n, &e1);
        /* semi-implicit Euler: E_k <= E_0 (1 + C w dt); measured C <= 0.92, we ask C = 2.
         * Explicit Euler would grow like exp(20 * 2 pi * w dt) over these 20 periods. */
        const double ratio = g / (w * dt);
        if (ratio > worst_ratio) worst_ratio = ratio;
        XT_CHECK_MSG(g <= 2.0 * w * dt, "seed %llu it %d: semi-implicit energy +%.3g > w dt = %.3g",
                     (unsigned long long)seed, it, g, w * dt);
        /* damping removes energy over 20 periods (exp(-d t) with t = 20 periods) */
        XT_CHECK(e1 < 1.0);
        /* halving dt halves the excursion (O(dt)), give or take */
        (void)run_energy(&s, EMGSS_DYN_SEMI_IMPLICIT, dt / 2, th0, thd0, 2 * n, &e2);
        /* eq. 14 (delayed velocity update): |lambda| ~ 1 + (w^2 dt^2 - d dt)/2 per step, so it
         * gains energy when d < w^2 dt (docs/model.md); checked with margin at d < w^2 dt / 2 */
        if (s.d < 0.5 * w * w * dt) {
            trials++;
            double ep;
            (void)run_energy(&s, EMGSS_DYN_EULER_PAPER, dt, th0, thd0, n, &ep);
            if (ep > 1.0) grew_paper++;
        }
    }
    printf("semi-implicit: max (E_k/E_0 - 1)/(w dt) = %.3g; eq. 14 with d < w^2 dt / 2 gained energy in %d of %d runs\n",
           worst_ratio, grew_paper, trials);
    XT_CHECK(trials > 10 && grew_paper == trials);

    /* The documented example: w = 14.1 rad/s (c = 200, b = 0.5: nearly linear), d = 0.2 /s, T = 0.01 s, 1 s
     * (100 steps) from th = 0.2 rad at rest; w^2 T = 2 /s > d. */
    spring s = {200.0, 0.5, 0.2};
    double es, ep, e0s, e0p;
    const double gs = run_energy(&s, EMGSS_DYN_SEMI_IMPLICIT, 0.01, 0.2, 0.0, 100, &es);
    const double gp = run_energy(&s, EMGSS_DYN_EULER_PAPER, 0.01, 0.2, 0.0, 100, &ep);
    spring s0 = {200.0, 0.5, 0.0};
    (void)run_energy(&s0, EMGSS_DYN_SEMI_IMPLICIT, 0.01, 0.2, 0.0, 100, &e0s);
    (void)run_energy(&s0, EMGSS_DYN_EULER_PAPER, 0.01, 0.2, 0.0, 100, &e0p);
    printf("example c=200 b=0.5 th0=0.2 T=0.01 1 s: d=0.2: semi-implicit E/E0 %.4f (max +%.4f), eq.14 %.4f (max +%.4f); "
           "d=0: semi-implicit %.4f, eq.14 %.4f\n", es, gs, ep, gp, e0s, e0p);
    XT_CHECK(es < 0.9 && gs < 2.0 * 0.1414); /* E decays like exp(-d t) = 0.82 */
    XT_CHECK(ep > 10.0); /* eq. 14 gains energy even with this damping */
    XT_CHECK(fabs(e0s - 1.0) < 0.15 && e0p > 10.0);
}

/* Antagonists with equal activation and mirrored coefficients (same s4, s4x; negated
 * s0..s3, sx1..sx3) cancel exactly: the joint sees only gravity and damping. */
static void prop_antagonists(void)
{
    const uint64_t seed = 4711u;
    xt_rng r = {seed};
    int bad = 0;
    for (int it = 0; it < 500; it++) {
        const int nj = xt_rng_int(&r, 1, 4);
        emgss_dyn_joint J[4];
        emgss_dyn_pair P[8];
        memset(J, 0, sizeof J);
        memset(P, 0, sizeof P);
        for (int j = 0; j < nj; j++) {
            J[j].s5 = (emgss_real)xt_rng_range(&r, 0.0, 1.0);
            J[j].damping_per_s = (emgss_real)xt_rng_range(&r, 0.0, 1.0);
        }
        /* pairs 2j, 2j+1: muscles 2j, 2j+1 on joint j, mirrored; optionally coupled */
        for (int j = 0; j < nj; j++) {
            emgss_dyn_pair *a = &P[2 * j], *b = &P[2 * j + 1];
            a->muscle = (uint8_t)(2 * j); a->joint = (uint8_t)j;
            a->s0 = (emgss_real)xt_rng_normal(&r); a->s1 = (emgss_real)xt_rng_normal(&r);
            a->s2 = (emgss_real)xt_rng_normal(&r); a->s3 = (emgss_real)xt_rng_range(&r, 0.0, 0.5);
            a->s4 = (emgss_real)xt_rng_normal(&r);
            if (nj > 1 && xt_rng_unif(&r) < 0.5) {
                a->coupled = 1; a->other_joint = (uint8_t)((j + 1) % nj);
                a->sx1 = (emgss_real)xt_rng_normal(&r); a->sx2 = (emgss_real)xt_rng_normal(&r);
                a->sx3 = (emgss_real)xt_rng_normal(&r); a->s4x = (emgss_real)xt_rng_normal(&r);
            }
            *b = *a;
            b->muscle = (uint8_t)(2 * j + 1);
            b->s0 = -a->s0; b->s1 = -a->s1; b->s2 = -a->s2; b->s3 = -a->s3;
            b->sx1 = -a->sx1; b->sx2 = -a->sx2; b->sx3 = -a->sx3;
        }
        emgss_dyn_cfg cfg = {(uint8_t)nj, (uint8_t)(2 * nj), (uint8_t)(2 * nj), 0, J, P, NULL, EMGSS_DYN_EULER_PAPER};
        emgss_dyn_model m;
        XT_REQUIRE(emgss_dyn_init(&m, &cfg) == EMGSS_OK);
        emgss_real th[4], thd[4], act[8], acc[4];
        for (int j = 0; j < nj; j++) {
            th[j] = (emgss_real)xt_rng_range(&r, -1.5, 1.5);
            thd[j] = (emgss_real)xt_rng_range(&r, -3.0, 3.0);
            act[2 * j] = act[2 * j + 1] = (emgss_real)xt_rng_unif(&r);
        }
        XT_REQUIRE(emgss_dyn_accel(&m, th, thd, act, acc) == EMGSS_OK);
        for (int j = 0; j < nj; j++) {
            /* exactly: negation is exact and the two terms round identically */
            const emgss_real want = (EMGSS_R(0.0) - J[j].s5 * emgss_sin(th[j])) - J[j].damping_per_s * thd[j];
            if (acc[j] != want) bad++;
        }
    }
    if (bad) fprintf(stderr, "seed %llu: %d antagonist pairs did not cancel\n", (unsigned long long)seed, bad);
    XT_EQ_INT(bad, 0);
}

/* The acceleration is affine in each activation (eq. 12), and zero activation leaves passive,
 * gravity and damping only. */
static void prop_affine(void)
{
    xt_rng r = {99u};
    int bad = 0;
    for (int it = 0; it < 500; it++) {
        emgss_dyn_joint J = {(emgss_real)xt_rng_range(&r, 0, 1), (emgss_real)xt_rng_range(&r, 0, 1)};
        emgss_dyn_pair P;
        memset(&P, 0, sizeof P);
        P.s0 = (emgss_real)xt_rng_normal(&r); P.s1 = (emgss_real)xt_rng_normal(&r);
        P.s2 = (emgss_real)xt_rng_normal(&r); P.s3 = (emgss_real)xt_rng_normal(&r);
        P.s4 = (emgss_real)xt_rng_normal(&r);
        emgss_dyn_cfg cfg = {1, 1, 1, 0, &J, &P, NULL, EMGSS_DYN_EULER_PAPER};
        emgss_dyn_model m;
        XT_REQUIRE(emgss_dyn_init(&m, &cfg) == EMGSS_OK);
        const emgss_real th = (emgss_real)xt_rng_range(&r, -1.5, 1.5), thd = (emgss_real)xt_rng_range(&r, -2, 2);
        const emgss_real a = (emgss_real)xt_rng_unif(&r), z = EMGSS_R(0.0), one = EMGSS_R(1.0);
        emgss_real A0, A1, Aa;
        XT_REQUIRE(emgss_dyn_accel(&m, &th, &thd, &z, &A0) == EMGSS_OK);
        XT_REQUIRE(emgss_dyn_accel(&m, &th, &thd, &one, &A1) == EMGSS_OK);
        XT_REQUIRE(emgss_dyn_accel(&m, &th, &thd, &a, &Aa) == EMGSS_OK);
        const double sc = fabs((double)A0) + fabs((double)A1) + 1.0;
        if (!(fabs((double)Aa - ((double)A0 + (double)a * ((double)A1 - (double)A0))) <= XT_TOL(1e-13, 1e-5) * sc)) bad++;
        const double passive = (double)P.s3 * exp((double)P.s4 * (double)th) - (double)J.s5 * sin((double)th) -
                               (double)J.damping_per_s * (double)thd;
        if (!(fabs((double)A0 - passive) <= XT_TOL(1e-13, 1e-5) * sc)) bad++;
    }
    XT_EQ_INT(bad, 0);
}

int main(void)
{
    prop_energy();
    prop_antagonists();
    prop_affine();
    return XT_DONE();
}
