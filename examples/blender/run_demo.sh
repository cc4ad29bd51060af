#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Runs examples/blender/demo.py in a headless Blender with Blender's own files (preferences,
# caches) kept in a temporary folder instead of $HOME. Arguments go to demo.py.
#   bash examples/blender/run_demo.sh [--out out/blender_demo] [--frame 14] ...
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
bash "$here/scripts/setup_blender.sh"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/hairsr_demo.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/cache" "$tmp/config" "$tmp/scripts"
HOME="$tmp" XDG_CACHE_HOME="$tmp/cache" BLENDER_USER_CONFIG="$tmp/config" BLENDER_USER_SCRIPTS="$tmp/scripts" \
  blender -b --factory-startup -noaudio --python-exit-code 1 --python "$here/examples/blender/demo.py" -- "$@"
