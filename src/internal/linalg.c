/* SPDX-License-Identifier: MIT */
/* internal/linalg.c: Cholesky with failure detection and triangular solves. */
#include "internal/linalg.h"
#include "internal/math.h"
#include "internal/attr.h"

/* Row j of U (held in r) minus the w rows k0..k0+w-1 of U scaled by their column j, over the
 * columns i = i0..i_end-1, then (scale) times s:
 *   r_i = ((r_i - U_k0j U_k0i) - U_k1j U_k1i) - ...   [* s]
 * u0 is row k0 (as an index base, emgss__row_off), row k0 + 1 starts st after it, and each
 * further row dec (1 packed, 0 strided) less far after the one before.
 * The w rows (w <= 4) are read once per element of r: one load and store of r per w updates.
 * w and scale are constants after inlining. */
static EMGSS_INLINE void upd_row(emgss_real *restrict r, const emgss_real *restrict u0, size_t st,
                           size_t dec, size_t j, size_t i0, size_t i_end, const unsigned w,
                           const int scale, emgss_real s)
{
    /* only the rows that exist are addressed (w is a constant after inlining) */
    const emgss_real *restrict u1 = w > 1 ? u0 + st : u0;
    const emgss_real *restrict u2 = w > 2 ? u1 + (st - dec) : u0;
    const emgss_real *restrict u3 = w > 3 ? u2 + (st - 2u * dec) : u0;
    const emgss_real c0 = w > 0 ? u0[j] : EMGSS_R(0.0), c1 = w > 1 ? u1[j] : EMGSS_R(0.0);
    const emgss_real c2 = w > 2 ? u2[j] : EMGSS_R(0.0), c3 = w > 3 ? u3[j] : EMGSS_R(0.0);
    for (size_t i = i0; i < i_end; i++) {
        emgss_real a = r[i];
        if (w > 0) a -= c0 * u0[i];
        if (w > 1) a -= c1 * u1[i];
        if (w > 2) a -= c2 * u2[i];
        if (w > 3) a -= c3 * u3[i];
        r[i] = scale ? a * s : a;
    }
}

/* The last pass of row j (w = 0..4 rows from u0), fused with the pivot: element j first, its
 * square root and reciprocal, then the rest of the row scaled by it. Not forced inline: one
 * copy per w would cost 1.2 KB of flash at -Os and the stack of the deepest init path. */
static emgss_status last_pass(emgss_real *r, const emgss_real *u0, size_t st, size_t dec, size_t j,
                                     size_t n, const unsigned w, emgss_real *inv_diag)
{
    upd_row(r, u0, st, dec, j, j, j + 1, w, 0, EMGSS_R(0.0));
    /* U_jj = sqrt(A_jj - sum_k L_jk^2). "!(d > 0)" also rejects NaN; the isfinite test
     * rejects +Inf (which would otherwise give U_ji = x/Inf = 0 and hide the problem). */
    const emgss_real d = r[j];
    if (!(d > EMGSS_R(0.0)) || !emgss_isfinite(d)) return EMGSS_ENUMERIC;
    const emgss_real ujj = emgss_sqrt(d);
    const emgss_real inv = EMGSS_R(1.0) / ujj;
    r[j] = ujj;
    if (inv_diag) inv_diag[j] = inv;
    upd_row(r, u0, st, dec, j, j + 1, n, w, 1, inv);
    return EMGSS_OK;
}

emgss_status emgss__chol(emgss_real *A, size_t n, size_t ld, emgss_real *inv_diag)
{
    const size_t dec = ld ? 0u : 1u;
    for (size_t j = 0; j < n; j++) {
        emgss_real *r = A + emgss__row_off(j, n, ld);   /* row j: A_ji, i >= j, becomes U_ji */
        /* minus the rows k < j, in the order k = 0, 1, ...: Crout's sums, element by element;
         * four rows per pass, the last pass (1..4 rows, or none for j = 0) with the pivot */
        size_t k = 0;
        const emgss_real *u = A;   /* row k; the next one starts st after it */
        size_t st = ld ? ld : n - 1u;
        for (; j - k > 4; k += 4) {
            upd_row(r, u, st, dec, j, j, n, 4, 0, EMGSS_R(0.0));
            u += 4u * st - 6u * dec;
            st -= 4u * dec;
        }
        emgss_status rc;
        switch (j - k) {
        case 0: rc = last_pass(r, u, st, dec, j, n, 0, inv_diag); break;
        case 1: rc = last_pass(r, u, st, dec, j, n, 1, inv_diag); break;
        case 2: rc = last_pass(r, u, st, dec, j, n, 2, inv_diag); break;
        case 3: rc = last_pass(r, u, st, dec, j, n, 3, inv_diag); break;
        default: rc = last_pass(r, u, st, dec, j, n, 4, inv_diag); break;
        }
        if (rc != EMGSS_OK) return rc;
    }
    return EMGSS_OK;
}

