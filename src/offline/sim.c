/* SPDX-License-Identifier: MIT */
/* sim.c: synthetic sEMG sessions with ground truth (see sim.h). Double precision, no heap. */
#include "emgss/sim.h"

#include <math.h>
#include <string.h>

#include "emgss/filter.h"
#include "emgss/hill.h"
#include "splitmix.h"

#define PI 3.14159265358979323846
#define T_START_S 0.5   /* rest before the first cycle */
#define G_MPS2 9.81

/* ---- muscles: physiological parameters (illustrative, adult lower limb orders of magnitude;
 * the arm convention is virtual work: a flexor shortens with flexion, b1 < 0, and pulls
 * towards flexion). l = 1 at the middle of the joint's range. ---- */
typedef struct muscle_def {
    const char *name;
    unsigned joint;          /* 0 knee, 1 ankle (index into the session's joints) */
    double f0, l0, lt, phi, b1, theta_mid;
    double emg_factor;       /* channel gain relative to emg_gain_mv */
} muscle_def;

static const muscle_def KNEE_MUSCLES[4] = {
    {"RF", 0, 1200.0, 0.09, 0.35, 0.10, +0.040, 0.75, 0.9},
    {"VM", 0, 1500.0, 0.10, 0.15, 0.09, +0.035, 0.75, 1.2},
    {"BF", 0,  900.0, 0.11, 0.32, 0.20, -0.030, 0.75, 1.0},
    {"ST", 0,  600.0, 0.20, 0.26, 0.09, -0.030, 0.75, 0.7},
};
static const muscle_def ANKLE_MUSCLES[4] = {
    {"TA", 1,  900.0, 0.10, 0.22, 0.09, -0.035, 0.0, 1.1},
    {"GA", 1, 1500.0, 0.06, 0.38, 0.30, +0.045, 0.0, 1.0},
    {"SO", 1, 2500.0, 0.05, 0.25, 0.44, +0.035, 0.0, 0.8},
    {"PL", 1,  800.0, 0.05, 0.33, 0.17, +0.020, 0.0, 0.6},
};
/* GA also flexes the knee (two-joint muscle), modelled as a second, uncoupled pair. */
static const muscle_def GA_KNEE = {"GA", 0, 1500.0, 0.06, 0.38, 0.30, -0.020, 0.75, 1.0};

/* Joint inertia and gravity torque without load, and the load's lever arm. */
static const double JOINT_I0[2] = {0.35, 0.05};     /* kg m^2 */
static const double JOINT_TAU0[2] = {10.0, 2.0};    /* N m */
static const double LOAD_ARM_M[2] = {0.45, 0.03};   /* m: a load tied at the ankle */

static void muscle_hill(const muscle_def *md, double load_kg, emgss_hill_cfg *h)
{
    emgss_hill_cfg_default(h);
    h->f0_newton = md->f0;
    h->l0_m = md->l0;
    h->lt_m = md->lt;
    h->phi_rad = md->phi;
    h->b1_m_per_rad = md->b1;
    /* l(theta_mid) = 1: b0 - lt + b1 theta_mid = l0 cos(phi) */
    h->b0_m = md->lt + md->l0 * cos(md->phi) - md->b1 * md->theta_mid;
    h->inertia_kg_m2 = JOINT_I0[md->joint] + load_kg * LOAD_ARM_M[md->joint] * LOAD_ARM_M[md->joint];
    h->tau_egm_newton_m = JOINT_TAU0[md->joint] + load_kg * G_MPS2 * LOAD_ARM_M[md->joint];
    h->arm = EMGSS_HILL_ARM_VIRTUAL_WORK;
}

/* The session's muscles in channel order and the joint index they act on in the session. */
static unsigned session_muscles(emgss_sim_motion m, const muscle_def **list)
{
    unsigned n = 0;
    if (m == EMGSS_SIM_KNEE || m == EMGSS_SIM_BOTH)
        for (unsigned i = 0; i < 4; i++) list[n++] = &KNEE_MUSCLES[i];
    if (m == EMGSS_SIM_ANKLE || m == EMGSS_SIM_BOTH)
        for (unsigned i = 0; i < 4; i++) list[n++] = &ANKLE_MUSCLES[i];
    return n;
}

static unsigned session_joint(emgss_sim_motion m, unsigned model_joint)
{
    return m == EMGSS_SIM_ANKLE ? 0u : model_joint; /* ankle-only sessions have one joint */
}

