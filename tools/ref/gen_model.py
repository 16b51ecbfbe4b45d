#!/usr/bin/python3
"""gen_model.py -- extra reference cases for the model modules (hill, dynamics, irl).

Uses numpy 1.24.2 and sympy 1.11.1 (Debian 12 python3-numpy, python3-sympy; run with
/usr/bin/python3). Writes refgen-1 files (see tests/golden/ref/README.md):

    /usr/bin/python3 tools/ref/gen_model.py --out tests/golden/ref [--seed N]

  extra_model_hill_coefs.txt  s0..s5 of eq. 12 derived by sympy from eqs. 2-11 (symbolic
                              expansion of f_A(l(theta)) and f_P(l(theta)), independent of
                              the hand derivation in docs/model.md), plus thdd at one angle
                              inside the band from eqs. 2-11 in 40-digit arithmetic.
  extra_model_dyn_<integ>.txt a 3-joint, 5-muscle model (coupled pairs, damping, two-joint
                              channel) stepped 300 times by a float64 numpy twin of
                              dynamics.h (integ = paper | semi).
  extra_model_irl_fit_<k>.txt (load, peak) data sets and numpy.polyfit of degree
                              min(2, distinct loads - 1).
"""
import argparse
import os

import numpy as np
import sympy as sp

FORMAT = 'refgen-1'
LIB = 'numpy %s, sympy %s, python3' % (np.__version__, sp.__version__)


def write(out, name, hdr, data, fmt=repr):
    data = np.atleast_2d(np.asarray(data, dtype=float))
    lines = ['# format: %s' % FORMAT, '# file: %s' % name, '# set: extra',
             '# case: %s' % name[:-4]]
    for k, v in hdr:
        lines.append('# %s: %s' % (k, v))
    lines.append('# library: %s' % LIB)
    lines.append('# rows: %d' % data.shape[0])
    lines.append('# cols: %d' % data.shape[1])
    for row in data:
        lines.append(' '.join(fmt(float(v)) for v in row))
    with open(os.path.join(out, name), 'w') as f:
        f.write('\n'.join(lines) + '\n')


# ---------------------------------------------------------------- hill (sympy) --
def hill_case(rng):
    F0 = rng.uniform(50, 6000); l0 = rng.uniform(0.02, 0.35); lt = rng.uniform(0.0, 0.45)
    phi = rng.uniform(0.0, 0.6); b1 = rng.uniform(0.004, 0.08) * rng.choice([-1.0, 1.0])
    th0 = rng.uniform(-1.5, 2.0); ltar = rng.uniform(0.6, 1.4)
    b0 = lt + ltar * l0 * np.cos(phi) - b1 * th0
    if b0 <= 0:
        b0 = 0.01 + 0.1 * rng.uniform()
    I = rng.uniform(0.02, 3.0); tg = rng.uniform(0.0, 60.0)
    q = [-2.12 + 0.3 * rng.standard_normal(), 6.09 + 0.3 * rng.standard_normal(),
         -3.20 + 0.3 * rng.standard_normal()]
    arm = int(rng.integers(0, 2))
    return [F0, l0, lt, phi, b0, b1, I, tg, q[0], q[1], q[2], arm]


def hill_sympy(p):
    F0, l0, lt, phi, b0, b1, I, tg, q0, q1, q2, arm = [sp.Float(repr(v), 40) if i != 11 else v
                                                       for i, v in enumerate(p)]
    th, a = sp.symbols('theta a')
    sigma = -1 if arm == 1 else 1
    lmt = b0 + b1 * th                              # eq. 8
    lm = (lmt - lt) / sp.cos(phi)                   # eq. 7
    l = lm / l0                                     # eq. 3
    fa = q0 + q1 * l + q2 * l ** 2                  # eq. 6 (inside the band)
    fp = sp.exp(10 * l - 15)
    r = sigma * sp.diff(lmt, th)                    # eq. 9
    Fmt = (fa * 1 * a + fp) * F0 * sp.cos(phi)      # eq. 5
    acc = (Fmt * r - tg * sp.sin(th)) / I           # eqs. 10, 11
    act = sp.Poly(sp.expand(sp.diff(acc, a)), th)   # (s0 + s1 th + s2 th^2)
    c = act.all_coeffs()[::-1] + [0, 0, 0]
    pas = sp.expand(acc.subs(a, 0) + tg * sp.sin(th) / I)
    s3 = pas.subs(th, 0)
    s4 = sp.simplify(sp.diff(pas, th) / pas)
    s5 = tg / I
    s = [sp.N(c[0], 30), sp.N(c[1], 30), sp.N(c[2], 30), sp.N(s3, 30), sp.N(s4, 30), sp.N(s5, 30)]
    # an angle in the middle of the band 0.5 <= l <= 1.5, and thdd there at a = 0.37
    u0 = (b0 - lt) / (l0 * sp.cos(phi)); u1 = b1 / (l0 * sp.cos(phi))
    tmid = (1.0 - u0) / u1
    tmid = sp.Float(repr(float(tmid)), 40)          # the exact double the C test uses
    val = sp.N(acc.subs({th: tmid, a: sp.Float('0.37', 40)}), 30)
    return [float(v) for v in s] + [float(tmid), 0.37, float(val)]


