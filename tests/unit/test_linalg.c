/* SPDX-License-Identifier: MIT */
/* test_linalg.c: Cholesky (reconstruction, bit-identity with Cholesky-Crout, failure detection,
 * strides, in place, untouched lower triangle, packed storage), triangular solves. */
#include <string.h>
#include "internal/linalg.h"
#include "rng.h"
#include "tol.h"
#include "xt.h"
XT_MAIN_DEFS

enum { NMAX = 16, LD = 19 };

/* Random SPD A = B B^T + n I, stride LD; returns max |A|. */
static double rand_spd(xt_rng *g, size_t n, emgss_real *A)
{
    double B[NMAX * NMAX], mx = 0;
    for (size_t i = 0; i < n * n; i++) B[i] = xt_rng_range(g, -1, 1);
    for (size_t i = 0; i < n; i++)
        for (size_t j = 0; j < n; j++) {
            double s = (i == j) ? (double)n : 0.0;
            for (size_t k = 0; k < n; k++) s += B[i * n + k] * B[j * n + k];
            A[i * LD + j] = (emgss_real)s;
            if (s > mx) mx = s;
        }
    return mx;
}

/* The textbook Cholesky-Crout, column by column, on the lower triangle (in place): the
 * reference the transposed, row-updating emgss__chol must equal bit for bit. */
static int crout_lower(emgss_real *A, size_t n, size_t ld)
{
    for (size_t j = 0; j < n; j++) {
        emgss_real *aj = A + j * ld;
        emgss_real d = aj[j];
        for (size_t k = 0; k < j; k++) d -= aj[k] * aj[k];
        if (!(d > 0)) return 0;
        const emgss_real ljj = (emgss_real)sqrt((double)d), inv = EMGSS_R(1.0) / ljj;
        aj[j] = ljj;
        for (size_t i = j + 1; i < n; i++) {
            emgss_real *ai = A + i * ld;
            emgss_real s = ai[j];
            for (size_t k = 0; k < j; k++) s -= ai[k] * aj[k];
            ai[j] = s * inv;
        }
    }
    return 1;
}

