#!/usr/bin/env bash
# Builds (incrementally) and runs the whole test suite. Usage: scripts/test.sh [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build/build.ninja ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build -j "${CAOA_JOBS:-$(nproc)}"
ctest --test-dir build --output-on-failure -j "${CAOA_TEST_JOBS:-2}" "$@"
