#!/usr/bin/python3
"""Overlay the vertical surface velocity of every method at each receiver.

Usage: plot_traces.py OUTPUT_DIR [PNG] [--methods sph,fem]
Reads OUTPUT_DIR/{sph/receivers.csv, sph/receivers_raw.csv, fem/receivers.csv,
analytic/receivers.csv} (those that exist; with --methods only those methods'
files, so that an earlier run's results in the same directory are not
overlaid) and writes OUTPUT_DIR/comparison.png.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    series = {}
    with open(path) as f:
        rows = list(csv.DictReader(f))
    vert = "vz" if "vz" in rows[0] else "vy"
    for r in rows:
        series.setdefault(int(r["receiver"]), ([], []))
        series[int(r["receiver"])][0].append(float(r["t"]))
        series[int(r["receiver"])][1].append(float(r[vert]))
    pos = {}
    for r in rows:
        pos[int(r["receiver"])] = tuple(
            float(r[k]) for k in ("x", "y", "z") if k in r)
    return series, pos, vert


def main():
    args = sys.argv[1:]
    methods = None
    if "--methods" in args:
        i = args.index("--methods")
        methods = set(args[i + 1].split(","))
        del args[i:i + 2]
    out = args[0]
    png = args[1] if len(args) > 1 else os.path.join(out, "comparison.png")
    sources = [("analytic", "analytic/receivers.csv", "k-", 2.0),
               ("SPH sharpened", "sph/receivers.csv", "C0-", 1.2),
               ("SPH raw", "sph/receivers_raw.csv", "C0--", 1.0),
               ("FEM", "fem/receivers.csv", "C3-", 1.2)]
    sharp = os.path.join(out, "sph/receivers.csv")
    raw = os.path.join(out, "sph/receivers_raw.csv")
    if os.path.exists(sharp) and os.path.exists(raw) and \
            open(sharp).read() == open(raw).read():
        # No deconvolution: one SPH curve.
        sources = [("SPH" if n == "SPH sharpened" else n, p, st, lw)
                   for n, p, st, lw in sources if n != "SPH raw"]
    if methods is not None:
        sources = [src for src in sources
                   if src[1].split("/")[0] in methods | {"analytic"}]
    data = [(n, read(os.path.join(out, p)), st, lw)
            for n, p, st, lw in sources if os.path.exists(os.path.join(out, p))]
    if not data:
        return 1
    receivers = sorted(data[0][1][0].keys())
    fig, axes = plt.subplots(len(receivers), 1, figsize=(7, 2.6 * len(receivers)),
                             squeeze=False)
    for ax, r in zip(axes[:, 0], receivers):
        for name, (series, pos, vert), style, lw in data:
            if r in series:
                ax.plot(series[r][0], series[r][1], style, lw=lw, label=name)
        ax.set_title("receiver %d at %s" % (r, data[0][1][1][r]))
        ax.set_xlabel("t")
        ax.set_ylabel(data[0][1][2])
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
