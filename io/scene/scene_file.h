// SPDX-License-Identifier: GPL-3.0-or-later
// Scene files: versioned JSON (`"hairsr_scene": 1`) with paths relative to the file.
// Unknown keys and wrong types are errors that name the key path (`colliders[1].radius`).
// The format is documented in docs/formats.md#scene-files.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace hairsr {

constexpr int kSceneVersion = 1;

/// Reads and validates a scene file. Relative paths become absolute against the file's
/// folder. Throws IoError (cannot read), SceneError (bad JSON, unknown key, wrong type,
/// missing field, version) and ValueError (a value out of range), each naming the file and
/// the key path.
SceneDesc loadScene(const std::filesystem::path& file);
/// The same from JSON text; `file` is used for messages and as the base of relative paths.
SceneDesc parseScene(const std::string& jsonText, const std::filesystem::path& file);

/// Writes a scene file (atomically). Paths are written relative to the file's folder when
/// they lie below it, absolute otherwise.
void saveScene(const SceneDesc& scene, const std::filesystem::path& file);
std::string sceneToJson(const SceneDesc& scene, const std::filesystem::path& base);

/// Files a scene refers to that do not exist, as "key: path" lines (empty when all exist).
std::vector<std::string> missingSceneFiles(const SceneDesc& scene);

}  // namespace hairsr
