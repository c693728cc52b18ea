#!/usr/bin/env bash
# Companion of scripts/completion_vs_views.sh: do CAPCM and OCAM trained on sparser scans gain
# more from completion? The train world is simulated again with FRAMES depth frames per scan
# (same seed as `--world train`), its S2C-Completion dataset is built, the shipped CAPCM is
# fine-tuned on it (6 epochs, cosine), and the three OCAMs of the comparison are trained on it
# with the shipped OCAMs' commands (40 epochs): on the fine-tuned CAPCM's completions with and
# without SEM, and on the partial points without SEM. Retrieval and SEM stay the shipped ones.
# The result is scored on the FRAMES-frame validation world of completion_vs_views.sh (run that
# first), ground-truth masks, and written to docs/completion/views_retrained_<FRAMES>.{md,csv}.
#
# Usage: scripts/views_retrained.sh [FRAMES (default 20)]
set -euo pipefail
cd "$(dirname "$0")/.."

CAOA=./build/caoa
FRAMES=${1:-20}
OUT=out/views/$FRAMES
WORLD=$OUT/world
TRAIN=$OUT/train
RUN=$OUT/retrained
DOCS=docs/completion
THREADS=${CAOA_VIEWS_THREADS:-2}
SHIPPED=$(pwd)/models/caoa
[ -f "$WORLD/scan2cad/full_annotations.json" ] ||
  { echo "no $WORLD: run scripts/completion_vs_views.sh $FRAMES first" >&2; exit 1; }
mkdir -p "$RUN/models"

[ -f "$TRAIN/scan2cad/full_annotations.json" ] ||
  "$CAOA" simulate --world train --out "$TRAIN" --frames "$FRAMES" --pictures 1 >"$RUN/simulate.log" 2>&1
[ -d "$RUN/datasets/s2c_train" ] ||
  "$CAOA" dataset s2c --world "$TRAIN" --out "$RUN/datasets" --name s2c_train --associate \
    >"$RUN/dataset.log" 2>&1
[ -f "$RUN/capcm/weights.pt" ] ||
  "$CAOA" train capcm --data "$RUN/datasets" --name s2c_train --out "$RUN/capcm" --epochs 6 \
    --batch-size 8 --threads "$THREADS" --val-split test --max-val-samples 64 --schedule cosine \
    --init-weights "$SHIPPED/capcm.pt" >"$RUN/capcm.log" 2>&1
# name | flags
OCAMS=(
  "ocam|--capcm $RUN/capcm/weights.pt --sem out/sem_run/sem.ckpt"
  "ocam_no_sem|--capcm $RUN/capcm/weights.pt"
  "ocam_no_completion_no_sem|--use-partial"
)
for entry in "${OCAMS[@]}"; do
  IFS='|' read -r name flags <<<"$entry"
  [ -f "$RUN/models/$name.pt" ] && continue
  # shellcheck disable=SC2086  # flags are several words
  "$CAOA" train ocam --library "$TRAIN/shapenet" --dataset-dir "$RUN/datasets" \
    --dataset-name s2c_train --out "$RUN/$name" --epochs 40 --lr 5e-4 --threads "$THREADS" \
    $flags >"$RUN/$name.log" 2>&1
  "$CAOA" export-weights --checkpoint "$RUN/$name/ocam.ckpt" --out "$RUN/models/$name.pt" \
    >>"$RUN/$name.log" 2>&1
done
cp "$RUN/capcm/weights.pt" "$RUN/models/capcm.pt"
for file in retrieval.pt sem.pt; do ln -sf "$SHIPPED/$file" "$RUN/models/$file"; done

# shellcheck source=scripts/align_score_lib.sh
source scripts/align_score_lib.sh
CONFIGS=(
  "no_completion|--no-completion --no-sem|CAOA (No Completion)"
  "capcm|--no-sem|CAOA (w/ CAPCM)"
  "capcm_sem||CAOA (w/ CAPCM+SEM)"
)
for config in "${CONFIGS[@]}"; do
  IFS='|' read -r name flags label <<<"$config"
  dir=$RUN/eval_$name
  [ -f "$dir/eval.json" ] && continue
  # shellcheck disable=SC2086  # flags are several words
  align_and_score "$WORLD" "$RUN/models" "$dir" "$RUN/cache" "$RUN/eval_$name.log" "$label" $flags
done

none=$(percent "$RUN/eval_no_completion/eval.json" instance_average)
capcm=$(percent "$RUN/eval_capcm/eval.json" instance_average)
sem=$(percent "$RUN/eval_capcm_sem/eval.json" instance_average)
gain=$(awk -v a="$capcm" -v b="$none" 'BEGIN { printf "%+.2f", a - b }')
mkdir -p "$DOCS"
md=$DOCS/views_retrained_$FRAMES.md
{
  echo "| networks | No Completion | w/ CAPCM | w/ CAPCM+SEM | completion adds |"
  echo "|---|---:|---:|---:|---:|"
  echo "| trained on $FRAMES-frame scans (CAPCM fine-tuned, OCAMs retrained) | $none | $capcm | $sem | $gain |"
} >"$md.tmp"
echo "frames,no_completion,capcm,capcm_sem,completion_gain" >"${md%.md}.csv.tmp"
echo "$FRAMES,$none,$capcm,$sem,$gain" >>"${md%.md}.csv.tmp"
mv "$md.tmp" "$md"
mv "${md%.md}.csv.tmp" "${md%.md}.csv"
echo "wrote $md ($FRAMES-frame val world, ground-truth masks, instance average %)"
