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
env -u CAOA_MODELS -u CAOA_SEGMENTER PYTHONPATH="$module_dir" /usr/bin/python3 - "$prefix" <<'PY'
import sys
import caoa
prefix = sys.argv[1]
where = getattr(caoa, "__file__", "") or ""
assert where.startswith(prefix), f"imported {where}, not the copy under {prefix}"
print(f"import caoa: {where}")
PY
