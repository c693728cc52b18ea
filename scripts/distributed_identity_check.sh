#!/usr/bin/env bash
# World size 1 changes nothing: the four trainers run once with a reference `caoa` (a build
# without the data-parallel layer) and once with this one, same options, and the checkpoints'
# weights fingerprints (`caoa weights-info`) must be equal. Small runs (a few steps each).
# Usage: scripts/distributed_identity_check.sh REF_CAOA NEW_CAOA WORK LIBRARY DATASET_DIR
#   LIBRARY: a CAD library; DATASET_DIR: a folder with the S2C dataset s2c_train of that
#   library (e.g. out/train/shapenet and out/datasets of scripts/train_models.sh).
set -euo pipefail
ref=$(realpath "$1")
new=$(realpath "$2")
work=$3
library=$(realpath "$4")
data=$(realpath "$5")
mkdir -p "$work"
cd "$work"
status=0
for which in ref new; do
  bin=$ref
  [ $which = new ] && bin=$new
  "$bin" train sem --library "$library" --out $which/sem --epochs 1 --batch-size 16 --threads 1 \
    --no-resume > $which.sem.log 2>&1
  for net in ocam retrieval; do
    "$bin" train $net --library "$library" --dataset-dir "$data" --dataset-name s2c_train \
      --max-samples 48 --epochs 2 --batch-size 16 --threads 1 --out $which/$net --no-resume \
      > $which.$net.log 2>&1
  done
  rm -rf $which/capcm
  "$bin" train capcm --data "$data" --name s2c_train --epochs 2 --max-batches 3 \
    --max-val-samples 16 --batch-size 8 --threads 1 --out $which/capcm > $which.capcm.log 2>&1
done
for f in sem/sem.ckpt ocam/ocam.ckpt retrieval/retrieval.ckpt capcm/checkpoint.pt; do
  a=$("$new" weights-info ref/$f | grep fingerprint)
  b=$("$new" weights-info new/$f | grep fingerprint)
  if [ "$a" = "$b" ]; then echo "same   $f $a"; else echo "DIFFER $f ref $a new $b"; status=1; fi
done
exit $status
