#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Sets up (Debian packages, Release build; only what is missing) and runs the whole test
# suite with ctest. Extra arguments go to ctest (e.g. -L unit, -R Scene).
# Without arguments (as CI runs it) it then builds build-asan/ (io modules, core/base, the
# tools and their tests with AddressSanitizer + UndefinedBehaviorSanitizer) and runs the io,
# CLI and fuzz-replay tests there too (docs/testing.md). HAIRSR_SANITIZE=0 skips that,
# HAIRSR_SANITIZE=1 forces it.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/setup.sh"
cd "$here"
ctest --test-dir build --output-on-failure --no-tests=error -j "$(nproc)" "$@"

sanitize="${HAIRSR_SANITIZE:-}"
if [ -z "$sanitize" ]; then sanitize=$([ $# -eq 0 ] && echo 1 || echo 0); fi
if [ "$sanitize" = 1 ]; then
  start=$(date +%s)
  if [ ! -f build-asan/CMakeCache.txt ]; then
    cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DHAIRSR_BUILD_BENCH=OFF \
      -DHAIRSR_SANITIZE=address,undefined >/dev/null
  fi
  cmake --build build-asan --parallel "${HAIRSR_JOBS:-$(nproc)}"
  echo "hairsr tests: sanitizer configuration (build-asan) built in $(( $(date +%s) - start )) s" >&2
  # Leaks are not checked: libtorch, HDF5 and assimp keep global state until exit.
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:detect_stack_use_after_return=1:allocator_may_return_null=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure --no-tests=error -j "$(nproc)"
fi
