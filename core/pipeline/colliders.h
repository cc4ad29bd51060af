// SPDX-License-Identifier: GPL-3.0-or-later
// Building a scene's colliders once (analytic shapes, level sets for meshes) and posing them
// per frame.
#pragma once

#include <vector>

#include "core/base/progress.h"
#include "core/base/tri_mesh.h"
#include "core/collide/collider_set.h"
#include "core/scene/scene.h"

namespace hairsr {

/// Voxel size (scene units) used for a mesh collider: its largest extent / 160, so that a head
/// gets about 1.5 mm voxels; at least the scene's collision margin / 2.
double defaultVoxelSize(const TriMesh& mesh, const SceneDesc& scene);

/// One collider per scene collider, in order. `meshes` is aligned with scene.colliders.
/// Throws ValueError for a degenerate collider, naming it.
ColliderSet buildColliders(const SceneDesc& scene, const std::vector<TriMesh>& meshes,
                           Progress* progress = nullptr);

/// Transforms of every collider at `frame`.
std::vector<RigidTransform> colliderTransforms(const SceneDesc& scene, double frame);

}  // namespace hairsr
