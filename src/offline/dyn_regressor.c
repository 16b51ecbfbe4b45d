/* SPDX-License-Identifier: MIT */
/* offline/dyn_regressor.c: the joint model's regressors in double, for calibration (dynamics.h; emgss_offline). */
#include <math.h>
#include "emgss/dynamics.h"

size_t emgss_dyn_accel_reg_len(const emgss_dyn_model *m, size_t joint)
{
    if (joint >= m->n_joints) return 0;
    size_t n = 1;
    for (unsigned i = 0; i < m->n_pairs; i++)
        if (m->pairs[i].joint == joint) n += m->pairs[i].coupled ? 7u : 4u;
    return n;
}

emgss_status emgss_dyn_accel_regressor(const emgss_dyn_model *m, size_t joint,
                                       const double *theta_rad, const double *act,
                                       double *row, size_t row_len, size_t *n_cols)
{
    if (m == NULL || theta_rad == NULL || act == NULL || joint >= m->n_joints) return EMGSS_EINVAL;
    const size_t need = emgss_dyn_accel_reg_len(m, joint);
    if (row == NULL || row_len < need) return EMGSS_ESIZE;
    size_t k = 0;
    const double t = theta_rad[joint];
    for (unsigned i = 0; i < m->n_pairs; i++) {
        const emgss_dyn_pair *p = &m->pairs[i];
        if (p->joint != joint) continue;
        const double a = act[p->muscle];
        /* products left to right from a (a th, then times th): the calibration's own order, so
         * its least squares see the same bits whichever code forms the row */
        row[k++] = a;
        row[k++] = a * t;
        row[k++] = a * t * t;
        if (p->coupled) {
            const double to = theta_rad[p->other_joint];
            row[k++] = exp((double)p->s4 * t + (double)p->s4x * to);
            row[k++] = a * to;
            row[k++] = a * to * to;
            row[k++] = a * t * to;
        } else {
            row[k++] = exp((double)p->s4 * t);
        }
    }
    row[k++] = -sin(t);
    if (n_cols != NULL) *n_cols = k;
    return EMGSS_OK;
}

void emgss_dyn_meas_regressor(double thd, double th, double row[6])
{
    row[0] = 1.0;
    row[1] = thd;
    row[2] = th;
    row[3] = thd * thd;
    row[4] = th * th;
    row[5] = thd * th;
}

void emgss_dyn_meas_regressor2(double thd_a, double th_a, double thd_b, double th_b, double row[12])
{
    emgss_dyn_meas_regressor(thd_a, th_a, row);
    row[6] = thd_b;
    row[7] = th_b;
    row[8] = thd_b * thd_b;
    row[9] = th_b * th_b;
    row[10] = thd_b * th_b;
    row[11] = th_a * th_b;
}
