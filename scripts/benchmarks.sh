#!/usr/bin/env bash
# Regenerate every benchmark table and plot of doc/benchmarks.md (issue 7):
# the micro-benchmarks (Google Benchmark: SPH and FEM operators next to a
# STREAM triad and an FMA peak measured in the same binary) and the run
# time against error sweeps on both Lamb scenes.
#
# Usage: scripts/benchmarks.sh [micro|sweeps|all] (default all)
# Writes doc/benchmarks/micro_sph.txt and micro_fem.txt (the raw Google
# Benchmark output the tables of doc/benchmarks.md are read from; not kept
# in the repository) and the sweeps' {csv,md,png} for every sweep file of
# prm/benchmarks/ (lamb_3d, lamb_3d_fine, lamb_3d_layer, lamb_3d_layer_fine,
# lamb_3d_point). The sweeps take about an hour on 2 cores.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
what=${1:-all}
"$root/scripts/setup.sh"
cd "$root"
mkdir -p doc/benchmarks
if [ "$what" = micro ] || [ "$what" = all ]; then
  for b in sph fem; do
    exe=build/tests/benchmarks/elastosph_bench_$b
    if [ -x "$exe" ]; then
      echo "== micro-benchmarks: $exe"
      "$exe" --benchmark_min_time=0.3 | tee "doc/benchmarks/micro_$b.txt"
    else
      echo "== $exe not built (Google Benchmark missing?): skipped"
    fi
  done
fi
if [ "$what" = sweeps ] || [ "$what" = all ]; then
  for sweep in prm/benchmarks/*.prm; do
    echo "== sweep $sweep"
    build/elastosph --benchmark "$sweep"
  done
fi
