#!/usr/bin/env bash
# The scaling figures of docs/distributed.md: `caoa train sem` on a simulated library, once with
# one process and once with two data-parallel processes on this machine (FileStore rendezvous),
# each with one LibTorch intra-op thread and the same global batch. Prints rank 0's summary lines
# (steps/s, all-reduce share, bytes per step) and the weights fingerprints of both runs.
# Usage: scripts/measure_distributed.sh CAOA_BIN WORK [EPOCHS] [BATCH]
set -euo pipefail
caoa=$(realpath "$1")
work=$2
epochs=${3:-6}
batch=${4:-16}
# One intra-op thread and one BLAS thread per process (runtime.h would give BLAS the spare core).
export OPENBLAS_NUM_THREADS=1
mkdir -p "$work"
cd "$work"
if [ ! -f world/world.json ]; then
  "$caoa" simulate --out world --world tiny --scenes 1 --frames 8 --pictures 0 > simulate.log 2>&1
fi
train=(train sem --library world/shapenet --epochs "$epochs" --batch-size "$batch" --threads 1
       --no-resume)
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
"$caoa" "${train[@]}" --out one > one.log 2>&1
rm -f store
"$caoa" "${train[@]}" --out two --world-size 2 --rank 1 --init-file store \
  > two.rank1.log 2>&1 &
pid=$!
"$caoa" "${train[@]}" --out two --world-size 2 --rank 0 --init-file store \
  > two.rank0.log 2>&1
wait $pid
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
grep -h "training, " one.log two.rank0.log | sed 's/^.*\] //'
"$caoa" weights-info one/sem.ckpt two/sem.ckpt | grep -E "ckpt|fingerprint|tensors"
