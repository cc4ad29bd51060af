// SPDX-License-Identifier: GPL-3.0-or-later
// Colliders: solids that hair must stay out of. Each answers a signed distance (negative
// inside) and its outward gradient at a world point, with a correct answer everywhere, deep
// inside too, so that a particle that tunnelled is pushed out. Rigidly moving colliders keep
// their rest-pose geometry and transform the query point (nothing is rebuilt per frame).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/base/progress.h"
#include "core/base/transform.h"

namespace hairsr {

struct AnalyticShape;
struct DenseLevelSet;

class Collider {
public:
    virtual ~Collider() = default;

    /// Signed distance in scene units at world point `p` (negative inside) under the current
    /// transform; writes the outward unit normal (the SDF gradient) to `normal` when non-null.
    double signedDistance(const Vec3d& p, Vec3d* normal = nullptr) const;

    /// World-from-rest transform for the current time.
    void setTransform(const RigidTransform& t) { mWorldFromRest = t; mRestFromWorld = t.inverse(); }
    const RigidTransform& transform() const { return mWorldFromRest; }
    const std::string& name() const { return mName; }
    /// Bounds of the solid in its rest frame (scene units); empty when unbounded or unknown.
    /// Used to tell a teleport (a jump larger than any plausible motion) from fast motion.
    virtual Box3d restBounds() const { return {}; }
    void setName(std::string n) { mName = std::move(n); }

    /// Brings a collider whose shape changes over time (a deforming mesh) to scene frame
    /// `frame`; rigid colliders ignore it (their motion is their transform). Not thread-safe.
    virtual void setFrame(int frame, Progress* progress = nullptr) { (void)frame; (void)progress; }
    /// True for a collider whose shape changes per frame (setFrame() does something).
    virtual bool deforms() const { return false; }
    /// Velocity of the surface at world point `p` due to the shape's own deformation between
    /// the previous frame and the current one, scene units / s (zero for rigid colliders: their
    /// velocity comes from the transforms, see ColliderSet::surfaceVelocity()).
    virtual Vec3d deformationVelocity(const Vec3d& p) const { (void)p; return {}; }
    /// Approximate heap bytes of the shape (a level set's tree and dense copy); 0 when small
    /// or unknown.
    virtual size_t memoryBytes() const { return 0; }
    /// The dense grid this collider's rest-frame signed distance reads, when it has one (a
    /// mesh level set): wherever DenseLevelSet::query() answers, it gives what
    /// restSignedDistance() gives, bit for bit, so a caller in a tight loop may ask it directly
    /// (core/collide/collider_query.h). Null otherwise. Valid until the collider changes
    /// (setFrame()).
    virtual const DenseLevelSet* denseLevelSet() const { return nullptr; }
    /// The sphere or capsule this collider is (analytic_shape.h), whose signedDistance() is
    /// restSignedDistance(), bit for bit; null for other colliders.
    virtual const AnalyticShape* analyticShape() const { return nullptr; }

protected:
    /// Signed distance in the collider's rest frame.
    virtual double restSignedDistance(const Vec3d& p, Vec3d* normal) const = 0;

private:
    std::string mName;
    RigidTransform mWorldFromRest, mRestFromWorld;
};

}  // namespace hairsr
