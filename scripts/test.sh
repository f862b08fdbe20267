#!/usr/bin/env bash
# Install what is missing, build, check formatting, and run the whole test
# suite (unit, command-line and regression tests) with ctest.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
echo "== checking clang-format"
cd "$root"
unformatted=$(git ls-files '*.h' '*.cc' | xargs clang-format --dry-run 2>&1 | grep -c "warning:" || true)
if [ "$unformatted" != "0" ]; then
  git ls-files '*.h' '*.cc' | xargs clang-format --dry-run 2>&1 | grep "warning:" | cut -d: -f1 | sort -u
  echo "== $unformatted formatting problems: run 'clang-format -i' on the files above"
  exit 1
fi
echo "== running tests"
cd "$root/build"
# The long runs (StabilitySlow*, DampingLayerSlow*: minutes) run with
# ELASTOSPH_ALL_TESTS=1.
exclude=(-E '^(StabilitySlow|DampingLayerSlow)')
[ "${ELASTOSPH_ALL_TESTS:-0}" = "1" ] && exclude=()
ctest --output-on-failure -j "$(nproc)" "${exclude[@]}" ${CTEST_ARGS:-}
