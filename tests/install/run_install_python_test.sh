#!/usr/bin/env bash
# CTest caoa_install_python_test, after caoa_install_test (its fixture): the installed Python
# module imports with the system interpreter, from another folder, with CAOA_MODELS unset, and is
# the installed copy. Skipped (exit 77) when no module was installed (target caoa_python absent).
# usage: run_install_python_test.sh WORK_DIR PYTHON_DIR
set -euo pipefail
work=$1
prefix=$work/prefix
module_dir=$prefix/$2
if ! compgen -G "$module_dir/caoa*" > /dev/null; then
  echo "skipped: no caoa Python module in $module_dir (the build has no caoa_python target)"
  exit 77
fi
mkdir -p "$work/elsewhere"
cd "$work/elsewhere"
# The demo that caoa_install_test ran with the installed binary: the module scores its
# ground-truth-mask predictions as the binary did ("ground-truth masks: A of T annotated ...").
demo=$work/demo
line=$(grep -m1 "^ground-truth masks: " "$work/demo.log")
env -u CAOA_MODELS -u CAOA_SEGMENTER PYTHONPATH="$module_dir" /usr/bin/python3 - "$prefix" \
    "$demo" "$line" <<'PY'
import os
import re
import sys

import caoa

prefix, demo, line = sys.argv[1:4]
where = getattr(caoa, "__file__", "") or ""
assert where.startswith(prefix), f"imported {where}, not the copy under {prefix}"
print(f"import caoa: {where}")
models = caoa.pipeline.default_models_dir()
assert models == os.path.join(prefix, "share/caoa/models/caoa"), f"models found in {models}"
print(f"caoa.pipeline.default_models_dir(): {models}")
aligned, total = map(int, re.match(r"ground-truth masks: (\d+) of (\d+)", line).groups())
result = caoa.evaluate(os.path.join(demo, "world_seed7_10/scan2cad/full_annotations.json"),
                       os.path.join(demo, "align/predictions"))
assert (result.aligned, result.total) == (aligned, total), (result.aligned, result.total, line)
print(f"caoa.evaluate on the installed binary's demo: {result.aligned} of {result.total} aligned")
PY
