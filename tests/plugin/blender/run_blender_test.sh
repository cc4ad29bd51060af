#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Runs one case of addon_tests.py in a real, headless Blender (ctest calls this; see
# CMakeLists.txt, whose blender_setup test installs Blender first). Blender's files go to a
# temporary HOME that is removed afterwards; the run is bounded by a timeout.
#   run_blender_test.sh SOURCE_DIR BINARY_DIR ADDON_ZIP CASE
set -euo pipefail
src="$1"; bin="$2"; zip="$3"; case="$4"

for f in "$bin/hairsr" "$bin/hairsr-bake" "$zip" "$(command -v blender || echo blender)"; do
  [ -e "$f" ] || { echo "run_blender_test: $f is missing (build the project; blender_setup installs Blender)" >&2; exit 1; }
done

work="$(mktemp -d "${TMPDIR:-/tmp}/hairsr_blender_${case}.XXXXXX")"
trap 'rm -rf "$work"' EXIT
export HOME="$work/home" XDG_CACHE_HOME="$work/home/.cache" XDG_CONFIG_HOME="$work/home/.config" \
       TMPDIR="$work/tmp" BLENDER_USER_CONFIG="$work/home/blender/config" \
       BLENDER_USER_SCRIPTS="$work/home/blender/scripts"
mkdir -p "$HOME" "$XDG_CACHE_HOME" "$XDG_CONFIG_HOME" "$TMPDIR" "$BLENDER_USER_CONFIG" "$BLENDER_USER_SCRIPTS"

timeout --kill-after=10 "${HAIRSR_BLENDER_TIMEOUT:-280}" \
  blender -b --factory-startup -noaudio --python-exit-code 1 \
    --python "$src/tests/plugin/blender/addon_tests.py" -- \
    --case "$case" --bin "$bin" --zip "$zip" --src "$src" --work "$work/case"
