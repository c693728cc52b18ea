#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang-14 (ASan + UBSan, -O1, asserts on) into ./build-fuzz and runs
# each for a set time, one after the other, one process each, under nice.
#
#   scripts/fuzz.sh [seconds per target (default 60)] [target ...]   (default: every target)
#   scripts/fuzz.sh --build-only
#
# Targets: ply obj json scan2cad scannet cad_library instance_masks prediction_csv.
# Corpus:  fuzz/corpus/<target>/  (the committed seeds plus whatever the run adds; the grown
#          files are git-ignored, see fuzz/corpus/.gitignore)
# Crashes: fuzz/crashes/<target>/ (crash-*, leak-*, timeout-*, oom-* inputs)
# Logs:    out/fuzz/<target>.log, with libFuzzer's final stats (executions, exec/s, time), and
#          one line per target appended to out/fuzz/summary.txt.
# Installs clang-14 and libclang-rt-14-dev with apt-get when missing (nothing else changes).
set -euo pipefail
cd "$(dirname "$0")/.."

ALL_TARGETS=(ply scannet prediction_csv instance_masks cad_library scan2cad obj json vox npy)
BUILD_DIR="${CAOA_FUZZ_BUILD_DIR:-build-fuzz}"
JOBS="${CAOA_JOBS:-1}"

PACKAGES=(clang-14 libclang-rt-14-dev)
scripts/install_packages.sh fuzz "${PACKAGES[@]}"

if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
    -DCAOA_BUILD_FUZZERS=ON
fi
nice -n 10 cmake --build "$BUILD_DIR" -j "$JOBS" \
  --target $(printf '%s_fuzzer ' "${ALL_TARGETS[@]}")

if [ "${1:-}" = "--build-only" ]; then exit 0; fi
SECONDS_PER_TARGET="${1:-60}"
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL_TARGETS[@]}")

mkdir -p out/fuzz
summary=out/fuzz/summary.txt  # Appended to: one header line per run of this script.
echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(git rev-parse --short HEAD) ${SECONDS_PER_TARGET}s per target" >> "$summary"
for target in "${TARGETS[@]}"; do
  binary="$BUILD_DIR/fuzz/${target}_fuzzer"
  [ -x "$binary" ] || { echo "[fuzz] unknown target '$target'" >&2; exit 2; }
  corpus="fuzz/corpus/$target"
  crashes="fuzz/crashes/$target"
  log="out/fuzz/$target.log"
  mkdir -p "$corpus" "$crashes"
  echo "[fuzz] $target: ${SECONDS_PER_TARGET}s, corpus $corpus, log $log"
  start=$(date +%s)
  set +e
  # -timeout: an input taking over 10 s is a hang; -rss_limit_mb / -malloc_limit_mb: any single
  # allocation or a resident size over 2 GiB is a failure. Findings go to $crashes/.
  ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
  nice -n 10 "$binary" "$corpus" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 \
    -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$crashes/" > "$log" 2>&1
  rc=$?
  set -e
  end=$(date +%s)
  execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
  rate=$(grep -m1 'stat::average_exec_per_sec' "$log" | awk '{print $2}')
  rss=$(grep -m1 'stat::peak_rss_mb' "$log" | awk '{print $2}')
  files=$(find "$corpus" -type f | wc -l)
  bytes=$(du -sb "$corpus" | awk '{print $1}')
  findings=$(find "$crashes" -type f | wc -l)
  line="$target: rc=$rc time=$((end - start))s executions=${execs:-?} exec/s=${rate:-?} peak_rss=${rss:-?}MB corpus=${files} files (${bytes} bytes) findings=${findings}"
  echo "[fuzz] $line"
  echo "$line" >> "$summary"
done
echo "[fuzz] summary in $summary"
