#!/usr/bin/python3
"""gen_wavelet.py -- extra reference cases for the wavelet module (refgen-1 format).

    /usr/bin/python3 tools/ref/gen_wavelet.py --out tests/golden/ref          # the committed set
    /usr/bin/python3 tools/ref/gen_wavelet.py --sweep --out /tmp/wsweep       # large local sweep

Uses numpy and PyWavelets only (Debian 12: python3-numpy 1.24.2, python3-pywt 1.1.1), and the
same conventions as tools/ref/gen_dsp.py (which writes the public set): inputs are
numpy.random.default_rng(seed).standard_normal(n), wavedec layout [cA_L, cD_L, ..., cD_1],
UserWarnings about levels above dwt_max_level suppressed (pywt computes anyway).  The cases
cover what the public set does not: db5..db10, sym2..sym10, every mode with every wavelet,
other lengths, levels and seeds, and WC windows / hops / wavelets / modes.  File names start
with `extra_wavelet_`; tests/golden/test_golden_wavelet.c runs every one of them.

--sweep writes (not for committing) every wavelet x mode x n in 1..48 (+ a few longer) x
levels 1..7; run the golden test with EMGSS_WAVELET_EXTRA_DIR=/tmp/wsweep to check them all.
"""
import argparse
import os
import sys
import warnings

import numpy as np
import pywt

FORMAT = 'refgen-1'
MODES = ['symmetric', 'zero', 'periodization', 'periodic', 'constant',
         'reflect', 'smooth', 'antisymmetric', 'antireflect']
WAVELETS = ['db%d' % i for i in range(1, 11)] + ['sym%d' % i for i in range(2, 11)]
LIBS = 'numpy %s, pywt %s, python %s' % (np.__version__, pywt.__version__, sys.version.split()[0])
PREFIX = 'extra_wavelet_'
SEED = 20240611          # parameter draws; inputs use their own seeds (in each header)
WRITTEN = []


def fnum(v):
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    return repr(float(v))


def write_case(outdir, fname, header, rows):
    lines = ['# format: %s' % FORMAT, '# file: %s' % fname, '# set: extra_wavelet']
    for k, v in header:
        lines.append('# %s: %s' % (k, str(v).replace('\n', ' ')))
    lines.append('# library: %s' % LIBS)
    lines.append('# rows: %d' % len(rows))
    lines.append('# cols: %d' % (len(rows[0]) if rows else 0))
    for r in rows:
        lines.append(' '.join(fnum(v) for v in r))
    with open(os.path.join(outdir, fname), 'w') as f:
        f.write('\n'.join(lines) + '\n')
    WRITTEN.append(fname)
    return fname


def pywt_hangs(wv, mode, n, level):
    """pywt 1.1.1 loops forever in reflect / antireflect when a level's input has 1 sample
    (its boundary loops start at k = 1 < N); such cases cannot be made (the C code extends a
    1-sample signal by its value there)."""
    if mode not in ('reflect', 'antireflect'):
        return False
    F = pywt.Wavelet(wv).dec_len
    for _ in range(level):
        if n == 1:
            return True
        n = (n + F - 1) // 2
    return False


class Inputs:
    def __init__(self, out):
        self.out, self.have = out, {}

    def get(self, n, seed):
        key = (n, seed)
        if key not in self.have:
            x = np.random.default_rng(seed).standard_normal(n)
            fn = '%sin_n%d_s%d.txt' % (PREFIX, n, seed)
            write_case(self.out, fn, [
                ('family', 'input'), ('case', fn[:-4]),
                ('description', 'extra DWT input, %d samples of standard normal noise' % n),
                ('produced_by', 'numpy.random.default_rng(%d).standard_normal(%d)' % (seed, n)),
                ('seed', seed), ('n', n), ('layout', 'one value per line'),
                ('tolerance', 'exact (input data)'), ('tol', 'exact')], [[v] for v in x])
            self.have[key] = (x, fn)
        return self.have[key]


