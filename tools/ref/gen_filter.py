#!/usr/bin/python3
"""gen_filter.py -- extra, held-out-style reference cases for the emgss filter module.

Same families, same refgen-1 format and the same scipy calls as gen_dsp.py (whose writer it
reuses), with other orders (5, 7, ...), bands, sampling rates (500, 1500, 4000 Hz, ...), input
seeds and lengths, so that the C library is checked on parameters the public set does not use.

    /usr/bin/python3 tools/ref/gen_filter.py --out tests/golden/ref

Writes tests/golden/ref/extra_filter_*.txt (Debian 12: numpy 1.24.2, scipy 1.10.1).
Families and columns are those of tests/golden/ref/README.md (butter_sos, sosfreqz, sosfilt,
iirnotch_ba, lfilter_zi, freqz, lfilter); the input signal of each output case is named by its
`input` header.  Designs whose band edges satisfy f1 + f2 = fs/2 have mathematically tied pole
radii, so scipy's section order is decided by last-ulp rounding of numpy's (CPU-dispatched)
tan and abs; those files carry `section_order_tie: 1` and the test compares their sections as
an unordered set and skips zi (the response and outputs are checked as usual).
"""
import argparse
import os
import sys

import numpy as np
import scipy.signal as sig

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gen_dsp as G  # noqa: E402  (writer, tolerances, helpers)

SET = 'extra-filter'

