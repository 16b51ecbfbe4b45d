#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""gen_ukf.py: extra UKF reference cases (kappa != 0, other seeds, parameters, full matrices).

An independent numpy/scipy implementation of filterpy 1.4.5's UnscentedKalmanFilter with
MerweScaledSigmaPoints, written from filterpy's documented algorithm (the `algorithm` header of
tests/golden/ref/ukf_*.txt): scipy.linalg.cholesky((n+lambda) P) upper, sigma points
x +- rows of U, unscented transform with dot(Wm, sigmas) and y.T diag(Wc) y, sigma points
re-drawn from (x-, P-) after predict, K = Pxz inv(S), P+ = P- - K S K^T, no symmetrisation.
filterpy itself is not available here; `--check` first reproduces the public filterpy cases
from their input files and reports the deviation (expected at rounding level), so the twin is
verified against filterpy's own numbers before it writes anything.

Usage:  /usr/bin/python3 tools/ref/gen_ukf.py --check            (verify against the public set)
        /usr/bin/python3 tools/ref/gen_ukf.py --out tests/golden/ref (verify, then write extra_ukf_*)
Tests never need Python: the written files are committed.
"""
import argparse
import math
import os
import sys

import numpy as np
import scipy
import scipy.linalg

HERE = os.path.dirname(os.path.abspath(__file__))
REF = os.path.normpath(os.path.join(HERE, '..', '..', 'tests', 'golden', 'ref'))

MODEL1 = ("x=[thdd,thd,th]; f(x,a) = [(s0+s1*th+s2*th^2)*a + s3*exp(s4*th) - s5*sin(th), "
          "thd + thdd*T, th + thd*T] (right-hand sides use the previous x); h(x) = [P(c1;thd,th), "
          "P(c2;thd,th)], P(c;v,q) = c0 + c1*v + c2*q + c3*v^2 + c4*q^2 + c5*v*q")
MODEL2 = ("x=[thdd1,thd1,th1,thdd2,thd2,th2], input (a1,a2,as); tau_s = as*(m0 + m1*th1 + m2*th2); "
          "f: thdd1 = (s0+s1*th1+s2*th1^2)*a1 + s3*exp(s4*th1) - s5*sin(th1) + w1*tau_s, thd1 = thd1 "
          "+ thdd1*T, th1 = th1 + thd1*T, thdd2 = (r0+r1*th2+r2*th2^2)*a2 + r3*exp(r4*th2) - "
          "r5*sin(th2) + w2*tau_s, thd2 = thd2 + thdd2*T, th2 = th2 + thd2*T (right-hand sides use "
          "the previous x); h(x) = [P(c1;thd1,th1), P(c2;thd1,th1), P(d1;thd2,th2) + e1*th1, "
          "P(d2;thd2,th2) + e2*th1*th2], P(c;v,q) = c0 + c1*v + c2*q + c3*v^2 + c4*q^2 + c5*v*q")
ALGORITHM = (
    "filterpy UnscentedKalmanFilter, additive noise, default sqrt (scipy.linalg.cholesky, upper U "
    "with U^T U = (n+lambda)P; sigma points X0 = x, X_i = x + U[i-1,:], X_{n+i} = x - U[i-1,:], "
    "i=1..n, i.e. columns of the lower factor), lambda = alpha^2*(n+kappa) - n, Wm0 = "
    "lambda/(n+lambda), Wc0 = Wm0 + 1 - alpha^2 + beta, Wm_i = Wc_i = 1/(2(n+lambda)); predict: "
    "Y_i = f(X_i, a_k); x- = sum Wm_i Y_i; P- = sum Wc_i (Y_i-x-)(Y_i-x-)^T + Q; then sigma "
    "points are RE-DRAWN from (x-, P-) for the update (filterpy behaviour); update: Z_i = h(X_i); "
    "zp = sum Wm_i Z_i; S = sum Wc_i (Z_i-zp)(Z_i-zp)^T + R; Pxz = sum Wc_i (X_i-x-)(Z_i-zp)^T; "
    "K = Pxz inv(S) (numpy.linalg.inv); x+ = x- + K (z - zp); P+ = P- - K S K^T (no "
    "symmetrisation)")
LIBRARY = "numpy %s, scipy %s, python %s (gen_ukf.py twin of filterpy 1.4.5)" % (
    np.__version__, scipy.__version__, sys.version.split()[0])


def P2(c, v, q):
    return c[0] + c[1] * v + c[2] * q + c[3] * v * v + c[4] * q * q + c[5] * v * q


def accel(s, th, a):
    return (s[0] + s[1] * th + s[2] * th ** 2) * a + s[3] * math.exp(s[4] * th) - s[5] * math.sin(th)


def make_model(kind, p):
    T = p['T']
    if kind == 1:
        def f(x, a):
            return np.array([accel(p['s'], x[2], a[0]), x[1] + x[0] * T, x[2] + x[1] * T])

        def h(x):
            return np.array([P2(p['c1'], x[1], x[2]), P2(p['c2'], x[1], x[2])])
        return f, h, 3, 2

    def f2(x, a):
        tau = a[2] * (p['m'][0] + p['m'][1] * x[2] + p['m'][2] * x[5])
        return np.array([accel(p['s'], x[2], a[0]) + p['w'][0] * tau, x[1] + x[0] * T, x[2] + x[1] * T,
                         accel(p['r'], x[5], a[1]) + p['w'][1] * tau, x[4] + x[3] * T, x[5] + x[4] * T])

    def h2(x):
        return np.array([P2(p['c1'], x[1], x[2]), P2(p['c2'], x[1], x[2]),
                         P2(p['d1'], x[4], x[5]) + p['e'][0] * x[2],
                         P2(p['d2'], x[4], x[5]) + p['e'][1] * x[2] * x[5]])
    return f2, h2, 6, 4


class Merwe:
    def __init__(self, n, alpha, beta, kappa):
        self.n, self.alpha, self.beta, self.kappa = n, alpha, beta, kappa
        lambda_ = alpha ** 2 * (n + kappa) - n
        self.lambda_ = lambda_
        c = .5 / (n + lambda_)
        self.Wc = np.full(2 * n + 1, c)
        self.Wm = np.full(2 * n + 1, c)
        self.Wc[0] = lambda_ / (n + lambda_) + (1 - alpha ** 2 + beta)
        self.Wm[0] = lambda_ / (n + lambda_)

    def sigma_points(self, x, P):
        n = self.n
        U = scipy.linalg.cholesky((self.lambda_ + n) * P)
        sig = np.zeros((2 * n + 1, n))
        sig[0] = x
        for k in range(n):
            sig[k + 1] = np.subtract(x, -U[k])
            sig[n + k + 1] = np.subtract(x, U[k])
        return sig


def ut(sigmas, Wm, Wc, noise):
    x = np.dot(Wm, sigmas)
    y = sigmas - x[np.newaxis, :]
    P = np.dot(y.T, np.dot(np.diag(Wc), y))
    return x, P + noise


def run_ukf(kind, p, x0, P0, Q, R, alpha, beta, kappa, U, Z):
    f, h, n, m = make_model(kind, p)
    pts = Merwe(n, alpha, beta, kappa)
    x, P = np.array(x0, float), np.array(P0, float)
    rows, step1 = [], None
    for k in range(len(U)):
        sig0 = pts.sigma_points(x, P)
        sf = np.array([f(s, U[k]) for s in sig0])
        x, P = ut(sf, pts.Wm, pts.Wc, Q)
        xp, Pp = x.copy(), P.copy()
        sig = pts.sigma_points(x, P)   # filterpy re-draws after predict
        sh = np.array([h(s) for s in sig])
        zp, S = ut(sh, pts.Wm, pts.Wc, R)
        SI = np.linalg.inv(S)
        Pxz = np.zeros((n, m))
        for i in range(2 * n + 1):
            Pxz += pts.Wc[i] * np.outer(sig[i] - x, sh[i] - zp)
        K = np.dot(Pxz, SI)
        y = np.subtract(Z[k], zp)
        x = x + np.dot(K, y)
        P = P - np.dot(K, np.dot(S, K.T))
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(P))):
            raise RuntimeError('non-finite at step %d' % (k + 1))
        rows.append(np.concatenate([[k + 1], xp, Pp.ravel(), x, P.ravel()]))
        if k == 0:
            step1 = dict(sig0=sig0, sf=sf, sig=sig, sh=sh, zp=zp, y=y, S=S, Pxz=Pxz, K=K)
    return pts, np.array(rows), step1


def read_ref(path):
    hdr, data = {}, []
    with open(path) as fh:
        for line in fh:
            if line.startswith('#'):
                kv = line[1:].strip().split(':', 1)
                if len(kv) == 2:
                    hdr[kv[0].strip()] = kv[1].strip()
            elif line.strip():
                data.append([float(t) for t in line.split()])
    return hdr, np.array(data)


def parse_list(s):
    s = s.replace('diag', '').strip().strip('[]')
    return [float(t) for t in s.split(',')]


def parse_mat(s, n):
    v = parse_list(s)
    return np.diag(v) if s.startswith('diag') else np.array(v).reshape(n, n)


def parse_params(s):
    p = {}
    for item in s.split(';'):
        k, v = item.strip().split('=')
        p[k] = float(v) if not v.startswith('[') else parse_list(v)
    return p


def inputs_uz(hdr, data):
    cols = hdr['columns'].split()
    ui = [i for i, c in enumerate(cols) if c not in ('k', 't') and not c.startswith('z') and not c.startswith('xtrue')]
    zi = [i for i, c in enumerate(cols) if c.startswith('z')]
    return data[:, ui], data[:, zi]


def nwstep(a, b, n):
    sl = [slice(1, 1 + n), slice(1 + n, 1 + n + n * n), slice(1 + n + n * n, 1 + 2 * n + n * n),
          slice(1 + 2 * n + n * n, 1 + 2 * n + 2 * n * n)]
    worst = [0.0] * 4
    for r in range(len(a)):
        for q, s in enumerate(sl):
            e = np.max(np.abs(a[r, s] - b[r, s])) / np.max(np.abs(b[r, s]))
            worst[q] = max(worst[q], e)
    return worst


def check_public():
    ok = True
    for name in sorted(os.listdir(REF)):
        if not (name.startswith('ukf_') and name.endswith('.steps.txt')):
            continue
        hdr, ref = read_ref(os.path.join(REF, name))
        kind = 1 if hdr['model'].startswith('x=[thdd,thd,th]') else 2
        n = int(hdr['n'])
        ihdr, idata = read_ref(os.path.join(REF, hdr['inputs']))
        U, Z = inputs_uz(ihdr, idata)
        N = len(ref)
        _, rows, _ = run_ukf(kind, parse_params(hdr['params']), parse_list(hdr['x0']),
                             parse_mat(hdr['P0'], n), parse_mat(hdr['Q'], n),
                             parse_mat(hdr['R'], int(hdr['m'])), float(hdr['alpha']),
                             float(hdr['beta']), float(hdr['kappa']), U[:N], Z[:N])
        w = nwstep(rows, ref, n)
        tol = float(hdr['tol'].split()[0])
        print('check %-44s max nw x- %.2e P- %.2e x+ %.2e P+ %.2e (tol %.0e)' % (name, *w, tol))
        ok = ok and max(w) <= tol / 100
        # the simulation recipe, checked against the public inputs
        sim = simulate(kind, parse_params(hdr['params']), ihdr, len(idata))
        dz = np.max(np.abs(sim[1] - Z))
        print('      inputs re-simulated from the header recipe: max |dz| = %.1e' % dz)
        ok = ok and dz < 1e-12
    return ok


def simulate(kind, p, ihdr, N, seed=None, x0=None, act=None, Qsim=None, Rsim=None):
    """The inputs recipe of ukf_*_inputs.txt (see their `activation`/`simulation` headers)."""
    f, h, n, m = make_model(kind, p)
    sim = ihdr['simulation'] if ihdr else None
    if seed is None:
        seed = int(sim.split('default_rng(')[1].split(')')[0])
        x0 = parse_list(sim.split('x_0 = ')[1].split(';')[0])
        Qsim = parse_list(sim.split('Q_sim = diag(')[1].split(')')[0])
        Rsim = parse_list(sim.split('R_sim = diag(')[1].split(')')[0])
        act = [(0.5, 0.4, 0.5, 0.0), (0.45, 0.35, 0.7, 1.0), (0.3, 0.2, 0.3, 0.5)][:1 if kind == 1 else 3]
    T = p['T']
    rng = np.random.default_rng(seed)
    t = np.arange(1, N + 1) * T
    A = np.column_stack([np.clip(b + amp * np.sin(2 * np.pi * fr * t + ph) + 0.03 * rng.standard_normal(N), 0, 1)
                         for (b, amp, fr, ph) in act])
    x = np.array(x0, float)
    Z, X = np.zeros((N, m)), np.zeros((N, n))
    for k in range(N):
        x = f(x, A[k]) + np.sqrt(np.array(Qsim)) * rng.standard_normal(n)
        Z[k] = h(x) + np.sqrt(np.array(Rsim)) * rng.standard_normal(m)
        X[k] = x
    return A, Z, X


def fmt(v):
    return repr(float(v))


def fmt_list(v):
    return '[' + ', '.join(fmt(t) for t in v) + ']'


def fmt_mat(M):
    M = np.asarray(M)
    if np.count_nonzero(M - np.diag(np.diag(M))) == 0:
        return 'diag' + fmt_list(np.diag(M))
    return fmt_list(M.ravel())


def write(path, hdr, data):
    data = np.atleast_2d(data)
    hdr = dict(hdr)
    intfirst = hdr.pop('_intfirst', None)
    lines = ['# format: refgen-1', '# file: %s' % os.path.basename(path), '# set: extra']
    for k, v in hdr.items():
        lines.append('# %s: %s' % (k, v))
    lines += ['# rows: %d' % data.shape[0], '# cols: %d' % data.shape[1]]
    with open(path, 'w') as fh:
        fh.write('\n'.join(lines) + '\n')
        for row in data:
            fh.write(' '.join(str(int(v)) if (i == 0 and intfirst) else fmt(v)
                              for i, v in enumerate(row)) + '\n')


def params_str(kind, p):
    keys = ['T', 's', 'c1', 'c2'] + (['r', 'd1', 'd2', 'm', 'w', 'e'] if kind == 2 else [])
    return '; '.join('%s=%s' % (k, fmt(p[k]) if k == 'T' else '[' + ', '.join(repr(float(t)) for t in p[k]) + ']')
                     for k in keys)


BASE = dict(T=0.01, s=[5.26, -8.57, -5.37, 0.02, -0.13, 0.58], c1=[-2.67, -0.07, 4.43, -0.24, -1.59, 0.02],
            c2=[-6.43, 0.22, 8.35, 0.03, -2.54, -0.04], r=[4.1, -6.9, -4.2, 0.03, -0.11, 0.45],
            d1=[-2.1, -0.05, 3.9, -0.2, -1.3, 0.03], d2=[-5.8, 0.18, 7.6, 0.04, -2.2, -0.05],
            m=[0.6, -0.4, 0.3], w=[0.8, -0.6], e=[0.3, 0.2])

# Extra cases: (tag, kind, seed, N, param overrides, x0, P0, Q, R, [(alpha, beta, kappa)...])
CASES = [
    ('joint1_s11', 1, 11, 120, dict(T=0.005, s=[4.8, -7.9, -5.0, 0.03, -0.15, 0.61]),
     [0.1, -0.05, 0.25], np.diag([0.8, 0.05, 0.05]), np.diag([0.02, 1e-4, 2e-6]), np.diag([0.02, 0.015]),
     [(0.5, 2.0, 1.0), (1.0, 2.0, 2.0), (0.3, 0.0, -1.0), (0.001, 2.0, 1.0)]),
    ('joint2_s12', 2, 12, 90, dict(r=[3.9, -6.5, -4.4, 0.025, -0.12, 0.47], w=[0.7, -0.5]),
     [0.0, 0.02, 0.22, 0.0, -0.01, 0.28],
     # a full (correlated) P0 and R: exercises the lower-triangle reading
     np.array([[1.0, 0.05, 0.0, 0.1, 0.0, 0.0], [0.05, 0.1, 0.01, 0.0, 0.0, 0.0],
               [0.0, 0.01, 0.1, 0.0, 0.0, 0.005], [0.1, 0.0, 0.0, 0.9, 0.02, 0.0],
               [0.0, 0.0, 0.0, 0.02, 0.1, 0.0], [0.0, 0.0, 0.005, 0.0, 0.0, 0.12]]),
     np.diag([0.01, 1e-4, 1e-6, 0.012, 1e-4, 1e-6]),
     np.array([[0.01, 0.002, 0.0, 0.0], [0.002, 0.012, 0.001, 0.0], [0.0, 0.001, 0.01, 0.0],
               [0.0, 0.0, 0.0, 0.011]]),
     [(0.5, 2.0, -3.0), (0.8, 2.0, 1.0), (0.001, 2.0, 3.0)]),
]


def generate(out):
    for tag, kind, seed, N, over, x0, P0, Q, R, settings in CASES:
        p = dict(BASE)
        p.update(over)
        f, h, n, m = make_model(kind, p)
        act = [(0.5, 0.4, 0.5, 0.0), (0.45, 0.35, 0.7, 1.0), (0.3, 0.2, 0.3, 0.5)][:1 if kind == 1 else 3]
        xs0 = [v + 0.05 for v in x0]
        Qs, Rs = list(np.diag(Q)), list(np.diag(R))
        A, Z, X = simulate(kind, p, None, N, seed=seed, x0=xs0, act=act, Qsim=Qs, Rsim=Rs)
        model = MODEL1 if kind == 1 else MODEL2
        pstr = params_str(kind, p)
        inname = 'extra_ukf_%s_inputs.txt' % tag
        ucols = ['a'] if kind == 1 else ['a1', 'a2', 'as']
        cols = ['k', 't'] + ucols + ['z%d' % (i + 1) for i in range(m)] + ['xtrue%d' % i for i in range(n)]
        t = np.arange(1, N + 1) * p['T']
        common = {'model': model, 'params': pstr}
        write(os.path.join(out, inname), dict(family='ukf_inputs', case=inname[:-4],
              description='extra UKF %s inputs (gen_ukf.py)' % tag,
              produced_by='tools/ref/gen_ukf.py simulate()', **common,
              activation='; '.join('clip(%g + %g*sin(2*pi*%g*t_k + %g) + 0.03*N(0,1), 0, 1)' % a for a in act),
              simulation='rng = numpy.random.default_rng(%d); activation noise drawn first; x_0 = %s; '
                         'Q_sim = diag(%s); R_sim = diag(%s) (diagonals of Q, R)' % (
                             seed, fmt_list(xs0), ', '.join(map(fmt, Qs)), ', '.join(map(fmt, Rs))),
              usage='step k (1-based): predict with input a_k (row k), then update with z_k (row k)',
              columns=' '.join(cols), layout='one row per line, one step per row', library=LIBRARY,
              tolerance='exact (input data)', tol='exact', _intfirst='1'),
              np.column_stack([np.arange(1, N + 1), t, A, Z, X]))
        for alpha, beta, kappa in settings:
            pts, rows, s1 = run_ukf(kind, p, x0, P0, Q, R, alpha, beta, kappa, A, Z)
            stem = 'extra_ukf_%s_alpha%g_beta%g_kappa%g' % (tag, alpha, beta, kappa)
            tol = 1e-8 if alpha >= 0.3 else 1e-6
            wtol = 1e-14 if alpha >= 0.3 else 1e-9
            hdr = dict(produced_by='tools/ref/gen_ukf.py (numpy twin of filterpy, see its docstring)',
                       **common,
                       ukf='MerweScaledSigmaPoints(%d, alpha=%r, beta=%r, kappa=%r); predict(a=a_k); update(z_k)'
                           % (n, alpha, beta, kappa),
                       x0=fmt_list(x0), P0=fmt_mat(P0), Q=fmt_mat(Q), R=fmt_mat(R), alpha=repr(alpha),
                       beta=repr(beta), kappa=repr(kappa), **{'lambda': repr(pts.lambda_)}, n=str(n),
                       m=str(m), inputs=inname, algorithm=ALGORITHM, library=LIBRARY)
            write(os.path.join(out, stem + '.weights.txt'),
                  dict(family='ukf_weights', case=stem + '.weights', description='weights', **hdr,
                       columns='i Wm Wc', layout='one row per line',
                       tolerance='%g normwise per column' % wtol, tol='%g nwcol' % wtol, _intfirst='1'),
                  np.column_stack([np.arange(2 * n + 1), pts.Wm, pts.Wc]))
            write(os.path.join(out, stem + '.steps.txt'),
                  dict(family='ukf_steps', case=stem + '.steps', description='%d steps' % N, **hdr,
                       status='ok: all %d steps finite' % N,
                       columns='k x_prior P_prior x_post P_post (P row-major)',
                       layout='one row per line, one step per row',
                       tolerance='%g normwise per step and quantity' % tol, tol='%g nwstep' % tol,
                       _intfirst='1'), rows)
            write(os.path.join(out, stem + '.step1_sigmas.txt'),
                  dict(family='ukf_step1', case=stem + '.step1_sigmas', description='step 1 sigma points', **hdr,
                       columns='sigma sigma_f sigma_prior sigma_h', layout='row i = sigma point i',
                       tolerance='%g normwise per column group' % tol, tol='%g nwgroup' % tol),
                  np.column_stack([s1['sig0'], s1['sf'], s1['sig'], s1['sh']]))
            write(os.path.join(out, stem + '.step1_update_n.txt'),
                  dict(family='ukf_step1', case=stem + '.step1_update_n', description='step 1 Pxz | K', **hdr,
                       columns='Pxz K', layout='row i = state i',
                       tolerance='%g normwise per matrix' % tol, tol='%g nwgroup' % tol),
                  np.column_stack([s1['Pxz'], s1['K']]))
            write(os.path.join(out, stem + '.step1_update_m.txt'),
                  dict(family='ukf_step1', case=stem + '.step1_update_m', description='step 1 zp | y | S', **hdr,
                       columns='zp y S', layout='row i = measurement i',
                       tolerance='%g normwise per quantity' % tol, tol='%g nwgroup' % tol),
                  np.column_stack([s1['zp'], s1['y'], s1['S']]))
            print('wrote', stem)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--check', action='store_true')
    ap.add_argument('--out')
    a = ap.parse_args()
    if not check_public():
        print('the twin does not reproduce the public filterpy cases: not writing', file=sys.stderr)
        return 1
    if a.out:
        generate(a.out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