def dwt_case(out, inp, wv, mode, n, level, seed):
    x, fn_in = inp.get(n, seed)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', UserWarning)
        c = pywt.wavedec(x, wv, level=level, mode=mode)
    w = pywt.Wavelet(wv)
    maxlev = pywt.dwt_max_level(n, w.dec_len)
    case = '%sdwt_%s_%s_n%d_L%d_s%d' % (PREFIX, wv, mode, n, level, seed)
    names = ['cA%d' % level] + ['cD%d' % j for j in range(level, 0, -1)]
    write_case(out, case + '.txt', [
        ('family', 'dwt'), ('case', case),
        ('description', 'pywt.wavedec %s mode=%s n=%d level=%d' % (wv, mode, n, level)),
        ('produced_by', "pywt.wavedec(x, '%s', level=%d, mode='%s')  (UserWarning about level > max level suppressed)" % (wv, level, mode)),
        ('input', fn_in), ('wavelet', wv), ('mode', mode), ('n', n), ('level', level),
        ('filter_len', w.dec_len), ('dwt_max_level', maxlev), ('level_above_max', int(level > maxlev)),
        ('arrays', ' '.join(names)), ('lengths', ' '.join(str(len(a)) for a in c)),
        ('layout', 'one value per line; arrays concatenated in pywt order [cA_L, cD_L, ..., cD_1]'),
        ('tolerance', '1e-12 nwx per coefficient array, lengths exact'), ('tol', '1e-12 nwx')],
        [[v] for v in np.concatenate(c)])


def rec_case(out, inp, wv, mode, n, level, seed, zero_cd1):
    x, fn_in = inp.get(n, seed)
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', UserWarning)
        c = pywt.wavedec(x, wv, level=level, mode=mode)
        if zero_cd1:
            c[-1] = np.zeros_like(c[-1])
        r = pywt.waverec(c, wv, mode=mode)
    case = '%swaverec_%s%s_%s_n%d_L%d_s%d' % (PREFIX, 'zcd1_' if zero_cd1 else '', wv, mode, n, level, seed)
    pb = "c = pywt.wavedec(x, '%s', level=%d, mode='%s'); %spywt.waverec(c, '%s', mode='%s')" % (
        wv, level, mode, 'c[-1] = numpy.zeros_like(c[-1]); ' if zero_cd1 else '', wv, mode)
    write_case(out, case + '.txt', [
        ('family', 'waverec'), ('case', case),
        ('description', 'pywt.waverec of pywt.wavedec%s %s mode=%s n=%d level=%d' % (
            ' with cD1 zeroed' if zero_cd1 else '', wv, mode, n, level)),
        ('produced_by', pb), ('input', fn_in), ('wavelet', wv), ('mode', mode), ('n', n),
        ('level', level), ('zero_cd1', int(zero_cd1)), ('output_len', len(r)),
        ('layout', 'one value per line'),
        ('tolerance', '1e-12 nwx (scale max(max|r|, max|x|)); output length exact'), ('tol', '1e-12 nwx')],
        [[v] for v in r])


def filters_case(out, wv):
    w = pywt.Wavelet(wv)
    case = '%swavelet_filters_%s' % (PREFIX, wv)
    write_case(out, case + '.txt', [
        ('family', 'wavelet_filters'), ('case', case),
        ('description', 'pywt.Wavelet(%r).filter_bank' % wv),
        ('produced_by', "numpy.array(pywt.Wavelet('%s').filter_bank)" % wv),
        ('wavelet', wv), ('filter_len', w.dec_len),
        ('layout', 'one row per line: dec_lo, dec_hi, rec_lo, rec_hi'),
        ('tolerance', '1e-15 absolute'), ('tol', '1e-15 abs')], [list(r) for r in w.filter_bank])


