/* SPDX-License-Identifier: MIT */
/* calib_dyn.c: calibration step 4: activations, the grid search and least squares of the dynamics (calib_internal.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "calib_internal.h"

/* Activations for (A, g, d) from the normalised MAV, through the library's own activation
 * object (the estimator's arithmetic). */
static emgss_status compute_activation(const emgss__calib_td *t, unsigned n_ch, double A, double g, unsigned d,
                                       double *a)
{
    emgss_act act;
    emgss_act_cfg ac;
    emgss_act_cfg_default(&ac);
    ac.n_ch = (uint16_t)n_ch;
    ac.g1 = g;
    ac.g2 = g;
    ac.delay_samples = d;
    ac.shape = A;
    size_t sl = EMGSS_ACT_STATE_LEN(n_ch, d);
    emgss_real *state = emgss__calib_malloc(sl, sizeof *state);
    if (!state) return EMGSS_ENOMEM;
    emgss_status st = emgss_act_init(&act, &ac, state, sl);
    if (st != EMGSS_OK) { free(state); return st; }
    for (size_t k = 0; k < t->nf; k++) {
        emgss_real e[EMGSS__CALIB_NCH], out[EMGSS__CALIB_NCH];
        for (unsigned ch = 0; ch < n_ch; ch++) e[ch] = (emgss_real)t->e[k * n_ch + ch];
        emgss_act_process(&act, e, out, NULL, 1);
        for (unsigned ch = 0; ch < n_ch; ch++) a[k * n_ch + ch] = (double)out[ch];
    }
    free(state);
    return EMGSS_OK;
}

emgss_status emgss__calib_activation(const emgss_est_cfg *base, const emgss__calib_td *t, unsigned n_ch, double A,
                                     double g, unsigned d, double *a)
{
    if (base->input != EMGSS_EST_ACTIVATION) return compute_activation(t, n_ch, A, g, d, a);
    /* ACTIVATION input: the (normalised) rows are the activations; the estimator only clips them */
    for (size_t i = 0; i < t->nf * n_ch; i++) a[i] = t->e[i] < 0 ? 0 : (t->e[i] > 1 ? 1 : t->e[i]);
    return EMGSS_OK;
}

unsigned emgss__calib_make_pairs(const emgss_est_cfg *b, emgss__calib_pairs *pm)
{
    unsigned want = 0;
    pm->n = 0;
    for (unsigned ch = 0; ch < b->n_ch; ch++) {
        const emgss_dyn_channel *dc = &b->channels[ch];
        unsigned nj = dc->n_joints == 2 ? 2u : 1u;
        for (unsigned i = 0; i < nj; i++, want++) {
            if (pm->n >= EMGSS_EST_MAX_PAIRS) continue;   /* the caller refuses (want > n) */
            pm->ch[pm->n] = ch;
            pm->joint[pm->n] = dc->joint[i] < b->n_joints ? dc->joint[i] : 0u;
            pm->n++;
        }
    }
    return want;
}

/* The model whose regressor is fitted: the pairs of pm with exponent s4, every other
 * coefficient zero (emgss_dyn_accel_regressor reads only the layout and s4). */
typedef struct dyn_shape {
    emgss_dyn_model m;
    emgss_dyn_joint joints[EMGSS__CALIB_NJ];
    emgss_dyn_pair pairs[EMGSS_DYN_MAX_PAIRS];
} dyn_shape;

static emgss_status dyn_shape_init(dyn_shape *s, const emgss__calib_pairs *pm, unsigned n_ch, unsigned nj, double s4)
{
    memset(s, 0, sizeof *s);
    for (unsigned i = 0; i < pm->n; i++) {
        s->pairs[i].muscle = (uint8_t)pm->ch[i];
        s->pairs[i].joint = (uint8_t)pm->joint[i];
        s->pairs[i].s4 = (emgss_real)s4;
    }
    emgss_dyn_cfg dc = {(uint8_t)nj, (uint8_t)n_ch, (uint8_t)pm->n, 0, s->joints, s->pairs, NULL, EMGSS_DYN_EULER_PAPER};
    return emgss_dyn_init(&s->m, &dc);
}

/* Acceleration regressor of joint j at frame k (predicting frame k+1): the dynamics' own
 * (emgss_dyn_accel_regressor: per pair on j a, a th, a th^2, exp(s4 th); then -sin(th));
 * then -thd (emgss: damping); with load terms (load_cols): then -L sin(th) and -L thd, L the
 * trial's load. The activation a of channel c is taken times 1 + gam[c] L (gam NULL: times 1). */
