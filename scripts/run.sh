#!/usr/bin/env bash
# Set up (scripts/setup.sh) and run the main job on the reference example.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/scripts/setup.sh"
build="${TUBECERT_BUILD_DIR:-$here/build}"
exec "$build/tubecert" bounds "$here/examples/reference.yaml" "$@"
