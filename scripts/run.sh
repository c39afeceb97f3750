#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the main job on the reference example: `tubecert
# reproduce`, the whole evaluation of docs/method.md §5 with its report (bounds, disturbance sets,
# exact sets with certificates, proofs-check, the grid sweep of the seven controllers, the
# metrics, the trajectory comparison, the figures). The report goes to ./out (override with
# TUBECERT_OUT): report.html (open it in a browser), report.md, report.json, eval_*.svg.
# Exit status: non-zero when a step fails or a check fails.
#
#   scripts/run.sh [problem.yaml] [extra reproduce options, e.g. --grid-step 0.1]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
build="${TUBECERT_BUILD_DIR:-$here/build}"
problem="${1:-$here/examples/reference.yaml}"
shift || true
out="${TUBECERT_OUT:-$here/out}"
mkdir -p "$out"
echo "==================== tubecert reproduce $(basename "$problem") ===================="
"$build/tubecert" --out "$out" reproduce "$problem" "$@"
echo "report: $out/report.html (and report.md, report.json, the eval_*.svg figures)"