static size_t dyn_row(const dyn_shape *s, unsigned j, const emgss__calib_td *t, size_t k, unsigned n_ch,
                      unsigned nj, int damping, const double *gam, int load_cols, double *row)
{
    size_t p = 0;
    double a[EMGSS__CALIB_NCH];
    const double th = t->th[k * nj + j];
    for (unsigned ch = 0; ch < n_ch; ch++) {
        a[ch] = t->a[k * n_ch + ch];
        if (gam) a[ch] *= 1.0 + gam[ch] * t->load;
    }
    (void)emgss_dyn_accel_regressor(&s->m, j, t->th + k * nj, a, row, EMGSS_LSQ_MAX_P, &p);
    if (damping) row[p++] = -t->thd[k * nj + j];
    if (load_cols) {
        row[p++] = -t->load * sin(th);
        if (damping) row[p++] = -t->load * t->thd[k * nj + j];
    }
    return p;
}

emgss_status emgss__calib_fit_dynamics(const emgss__calib_pairs *pm, const emgss__calib_td *td, size_t n_trials,
                                       unsigned n_ch, unsigned nj, double s4, int damping, const double *gam,
                                       int load_cols, int only, emgss_lsq *acc, emgss__calib_dyn_fit *out)
{
    double row[EMGSS_LSQ_MAX_P];
    dyn_shape s;
    emgss_status st = dyn_shape_init(&s, pm, n_ch, nj, s4);
    if (st != EMGSS_OK) return st;
    out->score = 0.0;
    out->n = 0;
    for (unsigned j = 0; j < nj; j++) {
        if (only >= 0 && j != (unsigned)only) continue;   /* one joint's fit only */
        size_t p = 0;
        for (unsigned i = 0; i < pm->n; i++) if (pm->joint[i] == j) p += 4;
        p += (1u + (damping ? 1u : 0u)) * (load_cols ? 2u : 1u);
        if (p > EMGSS_LSQ_MAX_P) return EMGSS_ESIZE;
        emgss__lsq_clear(&acc[j], p);
        double sy = 0.0, syy = 0.0;
        size_t n = 0;
        for (size_t t = 0; t < n_trials; t++)
            for (size_t k = 0; k + 1 < td[t].nf; k++) {
                if (!td[t].use[k] || !td[t].use[k + 1]) continue;
                dyn_row(&s, j, &td[t], k, n_ch, nj, damping, gam, load_cols, row);
                double y = td[t].thdd[(k + 1) * nj + j];
                emgss__lsq_add(&acc[j], row, &y, 1.0);
                sy += y;
                syy += y * y;
                n++;
            }
        if (n < p + 10) return EMGSS_ENUMERIC;
        st = emgss__lsq_solve(&acc[j], 1e-6, out->w[j], &out->rss[j]);
        if (st != EMGSS_OK) return st;
        out->p[j] = p;
        out->tss[j] = syy - sy * sy / (double)n;
        out->score += out->rss[j] / (out->tss[j] > 0 ? out->tss[j] : 1.0);
        out->n = n;
    }
    return EMGSS_OK;
}

static int damping_of(const emgss__calib_ctx *c) { return c->opt.model == EMGSS_CALIB_EMGSS; }
/* load terms (EMGSS model, >= 2 loads): -L sin(th), -L thd with the grid; then per joint the
 * activation gain per kg by a 1-D search at the chosen grid point */
static int load_terms_of(const emgss__calib_ctx *c)
{
    return damping_of(c) && c->opt.load_dyn && c->n_loads >= 2 && c->max_load > 0.0;
}

/* Every trial's activations td[t].a at (A, g, d). */
static emgss_status activations(emgss__calib_ctx *c, double A, double g, unsigned d)
{
    for (size_t t = 0; t < c->n_trials; t++) {
        emgss_status st = emgss__calib_activation(c->base, &c->td[t], c->n_ch, A, g, d, c->td[t].a);
        if (st != EMGSS_OK)
            return emgss__calib_fail(c, st, st == EMGSS_ENOMEM ? "grid search: out of memory (activation state)"
                                                               : "grid search: the activation object refused a grid point",
                                     (long)t);
    }
    return EMGSS_OK;
}

