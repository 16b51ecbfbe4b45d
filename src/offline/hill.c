/* SPDX-License-Identifier: MIT */
/* hill.c: Hill-type muscle (eqs. 2-11) and the corrected eq.-13 coefficients of eq. 12. */
#include <math.h>
#include "emgss/hill.h"
#include "internal/math.h"

/* cos(phi) below this is treated as a 90-degree pennation: the fibre would not pull on the
 * tendon at all, and 1/cos(phi) in l_m (eq. 7) would blow up. */
#define HILL_MIN_COS_PHI 1e-6

void emgss_hill_cfg_default(emgss_hill_cfg *cfg)
{
    cfg->f0_newton = 1000.0;
    cfg->l0_m = 0.1;
    cfg->lt_m = 0.2;
    cfg->phi_rad = 0.1;
    cfg->b0_m = 0.3;
    cfg->b1_m_per_rad = 0.04;
    cfg->inertia_kg_m2 = 0.5;
    cfg->tau_egm_newton_m = 20.0;
    cfg->q0 = -2.12; /* eq. 6, from the force-length fits of the paper's refs. [21], [22] */
    cfg->q1 = 6.09;
    cfg->q2 = -3.20;
    cfg->arm = EMGSS_HILL_ARM_PAPER;
}

emgss_status emgss_hill_validate(const emgss_hill_cfg *c)
{
    if (c == NULL) return EMGSS_EINVAL;
    /* `!(x > 0)` rejects NaN as well as x <= 0. */
    if (!isfinite(c->f0_newton) || !(c->f0_newton > 0.0)) return EMGSS_EINVAL;
    if (!isfinite(c->l0_m) || !(c->l0_m > 0.0)) return EMGSS_EINVAL;
    if (!isfinite(c->lt_m) || !(c->lt_m >= 0.0)) return EMGSS_EINVAL;
    if (!isfinite(c->phi_rad) || !(c->phi_rad >= 0.0) || !(cos(c->phi_rad) >= HILL_MIN_COS_PHI) ||
        c->phi_rad > 1.5707963267948966)
        return EMGSS_EINVAL;
    if (!isfinite(c->b0_m) || !(c->b0_m > 0.0)) return EMGSS_EINVAL;
    if (!isfinite(c->b1_m_per_rad) || c->b1_m_per_rad == 0.0) return EMGSS_EINVAL;
    if (!isfinite(c->inertia_kg_m2) || !(c->inertia_kg_m2 > 0.0)) return EMGSS_EINVAL;
    if (!isfinite(c->tau_egm_newton_m) || !(c->tau_egm_newton_m >= 0.0)) return EMGSS_EINVAL;
    if (!isfinite(c->q0) || !isfinite(c->q1) || !isfinite(c->q2)) return EMGSS_EINVAL;
    if (c->arm != EMGSS_HILL_ARM_PAPER && c->arm != EMGSS_HILL_ARM_VIRTUAL_WORK) return EMGSS_EINVAL;
    return EMGSS_OK;
}

double emgss_hill_fa(const emgss_hill_cfg *c, double l)
{
    if (!(l >= 0.5 && l <= 1.5)) return 0.0; /* eq. 6, "otherwise" branch (NaN lands here too) */
    return c->q0 + c->q1 * l + c->q2 * (l * l);
}

double emgss_hill_fp(double l) { return exp(10.0 * l - 15.0); }

double emgss_hill_fv(double v)
{
    (void)v; /* eq. 6: f_V == 1, the paper's quasi-static simplification */
    return 1.0;
}

double emgss_hill_fmt(const emgss_hill_cfg *c, double l, double act)
{
    /* eq. 5 with eqs. 2-4: [f_A f_V a + f_P] F0 cos(phi) */
    return (emgss_hill_fa(c, l) * emgss_hill_fv(0.0) * act + emgss_hill_fp(l)) * c->f0_newton * cos(c->phi_rad);
}

double emgss_hill_lmt(const emgss_hill_cfg *c, double theta) { return c->b0_m + c->b1_m_per_rad * theta; }

