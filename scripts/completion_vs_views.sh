#!/usr/bin/env bash
# How much completion adds as scans get less complete: the validation world is simulated again
# with fewer depth frames per scan (same seed, so the same rooms and objects; 120 frames is the
# default), and CAOA is run with ground-truth masks and the shipped weights (trained on 120-frame
# scans) in three configurations: without completion (and without SEM, the benchmark's "No
# Completion" row), with CAPCM, and with CAPCM + SEM. Scored by `caoa eval` like the Scan2CAD
# benchmark. Writes out/views/<frames>/ and docs/completion/completion_vs_views.{md,csv}.
#
# Usage: scripts/completion_vs_views.sh [frames ...]   (default: 120 20 8)
set -euo pipefail
cd "$(dirname "$0")/.."

CAOA=./build/caoa
OUT=out/views
DOCS=docs/completion
THREADS=${CAOA_VIEWS_THREADS:-2}
FRAMES=("$@")
[ ${#FRAMES[@]} -gt 0 ] || FRAMES=(120 20 8)
# config | align flags | label
CONFIGS=(
  "no_completion|--no-completion --no-sem|CAOA (No Completion)"
  "capcm|--no-sem|CAOA (w/ CAPCM)"
  "capcm_sem||CAOA (w/ CAPCM+SEM)"
  "no_completion_raw|--no-completion --no-sem --no-refine|CAOA (No Completion), no refinement"
  "capcm_raw|--no-sem --no-refine|CAOA (w/ CAPCM), no refinement"
)

# shellcheck source=scripts/align_score_lib.sh
source scripts/align_score_lib.sh

for frames in "${FRAMES[@]}"; do
  world=$OUT/$frames/world
  mkdir -p "$OUT/$frames"
  # The validation world itself has 120 frames per scan: reused when it is there.
  if [ "$frames" = 120 ] && [ -f out/val/scan2cad/full_annotations.json ] && [ ! -e "$world" ]; then
    ln -s "$(realpath out/val)" "$world"
  fi
  if [ ! -f "$world/scan2cad/full_annotations.json" ]; then
    "$CAOA" simulate --out "$world" --world val --frames "$frames" --pictures 1 \
      >"$OUT/$frames/simulate.log" 2>&1
  fi
  for config in "${CONFIGS[@]}"; do
    IFS='|' read -r name flags label <<<"$config"
    dir=$OUT/$frames/$name
    [ -f "$dir/eval.json" ] && { echo "[views] $frames frames, $name: kept"; continue; }
    # shellcheck disable=SC2086  # flags are several words
    align_and_score "$world" "" "$dir" "$OUT/$frames/cache" "$OUT/$frames/$name.log" "$label" $flags
    echo "[views] $frames frames, $name: $(percent "$dir/eval.json" instance_average)%"
  done
done

mkdir -p "$DOCS"
md=$DOCS/completion_vs_views.md.tmp
csv=$DOCS/completion_vs_views.csv.tmp
{
  echo "| frames per scan | scan vertices (median) | No Completion | w/ CAPCM | w/ CAPCM+SEM | completion adds | No Completion, OCAM only | w/ CAPCM, OCAM only |"
  echo "|---:|---:|---:|---:|---:|---:|---:|---:|"
} >"$md"
echo "frames,median_vertices,no_completion,capcm,capcm_sem,completion_gain,no_completion_no_refinement,capcm_no_refinement" >"$csv"
for frames in "${FRAMES[@]}"; do
  world=$OUT/$frames/world
  vertices=$(for ply in "$world"/scans/*/*_vh_clean_2.ply; do
      grep -a -m1 '^element vertex' "$ply" | awk '{ print $3 }'
    done | sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }')
  none=$(percent "$OUT/$frames/no_completion/eval.json" instance_average)
  capcm=$(percent "$OUT/$frames/capcm/eval.json" instance_average)
  sem=$(percent "$OUT/$frames/capcm_sem/eval.json" instance_average)
  gain=$(awk -v a="$capcm" -v b="$none" 'BEGIN { printf "%+.2f", a - b }')
  none_raw=$(percent "$OUT/$frames/no_completion_raw/eval.json" instance_average)
  capcm_raw=$(percent "$OUT/$frames/capcm_raw/eval.json" instance_average)
  echo "| $frames | $vertices | $none | $capcm | $sem | $gain | $none_raw | $capcm_raw |" >>"$md"
  echo "$frames,$vertices,$none,$capcm,$sem,$gain,$none_raw,$capcm_raw" >>"$csv"
done
mv "$md" "$DOCS/completion_vs_views.md"
mv "$csv" "$DOCS/completion_vs_views.csv"
echo "wrote $DOCS/completion_vs_views.md (instance average %, ground-truth masks)"
