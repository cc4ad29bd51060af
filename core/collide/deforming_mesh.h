// SPDX-License-Identifier: GPL-3.0-or-later
// Deforming mesh colliders: a mesh whose vertices move per frame (a skinned body), given as
// one mesh per scene frame in world coordinates (scene units). At each frame the collider's
// level set is rebuilt from that frame's mesh (makeMeshCollider, same voxel size as the rest
// pose's), so the signed distance is exact for the frame's shape; within a frame the solver's
// substeps see the shape of the frame they step to.
//
// Surface velocity: when frame f and frame f - 1 have the same vertex count, vertex i moves at
// (x_i(f) - x_i(f - 1)) * fps, and the velocity at a point p is these vertex velocities
// interpolated with the barycentric weights of p's closest point on frame f's mesh
// (ClosestPointGrid). The velocity of frame f depends only on the meshes of f and f - 1, so a
// frame range started anywhere (a farm chunk) gets the same velocities as a whole bake. On the
// first frame of the sequence, or when the vertex counts differ (a one-time warning), the
// velocity is zero.
#pragma once

#include <functional>
#include <memory>

#include "core/collide/closest_point.h"
#include "core/collide/mesh_level_set.h"

namespace hairsr {

/// Frame `frame`'s mesh in world coordinates, scene units; throws (IoError, FormatError,
/// ValueError) when it cannot be had.
using MeshFrameFn = std::function<TriMesh(int frame)>;

struct DeformingMeshOptions {
    MeshColliderOptions levelSet;  ///< voxel size and band of every frame's level set
    double fps = 24.0;             ///< frames per second, for velocities
    int firstFrame = 1;            ///< the first frame with a mesh (its velocity is zero)
};

class DeformingMeshCollider : public Collider {
public:
    /// Builds the rest pose's level set from `rest` (scene units): the shape until the first
    /// setFrame(). Throws as makeMeshCollider(); ValueError for fps <= 0 or no `frames`.
    DeformingMeshCollider(const TriMesh& rest, const DeformingMeshOptions& options, MeshFrameFn frames,
                          Progress* progress = nullptr);

    /// Rebuilds the level set from frame `frame`'s mesh (nothing when it is the current frame)
    /// and the vertex velocities from frame - 1's mesh (kept from the previous call when that
    /// was frame - 1, read otherwise). Errors are prefixed with the frame number.
    void setFrame(int frame, Progress* progress = nullptr) override;
    bool deforms() const override { return true; }
    Vec3d deformationVelocity(const Vec3d& p) const override;
    /// Bounds of the current frame's mesh (world).
    Box3d restBounds() const override { return mLevelSet->restBounds(); }

    /// The current frame, or kRestFrame before the first setFrame().
    int frame() const { return mFrame; }
    static constexpr int kRestFrame = -2147483647 - 1;
    /// Level sets built so far (the rest pose's included) and their total time, ms.
    int rebuilds() const { return mRebuilds; }
    double rebuildMs() const { return mRebuildMs; }
    /// True when the current frame has vertex velocities (zero velocity otherwise).
    bool hasVelocities() const { return !mVelocity.empty(); }

protected:
    double restSignedDistance(const Vec3d& p, Vec3d* normal) const override;

private:
    void build(TriMesh mesh, Progress* progress);

    DeformingMeshOptions mOptions;
    MeshFrameFn mFrames;
    int mFrame = kRestFrame;
    TriMesh mMesh;                        ///< the current frame's mesh
    std::unique_ptr<Collider> mLevelSet;  ///< built from mMesh
    ClosestPointGrid mClosest;            ///< over mMesh, when velocities are known
    std::vector<Vec3d> mVelocity;         ///< [vertices] scene units / s; empty = zero
    bool mWarnedCounts = false;
    int mRebuilds = 0;
    double mRebuildMs = 0;
};

}  // namespace hairsr
