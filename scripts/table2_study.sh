#!/usr/bin/env bash
# The CAOA paper's Table 2 on our data: CAPCM trained on each completion dataset with the same
# budget (6 epochs of 106 batches of 8 = 5,088 samples, seed 1, lr 5e-4), then CD-L1 / CD-L2
# (x 1000) on the S2C-Completion test split of the validation world (170 pairs), plus the
# PCN-style global decoder on the paper's best data. Writes out/table2/<run>/ and
# docs/completion/table2.{md,csv}.
#
# Needs the datasets of docs/completion.md ("Data") in out/datasets. Usage:
#   scripts/table2_study.sh [runs...]     (default: all; a finished run is kept, --resume)
# Environment: CAOA_STUDY_THREADS (LibTorch threads per run, 1), CAOA_STUDY_PARALLEL (runs at
# once, 2).
set -euo pipefail
cd "$(dirname "$0")/.."

CAOA=./build/caoa
DATA=out/datasets
OUT=out/table2
DOCS=docs/completion
THREADS=${CAOA_STUDY_THREADS:-1}
PARALLEL=${CAOA_STUDY_PARALLEL:-2}
BUDGET=(--epochs 6 --max-batches 106 --batch-size 8 --seed 1 --val-data "$DATA"
        --val-name s2c_train --val-split test --max-val-samples 64)

# run name | training datasets | context points | decoder | label in the table
RUNS=(
  "pcn|pcn|0|seed-upsample|PCN"
  "shapenet55|shapenet55|0|seed-upsample|ShapeNet-55"
  "shapenet34|shapenet34|0|seed-upsample|ShapeNet-34"
  "snindoor|snindoor|0|seed-upsample|SN-Indoor"
  "s2c|s2c_train|0|seed-upsample|S2C-Completion"
  "snindoor_s2c|snindoor,s2c_train|0|seed-upsample|SN-Indoor + S2C-C"
  "snindoor_s2c_ctxt|snindoor,s2c_train|1024|seed-upsample|SN-Indoor + S2C-C + Ctxt 100"
  "snindoor_s2c_ctxt_pcn_decoder|snindoor,s2c_train|1024|pcn|SN-Indoor + S2C-C + Ctxt 100, PCN-style decoder"
)
# The paper's Table 2 (ODGNet, CD x 1000 on real S2C-Completion).
declare -A PAPER=(
  [pcn]="161.521|137.124" [shapenet55]="94.103|78.029" [shapenet34]="94.014|77.893"
  [snindoor]="51.193|29.662" [s2c]="46.802|25.692" [snindoor_s2c]="34.986|4.999"
  [snindoor_s2c_ctxt]="22.471|2.3" [snindoor_s2c_ctxt_pcn_decoder]="-|-"
)

selected=("$@")
wanted() {
  [ ${#selected[@]} -eq 0 ] && return 0
  for s in "${selected[@]}"; do [ "$s" = "$1" ] && return 0; done
  return 1
}

train_and_evaluate() {
  local name=$1 sets=$2 context=$3 decoder=$4
  local dir=$OUT/$name
  mkdir -p "$dir"
  if [ ! -f "$dir/eval.json" ]; then
    "$CAOA" train capcm --data "$DATA" --name "$sets" --out "$dir" --context-points "$context" \
      --decoder "$decoder" --threads "$THREADS" --resume "${BUDGET[@]}" >"$dir/train.log" 2>&1
    "$CAOA" eval-completion --weights "$dir/weights.pt" --data "$DATA" --name s2c_val \
      --split test --threads "$THREADS" --output-json "$dir/eval.json.tmp" \
      --picture "$dir/completions.png" >"$dir/eval.log" 2>&1
    mv "$dir/eval.json.tmp" "$dir/eval.json"
  fi
  echo "[table2] $name: $(cat "$dir/eval.json")"
}

running=0
for run in "${RUNS[@]}"; do
  IFS='|' read -r name sets context decoder label <<<"$run"
  wanted "$name" || continue
  train_and_evaluate "$name" "$sets" "$context" "$decoder" &
  running=$((running + 1))
  if [ "$running" -ge "$PARALLEL" ]; then wait -n; running=$((running - 1)); fi
done
wait

# The table, from every finished run.
mkdir -p "$DOCS"
md=$DOCS/table2.md.tmp
csv=$DOCS/table2.csv.tmp
{
  echo "| Train dataset | CD-L1 x1000 (ours) | CD-L2 x1000 (ours) | CD-L1 (paper) | CD-L2 (paper) | train seconds |"
  echo "|---|---|---|---|---|---|"
} >"$md"
echo "run,label,train_datasets,context_points,decoder,cd_l1_x1000,cd_l2_x1000,paper_cd_l1,paper_cd_l2,train_seconds" >"$csv"
for run in "${RUNS[@]}"; do
  IFS='|' read -r name sets context decoder label <<<"$run"
  json=$OUT/$name/eval.json
  [ -f "$json" ] || continue
  l1=$(sed -n 's/.*"cd_l1_x1000": \([0-9.eE+-]*\).*/\1/p' "$json")
  l2=$(sed -n 's/.*"cd_l2_x1000": \([0-9.eE+-]*\).*/\1/p' "$json")
  seconds=$(awk -F, 'NR > 1 { s += $6 } END { printf "%.0f", s }' "$OUT/$name/log.csv")
  IFS='|' read -r p1 p2 <<<"${PAPER[$name]}"
  printf '| %s | %.2f | %.2f | %s | %s | %s |\n' "$label" "$l1" "$l2" "$p1" "$p2" "$seconds" >>"$md"
  echo "$name,\"$label\",\"$sets\",$context,$decoder,$l1,$l2,$p1,$p2,$seconds" >>"$csv"
done
mv "$md" "$DOCS/table2.md"
mv "$csv" "$DOCS/table2.csv"
echo "wrote $DOCS/table2.md and $DOCS/table2.csv"
