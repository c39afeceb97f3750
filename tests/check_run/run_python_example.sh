#!/bin/sh
# The example of docs/check-run.md: examples/saturated_lqr.py (Python with NumPy, nothing from
# tubecert) runs the reference plant under a saturated LQR it computes itself and writes a run
# log; check-run certifies it. With the default R = 1 the state leaves X at k = 1 (exit 1, the
# first failing step named, the rest holding); with R = 20 every certificate holds (exit 0).
# Usage: run_python_example.sh TUBECERT SOURCE_DIR
set -u
cli=$1
src=$2
problem="$src/examples/reference.yaml"
py=""
for c in python3 /usr/bin/python3; do
  if "$c" -c 'import numpy' >/dev/null 2>&1; then py=$c; break; fi
done
if [ -z "$py" ]; then
  echo "FAIL: python3 with NumPy is needed (scripts/setup.sh installs python3-numpy)"
  exit 1
fi
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
expect() {  # expect FILE PATTERN: a line of FILE matches PATTERN (grep -E)
  grep -Eq -- "$2" "$1" || fail "no line matching '$2' in $(basename "$1")"
}

"$py" "$src/examples/saturated_lqr.py" --out "$dir/run.csv" || fail "the script failed"
"$cli" check-run "$problem" "$dir/run.csv" > "$dir/out.txt" 2>&1
status=$?
cat "$dir/out.txt"
[ "$status" -eq 1 ] || fail "check-run: exit $status, expected 1 (x(1) leaves X)"
expect "$dir/out.txt" '^  \[FAIL\] x\(k\) ∈ X .*fails at 1 step\(s\), first at k = 1$'
expect "$dir/out.txt" '^  \[ ok \] w\(k\) ∈ W '
expect "$dir/out.txt" '^  \[ ok \] u\(k\) ∈ U '
expect "$dir/out.txt" '^  \[ ok \] x\(0\) ∈ K_H '
expect "$dir/out.txt" '^check-run FAILED: 5 certificates, 1 failed$'

# The same verdict in JSON, and for the log shipped in examples/ (written by the script).
"$cli" --json check-run "$problem" "$dir/run.csv" > "$dir/out.json" 2>/dev/null
"$py" - "$dir/out.json" <<'PY' || fail "the JSON object"
import json, sys
j = json.load(open(sys.argv[1]))
c = {c["name"]: c for c in j["certificates"]}
assert c["x(k) ∈ X"]["first_failing_step"] == 1, c["x(k) ∈ X"]
assert all(v["holds"] for k, v in c.items() if k != "x(k) ∈ X"), c
assert j["violation"]["step"] == 0 and j["violation"]["constraint"] == "x(k+1) ∈ X", j["violation"]
assert j["recursive_feasibility"]["x0_in_K_H"] is True
PY
"$cli" check-run "$problem" "$src/examples/saturated_lqr_run.csv" > "$dir/shipped.txt" 2>&1
status=$?
[ "$status" -eq 1 ] || fail "check-run on examples/saturated_lqr_run.csv: exit $status, expected 1"
expect "$dir/shipped.txt" '^  \[FAIL\] x\(k\) ∈ X .*first at k = 1$'

# A gentler LQR keeps the state in X: every certificate holds.
"$py" "$src/examples/saturated_lqr.py" --r 20 --out "$dir/run20.csv" || fail "the script failed (--r 20)"
"$cli" check-run "$problem" "$dir/run20.csv" > "$dir/out20.txt" 2>&1
status=$?
[ "$status" -eq 0 ] || { cat "$dir/out20.txt"; fail "check-run with R = 20: exit $status, expected 0"; }
expect "$dir/out20.txt" '^check-run PASSED: 5 certificates, 0 failed$'

[ "$failures" -eq 0 ] && echo "check_run_python_example: all checks passed"
[ "$failures" -eq 0 ]