void emgss__solve_fwd(const emgss_real *U, size_t n, size_t ld, const emgss_real *inv_diag,
                      emgss_real *b)
{
    for (size_t i = 0; i < n; i++) {
        emgss_real s = b[i];
        for (size_t k = 0; k < i; k++) s -= U[emgss__row_off(k, n, ld) + i] * b[k];
        b[i] = s * inv_diag[i];
    }
}

void emgss__solve_bwd(const emgss_real *U, size_t n, size_t ld, const emgss_real *inv_diag,
                      emgss_real *b)
{
    /* Column-oriented: once y_i is known, remove its contribution U_ki y_i (k < i) from the
     * remaining right-hand side (column i of U). */
    for (size_t ii = n; ii-- > 0;) {
        const emgss_real yi = b[ii] * inv_diag[ii];
        b[ii] = yi;
        for (size_t k = 0; k < ii; k++) b[k] -= U[emgss__row_off(k, n, ld) + ii] * yi;
    }
}

/* Forward substitution on W columns of B at once (W = 4 or 8, a constant after inlining): each
 * column gets emgss__solve_fwd's operations in the same order (bit-identical results), but each
 * U_ki is loaded once for the W columns. The accumulators are named scalars, not an array:
 * at -Os GCC keeps an array on the stack (a load and a store per column and k; measured on the
 * Cortex-M4 under QEMU), scalars stay in registers. */
static EMGSS_INLINE void solve_fwd_cols(const emgss_real *U, size_t n, size_t ld, const emgss_real *inv_diag,
                                  emgss_real *B, size_t ldb, const unsigned w)
{
    const int wide = w > 4;
    for (size_t i = 0; i < n; i++) {
        emgss_real *bi = B + i * ldb;
        emgss_real s0 = bi[0], s1 = bi[1], s2 = bi[2], s3 = bi[3];
        emgss_real s4 = wide ? bi[4] : EMGSS_R(0.0), s5 = wide ? bi[5] : EMGSS_R(0.0);
        emgss_real s6 = wide ? bi[6] : EMGSS_R(0.0), s7 = wide ? bi[7] : EMGSS_R(0.0);
        /* U_ki walks down column i: row k + 1 starts ld (packed: n - 1 - k) after row k */
        const emgss_real *uk = U + i, *bk = B;
        size_t step = ld ? ld : n - 1u;
        const size_t dec = ld ? 0u : 1u;
        for (size_t k = 0; k < i; k++, uk += step, step -= dec, bk += ldb) {
            const emgss_real l = *uk;
            s0 -= l * bk[0];
            s1 -= l * bk[1];
            s2 -= l * bk[2];
            s3 -= l * bk[3];
            if (wide) {
                s4 -= l * bk[4];
                s5 -= l * bk[5];
                s6 -= l * bk[6];
                s7 -= l * bk[7];
            }
        }
        const emgss_real d = inv_diag[i];
        bi[0] = s0 * d;
        bi[1] = s1 * d;
        bi[2] = s2 * d;
        bi[3] = s3 * d;
        if (wide) {
            bi[4] = s4 * d;
            bi[5] = s5 * d;
            bi[6] = s6 * d;
            bi[7] = s7 * d;
        }
    }
}

void emgss__solve_fwd4(const emgss_real *U, size_t n, size_t ld, const emgss_real *inv_diag,
                       emgss_real *B, size_t ldb)
{
    solve_fwd_cols(U, n, ld, inv_diag, B, ldb, 4);
}

void emgss__solve_fwd8(const emgss_real *U, size_t n, size_t ld, const emgss_real *inv_diag,
                       emgss_real *B, size_t ldb)
{
    solve_fwd_cols(U, n, ld, inv_diag, B, ldb, 8);
}
