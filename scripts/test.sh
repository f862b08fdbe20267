#!/usr/bin/env bash
# Install what is missing, build, check formatting, and run the whole test
# suite (unit, command-line and regression tests) with ctest.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
echo "== checking clang-format"
cd "$root"
# -Werror: any problem (an unformatted file, a missing clang-format, a
# style file it cannot read) fails the step instead of counting as none.
files=$(git ls-files '*.h' '*.cc')
[ -n "$files" ] || { echo "== no sources found by git ls-files"; exit 1; }
if ! report=$(echo "$files" | xargs clang-format --dry-run -Werror 2>&1); then
  echo "$report" | grep "warning:\|error:" | cut -d: -f1 | sort -u || true
  echo "$report" | grep -v "warning:\|error:" | head -5 || true
  echo "== formatting check failed: run 'clang-format -i' on the files above"
  exit 1
fi
echo "== running tests"
cd "$root/build"
# The long runs (StabilitySlow*, DampingLayerSlow*: minutes) run with
# ELASTOSPH_ALL_TESTS=1.
exclude=(-E '^(StabilitySlow|DampingLayerSlow)')
[ "${ELASTOSPH_ALL_TESTS:-0}" = "1" ] && exclude=()
ctest --output-on-failure -j "$(nproc)" "${exclude[@]}" ${CTEST_ARGS:-}
