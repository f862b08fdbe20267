#!/usr/bin/env bash
# The stability map of issue 6 (doc/stability.md): `elastosph --analyze` on
# Lamb-like boxes (top free, other faces transmitting) over Poisson ratio,
# h / spacing, kernel, filter coefficient and particle jitter
# (Geometry / Particle jitter, a fraction of the spacing). Each call gives
# the lattice symbol (sph, fem_q1, fem_q2), the spectra of a 7^dim box with
# all faces free and with the scene's faces (free top, transmitting rest),
# and runs of the real time stepping on both boxes at 0.5, 0.95 and 1.05 of
# the solver's bound (stable / GROWS and the amplitude growth rate).
#
# Usage: [SCHEME=paper|consistent] scripts/stability_map.sh MODE [OUTPUT_DIR]
#   quick (default): both schemes (or the one of SCHEME), about 30 min on
#     one core:
#     paper, 2D: Poisson ratio x h/s x kernel at filter 0.1, jitter 0; the
#         filters 0 and 0.5 and the jitters 0.1 and 0.3 over h/s x kernel
#         at nu = 0.25;
#     paper, 3D: one parameter at a time around nu 0.25, h = s, cubic,
#         filter 0.1, jitter 0 (nu 0, 0.49; h/s 1.5, 2; each kernel;
#         filter 0, 0.5; jitter 0.3);
#     consistent, 2D: Poisson ratio x h/s (cubic), each kernel, filters 0.1
#         and 0.5, jitters 0.1 and 0.3 around nu 0.25, h = s, filter 0;
#     consistent, 3D: the default, nu 0.49, jitter 0.3.
#   full: the full grid nu x h/s x kernel x filter x jitter (720 settings
#     per dimension and scheme) in 2D and 3D for each scheme (3D: days)
#   one OUTPUT_DIR DIM NU H_RATIO 'KERNEL' FILTER [JITTER]: a single setting
#   summary [OUTPUT_DIR]: markdown tables of the CSVs (for doc/stability.md)
# Writes OUTPUT_DIR/map_spectra.csv and OUTPUT_DIR/map_runs.csv (default
# output/stability_map), one row per analysed row, prefixed by the setting;
# rows are appended (remove the folder for a fresh map). The kernel
# correction and the other corrections are the scheme's defaults; the Gamma
# terms (boundary), corrections and dashpots are separated in the columns
# lattice (interior only), free box (boundary terms) and scene box (with
# dashpots).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
mode=${1:-quick}
out=${2:-$root/output/stability_map}
bin=${ELASTOSPH:-$root/build/elastosph}
mkdir -p "$out"
spectra=$out/map_spectra.csv
runs=$out/map_runs.csv
prefix="scheme,dim,poisson,h_ratio,kernel,filter,jitter"
headers() { # start the CSVs unless they exist (not in summary mode)
  [ -f "$spectra" ] && [ -f "$runs" ] && return 0
  echo "$prefix,method,max_eigenvalue,dt_max,growing_modes,max_growth_rate" \
    >"$spectra"
  echo "$prefix,case,dt_fraction,dt,dt_bound,filter_run,steps,growth_rate,amplification,stable" \
    >"$runs"
}

# lambda for mu = 1 and Poisson ratio nu: 2 nu / (1 - 2 nu).
lame_lambda() { awk -v nu="$1" 'BEGIN { printf "%.10g", 2 * nu / (1 - 2 * nu) }'; }