emgss_status emgss__calib_grid_search(emgss__calib_ctx *c, emgss_lsq *acc, emgss__calib_dyn_fit *best,
                                      emgss__calib_dyn_fit *cur, double *bA, double *bg, unsigned *bd, double *bs4)
{
    static const double A_grid[] = {-3.0, -2.0, -1.0, -0.3, 0.0};
    static const double g_grid[] = {-0.3, -0.6, -0.8, -0.9};
    static const unsigned d_grid[] = {0, 2, 4};
    static const double s4_grid[] = {-3.0, 0.0, 3.0};
    const int damping = damping_of(c), load_terms = load_terms_of(c);
    best->score = (double)INFINITY;
    *bA = *bg = *bs4 = 0.0;
    *bd = 0;
    for (size_t ia = 0; ia < sizeof A_grid / sizeof *A_grid; ia++)
        for (size_t ig = 0; ig < sizeof g_grid / sizeof *g_grid; ig++)
            for (size_t id = 0; id < sizeof d_grid / sizeof *d_grid; id++) {
                emgss_status st = activations(c, A_grid[ia], g_grid[ig], d_grid[id]);
                if (st != EMGSS_OK) return st;
                for (size_t is = 0; is < sizeof s4_grid / sizeof *s4_grid; is++) {
                    /* a point whose fit is singular is skipped; out of memory ends the search */
                    st = emgss__calib_fit_dynamics(&c->pm, c->td, c->n_trials, c->n_ch, c->nj, s4_grid[is], damping,
                                                   NULL, load_terms, -1, acc, cur);
                    if (st == EMGSS_ENOMEM) return emgss__calib_fail(c, st, "grid search: out of memory (solver)", -1);
                    if (st != EMGSS_OK) continue;
                    if (cur->score < best->score) {
                        *best = *cur;
                        *bA = A_grid[ia]; *bg = g_grid[ig]; *bd = d_grid[id]; *bs4 = s4_grid[is];
                    }
                }
            }
    if (!isfinite(best->score))
        return emgss__calib_fail(c, EMGSS_ENUMERIC, "grid search: no grid point gave a solvable dynamics fit", -1);
    /* activations at the chosen point, for the gain search and the rest of the fit */
    return activations(c, *bA, *bg, *bd);
}

/* Joint j's least residual over gam[ch] = g0 + step r / max_load, r = -nr..nr, for the
 * channels ch of joint j (all = 1: every such channel shares the candidate; else channel
 * `one` alone, and candidates whose gain 1 + gam max_load < 0.2 are skipped). */
static double gain_line(emgss__calib_ctx *c, emgss_lsq *acc, double s4, emgss__calib_dyn_fit *cur, double *gam,
                        unsigned j, int all, unsigned one, double g0, int nr, emgss_status *st)
{
    double bgam = all ? 0.0 : g0, bsc = (double)INFINITY;
    for (int r = -nr; r <= nr; r++) {
        double gcand = g0 + 0.05 * r / c->max_load;
        if (all) {
            for (unsigned ch = 0; ch < c->n_ch; ch++) if (c->base->channels[ch].joint[0] == j) gam[ch] = gcand;
        } else {
            gam[one] = gcand;
            if (1.0 + gam[one] * c->max_load < 0.2) continue;   /* keep the gain well above 0 */
        }
        emgss_status sf = emgss__calib_fit_dynamics(&c->pm, c->td, c->n_trials, c->n_ch, c->nj, s4, 1, gam, 1, (int)j,
                                                    acc, cur);
        if (sf == EMGSS_ENOMEM) *st = sf;   /* a singular candidate is skipped */
        if (sf != EMGSS_OK) continue;
        double sc = cur->rss[j] / (cur->tss[j] > 0 ? cur->tss[j] : 1.0);
        if (sc < bsc) { bsc = sc; bgam = gcand; }
    }
    return bgam;
}

emgss_status emgss__calib_load_gains(emgss__calib_ctx *c, emgss_lsq *acc, double s4, emgss__calib_dyn_fit *cur,
                                     double *gam)
{
    for (unsigned j = 0; j < c->nj; j++) {
        /* gain 1 + gam L of the activations of the channels on joint j (their first joint):
         * gam max_load over -0.6 .. 0.6 in steps of 0.05, the least residual of joint j */
        emgss_status st = EMGSS_OK;
        double bgam = gain_line(c, acc, s4, cur, gam, j, 1, 0, 0.0, 12, &st);
        for (unsigned ch = 0; ch < c->n_ch; ch++) if (c->base->channels[ch].joint[0] == j) gam[ch] = bgam;
        c->rep->act_gain_per_kg[j] = bgam;
        /* then each of those channels in turn, around the joint's gain: +-0.2 / max_load in
         * steps of 0.05 / max_load (a muscle's IRL scale moves with the load in its own way),
         * the least residual of joint j */
        for (unsigned ch = 0; ch < c->n_ch; ch++) {
            if (c->base->channels[ch].joint[0] != j) continue;
            gam[ch] = gain_line(c, acc, s4, cur, gam, j, 0, ch, gam[ch], 4, &st);
        }
        if (st != EMGSS_OK) return emgss__calib_fail(c, st, "load gains: out of memory (solver)", (long)j);
    }
    return EMGSS_OK;
}

