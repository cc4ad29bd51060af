#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# One-time set-up on Debian 12: install the Debian packages hairsr needs (skipped when they are
# already there), configure a Release build in build/ and build it. Safe to run again: it only
# rebuilds what changed.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

packages=(
  build-essential cmake ninja-build pkg-config
  libassimp-dev libhdf5-dev hdf5-tools libeigen3-dev
  libopenvdb-dev libboost-iostreams-dev libblosc-dev libimath-dev
  libcgal-dev libgmp-dev libmpfr-dev
  libtorch-dev libtbb-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libpng-dev
  python3-matplotlib  # the plots: scripts/plot_bench.py, plot_loss.py, plot_scaling.py (bench and train --plot)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "hairsr setup: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
  if [ "$(id -u)" -ne 0 ]; then
    echo "hairsr setup: run as root (or install the packages above yourself)" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get -o DPkg::Lock::Timeout=600 update -q
  apt-get -o DPkg::Lock::Timeout=600 install -y -q --no-install-recommends "${missing[@]}"
fi

jobs="${HAIRSR_JOBS:-$(nproc)}"
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
cmake --build build --parallel "$jobs"
