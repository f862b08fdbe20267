#!/usr/bin/env python3
"""Relative L2 error of v_z over [0, T] for several T, from finished runs.

Usage: scripts/window_errors.py [--method sph] [--ends 2.9,4.5,6] RUN_DIR...

Each RUN_DIR is a run's output directory (for a sweep:
<Work directory>/<configuration>), holding analytic/receivers.csv (the exact
trace) and <method>/receivers.csv. The computed trace is resampled to the
exact trace's times by cubic Lagrange interpolation through the four
nearest samples, as the program does (source/analysis/lamb_reference.cc);
with the runs of a refinement series in order, the observed orders
log2(e_coarse / e_fine) between consecutive runs follow each row
(doc/benchmarks.md, "The Lamb scene over the whole trace").
"""
import argparse
import csv
import math
import sys

import numpy as np


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    traces = {}
    for r in rows:
        traces.setdefault(int(r["receiver"]), []).append(
            (float(r["t"]), float(r["vz"])))
    return {k: np.array(v) for k, v in traces.items()}


def resample(t, y, times):
    """Cubic Lagrange through the four samples around each time."""
    out = np.empty_like(times)
    for n, s in enumerate(times):
        i = int(np.clip(np.searchsorted(t, s) - 2, 0, len(t) - 4))
        tt, yy = t[i:i + 4], y[i:i + 4]
        v = 0.0
        for a in range(4):
            w = 1.0
            for b in range(4):
                if b != a:
                    w *= (s - tt[b]) / (tt[a] - tt[b])
            v += w * yy[a]
        out[n] = v
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--method", default="sph")
    p.add_argument("--ends", default="2.9,4.5,6",
                   help="window ends T, comma separated")
    p.add_argument("runs", nargs="+")
    args = p.parse_args()
    ends = [float(x) for x in args.ends.split(",")]
    data = []
    for d in args.runs:
        try:
            data.append((read(d + "/analytic/receivers.csv"),
                         read(d + "/" + args.method + "/receivers.csv")))
        except (OSError, KeyError) as e:
            sys.exit(f"window_errors.py: cannot read the traces of '{d}': {e}")
    for T in ends:
        print(f"window [0, {T}]")
        for r in sorted(data[0][0]):
            errors = []
            for exact, computed in data:
                ex = exact[r][exact[r][:, 0] <= T + 1e-9]
                c = computed[r]
                num = resample(c[:, 0], c[:, 1], ex[:, 0])
                errors.append(math.sqrt(np.sum((num - ex[:, 1]) ** 2) /
                                        np.sum(ex[:, 1] ** 2)))
            orders = [math.log2(errors[i] / errors[i + 1])
                      for i in range(len(errors) - 1)]
            print(f"  r{r}: " + " ".join(f"{e:.5f}" for e in errors) +
                  ("  orders " + " ".join(f"{o:.2f}" for o in orders)
                   if orders else ""))


if __name__ == "__main__":
    main()
