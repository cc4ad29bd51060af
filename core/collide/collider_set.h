// SPDX-License-Identifier: GPL-3.0-or-later
// ColliderSet: the solids of a scene queried as one (the minimum of their signed distances),
// with the previous transform of each collider kept so that the solver can tell a collider's
// surface velocity (for friction and for contacts that do not launch hair).
#pragma once

#include <memory>
#include <vector>

#include "core/collide/collider.h"

namespace hairsr {

class ColliderSet {
public:
    /// Takes ownership; returns the collider's index. Its current transform is kept.
    size_t add(std::unique_ptr<Collider> collider);
    size_t size() const { return mColliders.size(); }
    bool empty() const { return mColliders.empty(); }
    Collider& operator[](size_t i) { return *mColliders[i]; }
    const Collider& operator[](size_t i) const { return *mColliders[i]; }

    /// Sets every collider's transform (world-from-rest). `t.size()` must equal size()
    /// (ValueError otherwise, or for a non-finite transform, naming the collider). The
    /// transforms they had become their previous ones (see surfaceVelocity()).
    void setTransforms(const std::vector<RigidTransform>& t);
    /// Makes the previous transforms equal the current ones (zero surface velocity).
    void resetPrevious();
    /// Brings every deforming collider to scene frame `frame` (Collider::setFrame(); a level set
    /// rebuilt from that frame's mesh when the frame changes, nothing for rigid colliders).
    void setFrame(int frame, Progress* progress = nullptr);
    /// True when some collider deforms (its shape, not only its transform, changes per frame).
    bool anyDeforming() const;

    /// Minimum signed distance over all colliders at world point `p`, scene units (negative
    /// inside any of them); +infinity when the set is empty. `normal` receives the outward
    /// unit normal of the closest collider, `which` its index (-1 when empty).
    double signedDistance(const Vec3d& p, Vec3d* normal = nullptr, int* which = nullptr) const;

    /// Velocity (scene units / s) of the surface of collider `which` at world point `p`:
    /// the rigid part, as if it moved from its previous to its current transform in `dt`
    /// seconds, plus its own deformation velocity (Collider::deformationVelocity()).
    Vec3d surfaceVelocity(int which, const Vec3d& p, double dt) const;

    const RigidTransform& previousTransform(size_t i) const { return mPrevious[i]; }

private:
    std::vector<std::unique_ptr<Collider>> mColliders;
    std::vector<RigidTransform> mPrevious;
};

/// True when `t` has finite translation and a finite, non-zero rotation quaternion.
bool isFiniteTransform(const RigidTransform& t);

}  // namespace hairsr
