#!/usr/bin/env bash
# Whole-process wall time and peak memory of `caoa align` as a user runs it (issue "Performance as
# a user times it"): the median of N runs of each of
#   floor       a program that only links Debian's LibTorch (the cost of loading it) and `caoa help`
#   procedural  one simulated 20-object scan, procedural library, GT masks, --cad-appearances
#   fpfh        the same scan with --method fpfh
#   pool        the real scene0000_00 with the real 3,184-model pool (open retrieval), GT masks,
#               with the pool index (`caoa library index`) and, for comparison, without it
#   batch       20 simulated scans in one process (scans per minute)
# and prints a Markdown table with the ratios. Usage: scripts/measure_whole_process.sh [RUNS] [OUT]
# Environment: CAOA (default ./build/caoa), POOL (default out/real/pool; rows skipped without it),
# REAL (default ../shared/data/real).
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-5}
out=${2:-out/whole_process}
caoa=${CAOA:-./build/caoa}
pool=${POOL:-out/real/pool}
real=${REAL:-../shared/data/real}
mkdir -p "$out"

# One scan of 20 objects and a batch of 20 scans (simulated once; kept between calls).
if [ ! -f "$out/world20/scan2cad/cad_appearances.json" ]; then
  "$caoa" simulate --out "$out/world20" --scenes 1 --objects 20 --seed 77 --first-index 9700 > /dev/null
fi
if [ ! -f "$out/batch/scan2cad/cad_appearances.json" ]; then
  "$caoa" simulate --out "$out/batch" --scenes 20 --seed 78 --first-index 9800 > /dev/null
fi
scan=$(ls -d "$out"/world20/scans/* | head -1)

# median wall seconds and max peak MB of `runs` runs of a command ("$@")
measure() {
  local times=() peaks=()
  for _ in $(seq "$runs"); do
    /usr/bin/time -f "%e %M" -o "$out/time.txt" "$@" > /dev/null 2>&1
    read -r t m < "$out/time.txt"
    times+=("$t") peaks+=("$m")
  done
  local median peak
  median=$(printf '%s\n' "${times[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  peak=$(printf '%s\n' "${peaks[@]}" | sort -g | tail -1)
  echo "$median $((peak / 1024))"
}

printf 'int main() { return 0; }\n' > "$out/empty.cc"
g++ -O2 "$out/empty.cc" -o "$out/links_libtorch" -Wl,--no-as-needed -ltorch_cpu -lc10
declare -A wall mem
row() {  # name command...
  local name=$1
  shift
  rm -rf "$out/run_$name"
  read -r wall[$name] mem[$name] < <(measure "$@")
  echo "$name: ${wall[$name]} s, ${mem[$name]} MB" >&2
}
row links_libtorch "$out/links_libtorch"
row help "$caoa" help
align=("$caoa" align --quiet --masks gt --threads 2)
row procedural "${align[@]}" --scans "$scan" --library "$out/world20/shapenet" \
  --cad-appearances "$out/world20/scan2cad/cad_appearances.json" --out "$out/run_procedural" \
  --cache-dir "$out/cache_procedural"
row fpfh "${align[@]}" --method fpfh --scans "$scan" --library "$out/world20/shapenet" \
  --cad-appearances "$out/world20/scan2cad/cad_appearances.json" --out "$out/run_fpfh"
row batch "${align[@]}" --scans "$out"/batch/scans/* --library "$out/batch/shapenet" \
  --cad-appearances "$out/batch/scan2cad/cad_appearances.json" --out "$out/run_batch" \
  --cache-dir "$out/cache_batch"
if [ -f "$pool/caoa_index/index.json" ]; then
  row pool "${align[@]}" --scans "$real/scannet/scene0000_00" --library "$pool" \
    --out "$out/run_pool" --cache-dir "$out/cache_pool_$RANDOM"
fi

{
  echo "Whole-process wall time (median of $runs runs) and peak resident memory, measured by"
  echo "\`scripts/measure_whole_process.sh $runs $out\` on $(hostname) ($(nproc) cores),"
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'); load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)."
  echo
  echo "| run | wall s | peak MB |"
  echo "|---|---:|---:|"
  for name in links_libtorch help procedural fpfh batch pool; do
    [ -n "${wall[$name]:-}" ] && echo "| $name | ${wall[$name]} | ${mem[$name]} |"
  done
  echo
  awk -v f="${wall[fpfh]}" -v p="${wall[procedural]}" -v b="${wall[batch]}" \
    'BEGIN { printf "FPFH / caoa whole-process ratio on the same scan: %.1fx; batch: %.1f scans per minute\n", f / p, 20 * 60 / b }'
} | tee "$out/whole_process.md"
