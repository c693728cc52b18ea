#!/usr/bin/env bash
# The CAOA paper's supplementary table: alignment accuracy of the whole pipeline when CAPCM is
# trained on each completion dataset. For every CAPCM of scripts/table2_study.sh (and the shipped
# one), a models folder is made that holds that capcm.pt and links every other network to the
# shipped ones (retrieval, SEM and OCAM stay fixed: they were trained on completions of the
# shipped CAPCM; out/capcm_s2c is the 6-epoch S2C-C + context CAPCM shipped before), then `caoa align` runs on the validation world with ground-truth masks and
# `caoa eval` scores it exactly like the Scan2CAD benchmark. Writes out/supplementary/<run>/ and
# docs/completion/supplementary.{md,csv}.
#
# With CAOA_SUPP_RETRAIN_OCAM=1, each CAPCM gets its own OCAM instead (trained on that CAPCM's
# completions with the shipped OCAM's command: 40 epochs, SEM from out/sem_run), the paper's
# protocol; outputs then go to out/supplementary_retrained/ and
# docs/completion/supplementary_retrained.{md,csv}. Retrieval and SEM stay the shipped ones.
#
# Usage: scripts/supplementary_capcm.sh [max scans (0 = all, default)]
set -euo pipefail
cd "$(dirname "$0")/.."

CAOA=./build/caoa
WORLD=out/val
STUDY=out/table2
RETRAIN=${CAOA_SUPP_RETRAIN_OCAM:-0}
OUT=out/supplementary
TABLE=supplementary
if [ "$RETRAIN" = 1 ]; then OUT=out/supplementary_retrained; TABLE=supplementary_retrained; fi
DOCS=docs/completion
MODELS=$(pwd)/models/caoa
MAX_SCANS=${1:-0}
THREADS=${CAOA_SUPP_THREADS:-2}

# run | capcm weights | label
RUNS=(
  "pcn|$STUDY/pcn/weights.pt|PCN"
  "shapenet55|$STUDY/shapenet55/weights.pt|ShapeNet-55"
  "shapenet34|$STUDY/shapenet34/weights.pt|ShapeNet-34"
  "snindoor|$STUDY/snindoor/weights.pt|SN-Indoor"
  "s2c|$STUDY/s2c/weights.pt|S2C-Completion"
  "snindoor_s2c|$STUDY/snindoor_s2c/weights.pt|SN-Indoor + S2C-C"
  "snindoor_s2c_ctxt|$STUDY/snindoor_s2c_ctxt/weights.pt|SN-Indoor + S2C-C + Ctxt 100"
  "s2c_ctxt_6|out/capcm_s2c/weights.pt|S2C-C + Ctxt 100, 6 epochs (shipped before 2026-12-13)"
  "shipped|$MODELS/capcm.pt|shipped capcm.pt (SN-I + S2C-C + Ctxt 100, 15 + 15 epochs)"
)
declare -A PAPER=([pcn]="55.68" [shapenet55]="70.82" [shapenet34]="70.82" [snindoor]="70.78"
                  [s2c]="71.05" [snindoor_s2c]="-" [snindoor_s2c_ctxt]="77.51" [s2c_ctxt_6]="-"
                  [shipped]="77.51")

scans=$OUT/scans.txt
mkdir -p "$OUT"
find "$WORLD/scans" -mindepth 1 -maxdepth 1 -type d | sort >"$scans.tmp"
if [ "$MAX_SCANS" -gt 0 ]; then head -n "$MAX_SCANS" "$scans.tmp" >"$scans"; rm "$scans.tmp"
else mv "$scans.tmp" "$scans"; fi

for run in "${RUNS[@]}"; do
  IFS='|' read -r name weights label <<<"$run"
  [ -f "$weights" ] || { echo "[supplementary] $name: no $weights, skipped"; continue; }
  dir=$OUT/$name
  [ -f "$dir/eval.json" ] && { echo "[supplementary] $name: kept"; continue; }
  mkdir -p "$dir/models"
  for file in "$MODELS"/*.pt; do ln -sf "$file" "$dir/models/$(basename "$file")"; done
  ln -sf "$(realpath "$weights")" "$dir/models/capcm.pt"
  if [ "$RETRAIN" = 1 ] && [ "$name" != shipped ]; then
    "$CAOA" train ocam --library out/train/shapenet --dataset-dir out/datasets \
      --dataset-name s2c_train --out "$dir/ocam" --epochs 40 --lr 5e-4 --threads 1 \
      --capcm "$weights" --sem out/sem_run/sem.ckpt >"$dir/ocam.log" 2>&1
    rm -f "$dir/models/ocam.pt"
    "$CAOA" export-weights --checkpoint "$dir/ocam/ocam.ckpt" --out "$dir/models/ocam.pt" \
      >>"$dir/ocam.log" 2>&1
  fi
  "$CAOA" align --scan-list "$scans" --library "$WORLD/shapenet" --models "$dir/models" \
    --out "$dir/align" --masks gt --cad-appearances "$WORLD/scan2cad/cad_appearances.json" \
    --cache-dir "$OUT/cache" --threads "$THREADS" --no-render --quiet >"$dir/align.log" 2>&1
  "$CAOA" eval --annotations "$WORLD/scan2cad/full_annotations.json" \
    --appearances "$WORLD/scan2cad/cad_appearances.json" --predictions "$dir/align/predictions" \
    --label "$label" --output-json "$dir/eval.json.tmp" >"$dir/eval.log" 2>&1
  mv "$dir/eval.json.tmp" "$dir/eval.json"
  echo "[supplementary] $name done"
done

mkdir -p "$DOCS"
md=$DOCS/$TABLE.md.tmp
csv=$DOCS/$TABLE.csv.tmp
{
  echo "| CAPCM trained on | class avg % (ours) | instance avg % (ours) | class avg % (paper) |"
  echo "|---|---|---|---|"
} >"$md"
echo "run,label,class_average,instance_average,paper_class_average" >"$csv"
for run in "${RUNS[@]}"; do
  IFS='|' read -r name weights label <<<"$run"
  json=$OUT/$name/eval.json
  [ -f "$json" ] || continue
  # caoa eval writes fractions; the tables show percent.
  class=$(grep -o '"class_average"[^,}]*' "$json" | head -1 | sed 's/.*: *//' |
    awk '{ printf "%.2f", 100 * $1 }')
  instance=$(grep -o '"instance_average"[^,}]*' "$json" | head -1 | sed 's/.*: *//' |
    awk '{ printf "%.2f", 100 * $1 }')
  printf '| %s | %s | %s | %s |\n' "$label" "$class" "$instance" "${PAPER[$name]}" >>"$md"
  echo "$name,\"$label\",$class,$instance,${PAPER[$name]}" >>"$csv"
done
mv "$md" "$DOCS/$TABLE.md"
mv "$csv" "$DOCS/$TABLE.csv"
echo "wrote $DOCS/$TABLE.md ($(wc -l <"$scans") scans of $WORLD, ground-truth masks)"
