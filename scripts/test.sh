#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Sets up (Debian packages, Release build; only what is missing) and runs the whole test
# suite with ctest. Extra arguments go to ctest (e.g. -L unit, -R Scene).
# Without arguments (as CI runs it) it then builds build-asan/ (io modules, core/base and
# their tests with AddressSanitizer + UndefinedBehaviorSanitizer) and runs the io, core/base and
# fuzz-replay tests there too (docs/testing.md). HAIRSR_SANITIZE=0 skips that, =io forces
# it, =full adds the tools and the CLI tests (every module built a second time).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/setup.sh"
cd "$here"
ctest --test-dir build --output-on-failure --no-tests=error -j "$(nproc)" "$@"

sanitize="${HAIRSR_SANITIZE:-}"
if [ -z "$sanitize" ]; then sanitize=$([ $# -eq 0 ] && echo io || echo 0); fi
if [ "$sanitize" = io ] || [ "$sanitize" = full ]; then
  start=$(date +%s)
  cli=$([ "$sanitize" = full ] && echo ON || echo OFF)
  cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=Release -DHAIRSR_BUILD_BENCH=OFF \
    -DHAIRSR_SANITIZE=address,undefined -DHAIRSR_SANITIZE_CLI="$cli" >/dev/null
  targets=(test_io_curves test_io_input_files test_io_alembic test_io_mesh test_scene_file
           test_scene_hardening test_base_atomic_file test_base_vec test_base_huge_pages fuzz_cyhair fuzz_usc_data fuzz_tressfx
           fuzz_obj_polylines fuzz_curve_cache fuzz_ogawa fuzz_mesh fuzz_scene)
  [ "$cli" = ON ] && targets+=(hairsr hairsr-bake test_cli test_cli_inputs test_bake_job)
  cmake --build build-asan --parallel "${HAIRSR_JOBS:-$(nproc)}" --target "${targets[@]}"
  echo "hairsr tests: sanitizer configuration (build-asan, $sanitize) built in $(( $(date +%s) - start )) s" >&2
  # Leaks are not checked: libtorch, HDF5 and assimp keep global state until exit. A failed
  # allocation returns null as glibc's malloc does (HDF5 checks for it).
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:detect_stack_use_after_return=1:allocator_may_return_null=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build-asan --output-on-failure --no-tests=error -j "$(nproc)"
fi
