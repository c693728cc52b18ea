#!/usr/bin/env bash
# Reproduces the weights in models/caoa (and the ablation weights that `caoa benchmark` needs,
# and the built-in segmenter of models/segmenter)
# from nothing but this repository, on the CPU. Every step is seeded; each line is the exact
# command that produced the committed file (see models/caoa/manifest.json for hashes and metrics).
# The trainings (CAPCM, retrieval, OCAMs) take about 35 minutes on a 2-core machine. Each training resumes from its checkpoint when rerun.
#
# Note: the committed weights were trained on worlds generated at commit 3d4e483. Since commit
# "simulator keeps every observed instance" the simulator writes an aggregation group for the 22%
# of annotated objects whose S2C annotation is unmatched, so worlds generated now differ from those
# (the --associate S2C builder then finds more pairs); check out 3d4e483 for steps 1-3 to
# reproduce the committed files bit for bit.
set -euo pipefail
cd "$(dirname "$0")/.."
CAOA=./build/caoa
OUT=${OUT:-out}
MODELS=${MODELS:-models/caoa}
mkdir -p "$MODELS"

# 1. Worlds (train: 150 scenes, CAD train split; val: 100 scenes, CAD test split).
$CAOA simulate --world train --out "$OUT/train"
$CAOA simulate --world val --out "$OUT/val"
# 2. S2C-Completion datasets (1 m context, geometric instance association).
$CAOA dataset s2c --world "$OUT/train" --out "$OUT/datasets" --name s2c_train --associate
$CAOA dataset s2c --world "$OUT/val" --out "$OUT/datasets" --name s2c_val --associate
# 3. CAPCM, the paper's best configuration: SN-Indoor + S2C-Completion with 1 m context (15
#    epochs of the mix), then 15 epochs on S2C-Completion alone (cosine schedule), and its score
#    on the val world's unseen models. The SN-Indoor dataset: docs/datasets.md. One LibTorch
#    thread (with two OpenBLAS threads), as the committed weights were trained: two LibTorch
#    threads were then 3x slower because OpenBLAS's own threads multiplied with them; since
#    that was fixed (nn/runtime.cc) `--threads 2` trains about 14% faster here.
$CAOA dataset sn-indoor --cad "$OUT/val/shapenet" --out "$OUT/datasets" --views 1 --difficulty medium
$CAOA train capcm --data "$OUT/datasets" --name snindoor,s2c_train --val-name s2c_train \
    --out "$OUT/capcm_mix_long" --epochs 15 --batch-size 8 --threads 1 --val-split test \
    --max-val-samples 64
$CAOA train capcm --data "$OUT/datasets" --name s2c_train --out "$OUT/capcm_mix_long_ft" \
    --epochs 15 --batch-size 8 --threads 1 --val-split test --max-val-samples 64 \
    --schedule cosine --init-weights "$OUT/capcm_mix_long/weights.pt"
$CAOA eval-completion --weights "$OUT/capcm_mix_long_ft/weights.pt" --data "$OUT/datasets" \
    --name s2c_val --split test
# 4. SEM on the library's symmetry labels (train split of the models; scored on the test split).
$CAOA train sem --library "$OUT/val/shapenet" --out "$OUT/sem_run" --epochs 8 --threads 1 \
    --cad-points 1024
# 5. Retrieval and OCAM on CAPCM's completions of the train world's S2C pairs.
$CAOA train retrieval --library "$OUT/train/shapenet" --dataset-dir "$OUT/datasets" \
    --dataset-name s2c_train --out "$OUT/retrieval_mixft" --epochs 40 --threads 1 \
    --capcm "$OUT/capcm_mix_long_ft/weights.pt"
$CAOA train ocam --library "$OUT/train/shapenet" --dataset-dir "$OUT/datasets" \
    --dataset-name s2c_train --out "$OUT/ocam_mixft" --epochs 40 --lr 5e-4 --threads 1 \
    --capcm "$OUT/capcm_mix_long_ft/weights.pt" --sem "$OUT/sem_run/sem.ckpt"
