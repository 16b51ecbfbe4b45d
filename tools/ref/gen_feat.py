#!/usr/bin/python3
"""gen_feat.py -- extra reference cases for the rms and activation modules.

Held-out-style cases made the way tools/ref/gen_dsp.py makes the public `rms_*` and `act_*`
families, but with other seeds, lengths, channel counts, frame lengths, g1/g2, delays and
shape factors A (including the A -> 0 limit and positive g).  Same file format (refgen-1),
same formulas, same float64 evaluation order, so the C golden tests read them exactly like
the public cases:

    /usr/bin/python3 tools/ref/gen_feat.py --out tests/golden/ref

Writes extra_rms_*.txt and extra_act_*.txt (inputs have `family: input`).  numpy only
(scipy is used for an independent cross-check of u when it is installed).  Tests never run
this script; the files are committed.
"""
import argparse
import math
import os
import sys

import numpy as np

FORMAT = 'refgen-1'
SET = 'extra'
LIBS = 'numpy %s, python %s' % (np.__version__, sys.version.split()[0])
TOL = {'input': 'exact', 'rms': '1e-13 rel',
       'activation': '1e-12 nwcol (u), 1e-9 nwcol (a columns)'}

# (seed, n_frames, n_ch, channel scales, frame lengths)
RMS_CASES = [
    (4242, 1013, 1, [1.0], [10, 40, 2]),           # trailing partial frames dropped
    (9001, 2407, 3, [1.0, 1e-3, 250.0], [40, 7]),  # interleaved, very different amplitudes
    (123, 500, 2, [1e-6, 3e3], [10, 20]),
]
# input signals for the activation: (seed, n, fs, env_freq)
ACT_INPUTS = [(2024, 900, 2000.0, 4.0), (77, 400, 1000.0, 1.5)]
# (input index, g1, g2, d, A list)
ACT_CASES = [
    (0, -0.95, -0.95, 1, [-1e-10, -1e-7, -1e-5, -0.5, -2.5, -3.0]),
    (0, 0.4, -0.6, 37, [-0.25, -1.5, -3.0]),    # one negative pole: u rings, leaves [0, 1]
    (0, -0.2, 0.0, 0, [0.0, -1e-3, -0.75, -2.9]),   # A = 0: the limit a = u
    (1, -0.7, -0.1, 200, [-1e-9, -1.2, -3.0]),
    (1, 0.3, 0.3, 5, [-0.05, -2.0]),            # two negative poles
]


def fnum(v):
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))


def write_case(outdir, fname, header, rows):
    lines = ['# format: %s' % FORMAT, '# file: %s' % fname]
    fam = dict(header)['family']
    for k, v in list(header) + [('tol', TOL[fam]), ('library', LIBS)]:
        lines.append('# %s: %s' % (k, str(v).replace('\n', ' ')))
    lines.append('# rows: %d' % len(rows))
    lines.append('# cols: %d' % (len(rows[0]) if rows else 0))
    for r in rows:
        lines.append(' '.join(fnum(v) for v in r))
    with open(os.path.join(outdir, fname), 'w') as f:
        f.write('\n'.join(lines) + '\n')
    return fname


def gen_rms(out):
    n_files = 0
    for seed, n, n_ch, scales, frames in RMS_CASES:
        rng = np.random.default_rng(seed)
        x = rng.standard_normal((n, n_ch)) * np.asarray(scales)[None, :]
        prod = ('numpy.random.default_rng(%d).standard_normal((%d, %d)) * numpy.array(%r)'
                % (seed, n, n_ch, scales))
        fn_in = write_case(out, 'extra_rms_in_s%d_c%d.txt' % (seed, n_ch), [
            ('set', SET), ('family', 'input'), ('case', 'extra_rms_in_s%d_c%d' % (seed, n_ch)),
            ('description', 'RMS test input, %d frames x %d interleaved channels' % (n, n_ch)),
            ('produced_by', prod), ('n', n), ('n_ch', n_ch),
            ('layout', 'one frame per line, one column per channel'),
            ('tolerance', 'exact (input data)')], [[float(v) for v in row] for row in x])
        n_files += 1
        for N in frames:
            nfr = n // N
            cols = [np.arange(nfr)]
            worst = 0.0
            for c in range(n_ch):
                fr = x[:nfr * N, c].reshape(nfr, N)
                r = np.array([math.sqrt(float(np.sum(f ** 2)) / (N - 1)) for f in fr])
                r2 = np.array([math.sqrt(math.fsum(float(v) * float(v) for v in f) / (N - 1)) for f in fr])
                worst = max(worst, float(np.max(np.abs(r - r2) / r2)))
                cols.append(r)
            names = ['k'] + (['rms'] if n_ch == 1 else ['rms%d' % c for c in range(n_ch)])
            case = 'extra_rms_s%d_c%d_frame%d' % (seed, n_ch, N)
            write_case(out, case + '.txt', [
                ('set', SET), ('family', 'rms'), ('case', case),
                ('description', 'RMS with N-1 denominator over non-overlapping frames of %d samples of %s, per channel (%d frames; a trailing partial frame, if any, is dropped)' % (N, fn_in, nfr)),
                ('formula', 'rms_k = sqrt( sum_{i=0}^{N-1} x[k*N+i]^2 / (N-1) ), N = %d' % N),
                ('produced_by', 'math.sqrt(float(numpy.sum(x[k*%d:(k+1)*%d, c]**2)) / %d)' % (N, N, N - 1)),
                ('input', fn_in), ('input_produced_by', prod), ('frame', N), ('n_ch', n_ch),
                ('check', 'max relative difference to an exactly-rounded math.fsum evaluation: %s' % fnum(worst)),
                ('columns', ' '.join(names)), ('layout', 'one row per line'),
                ('tolerance', '1e-13 relative per value')],
                [[int(cols[0][i])] + [float(cc[i]) for cc in cols[1:]] for i in range(nfr)])
            n_files += 1
    return n_files


