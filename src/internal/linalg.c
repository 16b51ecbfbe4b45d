/* SPDX-License-Identifier: MIT */
/* internal/linalg.c: Cholesky with failure detection and triangular solves. */
#include "internal/linalg.h"
#include "internal/math.h"

emgss_status emgss__chol_lower(emgss_real *A, size_t n, size_t ld, emgss_real *inv_diag)
{
    for (size_t j = 0; j < n; j++) {
        emgss_real *aj = A + j * ld;
        /* L_jj = sqrt(A_jj - sum_k L_jk^2). "!(d > 0)" also rejects NaN; the isfinite test
         * rejects +Inf (which would otherwise give L_ij = x/Inf = 0 and hide the problem). */
        emgss_real d = aj[j];
        for (size_t k = 0; k < j; k++) d -= aj[k] * aj[k];
        if (!(d > EMGSS_R(0.0)) || !emgss_isfinite(d)) return EMGSS_ENUMERIC;
        const emgss_real ljj = emgss_sqrt(d);
        const emgss_real inv = EMGSS_R(1.0) / ljj;
        aj[j] = ljj;
        if (inv_diag) inv_diag[j] = inv;
        /* L_ij = (A_ij - sum_k L_ik L_jk) / L_jj for i > j: rows i and j are contiguous. */
        for (size_t i = j + 1; i < n; i++) {
            emgss_real *ai = A + i * ld;
            emgss_real s = ai[j];
            for (size_t k = 0; k < j; k++) s -= ai[k] * aj[k];
            ai[j] = s * inv;
        }
    }
    return EMGSS_OK;
}

void emgss__solve_lower(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                        emgss_real *b)
{
    for (size_t i = 0; i < n; i++) {
        const emgss_real *li = L + i * ld;
        emgss_real s = b[i];
        for (size_t k = 0; k < i; k++) s -= li[k] * b[k];
        b[i] = s * inv_diag[i];
    }
}

void emgss__solve_lower_t(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                          emgss_real *b)
{
    /* Column-oriented: once y_i is known, remove its contribution L_ik y_i (k < i) from the
     * remaining right-hand side; this walks L by rows (contiguous). */
    for (size_t ii = n; ii-- > 0;) {
        const emgss_real *li = L + ii * ld;
        const emgss_real yi = b[ii] * inv_diag[ii];
        b[ii] = yi;
        for (size_t k = 0; k < ii; k++) b[k] -= li[k] * yi;
    }
}

/* Forward substitution on W columns of B at once (W = 4 or 8, a constant after inlining, so the
 * accumulators live in registers): each column gets emgss__solve_lower's operations in the same
 * order (bit-identical results), but each L_ik is loaded once for the W columns. */
static inline void solve_lower_cols(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                                    emgss_real *B, size_t ldb, const unsigned w)
{
    for (size_t i = 0; i < n; i++) {
        const emgss_real *li = L + i * ld;
        emgss_real *bi = B + i * ldb;
        emgss_real s[8];
        for (unsigned c = 0; c < w; c++) s[c] = bi[c];
        for (size_t k = 0; k < i; k++) {
            const emgss_real l = li[k];
            const emgss_real *bk = B + k * ldb;
            for (unsigned c = 0; c < w; c++) s[c] -= l * bk[c];
        }
        const emgss_real d = inv_diag[i];
        for (unsigned c = 0; c < w; c++) bi[c] = s[c] * d;
    }
}

void emgss__solve_lower4(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                         emgss_real *B, size_t ldb)
{
    solve_lower_cols(L, n, ld, inv_diag, B, ldb, 4);
}

void emgss__solve_lower8(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                         emgss_real *B, size_t ldb)
{
    solve_lower_cols(L, n, ld, inv_diag, B, ldb, 8);
}

