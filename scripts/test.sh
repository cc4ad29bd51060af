#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Sets up (Debian packages, Release build; only what is missing) and runs the whole test
# suite with ctest. Extra arguments go to ctest (e.g. -L unit, -R Scene).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/setup.sh"
cd "$here"
ctest --test-dir build --output-on-failure --no-tests=error -j "$(nproc)" "$@"
