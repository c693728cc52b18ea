#!/usr/bin/env bash
# Merges the outputs of `caoa align --shard i/N` runs that each wrote their own folder
# (OUT/shards/<i>, as scripts/align_shards_parallel.sh and scripts/slurm_align_array.sh run them)
# into OUT/predictions, the folder `caoa eval --predictions` reads. Fails (exit 2) unless every
# shard finished (its summary.<i>-of-<N>.json exists) and no scan was aligned by two shards.
# Usage: scripts/merge_align_shards.sh OUT N
set -euo pipefail
if [ $# -ne 2 ]; then
  echo "usage: $0 OUT N" >&2
  exit 2
fi
out=$1
n=$2
merged="$out/predictions"
tmp="$out/predictions.tmp.$$"
rm -rf "$tmp"
mkdir -p "$tmp"
count=0
for ((i = 0; i < n; ++i)); do
  shard="$out/shards/$i"
  if [ ! -f "$shard/summary.$i-of-$n.json" ]; then
    echo "$shard: shard $i/$n did not finish (no summary.$i-of-$n.json)" >&2
    rm -rf "$tmp"
    exit 2
  fi
  if [ -d "$shard/predictions" ]; then
    for csv in "$shard"/predictions/*.csv; do
      [ -e "$csv" ] || continue
      name=$(basename "$csv")
      if [ -e "$tmp/$name" ]; then
        echo "$csv: scan aligned by two shards" >&2
        rm -rf "$tmp"
        exit 2
      fi
      cp "$csv" "$tmp/$name"
      count=$((count + 1))
    done
  fi
done
# Replace the merged folder in one step (a killed merge leaves the previous one).
rm -rf "$merged.old"
[ -d "$merged" ] && mv "$merged" "$merged.old"
mv "$tmp" "$merged"
rm -rf "$merged.old"
echo "merged $count prediction CSVs of $n shards into $merged"