analyse() { # dim nu ratio kernel filter [jitter]
  local dim=$1 nu=$2 ratio=$3 kernel=$4 filter=$5 jitter=${6:-0}
  local dir
  dir=$(mktemp -d "$out/run.XXXXXX")
  local h
  h=$(awk -v r="$ratio" 'BEGIN { printf "%.10g", 0.5 * r }')
  local geometry boundaries sph_extra
  if [ "$scheme" != paper ]; then
    sph_extra=" set Scheme = $scheme"
  else
    # Enough virtual layers for complete Shepard sums (at most 4).
    sph_extra=" set Scheme = paper
 set Virtual layers = $(awk -v r="$ratio" -v k="$kernel" 'BEGIN {
      q = (k == "quintic spline") ? 3 : 2; n = int(q * r - 1e-9) + 1;
      if (n < 2) n = 2; if (n > 4) n = 4; print n }')"
  fi
  if [ "$dim" = 3 ]; then
    geometry=" set Lower corner = -3.5, -3.5, -7
 set Upper corner = 3.5, 3.5, 0"
    boundaries=" set Free = 5
 set Transmitting = 0, 1, 2, 3, 4"
  else
    geometry=" set Lower corner = -3.5, -7
 set Upper corner = 3.5, 0"
    boundaries=" set Free = 3
 set Transmitting = 0, 1, 2"
  fi
  cat >"$dir/scene.prm" <<EOF
set Dimension = $dim
subsection Material
 set Density = 1
 set Lame lambda = $(lame_lambda "$nu")
 set Lame mu = 1
end
subsection Geometry
$geometry
 set Particle jitter = $jitter
end
subsection Boundary conditions
$boundaries
end
subsection Surface load
 set Boundary id = -1
 set Center = $([ "$dim" = 3 ] && echo "0, 0, 0" || echo "0, 0")
end
subsection Receivers
 set Points =
end
subsection SPH
 set Particle spacing = 0.5
 set Smoothing length = $h
 set Kernel = $kernel
 set Filter coefficient = $filter
$sph_extra
end
subsection Output
 set Directory = $dir
end
EOF
  local tag="$scheme,$dim,$nu,$ratio,$kernel,$filter,$jitter"
  if "$bin" --analyze "$dir/scene.prm" >"$dir/log.txt" 2>&1; then
    tail -n +2 "$dir/analysis/stability.csv" | sed "s/^/$tag,/" >>"$spectra"
    tail -n +2 "$dir/analysis/box_runs.csv" | sed "s/^/$tag,/" >>"$runs"
    rm -rf "$dir"
  else
    echo "$tag,failed,,,," >>"$spectra"
    echo "$tag,failed,,,,,,,," >>"$runs"
    echo "failed: $tag (log in $dir/log.txt)" >&2
  fi
  echo "done: $tag" >&2
}

poissons="0 0.25 0.4 0.45 0.49"
ratios="1.0 1.2 1.5 2.0"
kernels="cubic_spline quintic_spline wendland_c2 wendland_c4"
filters="0 0.1 0.5"
jitters="0 0.1 0.3"
kernel_name() { echo "$1" | tr '_' ' '; }

grid() { # dim: everything
  for nu in $poissons; do
    for r in $ratios; do
      for k in $kernels; do
        for f in $filters; do
          for j in $jitters; do
            analyse "$1" "$nu" "$r" "$(kernel_name "$k")" "$f" "$j"
          done
        done
      done
    done
  done
}

grid_quick() { # dim: nu x h x kernel at the paper's filter, then the
  # filter (which only changes the runs) and the jitter over h x kernel at
  # nu = 0.25
  for nu in $poissons; do
    for r in $ratios; do
      for k in $kernels; do
        analyse "$1" "$nu" "$r" "$(kernel_name "$k")" 0.1
      done
    done
  done
  for r in $ratios; do
    for k in $kernels; do
      for f in 0 0.5; do
        analyse "$1" 0.25 "$r" "$(kernel_name "$k")" "$f"
      done
      for j in 0.1 0.3; do
        analyse "$1" 0.25 "$r" "$(kernel_name "$k")" 0.1 "$j"
      done
    done
  done
}

