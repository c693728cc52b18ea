#!/usr/bin/env bash
# A simulated scan beside the real scan it imitates (issue "ScanNet twin"): the scan statistics of
# both (`caoa scan-stats`, the simulated one with the real one as reference), and the pipeline's
# behaviour on both: `caoa benchmark-scan` with ground-truth masks (caoa full, CAOA networks, FPFH)
# and with the built-in segmenter's masks, and `caoa eval-segmenter`'s instance recall at IoU 0.5.
#
# Usage: scripts/twin_vs_real.sh TWIN_WORLD [SCAN_ID] [OUT]
#   TWIN_WORLD  a world folder with scans/<id>/ and s2c_completion/per_scene/ (e.g. the twin)
#   SCAN_ID     default scene0000_00 (the real scan in ../shared/data/real/scannet)
#   OUT         default out/twin_vs_real/<id>
# Environment: CAOA (binary, default ./build/caoa), POOL (the real CAD pool, default
# out/real/pool: scripts/unpack_cad_pool.sh + `caoa library import-vox`), REAL (default
# ../shared/data/real).
# Writes OUT/comparison.md (the table of both) and every job's outputs under OUT/{real,twin}/.
set -euo pipefail
cd "$(dirname "$0")/.."
twin_world=${1:?usage: scripts/twin_vs_real.sh TWIN_WORLD [SCAN_ID] [OUT]}
scan_id=${2:-scene0000_00}
out=${3:-out/twin_vs_real/$scan_id}
caoa=${CAOA:-./build/caoa}
pool=${POOL:-out/real/pool}
real=${REAL:-../shared/data/real}
real_scan=$real/scannet/$scan_id
real_annotation=$real/s2c_completion/per_scene/s2c_v2_completion_$scan_id.json
twin_scan=$twin_world/scans/$scan_id
twin_annotation=$twin_world/s2c_completion/per_scene/s2c_v2_completion_$scan_id.json
for f in "$real_scan" "$real_annotation" "$twin_scan" "$twin_annotation" "$pool"; do
  [ -e "$f" ] || { echo "twin_vs_real: missing $f" >&2; exit 2; }
done
mkdir -p "$out"

# The real scan as a one-scan world (links, nothing copied) for eval-segmenter.
real_world=$out/real_world
mkdir -p "$real_world/scans" "$real_world/s2c_completion/per_scene"
ln -sfn "$(realpath "$real_scan")" "$real_world/scans/$scan_id"
ln -sf "$(realpath "$real_annotation")" "$real_world/s2c_completion/per_scene/"
twin_one=$out/twin_world
mkdir -p "$twin_one/scans" "$twin_one/s2c_completion/per_scene"
ln -sfn "$(realpath "$twin_scan")" "$twin_one/scans/$scan_id"
ln -sf "$(realpath "$twin_annotation")" "$twin_one/s2c_completion/per_scene/"

"$caoa" scan-stats --quiet --scans "$real_scan" --annotations "$real_annotation" --library "$pool" \
  --label "real $scan_id" --out "$out/real/stats" > /dev/null
"$caoa" scan-stats --quiet --scans "$twin_scan" --annotations "$twin_annotation" --library "$pool" \
  --label "twin $scan_id" --reference "$out/real/stats/statistics.json" \
  --out "$out/twin/stats" > /dev/null

# name -> benchmark-scan flags
declare -A variants=(
  [gt_caoa_full]="--masks gt"
  [gt_caoa_networks]="--masks gt --no-refine --no-count-assignment"
  [gt_fpfh]="--masks gt --method fpfh"
  [segmenter_caoa_full]="--masks segmenter"
)
order=(gt_caoa_full gt_caoa_networks gt_fpfh segmenter_caoa_full)
declare -A aligned
for side in real twin; do
  if [ "$side" = real ]; then scan=$real_scan annotation=$real_annotation world=$real_world
  else scan=$twin_scan annotation=$twin_annotation world=$twin_one; fi
  for name in "${order[@]}"; do
    # shellcheck disable=SC2086
    line=$("$caoa" benchmark-scan --quiet --threads 2 --scan "$scan" --annotation "$annotation" \
      --library "$pool" --cad-appearances "$annotation" ${variants[$name]} \
      --cache-dir "$out/cache" --out "$out/$side/$name" | grep "annotated objects aligned")
    aligned[$side,$name]=$(echo "$line" | sed -E 's/.*: ([0-9]+ of [0-9]+) annotated.*/\1/')
  done
  "$caoa" eval-segmenter --world "$world" --output-json "$out/$side/segmenter.json" \
    > "$out/$side/segmenter.txt" 2>&1
  aligned[$side,recall]=$(grep -m1 "at IoU 0.5" "$out/$side/segmenter.txt" |
    sed -E 's/.*recall ([0-9.]+).*/\1/')
done

{
  echo "# $scan_id: twin beside the real scan"
  echo
  echo "Made by \`scripts/twin_vs_real.sh $twin_world $scan_id $out\` on $(hostname) ($(nproc) cores), $(date -u '+%Y-%m-%d %H:%M UTC')."
  echo
  echo "## Scan statistics"
  echo
  cat "$out/twin/stats/statistics.md"
  echo
  echo "## The pipeline on both (Scan2CAD benchmark, retrieval within the scan's cad_appearances)"
  echo
  echo "| run | real | twin |"
  echo "|---|---:|---:|"
  for name in "${order[@]}"; do
    echo "| benchmark-scan $name (${variants[$name]}) | ${aligned[real,$name]} | ${aligned[twin,$name]} |"
  done
  echo "| built-in segmenter: recall at IoU 0.5 of annotated CAD objects | ${aligned[real,recall]} | ${aligned[twin,recall]} |"
  echo
  echo "Per-object tables: \`$out/{real,twin}/<run>/objects.md\`."
} > "$out/comparison.md"
cat "$out/comparison.md"
