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

/// The file of frame `frame` of a mesh sequence: the run of '#' in `pattern`'s file name
/// replaced by the frame number zero-padded to the run's length (body.####.obj, 7 ->
/// body.0007.obj; a longer number is written in full, a negative one as -007).
std::filesystem::path sequenceFramePath(const std::filesystem::path& pattern, int frame);

/// Frame `frame` of the mesh sequence of collider `index` (attach deforming): read, scaled by
/// the collider's unit_scale into scene units, validated. Throws IoError / FormatError /
/// ValueError naming the file and the frame.
TriMesh readColliderFrame(const SceneDesc& desc, size_t index, int frame);

/// Checks that every deforming collider's sequence has a file for each frame of [first, last];
/// throws IoError naming the collider's sequence key, how many frames are missing and the first
/// few of them (one error for all the colliders).
void checkColliderSequences(const SceneDesc& desc, int first, int last);

}  // namespace hairsr