one_at_a_time() { # dim filter nus ratios kernels filters jitters: vary
  # one parameter at a time around nu 0.25, h = s, cubic, FILTER, jitter 0
  local dim=$1 f0=$2 nu r k f j
  analyse "$dim" 0.25 1.0 "cubic spline" "$f0"
  for nu in $3; do analyse "$dim" "$nu" 1.0 "cubic spline" "$f0"; done
  for r in $4; do analyse "$dim" 0.25 "$r" "cubic spline" "$f0"; done
  for k in $5; do analyse "$dim" 0.25 1.0 "$(kernel_name "$k")" "$f0"; done
  for f in $6; do analyse "$dim" 0.25 1.0 "cubic spline" "$f"; done
  for j in $7; do analyse "$dim" 0.25 1.0 "cubic spline" "$f0" "$j"; done
}

quick() { # the quick map of the scheme $scheme
  if [ "$scheme" = paper ]; then
    grid_quick 2
    one_at_a_time 3 0.1 "0 0.49" "1.5 2.0" \
      "quintic_spline wendland_c2 wendland_c4" "0 0.5" "0.3"
  else
    for nu in $poissons; do
      for r in $ratios; do analyse 2 "$nu" "$r" "cubic spline" 0; done
    done
    one_at_a_time 2 0 "" "" "quintic_spline wendland_c2 wendland_c4" \
      "0.1 0.5" "0.1 0.3"
    one_at_a_time 3 0 "0.49" "" "" "" "0.3"
  fi
}

summary() { # markdown tables of the map CSVs in $out
  python3 - "$spectra" "$runs" <<'PY'
import csv, sys
from collections import defaultdict
spec = defaultdict(dict)
for r in csv.DictReader(open(sys.argv[1])):
    if r["method"] == "failed":
        continue
    # The spectra do not depend on the filter (only the runs do).
    key = (r["scheme"], r["dim"], r["poisson"], r["h_ratio"], r["kernel"],
           r["jitter"])
    spec[key][r["method"]] = r
runs = defaultdict(dict)
for r in csv.DictReader(open(sys.argv[2])):
    if r["case"] == "failed":
        continue
    key = (r["scheme"], r["dim"], r["poisson"], r["h_ratio"], r["kernel"],
           r["jitter"], r["filter"])
    runs[key][(r["case"], r["dt_fraction"])] = r
def g(x, f="{:.3g}"):
    return f.format(float(x))
print("| scheme | dim | nu | h/s | kernel | jitter | lattice dt_max | "
      "lattice growing (rate) | free box growing (rate) | scene box growing "
      "(rate) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for key in sorted(spec):
    s = spec[key]
    cells = list(key)
    cells.append(g(s["sph"]["dt_max"]))
    for m in ("sph", "sph_box_free", "sph_box_scene"):
        cells.append("%s (%s)" % (s[m]["growing_modes"],
                                   g(s[m]["max_growth_rate"])))
    print("| " + " | ".join(cells) + " |")
print()
print("| scheme | dim | nu | h/s | kernel | jitter | filter | free 0.5 | "
      "free 0.95 | scene 0.5 | scene 0.95 | scene 1.05 |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|")
for key in sorted(runs):
    r = runs[key]
    cells = list(key)
    for c in (("free", "0.5"), ("free", "0.95"), ("scene", "0.5"),
              ("scene", "0.95"), ("scene", "1.05")):
        x = r.get(c)
        cells.append("-" if x is None else
                     ("ok " if x["stable"] == "1" else "GROWS ") +
                     g(x["growth_rate"], "{:.2g}"))
    print("| " + " | ".join(cells) + " |")
PY
}

case "$mode" in
  quick) headers; for scheme in ${SCHEME:-paper consistent}; do quick; done ;;
  full)
    headers
    for scheme in ${SCHEME:-paper consistent}; do grid 2; grid 3; done
    ;;
  one) shift 2; headers; scheme=${SCHEME:-paper}; analyse "$@" ;;
  summary) summary; exit 0 ;;
  *) echo "usage: $0 [quick|full] [OUTPUT_DIR]" >&2; exit 2 ;;
esac
echo "wrote $spectra and $runs" >&2
