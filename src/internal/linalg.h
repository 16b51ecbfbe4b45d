/* SPDX-License-Identifier: MIT */
/* internal/linalg.h: small dense kernels for the estimators (Cholesky, triangular solves). */
#ifndef EMGSS_INTERNAL_LINALG_H
#define EMGSS_INTERNAL_LINALG_H

#include <stddef.h>
#include "emgss/types.h"

/** The ld of packed upper-triangular storage (see emgss__chol). */
#define EMGSS__PACKED ((size_t)0)

/** Elements of an n x n upper triangle in packed storage. */
#define EMGSS__PACKED_LEN(n) ((size_t)(n) * ((size_t)(n) + 1u) / 2u)

/** Row k of an n x n upper triangle as an index base: element (k, i), i >= k, is at
 *  emgss__row_off(k, n, ld) + i. Row stride ld, or packed (ld == EMGSS__PACKED: row k's
 *  elements k..n-1, rows one after the other, EMGSS__PACKED_LEN(n) in all). */
static inline size_t emgss__row_off(size_t k, size_t n, size_t ld)
{
    return ld ? k * ld : k * n - k * (k + 1u) / 2u;
}

/*
 * Conventions: matrices are row-major with a row stride `ld` (in elements, ld >= n); element
 * (i, j) is A[i*ld + j]. "Lower" means i >= j, "upper" i <= j. The Cholesky factor is kept
 * transposed: U = L^T in the upper triangle, so that row k of U is column k of L (contiguous:
 * the factorisation's updates, the sigma points and the solves walk it by rows). No function
 * allocates or calls anything but emgss_sqrt; none checks its pointer arguments (callers are
 * internal).
 */

/**
 * In-place Cholesky factor A = L L^T, written transposed: U = L^T (U_ij = L_ji).
 * Reads only the upper triangle (diagonal included) of A (for a symmetric A the same numbers
 * as the lower one) and overwrites only that triangle with U; the strict lower triangle is
 * neither read nor written. Left-looking by rows of U, each row updated by four earlier rows
 * per pass (the updates vectorise along the row); every element gets exactly Cholesky-Crout's
 * operations in the same order (A_ij - L_i0 L_j0 - L_i1 L_j1 - ..., then times 1/L_jj), so the
 * factor is bit-identical to the textbook column-by-column one.
 * @param[in,out] A         n x n, stride ld; or packed (ld = EMGSS__PACKED): the upper
 *                          triangle by rows, row k's elements k..n-1 one after the other,
 *                          element (k, i) at k n - k (k + 1)/2 + i, n (n + 1)/2 in all.
 *                          The solves below take U in the same storage (the same ld).
 * @param[out]    inv_diag  [n] receives 1/U_ii (used by the solves below), or NULL.
 * @return EMGSS_OK; EMGSS_ENUMERIC when a pivot is not > 0 or not finite (A not positive
 *         definite, or it holds a NaN/Inf: every upper element reaches some pivot). On failure
 *         the upper triangle is partly overwritten.
 * Cost: n^3/6 multiply-adds, n square roots, n divisions.
 */
emgss_status emgss__chol(emgss_real *A, size_t n, size_t ld, emgss_real *inv_diag);

/** Solve L y = b in place (forward substitution), L = U^T with U from emgss__chol (stride ld),
 *  inv_diag its reciprocal diagonal. Cost n^2/2 multiply-adds, no division. */
void emgss__solve_fwd(const emgss_real *U, size_t n, size_t ld, const emgss_real *inv_diag,
                      emgss_real *b);

/** Solve L Y = B in place for four right-hand sides at once: the columns 0..3 of B, row i at
 *  B + i*ldb (ldb >= 4). Each column gets exactly emgss__solve_fwd's operations in the same
 *  order (bit-identical), but U is read once for the four. Cost 2 n^2 multiply-adds. */
void emgss__solve_fwd4(const emgss_real *U, size_t n, size_t ld, const emgss_real *inv_diag,
                       emgss_real *B, size_t ldb);
/** emgss__solve_fwd4 on eight columns of B (B + 8 <= the row length ldb). */
void emgss__solve_fwd8(const emgss_real *U, size_t n, size_t ld, const emgss_real *inv_diag,
                       emgss_real *B, size_t ldb);

/** Solve L^T y = U y = b in place (back substitution). Cost n^2/2 multiply-adds, no division. */
void emgss__solve_bwd(const emgss_real *U, size_t n, size_t ld, const emgss_real *inv_diag,
                      emgss_real *b);

#endif
