/* SPDX-License-Identifier: MIT */
/* prop_ukf.c: seeded UKF invariants: equals the Kalman filter on linear Gaussian models; P stays
 * exactly symmetric and positive definite every step on random stable nonlinear models; the
 * mean NIS is about m on a consistent model. */
#include <string.h>
#include "emgss/ukf.h"
#include "internal/linalg.h"
#include "internal/math.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

/* The largest model drawn: 8 states, 12 measurements, or the build's capacity if smaller (the
 * firmware capacities, EMGSS_UKF_MAX_N = 6, EMGSS_UKF_MAX_M = 16, cap n at 6). A larger n or m
 * is refused by emgss_ukf_init: test_ukf.c, test_config_rejection. */
enum {
    NM = EMGSS_UKF_MAX_N < 8 ? EMGSS_UKF_MAX_N : 8,
    MM = EMGSS_UKF_MAX_M < 12 ? EMGSS_UKF_MAX_M : 12
};

typedef struct lin {
    size_t n, m;
    double A[NM * NM], B[NM], H[MM * NM];
    double nl;  /* strength of the nonlinearity (0 = linear) */
} lin;

static emgss_status f_lin(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt,
                          emgss_real *xn)
{
    const lin *L = user;
    (void)dt;
    for (size_t i = 0; i < L->n; i++) {
        emgss_real s = (emgss_real)L->B[i] * u[0];
        for (size_t j = 0; j < L->n; j++) s += (emgss_real)L->A[i * L->n + j] * x[j];
        if (L->nl != 0) s += (emgss_real)L->nl * emgss_sin(x[i]);
        xn[i] = s;
    }
    return EMGSS_OK;
}

static emgss_status h_lin(void *user, const emgss_real *x, emgss_real *z)
{
    const lin *L = user;
    for (size_t i = 0; i < L->m; i++) {
        emgss_real s = 0;
        for (size_t j = 0; j < L->n; j++) s += (emgss_real)L->H[i * L->n + j] * x[j];
        if (L->nl != 0) s += (emgss_real)L->nl * x[i % L->n] * x[i % L->n];
        z[i] = s;
    }
    return EMGSS_OK;
}

/* Random stable A (spectral radius < 1 by a norm bound), B, H; random SPD Q, R. */
static void random_model(xt_rng *g, lin *L, size_t n, size_t m, double *Q, double *R)
{
    L->n = n; L->m = m; L->nl = 0;
    double rs = 0;
    for (size_t i = 0; i < n * n; i++) L->A[i] = xt_rng_range(g, -1, 1);
    for (size_t i = 0; i < n; i++) {
        double r = 0;
        for (size_t j = 0; j < n; j++) r += fabs(L->A[i * n + j]);
        if (r > rs) rs = r;
    }
    for (size_t i = 0; i < n * n; i++) L->A[i] *= 0.95 / rs;  /* inf-norm 0.95 */
    for (size_t i = 0; i < n; i++) L->B[i] = xt_rng_range(g, -1, 1);
    for (size_t i = 0; i < m * n; i++) L->H[i] = xt_rng_range(g, -1, 1);
    for (size_t pass = 0; pass < 2; pass++) {
        size_t d = pass ? m : n;
        double *C = pass ? R : Q, G[MM * MM];
        for (size_t i = 0; i < d * d; i++) G[i] = xt_rng_range(g, -1, 1);
        for (size_t i = 0; i < d; i++)
            for (size_t j = 0; j < d; j++) {
                double s = i == j ? 0.5 : 0.0;
                for (size_t k = 0; k < d; k++) s += G[i * d + k] * G[j * d + k];
                C[i * d + j] = 0.02 * s;
            }
    }
}

/* Lower Cholesky of a d x d double matrix (for the simulation noise and the KF). */
static void chol_d(const double *A, size_t d, double *Lo)
{
    memset(Lo, 0, d * d * sizeof *Lo);
    for (size_t j = 0; j < d; j++) {
        double s = A[j * d + j];
        for (size_t k = 0; k < j; k++) s -= Lo[j * d + k] * Lo[j * d + k];
        Lo[j * d + j] = sqrt(s);
        for (size_t i = j + 1; i < d; i++) {
            double t = A[i * d + j];
            for (size_t k = 0; k < j; k++) t -= Lo[i * d + k] * Lo[j * d + k];
            Lo[i * d + j] = t / Lo[j * d + j];
        }
    }
}