def gen_act(out):
    n_files = 0
    inputs = []
    for seed, n, fs, f_env in ACT_INPUTS:
        t = np.arange(n) / fs
        rng = np.random.default_rng(seed)
        envl = 0.3 + 0.7 * 0.5 * (1 - np.cos(2 * np.pi * f_env * t))
        raw = envl * rng.standard_normal(n)
        e = np.abs(raw) / np.max(np.abs(raw))
        prod = ('t = numpy.arange(%d)/%r; raw = (0.3 + 0.7*0.5*(1 - numpy.cos(2*numpy.pi*%r*t))) * numpy.random.default_rng(%d).standard_normal(%d); e = numpy.abs(raw)/numpy.max(numpy.abs(raw))'
                % (n, fs, f_env, seed, n))
        fn = write_case(out, 'extra_act_in_s%d.txt' % seed, [
            ('set', SET), ('family', 'input'), ('case', 'extra_act_in_s%d' % seed),
            ('description', 'rectified, normalised (max = 1) test excitation e(k) for the activation dynamics, %d samples' % n),
            ('produced_by', prod), ('n', n), ('layout', 'one value per line'),
            ('tolerance', 'exact (input data)')], [[float(v)] for v in e])
        inputs.append((e, fn, prod))
        n_files += 1
    for idx, g1, g2, d, As in ACT_CASES:
        e, fn_in, prod = inputs[idx]
        n = len(e)
        b1 = g1 + g2
        b2 = g1 * g2
        al = 1.0 + b1 + b2
        u = np.zeros(n)
        for k in range(n):  # the same explicit loop and order as gen_dsp.py
            ek = e[k - d] if k - d >= 0 else 0.0
            u1 = u[k - 1] if k >= 1 else 0.0
            u2 = u[k - 2] if k >= 2 else 0.0
            u[k] = al * ek - b1 * u1 - b2 * u2
        try:
            import scipy.signal as sig
            ed = np.concatenate([np.zeros(d), e[:n - d]]) if d else e
            ul = sig.lfilter([al], [1.0, b1, b2], ed)
            check_u = 'max|u - scipy.signal.lfilter([alpha],[1,beta1,beta2], e delayed by d)| / max|u| = %s' % fnum(float(np.max(np.abs(u - ul)) / np.max(np.abs(u))))
        except ImportError:
            check_u = 'scipy not available'
        cols = [np.arange(n), u]
        names = ['k', 'u']
        notes = []
        for A in As:
            if A == 0.0:  # the A -> 0 limit of eq. 1 (expm1 gives 0/0 here)
                a_ref = u.copy()
            else:
                a_ref = np.expm1(A * u) / np.expm1(A)
            # independent check: the series u(1 + A(u-1)/2 + A^2(u-1)(2u-1)/12) for tiny |A|,
            # the naive exp()-1 form otherwise
            if abs(A) < 1e-4:
                alt = u * (1 + A * (u - 1) / 2 + A * A * (u - 1) * (2 * u - 1) / 12)
                what = 'series'
            else:
                alt = (np.exp(A * u) - 1.0) / (np.exp(A) - 1.0)
                what = 'naive'
            notes.append('A=%r: max|%s-ref| = %s' % (A, what, fnum(float(np.max(np.abs(alt - a_ref))))))
            cols.append(a_ref)
            names.append('a(A=%g)' % A)
        case = 'extra_act_g%g_%g_d%d' % (g1, g2, d)
        write_case(out, case + '.txt', [
            ('set', SET), ('family', 'activation'), ('case', case),
            ('description', 'Lloyd & Besier second-order recursive activation u(k) and nonlinear activation a(k), g1=%g g2=%g d=%d' % (g1, g2, d)),
            ('formula_u', 'u(k) = alpha*e(k-d) - beta1*u(k-1) - beta2*u(k-2); beta1 = g1+g2, beta2 = g1*g2, alpha = 1+beta1+beta2 (unity DC gain); e(k)=0 for k<0, u(-1)=u(-2)=0'),
            ('params', 'g1=%r g2=%r d=%d beta1=%r beta2=%r alpha=%r' % (g1, g2, d, b1, b2, al)),
            ('formula_a', 'a(k) = (exp(A*u(k)) - 1)/(exp(A) - 1), evaluated as numpy.expm1(A*u)/numpy.expm1(A) for A in %s%s' % (As, '; A = 0: the limit a = u' if 0.0 in As else '')),
            ('produced_by', 'explicit float64 loop u[k] = alpha*ek - beta1*u1 - beta2*u2 in that order; a = numpy.expm1(A*u)/numpy.expm1(A)'),
            ('check_u', check_u),
            ('check_a', '; '.join(notes)),
            ('input', fn_in), ('input_produced_by', prod),
            ('columns', ' '.join(names)), ('layout', 'one row per line'),
            ('tolerance', 'u: 1e-12 normwise; a: 1e-9 normwise per column')],
            [[int(cols[0][i])] + [float(c[i]) for c in cols[1:]] for i in range(n)])
        n_files += 1
    return n_files


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--out', required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    n = gen_rms(args.out) + gen_act(args.out)
    print('gen_feat: %d files -> %s' % (n, args.out))


if __name__ == '__main__':
    main()
