#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Installs the Debian 12 packages ballmap needs that are missing on this machine.
# Usage: scripts/deps.sh build|test|bench   (test adds the third-party readers used by the tests, bench
# those and TetGen for the 1M-tet benchmark)
set -euo pipefail
build_pkgs=(cmake make g++ pkg-config libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev
  libopenvdb-dev libboost-iostreams-dev libtbb-dev libceres-dev libsuitesparse-dev
  libopenmesh-dev libcli11-dev nlohmann-json3-dev libgtest-dev zlib1g-dev)
test_pkgs=(python3 python3-meshio python3-numpy gmsh)
pkgs=("${build_pkgs[@]}")
[ "${1:-build}" = test ] && pkgs+=("${test_pkgs[@]}")
[ "${1:-build}" = bench ] && pkgs+=("${test_pkgs[@]}" tetgen)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -ne 0 ]; then
  echo "ballmap needs these Debian packages; install them with:" >&2
  echo "  sudo apt-get update && sudo apt-get install -y --no-install-recommends ${missing[*]}" >&2
  exit 1
fi
echo "installing: ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
