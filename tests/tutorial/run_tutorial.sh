#!/usr/bin/env bash
# Runs every command of docs/tutorial.md, so that the tutorial cannot rot.
#
#   tests/tutorial/run_tutorial.sh TUBECERT SOURCE_DIR     (registered as the CTest test "tutorial")
#
# Each command runs exactly as the tutorial prints it ("$ tubecert ..."), from a scratch
# directory holding copies of the problem files at their repository paths (so --out
# writes nothing into the source tree). Each must end with the exit status the tutorial
# states and print the key strings its text relies on. Every "$ tubecert" line of
# docs/tutorial.md must be one of the commands run here, and the other way round; and every
# output block and every number the page quotes must be what the commands print
# (check_quotes.py).
set -u

if [ $# -ne 2 ]; then
  echo "usage: $0 TUBECERT SOURCE_DIR" >&2
  exit 2
fi
TUBECERT=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
SRC=$(cd "$2" && pwd)
TUTORIAL=$SRC/docs/tutorial.md
[ -x "$TUBECERT" ] || { echo "not an executable: $TUBECERT" >&2; exit 2; }
[ -f "$TUTORIAL" ] || { echo "missing: $TUTORIAL" >&2; exit 2; }

WORK=$(mktemp -d "${TMPDIR:-/tmp}/tubecert-tutorial.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$WORK/examples" "$WORK/tests/tutorial"
cp "$SRC/examples/tutorial.yaml" "$WORK/examples/"
cp "$SRC"/tests/tutorial/*.yaml "$WORK/tests/tutorial/"
cd "$WORK" || exit 2
# Each command's output, for the check of the quoted numbers below (kept in
# $TUBECERT_TUTORIAL_OUTPUTS when set, e.g. to update the page from a run).
OUTPUTS=${TUBECERT_TUTORIAL_OUTPUTS:-$WORK/.outputs}
mkdir -p "$OUTPUTS"

tubecert() { "$TUBECERT" "$@"; }

failures=0
ran=()
start_all=$(date +%s.%N)

# check EXPECTED_STATUS 'COMMAND LINE' [PATTERN...]: runs the line, compares the exit
# status, and requires each extended-regex PATTERN in its stdout+stderr.
check() {
  local want=$1 line=$2
  shift 2
  ran+=("$line")
  local t0 t1 out status
  t0=$(date +%s.%N)
  out=$(eval "$line" 2>&1)
  status=$?
  t1=$(date +%s.%N)
  local n=$((${#ran[@]} - 1))
  printf '%s\n' "$line" >"$OUTPUTS/$n.cmd"
  printf '%s\n' "$out" >"$OUTPUTS/$n.out"
  local ok=1
  if [ "$status" -ne "$want" ]; then
    ok=0
    echo "FAIL  \$ $line: exit status $status, the tutorial says $want"
  fi
  local p
  for p in "$@"; do
    if ! grep -Eq -- "$p" <<<"$out"; then
      ok=0
      echo "FAIL  \$ $line: output lacks /$p/"
    fi
  done
  if [ $ok -eq 1 ]; then
    printf 'ok    $ %s   (exit %d, %.2f s)\n' "$line" "$status" "$(awk "BEGIN{print $t1 - $t0}")"
  else
    failures=$((failures + 1))
    echo "----- output of \$ $line"
    echo "$out" | head -60
    echo "-----"
  fi
}

# Step 2: bounds
check 0 'tubecert bounds examples/tutorial.yaml' \
  'lambda_theta +0\.0199[0-9]* +< 1: holds' 'Assumption A2 holds' 'gamma0\* +15\.41'
check 1 'tubecert bounds tests/tutorial/wide_uncertainty.yaml' \
  'Assumption A2 FAILS' '^ +0\.1 .* 74\.06'
check 1 'tubecert bounds tests/tutorial/slow_filter.yaml' \
  'lambda_theta +1\.11[0-9]* +>= 1: FAILS' 'widen the filter bandwidth or shrink Theta'

# Step 3: disturbance
check 0 'tubecert disturbance tests/tutorial/draft.yaml' \
  'hypercube: \|\|w\|\|_inf <= 0\.323076923' 'per-component box: \|w1\| <= 0\.0323' \
  'FINDING: the adversarial search found'
check 0 'tubecert simulate-l1 tests/tutorial/draft.yaml --x0 0.2,0.9 --theta -0.1,0.1 --xi -0.1 --r 4,4,4,4,4,4,4,4,4,4,-4,4 --steps 12' \
  'max \|\|w\(k\)\|\|_inf = 0\.3765[0-9]* at k = 11'

# Step 4: sets
check 0 'tubecert sets tests/tutorial/draft.yaml' \
  'RMPC-l1 model' '\[-0\.9883, 0\.9883\] x \[-1\.917, 1\.917\]'
check 1 'tubecert sets tests/tutorial/wide_uncertainty.yaml' \
  'rmpc_l1: U ⊖ \(\(k_g K\) Z ⊕ E_u\) is empty before any set is computed' 'wider than U = \[-4, 4\]' \
  '\[-0\.2795, 0\.2795\] x \[-1\.043, 1\.043\]'
check 1 'tubecert --no-plant-input-tube sets tests/tutorial/wide_uncertainty.yaml' \
  'rmpc_l1: X ⊖ Z is empty: the tube Z does not fit' 'x2 ≤ 2: h_Z\(a\) = 3\.696'

# Step 5: the finished file
check 0 'tubecert sets examples/tutorial.yaml --svg figs' \
  'given in the problem file \(disturbance.W_l1\)' '\[-0\.2764, 0\.2764\] x \[-0\.9425, 0\.9425\]'
[ -s figs/sets_rmpc_l1.svg ] || { echo "FAIL  figs/sets_rmpc_l1.svg was not written"; failures=$((failures + 1)); }

# Step 6: simulate, sweep, reproduce
check 0 'tubecert simulate examples/tutorial.yaml' \
  'MPC-L1 +no' 'RMPC-L1 +yes +yes .*8 certificates hold'
check 0 'tubecert sweep examples/tutorial.yaml' \
  '1681 points' 'RMPC-L1 +feasible outside K_H: 0'
check 0 'tubecert --out out reproduce examples/tutorial.yaml --no-adversarial' \
  '0 failed, 0 findings'
[ -s out/report.html ] || { echo "FAIL  out/report.html was not written"; failures=$((failures + 1)); }

# Step 7: certify
check 1 'tubecert certify tests/tutorial/draft.yaml --strict' \
  'FINDING +W_l1 contains the adversarial search' 'certify FAILED'
check 0 'tubecert --out certify certify examples/tutorial.yaml --strict' \
  'certify PASSED: [0-9]+ checks, 0 failed, 0 findings'
[ -s certify/certify.json ] || { echo "FAIL  certify/certify.json was not written"; failures=$((failures + 1)); }

# The tutorial's commands and this script's must be the same list.
mapfile -t documented < <(sed -n 's/^ *\$ \(tubecert .*\)$/\1/p' "$TUTORIAL")
for d in "${documented[@]}"; do
  found=0
  for r in "${ran[@]}"; do [ "$d" = "$r" ] && found=1; done
  [ $found -eq 1 ] || { echo "FAIL  docs/tutorial.md shows \$ $d, which this script does not run"; failures=$((failures + 1)); }
done
for r in "${ran[@]}"; do
  found=0
  for d in "${documented[@]}"; do [ "$d" = "$r" ] && found=1; done
  [ $found -eq 1 ] || { echo "FAIL  this script runs \$ $r, which docs/tutorial.md does not show"; failures=$((failures + 1)); }
done

# Every block quoted after a command is in its output, and every number of the prose is printed.
if ! python3 "$SRC/tests/tutorial/check_quotes.py" "$TUTORIAL" "$OUTPUTS"; then
  echo "FAIL  docs/tutorial.md quotes output that the commands do not print (lines above)"
  failures=$((failures + 1))
fi

end_all=$(date +%s.%N)
printf '%d commands, %d failures, %.1f s\n' "${#ran[@]}" "$failures" "$(awk "BEGIN{print $end_all - $start_all}")"
[ $failures -eq 0 ]