/* inverse of a d x d SPD matrix by Gauss-Jordan (test code only) */
static void inv_d(const double *A, size_t d, double *Ai)
{
    double M[MM * 2 * MM];
    for (size_t i = 0; i < d; i++)
        for (size_t j = 0; j < 2 * d; j++) M[i * 2 * d + j] = j < d ? A[i * d + j] : (j - d == i);
    for (size_t c = 0; c < d; c++) {
        size_t p = c;
        for (size_t r = c + 1; r < d; r++) if (fabs(M[r * 2 * d + c]) > fabs(M[p * 2 * d + c])) p = r;
        for (size_t j = 0; j < 2 * d; j++) { double t = M[c * 2 * d + j]; M[c * 2 * d + j] = M[p * 2 * d + j]; M[p * 2 * d + j] = t; }
        double pv = M[c * 2 * d + c];
        for (size_t j = 0; j < 2 * d; j++) M[c * 2 * d + j] /= pv;
        for (size_t r = 0; r < d; r++) {
            if (r == c) continue;
            double f = M[r * 2 * d + c];
            for (size_t j = 0; j < 2 * d; j++) M[r * 2 * d + j] -= f * M[c * 2 * d + j];
        }
    }
    for (size_t i = 0; i < d; i++)
        for (size_t j = 0; j < d; j++) Ai[i * d + j] = M[i * 2 * d + d + j];
}

/* Simulate the true system one step and draw a measurement. */
static void simulate(xt_rng *g, const lin *L, const double *LQ, const double *LR, double *xt,
                     double u, double *z)
{
    double w[NM], v[MM], xn[NM];
    const size_t n = L->n, m = L->m;
    for (size_t i = 0; i < n; i++) w[i] = xt_rng_normal(g);
    for (size_t i = 0; i < m; i++) v[i] = xt_rng_normal(g);
    for (size_t i = 0; i < n; i++) {
        double s = L->B[i] * u;
        for (size_t j = 0; j < n; j++) s += L->A[i * n + j] * xt[j] + (j <= i ? LQ[i * n + j] * w[j] : 0);
        xn[i] = s;
    }
    memcpy(xt, xn, n * sizeof *xt);
    for (size_t i = 0; i < m; i++) {
        double s = 0;
        for (size_t j = 0; j < n; j++) s += L->H[i * n + j] * xt[j];
        for (size_t j = 0; j <= i; j++) s += LR[i * m + j] * v[j];
        z[i] = s;
    }
}

