#!/usr/bin/env bash
# ctest caoa_viewer_browser_test: a tiny simulated world aligned by `caoa align` (ground-truth
# masks, shipped weights), its page written by `caoa view` with the ground truth, then opened in
# headless Chromium by viewer_browser_test.mjs (docs/viewer.md). Exits 77 (ctest: skipped), with
# the reason, when Chromium, node or web/node_modules is missing, or the binary has no viewer.
# Usage: web/test/run_viewer_browser_test.sh CAOA_BIN [SCREENSHOT.png]
set -euo pipefail
caoa=$(realpath "$1")
here=$(realpath "$(dirname "$0")")
web=$(dirname "$here")
chromium=${CHROMIUM:-/usr/bin/chromium}
skip() { echo "SKIPPED: $*"; exit 77; }
[ -x "$chromium" ] || skip "no Chromium at $chromium (scripts/setup.sh installs Debian's chromium)"
command -v node > /dev/null || skip "no node"
[ -d "$web/node_modules/puppeteer-core" ] || skip "no $web/node_modules (run npm ci in web/)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
screenshot=${2:-$work/viewer.png}
cd "$work"
"$caoa" simulate --out world --world tiny --scenes 1 --frames 16 --pictures 0 > simulate.log 2>&1
scan=$(basename "$(ls -d world/scans/*/ | head -1)")
"$caoa" align --scans "world/scans/$scan" --library world/shapenet --masks gt --threads 1 \
  --out result --quiet > align.log 2>&1
if ! "$caoa" view --result result --scan "world/scans/$scan" \
     --annotation world/scan2cad/full_annotations.json --out view > view.log 2>&1; then
  grep -q "built without the viewer's script" view.log && skip "$(cat view.log)"
  cat view.log; exit 1
fi
cat view.log
node "$here/viewer_browser_test.mjs" --page "view/$scan.html" \
  --alignment "result/scans/$scan/alignment.json" --csv "result/predictions/$scan.csv" \
  --annotation world/scan2cad/full_annotations.json --scan-id "$scan" \
  --screenshot "$screenshot" --chromium "$chromium"
