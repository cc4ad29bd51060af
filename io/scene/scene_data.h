// SPDX-License-Identifier: GPL-3.0-or-later
// Loading everything a scene refers to: the groom (scaled into scene units, resampled when the
// scene asks, validated), the scalp mesh and the collider meshes.
#pragma once

#include <vector>

#include "core/base/progress.h"
#include "core/base/tri_mesh.h"
#include "core/scene/scene.h"
#include "core/strand/strand_set.h"

namespace hairsr {

struct SceneData {
    SceneDesc desc;
    StrandSet groom;                      ///< rest pose, scene units
    TriMesh scalp;                        ///< empty when the scene names none
    std::vector<TriMesh> colliderMeshes;  ///< [colliders]; empty meshes for analytic ones
};

/// Reads the groom, scalp and collider meshes of `desc`. Throws IoError / FormatError /
/// ValueError naming the file (and strand) that is wrong. Warns through `progress` when the
/// groom looks like it hangs along another axis than the scene's up_axis (core/scene/up_axis.h).
SceneData loadSceneData(const SceneDesc& desc, Progress* progress = nullptr);

}  // namespace hairsr
