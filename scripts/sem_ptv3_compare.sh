#!/bin/bash
# SEM: the stand-in transformer against Point Transformer V3 (compact, paper) on the real CAD
# pool's symmetry labels (docs/networks.md, "SEM on Point Transformer V3"). Same data, same
# options but the architecture; one thread each, niced (the machine is shared). The paper run is
# stopped by hand when the time is up (its curve: scripts/sem_step_losses.py).
#   scripts/sem_ptv3_compare.sh [POOL] [OUT]
set -euo pipefail
pool=${1:-out/real/pool}
out=${2:-out}
real=../shared/data/real
labels=(--annotations "$real/s2c_completion/per_scene" --scannet-meta "$real/scannet/meta")
train() {  # name, extra options
  local name=$1
  shift
  nice -n 10 ./build/caoa train sem --library "$pool" "${labels[@]}" --out "$out/sem_pool_$name" \
    --threads 1 --cad-points 1024 "$@" > "$out/sem_pool_$name.log" 2>&1
}
train standin --epochs 20 &
train ptv3c --architecture ptv3 --configuration compact --epochs 10 &
wait
train ptv3p --architecture ptv3 --configuration paper --epochs 2 || true
# The held-out scores of the final weights and of the shipped pool SEM, at 1,024 and 2,048 samples.
for weights in "$out/sem_pool_standin/sem.ckpt" "$out/sem_pool_ptv3c/sem.ckpt" models/pool/sem.pt; do
  for points in 1024 2048; do
    ./build/caoa eval-sem --library "$pool" "${labels[@]}" --cad-points $points --weights "$weights" |
      tail -1 | sed "s|^|$weights, $points samples: |"
  done
done
# Parameters, multiply-adds and CPU ms per object of the three configurations.
CAOA_POOL=$pool CAOA_THREADS=1 nice -n 10 ./build/benchmarks/caoa_bench_sem
