// SPDX-License-Identifier: GPL-3.0-or-later
// The bake's preview picture: a few frames of the written cache side by side, with the head.
#pragma once

#include <filesystem>

#include "io/scene/scene_data.h"

namespace hairsr::cli {

/// Reads up to four evenly spaced frames of `cache` and writes a contact sheet PNG to `png`:
/// the front view of the scene's up axis (`up_axis`: image up is the scene's up), every
/// collider posed per frame (meshes as they are, spheres and capsules tessellated, all shaded
/// solids that hide the hair behind them), framed on the union of hair and colliders over the
/// shown frames so that the head is in the picture and the panels line up.
void writePreview(const std::filesystem::path& cache, const std::filesystem::path& png, const SceneData& scene,
                  int firstFrame, int lastFrame);

}  // namespace hairsr::cli
