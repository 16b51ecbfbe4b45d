/* SPDX-License-Identifier: MIT */
/* dynamics.c: joint state-space model f (eqs. 12, 14), h (eq. 18) and their regressors. */
#include <math.h>
#include <string.h>
#include "emgss/dynamics.h"
#include "internal/check.h"
#include "internal/math.h"
#include "internal/attr.h"

static int fin(emgss_real v) { return emgss_isfinite(v) ? 1 : 0; }

EMGSS_COLD emgss_status emgss_dyn_init(emgss_dyn_model *m, const emgss_dyn_cfg *cfg)
{
    if (m == NULL || cfg == NULL) return EMGSS_EINVAL;
    if (cfg->n_joints < 1 || cfg->n_joints > EMGSS_DYN_MAX_JOINTS) return EMGSS_EINVAL;
    if (cfg->n_muscles < 1 || cfg->n_muscles > EMGSS_DYN_MAX_MUSCLES) return EMGSS_EINVAL;
    if (cfg->n_pairs < 1 || cfg->n_pairs > EMGSS_DYN_MAX_PAIRS) return EMGSS_EINVAL;
    if (cfg->n_channels > EMGSS_DYN_MAX_CHANNELS) return EMGSS_EINVAL;
    if (cfg->joints == NULL || cfg->pairs == NULL) return EMGSS_EINVAL;
    if (cfg->n_channels > 0 && cfg->channels == NULL) return EMGSS_EINVAL;
    if (cfg->integrator != EMGSS_DYN_EULER_PAPER && cfg->integrator != EMGSS_DYN_SEMI_IMPLICIT)
        return EMGSS_EINVAL;

    /* Structure first (EINVAL), then values (ENUMERIC), so that a cfg with both kinds of
     * fault reports the structural one. */
    uint32_t used = 0; /* bit i: muscle i appears in some pair */
    for (unsigned i = 0; i < cfg->n_pairs; i++) {
        const emgss_dyn_pair *p = &cfg->pairs[i];
        if (p->muscle >= cfg->n_muscles || p->joint >= cfg->n_joints) return EMGSS_EINVAL;
        if (p->coupled > 1) return EMGSS_EINVAL;
        if (p->coupled && (p->other_joint >= cfg->n_joints || p->other_joint == p->joint))
            return EMGSS_EINVAL;
        for (unsigned k = 0; k < i; k++)
            if (cfg->pairs[k].muscle == p->muscle && cfg->pairs[k].joint == p->joint) return EMGSS_EINVAL;
        used |= 1u << p->muscle;
    }
    if (used != (uint32_t)((1u << cfg->n_muscles) - 1u)) return EMGSS_EINVAL;
    unsigned n_meas = 0;
    for (unsigned c = 0; c < cfg->n_channels; c++) {
        const emgss_dyn_channel *ch = &cfg->channels[c];
        if (ch->n_joints < 1 || ch->n_joints > 2) return EMGSS_EINVAL;
        if (ch->joint[0] >= cfg->n_joints) return EMGSS_EINVAL;
        if (ch->n_joints == 2 && (ch->joint[1] >= cfg->n_joints || ch->joint[1] == ch->joint[0]))
            return EMGSS_EINVAL;
        if (ch->n_feat < 1 || ch->n_feat > EMGSS_DYN_MAX_FEAT) return EMGSS_EINVAL;
        n_meas += ch->n_feat;
    }
    for (unsigned j = 0; j < cfg->n_joints; j++) {
        const emgss_real d = cfg->joints[j].damping_per_s;
        if (fin(d) && d < EMGSS_R(0.0)) return EMGSS_EINVAL;
    }

    for (unsigned j = 0; j < cfg->n_joints; j++)
        if (!fin(cfg->joints[j].s5) || !fin(cfg->joints[j].damping_per_s)) return EMGSS_ENUMERIC;
    for (unsigned i = 0; i < cfg->n_pairs; i++) {
        const emgss_dyn_pair *p = &cfg->pairs[i];
        if (!fin(p->s0) || !fin(p->s1) || !fin(p->s2) || !fin(p->s3) || !fin(p->s4)) return EMGSS_ENUMERIC;
        if (p->coupled && (!fin(p->sx1) || !fin(p->sx2) || !fin(p->sx3) || !fin(p->s4x)))
            return EMGSS_ENUMERIC;
    }
    for (unsigned c = 0; c < cfg->n_channels; c++) {
        const emgss_dyn_channel *ch = &cfg->channels[c];
        const unsigned nc = EMGSS_DYN_MEAS_REG_LEN((unsigned)ch->n_joints);
        for (unsigned f = 0; f < ch->n_feat; f++)
            for (unsigned k = 0; k < nc; k++)
                if (!fin(ch->c[f][k])) return EMGSS_ENUMERIC;
    }

    memset(m, 0, sizeof *m);
    m->n_joints = cfg->n_joints;
    m->n_muscles = cfg->n_muscles;
    m->n_pairs = cfg->n_pairs;
    m->n_channels = cfg->n_channels;
    m->n_state = (uint8_t)(3u * cfg->n_joints);
    m->n_meas = (uint8_t)n_meas;
    m->integrator = cfg->integrator;
    m->joints = cfg->joints;
    m->pairs = cfg->pairs;
    m->channels = cfg->n_channels > 0 ? cfg->channels : NULL;
    /* last state each joint's outputs depend on: its own th, or a coupled pair's other th */
    for (unsigned j = 0; j < cfg->n_joints; j++) m->joint_last[j] = (uint8_t)(3u * j + 2u);
    for (unsigned i = 0; i < cfg->n_pairs; i++) {
        const emgss_dyn_pair *p = &cfg->pairs[i];
        if (p->coupled && 3u * p->other_joint + 2u > m->joint_last[p->joint])
            m->joint_last[p->joint] = (uint8_t)(3u * p->other_joint + 2u);
    }
    return EMGSS_OK;
}

