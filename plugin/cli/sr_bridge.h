// SPDX-License-Identifier: GPL-3.0-or-later
// The super-resolution network as a pipeline stage: loads a model (the shipped default when
// `model` is empty) and checks it fits the scene's grids.
#pragma once

#include <filesystem>

#include "core/pipeline/dense_frames.h"

namespace hairsr::cli {

/// Path of the shipped default model (models/default.hsr beside the executable's tree).
std::filesystem::path defaultModelPath();

/// Throws ModelError when the model cannot be loaded or does not fit `upres`.
SuperResolve makeSuperResolve(const std::filesystem::path& model, const Upres& upres);

}  // namespace hairsr::cli
