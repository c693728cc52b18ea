#!/usr/bin/env bash
# Fans `caoa align` out over N local worker processes with GNU parallel (xargs -P when parallel
# is not installed), each aligning shard i/N into OUT/shards/<i>, then merges their prediction
# CSVs into OUT/predictions (scripts/merge_align_shards.sh). docs/distributed.md shows it and the
# Slurm array version (scripts/slurm_align_array.sh).
# Usage: scripts/align_shards_parallel.sh [--caoa BIN] [--jobs J] N OUT -- <caoa align options
#        other than --out and --shard>
# Each worker's log is OUT/shards/<i>.log. Rerunning continues: the shards get --resume.
# CAOA_FANOUT_TOOL=xargs uses xargs -P even where GNU parallel is installed.
set -euo pipefail
caoa=${CAOA:-caoa}
jobs=0
while [ $# -gt 0 ]; do
  case $1 in
    --caoa) caoa=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    *) break ;;
  esac
done
if [ $# -lt 3 ] || [ "$3" != "--" ]; then
  echo "usage: $0 [--caoa BIN] [--jobs J] N OUT -- <caoa align options>" >&2
  exit 2
fi
n=$1
out=$2
shift 3
[ "$jobs" -gt 0 ] || jobs=$n
mkdir -p "$out/shards"
run_shard() {  # i caoa n out args...
  local i=$1 bin=$2 count=$3 dir=$4
  shift 4
  "$bin" align "$@" --out "$dir/shards/$i" --shard "$i/$count" --resume --quiet \
    > "$dir/shards/$i.log" 2>&1 || { echo "shard $i/$count failed: $dir/shards/$i.log" >&2; return 1; }
}
export -f run_shard
if [ "${CAOA_FANOUT_TOOL:-}" != xargs ] && command -v parallel > /dev/null; then
  # The GNU parallel line of docs/distributed.md.
  parallel --will-cite --halt now,fail=1 -j "$jobs" run_shard {} "$caoa" "$n" "$out" "$@" \
    ::: $(seq 0 $((n - 1)))
else
  seq 0 $((n - 1)) | xargs -P "$jobs" -I{} bash -c 'run_shard "$@"' _ {} "$caoa" "$n" "$out" "$@"
fi
"$(dirname "$0")/merge_align_shards.sh" "$out" "$n"
