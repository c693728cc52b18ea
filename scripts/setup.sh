#!/usr/bin/env bash
# Installs every Debian package caoa needs (idempotent: a no-op when all are present) and the
# viewer's npm packages (web/, `npm ci`), and builds the project in Release into ./build.
# Usage: scripts/setup.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build pkg-config xz-utils
  libeigen3-dev libcli11-dev nlohmann-json3-dev libgoogle-glog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtorch-dev libgloo-dev libopenblas0-pthread libopenblas-pthread-dev parallel
  libopen3d-dev libpcl-dev libvtk9-dev libnanoflann-dev libpng-dev nettle-dev
  libabsl-dev
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  chromium
)
# `caoa view` bundles three.js from npm at build time and its browser test drives Chromium with
# puppeteer-core (web/package.json): Node.js and npm, Debian's unless the machine has them.
command -v npm > /dev/null || PACKAGES+=(nodejs npm)

scripts/install_packages.sh setup "${PACKAGES[@]}"

# web/node_modules from the committed lock file (npm ci), once per lock file.
if ! cmp -s web/package-lock.json web/node_modules/.caoa-installed-lock 2> /dev/null; then
  echo "[setup] npm ci in web/"
  (cd web && npm ci --no-audit --no-fund && cp package-lock.json node_modules/.caoa-installed-lock)
else
  echo "[setup] web/node_modules up to date"
fi

if [ "${1:-}" != "--no-build" ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
  # Two compile jobs: translation units that include LibTorch take ~1 GB of memory each.
  cmake --build build -j "${CAOA_JOBS:-$(nproc)}"
fi