CONFIG = dict(
    inputs=[  # (name, seed, n)
        ('a', 2024, 3000), ('b', 99, 1500), ('c', 5, 28), ('d', 31, 34)],
    designs=[  # (btype, Wn, fs, orders, input, full_output)
        ('lowpass', 3.0, 500.0, [5, 7], 'a', False),
        ('lowpass', 40.0, 1500.0, [1, 5, 7], 'b', False),
        ('lowpass', 1000.0, 4000.0, [3, 8], 'a', False),
        ('lowpass', 6.0, 2000.0, [8], 'c', True),        # n = 28 = padlen + 1
        ('highpass', 20.0, 4000.0, [5, 7], 'a', False),
        ('highpass', 0.5, 500.0, [2, 5], 'b', False),
        ('highpass', 240.0, 500.0, [7], 'b', False),
        ('bandpass', [10.0, 200.0], 500.0, [5, 7], 'a', False),
        ('bandpass', [20.0, 500.0], 1500.0, [2, 5, 7], 'b', True),
        ('bandpass', [30.0, 1500.0], 4000.0, [5, 8], 'a', False),
        ('bandpass', [20.0, 480.0], 1000.0, [4, 7], 'b', False),   # f1 + f2 = fs/2: tie
        ('bandpass', [1.0, 3.0], 1500.0, [5], 'd', True),         # n = 34 = padlen + 1
        ('bandstop', [48.0, 52.0], 4000.0, [5, 7], 'a', False),
        ('bandstop', [55.0, 65.0], 1500.0, [3, 5], 'b', False),
        ('bandstop', [100.0, 200.0], 500.0, [7], 'b', False),
    ],
    notches=[(60.0, 35.0, 1500.0, 'b'), (50.0, 10.0, 500.0, 'a'), (150.0, 50.0, 4000.0, 'a'),
             (240.0, 2.0, 500.0, 'b')],
    subset_edge=60, subset_stride=37, n_freqz=50,
)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('--out', required=True)
    args = ap.parse_args()
    out = args.out
    os.makedirs(out, exist_ok=True)
    C = CONFIG
    xs = {}
    for (name, seed, n) in C['inputs']:
        x = np.random.default_rng(seed).standard_normal(n)
        prod = 'numpy.random.default_rng(%d).standard_normal(%d)' % (seed, n)
        fn = G.write_case(out, 'extra_filter_in_%s.txt' % name, [
            ('set', SET), ('family', 'input'), ('case', 'extra_filter_in_%s' % name),
            ('description', 'filter test input, %d samples of standard normal noise' % n),
            ('produced_by', prod), ('seed', seed), ('n', n), ('layout', 'one value per line'),
            ('tolerance', 'exact (input data)')], matrix=x)
        xs[name] = (x, fn, prod)
    edge, stride, nf = C['subset_edge'], C['subset_stride'], C['n_freqz']

    for (btype, Wn, fs, orders, inp, full) in C['designs']:
        x, fn_in, x_prod = xs[inp]
        n = len(x)
        subset = np.array(sorted(set(range(0, min(edge, n))) | set(range(0, n, stride)) |
                                 set(range(max(n - edge, 0), n))))
        tie = (not np.isscalar(Wn)) and abs(Wn[0] + Wn[1] - fs / 2) <= 1e-12 * fs
        for N in orders:
            stem = 'extra_filter_butter_%s_N%d_fs%g_%s' % (btype, N, fs, G.band_str(Wn))
            wn_s = repr(Wn) if np.isscalar(Wn) else '[%r, %r]' % tuple(Wn)
            call = "scipy.signal.butter(%d, %s, btype='%s', fs=%r, output='sos')" % (N, wn_s, btype, fs)
            sos = sig.butter(N, Wn, btype=btype, fs=fs, output='sos')
            zi = sig.sosfilt_zi(sos)
            z, p, k = sig.butter(N, Wn, btype=btype, fs=fs, output='zpk')
            w, h = sig.sosfreqz(sos, worN=nf, fs=fs)
            pl = G.effective_padlen(sos)
            common = [('design', call), ('btype', btype), ('order', N), ('Wn_hz', G.band_str(Wn)),
                      ('fs', fs), ('n_sections', sos.shape[0])]
            G.write_case(out, stem + '.sos.txt', [
                ('set', SET), ('family', 'butter_sos'), ('case', stem + '.sos'),
                ('description', 'Butterworth SOS coefficients and sosfilt_zi, %s' % stem),
                ('produced_by', 'sos = %s; zi = scipy.signal.sosfilt_zi(sos)' % call)] + common + [
                ('zpk_gain', G.fnum(k)), ('max_pole_radius', G.fnum(np.max(np.abs(p)))),
                ('section_order_tie', int(tie)),
                ('columns', 'b0 b1 b2 a0 a1 a2 zi0 zi1'),
                ('layout', 'one row per line, one section per row, sections applied in row order'),
                ('tolerance', 'b, a, zi: 1e-9 normwise per section (zi: relative to max(1, max|r|)); '
                              'if section_order_tie, sections as an unordered set and zi not compared')],
                matrix=np.hstack([sos, zi]))
            G.write_case(out, stem + '.freqz.txt', [
                ('set', SET), ('family', 'sosfreqz'), ('case', stem + '.freqz'),
                ('description', 'frequency response of %s at %d frequencies' % (stem, nf)),
                ('produced_by', 'w, h = scipy.signal.sosfreqz(%s, worN=%d, fs=%r)' % (call, nf, fs))] + common + [
                ('columns', 'f_hz abs_H re_H im_H'), ('layout', 'one row per line'),
                ('tolerance', '1e-9 absolute on abs_H, re_H, im_H')],
                columns=[w, np.abs(h), h.real, h.imag])
            if n <= pl:
                continue
            y1 = sig.sosfilt(sos, x)
            y2 = sig.sosfiltfilt(sos, x)
            idx = np.arange(n) if full else subset
            G.write_case(out, stem + '.out.txt', [
                ('set', SET), ('family', 'sosfilt'), ('case', stem + '.out'),
                ('description', 'sosfilt and sosfiltfilt outputs of %s on %s' % (stem, fn_in)),
                ('produced_by', "y1 = scipy.signal.sosfilt(sos, x); y2 = scipy.signal.sosfiltfilt(sos, x) "
                                "(padtype='odd', padlen=None -> effective padlen %d); sos = %s" % (pl, call)),
                ('input', fn_in), ('input_produced_by', x_prod)] + common + [
                ('effective_padlen', pl),
                ('samples', 'all %d samples' % n if full else 'subset of the %d samples (column 0 is the index)' % n),
                ('columns', 'index sosfilt sosfiltfilt'), ('layout', 'one row per line'),
                ('tolerance', '1e-9 normwise per column')],
                columns=[idx, y1[idx], y2[idx]])

    for (w0, Q, fs, inp) in C['notches']:
        x, fn_in, x_prod = xs[inp]
        b, a = sig.iirnotch(w0, Q, fs=fs)
        stem = 'extra_filter_iirnotch_%gHz_Q%g_fs%g' % (w0, Q, fs)
        call = 'scipy.signal.iirnotch(%r, Q=%r, fs=%r)' % (w0, Q, fs)
        common = [('design', call), ('w0_hz', w0), ('Q', Q), ('fs', fs)]
        G.write_case(out, stem + '.ba.txt', [
            ('set', SET), ('family', 'iirnotch_ba'), ('case', stem + '.ba'),
            ('description', 'second-order IIR notch coefficients'), ('produced_by', 'b, a = ' + call)] + common + [
            ('layout', 'one row per line: row 0 = b0 b1 b2, row 1 = a0 a1 a2'),
            ('tolerance', '1e-13 normwise per row')], matrix=np.vstack([b, a]))
        G.write_case(out, stem + '.lfilter_zi.txt', [
            ('set', SET), ('family', 'lfilter_zi'), ('case', stem + '.lfilter_zi'),
            ('description', 'scipy.signal.lfilter_zi of the notch'),
            ('produced_by', 'scipy.signal.lfilter_zi(b, a) with b, a = ' + call)] + common + [
            ('layout', 'one value per line'), ('tolerance', '1e-12 normwise')], matrix=sig.lfilter_zi(b, a))
        w, h = sig.freqz(b, a, worN=nf, fs=fs)
        G.write_case(out, stem + '.freqz.txt', [
            ('set', SET), ('family', 'freqz'), ('case', stem + '.freqz'),
            ('description', 'frequency response of the notch at %d frequencies' % nf),
            ('produced_by', 'w, h = scipy.signal.freqz(b, a, worN=%d, fs=%r) with b, a = %s' % (nf, fs, call))] + common + [
            ('columns', 'f_hz abs_H re_H im_H'), ('layout', 'one row per line'),
            ('tolerance', '1e-12 absolute')], columns=[w, np.abs(h), h.real, h.imag])
        y = sig.lfilter(b, a, x)
        idx = np.arange(len(x))
        G.write_case(out, stem + '.lfilter.txt', [
            ('set', SET), ('family', 'lfilter'), ('case', stem + '.lfilter'),
            ('description', 'scipy.signal.lfilter output of the notch on %s (zero initial state)' % fn_in),
            ('produced_by', 'scipy.signal.lfilter(b, a, x) with b, a = ' + call), ('input', fn_in),
            ('input_produced_by', x_prod)] + common + [
            ('samples', 'all %d samples' % len(x)), ('columns', 'index value'), ('layout', 'one row per line'),
            ('tolerance', '1e-10 normwise')], columns=[idx, y])

    tot = sum(os.path.getsize(os.path.join(out, f)) for f in G.WRITTEN)
    print('gen_filter: %d files, %d bytes -> %s' % (len(G.WRITTEN), tot, out))


if __name__ == '__main__':
    main()
