#!/usr/bin/env bash
# Installs every Debian package that headstart's build, tests and demo need.
# Idempotent: packages already present are left alone. Runs apt-get update first.
set -euo pipefail

packages=(
  build-essential cmake make pkg-config git clang-format
  coinor-libcbc-dev libglpk-dev
  libompl-dev libboost-graph-dev libboost-filesystem-dev libboost-system-dev
  nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libcairo2-dev libtbb-dev libeigen3-dev
  libgtest-dev libgmock-dev libbenchmark-dev librapidcheck-dev
  clang-14 libclang-rt-14-dev
  libopenmpi-dev openmpi-bin
  libtorch-dev libopenblas0-openmp
  pybind11-dev python3-dev python3-numpy python3-pytest
  chromium  # headless, to test the viewer and the bench report in a real browser
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