/* 1. Linear Gaussian model: the UKF (alpha = 1) equals a hand-written Kalman filter. */
static void prop_equals_kf(void)
{
    double worst = 0;
    for (uint64_t seed = 1; seed <= 20; seed++) {
        xt_rng g = {seed * 7919u};
        const size_t n = (size_t)xt_rng_int(&g, 1, NM), m = (size_t)xt_rng_int(&g, 1, MM);
        lin L;
        double Q[NM * NM], R[MM * MM], LQ[NM * NM], LR[MM * MM];
        random_model(&g, &L, n, m, Q, R);
        chol_d(Q, n, LQ);
        chol_d(R, m, LR);
        emgss_ukf_cfg c;
        emgss_ukf_cfg_default(&c);
        c.n = n; c.m = m; c.alpha = 1; c.beta = 2; c.kappa = 0;
        c.f = f_lin; c.h = h_lin; c.user = &L;
        static emgss_ukf k;
        emgss_real x0[NM], P0[NM * NM], Qr[NM * NM], Rr[MM * MM];
        double x[NM], P[NM * NM], xt[NM];
        for (size_t i = 0; i < n; i++) { x[i] = xt_rng_range(&g, -1, 1); x0[i] = (emgss_real)x[i]; xt[i] = 0; }
        for (size_t i = 0; i < n * n; i++) { P[i] = (i % (n + 1) == 0) ? 1.0 : 0.0; P0[i] = (emgss_real)P[i]; Qr[i] = (emgss_real)Q[i]; }
        for (size_t i = 0; i < m * m; i++) Rr[i] = (emgss_real)R[i];
        XT_REQUIRE(emgss_ukf_init(&k, &c, x0, P0) == EMGSS_OK);
        double e_case = 0;
        for (int s = 0; s < 400; s++) {
            const double u = sin(0.05 * s);
            double z[MM];
            simulate(&g, &L, LQ, LR, xt, u, z);
            emgss_real ur = (emgss_real)u, zr[MM];
            for (size_t i = 0; i < m; i++) zr[i] = (emgss_real)z[i];
            XT_REQUIRE(emgss_ukf_predict(&k, &ur, Qr, 1) == EMGSS_OK);
            XT_REQUIRE(emgss_ukf_update(&k, zr, Rr) == EMGSS_OK);
            /* KF: x = A x + B u; P = A P A^T + Q; S = H P H^T + R; K = P H^T S^-1 */
            double xn[NM], AP[NM * NM], Pn[NM * NM], HP[MM * NM], S[MM * MM], Si[MM * MM], K[NM * MM];
            for (size_t i = 0; i < n; i++) {
                xn[i] = L.B[i] * u;
                for (size_t j = 0; j < n; j++) xn[i] += L.A[i * n + j] * x[j];
            }
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j < n; j++) {
                    AP[i * n + j] = 0;
                    for (size_t l = 0; l < n; l++) AP[i * n + j] += L.A[i * n + l] * P[l * n + j];
                }
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j < n; j++) {
                    Pn[i * n + j] = Q[i * n + j];
                    for (size_t l = 0; l < n; l++) Pn[i * n + j] += AP[i * n + l] * L.A[j * n + l];
                }
            for (size_t i = 0; i < m; i++)
                for (size_t j = 0; j < n; j++) {
                    HP[i * n + j] = 0;
                    for (size_t l = 0; l < n; l++) HP[i * n + j] += L.H[i * n + l] * Pn[l * n + j];
                }
            for (size_t i = 0; i < m; i++)
                for (size_t j = 0; j < m; j++) {
                    S[i * m + j] = R[i * m + j];
                    for (size_t l = 0; l < n; l++) S[i * m + j] += HP[i * n + l] * L.H[j * n + l];
                }
            inv_d(S, m, Si);
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j < m; j++) {
                    K[i * m + j] = 0;
                    for (size_t l = 0; l < m; l++) K[i * m + j] += HP[l * n + i] * Si[l * m + j];
                }
            double y[MM];
            for (size_t i = 0; i < m; i++) {
                y[i] = z[i];
                for (size_t j = 0; j < n; j++) y[i] -= L.H[i * n + j] * xn[j];
            }
            for (size_t i = 0; i < n; i++) {
                x[i] = xn[i];
                for (size_t j = 0; j < m; j++) x[i] += K[i * m + j] * y[j];
            }
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j < n; j++) {
                    P[i * n + j] = Pn[i * n + j];
                    for (size_t l = 0; l < m; l++) P[i * n + j] -= K[i * m + l] * HP[l * n + j];
                }
            double ex = 0, mx = 0, eP = 0, mP = 0;
            for (size_t i = 0; i < n; i++) {
                ex = fmax(ex, fabs((double)k.x[i] - x[i])); mx = fmax(mx, fabs(x[i]));
            }
            for (size_t i = 0; i < n * n; i++) {
                eP = fmax(eP, fabs((double)k.P[i] - P[i])); mP = fmax(mP, fabs(P[i]));
            }
            e_case = fmax(e_case, fmax(ex / fmax(mx, 1e-300), eP / mP));
        }
        worst = fmax(worst, e_case);
        /* double: 1e-9 (STYLE.md section 7). float: measured <= ~1e-4, see docs/ukf.md. */
        XT_CHECK_MSG(e_case <= XT_TOL(1e-9, 1e-4), "seed %llu n %zu m %zu: nw %.3g",
                     (unsigned long long)seed, n, m, e_case);
    }
    printf("UKF vs KF (20 random linear models, 400 steps): worst normwise error %.3g\n", worst);
}

