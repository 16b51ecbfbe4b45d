/* SPDX-License-Identifier: MIT */
/* hill.h: Hill-type muscle model and the joint-acceleration coefficients s0..s5 (Xi 2021, eqs. 2-13). */
#ifndef EMGSS_HILL_H
#define EMGSS_HILL_H

/**
 * @file
 * One muscle crossing one joint (Xi et al. 2021, IEEE Sensors J. 21(6), section II-C-1/2;
 * Zajac 1989 for the Hill model):
 *
 *     f_A(l) = q0 + q1 l + q2 l^2  for 0.5 <= l <= 1.5, else 0       (eq. 6)
 *     f_P(l) = exp(10 l - 15),  f_V(v) = 1                            (eq. 6)
 *     F_mt   = [f_A(l) f_V a + f_P(l)] F0 cos(phi)                    (eq. 5)
 *     l_mt   = b0 + b1 theta                                          (eq. 8)
 *     l_m    = (l_mt - l_t) / cos(phi),  l = l_m / l0                 (eqs. 7, 3)
 *     r      = d l_mt / d theta = b1                                  (eq. 9)
 *     tau    = F_mt r                                                 (eq. 10)
 *     thdd   = (tau - tau_egm sin(theta)) / I_e                       (eq. 11)
 *            = (s0 + s1 theta + s2 theta^2) a + s3 exp(s4 theta) - s5 sin(theta)   (eq. 12)
 *
 * with s0..s5 re-derived from eqs. 2-11 (the printed eq. 13 has errors; derivation and the
 * list of errors in docs/model.md). Eq. 12 is exact only while 0.5 <= l(theta) <= 1.5;
 * emgss_hill_theta_range() gives that interval.
 *
 * Library: emgss_offline (src/offline/hill.c), not the firmware library emgss_core: only the
 * simulator (sim.h) derives s0..s5 from muscle parameters; the estimator runs on calibrated
 * coefficients (dynamics.h).
 *
 * Conventions: SI units (N, m, rad, kg m^2, N m), theta in rad, positive theta and positive
 * torque in the same direction (docs/model.md, "Sign conventions"). The parameter-to-coefficient
 * functions compute in double (offline); emgss_hill_eq12_r() evaluates eq. 12 in emgss_real for
 * the estimator path.
 */

#include "emgss/types.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Which sign eq. 10 uses for the moment arm. */
typedef enum emgss_hill_arm {
    /** The paper's eqs. 9-10 as printed: r = +d l_mt/d theta = b1, tau = F_mt b1 (default). */
    EMGSS_HILL_ARM_PAPER = 0,
    /** Virtual work: r = -d l_mt/d theta = -b1 (a muscle pulls towards its own shortening);
     *  every one of s0..s3 changes sign, s4 and s5 do not. */
    EMGSS_HILL_ARM_VIRTUAL_WORK = 1
} emgss_hill_arm;

/** Physiological parameters of one muscle-joint pair (all SI). */
typedef struct emgss_hill_cfg {
    double f0_newton;        /**< F0^m, maximum isometric force; finite, > 0 */
    double l0_m;             /**< l0^m, optimal fibre length; finite, > 0 */
    double lt_m;             /**< l^t, tendon length; finite, >= 0 */
    double phi_rad;          /**< pennation angle; finite, 0 <= phi < pi/2 (we require cos(phi) >= 1e-6) */
    double b0_m;             /**< l_mt at theta = 0 (eq. 8); finite, > 0 */
    double b1_m_per_rad;     /**< d l_mt / d theta (eq. 8); finite, != 0 */
    double inertia_kg_m2;    /**< I_e, moment of inertia about the joint; finite, > 0 */
    double tau_egm_newton_m; /**< maximum gravity torque (eq. 11); finite, >= 0 */
    double q0, q1, q2;       /**< f_A polynomial (eq. 6); finite; paper: -2.12, 6.09, -3.20 */
    emgss_hill_arm arm;      /**< EMGSS_HILL_ARM_PAPER (default) or _VIRTUAL_WORK */
} emgss_hill_cfg;

/** Fill cfg with q = (-2.12, 6.09, -3.20), arm = PAPER, and an illustrative knee-extensor-sized
 *  parameter set (F0 1000 N, l0 0.1 m, lt 0.2 m, phi 0.1 rad, b0 0.3 m, b1 0.04 m/rad,
 *  I_e 0.5 kg m^2, tau_egm 20 N m; not from the paper, which gives none). cfg != NULL. */
void emgss_hill_cfg_default(emgss_hill_cfg *cfg);

