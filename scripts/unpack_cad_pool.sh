#!/usr/bin/env bash
# Unpacks the real Scan2CAD CAD distance fields (shared/data/real/scan2cad_cads/shapenet_vox32.tar.xz,
# 3,184 `.vox` files, 32^3) into an ignored folder, after checking the tarball's sha256 (the value
# stated in shared/data/real/README.md). Idempotent: a complete earlier unpack is kept.
#   scripts/unpack_cad_pool.sh [REAL_DATA_DIR] [OUT_DIR]
# defaults: ../shared/data/real and out/real/vox (the .vox files land in OUT_DIR/dim32/<synset>/).
set -euo pipefail
real_dir="${1:-$(dirname "$0")/../../shared/data/real}"
out_dir="${2:-out/real/vox}"
tarball="$real_dir/scan2cad_cads/shapenet_vox32.tar.xz"
expected_sha256=dbd2142d0d4b128b57b629f59a7f5448ccc1dd45837837def24ff3bc4e38c522
expected_files=3184

if [[ ! -f "$tarball" ]]; then
  echo "unpack_cad_pool: $tarball: not found (the real data folder is missing)" >&2
  exit 1
fi
if [[ -f "$out_dir/.complete" ]] && [[ "$(cat "$out_dir/.complete")" == "$expected_sha256" ]]; then
  echo "unpack_cad_pool: $out_dir already holds the unpacked pool"
  exit 0
fi
actual_sha256="$(sha256sum "$tarball" | cut -d' ' -f1)"
if [[ "$actual_sha256" != "$expected_sha256" ]]; then
  echo "unpack_cad_pool: $tarball: sha256 $actual_sha256, expected $expected_sha256" >&2
  exit 1
fi
# Unpack next to the destination and rename, so that an interrupted run leaves no half folder.
staging="$out_dir.partial"
rm -rf "$staging"
mkdir -p "$staging"
tar -xJf "$tarball" -C "$staging"
count="$(find "$staging/dim32" -name '*.vox' | wc -l)"
if [[ "$count" -ne "$expected_files" ]]; then
  echo "unpack_cad_pool: $tarball: $count .vox files, expected $expected_files" >&2
  exit 1
fi
echo "$expected_sha256" > "$staging/.complete"
rm -rf "$out_dir"
mv "$staging" "$out_dir"
echo "unpack_cad_pool: $count .vox files in $out_dir/dim32"