size_t emgss_dyn_state_len(const emgss_dyn_model *m) { return m->n_state; }
size_t emgss_dyn_input_len(const emgss_dyn_model *m) { return m->n_muscles; }
size_t emgss_dyn_meas_len(const emgss_dyn_model *m) { return m->n_meas; }

/* A_j for every joint into out[n_joints]; th and thd are read with stride `stride` (1 for
 * plain arrays, 3 for the state vector, whose angles sit at offset 2 and velocities at 1). */
static void accel_all(const emgss_dyn_model *m, const emgss_real *th, const emgss_real *thd,
                      size_t stride, const emgss_real *a, emgss_real *out, unsigned skip)
{
    /* skip: bit j set = joint j is not computed (emgss_dyn_f_part), its out[j] is garbage */
    /* every element (fixed trip count: two stores, not a memset call per sigma point) */
    for (unsigned j = 0; j < EMGSS_DYN_MAX_JOINTS; j++) out[j] = EMGSS_R(0.0);
    /* exp() memo: consecutive pairs with the same exponent argument (the same joint and s4,
     * as calibration makes them) share one exp call. Reusing the value of the identical
     * argument is bit-identical to recomputing it. */
    emgss_real last_ex = EMGSS_R(0.0), last_val = EMGSS_R(0.0);
    int have_last = 0;
    /* Per pair, in cfg order: eq. 12's muscle term. With one joint and one muscle the
     * arithmetic is exactly ((s0 + s1 th + s2 th^2) a + s3 e^{s4 th}) - s5 sin th, in
     * this order, so the paper's model is reproduced bit for bit (0 + x == x). */
    for (unsigned i = 0; i < m->n_pairs; i++) {
        const emgss_dyn_pair *p = &m->pairs[i];
        if ((skip >> p->joint) & 1u) continue;
        const emgss_real t = th[p->joint * stride];
        emgss_real poly = p->s0 + p->s1 * t + p->s2 * (t * t);
        emgss_real ex = p->s4 * t;
        if (p->coupled) {
            const emgss_real to = th[p->other_joint * stride];
            poly = poly + p->sx1 * to + p->sx2 * (to * to) + p->sx3 * (t * to);
            ex = ex + p->s4x * to;
        }
        emgss_real term = poly * a[p->muscle];
        /* s3 == 0 (no passive part) skips the exp: 0 * e^x == 0 for every finite x. */
        if (p->s3 != EMGSS_R(0.0)) {
            if (!have_last || !(ex == last_ex)) {
                last_ex = ex;
                last_val = emgss_exp(ex);
                have_last = 1;
            }
            term = term + p->s3 * last_val;
        }
        out[p->joint] = out[p->joint] + term;
    }
    for (unsigned j = 0; j < m->n_joints; j++) {
        if ((skip >> j) & 1u) continue;
        const emgss_dyn_joint *J = &m->joints[j];
        if (J->s5 != EMGSS_R(0.0)) out[j] = out[j] - J->s5 * emgss_sin(th[j * stride]); /* eq. 11 gravity */
        if (J->damping_per_s != EMGSS_R(0.0)) out[j] = out[j] - J->damping_per_s * thd[j * stride];
    }
}

