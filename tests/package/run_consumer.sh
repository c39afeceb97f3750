#!/usr/bin/env bash
# Installs the built tree into a temporary prefix, builds tests/package against it with
# find_package(tubecert), and runs the consumer on the reference example.
#   run_consumer.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"
src="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
gen=()
command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)
cmake -S "$src/tests/package" -B "$work/build" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
out="$("$work/build/consumer" "$src/examples/reference.yaml")"
echo "$out"
case "$out" in "k_g = 5/17 scenarios = "[1-9]*) ;; *) echo "unexpected output" >&2; exit 1 ;; esac
