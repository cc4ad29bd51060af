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
//
// Frames reached again: the level sets (with their meshes and velocities) of the frames built
// so far are kept up to DeformingMeshOptions::keepBytes, so a frame range simulated several
// times (the guides' `auto` substep search runs the same frames once per candidate count)
// builds each frame once. A kept frame is the same object a rebuild would make, so results do
// not depend on what was kept.
#pragma once

#include <functional>
#include <map>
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
    /// Bytes of built frames kept for frames reached again (oldest built dropped first); 0
    /// keeps none.
    size_t keepBytes = size_t(512) << 20;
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
    Box3d restBounds() const override { return mState->levelSet->restBounds(); }
    /// The current frame's grid (its level set has the identity transform, so its rest frame
    /// is this collider's).
    const DenseLevelSet* denseLevelSet() const override { return mState->levelSet->denseLevelSet(); }

    /// The current frame, or kRestFrame before the first setFrame().
    int frame() const { return mFrame; }
    static constexpr int kRestFrame = -2147483647 - 1;
    /// Level sets built so far (the rest pose's included) and their total time, ms.
    int rebuilds() const { return mRebuilds; }
    double rebuildMs() const { return mRebuildMs; }
    /// Frames taken from the kept ones instead of being built again.
    int reuses() const { return mReuses; }
    /// True when the current frame has vertex velocities (zero velocity otherwise).
    bool hasVelocities() const { return !mState->velocity.empty(); }

protected:
    double restSignedDistance(const Vec3d& p, Vec3d* normal) const override;

private:
    /// One frame's shape: its mesh, level set and surface velocities.
    struct FrameState {
        TriMesh mesh;
        std::unique_ptr<Collider> levelSet;  ///< built from mesh
        ClosestPointGrid closest;            ///< over mesh, when velocities are known
        std::vector<Vec3d> velocity;         ///< [vertices] scene units / s; empty = zero
        size_t bytes = 0;                    ///< approximate heap bytes of all of the above
    };
    std::shared_ptr<FrameState> build(TriMesh mesh, Progress* progress);
    void keep(int frame, const std::shared_ptr<FrameState>& state);

    DeformingMeshOptions mOptions;
    MeshFrameFn mFrames;
    int mFrame = kRestFrame;
    std::shared_ptr<const FrameState> mState;  ///< the current frame's (the rest pose's first)
    std::map<int, std::shared_ptr<const FrameState>> mKept;  ///< built frames kept, by frame
    std::vector<int> mKeptOrder;                              ///< their frames, oldest first
    size_t mKeptBytes = 0;
    bool mWarnedCounts = false;
    int mRebuilds = 0, mReuses = 0;
    double mRebuildMs = 0;
};

}  // namespace hairsr
