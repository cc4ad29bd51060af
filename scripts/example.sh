#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Sets up (Debian packages, Release build; only what is missing) and runs the main job on the
# shipped example: examples/01_head_shake (a head shake, 3,000 strands). Writes
# out/head_shake.abc and prints what was written.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/setup.sh"
cd "$here"
mkdir -p out
build/bin/hairsr scene check examples/01_head_shake/scene.json
build/bin/hairsr convert examples/01_head_shake/groom.hair --samples 16 -o out/head_shake.abc
build/bin/hairsr info out/head_shake.abc
