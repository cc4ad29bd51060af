// SPDX-License-Identifier: GPL-3.0-or-later
// Building a scene's colliders once (analytic shapes, level sets for meshes) and posing them
// per frame.
#pragma once

#include <functional>
#include <vector>

#include "core/base/progress.h"
#include "core/base/tri_mesh.h"
#include "core/collide/collider_set.h"
#include "core/scene/scene.h"
#include "core/strand/strand_set.h"

namespace hairsr {

/// Median rest length of the groom's segments, scene units (0 for a groom without segments):
/// the scale at which the post-process places samples.
double hairSegmentScale(const StrandSet& groom);

/// Voxel size (scene units) of a mesh collider without "voxel_size": the mesh's largest
/// extent / 160 (a head gets about 1.5 mm voxels), but no coarser than half the hair's segment
/// length `hairScale` (short fur on a large body; 0 = unknown) and no finer than extent / 1000
/// (bounds the level set's size); at least the scene's collision margin / 2.
double defaultVoxelSize(const TriMesh& mesh, const SceneDesc& scene, double hairScale = 0);

/// Frame `frame`'s mesh of scene collider `index` (attach deforming): world coordinates, scene
/// units (io/scene/scene_data.h readColliderFrame() reads it from the collider's sequence).
using ColliderFrameFn = std::function<TriMesh(size_t index, int frame)>;

/// One collider per scene collider, in order. `meshes` is aligned with scene.colliders; a mesh
/// collider uses its "voxel_size" or defaultVoxelSize(mesh, scene, hairScale), the rest mesh's
/// for every frame of a deforming one. A deforming collider (attach deforming) starts at its
/// rest mesh and reads its frames through `frames` (ColliderSet::setFrame(); required when
/// there is one). Throws ValueError for a degenerate collider, naming it.
ColliderSet buildColliders(const SceneDesc& scene, const std::vector<TriMesh>& meshes,
                           Progress* progress = nullptr, double hairScale = 0,
                           const ColliderFrameFn& frames = {});

/// Transforms of every collider at `frame` (identity for deforming ones: their meshes are in
/// world coordinates; their shape follows ColliderSet::setFrame()).
std::vector<RigidTransform> colliderTransforms(const SceneDesc& scene, double frame);

}  // namespace hairsr
