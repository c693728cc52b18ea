#!/usr/bin/env bash
# Installs the given Debian packages with apt-get when any is missing (idempotent: a no-op when
# all are present). Usage: scripts/install_packages.sh <tag> <package>...   (sourced or run)
set -euo pipefail
tag=$1
shift
missing=()
for p in "$@"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "[$tag] installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
else
  echo "[$tag] all $# Debian packages present"
fi
