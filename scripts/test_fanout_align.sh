#!/usr/bin/env bash
# The suite's check of the fan-out recipe (ctest caoa_fanout_align_test): a two-scene simulated
# world aligned once unsharded and once by scripts/align_shards_parallel.sh with two local
# workers (GNU parallel, or xargs -P without it), merged by scripts/merge_align_shards.sh; the
# merged prediction CSVs must be byte-identical to the unsharded ones and `caoa eval` must print
# the same table. Also: the merge refuses a shard that did not finish.
# Usage: scripts/test_fanout_align.sh CAOA_BIN
set -euo pipefail
caoa=$(realpath "$1")
scripts=$(realpath "$(dirname "$0")")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$caoa" simulate --out world --world tiny --scenes 2 --frames 16 --pictures 0 > simulate.log 2>&1
align=(--scans world/scans --library world/shapenet --masks gt --threads 1)
"$caoa" align "${align[@]}" --out whole --quiet > whole.log 2>&1
evaluate() {
  "$caoa" eval --annotations world/scan2cad/full_annotations.json \
    --appearances world/scan2cad/cad_appearances.json --predictions "$1"
}
evaluate whole/predictions > whole_eval.txt
"$scripts/align_shards_parallel.sh" --caoa "$caoa" 2 fanned -- "${align[@]}"
evaluate fanned/predictions > fanned_eval.txt
diff -r whole/predictions fanned/predictions
diff whole_eval.txt fanned_eval.txt
ls whole/predictions/*.csv | wc -l | grep -qx 2 || { echo "expected 2 prediction CSVs"; exit 1; }
for i in 0 1; do
  ls fanned/shards/$i/predictions/*.csv | wc -l | grep -qx 1 || { echo "shard $i: expected 1 CSV"; exit 1; }
done
# A shard without its summary (killed before the end) stops the merge, and the merged folder stays.
rm fanned/shards/1/summary.1-of-2.json
if "$scripts/merge_align_shards.sh" fanned 2 2> merge.err; then
  echo "merge accepted an unfinished shard"; exit 1
fi
grep -q "shard 1/2 did not finish" merge.err
diff -r whole/predictions fanned/predictions
echo "fan-out: 2 shards merged, byte-identical predictions, same caoa eval table:"
cat fanned_eval.txt
