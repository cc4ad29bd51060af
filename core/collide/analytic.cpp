// SPDX-License-Identifier: GPL-3.0-or-later
// Sphere and capsule signed distances.
#include "core/collide/analytic.h"

#include <cmath>
#include <sstream>

#include "core/base/error.h"

namespace hairsr {

namespace {
void checkRadius(const char* what, double r) {
    if (!(std::isfinite(r) && r > 0)) {
        std::ostringstream os;
        os << what << " collider: radius = " << r << " scene units must be finite and > 0";
        throw ValueError(os.str());
    }
}
}  // namespace

SphereCollider::SphereCollider(const Vec3d& center, double radius) {
    if (!isFinite(center)) throw ValueError("sphere collider: centre is not finite");
    checkRadius("sphere", radius);
    mShape.kind = AnalyticShape::Kind::Sphere;
    mShape.a = mShape.b = center;
    mShape.radius = radius;
}

Box3d SphereCollider::restBounds() const {
    Box3d b;
    const double r = mShape.radius;
    b.extend(mShape.a - Vec3d(r, r, r));
    b.extend(mShape.a + Vec3d(r, r, r));
    return b;
}

CapsuleCollider::CapsuleCollider(const Vec3d& a, const Vec3d& b, double radius) {
    if (!isFinite(a) || !isFinite(b)) throw ValueError("capsule collider: an end is not finite");
    checkRadius("capsule", radius);
    mShape.kind = AnalyticShape::Kind::Capsule;
    mShape.a = a;
    mShape.b = b;
    mShape.radius = radius;
}

Box3d CapsuleCollider::restBounds() const {
    Box3d bb;
    const Vec3d r(mShape.radius, mShape.radius, mShape.radius);
    bb.extend(mShape.a - r); bb.extend(mShape.a + r); bb.extend(mShape.b - r); bb.extend(mShape.b + r);
    return bb;
}

}  // namespace hairsr
