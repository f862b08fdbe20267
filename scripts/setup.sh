#!/usr/bin/env bash
# Shared set-up of scripts/run.sh and scripts/test.sh: install the Debian
# packages that are missing (nothing when all are there), then configure and
# build into build/. Idempotent.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

packages=(build-essential cmake libdeal.ii-dev libeigen3-dev libhdf5-dev
          libgtest-dev googletest libbenchmark-dev ccache
          clang-format python3-matplotlib python3-scipy openmpi-bin zlib1g-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" \
    || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc)
cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE=Release > "$root/build.log" 2>&1 \
  || { cat "$root/build.log"; echo "== configure failed"; exit 1; }
echo "== building with $jobs jobs (log: build.log)"
cmake --build "$root/build" -j "$jobs" >> "$root/build.log" 2>&1 \
  || { tail -n 60 "$root/build.log"; echo "== build failed"; exit 1; }