emgss_status emgss_dyn_accel(const emgss_dyn_model *m, const emgss_real *theta_rad,
                             const emgss_real *theta_dot_rad_s, const emgss_real *act,
                             emgss_real *thdd_rad_s2)
{
    EMGSS_ASSERT(m != NULL && theta_rad != NULL && theta_dot_rad_s != NULL && act != NULL && thdd_rad_s2 != NULL);
    emgss_real out[EMGSS_DYN_MAX_JOINTS];
    accel_all(m, theta_rad, theta_dot_rad_s, 1, act, out, 0);
    for (unsigned j = 0; j < m->n_joints; j++)
        if (!fin(out[j])) return EMGSS_EMODEL;
    for (unsigned j = 0; j < m->n_joints; j++) thdd_rad_s2[j] = out[j];
    return EMGSS_OK;
}

emgss_status emgss_dyn_f(void *user, const emgss_real *x, const emgss_real *u, emgss_real dt_s,
                         emgss_real *x_next)
{
    return emgss_dyn_f_part(user, x, u, dt_s, 0, x_next);
}

emgss_status emgss_dyn_f_part(void *user, const emgss_real *x, const emgss_real *u,
                              emgss_real dt_s, size_t first_state, emgss_real *x_next)
{
    const emgss_dyn_model *m = (const emgss_dyn_model *)user;
    EMGSS_ASSERT(m != NULL && x != NULL && u != NULL && x_next != NULL);
    emgss_real acc[EMGSS_DYN_MAX_JOINTS], xn[EMGSS_DYN_MAX_STATE];
    /* only the joints whose outputs depend on a state >= first_state (joint_last) */
    unsigned skip = 0;
    if (first_state > 0)
        for (unsigned j = 0; j < m->n_joints; j++)
            if (m->joint_last[j] < first_state) skip |= 1u << j;
    accel_all(m, x + 2, x + 1, 3, u, acc, skip);
    emgss_real chk = EMGSS_R(0.0);   /* 0 if every value is finite, NaN otherwise */
    for (unsigned j = 0; j < m->n_joints; j++) {
        if ((skip >> j) & 1u) continue;
        const emgss_real thdd = x[3 * j], thd = x[3 * j + 1], th = x[3 * j + 2];
        xn[3 * j] = acc[j];
        if (m->integrator == EMGSS_DYN_SEMI_IMPLICIT) {
            xn[3 * j + 1] = thd + acc[j] * dt_s;
            xn[3 * j + 2] = th + xn[3 * j + 1] * dt_s;
        } else { /* eq. 14: every right-hand side uses the state at k */
            xn[3 * j + 1] = thd + thdd * dt_s;
            xn[3 * j + 2] = th + thd * dt_s;
        }
        chk += (xn[3 * j] - xn[3 * j]) + (xn[3 * j + 1] - xn[3 * j + 1]) + (xn[3 * j + 2] - xn[3 * j + 2]);
    }
    if (!fin(chk)) return EMGSS_EMODEL;
    for (unsigned j = 0; j < m->n_joints; j++) {
        if ((skip >> j) & 1u) continue;
        x_next[3 * j] = xn[3 * j];
        x_next[3 * j + 1] = xn[3 * j + 1];
        x_next[3 * j + 2] = xn[3 * j + 2];
    }
    return EMGSS_OK;
}

void emgss_dyn_f_last_state(const emgss_dyn_model *m, uint8_t *last)
{
    EMGSS_ASSERT(m != NULL && last != NULL);
    for (unsigned j = 0; j < m->n_joints; j++)
        last[3 * j] = last[3 * j + 1] = last[3 * j + 2] = m->joint_last[j];
}

/* Eq. 18 per channel and feature, in numpy's left-to-right order:
 *     acc + c0 v + c1 q + c2 v^2 + c3 q^2 + c4 v q     (c4 v q = (c4 v) q)
 * v^2 and q^2 are formed once per channel (the same products, so the same bits). */
emgss_status emgss_dyn_h(void *user, const emgss_real *x, emgss_real *z)
{
    return emgss_dyn_h_part(user, x, 0, z);
}

/* A channel's last state: th (3j + 2) of its highest joint. */
static unsigned ch_last_state(const emgss_dyn_channel *ch)
{
    unsigned j = ch->joint[0];
    if (ch->n_joints == 2 && ch->joint[1] > j) j = ch->joint[1];
    return 3u * j + 2u;
}

