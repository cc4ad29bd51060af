// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/pipeline/colliders.h"

#include <algorithm>

#include "core/base/error.h"
#include "core/collide/analytic.h"
#include "core/collide/deforming_mesh.h"
#include "core/collide/mesh_level_set.h"

namespace hairsr {

double hairSegmentScale(const StrandSet& groom) {
    std::vector<float> lengths;
    lengths.reserve(groom.pointCount());
    for (size_t s = 0; s < groom.strandCount(); ++s) {
        const Vec3f* p = groom.positions.data() + groom.offsets[s];
        for (uint32_t i = 1; i < groom.pointsOf(s); ++i) lengths.push_back(length(p[i] - p[i - 1]));
    }
    if (lengths.empty()) return 0;
    auto mid = lengths.begin() + lengths.size() / 2;
    std::nth_element(lengths.begin(), mid, lengths.end());
    return double(*mid);
}

double defaultVoxelSize(const TriMesh& mesh, const SceneDesc& scene, double hairScale) {
    const Vec3f e = mesh.bounds().size();
    const double extent = std::max({double(e.x), double(e.y), double(e.z)});
    const double margin = scene.sim.collisionMargin / scene.metresPerUnit;
    double voxel = extent / 160.0;
    if (hairScale > 0) voxel = std::max(std::min(voxel, 0.5 * hairScale), extent / 1000.0);
    return std::max(voxel, margin * 0.5);
}

double meshColliderVoxelSize(const SceneDesc& scene, size_t index, const TriMesh& mesh, double hairScale) {
    const double v = index < scene.colliders.size() ? scene.colliders[index].voxelSize : 0;
    return v > 0 ? v : defaultVoxelSize(mesh, scene, hairScale);
}

ColliderSet buildColliders(const SceneDesc& scene, const std::vector<TriMesh>& meshes,
                           Progress* progress, double hairScale, const ColliderFrameFn& frames,
                           const MeshLevelSetMaker& makeLevelSet) {
    ColliderSet set;
    for (size_t i = 0; i < scene.colliders.size(); ++i) {
        checkCancelled(progress);
        const ColliderDesc& c = scene.colliders[i];
        const std::string name = c.name.empty() ? "colliders[" + std::to_string(i) + "]" : c.name;
        std::unique_ptr<Collider> col;
        try {
            switch (c.shape) {
            case ColliderShape::Sphere: col = std::make_unique<SphereCollider>(c.center, c.radius); break;
            case ColliderShape::Capsule: col = std::make_unique<CapsuleCollider>(c.a, c.b, c.radius); break;
            case ColliderShape::Mesh: {
                if (i >= meshes.size() || meshes[i].triangleCount() == 0)
                    throw ValueError("its mesh is empty");
                const double voxel = meshColliderVoxelSize(scene, i, meshes[i], hairScale);
                if (c.attach == ColliderAttach::Deforming) {
                    if (!frames) throw ValueError("it deforms, but no reader of its mesh sequence was given");
                    DeformingMeshOptions o;
                    o.levelSet.voxelSize = voxel;
                    o.fps = scene.fps;
                    o.firstFrame = scene.frameStart;
                    col = std::make_unique<DeformingMeshCollider>(
                        meshes[i], o, [frames, i](int f) { return frames(i, f); }, progress);
                } else {
                    col = makeLevelSet ? makeLevelSet(i, meshes[i], voxel, progress)
                                       : makeMeshCollider(meshes[i], voxel, progress);
                }
                break;
            }
            }
        } catch (const ValueError& e) {
            throw ValueError("collider " + name + ": " + e.what());
        }
        col->setName(name);
        col->setTransform(scene.colliderTransform(c, scene.frameStart));
        set.add(std::move(col));
        reportProgress(progress, "colliders", int64_t(i + 1), int64_t(scene.colliders.size()));
    }
    set.resetPrevious();
    return set;
}

std::vector<RigidTransform> colliderTransforms(const SceneDesc& scene, double frame) {
    std::vector<RigidTransform> t;
    t.reserve(scene.colliders.size());
    for (const ColliderDesc& c : scene.colliders) t.push_back(scene.colliderTransform(c, frame));
    return t;
}

}  // namespace hairsr