/* 2. Random stable nonlinear models: P exactly symmetric and positive definite every step. */
static void prop_spd(void)
{
    long steps = 0;
    for (uint64_t seed = 1; seed <= 40; seed++) {
        xt_rng g = {seed * 104729u};
        const size_t n = (size_t)xt_rng_int(&g, 1, NM), m = (size_t)xt_rng_int(&g, 1, MM);
        lin L;
        double Q[NM * NM], R[MM * MM], LQ[NM * NM], LR[MM * MM];
        random_model(&g, &L, n, m, Q, R);
        L.nl = xt_rng_range(&g, 0.02, 0.2);
        chol_d(Q, n, LQ);
        chol_d(R, m, LR);
        emgss_ukf_cfg c;
        emgss_ukf_cfg_default(&c);
        c.n = n; c.m = m;
        c.alpha = (emgss_real)xt_rng_range(&g, XT_IS_FLOAT ? 0.3 : 0.05, 1.0);
        c.kappa = (emgss_real)xt_rng_range(&g, 0.5 - (double)n * 0.5, 2.0);
        c.f = f_lin; c.h = h_lin; c.user = &L;
        c.sigma_mode = (seed & 1) ? EMGSS_UKF_SIGMA_REDRAW : EMGSS_UKF_SIGMA_REUSE;
        static emgss_ukf k;
        emgss_real x0[NM] = {0}, P0[NM * NM] = {0}, Qr[NM * NM], Rr[MM * MM];
        for (size_t i = 0; i < n; i++) P0[i * n + i] = 1;
        for (size_t i = 0; i < n * n; i++) Qr[i] = (emgss_real)Q[i];
        for (size_t i = 0; i < m * m; i++) Rr[i] = (emgss_real)R[i];
        XT_REQUIRE(emgss_ukf_init(&k, &c, x0, P0) == EMGSS_OK);
        double xt[NM] = {0};
        for (int s = 0; s < 300; s++) {
            double z[MM];
            const double u = 0.5 * sin(0.03 * s);
            simulate(&g, &L, LQ, LR, xt, u, z);
            emgss_real ur = (emgss_real)u, zr[MM];
            for (size_t i = 0; i < m; i++) zr[i] = (emgss_real)z[i];
            XT_CHECK_MSG(emgss_ukf_predict(&k, &ur, Qr, 1) == EMGSS_OK, "seed %llu step %d", (unsigned long long)seed, s);
            for (int phase = 0; phase < 2; phase++) {
                int sym = 1;
                for (size_t i = 0; i < n; i++)
                    for (size_t j = 0; j < i; j++) if (k.P[i * n + j] != k.P[j * n + i]) sym = 0;
                emgss_real Lc[NM * NM];
                memcpy(Lc, k.P, n * n * sizeof Lc[0]);
                const int pd = emgss__chol(Lc, n, n, NULL) == EMGSS_OK;
                XT_CHECK_MSG(sym && pd, "seed %llu step %d phase %d", (unsigned long long)seed, s, phase);
                if (phase == 0)
                    XT_CHECK_MSG(emgss_ukf_update(&k, zr, Rr) == EMGSS_OK, "seed %llu step %d", (unsigned long long)seed, s);
            }
            steps++;
        }
    }
    printf("P symmetric positive definite: %ld steps on 40 random models\n", steps);
}

/* 3. Consistent linear model: NIS ~ chi-square(m), mean about m. */
static void prop_nis(void)
{
    for (uint64_t seed = 1; seed <= 4; seed++) {
        xt_rng g = {seed * 15485863u};
        /* n 3..5, m 3..6, each capped by NM / MM */
        const size_t n0 = 3 + (size_t)seed % 3, m0 = 2 + (size_t)seed;
        const size_t n = n0 < NM ? n0 : NM, m = m0 < MM ? m0 : MM;
        lin L;
        double Q[NM * NM], R[MM * MM], LQ[NM * NM], LR[MM * MM];
        random_model(&g, &L, n, m, Q, R);
        chol_d(Q, n, LQ);
        chol_d(R, m, LR);
        emgss_ukf_cfg c;
        emgss_ukf_cfg_default(&c);
        c.n = n; c.m = m; c.alpha = 1; c.f = f_lin; c.h = h_lin; c.user = &L;
        static emgss_ukf k;
        emgss_real x0[NM] = {0}, P0[NM * NM] = {0}, Qr[NM * NM], Rr[MM * MM];
        for (size_t i = 0; i < n; i++) P0[i * n + i] = 1;
        for (size_t i = 0; i < n * n; i++) Qr[i] = (emgss_real)Q[i];
        for (size_t i = 0; i < m * m; i++) Rr[i] = (emgss_real)R[i];
        double xt[NM];
        for (size_t i = 0; i < n; i++) xt[i] = xt_rng_normal(&g);  /* x0 ~ N(0, I) = the prior */
        XT_REQUIRE(emgss_ukf_init(&k, &c, x0, P0) == EMGSS_OK);
        const int N = 6000;
        double sum = 0;
        for (int s = 0; s < N; s++) {
            double z[MM];
            const double u = sin(0.02 * s);
            simulate(&g, &L, LQ, LR, xt, u, z);
            emgss_real ur = (emgss_real)u, zr[MM];
            for (size_t i = 0; i < m; i++) zr[i] = (emgss_real)z[i];
            XT_REQUIRE(emgss_ukf_predict(&k, &ur, Qr, 1) == EMGSS_OK);
            XT_REQUIRE(emgss_ukf_update(&k, zr, Rr) == EMGSS_OK);
            sum += (double)k.nis;
        }
        const double mean = sum / N, sd = sqrt(2.0 * (double)m / N);
        printf("NIS seed %llu: m = %zu, mean %.3f (expected %zu +- %.3f)\n",
               (unsigned long long)seed, m, mean, m, sd);
        XT_CHECK_MSG(fabs(mean - (double)m) < 5 * sd, "seed %llu mean NIS %.3f m %zu",
                     (unsigned long long)seed, mean, m);
    }
}

int main(void)
{
    prop_equals_kf();
    prop_spd();
    prop_nis();
    return XT_DONE();
}
