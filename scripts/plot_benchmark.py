#!/usr/bin/python3
"""Error against run time of a benchmark sweep (elastosph --benchmark).

Usage: plot_benchmark.py TABLE.csv [PNG]
One log-log panel per error column (v_z relative L2 error at the first
receiver, the largest at the others, and the SW4 surface measure when the
table has it), one curve per method/variant (series with one point are
markers), the Pareto front of all runs (lowest error for at most that much
time) drawn as a grey step line.
"""
import csv
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(text):
    try:
        x = float(text)
    except ValueError:
        return math.nan
    return x


def pareto(points):
    """Points (time, error) not dominated by a faster and more accurate one."""
    front, best = [], math.inf
    for t, e in sorted(points):
        if e < best:
            front.append((t, e))
            best = e
    return front


def main():
    table = sys.argv[1]
    png = sys.argv[2] if len(sys.argv) > 2 else table.rsplit(".", 1)[0] + ".png"
    with open(table) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    columns = [("err_centre", "v_z error, first receiver"),
               ("err_outside", "v_z error, other receivers (max)")]
    columns += [(k, "SW4 surface errInf/solInf, t = " + k[len("surface_err_t"):])
                for k in (rows[0].keys() if rows else [])
                if k.startswith("surface_err_t")]
    fig, axes = plt.subplots(1, len(columns), figsize=(6 * len(columns), 5),
                             squeeze=False)
    for ax, (column, title) in zip(axes[0], columns):
        series = {}
        for r in rows:
            t, e = number(r["total_s"]), number(r[column])
            if math.isfinite(t) and math.isfinite(e) and t > 0 and e > 0:
                label = r["method"] + " " + r["variant"]
                series.setdefault(label, []).append(
                    (t, e, number(r["spacing_or_cell"])))
        everything = []
        colours = plt.get_cmap("tab20").colors
        for number_, (label, pts) in enumerate(sorted(series.items())):
            pts.sort()
            ts = [p[0] for p in pts]
            es = [p[1] for p in pts]
            everything += [(p[0], p[1]) for p in pts]
            # FEM dashed with squares, SPH solid with circles; single
            # points (ablations) as triangles.
            fem = label.startswith("fem")
            style = ("s--" if fem else "o-") if len(pts) > 1 else "^"
            ax.loglog(ts, es, style, label=label, markersize=5,
                      color=colours[number_ % len(colours)])
            for p in pts:
                ax.annotate("%g" % p[2], (p[0], p[1]), fontsize=6,
                            textcoords="offset points", xytext=(3, 3))
        front = pareto(everything)
        if front:
            ax.step([p[0] for p in front], [p[1] for p in front], where="post",
                    color="grey", linewidth=6, alpha=0.3, label="Pareto front")
        ax.set_xlabel("total run time [s] (set-up + stepping + output)")
        ax.set_ylabel("relative error")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(table.rsplit("/", 1)[-1] + " (labels: spacing or cell size)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


if __name__ == "__main__":
    main()