void emgss_sim_cfg_default(emgss_sim_cfg *c, emgss_sim_motion motion)
{
    memset(c, 0, sizeof *c);
    c->motion = motion;
    c->duration_s = 10.0;
    c->fs_hz = 2000.0;
    c->frame_s = 0.01;
    c->mocap_fs_hz = 100.0;
    c->load_kg = 0.0;
    c->seed = 1;
    c->cycle_s = 2.5;
    c->knee_lo_deg = 5.0;
    c->knee_hi_deg = 80.0;
    c->ankle_lo_deg = -20.0;
    c->ankle_hi_deg = 15.0;
    c->cocontraction = 0.05;
    c->emg_gain_mv = 1.0;
    c->noise_floor_mv = 0.005;
    c->mains_hz = 50.0;
    c->mains_mv = 0.01;
    c->artefact_mv = 0.05;
    c->mocap_noise_deg = 0.2;
    c->act_g1 = -0.6;
    c->act_g2 = -0.6;
    c->act_delay = 2;
    c->act_shape = -1.5;
}

static int in_range(double v, double lo, double hi) { return isfinite(v) && v >= lo && v <= hi; }

emgss_status emgss_sim_layout_of(const emgss_sim_cfg *c, emgss_sim_layout *lay)
{
    if (!c || !lay) return EMGSS_EINVAL;
    if (c->motion != EMGSS_SIM_KNEE && c->motion != EMGSS_SIM_ANKLE && c->motion != EMGSS_SIM_BOTH)
        return EMGSS_EINVAL;
    if (!in_range(c->duration_s, 1.0, 86400.0) || !in_range(c->fs_hz, 500.0, 4000.0) ||
        !in_range(c->frame_s, 0.001, 0.1) || !in_range(c->mocap_fs_hz, 10.0, c->fs_hz) ||
        !in_range(c->load_kg, 0.0, 20.0) || !in_range(c->cycle_s, 0.5, 60.0) ||
        !in_range(c->cocontraction, 0.0, 0.5) || !in_range(c->emg_gain_mv, 1e-6, 1e3) ||
        !in_range(c->noise_floor_mv, 0.0, 1e3) || !in_range(c->mains_hz, 0.0, c->fs_hz / 2) ||
        !in_range(c->mains_mv, 0.0, 1e3) || !in_range(c->artefact_mv, 0.0, 1e3) ||
        !in_range(c->mocap_noise_deg, 0.0, 90.0) || !in_range(c->act_g1, -0.999, 0.999) ||
        !in_range(c->act_g2, -0.999, 0.999) || c->act_delay > 63 ||
        !in_range(c->act_shape, -3.0, 0.0))
        return EMGSS_EINVAL;
    if (!(c->knee_lo_deg < c->knee_hi_deg) || !in_range(c->knee_lo_deg, 0.0, 120.0) ||
        !in_range(c->knee_hi_deg, 0.0, 120.0) || !(c->ankle_lo_deg < c->ankle_hi_deg) ||
        !in_range(c->ankle_lo_deg, -30.0, 25.0) || !in_range(c->ankle_hi_deg, -30.0, 25.0))
        return EMGSS_EINVAL;
    double fl = c->frame_s * c->fs_hz;
    if (fabs(fl - floor(fl + 0.5)) > 1e-9 || fl < 1.0) return EMGSS_EINVAL;
    memset(lay, 0, sizeof *lay);
    lay->frame_len = (size_t)floor(fl + 0.5);
    lay->n_samples = (size_t)floor(c->duration_s * c->fs_hz + 0.5);
    lay->n_frames = lay->n_samples / lay->frame_len;
    lay->n_mocap = (size_t)floor(c->duration_s * c->mocap_fs_hz + 1e-9);
    const muscle_def *list[EMGSS_SIM_MAX_MUSCLES];
    lay->n_ch = session_muscles(c->motion, list);
    for (unsigned i = 0; i < lay->n_ch; i++) lay->ch_name[i] = list[i]->name;
    if (c->motion == EMGSS_SIM_BOTH) {
        lay->n_joints = 2;
        lay->joint_name[0] = "knee";
        lay->joint_name[1] = "ankle";
    } else {
        lay->n_joints = 1;
        lay->joint_name[0] = c->motion == EMGSS_SIM_KNEE ? "knee" : "ankle";
    }
    return EMGSS_OK;
}

