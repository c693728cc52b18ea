#!/usr/bin/env bash
# Installs every Debian package caoa needs (idempotent: a no-op when all are present) and builds
# the project in Release into ./build. Usage: scripts/setup.sh [--no-build]
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake ninja-build pkg-config xz-utils
  libeigen3-dev libcli11-dev nlohmann-json3-dev libgoogle-glog-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtorch-dev libgloo-dev libopenblas0-pthread libopenblas-pthread-dev parallel
  libopen3d-dev libpcl-dev libvtk9-dev libnanoflann-dev libpng-dev nettle-dev
  libabsl-dev
)

scripts/install_packages.sh setup "${PACKAGES[@]}"

if [ "${1:-}" != "--no-build" ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
  # Two compile jobs: translation units that include LibTorch take ~1 GB of memory each.
  cmake --build build -j "${CAOA_JOBS:-$(nproc)}"
fi
