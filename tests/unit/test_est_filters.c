/* SPDX-License-Identifier: MIT */
/* test_est_filters.c: filters designed ahead of init (emgss_est_cfg_design_filters, what
 * `emgss export-c` writes): init uses them with the same results as designing itself, and
 * refuses coefficients that are not the cfg's design or a wrong section count. */
#include <math.h>
#include <string.h>

#include "emgss/estimator.h"
#include "rng.h"
#include "xt.h"
XT_MAIN_DEFS

#define NCH 4u
#define NS 4000u

static emgss_real buf_a[20000], buf_b[20000];
static emgss_real raw[NS * NCH];
static emgss_est_out out_a[NS], out_b[NS];

static size_t run(const emgss_est_cfg *c, emgss_real *buf, emgss_est_out *o)
{
    static emgss_est est;
    size_t len = emgss_est_buf_len(c);
    XT_REQUIRE(len <= 20000u);
    XT_REQUIRE(emgss_est_init(&est, c, buf, len) == EMGSS_OK);
    return emgss_est_process(&est, raw, NS, o, NS);
}

static void test_designed_same_results(void)
{
    emgss_est_cfg c, d;
    emgss_est_cfg_default(&c, NCH, 1, 2000.0);
    c.notch_hz = 50.0;
    xt_rng r = {7u};
    for (size_t i = 0; i < NS * NCH; i++) raw[i] = (emgss_real)(0.1 * xt_rng_normal(&r));
    d = c;
    XT_EQ_INT(emgss_est_cfg_design_filters(&d), EMGSS_OK);
    XT_EQ_INT(d.bp_n_sec, 4);        /* order 4 band-pass: 4 sections */
    XT_EQ_INT(d.notch_designed, 1);
    XT_CHECK(d.bp_sos[3] == EMGSS_R(1.0) && d.notch_sos[3] == EMGSS_R(1.0));
    size_t na = run(&c, buf_a, out_a), nb = run(&d, buf_b, out_b);
    XT_EQ_INT(na, nb);
    XT_CHECK(na > 10);
    int same = 1;
    for (size_t k = 0; k < na; k++)
        same &= memcmp(out_a[k].angle_rad, out_b[k].angle_rad, sizeof out_a[k].angle_rad) == 0 &&
                memcmp(out_a[k].angle_var, out_b[k].angle_var, sizeof out_a[k].angle_var) == 0;
    XT_CHECK_MSG(same, "designed-ahead filters give other angles than designing at init");
}

static void test_refused(void)
{
    emgss_est_cfg c, other;
    emgss_est_cfg_default(&c, NCH, 1, 2000.0);
    other = c;
    other.bp_lo_hz = 30.0;   /* another band's design in this cfg: a wrong number */
    XT_EQ_INT(emgss_est_cfg_design_filters(&other), EMGSS_OK);
    emgss_est_cfg w = c;
    w.bp_n_sec = other.bp_n_sec;
    memcpy(w.bp_sos, other.bp_sos, sizeof w.bp_sos);
    static emgss_est est;
    XT_EQ_INT(emgss_est_init(&est, &w, buf_a, emgss_est_buf_len(&w)), EMGSS_EINVAL);
    /* the section count must be the order's */
    w = c;
    XT_EQ_INT(emgss_est_cfg_design_filters(&w), EMGSS_OK);
    w.bp_n_sec = 3;
    emgss_est_cfg_error e;
    XT_EQ_INT(emgss_est_cfg_check(&w, &e), EMGSS_EINVAL);
    XT_CHECK(e.field && strcmp(e.field, "bp_n_sec") == 0);
    /* a designed notch needs a notch */
    w = c;
    w.notch_designed = 1;
    XT_EQ_INT(emgss_est_cfg_check(&w, &e), EMGSS_EINVAL);
    XT_CHECK(e.field && strcmp(e.field, "notch_designed") == 0);
    /* a designed section that is unstable is refused by the filter's init */
    w = c;
    XT_EQ_INT(emgss_est_cfg_design_filters(&w), EMGSS_OK);
    w.bp_sos[5] = EMGSS_R(1.5);
    XT_CHECK(emgss_est_init(&est, &w, buf_a, emgss_est_buf_len(&w)) != EMGSS_OK);
}

int main(void)
{
    test_designed_same_results();
    test_refused();
    return XT_DONE();
}
