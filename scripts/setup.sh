#!/usr/bin/env bash
# tubecert set-up: install the Debian packages the project needs (skipping those already
# installed), then configure and build in ./build. Safe to run again.
#
#   scripts/setup.sh            install + configure + build (Release)
#   TUBECERT_BUILD_DIR=dir      build elsewhere
#   TUBECERT_SKIP_APT=1         do not touch packages (e.g. no root)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${TUBECERT_BUILD_DIR:-$here/build}"

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgmp-dev libcdd-dev
  libboost-test-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfmt-dev
  coinor-libipopt-dev
  libopenmpi-dev openmpi-bin
  libcgal-dev
  libsuitesparse-dev
  python3-jsonschema python3-numpy
  pybind11-dev python3-dev python3-pytest python3-matplotlib
  chromium
)

if [ "${TUBECERT_SKIP_APT:-0}" != "1" ]; then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "tubecert setup: installing ${missing[*]}" >&2
    sudo_cmd=""
    [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
    export DEBIAN_FRONTEND=noninteractive
    $sudo_cmd apt-get update -qq
    $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
fi

gen=()
command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)
# TUBECERT_WERROR=ON (what .ci/run sets) makes every compiler warning an error.
cmake -S "$here" -B "$build" "${gen[@]}" -DCMAKE_BUILD_TYPE=Release -DTUBECERT_WERROR="${TUBECERT_WERROR:-OFF}" >/dev/null
cmake --build "$build" -j "$(nproc)"
