#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Fuzzes one reader with libFuzzer for a number of minutes (docs/testing.md):
#   scripts/fuzz.sh TARGET MINUTES [extra libFuzzer options]
#   scripts/fuzz.sh all MINUTES        every target in turn, MINUTES each
# TARGET: cyhair usc_data tressfx obj_polylines curve_cache ogawa mesh scene.
# Extra options go to libFuzzer, e.g. `-fork=1 -ignore_crashes=1` to go on after a finding.
# Builds build-fuzz/ with clang (-DHAIRSR_FUZZ=ON, ASan + UBSan + libFuzzer coverage) the first
# time; only the fuzz targets and the libraries they need are built. New interesting inputs go
# to build-fuzz/corpus/TARGET (a working copy seeded from tests/fuzz/corpus/TARGET); a crasher
# is written to tests/fuzz/corpus/TARGET/crash-<sha1> so that the test suite replays it from
# then on (commit it with the fix). The last lines printed are the run's figures: executions,
# seconds, crashes.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
targets=(cyhair usc_data tressfx obj_polylines curve_cache ogawa mesh scene)
if [ $# -lt 2 ]; then
  echo "usage: scripts/fuzz.sh TARGET|all MINUTES [libFuzzer options]" >&2
  echo "targets: ${targets[*]}" >&2
  exit 2
fi
target="$1"; minutes="$2"; shift 2
if [ "$target" = all ]; then
  for t in "${targets[@]}"; do "$0" "$t" "$minutes" "$@"; done
  exit 0
fi
ok=0; for t in "${targets[@]}"; do [ "$t" = "$target" ] && ok=1; done
if [ "$ok" -ne 1 ]; then echo "scripts/fuzz.sh: unknown target '$target' (${targets[*]})" >&2; exit 2; fi
command -v clang++ >/dev/null || { echo "scripts/fuzz.sh: needs clang (apt-get install clang)" >&2; exit 1; }

cd "$here"
build=build-fuzz
flags="-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
if [ ! -f "$build/CMakeCache.txt" ]; then
  launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DHAIRSR_FUZZ=ON -DHAIRSR_BUILD_BENCH=OFF "${launcher[@]}" \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" >/dev/null
fi
# Two runs may start at once (two targets side by side): one build at a time.
flock "$build/.build.lock" cmake --build "$build" --target "fuzz_$target" --parallel "${HAIRSR_JOBS:-2}"

work="$build/corpus/$target"
mkdir -p "$work"
cp -n tests/fuzz/corpus/"$target"/* "$work"/ 2>/dev/null || true
log="$build/fuzz_$target.log"
# One process; leaks are not crashes here (HDF5 and assimp keep global state); a failed
# allocation returns null as glibc's malloc does (HDF5 checks for it); each input
# gets at most 10 s and 2 GB.
set +e
ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
  "$build/tests/fuzz/fuzz_$target" "$work" \
  -max_total_time=$((minutes * 60)) -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
  -print_final_stats=1 -artifact_prefix="tests/fuzz/corpus/$target/" "$@" 2>&1 | tee "$log" | grep -E "^#[0-9]+ *(DONE|pulse|INITED)|ERROR|SUMMARY|crash-|timeout-|oom-" || true
rc=${PIPESTATUS[0]}
set -e
execs=$(grep -E "stat::number_of_executed_units" "$log" | awk '{print $2}' | tail -1 || true)
secs=$(grep -E "Done [0-9]+ runs in" "$log" | sed -E 's/.*in ([0-9]+) second.*/\1/' | tail -1 || true)
if [ -z "$execs" ]; then  # -fork=N mode: the last "#N: cov: ... time: Ss" line
  last=$(grep -E "^#[0-9]+: cov:" "$log" | tail -1 || true)
  execs=$(echo "$last" | sed -E 's/^#([0-9]+):.*/\1/')
  secs=$(echo "$last" | sed -E 's/.* time: ([0-9]+)s.*/\1/')
fi
crashes=$(ls tests/fuzz/corpus/"$target"/ | grep -cE '^(crash|timeout|oom|leak)-' || true)
echo "fuzz $target: executions ${execs:-?}, seconds ${secs:-?}, exit $rc, crash files in tests/fuzz/corpus/$target: $crashes"
exit $rc