def lengths_cases(out):
    fls = list(range(2, 21, 2))
    ns = list(range(1, 70)) + [99, 100, 101, 255, 256, 257, 511, 512, 513, 1000, 4095, 4096, 65537]
    rows = [[n, fl, pywt.dwt_max_level(n, fl)] for fl in fls for n in ns]
    write_case(out, PREFIX + 'dwt_max_level.txt', [
        ('family', 'dwt_max_level'), ('case', PREFIX + 'dwt_max_level'),
        ('description', 'pywt.dwt_max_level(data_len, filter_len), filter lengths 2..20'),
        ('produced_by', 'pywt.dwt_max_level(n, filter_len)'),
        ('columns', 'data_len filter_len max_level'), ('layout', 'one row per line'),
        ('tolerance', 'exact'), ('tol', 'exact')], rows)
    rows = []
    for fl in fls:
        for n in ns:
            v = {m: pywt.dwt_coeff_len(n, fl, m) for m in MODES}
            other = {v[m] for m in MODES if m != 'periodization'}
            assert len(other) == 1
            rows.append([n, fl, other.pop(), v['periodization']])
    write_case(out, PREFIX + 'dwt_coeff_len.txt', [
        ('family', 'dwt_coeff_len'), ('case', PREFIX + 'dwt_coeff_len'),
        ('description', 'pywt.dwt_coeff_len(data_len, filter_len, mode), filter lengths 2..20'),
        ('produced_by', 'pywt.dwt_coeff_len(n, filter_len, mode) for every mode'),
        ('columns', 'data_len filter_len len_all_other_modes len_periodization'),
        ('layout', 'one row per line'), ('tolerance', 'exact'), ('tol', 'exact')], rows)