emgss_status emgss_sim_true_model(const emgss_sim_cfg *c, emgss_sim_model *model)
{
    emgss_sim_layout lay;
    emgss_status st = emgss_sim_layout_of(c, &lay);
    if (st != EMGSS_OK || !model) return st != EMGSS_OK ? st : EMGSS_EINVAL;
    memset(model, 0, sizeof *model);
    const muscle_def *list[EMGSS_SIM_MAX_MUSCLES];
    unsigned n = session_muscles(c->motion, list), np = 0;
    for (unsigned i = 0; i <= n; i++) {
        const muscle_def *md;
        if (i < n) md = list[i];
        else if (c->motion == EMGSS_SIM_BOTH) md = &GA_KNEE;
        else break;
        emgss_hill_cfg h;
        double s[EMGSS_HILL_NS];
        muscle_hill(md, c->load_kg, &h);
        if (emgss_hill_coefs(&h, s) != EMGSS_OK) return EMGSS_EINVAL;
        emgss_dyn_pair *p = &model->pairs[np++];
        p->muscle = (uint8_t)(i < n ? i : 5u); /* GA is channel 5 in BOTH sessions */
        p->joint = (uint8_t)session_joint(c->motion, md->joint);
        p->s0 = (emgss_real)s[0];
        p->s1 = (emgss_real)s[1];
        p->s2 = (emgss_real)s[2];
        p->s3 = (emgss_real)s[3];
        p->s4 = (emgss_real)s[4];
        model->joints[p->joint].s5 = (emgss_real)s[5];
    }
    model->cfg.n_joints = (uint8_t)lay.n_joints;
    model->cfg.n_muscles = (uint8_t)n;
    model->cfg.n_pairs = (uint8_t)np;
    model->cfg.n_channels = 0;
    model->cfg.joints = model->joints;
    model->cfg.pairs = model->pairs;
    model->cfg.channels = NULL;
    model->cfg.integrator = EMGSS_DYN_EULER_PAPER;
    return EMGSS_OK;
}

/* ---- PRNG: splitmix64 (splitmix.h); normals by Box-Muller, two uniforms per normal ---- */
static double rng_unif(uint64_t *s) { return ((double)(emgss__splitmix64(s) >> 11) + 0.5) * 0x1.0p-53; }
static double rng_normal(uint64_t *s)
{
    double u1 = rng_unif(s), u2 = rng_unif(s);
    return sqrt(-2.0 * log(u1)) * cos(2.0 * PI * u2);
}
/* A uniform in [0, 1) fixed by (seed, a, b): per-cycle amplitudes, computable at any time. */
static double hash_unif(uint64_t seed, uint64_t a, uint64_t b)
{
    uint64_t s = seed ^ (a * 0xD1B54A32D192ED03ull) ^ (b * 0x8CB92BA72F3D8DD7ull);
    return rng_unif(&s);
}

/* ---- scripted kinematics: cycles of rest, min-jerk flexion, hold, min-jerk extension ---- */
typedef struct kin { double th, thd, thdd, since_onset_s; } kin;

static void joint_range(const emgss_sim_cfg *c, unsigned model_joint, double *lo, double *hi)
{
    const double d2r = PI / 180.0;
    if (model_joint == 0) { *lo = c->knee_lo_deg * d2r; *hi = c->knee_hi_deg * d2r; }
    else { *lo = c->ankle_lo_deg * d2r; *hi = c->ankle_hi_deg * d2r; }
}