int main(void)
{
    xt_rng g = {20240611u};
    const emgss_real CAN = EMGSS_R(-777.25);
    for (int trial = 0; trial < 200; trial++) {
        size_t n = (size_t)xt_rng_int(&g, 1, NMAX);
        emgss_real A[NMAX * LD], U[NMAX * LD + 8], inv[NMAX + 8];
        double mx = rand_spd(&g, n, A);
        for (size_t i = 0; i < EMGSS_ARRAY_LEN(U); i++) U[i] = CAN;
        for (size_t i = 0; i < n; i++)
            for (size_t j = i; j < n; j++) U[i * LD + j] = A[i * LD + j];
        for (size_t i = 0; i < EMGSS_ARRAY_LEN(inv); i++) inv[i] = CAN;
        XT_REQUIRE(emgss__chol(U, n, LD, inv) == EMGSS_OK);
        /* strict lower triangle, row padding and the tail untouched; inv_diag only n long */
        int untouched = 1;
        for (size_t i = 0; i < NMAX; i++)
            for (size_t j = 0; j < LD; j++)
                if ((i >= n || j < i || j >= n) && U[i * LD + j] != CAN) untouched = 0;
        for (size_t i = NMAX * LD; i < EMGSS_ARRAY_LEN(U); i++) if (U[i] != CAN) untouched = 0;
        for (size_t i = n; i < EMGSS_ARRAY_LEN(inv); i++) if (inv[i] != CAN) untouched = 0;
        XT_CHECK_MSG(untouched, "trial %d n %zu", trial, n);
        /* U^T U == A, diag positive, inv_diag = 1/U_ii */
        double err = 0;
        for (size_t i = 0; i < n; i++) {
            XT_CHECK(U[i * LD + i] > 0);
            XT_NEAR(inv[i] * U[i * LD + i], 1.0, XT_TOL(1e-15, 1e-6), 0);
            for (size_t j = 0; j <= i; j++) {
                double s = 0;
                for (size_t k = 0; k <= j; k++) s += (double)U[k * LD + i] * (double)U[k * LD + j];
                double d = fabs(s - (double)A[i * LD + j]);
                if (d > err) err = d;
            }
        }
        XT_CHECK_MSG(err <= XT_TOL(1e-14, 1e-5) * mx, "trial %d: |U^T U - A| = %g", trial, err);
        /* bit-identical to Cholesky-Crout's lower factor, transposed */
        {
            emgss_real C[NMAX * LD];
            memcpy(C, A, sizeof C);
            XT_REQUIRE(crout_lower(C, n, LD));
            int same = 1;
            for (size_t i = 0; i < n; i++)
                for (size_t j = 0; j <= i; j++)
                    if (memcmp(&C[i * LD + j], &U[j * LD + i], sizeof C[0]) != 0) same = 0;
            XT_CHECK_MSG(same, "trial %d n %zu: not Crout's factor bit for bit", trial, n);
        }

        /* solves: L y = b then L^T x = y solves A x = b */
        emgss_real b[NMAX], xs[NMAX];
        for (size_t i = 0; i < n; i++) b[i] = xs[i] = (emgss_real)xt_rng_range(&g, -2, 2);
        emgss__solve_fwd(U, n, LD, inv, xs);
        emgss__solve_bwd(U, n, LD, inv, xs);
        double rmax = 0, bmax = 0;
        for (size_t i = 0; i < n; i++) {
            double s = 0;
            for (size_t j = 0; j < n; j++) {
                const emgss_real aij = j <= i ? A[i * LD + j] : A[j * LD + i];
                s += (double)aij * (double)xs[j];
            }
            if (fabs(s - (double)b[i]) > rmax) rmax = fabs(s - (double)b[i]);
            if (fabs((double)b[i]) > bmax) bmax = fabs((double)b[i]);
        }
        XT_CHECK_MSG(rmax <= XT_TOL(1e-12, 1e-4) * bmax, "trial %d: residual %g", trial, rmax);

        /* multi-column solves: each of the 4 (8) columns of B (row stride 11, beyond the
         * kernel's columns untouched) equals the single-column solve bit for bit */
        {
            enum { LDB = 11 };
            emgss_real B4[NMAX * LDB], B8[NMAX * LDB], col[8][NMAX];
            for (size_t i = 0; i < NMAX * LDB; i++) B4[i] = B8[i] = CAN;
            for (size_t i = 0; i < n; i++)
                for (size_t c = 0; c < 8; c++) B4[i * LDB + c] = B8[i * LDB + c] = col[c][i] = (emgss_real)xt_rng_range(&g, -2, 2);
            for (size_t c = 0; c < 8; c++) emgss__solve_fwd(U, n, LD, inv, col[c]);
            emgss__solve_fwd4(U, n, LD, inv, B4, LDB);
            emgss__solve_fwd4(U, n, LD, inv, B4 + 4, LDB);
            emgss__solve_fwd8(U, n, LD, inv, B8, LDB);
            int same4 = 1, same8 = 1, pad = 1;
            for (size_t i = 0; i < n; i++) {
                for (size_t c = 0; c < 8; c++) {
                    if (memcmp(&B4[i * LDB + c], &col[c][i], sizeof col[c][i]) != 0) same4 = 0;
                    if (memcmp(&B8[i * LDB + c], &col[c][i], sizeof col[c][i]) != 0) same8 = 0;
                }
                for (size_t c = 8; c < LDB; c++) if (B8[i * LDB + c] != CAN) pad = 0;
            }
            XT_CHECK_MSG(same4 && same8 && pad, "trial %d n %zu: 4-col %d 8-col %d pad %d", trial, n, same4, same8, pad);
        }

        /* without inv_diag, same factor bit for bit */
        emgss_real U2[NMAX * LD];
        memcpy(U2, A, sizeof U2);
        XT_REQUIRE(emgss__chol(U2, n, LD, NULL) == EMGSS_OK);
        int same = 1;
        for (size_t i = 0; i < n; i++)
            for (size_t j = i; j < n; j++) if (U2[i * LD + j] != U[i * LD + j]) same = 0;
        XT_CHECK(same);

        /* packed storage (EMGSS__PACKED, as the UKF keeps S): the same factor, inv_diag and
         * solves bit for bit, nothing written past the n (n + 1)/2 elements */
        {
            emgss_real Up[EMGSS__PACKED_LEN(NMAX) + 4], invp[NMAX];
            const size_t np = EMGSS__PACKED_LEN(n);
            for (size_t i = 0; i < EMGSS_ARRAY_LEN(Up); i++) Up[i] = CAN;
            for (size_t i = 0, t = 0; i < n; i++)
                for (size_t j = i; j < n; j++) Up[t++] = A[i * LD + j];
            XT_REQUIRE(emgss__chol(Up, n, EMGSS__PACKED, invp) == EMGSS_OK);
            int psame = 1, ptail = 1;
            for (size_t i = 0, t = 0; i < n; i++) {
                if (memcmp(&invp[i], &inv[i], sizeof inv[i]) != 0) psame = 0;
                for (size_t j = i; j < n; j++, t++)
                    if (memcmp(&Up[t], &U[i * LD + j], sizeof U[0]) != 0) psame = 0;
            }
            for (size_t i = np; i < EMGSS_ARRAY_LEN(Up); i++) if (Up[i] != CAN) ptail = 0;
            XT_CHECK_MSG(psame && ptail, "trial %d n %zu: packed factor same %d tail %d", trial, n, psame, ptail);
            enum { LDB = 9 };
            emgss_real Bf[NMAX * LDB], Bp[NMAX * LDB], bf[NMAX], bp[NMAX], bb[NMAX], bq[NMAX];
            for (size_t i = 0; i < n; i++) {
                bf[i] = bp[i] = bb[i] = bq[i] = (emgss_real)xt_rng_range(&g, -2, 2);
                for (size_t c = 0; c < LDB; c++) Bf[i * LDB + c] = Bp[i * LDB + c] = (emgss_real)xt_rng_range(&g, -2, 2);
            }
            emgss__solve_fwd(U, n, LD, inv, bf);
            emgss__solve_fwd(Up, n, EMGSS__PACKED, invp, bp);
            emgss__solve_bwd(U, n, LD, inv, bb);
            emgss__solve_bwd(Up, n, EMGSS__PACKED, invp, bq);
            emgss__solve_fwd8(U, n, LD, inv, Bf, LDB);
            emgss__solve_fwd8(Up, n, EMGSS__PACKED, invp, Bp, LDB);
            emgss__solve_fwd4(U, n, LD, inv, Bf + 4, LDB);
            emgss__solve_fwd4(Up, n, EMGSS__PACKED, invp, Bp + 4, LDB);
            XT_CHECK_MSG(memcmp(bf, bp, n * sizeof bf[0]) == 0 && memcmp(bb, bq, n * sizeof bb[0]) == 0 &&
                             memcmp(Bf, Bp, n * LDB * sizeof Bf[0]) == 0,
                         "trial %d n %zu: packed solves differ", trial, n);
        }
    }

    /* failure detection: not PD, semi-definite, NaN anywhere in the upper triangle, +Inf */
    {
        emgss_real A[9] = {4, 2, 1, 0, 1, 3, 0, 0, 2};  /* upper: [[4,2,1],[1,3],[2]] -> d = -8 */
        XT_EQ_INT(emgss__chol(A, 3, 3, NULL), EMGSS_ENUMERIC);
        emgss_real Z[4] = {1, 1, 0, 1};                 /* [[1,1],[1,1]] singular */
        XT_EQ_INT(emgss__chol(Z, 2, 2, NULL), EMGSS_ENUMERIC);
        emgss_real Ng[1] = {-1};
        XT_EQ_INT(emgss__chol(Ng, 1, 1, NULL), EMGSS_ENUMERIC);
        emgss_real Zero[1] = {0};
        XT_EQ_INT(emgss__chol(Zero, 1, 1, NULL), EMGSS_ENUMERIC);
        for (size_t pos = 0; pos < 6; pos++) {
            const size_t ii[6] = {0, 0, 1, 0, 1, 2}, jj[6] = {0, 1, 1, 2, 2, 2};
            emgss_real B[9] = {2, 0.5, 0.125, 0, 2, 0.25, 0, 0, 2};
            B[ii[pos] * 3 + jj[pos]] = (emgss_real)NAN;
            XT_EQ_INT(emgss__chol(B, 3, 3, NULL), EMGSS_ENUMERIC);
            emgss_real C[9] = {2, 0.5, 0.125, 0, 2, 0.25, 0, 0, 2};
            C[ii[pos] * 3 + jj[pos]] = (emgss_real)INFINITY;
            XT_EQ_INT(emgss__chol(C, 3, 3, NULL), EMGSS_ENUMERIC);
        }
        emgss_real I1[1] = {EMGSS_R(2.25)}, inv1[1];
        XT_EQ_INT(emgss__chol(I1, 1, 1, inv1), EMGSS_OK);
        XT_CHECK(I1[0] == EMGSS_R(1.5));
        XT_EQ_INT(emgss__chol(I1, 0, 1, NULL), EMGSS_OK);  /* n = 0: nothing to do */
    }

    return XT_DONE();
}
