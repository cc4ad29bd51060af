// SPDX-License-Identifier: GPL-3.0-or-later
// Analytic colliders: spheres and capsules (a segment swept by a ball), exact signed
// distances everywhere, in scene units, in the collider's rest frame.
#pragma once

#include "core/collide/analytic_shape.h"
#include "core/collide/collider.h"

namespace hairsr {

/// A ball of `radius` scene units about `center` (rest frame). Throws ValueError for a
/// non-finite centre or a radius that is not finite and > 0.
class SphereCollider : public Collider {
public:
    SphereCollider(const Vec3d& center, double radius);
    const Vec3d& center() const { return mShape.a; }
    double radius() const { return mShape.radius; }
    Box3d restBounds() const override;
    const AnalyticShape* analyticShape() const override { return &mShape; }

protected:
    double restSignedDistance(const Vec3d& p, Vec3d* normal) const override {
        return mShape.signedDistance(p, normal);
    }

private:
    AnalyticShape mShape;
};

/// The set of points within `radius` scene units of the segment [a, b] (rest frame). a == b
/// gives a sphere. Throws ValueError for non-finite ends or a radius that is not > 0.
class CapsuleCollider : public Collider {
public:
    CapsuleCollider(const Vec3d& a, const Vec3d& b, double radius);
    Box3d restBounds() const override;
    const AnalyticShape* analyticShape() const override { return &mShape; }

protected:
    double restSignedDistance(const Vec3d& p, Vec3d* normal) const override {
        return mShape.signedDistance(p, normal);
    }

private:
    AnalyticShape mShape;
};

}  // namespace hairsr
