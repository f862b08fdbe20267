#!/usr/bin/python3
"""Relative L2 error of a receiver's v_z after low-passing the computed and
the exact trace alike, to see which frequencies carry the error.

Usage: scripts/lowpass_error.py RUN_DIR [RUN_DIR ...]
RUN_DIR is a run's Output/Directory (its errors.csv, sph/receivers.csv and
analytic/receivers.csv are read); the window is the one of errors.csv. The
filter is exp(-(f / f_c)^4) on a 0.01 grid (both traces interpolated
linearly, zero-padded to twice their length so that the FFT's
periodicity does not wrap the trace's end onto its start), applied before
the window is cut. Rows: every method with its own trace (sph, fem;
sph_raw from sph/receivers_raw.csv; sph_vs_fem is left out); 2D runs: v_y.
"""
import csv
import sys
import numpy as np

CUTS = (float('inf'), 1.5, 1.0, 0.7, 0.5)


def trace(path, receiver, component):
    t, v = [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            if int(row['receiver']) == receiver:
                t.append(float(row['t']))
                v.append(float(row[component]))
    return np.array(t), np.array(v)


def lowpass(v, dt, fc):
    if not np.isfinite(fc):
        return v
    n = 2 * len(v)
    V = np.fft.rfft(v, n)
    f = np.fft.rfftfreq(n, dt)
    return np.fft.irfft(V * np.exp(-(f / fc) ** 4), n)[:len(v)]


TRACES = {'sph': 'sph/receivers.csv', 'sph_raw': 'sph/receivers_raw.csv',
          'fem': 'fem/receivers.csv'}


def main(dirs):
    print('run, method, receiver, ' + ', '.join('f_c %g' % c for c in CUTS))
    for d in dirs:
        with open(d + '/errors.csv') as f:
            rows = [r for r in csv.DictReader(f)
                    if r['component'] in ('vz', 'vy')]
        for r in rows:
            method, rec = r['method'], int(r['receiver'])
            if method not in TRACES:
                continue
            t_end = float(r['window_end'])
            tn, vn = trace('%s/%s' % (d, TRACES[method]), rec, r['component'])
            te, ve = trace(d + '/analytic/receivers.csv', rec, r['component'])
            grid = np.arange(0, max(tn[-1], te[-1]), 0.01)
            a0, b0 = np.interp(grid, tn, vn), np.interp(grid, te, ve)
            w = grid <= t_end
            errs = []
            for fc in CUTS:
                a, b = lowpass(a0, 0.01, fc), lowpass(b0, 0.01, fc)
                errs.append(np.sqrt(np.sum((a[w] - b[w]) ** 2) /
                                    np.sum(b[w] ** 2)))
            print('%s, %s, %d, ' % (d, method, rec) +
                  ', '.join('%.3g' % e for e in errs))


if __name__ == '__main__':
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
