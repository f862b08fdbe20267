#!/usr/bin/python3
"""Plot the relative phase-velocity error against particles per wavelength
of the SPH lattice symbols (paper, consistent and the default summation-by-
parts scheme) next to lumped FEM Q1 and Q2, from the analyser's
dispersion.csv (elastosph --analyze).

Usage: plot_dispersion.py PAPER.csv CONSISTENT.csv DEFAULT.csv PNG
(fem_q1 / fem_q2 are taken from the first file; they do not depend on the
SPH scheme.)
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    with open(path) as f:
        return list(csv.DictReader(f))


paper, consistent, default = (read(sys.argv[1]), read(sys.argv[2]),
                              read(sys.argv[3]))
dim3 = any(r["direction"] == "111" for r in paper)
directions = ["100", "111"] if dim3 else ["10", "11"]
curves = [("SPH paper", paper, "sph", "C3-o"),
          ("SPH consistent", consistent, "sph", "C0-s"),
          ("SPH summation by parts (default)", default, "sph", "C1-D"),
          ("FEM Q1 (lumped)", paper, "fem_q1", "k--^"),
          ("FEM Q2 (lumped)", paper, "fem_q2", "C2-.v")]
fig, axes = plt.subplots(2, 2, figsize=(9, 7), sharex=True)
for row, wave in enumerate(["P", "S"]):
    for col, direction in enumerate(directions):
        ax = axes[row][col]
        for label, rows, method, style in curves:
            pts = sorted((float(r["particles_per_wavelength"]),
                          100 * float(r["rel_error"])) for r in rows
                         if r["method"] == method and r["wave"] == wave
                         and r["direction"] == direction)
            if not pts:
                continue
            x = [p[0] for p in pts]
            y = [max(abs(p[1]), 1e-4) for p in pts]
            line, = ax.plot(x, y, style, label=label, ms=5, mfc="none")
            # Filled markers: too fast; open: too slow.
            ax.plot([a for a, p in zip(x, pts) if p[1] > 0],
                    [b for b, p in zip(y, pts) if p[1] > 0],
                    style[-1], color=line.get_color(), ms=5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks([2, 3, 4, 6, 10, 20, 40])
        ax.set_xticklabels(["2", "3", "4", "6", "10", "20", "40"])
        ax.set_title("%s wave along [%s]" % (wave, direction))
        ax.set_xlabel("particles (nodes) per wavelength")
        ax.set_ylabel("|phase velocity error| (%)")
        ax.grid(alpha=0.3, which="both")
axes[0][0].legend(fontsize=8)
fig.suptitle("Dispersion of the lattice symbols (paper / consistent: h = s, "
             "cubic spline; Q2 nodes at s); filled marker: too fast, open: "
             "too slow",
             fontsize=10)
fig.tight_layout()
fig.savefig(sys.argv[4], dpi=110)