static kin kinematics(const emgss_sim_cfg *c, unsigned model_joint, double t)
{
    double lo, hi;
    joint_range(c, model_joint, &lo, &hi);
    const double T = c->cycle_s;
    /* In simultaneous sessions the ankle runs a quarter cycle behind the knee. */
    double t0 = T_START_S + ((c->motion == EMGSS_SIM_BOTH && model_joint == 1) ? 0.25 * T : 0.0);
    kin k = {lo, 0.0, 0.0, 1e9};
    if (t < t0) return k;
    double cyc = floor((t - t0) / T);
    double tau = (t - t0) / T - cyc;
    double top = lo + (hi - lo) * (0.8 + 0.2 * hash_unif(c->seed, (uint64_t)cyc, model_joint));
    double p0, p1, ts, D = 0.3 * T;
    if (tau < 0.1) { k.since_onset_s = (tau + 0.1) * T; return k; }
    if (tau < 0.4) { p0 = lo; p1 = top; ts = 0.1; }
    else if (tau < 0.6) { k.th = top; k.since_onset_s = (tau - 0.1) * T; return k; }
    else if (tau < 0.9) { p0 = top; p1 = lo; ts = 0.6; }
    else { k.since_onset_s = (tau - 0.6) * T; return k; }
    double sg = (tau - ts) / 0.3, dlt = p1 - p0;
    double s = sg * sg * sg * (10.0 + sg * (-15.0 + 6.0 * sg));
    double s1 = sg * sg * (30.0 + sg * (-60.0 + 30.0 * sg));
    double s2 = sg * (60.0 + sg * (-180.0 + 120.0 * sg));
    k.th = p0 + dlt * s;
    k.thd = dlt * s1 / D;
    k.thdd = dlt * s2 / (D * D);
    k.since_onset_s = (tau - ts) * T;
    return k;
}

/* ---- inverse dynamics at frame k: activations a(k) such that eq. 14 gives
 * thdd_{k+1} = A(theta_k, a_k) = the scripted thdd(t_{k+1}) ---- */
static void inverse_dynamics(const emgss_sim *sim, long frame, double *a)
{
    const emgss_sim_cfg *c = &sim->cfg;
    const emgss_sim_model *mdl = &sim->model;
    unsigned n_ch = sim->lay.n_ch, nj = sim->lay.n_joints;
    double tk = (double)frame * c->frame_s, tk1 = tk + c->frame_s;
    for (unsigned m = 0; m < n_ch; m++) a[m] = -1.0; /* undecided */
    /* Solve the ankle before the knee: GA's knee action is then known. */
    for (unsigned pass = 0; pass < nj; pass++) {
        unsigned j = nj - 1 - pass;
        unsigned model_joint = (c->motion == EMGSS_SIM_ANKLE) ? 1u : j;
        kin now = kinematics(c, model_joint, tk), next = kinematics(c, model_joint, tk1);
        double th = now.th;
        double need = next.thdd + (double)mdl->joints[j].s5 * sin(th);
        double gpos = 0.0, gneg = 0.0;
        for (unsigned p = 0; p < mdl->cfg.n_pairs; p++) {
            const emgss_dyn_pair *pr = &mdl->pairs[p];
            if (pr->joint != j) continue;
            double g = (double)pr->s0 + th * ((double)pr->s1 + th * (double)pr->s2);
            need -= (double)pr->s3 * exp((double)pr->s4 * th);
            if (a[pr->muscle] >= 0.0) { need -= g * a[pr->muscle]; continue; }
            need -= g * c->cocontraction;
            if (g > 0.0) gpos += g; else gneg += g;
        }
        double extra_pos = 0.0, extra_neg = 0.0;
        if (need > 0.0 && gpos > 0.0) extra_pos = need / gpos;
        else if (need < 0.0 && gneg < 0.0) extra_neg = need / gneg;
        for (unsigned p = 0; p < mdl->cfg.n_pairs; p++) {
            const emgss_dyn_pair *pr = &mdl->pairs[p];
            if (pr->joint != j || a[pr->muscle] >= 0.0) continue;
            double g = (double)pr->s0 + th * ((double)pr->s1 + th * (double)pr->s2);
            double v = c->cocontraction + (g > 0.0 ? extra_pos : extra_neg);
            a[pr->muscle] = v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v);
        }
    }
    for (unsigned m = 0; m < n_ch; m++) if (a[m] < 0.0) a[m] = c->cocontraction;
}

static double act_inverse_nonlin(double a, double A)
{
    if (fabs(A) < 1e-9) return a;
    return log1p(a * expm1(A)) / A;
}
static double act_nonlin(double u, double A)
{
    if (fabs(A) < 1e-9) return u;
    return expm1(A * u) / expm1(A);
}
static double clip01(double v) { return v < 0.0 ? 0.0 : (v > 1.0 ? 1.0 : v); }

