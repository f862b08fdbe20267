#!/usr/bin/python3
"""Relative L2 error of a receiver's v_z after low-passing the computed and
the exact trace alike, to see which frequencies carry the error.

Usage: scripts/lowpass_error.py RUN_DIR [RUN_DIR ...]
RUN_DIR is a run's Output/Directory (its errors.csv, sph/receivers.csv and
analytic/receivers.csv are read); the window is the one of errors.csv. The
filter is exp(-(f / f_c)^4) on a 0.01 grid (both traces interpolated
linearly), applied before the window is cut.
"""
import csv
import sys
import numpy as np

CUTS = (float('inf'), 1.5, 1.0, 0.7, 0.5)


def trace(path, receiver):
    t, v = [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            if int(row['receiver']) == receiver:
                t.append(float(row['t']))
                v.append(float(row['vz']))
    return np.array(t), np.array(v)


def lowpass(v, dt, fc):
    if not np.isfinite(fc):
        return v
    V = np.fft.rfft(v)
    f = np.fft.rfftfreq(len(v), dt)
    return np.fft.irfft(V * np.exp(-(f / fc) ** 4), len(v))


def main(dirs):
    print('run, receiver, ' + ', '.join('f_c %g' % c for c in CUTS))
    for d in dirs:
        method = 'sph'
        with open(d + '/errors.csv') as f:
            rows = [r for r in csv.DictReader(f) if r['component'] == 'vz']
        for r in rows:
            method, rec = r['method'], int(r['receiver'])
            t_end = float(r['window_end'])
            tn, vn = trace('%s/%s/receivers.csv' % (d, method), rec)
            te, ve = trace(d + '/analytic/receivers.csv', rec)
            grid = np.arange(0, max(tn[-1], te[-1]), 0.01)
            a0, b0 = np.interp(grid, tn, vn), np.interp(grid, te, ve)
            w = grid <= t_end
            errs = []
            for fc in CUTS:
                a, b = lowpass(a0, 0.01, fc), lowpass(b0, 0.01, fc)
                errs.append(np.sqrt(np.sum((a[w] - b[w]) ** 2) /
                                    np.sum(b[w] ** 2)))
            print('%s, %d, ' % (d, rec) + ', '.join('%.3g' % e for e in errs))


if __name__ == '__main__':
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