/* The chosen fit into out's pairs and joints, and its figures into the report. */
static void store_dynamics(emgss__calib_ctx *c, const emgss__calib_dyn_fit *best, double s4, int damping,
                           int load_terms, emgss_est_cfg *out)
{
    const emgss__calib_pairs *pm = &c->pm;
    out->n_pairs = (uint8_t)pm->n;
    for (unsigned j = 0; j < c->nj; j++) {
        size_t k = 0;
        for (unsigned i = 0; i < pm->n; i++) {
            if (pm->joint[i] != j) continue;
            emgss_dyn_pair *p = &out->pairs[i];
            memset(p, 0, sizeof *p);
            p->muscle = (uint8_t)pm->ch[i];
            p->joint = (uint8_t)j;
            p->s0 = (emgss_real)best->w[j][k];
            p->s1 = (emgss_real)best->w[j][k + 1];
            p->s2 = (emgss_real)best->w[j][k + 2];
            p->s3 = (emgss_real)best->w[j][k + 3];
            p->s4 = (emgss_real)s4;
            k += 4;
        }
        out->joints[j].s5 = (emgss_real)best->w[j][k];
        double dmp = damping ? best->w[j][k + 1] : 0.0;
        out->joints[j].damping_per_s = (emgss_real)(dmp > 0.0 ? dmp : 0.0);
        out->s5_per_kg[j] = (emgss_real)(load_terms ? best->w[j][k + 2] : 0.0);
        out->damping_per_kg[j] = (emgss_real)(load_terms ? best->w[j][k + 3] : 0.0);
        double n = (double)best->n;
        c->rep->dyn_rmse_rad_s2[j] = sqrt(best->rss[j] / n);
        c->rep->dyn_r2[j] = best->tss[j] > 0 ? 1.0 - best->rss[j] / best->tss[j] : 0.0;
    }
}

/* Grid search, load gains and the final fit with best/cur and the accumulators given. */
static emgss_status dynamics_with(emgss__calib_ctx *c, emgss_est_cfg *out, emgss_lsq *acc,
                                  emgss__calib_dyn_fit *best, emgss__calib_dyn_fit *cur)
{
    double A, g, s4, gam[EMGSS__CALIB_NCH] = {0};
    unsigned d;
    const int damping = damping_of(c), load_terms = load_terms_of(c);
    emgss_status st = emgss__calib_grid_search(c, acc, best, cur, &A, &g, &d, &s4);
    if (st != EMGSS_OK) return st;
    if (load_terms) {
        st = emgss__calib_load_gains(c, acc, s4, cur, gam);
        if (st != EMGSS_OK) return st;
        st = emgss__calib_fit_dynamics(&c->pm, c->td, c->n_trials, c->n_ch, c->nj, s4, damping, gam, 1, -1, acc, best);
        if (st == EMGSS_ENOMEM) return emgss__calib_fail(c, st, "dynamics: out of memory (solver)", -1);
        if (st != EMGSS_OK)
            return emgss__calib_fail(c, EMGSS_ENUMERIC, "dynamics: the final fit with the load gains is singular", -1);
    }
    for (unsigned ch = 0; ch < c->n_ch; ch++) out->act_gain_per_kg[ch] = (emgss_real)gam[ch];
    out->act_shape = A;
    out->act_g1 = out->act_g2 = g;
    out->act_delay_frames = (uint16_t)d;
    c->rep->act_shape = A; c->rep->act_g = g; c->rep->act_delay_frames = d; c->rep->s4 = s4;
    store_dynamics(c, best, s4, damping, load_terms, out);
    return EMGSS_OK;
}

emgss_status emgss__calib_dynamics(emgss__calib_ctx *c, emgss_est_cfg *out)
{
    emgss_lsq acc[EMGSS__CALIB_NJ];
    const unsigned want = emgss__calib_make_pairs(c->base, &c->pm);
    if (want > c->pm.n)
        return emgss__calib_fail(c, EMGSS_EINVAL, "dynamics: the model has more muscle-joint pairs than this build's EMGSS_MAX_PAIRS", (long)want);
    for (unsigned j = 0; j < c->nj; j++) {
        if (emgss__lsq_init(&acc[j], EMGSS_LSQ_MAX_P, 1) != EMGSS_OK) {
            for (unsigned i = 0; i < j; i++) emgss__lsq_free(&acc[i]);
            return emgss__calib_fail(c, EMGSS_ENOMEM, "dynamics: out of memory (normal equations)", (long)j);
        }
    }
    emgss__calib_dyn_fit *best = emgss__calib_malloc(1, sizeof *best), *cur = emgss__calib_malloc(1, sizeof *cur);
    emgss_status st = best && cur ? dynamics_with(c, out, acc, best, cur)
                                  : emgss__calib_fail(c, EMGSS_ENOMEM, "dynamics: out of memory (fits)", -1);
    free(best);
    free(cur);
    for (unsigned j = 0; j < c->nj; j++) emgss__lsq_free(&acc[j]);
    return st;
}
