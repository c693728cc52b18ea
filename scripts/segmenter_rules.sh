#!/bin/bash
# What the segmenter-side rules add to the built-in segmenter's row (CAOA + CAPCM + SEM,
# `--masks segmenter`, instance average): the aligner's fallbacks (`--no-fallbacks` off), the
# segmenter's step 4, fragments joining their object (off in a copy of the shipped model with
# "absorb_fragments" false; same forests), and the wall rule of its step 1 for L-shaped rooms (off
# in a copy with "wall_end_trim_m" 0; same forests), on the val world and on a dev world: 100 rooms simulated
# with another seed that neither the networks nor the rules were made with (the rules came from
# looking at the val world's failures).
#
# Usage: scripts/segmenter_rules.sh [out-dir]     (default out/segmenter_rules)
# Needs out/val (scripts/train_models.sh simulates it); simulates the dev world into
# $DEV (default <out-dir>/dev_world) unless it is there. Writes
# docs/benchmark/segmenter_rules.{md,csv}. About 6 min here (2 cores) plus 3.5 min for the dev world.
set -euo pipefail
cd "$(dirname "$0")/.."
CAOA=${CAOA:-./build/caoa}
THREADS=${THREADS:-2}
OUT=${1:-out/segmenter_rules}
DEV=${DEV:-$OUT/dev_world}
DOCS=docs/benchmark
source scripts/align_score_lib.sh

[ -f out/val/world.json ] || { echo "out/val is missing: run scripts/train_models.sh" >&2; exit 1; }
mkdir -p "$OUT" "$DOCS"
if [ ! -f "$DEV/world.json" ]; then
  "$CAOA" simulate --out "$DEV" --world val --seed 77 --first-index 3000 --scenes 100 \
    --pictures 0 >"$OUT/simulate_dev.log" 2>&1
fi
no_step4="$OUT/segmenter_no_step4.json"
sed 's/"absorb_fragments":true/"absorb_fragments":false/' models/segmenter/segmenter.json \
  >"$no_step4.tmp"
grep -q '"absorb_fragments":false' "$no_step4.tmp" || { echo "step 4 not found in the model" >&2; exit 1; }
mv "$no_step4.tmp" "$no_step4"
no_wall_rule="$OUT/segmenter_no_wall_rule.json"
sed 's/"wall_end_trim_m":0.25/"wall_end_trim_m":0.0/' models/segmenter/segmenter.json \
  >"$no_wall_rule.tmp"
grep -q '"wall_end_trim_m":0.0' "$no_wall_rule.tmp" || { echo "the wall rule not found in the model" >&2; exit 1; }
mv "$no_wall_rule.tmp" "$no_wall_rule"

csv="$OUT/segmenter_rules.csv"
echo "world,scenes,gt_masks,segmenter_without_both,with_fallbacks,with_fallbacks_and_step4,shipped_without_wall_rule" >"$csv.tmp"
for world in out/val "$DEV"; do
  name=$(basename "$world")
  dir="$OUT/$name"
  mkdir -p "$dir"
  cache="$dir/cache"
  MASKS=gt align_and_score "$world" "" "$dir/gt" "$cache" "$dir/gt.log" "GT masks"
  MASKS=segmenter align_and_score "$world" "" "$dir/neither" "$cache" "$dir/neither.log" \
    "segmenter, no fallbacks, no step 4" --segmenter "$no_step4" --no-fallbacks
  MASKS=segmenter align_and_score "$world" "" "$dir/fallbacks" "$cache" "$dir/fallbacks.log" \
    "segmenter, fallbacks, no step 4" --segmenter "$no_step4"
  MASKS=segmenter align_and_score "$world" "" "$dir/shipped" "$cache" "$dir/shipped.log" \
    "segmenter, fallbacks and step 4 (shipped)"
  MASKS=segmenter align_and_score "$world" "" "$dir/no_wall_rule" "$cache" "$dir/no_wall_rule.log" \
    "segmenter, shipped without the wall rule" --segmenter "$no_wall_rule"
  scenes=$(ls "$world/scans" | wc -l)
  echo "$name,$scenes,$(percent "$dir/gt/eval.json" instance_average),$(percent "$dir/neither/eval.json" instance_average),$(percent "$dir/fallbacks/eval.json" instance_average),$(percent "$dir/shipped/eval.json" instance_average),$(percent "$dir/no_wall_rule/eval.json" instance_average)" >>"$csv.tmp"
done
mv "$csv.tmp" "$csv"
cp "$csv" "$DOCS/segmenter_rules.csv"
{
  echo "# The segmenter row's rules, switched off in turn"
  echo
  echo "CAOA + CAPCM + SEM with the shipped weights, instance average (%), \`scripts/segmenter_rules.sh\`,"
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores. Both segmenter rows without step 4 use a copy of"
  echo "the shipped segmenter with \`absorb_fragments\` false; the last column one with \`wall_end_trim_m\` 0"
  echo "(step 1's walls as before the L-shaped-room rule), all with the shipped forests."
  echo
  echo "| world | scenes | GT masks | segmenter, neither rule | + fallbacks | + fallbacks + step 4 (shipped) | shipped without the wall rule |"
  echo "|---|---:|---:|---:|---:|---:|---:|"
  tail -n +2 "$csv" | while IFS=, read -r name scenes gt neither fallbacks shipped no_wall; do
    echo "| $name | $scenes | $gt | $neither | $fallbacks | $shipped | $no_wall |"
  done
} >"$DOCS/segmenter_rules.md.tmp"
mv "$DOCS/segmenter_rules.md.tmp" "$DOCS/segmenter_rules.md"
cat "$DOCS/segmenter_rules.md"
