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

void emgss__solve_lower4(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                         emgss_real *B, size_t ldb)
{
    /* Four right-hand sides per pass share each load of L_ik; each column's operations are
     * those of emgss__solve_lower in the same order (bit-identical results). */
    for (size_t i = 0; i < n; i++) {
        const emgss_real *li = L + i * ld;
        emgss_real *bi = B + i * ldb;
        emgss_real s0 = bi[0], s1 = bi[1], s2 = bi[2], s3 = bi[3];
        for (size_t k = 0; k < i; k++) {
            const emgss_real l = li[k];
            const emgss_real *bk = B + k * ldb;
            s0 -= l * bk[0];
            s1 -= l * bk[1];
            s2 -= l * bk[2];
            s3 -= l * bk[3];
        }
        const emgss_real d = inv_diag[i];
        bi[0] = s0 * d;
        bi[1] = s1 * d;
        bi[2] = s2 * d;
        bi[3] = s3 * d;
    }
}

void emgss__solve_lower8(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                         emgss_real *B, size_t ldb)
{
    /* emgss__solve_lower4 on eight right-hand sides per pass (bit-identical to it) */
    for (size_t i = 0; i < n; i++) {
        const emgss_real *li = L + i * ld;
        emgss_real *bi = B + i * ldb;
        emgss_real s0 = bi[0], s1 = bi[1], s2 = bi[2], s3 = bi[3];
        emgss_real s4 = bi[4], s5 = bi[5], s6 = bi[6], s7 = bi[7];
        for (size_t k = 0; k < i; k++) {
            const emgss_real l = li[k];
            const emgss_real *bk = B + k * ldb;
            s0 -= l * bk[0];
            s1 -= l * bk[1];
            s2 -= l * bk[2];
            s3 -= l * bk[3];
            s4 -= l * bk[4];
            s5 -= l * bk[5];
            s6 -= l * bk[6];
            s7 -= l * bk[7];
        }
        const emgss_real d = inv_diag[i];
        bi[0] = s0 * d;
        bi[1] = s1 * d;
        bi[2] = s2 * d;
        bi[3] = s3 * d;
        bi[4] = s4 * d;
        bi[5] = s5 * d;
        bi[6] = s6 * d;
        bi[7] = s7 * d;
    }
}

