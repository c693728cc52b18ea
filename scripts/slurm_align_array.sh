#!/usr/bin/env bash
# One shard of `caoa align` per Slurm array task; every task writes OUT/shards/<i> (shared file
# system). Submit the array, then the merge and the evaluation once every task succeeded:
#   jid=$(sbatch --parsable --array=0-63 scripts/slurm_align_array.sh OUT \
#           --scans /data/scannet/scans --library /data/ShapeNetCore.v2 --masks segmenter)
#   sbatch --dependency=afterok:$jid --wrap "scripts/merge_align_shards.sh OUT 64 && \
#     caoa eval --annotations /data/scan2cad/full_annotations.json \
#       --appearances /data/scan2cad/cad_appearances.json --predictions OUT/predictions \
#       --output-json OUT/eval.json"
# The array's size is the shard count (N = SLURM_ARRAY_TASK_COUNT); a task that failed or was
# preempted is resubmitted with --array=<its index> and continues (--resume).
#SBATCH --job-name=caoa-align
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=04:00:00
#SBATCH --output=caoa-align-%A_%a.log
set -euo pipefail
if [ $# -lt 1 ] || [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "usage: sbatch --array=0-(N-1) $0 OUT <caoa align options other than --out, --shard>" >&2
  exit 2
fi
out=$1
shift
i=$SLURM_ARRAY_TASK_ID
n=${SLURM_ARRAY_TASK_COUNT:?this Slurm does not set SLURM_ARRAY_TASK_COUNT: use --array=0-(N-1) and export N}
mkdir -p "$out/shards"
exec "${CAOA:-caoa}" align "$@" --threads "${SLURM_CPUS_PER_TASK:-0}" --out "$out/shards/$i" \
  --shard "$i/$n" --resume --quiet
