#!/usr/bin/env bash
# The report page of `tubecert reproduce` checked as a reader gets it (CTest: report_pages,
# report_page_html, report_page_browser; docs/evaluation.md "The report page").
#
#   tests/report/run_report_pages.sh generate TUBECERT SOURCE_DIR OUT_DIR
#       writes OUT_DIR/{reference,pendulum,three_state}/report.html: the reference example, the
#       pendulum (a model whose tube does not fit: verdict FAIL) and the 3-state example with a
#       trajectory_x0 and a second slice, each on a coarse grid without the adversarial search;
#   tests/report/run_report_pages.sh html OUT_DIR      the HTML checks (always run)
#   tests/report/run_report_pages.sh browser OUT_DIR   the HTML checks and headless Chromium;
#       exit 77 (CTest: skipped, with a message) when Chromium is not installed.
set -u
mode=${1:-}
case "$mode" in
  generate)
    [ $# -eq 4 ] || { echo "usage: $0 generate TUBECERT SOURCE_DIR OUT_DIR" >&2; exit 2; }
    tubecert=$2 src=$3 out=$4
    rm -rf "$out" && mkdir -p "$out" || exit 2
    # The 3-state example has no trajectory_x0: the copy gets one (the figures over time in n = 3).
    sed 's/^  grid_step: 0.5$/  grid_step: 0.5\n  trajectory_x0: [2, -1, 1]/' "$src/examples/three_state.yaml" > "$out/three_state.yaml"
    grep -q trajectory_x0 "$out/three_state.yaml" || { echo "could not add trajectory_x0 to three_state.yaml" >&2; exit 1; }
    failures=0
    run() {  # NAME EXPECTED_STATUS ARGS...
      local name=$1 want=$2; shift 2
      "$tubecert" --out "$out/$name" reproduce "$@" > "$out/$name.log" 2>&1
      local got=$?
      if [ $got -ne $want ]; then
        echo "FAIL  reproduce $*: exit $got, expected $want"; sed 's/^/      /' "$out/$name.log" | tail -20
        failures=$((failures + 1))
      elif [ ! -s "$out/$name/report.html" ]; then
        echo "FAIL  reproduce $*: no report.html"; failures=$((failures + 1))
      else
        echo "ok    reproduce $* (exit $got)"
      fi
    }
    run reference 0 "$src/examples/reference.yaml" --grid-step 0.1 --no-adversarial
    run pendulum 1 "$src/examples/pendulum.yaml" --grid-step 0.1 --no-adversarial
    run three_state 0 "$out/three_state.yaml" --grid-step 1.5 --no-adversarial --slice 1,2 --slice 2,3
    # --slice: one figure per pair named (x1, x2 keeps its old name); a pair that is not two
    # different axes of the problem is bad input (exit 2), before any work.
    for f in eval_controllable_sets_slice.svg eval_controllable_sets_slice_x2_x3.svg eval_states.svg eval_estimates.svg; do
      [ -s "$out/three_state/$f" ] || { echo "FAIL  three_state: no $f"; failures=$((failures + 1)); }
    done
    [ ! -e "$out/three_state/eval_controllable_sets_slice_x1_x3.svg" ] || { echo "FAIL  a slice that was not asked for"; failures=$((failures + 1)); }
    for bad in "--slice 1,1" "--slice 1,4" "--slice 0,2" "--slice 1;2" "--slice 1,2,3"; do
      "$tubecert" --out "$out/bad" reproduce "$out/three_state.yaml" $bad > "$out/bad.log" 2>&1
      got=$?
      if [ $got -ne 2 ] || ! grep -q -- "--slice" "$out/bad.log"; then
        echo "FAIL  reproduce three_state $bad: exit $got, expected 2 naming --slice"; failures=$((failures + 1))
      fi
    done
    "$tubecert" --out "$out/bad" reproduce "$src/examples/reference.yaml" --slice 1,2 > "$out/bad.log" 2>&1
    [ $? -eq 2 ] || { echo "FAIL  --slice on a 2-D problem is not refused"; failures=$((failures + 1)); }
    [ $failures -eq 0 ] || exit 1
    ;;
  html|browser)
    [ $# -eq 2 ] || { echo "usage: $0 $mode OUT_DIR" >&2; exit 2; }
    here=$(cd "$(dirname "$0")/../.." && pwd)
    pages=("$2"/reference/report.html "$2"/pendulum/report.html "$2"/three_state/report.html)
    for p in "${pages[@]}"; do [ -f "$p" ] || { echo "missing $p (the test report_pages writes it)"; exit 1; }; done
    if [ "$mode" = html ]; then
      exec "$here/scripts/check_report.sh" --html-only "${pages[@]}"
    fi
    exec "$here/scripts/check_report.sh" "${pages[@]}"
    ;;
  *)
    echo "usage: $0 generate|html|browser ..." >&2; exit 2 ;;
esac