double emgss_hill_lnorm(const emgss_hill_cfg *c, double theta)
{
    /* eq. 7 solved for the fibre length, then eq. 3's normalisation */
    const double lm = (emgss_hill_lmt(c, theta) - c->lt_m) / cos(c->phi_rad);
    return lm / c->l0_m;
}

double emgss_hill_moment_arm(const emgss_hill_cfg *c)
{
    return c->arm == EMGSS_HILL_ARM_VIRTUAL_WORK ? -c->b1_m_per_rad : c->b1_m_per_rad; /* eq. 9 */
}

double emgss_hill_torque(const emgss_hill_cfg *c, double theta, double act)
{
    return emgss_hill_fmt(c, emgss_hill_lnorm(c, theta), act) * emgss_hill_moment_arm(c); /* eq. 10 */
}

double emgss_hill_accel(const emgss_hill_cfg *c, double theta, double act)
{
    return (emgss_hill_torque(c, theta, act) - c->tau_egm_newton_m * sin(theta)) / c->inertia_kg_m2; /* eq. 11 */
}

emgss_status emgss_hill_coefs(const emgss_hill_cfg *c, double s[EMGSS_HILL_NS])
{
    if (s == NULL || emgss_hill_validate(c) != EMGSS_OK) return EMGSS_EINVAL;
    const double cphi = cos(c->phi_rad);
    /* l(theta) = u0 + u1 theta (eqs. 7, 8, 3) */
    const double u0 = (c->b0_m - c->lt_m) / (c->l0_m * cphi);
    const double u1 = c->b1_m_per_rad / (c->l0_m * cphi);
    /* thdd = K [f_A(l) a + f_P(l)] - (tau_egm/I_e) sin(theta), K = F0 cos(phi) r / I_e */
    const double K = c->f0_newton * cphi * emgss_hill_moment_arm(c) / c->inertia_kg_m2;
    /* f_A(u0 + u1 th) = (q0 + q1 u0 + q2 u0^2) + u1 (q1 + 2 q2 u0) th + q2 u1^2 th^2 */
    s[EMGSS_HILL_S0] = K * (c->q0 + c->q1 * u0 + c->q2 * (u0 * u0));
    s[EMGSS_HILL_S1] = K * u1 * (c->q1 + 2.0 * c->q2 * u0);
    s[EMGSS_HILL_S2] = K * c->q2 * (u1 * u1);
    /* f_P = exp(10 u0 - 15) exp(10 u1 th) */
    s[EMGSS_HILL_S3] = K * exp(10.0 * u0 - 15.0);
    s[EMGSS_HILL_S4] = 10.0 * u1;
    s[EMGSS_HILL_S5] = c->tau_egm_newton_m / c->inertia_kg_m2;
    return EMGSS_OK;
}

emgss_status emgss_hill_theta_range(const emgss_hill_cfg *c, double *lo, double *hi)
{
    if (lo == NULL || hi == NULL || emgss_hill_validate(c) != EMGSS_OK) return EMGSS_EINVAL;
    const double cphi = cos(c->phi_rad);
    const double u0 = (c->b0_m - c->lt_m) / (c->l0_m * cphi);
    const double u1 = c->b1_m_per_rad / (c->l0_m * cphi);
    const double ta = (0.5 - u0) / u1, tb = (1.5 - u0) / u1;
    *lo = ta < tb ? ta : tb;
    *hi = ta < tb ? tb : ta;
    return EMGSS_OK;
}

double emgss_hill_eq12(const double s[EMGSS_HILL_NS], double th, double act)
{
    return (s[0] + s[1] * th + s[2] * (th * th)) * act + s[3] * exp(s[4] * th) - s[5] * sin(th);
}

emgss_real emgss_hill_eq12_r(const emgss_real s[EMGSS_HILL_NS], emgss_real th, emgss_real act)
{
    return (s[0] + s[1] * th + s[2] * (th * th)) * act + s[3] * emgss_exp(s[4] * th) - s[5] * emgss_sin(th);
}
