/* SPDX-License-Identifier: MIT */
/* internal/linalg.h: small dense kernels for the estimators (Cholesky, triangular solves). */
#ifndef EMGSS_INTERNAL_LINALG_H
#define EMGSS_INTERNAL_LINALG_H

#include <stddef.h>
#include "emgss/types.h"

/*
 * Conventions: matrices are row-major with a row stride `ld` (in elements, ld >= n); element
 * (i, j) is A[i*ld + j]. "Lower" means i >= j. No function allocates or calls anything but
 * emgss_sqrt; none checks its pointer arguments (callers are internal).
 */

/**
 * In-place lower Cholesky factor, A = L L^T (Cholesky-Crout, column by column).
 * Reads only the lower triangle (diagonal included) of A and overwrites only that triangle
 * with L; the strict upper triangle is neither read nor written, so a caller can keep the
 * symmetric matrix itself there.
 * @param[in,out] A         n x n, stride ld.
 * @param[out]    inv_diag  [n] receives 1/L_ii (used by the solves below), or NULL.
 * @return EMGSS_OK; EMGSS_ENUMERIC when a pivot is not > 0 or not finite (A not positive
 *         definite, or it holds a NaN/Inf: every lower element reaches some pivot). On failure
 *         the lower triangle is partly overwritten.
 * Cost: n^3/6 multiply-adds, n square roots, n divisions.
 */
emgss_status emgss__chol_lower(emgss_real *A, size_t n, size_t ld, emgss_real *inv_diag);

/** Solve L y = b in place (forward substitution). L: lower factor from emgss__chol_lower,
 *  inv_diag its reciprocal diagonal. Cost n^2/2 multiply-adds, no division. */
void emgss__solve_lower(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                        emgss_real *b);

/** Solve L Y = B in place for four right-hand sides at once: the columns 0..3 of B, row i at
 *  B + i*ldb (ldb >= 4). Each column gets exactly emgss__solve_lower's operations in the same
 *  order (bit-identical), but L is read once for the four. Cost 2 n^2 multiply-adds. */
void emgss__solve_lower4(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                         emgss_real *B, size_t ldb);
/** emgss__solve_lower4 on eight columns of B (B + 8 <= the row length ldb). */
void emgss__solve_lower8(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                         emgss_real *B, size_t ldb);

/** Solve L^T y = b in place (back substitution). Cost n^2/2 multiply-adds, no division. */
void emgss__solve_lower_t(const emgss_real *L, size_t n, size_t ld, const emgss_real *inv_diag,
                          emgss_real *b);

#endif