# ------------------------------------------------------------- dynamics twin --
PAIRS = [  # muscle joint s0 s1 s2 s3 s4 coupled other sx1 sx2 sx3 s4x
    [0, 0, 5.26, -8.57, -5.37, 0.02, -0.13, 0, 0, 0, 0, 0, 0],
    [1, 0, -4.1, 6.9, 4.2, -0.03, 0.11, 0, 0, 0, 0, 0, 0],
    [2, 1, 1.88, -1.97, -0.56, 0.08, -0.68, 0, 0, 0, 0, 0, 0],
    [3, 1, -2.5, 1.1, 0.4, -0.05, 0.5, 1, 0, 0.3, -0.1, 0.05, 0.07],
    [3, 0, 1.2, -0.8, -0.3, 0.01, -0.2, 1, 1, -0.2, 0.04, 0.02, -0.03],
    [4, 2, 3.0, -2.0, -1.0, 0.04, -0.3, 1, 1, 0.1, 0.0, -0.05, 0.02],
]
JOINTS = [[0.58, 0.3], [0.24, 0.0], [0.4, 1.1]]  # s5 damping
CHANNELS = [  # n_joints j0 j1 n_feat c[0][0..11] c[1][0..11]
    [1, 0, 0, 2] + [-2.67, -0.07, 4.43, -0.24, -1.59, 0.02] + [0] * 6 + [-6.43, 0.22, 8.35, 0.03, -2.54, -0.04] + [0] * 6,
    [2, 1, 0, 2] + [-2.1, -0.05, 3.9, -0.2, -1.3, 0.03, 0.1, 0.3, -0.02, 0.05, 0.01, 0.2] +
                   [-5.8, 0.18, 7.6, 0.04, -2.2, -0.05, 0.0, -0.1, 0.03, 0.0, -0.02, 0.15],
    [2, 2, 1, 1] + [0.5, 0.1, -0.3, 0.02, 0.4, -0.01, 0.2, 0.1, 0.0, -0.3, 0.05, -0.07] + [0] * 12,
]


def dyn_accel(x, u):
    nj = len(JOINTS)
    th = [x[3 * j + 2] for j in range(nj)]
    thd = [x[3 * j + 1] for j in range(nj)]
    out = [0.0] * nj
    for p in PAIRS:
        m, j = p[0], p[1]
        t = th[j]
        poly = p[2] + p[3] * t + p[4] * (t * t)
        ex = p[6] * t
        if p[7]:
            to = th[p[8]]
            poly = poly + p[9] * to + p[10] * (to * to) + p[11] * (t * to)
            ex = ex + p[12] * to
        out[j] += poly * u[m] + p[5] * np.exp(ex)
    for j in range(nj):
        out[j] = out[j] - JOINTS[j][0] * np.sin(th[j]) - JOINTS[j][1] * thd[j]
    return out


def dyn_f(x, u, T, semi):
    A = dyn_accel(x, u)
    xn = list(x)
    for j in range(len(JOINTS)):
        thdd, thd, th = x[3 * j], x[3 * j + 1], x[3 * j + 2]
        xn[3 * j] = A[j]
        if semi:
            xn[3 * j + 1] = thd + A[j] * T
            xn[3 * j + 2] = th + xn[3 * j + 1] * T
        else:
            xn[3 * j + 1] = thd + thdd * T
            xn[3 * j + 2] = th + thd * T
    return xn


def dyn_h(x):
    z = []
    for c in CHANNELS:
        nj, ja, jb, nf = c[:4]
        for f in range(nf):
            k = c[4 + 12 * f: 16 + 12 * f]
            v, q = x[3 * ja + 1], x[3 * ja + 2]
            y = k[0] + k[1] * v + k[2] * q + k[3] * v * v + k[4] * q * q + k[5] * v * q
            if nj == 2:
                vb, qb = x[3 * jb + 1], x[3 * jb + 2]
                y += k[6] * vb + k[7] * qb + k[8] * vb * vb + k[9] * qb * qb + k[10] * vb * qb + k[11] * q * qb
            z.append(y)
    return z


