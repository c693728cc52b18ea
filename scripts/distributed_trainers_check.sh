#!/usr/bin/env bash
# OCAM, retrieval and CAPCM with one process and with two data-parallel processes on this
# machine (same options, global batch as --batch-size; TCPStore on localhost), one thread each;
# prints the last row of each run's CSV log (docs/distributed.md, "How close to one process").
# SEM's comparison is scripts/measure_distributed.sh.
# Usage: scripts/distributed_trainers_check.sh CAOA_BIN WORK LIBRARY DATASET_DIR [PORT]
set -euo pipefail
caoa=$(realpath "$1")
work=$2
library=$(realpath "$3")
data=$(realpath "$4")
port=${5:-29611}
export OPENBLAS_NUM_THREADS=1
mkdir -p "$work"
cd "$work"
run() {  # name world_size command...
  local name=$1 world=$2
  shift 2
  rm -rf "$name"
  if [ "$world" = 1 ]; then
    "$@" --out "$name" > "$name.log" 2>&1
  else
    "$@" --out "$name" --world-size 2 --rank 1 --master-port "$port" > "$name.rank1.log" 2>&1 &
    local other=$!
    "$@" --out "$name" --world-size 2 --rank 0 --master-port "$port" > "$name.log" 2>&1
    wait $other
  fi
}
for world in 1 2; do
  for net in ocam retrieval; do
    run $net.$world $world "$caoa" train $net --library "$library" --dataset-dir "$data" \
      --dataset-name s2c_train --max-samples 48 --epochs 2 --batch-size 16 --threads 1 --no-resume
  done
  run capcm.$world $world "$caoa" train capcm --data "$data" --name s2c_train --epochs 2 \
    --max-batches 3 --max-val-samples 16 --batch-size 8 --threads 1
done
for net in ocam retrieval capcm; do
  for world in 1 2; do
    log=$net.$world/${net}_log.csv
    [ $net = capcm ] && log=$net.$world/log.csv
    echo "$net, $world process(es): $(head -n 1 "$log")"
    echo "  $(tail -n 1 "$log")"
  done
done
grep -h "training, " ./*.log | sed 's/^.*\] //'