/** Check every field against its documented range.
 *  @return EMGSS_OK; EMGSS_EINVAL (cfg NULL, any field non-finite or out of range, e.g.
 *          f0_newton = 0, phi_rad = 1.6, b1_m_per_rad = 0, arm = 7). Cost O(1). */
emgss_status emgss_hill_validate(const emgss_hill_cfg *cfg);

/** Active force-length f_A(l) (eq. 6): q0 + q1 l + q2 l^2 for 0.5 <= l <= 1.5, else 0.
 *  @param l_norm normalised fibre length l = l_m / l0 (dimensionless). */
double emgss_hill_fa(const emgss_hill_cfg *cfg, double l_norm);
/** Passive force-length f_P(l) = exp(10 l - 15) (eq. 6). */
double emgss_hill_fp(double l_norm);
/** Force-velocity f_V(v) = 1 (eq. 6, the paper's simplification); v is ignored. */
double emgss_hill_fv(double v_norm);
/** Musculotendon force F_mt in N (eq. 5) at normalised length l_norm and activation act
 *  (in [0, 1], not checked). */
double emgss_hill_fmt(const emgss_hill_cfg *cfg, double l_norm, double act);
/** Musculotendon length l_mt = b0 + b1 theta in m (eq. 8). */
double emgss_hill_lmt(const emgss_hill_cfg *cfg, double theta_rad);
/** Normalised fibre length l = (l_mt(theta) - l_t) / (l0 cos(phi)) (eqs. 7, 8, 3). */
double emgss_hill_lnorm(const emgss_hill_cfg *cfg, double theta_rad);
/** Moment arm in m/rad (eq. 9): +b1 (PAPER) or -b1 (VIRTUAL_WORK). */
double emgss_hill_moment_arm(const emgss_hill_cfg *cfg);
/** Joint torque tau = F_mt r in N m (eq. 10). */
double emgss_hill_torque(const emgss_hill_cfg *cfg, double theta_rad, double act);
/** Angular acceleration (tau - tau_egm sin(theta)) / I_e in rad/s^2, computed directly from
 *  eqs. 2-11 (including f_A = 0 outside 0.5 <= l <= 1.5). cfg must be valid. */
double emgss_hill_accel(const emgss_hill_cfg *cfg, double theta_rad, double act);

/** Indices into the s[6] array of eq. 12. Units: s0..s3 rad/s^2 (per unit activation for
 *  s0..s2, s1 per rad, s2 per rad^2), s4 1/rad, s5 rad/s^2. */
enum { EMGSS_HILL_S0 = 0, EMGSS_HILL_S1, EMGSS_HILL_S2, EMGSS_HILL_S3, EMGSS_HILL_S4, EMGSS_HILL_S5,
       EMGSS_HILL_NS };

/** Coefficients s0..s5 of eq. 12 from the physiological parameters (corrected eq. 13):
 *  with c = cos(phi), u0 = (b0 - l_t)/(l0 c), u1 = b1/(l0 c), K = sigma F0 c b1 / I_e
 *  (sigma = +1 PAPER, -1 VIRTUAL_WORK):
 *      s0 = K (q0 + q1 u0 + q2 u0^2),  s1 = K u1 (q1 + 2 q2 u0),  s2 = K q2 u1^2,
 *      s3 = K exp(10 u0 - 15),         s4 = 10 u1,               s5 = tau_egm / I_e.
 *  Computed in double. @param[out] s [EMGSS_HILL_NS], untouched on failure.
 *  @return EMGSS_OK; EMGSS_EINVAL (cfg invalid, see emgss_hill_validate; s NULL). */
emgss_status emgss_hill_coefs(const emgss_hill_cfg *cfg, double s[EMGSS_HILL_NS]);

/** The joint-angle interval on which 0.5 <= l(theta) <= 1.5, i.e. where eq. 12 equals the
 *  piecewise model exactly. @param[out] lo_rad, hi_rad (lo < hi).
 *  @return EMGSS_OK; EMGSS_EINVAL (cfg invalid or an output NULL). */
emgss_status emgss_hill_theta_range(const emgss_hill_cfg *cfg, double *lo_rad, double *hi_rad);

/** Eq. 12 in double: (s0 + s1 theta + s2 theta^2) act + s3 exp(s4 theta) - s5 sin(theta). */
double emgss_hill_eq12(const double s[EMGSS_HILL_NS], double theta_rad, double act);
/** Eq. 12 in emgss_real (float-safe, the estimator's path). Cost: 1 exp, 1 sin, 6 mul. */
emgss_real emgss_hill_eq12_r(const emgss_real s[EMGSS_HILL_NS], emgss_real theta_rad, emgss_real act);

#ifdef __cplusplus
}
#endif
#endif
