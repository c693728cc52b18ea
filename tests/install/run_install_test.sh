#!/usr/bin/env bash
# The install test (CTest caoa_install_test; docs/install.md):
#   1. `cmake --install BUILD --prefix WORK/prefix`, and the layout is checked;
#   2. the tiny project tests/install/consumer is configured with find_package(caoa) against that
#      prefix, built and run (caoa::io: a PLY round trip, Pose9, an InputError, caoa_MODELS_DIR);
#   3. the installed `caoa` runs from another folder with CAOA_MODELS / CAOA_SEGMENTER unset: it
#      finds the models under the prefix (not the source tree), `caoa help`, a clear error for a
#      CAOA_MODELS that does not exist, and `caoa demo --work WORK/demo` aligns and scores.
# usage: run_install_test.sh BUILD_DIR WORK_DIR LIBDIR PYTHON_DIR CMAKE
set -euo pipefail
build=$1 work=$2 libdir=$3 cmake=$5
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
prefix=$work/prefix

fail() { echo "FAILED: $*" >&2; exit 1; }

rm -rf "$work"
mkdir -p "$work/elsewhere" "$work/consumer-run"
echo "== cmake --install $build --prefix $prefix"
"$cmake" --install "$build" --prefix "$prefix" > "$work/install.log" || {
  tail -20 "$work/install.log"; fail "cmake --install"; }
for path in bin/caoa "$libdir/libcaoa_io.a" "$libdir/libcaoa_pipeline.a" \
            "$libdir/cmake/caoa/caoaConfig.cmake" "$libdir/cmake/caoa/caoaConfigVersion.cmake" \
            "$libdir/cmake/caoa/caoaTargets.cmake" include/caoa/io/ply.h \
            include/caoa/geometry/pose.h include/caoa/util/version.h \
            share/caoa/models/caoa/ocam.pt share/caoa/models/caoa/manifest.json \
            share/caoa/models/pool/sem.pt share/caoa/models/segmenter/segmenter.json \
            share/doc/caoa/LICENSE share/doc/caoa/CITATION.cff; do
  [[ -e $prefix/$path ]] || fail "not installed: $prefix/$path"
done
[[ ! -e $prefix/include/caoa/testing ]] || fail "test-only headers installed"
if find "$prefix/include" -name '*_test.h' | grep -q .; then fail "*_test.h installed"; fi
if find "$prefix/$libdir" -name 'libcaoa_testing*' -o -name 'libcaoa_tiny*' | grep -q .; then
  fail "test-only libraries installed"
fi
echo "layout ok: $(find "$prefix" -type f | wc -l) files, $(du -sh "$prefix" | cut -f1)"

echo "== external project: find_package(caoa) + caoa::io"
"$cmake" -S "$source_dir/tests/install/consumer" -B "$work/consumer" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" > "$work/consumer-configure.log" 2>&1 || {
  tail -30 "$work/consumer-configure.log"; fail "configure the consumer"; }
grep "caoa 0" "$work/consumer-configure.log"
"$cmake" --build "$work/consumer" > "$work/consumer-build.log" 2>&1 || {
  tail -30 "$work/consumer-build.log"; fail "build the consumer"; }
(cd "$work/elsewhere" && "$work/consumer/caoa_consumer" "$work/consumer-run") ||
  fail "the consumer's checks"

echo "== the installed caoa, from $work/elsewhere, CAOA_MODELS and CAOA_SEGMENTER unset"
cd "$work/elsewhere"
run() { env -u CAOA_MODELS -u CAOA_SEGMENTER "$prefix/bin/caoa" "$@"; }
run help | grep -q "demo" || fail "caoa help"
version=$(run version) || true
echo "$version"
grep -qx "models $prefix/share/caoa/models/caoa" <<< "$version" ||
  fail "caoa version: the weights are not the installed ones"
grep -qx "segmenter $prefix/share/caoa/models/segmenter/segmenter.json" <<< "$version" ||
  fail "caoa version: the segmenter is not the installed one"
set +e
message=$(CAOA_MODELS="$work/no-models" "$prefix/bin/caoa" demo --work "$work/demo-none" 2>&1)
code=$?
set -e
echo "$message" | tail -1
[[ $code -eq 2 ]] || fail "CAOA_MODELS=$work/no-models: exit $code, expected 2"
grep -q "$work/no-models" <<< "$message" || fail "the error does not name \$CAOA_MODELS' folder"
[[ ! -e $work/demo-none/align ]] || fail "a demo without models wrote an alignment"

run demo --work "$work/demo" --threads 1 > "$work/demo.log" 2>&1 || {
  tail -30 "$work/demo.log"; fail "caoa demo"; }
grep -E "aligned|picture" "$work/demo.log"
picture=$(sed -n 's/^picture: //p' "$work/demo.log")
[[ -s $picture ]] || fail "caoa demo: no picture at '$picture'"
echo "install test passed"
