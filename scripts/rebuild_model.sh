#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Rebuilds the per-strand decoder model from the code alone (docs/model.md, "Per-strand
# decoding"): simulates the procedural training and validation grooms at converged substeps
# (16) into shard folders, trains the decoder on them with validation by strand position error,
# and writes the model. Resumable: shards that exist and read back are kept, so a run cut off
# goes on where it stopped.
#   scripts/rebuild_model.sh [OUT.hsrm] [WORK_DIR]
# Defaults: out/strand.hsrm, work folder out/model_data. Environment: JOBS (dataset worker
# processes, default 2), TRAIN_SCENES (default 256), VAL_SCENES (default 8), STEPS (default
# 3000), THREADS (LibTorch threads of the training, default 2).
# Ship the result as models/default.hsrm only if it measures better than the current one on
# the held-out grooms (build/bin/learn_driver eval 2 1500 reference:16 guides:16 NEW OLD).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
out="${1:-out/strand.hsrm}"
work="${2:-out/model_data}"
jobs="${JOBS:-2}"
train_scenes="${TRAIN_SCENES:-256}"
val_scenes="${VAL_SCENES:-8}"
steps="${STEPS:-3000}"
threads="${THREADS:-2}"
hairsr=build/bin/hairsr
[ -x "$hairsr" ] || { echo "build hairsr first (scripts/setup.sh)" >&2; exit 1; }
mkdir -p "$work" "$(dirname "$out")"
start=$(date +%s)
"$hairsr" dataset --out "$work/val" --split val --scenes "$val_scenes" --frames 24 --dense 1500 \
  --substeps 16 --variety --jobs "$jobs" --progress plain
"$hairsr" dataset --out "$work/train" --split train --scenes "$train_scenes" --frames 24 --dense 1000 \
  --substeps 16 --variety --jobs "$jobs" --progress plain
data_done=$(date +%s)
"$hairsr" train --data "$work/train" --val "$work/val" --decoder strand --size default --neighbours 8 \
  --steps "$steps" --seed 1 --threads "$threads" -o "$out" --progress plain
end=$(date +%s)
echo "data sets $((data_done - start)) s, training $((end - data_done)) s, in all $((end - start)) s: $out"
