#!/usr/bin/env bash
# Install what is missing, build, and run a scene (default prm/lamb_3d.prm).
# Usage: scripts/run.sh [SCENE.prm]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
"$root/scripts/setup.sh"
scene=$(realpath "${1:-$root/prm/lamb_3d.prm}")
# Output/Directory is relative to the working directory: run from the
# repository root, so the default scene writes output/lamb_3d/ there.
cd "$root"
echo "== running $scene"
"$root/build/elastosph" "$scene"
