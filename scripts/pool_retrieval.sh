#!/bin/bash
# Retrieval on real shapes (docs/real-cad-pool.md, "Retrieval on real shapes"): SN-Indoor views of
# every model of the real CAD pool, the retrieval descriptor trained on the train models' views
# (partial points -> CAD), and top-1 / top-5 of the held-out models' views within their category,
# for the pool-trained weights and for the shipped (procedural) ones.
#   scripts/pool_retrieval.sh [POOL] [OUT]     (POOL default out/real/pool, OUT out/pool_retrieval)
# EPOCHS (default 10) and BATCH (64) from the environment. Every step keeps its finished output
# (the dataset shards with --resume, the training from its checkpoint).
set -euo pipefail
POOL=${1:-out/real/pool}
OUT=${2:-out/pool_retrieval}
EPOCHS=${EPOCHS:-10}
BATCH=${BATCH:-64}
CAOA=${CAOA:-build/caoa}

# Splits by ScanNet's scene lists (stand-in for --annotations / --scannet-meta of io/cad_labels.h).
python3 scripts/pool_split_standin.py "$POOL" "$OUT/library"
# Four partial views per model, two shards on the two cores.
for i in 0 1; do
  "$CAOA" dataset sn-indoor --cad "$OUT/library" --out "$OUT/data" --name snindoor_pool \
    --views 4 --difficulty medium --shard $i/2 --resume > "$OUT/dataset_$i.log" 2>&1 &
done
wait
"$CAOA" train retrieval --library "$OUT/library" --dataset-dir "$OUT/data" \
  --dataset-name snindoor_pool --use-partial --out "$OUT/train" --epochs "$EPOCHS" \
  --batch-size "$BATCH" --threads 1
"$CAOA" export-weights --checkpoint "$OUT/train/retrieval.ckpt" --out "$OUT/retrieval.pt"
DATA=(--library "$OUT/library" --dataset-dir "$OUT/data" --dataset-name snindoor_pool)
for weights in pool:"$OUT/retrieval.pt" shipped:models/caoa/retrieval.pt; do
  name=${weights%%:*}
  "$CAOA" eval-retrieval "${DATA[@]}" --weights "${weights#*:}" --use-partial \
    --output-json "$OUT/eval_${name}_partial.json"
  "$CAOA" eval-retrieval "${DATA[@]}" --weights "${weights#*:}" --capcm models/caoa/capcm.pt \
    --output-json "$OUT/eval_${name}_capcm.json"
done