emgss_status emgss_sim_init(emgss_sim *sim, const emgss_sim_cfg *c)
{
    if (!sim) return EMGSS_EINVAL;
    memset(sim, 0, sizeof *sim);
    emgss_status st = emgss_sim_layout_of(c, &sim->lay);
    if (st != EMGSS_OK) return st;
    sim->cfg = *c;
    st = emgss_sim_true_model(c, &sim->model);
    if (st != EMGSS_OK) return st;
    sim->rng = c->seed * 0x2545F4914F6CDD1Dull + 0x9E3779B97F4A7C15ull;
    double f_hi = 450.0 < 0.45 * c->fs_hz ? 450.0 : 0.45 * c->fs_hz;
    uint16_t n_sec = 0;
    if (emgss_butter_design_f64(2, EMGSS_BAND_PASS, 20.0, f_hi, c->fs_hz, sim->noise_sos,
                                EMGSS_ARRAY_LEN(sim->noise_sos), &n_sec) != EMGSS_OK || n_sec != 2)
        return EMGSS_EINVAL;
    /* Unit-variance carrier: divide by the RMS gain of the filter on white noise,
     * sqrt(sum h[n]^2), from its impulse response. */
    double st4[4] = {0, 0, 0, 0}, e2 = 0.0;
    for (int i = 0; i < 16384; i++) {
        double x = i == 0 ? 1.0 : 0.0, y;
        emgss_sosfilt_f64(sim->noise_sos, 2, st4, &x, 1, &y, 1, 1);
        e2 += y * y;
    }
    sim->noise_gain = 1.0 / sqrt(e2);
    const muscle_def *list[EMGSS_SIM_MAX_MUSCLES];
    session_muscles(c->motion, list);
    for (unsigned m = 0; m < sim->lay.n_ch; m++) {
        sim->ch_gain[m] = c->emg_gain_mv * list[m]->emg_factor;
        sim->mains_phase[m] = 2.0 * PI * hash_unif(c->seed, 1000u + m, 7u);
    }
    /* Steady state before frame 0 (the limb rests): inverse and forward recursions start
     * from the rest activation; the inverse recursion's history holds frames d-2, d-1. */
    double a[EMGSS_SIM_MAX_MUSCLES];
    long d = (long)c->act_delay;
    for (int h = 0; h < 2; h++) {
        inverse_dynamics(sim, d - 1 - h, a);
        for (unsigned m = 0; m < sim->lay.n_ch; m++)
            sim->ui_hist[m][h] = act_inverse_nonlin(a[m], c->act_shape);
    }
    inverse_dynamics(sim, -1, a);
    for (unsigned m = 0; m < sim->lay.n_ch; m++) {
        double u = act_inverse_nonlin(a[m], c->act_shape);
        sim->u_hist[m][0] = sim->u_hist[m][1] = u;
        sim->e_prev[m] = u;
        for (unsigned i = 0; i < 64; i++) sim->e_line[m][i] = u;
    }
    return EMGSS_OK;
}

