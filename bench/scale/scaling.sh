#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The scaling table of docs/benchmarks.md ("Scaling"): the bake (method sr, the shipped model)
# and the full simulation (method sim) of one held-out benchmark scene at several dense strand
# counts, each a fresh hairsr-bake process under /usr/bin/time -v (peak RSS), its per-stage
# times from --stats. Writes CSV rows
#   strands,bake_ms_per_frame,sim_ms_per_frame,bake_rss_mb,sim_rss_mb
# where ms/frame is the frame loop (guide simulation, SR, post-process, writing not overlapped):
# the bake's total less its one-time set-up (scene load, level sets, scalp and guides, model),
# divided by the frames; and a second CSV (OUT with .setup.csv) with the set-up stages.
#
#   bench/scale/scaling.sh [--build DIR] [--sizes 1000,10000,100000,1000000] [--samples 16]
#                          [--threads 2] [--substeps 16] [--work DIR] [--out docs/scaling.csv]
# Frames: 8 for the bake (4 at >= 1M strands), 4 for the simulation (2 at 100k, 1 at >= 1M).
set -euo pipefail

build=build sizes=1000,10000,100000,1000000 samples=16 threads=2 substeps=16 work="" out=docs/scaling.csv
while [ $# -gt 0 ]; do
    case "$1" in
        --build) build=$2; shift 2 ;;
        --sizes) sizes=$2; shift 2 ;;
        --samples) samples=$2; shift 2 ;;
        --threads) threads=$2; shift 2 ;;
        --substeps) substeps=$2; shift 2 ;;
        --work) work=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        -h|--help) sed -n '3,16p' "$0"; exit 0 ;;
        *) echo "scaling.sh: unknown option $1 (--help)" >&2; exit 2 ;;
    esac
done
[ -x "$build/bin/hairsr-bake" ] && [ -x "$build/bin/hairsr_bench_scene" ] ||
    { echo "scaling.sh: $build/bin/hairsr-bake and hairsr_bench_scene are needed (build them)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "scaling.sh: /usr/bin/time (GNU time) is needed for the peak RSS" >&2; exit 2; }
keep=1
if [ -z "$work" ]; then work=$(mktemp -d); keep=0; fi
cleanup() { [ "$keep" = 1 ] || rm -rf "$work"; }
trap cleanup EXIT

# stat NAME FILE: the value of a `--stats` line ("  NAME   123.4 ms"), 0 when absent.
stat() { awk -v k="$1" '{ line=$0; sub(/^ +/, "", line); if (index(line, k " ") == 1) { n=split(line, f, / +/);
         for (i = n; i >= 1; --i) if (f[i] ~ /^[0-9.]+$/) { print f[i]; exit } } } END {}' "$2" | head -1; }
rss() { awk '/Maximum resident set size/ { printf "%.0f", $NF / 1024 }' "$1"; }

# run TAG SCENE METHOD FRAMES: bakes and leaves TAG.stats / TAG.time in the work folder.
run() {
    local tag=$1 scene=$2 method=$3 frames=$4
    /usr/bin/time -v -o "$work/$tag.time" "$build/bin/hairsr-bake" "$scene" -o "$work/$tag.abc" --method "$method" \
        --frames "1-$frames" --threads "$threads" --stats --progress none 2>"$work/$tag.stats" >/dev/null
    rm -f "$work/$tag.abc"
}

echo "strands,bake_ms_per_frame,sim_ms_per_frame,bake_rss_mb,sim_rss_mb" >"$out"
setup="${out%.csv}.setup.csv"
echo "strands,load_ms,colliders_ms,scalp_guides_ms,model_ms,bake_total_ms,bake_frames,sim_total_ms,sim_frames" >"$setup"
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) cores, $threads threads, $samples samples, uptime: $(uptime)" >&2
IFS=, read -ra list <<<"$sizes"
for n in "${list[@]}"; do
    bf=8; sf=4
    [ "$n" -ge 100000 ] && sf=2
    [ "$n" -ge 1000000 ] && { bf=4; sf=1; }
    dir="$work/n$n"
    mapfile -t scenes < <("$build/bin/hairsr_bench_scene" --strands "$n" --samples "$samples" --frames 8 \
        --guide-substeps "$substeps" --substeps "$substeps" --out "$dir")
    run "sr$n" "${scenes[0]}" sr "$bf"
    run "sim$n" "${scenes[1]}" sim "$sf"
    s="$work/sr$n.stats"
    load=$(stat load "$s"); col=$(stat colliders "$s"); groom=$(stat scalp+guides "$s"); model=$(stat model "$s")
    total=$(stat total "$s"); simtotal=$(stat total "$work/sim$n.stats")
    simload=$(stat load "$work/sim$n.stats"); simcol=$(stat colliders "$work/sim$n.stats")
    bake=$(awk -v t="$total" -v a="$load" -v b="$col" -v c="$groom" -v d="$model" -v f="$bf" \
        'BEGIN { printf "%.1f", (t - a - b - c - d) / f }')
    sim=$(awk -v t="$simtotal" -v a="$simload" -v b="$simcol" -v f="$sf" 'BEGIN { printf "%.1f", (t - a - b) / f }')
    echo "$n,$bake,$sim,$(rss "$work/sr$n.time"),$(rss "$work/sim$n.time")" >>"$out"
    echo "$n,$load,$col,$groom,$model,$total,$bf,$simtotal,$sf" >>"$setup"
    echo "# $n strands done: $(tail -1 "$out"); uptime: $(uptime)" >&2
    rm -rf "$dir"
done
