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
  python3-pip python3-setuptools python3-wheel python3-venv  # pip install . (pyproject.toml)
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

# Node.js and npm run HiGHS (--solver highs, its WebAssembly build from the npm registry).
# Debian's packages where the machine has no Node; a Node installed otherwise (with its own
# npm) is used as it is.
command -v node >/dev/null 2>&1 || command -v nodejs >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
else
  echo "install-deps: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# HiGHS: the pinned npm package (tools/highs/package-lock.json) into the project's own
# folder, never a global install; again only when the pinned version is not there.
here="$(cd "$(dirname "$0")/.." && pwd)"
highs="$here/tools/highs"
want="$(sed -n 's/.*"highs": *"\([0-9.]*\)".*/\1/p' "$highs/package.json")"
have=""
if [ -f "$highs/node_modules/highs/package.json" ]; then
  have="$(sed -n 's/^ *"version": *"\([0-9.]*\)".*/\1/p' "$highs/node_modules/highs/package.json" | head -1)"
fi
if [ "$have" != "$want" ]; then
  echo "install-deps: npm ci in tools/highs (highs $want)"
  # A registry out of reach leaves HiGHS out (--solver highs then says what is missing; its
  # tests skip with the reason), not the build.
  (cd "$highs" && npm ci --no-audit --no-fund --loglevel=error) ||
    echo "install-deps: npm ci in tools/highs failed: --solver highs will be unavailable" >&2
fi
echo "install-deps: done"
