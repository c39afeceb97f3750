#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the main job on the reference example: the bounds
# report, the disturbance sets, the exact sets with their certificates, the seven
# controllers from the trajectory start with their run certificates, and the proof checker. Reports go to stdout; JSON results to ./out (override with TUBECERT_OUT).
# Exit status: non-zero when any step fails or any certificate fails.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
build="${TUBECERT_BUILD_DIR:-$here/build}"
problem="${1:-$here/examples/reference.yaml}"
out="${TUBECERT_OUT:-$here/out}"
mkdir -p "$out"
tc="$build/tubecert"

for cmd in bounds disturbance sets simulate proofs-check; do
  echo "==================== tubecert $cmd $(basename "$problem") ===================="
  extra=()
  case "$cmd" in sets | simulate) extra=(--svg "$out") ;; esac
  "$tc" --out "$out" "$cmd" "$problem" "${extra[@]}"
done
echo "JSON results and figures in $out"
