// SPDX-License-Identifier: GPL-3.0-or-later
// The super-resolution network as a pipeline stage: loads a model (the shipped default when
// `model` is empty) and checks it fits the scene's grids (core/learn/sr_features.h).
#pragma once

#include <filesystem>
#include <vector>

#include "core/pipeline/dense_frames.h"

namespace hairsr::cli {

/// Where the shipped default model is looked for, in order: `models/default.hsrm` two and one
/// folders above the executable (build/bin/hairsr -> models/), then in the source tree.
std::vector<std::filesystem::path> defaultModelCandidates();
/// The first candidate that exists (the first candidate when none does).
std::filesystem::path defaultModelPath();

/// Throws ModelError when the model cannot be found or loaded, or does not fit `upres`
/// (grid sizes, samples per strand, static channels: every difference is named).
SuperResolve makeSuperResolve(const std::filesystem::path& model, const Upres& upres, int threads = 0);

}  // namespace hairsr::cli
