#!/usr/bin/env bash
# Regenerate the figures and error tables of doc/validation.md, the
# reference plot of doc/analytic.md and the dispersion plot of
# doc/stability.md.
# Usage: scripts/make_figures.sh   (after scripts/run.sh or a build)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bin="$root/build/elastosph"
out="$root/output/figures"
mkdir -p "$root/doc/figures"
run() { # name, base scene, extra set lines
  local name=$1 base=$2 extra=$3
  { cat "$root/prm/$base"; printf '%b\nsubsection Output\n set Directory = %s\nend\n' "$extra" "$out/$name"; } \
    | "$bin" - > "$out/$name.log"
  cp "$out/$name/comparison.png" "$root/doc/figures/$name.png"
  echo "== $name"; cat "$out/$name/errors.csv"
}
mkdir -p "$out"
run paper_filter01 lamb_3d_paper.prm ""
run paper_filter05 lamb_3d_paper.prm "subsection SPH\n set Filter coefficient = 0.5\nend"
run default_05 lamb_3d.prm ""
run default_025_c6 lamb_3d.prm "subsection SPH\n set Particle spacing = 0.25\n set Smoothing length = 0.25\nend\nsubsection Surface load\n set Time function = c6 bump\nend"
run consistent_05 lamb_3d.prm "subsection SPH\n set Scheme = consistent\nend"
run consistent_025_c6 lamb_3d.prm "subsection SPH\n set Scheme = consistent\n set Particle spacing = 0.25\n set Smoothing length = 0.25\nend\nsubsection Surface load\n set Time function = c6 bump\nend"
run compare_sph_fem lamb_3d_compare.prm ""
# The exact reference alone (doc/analytic.md).
"$root/build/elastosph-lamb" --receiver 0,0 --t0 0 --t1 8 --n 801 > "$out/ref_centre.csv"
"$root/build/elastosph-lamb" --receiver 2,0 --t0 0 --t1 8 --n 801 > "$out/ref_outside.csv"
/usr/bin/python3 "$root/scripts/plot_reference.py" "$out/ref_centre.csv" \
  "$out/ref_outside.csv" "$root/doc/figures/lamb_reference.png"
# Dispersion of the paper's settings, the consistent and the default
# scheme next to lumped FEM Q1/Q2 (doc/stability.md): the analyser's lattice
# symbols (the default scheme's 3D box spectra take about 6 minutes).
analyze() { # name, base scene, extra set lines
  { cat "$root/prm/$2"
    printf '%b\nsubsection Output\n set Directory = %s\nend\n' "$3" "$out/analysis_$1"; } \
    | "$bin" --analyze - > "$out/analysis_$1.log"
}
analyze paper lamb_3d_paper.prm ""
analyze consistent lamb_3d.prm "subsection SPH\n set Scheme = consistent\nend"
analyze default lamb_3d.prm ""
/usr/bin/python3 "$root/scripts/plot_dispersion.py" \
  "$out/analysis_paper/analysis/dispersion.csv" \
  "$out/analysis_consistent/analysis/dispersion.csv" \
  "$out/analysis_default/analysis/dispersion.csv" "$root/doc/figures/dispersion.png"