def wc_cases(out):
    fs, dur, seed = 1000.0, 4.0, 99173
    n = int(fs * dur)
    t = np.arange(n) / fs
    env = 0.5 + 0.45 * np.sin(2 * np.pi * 0.8 * t + 0.3)
    x = env * np.random.default_rng(seed).standard_normal(n)
    fn_in = PREFIX + 'in_wc_signal.txt'
    prod = ('t = numpy.arange(%d)/%r; x = (0.5 + 0.45*numpy.sin(2*numpy.pi*0.8*t + 0.3)) * '
            'numpy.random.default_rng(%d).standard_normal(%d)' % (n, fs, seed, n))
    write_case(out, fn_in, [
        ('family', 'input'), ('case', fn_in[:-4]),
        ('description', 'extra WC signal: %g Hz, %g s, noise with slow sine amplitude modulation' % (fs, dur)),
        ('produced_by', prod), ('fs', fs), ('n', n), ('layout', 'one value per line'),
        ('tolerance', 'exact (input data)'), ('tol', 'exact')], [[v] for v in x])
    # (window, hop, wavelet, level, mode); window == hop is the paper's frame variant
    variants = [(10, 10, 'db3', 4, 'symmetric'), (64, 20, 'db3', 4, 'symmetric'),
                (100, 10, 'db3', 4, 'symmetric'), (200, 50, 'db3', 4, 'symmetric'),
                (20, 20, 'db3', 4, 'zero'), (96, 16, 'sym4', 3, 'periodization'),
                (150, 25, 'db4', 5, 'reflect'), (40, 40, 'sym5', 2, 'antireflect'),
                (30, 20, 'db2', 3, 'smooth'), (16, 32, 'db3', 4, 'symmetric')]
    for win, hop, wv, L, mode in variants:
        ks, ends, means, maxs = [], [], [], []
        alen = None
        for k in range(n // hop):
            e = (k + 1) * hop
            s0 = e - win
            if s0 < 0:
                continue
            with warnings.catch_warnings():
                warnings.simplefilter('ignore', UserWarning)
                cA = pywt.wavedec(x[s0:e], wv, level=L, mode=mode)[0]
            alen = len(cA)
            ks.append(k); ends.append(e)
            means.append(float(np.mean(np.abs(cA)))); maxs.append(float(np.max(np.abs(cA))))
        case = '%swc_%s_L%d_%s_win%d_hop%d' % (PREFIX, wv, L, mode, win, hop)
        write_case(out, case + '.txt', [
            ('family', 'wc'), ('case', case),
            ('description', 'mean and max of |cA%d| of %s level-%d mode=%s wavedec over trailing windows of %d samples ending at each %d-sample frame end; frames whose window would start before sample 0 are skipped' % (L, wv, L, mode, win, hop)),
            ('produced_by', "end = %d*(k+1); window = x[end-%d : end] (only k with end >= %d); c = pywt.wavedec(window, '%s', level=%d, mode='%s'); mean_abs = numpy.mean(numpy.abs(c[0])); max_abs = numpy.max(numpy.abs(c[0]))" % (hop, win, win, wv, L, mode)),
            ('input', fn_in), ('window', win), ('hop', hop), ('wavelet', wv), ('level', L),
            ('mode', mode), ('cA_len', alen),
            ('dwt_max_level_of_window', pywt.dwt_max_level(win, pywt.Wavelet(wv).dec_len)),
            ('columns', 'k end_sample_exclusive mean_abs_cA max_abs_cA'),
            ('layout', 'one row per line'),
            ('tolerance', '1e-12 relative per value; k and end exact'), ('tol', '1e-12 rel (k, end exact)')],
            [[a, b, c, d] for a, b, c, d in zip(ks, ends, means, maxs)])


def committed(out):
    rng = np.random.default_rng(SEED)
    inp = Inputs(out)
    # every wavelet x every mode: one wavedec with a drawn length / level / input seed;
    # short lengths (signal shorter than the filter, repeated extension) are drawn often
    for wv in WAVELETS:
        for mode in MODES:
            while True:
                n = int(rng.choice([int(rng.integers(1, 24)), int(rng.integers(24, 160))]))
                L = int(rng.integers(1, 7))
                if not pywt_hangs(wv, mode, n, L):
                    break
            dwt_case(out, inp, wv, mode, n, L, 5000 + n)
    # a few long ones
    for wv, mode, n, L in [('db10', 'symmetric', 1500, 6), ('sym8', 'periodization', 1024, 7),
                           ('db7', 'antireflect', 777, 5), ('sym10', 'smooth', 513, 4)]:
        dwt_case(out, inp, wv, mode, n, L, 5000 + n)
    # round trips: every wavelet with three drawn modes; a few with cD1 zeroed
    for wv in WAVELETS:
        for mode in rng.choice(MODES, size=3, replace=False):
            while True:
                n = int(rng.integers(1, 120))
                L = int(rng.integers(1, 6))
                if not pywt_hangs(wv, str(mode), n, L):
                    break
            rec_case(out, inp, wv, str(mode), n, L, 5000 + n, False)
    for wv, mode, n, L in [('db6', 'periodization', 75, 3), ('sym3', 'antisymmetric', 41, 4),
                           ('db9', 'zero', 130, 2), ('sym7', 'periodic', 57, 5)]:
        rec_case(out, inp, wv, mode, n, L, 5000 + n, True)
    for wv in WAVELETS:
        filters_case(out, wv)
    lengths_cases(out)
    wc_cases(out)


def sweep(out):
    inp = Inputs(out)
    ns = list(range(1, 49)) + [63, 64, 65, 100, 127, 200]
    for wv in WAVELETS:
        for mode in MODES:
            for n in ns:
                for L in range(1, 8):
                    if pywt_hangs(wv, mode, n, L):
                        continue
                    dwt_case(out, inp, wv, mode, n, L, 7000 + n)
                    if L in (1, 3, 6):
                        rec_case(out, inp, wv, mode, n, L, 7000 + n, L == 3)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--out', required=True)
    ap.add_argument('--sweep', action='store_true', help='large local sweep instead of the committed set')
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    (sweep if a.sweep else committed)(a.out)
    tot = sum(os.path.getsize(os.path.join(a.out, f)) for f in WRITTEN)
    print('gen_wavelet: %d files, %d bytes -> %s' % (len(WRITTEN), tot, a.out))


if __name__ == '__main__':
    main()
