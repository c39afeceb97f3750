#!/usr/bin/env bash
# Installs the built tree into a temporary prefix, builds tests/package against it with
# find_package(tubecert), and runs the consumer on the reference example.
#   run_consumer.sh BUILD_DIR SOURCE_DIR [CXX_FLAGS [EXE_LINKER_FLAGS]]
# CXX_FLAGS and EXE_LINKER_FLAGS are the tubecert build's CMAKE_CXX_FLAGS and
# CMAKE_EXE_LINKER_FLAGS (tests/CMakeLists.txt passes them): the consumer is built with the same
# ones, so that e.g. a library built with -fsanitize=address,undefined links (its sanitizer
# runtimes come in with the flags).
set -euo pipefail
build="$1"
src="$2"
cxx_flags="${3-}"
exe_linker_flags="${4-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
gen=()
command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)
# The end of the configure or build log is shown only when that step fails (ninja reports
# errors on stdout, and a failed link can print a hundred thousand lines).
log="$work/log"
cmake -S "$src/tests/package" -B "$work/build" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DTUBECERT_SOURCE_DIR="$src" -DCMAKE_CXX_FLAGS="$cxx_flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$exe_linker_flags" >"$log" 2>&1 || { tail -n 60 "$log" >&2; exit 1; }
cmake --build "$work/build" >"$log" 2>&1 || { tail -n 60 "$log" >&2; exit 1; }
out="$("$work/build/consumer" "$src/examples/reference.yaml")"
echo "$out"
case "$out" in "k_g = 5/17 scenarios = "[1-9]*) ;; *) echo "unexpected output" >&2; exit 1 ;; esac

# The worked example: its trajectory certificates must be the ones `tubecert simulate` prints
# (name, verdict, margin, step, in order), and its certify verdict must pass on the reference.
pipe="$("$work/build/pipeline" "$src/examples/reference.yaml")" || { echo "$pipe"; echo "pipeline failed" >&2; exit 1; }
echo "$pipe"
ours="$(printf '%s\n' "$pipe" | sed -n 's/^  \[\(....\)\] \(.*\) margin \(.*\) at k = \([0-9]*\)$/\1|\2|\3|\4/p' | tr -s ' ')"
theirs="$("$build/tubecert" simulate "$src/examples/reference.yaml" |
  sed -n 's/^  \[\(....\)\] \(.*[^ ]\) *margin  *\([^ ]*\) at k = \([0-9]*\) .*$/\1|\2|\3|\4/p' | tr -s ' ')"
[ -n "$ours" ] || { echo "pipeline printed no certificates" >&2; exit 1; }
[ "$ours" = "$theirs" ] || { echo "pipeline's certificates differ from tubecert simulate's:" >&2;
  diff <(echo "$ours") <(echo "$theirs") >&2; exit 1; }
case "$pipe" in *"certify PASSED"*) ;; *) echo "pipeline: certify did not pass" >&2; exit 1 ;; esac