# Ablations for `caoa benchmark`: OCAM without SEM, and OCAM on the partial points without SEM.
$CAOA train ocam --library "$OUT/train/shapenet" --dataset-dir "$OUT/datasets" \
    --dataset-name s2c_train --out "$OUT/ocam_mixft_nosem" --epochs 40 --lr 5e-4 --threads 1 \
    --capcm "$OUT/capcm_mix_long_ft/weights.pt"
$CAOA train ocam --library "$OUT/train/shapenet" --dataset-dir "$OUT/datasets" \
    --dataset-name s2c_train --out "$OUT/ocam_partial_nosem" --epochs 40 --lr 5e-4 --threads 1 \
    --use-partial
# Ablations for `caoa align --no-context` and `--no-completion` (with SEM), trained on worlds and
# datasets generated at commit 8e0145b (2026-12-18): CAPCM with the shipped CAPCM's recipe but no
# context points, and OCAM on the partial points with the shipped SEM's vectors.
$CAOA train capcm --data "$OUT/datasets" --name snindoor,s2c_train --val-name s2c_train \
    --out "$OUT/capcm_noctx_mix" --epochs 15 --batch-size 8 --threads 1 --val-split test \
    --max-val-samples 64 --context-points 0
$CAOA train capcm --data "$OUT/datasets" --name s2c_train --out "$OUT/capcm_noctx_ft" \
    --epochs 15 --batch-size 8 --threads 1 --val-split test --max-val-samples 64 \
    --schedule cosine --init-weights "$OUT/capcm_noctx_mix/weights.pt" --context-points 0
$CAOA eval-completion --weights "$OUT/capcm_noctx_ft/weights.pt" --data "$OUT/datasets" \
    --name s2c_val --split test
$CAOA train ocam --library "$OUT/train/shapenet" --dataset-dir "$OUT/datasets" \
    --dataset-name s2c_train --out "$OUT/ocam_partial_sem" --epochs 40 --lr 5e-4 --threads 1 \
    --use-partial --sem "$OUT/sem_run/sem.ckpt"
# 6. The models folder.
cp "$OUT/capcm_mix_long_ft/weights.pt" "$MODELS/capcm.pt"
$CAOA export-weights --checkpoint "$OUT/sem_run/sem.ckpt" --out "$MODELS/sem.pt"
$CAOA export-weights --checkpoint "$OUT/retrieval_mixft/retrieval.ckpt" --out "$MODELS/retrieval.pt"
$CAOA export-weights --checkpoint "$OUT/ocam_mixft/ocam.ckpt" --out "$MODELS/ocam.pt"
$CAOA export-weights --checkpoint "$OUT/ocam_mixft_nosem/ocam.ckpt" --out "$MODELS/ocam_no_sem.pt"
$CAOA export-weights --checkpoint "$OUT/ocam_partial_nosem/ocam.ckpt" \
    --out "$MODELS/ocam_no_completion_no_sem.pt"
cp "$OUT/capcm_noctx_ft/weights.pt" "$MODELS/capcm_no_context.pt"
$CAOA export-weights --checkpoint "$OUT/ocam_partial_sem/ocam.ckpt" \
    --out "$MODELS/ocam_no_completion.pt"
sha256sum "$MODELS"/*.pt
# 7. The built-in segmenter (models/segmenter): trained on 900 rooms of the train world, whose
#    first 150 are $OUT/train (about 35 min to simulate and 4 min to train on 2 cores).
SEGMENTER=${SEGMENTER:-models/segmenter}
$CAOA simulate --out "$OUT/train_seg" --world train --scenes 900 --pictures 0 --resume
$CAOA train segmenter --train-world "$OUT/train_seg" --val-world "$OUT/val" --out "$SEGMENTER" \
    --seed 1 --threads 2
sha256sum "$SEGMENTER/segmenter.json"