emgss_status emgss_dyn_h_part(void *user, const emgss_real *x, size_t first_state, emgss_real *z)
{
    const emgss_dyn_model *m = (const emgss_dyn_model *)user;
    EMGSS_ASSERT(m != NULL && x != NULL && (z != NULL || m->n_meas == 0));
    emgss_real zz[EMGSS_DYN_MAX_MEAS];
    /* The full h computes into zz and copies on success (z written only on success); a
     * partial call (the UKF's scratch row) writes z directly. */
    emgss_real *out = first_state == 0 ? zz : z;
    /* per joint, once: thd, th and their squares (the same products for every channel);
     * act: bit j set when joint j's states reach first_state (a channel is computed when
     * one of its joints is active) */
    emgss_real v[EMGSS_DYN_MAX_JOINTS], q[EMGSS_DYN_MAX_JOINTS], vv[EMGSS_DYN_MAX_JOINTS],
        qq[EMGSS_DYN_MAX_JOINTS];
    unsigned act = 0;
    for (unsigned j = 0; j < m->n_joints; j++) {
        v[j] = x[3 * j + 1];
        q[j] = x[3 * j + 2];
        vv[j] = v[j] * v[j];
        qq[j] = q[j] * q[j];
        if (3u * j + 2u >= first_state) act |= 1u << j;
    }
    /* chk: one finiteness test for all values (y - y is 0 for a finite y, NaN otherwise) */
    emgss_real chk = EMGSS_R(0.0);
    unsigned k = 0;
    for (unsigned c = 0; c < m->n_channels; c++) {
        const emgss_dyn_channel *ch = &m->channels[c];
        const unsigned ja = ch->joint[0], nf = ch->n_feat;   /* nf is 1 or 2 */
        const int two = ch->n_joints == 2;
        if (!((act >> ja) & 1u) && !(two && ((act >> ch->joint[1]) & 1u))) {   /* skipped */
            k += nf;
            continue;
        }
        const emgss_real va = v[ja], qa = q[ja], vva = vv[ja], qqa = qq[ja];
        emgss_real y[EMGSS_DYN_MAX_FEAT];
        for (unsigned f = 0; f < EMGSS_DYN_MAX_FEAT; f++) {   /* fixed trip count */
            const emgss_real *cf = ch->c[f];   /* rows f >= nf are computed, never stored */
            y[f] = cf[0] + cf[1] * va + cf[2] * qa + cf[3] * vva + cf[4] * qqa + cf[5] * va * qa;
        }
        if (two) {
            const unsigned jb = ch->joint[1];
            const emgss_real vb = v[jb], qb = q[jb], vvb = vv[jb], qqb = qq[jb];
            for (unsigned f = 0; f < EMGSS_DYN_MAX_FEAT; f++) {
                const emgss_real *cf = ch->c[f];
                const emgss_real t = y[f] + cf[6] * vb + cf[7] * qb + cf[8] * vvb + cf[9] * qqb +
                                     cf[10] * vb * qb;
                y[f] = t + cf[11] * qa * qb;
            }
        }
        out[k] = y[0];
        chk += y[0] - y[0];
        if (nf == 2) {
            out[k + 1] = y[1];
            chk += y[1] - y[1];
        }
        k += nf;
    }
    if (!fin(chk)) return EMGSS_EMODEL;
    if (first_state == 0)
        for (unsigned i = 0; i < k; i++) z[i] = zz[i];
    return EMGSS_OK;
}

void emgss_dyn_meas_last_state(const emgss_dyn_model *m, uint8_t *last)
{
    EMGSS_ASSERT(m != NULL && (last != NULL || m->n_meas == 0));
    unsigned k = 0;
    for (unsigned c = 0; c < m->n_channels; c++)
        for (unsigned f = 0; f < m->channels[c].n_feat; f++) last[k++] = (uint8_t)ch_last_state(&m->channels[c]);
}

emgss_status emgss_dyn_process(const emgss_dyn_model *m, emgss_real *x, const emgss_real *u,
                               size_t n_steps, emgss_real dt_s, emgss_real *x_traj)
{
    EMGSS_ASSERT(m != NULL && x != NULL && (u != NULL || n_steps == 0));
    const size_t ns = m->n_state, nu = m->n_muscles;
    for (size_t k = 0; k < n_steps; k++) {
        /* the cast drops const only for the callback signature; f never writes through user */
        emgss_status st = emgss_dyn_f((void *)(uintptr_t)m, x, u + k * nu, dt_s, x);
        if (st != EMGSS_OK) return st;
        if (x_traj != NULL)
            for (size_t i = 0; i < ns; i++) x_traj[k * ns + i] = x[i];
    }
    return EMGSS_OK;
}