def flat(rows):
    return ' '.join(repr(float(v)) for r in rows for v in r)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--out', required=True)
    ap.add_argument('--seed', type=int, default=3003)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)

    # hill
    rows = []
    for _ in range(40):
        p = hill_case(rng)
        rows.append(p + hill_sympy(p))
    write(args.out, 'extra_model_hill_coefs.txt', [
        ('family', 'model_hill'),
        ('description', 's0..s5 of eq. 12 from eqs. 2-11 by sympy (symbolic expansion), and thdd at '
                        'the band centre (l = 1) with a = 0.37 in 40-digit arithmetic'),
        ('produced_by', 'tools/ref/gen_model.py --seed %d (hill_case, hill_sympy)' % args.seed),
        ('columns', 'f0_newton l0_m lt_m phi_rad b0_m b1_m_per_rad inertia_kg_m2 tau_egm_newton_m q0 q1 q2 arm '
                    's0 s1 s2 s3 s4 s5 theta a thdd'),
        ('layout', 'one row per parameter set'),
        ('tolerance', '1e-13 relative per s value; thdd 1e-12 of the term scale'),
        ('tol', '1e-13 rel'),
    ], rows)

    # dynamics
    T = 0.01
    N = 300
    U = np.clip(0.5 + 0.3 * rng.standard_normal((N, 5)), 0.0, 1.0)
    hdr_model = [
        ('model', 'dynamics.h with pairs (muscle joint s0 s1 s2 s3 s4 coupled other sx1 sx2 sx3 s4x), '
                  'joints (s5 damping), channels (n_joints j0 j1 n_feat c[0][0..11] c[1][0..11])'),
        ('pairs', flat(PAIRS)), ('joints', flat(JOINTS)), ('channels', flat(CHANNELS)),
        ('n_muscles', 5), ('T', T),
    ]
    for name, semi in (('paper', False), ('semi', True)):
        x = [0.0, 0.0, 0.3, 0.0, 0.1, -0.2, 0.0, -0.2, 0.5]
        rows = []
        for k in range(N):
            x = dyn_f(x, U[k], T, semi)
            rows.append([k + 1] + list(U[k]) + x + dyn_h(x))
        write(args.out, 'extra_model_dyn_%s.txt' % name, [
            ('family', 'model_dyn'),
            ('description', 'float64 numpy twin of dynamics.h: %d steps of f (%s integrator) and h of each '
                            'new state' % (N, 'semi-implicit' if semi else 'eq. 14')),
            ('produced_by', 'tools/ref/gen_model.py --seed %d (dyn_f, dyn_h)' % args.seed),
        ] + hdr_model + [
            ('integrator', name), ('x0', '[0.0, 0.0, 0.3, 0.0, 0.1, -0.2, 0.0, -0.2, 0.5]'),
            ('columns', 'k u0..u4 x0..x8 z0..z4 (x = state after step k, z = h(x))'),
            ('layout', 'one row per step'),
            ('tolerance', '1e-12 normwise per column group (rounding order differs)'),
            ('tol', '1e-12 nwgroup'),
        ], rows)

    # irl
    sets = [
        np.repeat([0.0, 1.0, 2.0, 3.0], 3),
        np.repeat([0.0, 3.0], 4),
        np.repeat([60.0, 61.5, 63.0], 2),
        np.array([0.0, 0.5, 0.5, 1.0, 2.5, 4.0]),
        np.repeat([2.0], 5),
    ]
    for i, m in enumerate(sets):
        lam = [0.7 + 0.2 * rng.standard_normal(), 1.5 + 0.5 * rng.standard_normal(), -0.3 + 0.1 * rng.standard_normal()]
        y = lam[0] + lam[1] * m + lam[2] * m * m + 0.05 * rng.standard_normal(len(m))
        d = len(np.unique(m))
        deg = min(2, d - 1)
        fit = list(np.polyfit(m, y, deg)[::-1]) + [0.0] * (2 - deg)
        write(args.out, 'extra_model_irl_fit_%d.txt' % i, [
            ('family', 'model_irl'),
            ('description', 'psi(m) least-squares fit (eq. 22): numpy.polyfit(m, y, deg)[::-1], '
                            'deg = min(2, distinct loads - 1)'),
            ('produced_by', 'tools/ref/gen_model.py --seed %d' % args.seed),
            ('lambda', '[%s]' % ', '.join(repr(float(v)) for v in fit)),
            ('n_coef_used', deg + 1), ('distinct_loads', d),
            ('columns', 'load_kg peak'), ('layout', 'one (load, peak) pair per row'),
            ('tolerance', 'psi(data) 1e-10 normwise (lambdas in kg cancel for offset loads)'),
            ('tol', '1e-10 nw'),
        ], np.column_stack([m, y]))


if __name__ == '__main__':
    main()
