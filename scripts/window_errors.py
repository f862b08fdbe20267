#!/usr/bin/env python3
"""Relative L2 error of v_z over [0, T] for several T, from finished runs.

Usage: scripts/window_errors.py [--method sph] [--ends 2.9,4.5,6]
                               [--spacings 0.5,0.25,0.125] RUN_DIR...

Each RUN_DIR is a run's output directory (for a sweep:
<Work directory>/<configuration>), holding analytic/receivers.csv (the exact
trace) and <method>/receivers.csv. The computed trace is resampled to the
exact trace's times by cubic Lagrange interpolation through the four
nearest samples (held constant outside its time range) and the error
integrated by the trapezoidal rule, as the program does
(source/analysis/lamb_reference.cc, error_measures.cc); with the runs of a
refinement series in order, the observed orders log(e_coarse / e_fine) /
log(r_coarse / r_fine) between consecutive runs follow each row, r from
--spacings (spacings or cell sizes; halving when not given)
(doc/benchmarks.md, "The Lamb scene over the whole trace"). 2D runs: v_y.
"""
import argparse
import csv
import math
import sys

import numpy as np

# numpy 2 renamed trapz
trapezoid = getattr(np, "trapezoid", None) or np.trapz


def read(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    vertical = "vz" if rows and "vz" in rows[0] else "vy"
    traces = {}
    for r in rows:
        traces.setdefault(int(r["receiver"]), []).append(
            (float(r["t"]), float(r[vertical])))
    return {k: np.array(v) for k, v in traces.items()}


def resample(t, y, times):
    """Cubic Lagrange through the four samples around each time."""
    out = np.empty_like(times)
    for n, s in enumerate(np.clip(times, t[0], t[-1])):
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
    p.add_argument("--spacings", default="",
                   help="the runs' spacings or cell sizes, comma separated "
                   "(default: each run halves the last)")
    p.add_argument("runs", nargs="+")
    args = p.parse_args()
    ends = [float(x) for x in args.ends.split(",")]
    spacings = ([float(x) for x in args.spacings.split(",")]
                if args.spacings else [0.5 ** i for i in range(len(args.runs))])
    if len(spacings) != len(args.runs):
        sys.exit("window_errors.py: --spacings needs one value per run")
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
                errors.append(math.sqrt(
                    trapezoid((num - ex[:, 1]) ** 2, ex[:, 0]) /
                    trapezoid(ex[:, 1] ** 2, ex[:, 0])))
            orders = [math.log(errors[i] / errors[i + 1]) /
                      math.log(spacings[i] / spacings[i + 1])
                      for i in range(len(errors) - 1)]
            print(f"  r{r}: " + " ".join(f"{e:.5f}" for e in errors) +
                  ("  orders " + " ".join(f"{o:.2f}" for o in orders)
                   if orders else ""))


if __name__ == "__main__":
    main()
