#!/usr/bin/env bash
# Opens a report.html of `tubecert reproduce` in headless Chromium and takes a screenshot, to
# see that the page renders with no network (inline SVGs, inline style). Not part of CI.
#
#   scripts/check_report.sh [REPORT.html [OUT.png]]
#
# REPORT.html defaults to the page test_evaluation_report writes
# ($TMPDIR/tubecert_test_evaluation_report/report.html); OUT.png to REPORT.png next to it.
# Installs the Debian package `chromium` when missing (needs root). Fails when the screenshot
# is missing or looks blank (smaller than MIN_KB, default 60 KB: an empty white page of
# 1400×5000 compresses to a few KB).
set -euo pipefail
report="${1:-${TMPDIR:-/tmp}/tubecert_test_evaluation_report/report.html}"
out="${2:-${report%.html}.png}"
min_kb="${MIN_KB:-60}"
[[ -f "$report" ]] || { echo "check_report: no such file: $report" >&2; exit 2; }
report="$(cd "$(dirname "$report")" && pwd)/$(basename "$report")"

if ! dpkg -s chromium >/dev/null 2>&1; then
  echo "check_report: installing chromium" >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y chromium >/dev/null
fi

rm -f "$out"
# No network needed: a page that fetched something would show it missing in the screenshot.
timeout 120 chromium --headless --no-sandbox --disable-gpu --hide-scrollbars \
  --screenshot="$out" --window-size="${WINDOW:-1400,5000}" "file://$report" 2>/dev/null || true
[[ -s "$out" ]] || { echo "check_report: no screenshot written" >&2; exit 1; }
kb=$(( $(stat -c %s "$out") / 1024 ))
if (( kb < min_kb )); then
  echo "check_report: $out is only $kb KB: the page looks blank" >&2
  exit 1
fi
echo "check_report: $out ($kb KB)"
