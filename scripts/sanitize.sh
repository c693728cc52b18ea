#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (docs/reliability.md,
# "Sanitizers"): configures build-asan/ with -DCAOA_SANITIZE=ON, builds every target and runs
# every test with ctest. Exit status: ctest's (0 = every test passed, no sanitizer report).
#
#   scripts/sanitize.sh                 # build with -j1 under nice, run the tests one at a time
#   JOBS=4 scripts/sanitize.sh          # on a machine with cores to spare
#   scripts/sanitize.sh -R Crash        # extra arguments go to ctest (here: a subset)
#
# Environment: BUILD_DIR (build-asan), JOBS (1). LibTorch, PCL, Open3D, OpenBLAS and libgomp are
# prebuilt and not instrumented; only caoa's code is checked.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${BUILD_DIR:-build-asan}
JOBS=${JOBS:-1}

# Any UBSan finding stops the process with a stack (the build also passes
# -fno-sanitize-recover=undefined); ASan stops at its first report. The same options apply to the
# test discovery that runs each test binary at build time.
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=0:halt_on_error=1:detect_stack_use_after_return=0:strict_string_checks=1:check_initialization_order=1:detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# One leak inside prebuilt LibTorch is suppressed; tests/sanitizers/lsan.supp says which and why.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$(pwd)/tests/sanitizers/lsan.supp:print_suppressions=0}

cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCAOA_SANITIZE=ON \
  -DCAOA_BUILD_BENCHMARKS=OFF
start=$(date +%s)
nice cmake --build "$BUILD_DIR" -j"$JOBS"
built=$(date +%s)
echo "sanitize.sh: build $((built - start)) s"
status=0
nice ctest --test-dir "$BUILD_DIR" -j"$JOBS" --output-on-failure "$@" || status=$?
echo "sanitize.sh: tests $(( $(date +%s) - built )) s, ctest exit status $status"
exit "$status"
