#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Sets up (Debian packages, Release build; only what is missing) and runs the main job on the
# shipped example examples/01_head_shake (a head shake, 3,000 strands on a sphere head): bakes
# the dense hair into out/head_shake.abc, writes a preview of four frames to
# out/head_shake.png, and prints what was written.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/setup.sh"
cd "$here"
mkdir -p out
build/bin/hairsr-bake examples/01_head_shake/scene.json -o out/head_shake.abc --preview out/head_shake.png --stats
build/bin/hairsr info out/head_shake.abc
echo "preview: out/head_shake.png"
