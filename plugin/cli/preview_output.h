// SPDX-License-Identifier: GPL-3.0-or-later
// The bake's preview picture: a few frames of the written cache side by side, with the head.
#pragma once

#include <filesystem>

#include "io/scene/scene_data.h"

namespace hairsr::cli {

/// Reads up to four evenly spaced frames of `cache` (bounded memory: one frame at a time) and
/// writes a contact sheet PNG to `png`, drawing the scene's collider meshes posed per frame.
void writePreview(const std::filesystem::path& cache, const std::filesystem::path& png, const SceneData& scene,
                  int firstFrame, int lastFrame);

}  // namespace hairsr::cli
