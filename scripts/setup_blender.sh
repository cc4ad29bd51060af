#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Installs what the Blender add-on tests need on Debian 12, only what is missing: Debian's
# Blender (3.4), numpy and h5py for Blender's Python (the system Python 3.11), and Mesa's
# software EGL so that Blender renders without a GPU or a display. Run as root.
set -euo pipefail

packages=(blender python3-numpy python3-h5py libegl1 libegl-mesa0)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -eq 0 ]; then
  exit 0
fi
echo "hairsr setup_blender: installing ${#missing[@]} Debian packages: ${missing[*]}" >&2
if [ "$(id -u)" -ne 0 ]; then
  echo "hairsr setup_blender: run as root (or install the packages above yourself)" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get -o DPkg::Lock::Timeout=600 update -q
apt-get -o DPkg::Lock::Timeout=600 install -y -q --no-install-recommends "${missing[@]}"
