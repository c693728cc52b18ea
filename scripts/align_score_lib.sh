# Shared by the study scripts (sourced, not run): align a world with ground-truth masks and score it
# like the Scan2CAD benchmark. Expects CAOA and THREADS to be set.

# percent JSON FIELD: a field of a `caoa eval` JSON (a fraction), as percent with two decimals.
percent() {
  grep -o "\"$2\"[^,}]*" "$1" | head -1 | sed 's/.*: *//' | awk '{ printf "%.2f", 100 * $1 }'
}

# align_and_score WORLD MODELS DIR CACHE LOG LABEL [align flags...]: `caoa align` into DIR/align
# (MODELS "" = the shipped weights; masks $MASKS, ground truth by default), then `caoa eval` into
# DIR/eval.json (written under a temporary name and renamed); both commands' output goes to LOG.
align_and_score() {
  local world=$1 models=$2 dir=$3 cache=$4 log=$5 label=$6
  shift 6
  local models_flag=()
  [ -n "$models" ] && models_flag=(--models "$models")
  "$CAOA" align --scans "$world/scans" --library "$world/shapenet" "${models_flag[@]}" \
    --out "$dir/align" --masks "${MASKS:-gt}" --cad-appearances "$world/scan2cad/cad_appearances.json" "$@" \
    --cache-dir "$cache" --threads "$THREADS" --no-render --quiet >"$log" 2>&1
  "$CAOA" eval --annotations "$world/scan2cad/full_annotations.json" \
    --appearances "$world/scan2cad/cad_appearances.json" --predictions "$dir/align/predictions" \
    --label "$label" --output-json "$dir/eval.json.tmp" >>"$log" 2>&1
  mv "$dir/eval.json.tmp" "$dir/eval.json"
}