void emgss_sim_generate(emgss_sim *sim, size_t n_frames, const emgss_sim_out *out,
                        size_t *n_mocap, size_t *mocap_index)
{
    const emgss_sim_cfg *c = &sim->cfg;
    const unsigned n_ch = sim->lay.n_ch, nj = sim->lay.n_joints;
    const size_t fl = sim->lay.frame_len;
    const double g1 = c->act_g1, g2 = c->act_g2;
    const double b1 = g1 + g2, b2 = g1 * g2, al = 1.0 + b1 + b2;
    const unsigned d = c->act_delay;
    size_t nm = 0;
    for (size_t f = 0; f < n_frames; f++, sim->frame++) {
        const long k = (long)sim->frame;
        double a_t[EMGSS_SIM_MAX_MUSCLES], e[EMGSS_SIM_MAX_MUSCLES];
        /* excitation of frame k from the target activation of frame k + d */
        inverse_dynamics(sim, k + (long)d, a_t);
        for (unsigned m = 0; m < n_ch; m++) {
            double u = act_inverse_nonlin(a_t[m], c->act_shape);
            double ek = (u + b1 * sim->ui_hist[m][0] + b2 * sim->ui_hist[m][1]) / al;
            sim->ui_hist[m][1] = sim->ui_hist[m][0];
            sim->ui_hist[m][0] = u;
            e[m] = clip01(ek);
            /* forward activation dynamics of the clipped excitation (delay d frames) */
            unsigned slot = (unsigned)(sim->frame % 64u);
            sim->e_line[m][slot] = e[m];
            double e_del = sim->e_line[m][(slot + 64u - d) % 64u];
            double uf = al * e_del - b1 * sim->u_hist[m][0] - b2 * sim->u_hist[m][1];
            sim->u_hist[m][1] = sim->u_hist[m][0];
            sim->u_hist[m][0] = uf;
            if (out->act) out->act[f * n_ch + m] = act_nonlin(uf, c->act_shape);
            if (out->exc) out->exc[f * n_ch + m] = e[m];
        }
        for (size_t i = 0; i < fl; i++) {
            size_t n_abs = sim->frame * fl + i;
            double t = (double)n_abs / c->fs_hz;
            double w = (double)(i + 1) / (double)fl;
            kin kj[EMGSS_SIM_MAX_JOINTS];
            for (unsigned j = 0; j < nj; j++) {
                unsigned mj = (c->motion == EMGSS_SIM_ANKLE) ? 1u : j;
                kj[j] = kinematics(c, mj, t);
                if (out->angle_rad) out->angle_rad[(f * fl + i) * nj + j] = kj[j].th;
            }
            for (unsigned m = 0; m < n_ch; m++) {
                double x = rng_normal(&sim->rng), y;
                emgss_sosfilt_f64(sim->noise_sos, 2, sim->noise_state[m], &x, 1, &y, 1, 1);
                double amp = sim->ch_gain[m] * (sim->e_prev[m] + (e[m] - sim->e_prev[m]) * w);
                double v = amp * y * sim->noise_gain + c->noise_floor_mv * rng_normal(&sim->rng);
                if (c->mains_hz > 0.0) v += c->mains_mv * sin(2.0 * PI * c->mains_hz * t + sim->mains_phase[m]);
                unsigned jm = n_ch > 4 ? (m < 4 ? 0u : 1u) : 0u;
                double ts = kj[jm].since_onset_s;
                if (c->artefact_mv > 0.0 && ts < 0.4)
                    v += c->artefact_mv * exp(-ts / 0.08) * sin(2.0 * PI * 4.0 * ts);
                if (out->emg_mv) out->emg_mv[(f * fl + i) * n_ch + m] = v;
            }
            /* mocap samples whose time is in [t, t + 1/fs) */
            while ((double)sim->mocap_next / c->mocap_fs_hz < t + 0.5 / c->fs_hz) {
                for (unsigned j = 0; j < nj; j++) {
                    double noise = c->mocap_noise_deg * PI / 180.0 * rng_normal(&sim->rng);
                    if (out->mocap_rad) out->mocap_rad[nm * nj + j] = kj[j].th + noise;
                }
                if (mocap_index) mocap_index[nm] = sim->mocap_next;
                nm++;
                sim->mocap_next++;
            }
        }
        for (unsigned m = 0; m < n_ch; m++) sim->e_prev[m] = e[m];
    }
    if (n_mocap) *n_mocap = nm;
}

emgss_status emgss_sim_run(const emgss_sim_cfg *c, const emgss_sim_out *out)
{
    if (!out) return EMGSS_EINVAL;
    emgss_sim sim;
    emgss_status st = emgss_sim_init(&sim, c);
    if (st != EMGSS_OK) return st;
    emgss_sim_out o = *out;
    o.mocap_rad = NULL; /* written below, only up to n_mocap */
    size_t nm = 0;
    double buf[512 * EMGSS_SIM_MAX_JOINTS]; /* >= frame_len + 1 mocap samples (frame_len <= 400) */
    for (size_t f = 0; f < sim.lay.n_frames; f++) {
        emgss_sim_out of = o;
        size_t fl = sim.lay.frame_len, got = 0;
        if (o.emg_mv) of.emg_mv = o.emg_mv + f * fl * sim.lay.n_ch;
        if (o.angle_rad) of.angle_rad = o.angle_rad + f * fl * sim.lay.n_joints;
        if (o.act) of.act = o.act + f * sim.lay.n_ch;
        if (o.exc) of.exc = o.exc + f * sim.lay.n_ch;
        of.mocap_rad = buf;
        emgss_sim_generate(&sim, 1, &of, &got, NULL);
        for (size_t i = 0; i < got && nm < sim.lay.n_mocap; i++, nm++)
            for (unsigned j = 0; j < sim.lay.n_joints; j++)
                if (out->mocap_rad) out->mocap_rad[nm * sim.lay.n_joints + j] = buf[i * sim.lay.n_joints + j];
    }
    return EMGSS_OK;
}
