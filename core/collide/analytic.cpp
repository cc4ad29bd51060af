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

// Distance from p to the point c minus r; the normal points away from c (any unit vector
// when p sits on c, so a particle at the very centre still gets pushed out).
double ballDistance(const Vec3d& p, const Vec3d& c, double r, Vec3d* normal) {
    const Vec3d d = p - c;
    const double l = length(d);
    if (normal) *normal = l > 1e-300 ? d / l : Vec3d(0, 1, 0);
    return l - r;
}
}  // namespace

SphereCollider::SphereCollider(const Vec3d& center, double radius)
    : mCenter(center), mRadius(radius) {
    if (!isFinite(center)) throw ValueError("sphere collider: centre is not finite");
    checkRadius("sphere", radius);
}

Box3d SphereCollider::restBounds() const {
    Box3d b;
    b.extend(mCenter - Vec3d(mRadius, mRadius, mRadius));
    b.extend(mCenter + Vec3d(mRadius, mRadius, mRadius));
    return b;
}

double SphereCollider::restSignedDistance(const Vec3d& p, Vec3d* normal) const {
    return ballDistance(p, mCenter, mRadius, normal);
}

CapsuleCollider::CapsuleCollider(const Vec3d& a, const Vec3d& b, double radius)
    : mA(a), mB(b), mRadius(radius) {
    if (!isFinite(a) || !isFinite(b)) throw ValueError("capsule collider: an end is not finite");
    checkRadius("capsule", radius);
}

Box3d CapsuleCollider::restBounds() const {
    Box3d bb;
    const Vec3d r(mRadius, mRadius, mRadius);
    bb.extend(mA - r); bb.extend(mA + r); bb.extend(mB - r); bb.extend(mB + r);
    return bb;
}

double CapsuleCollider::restSignedDistance(const Vec3d& p, Vec3d* normal) const {
    const Vec3d ab = mB - mA;
    const double l2 = lengthSquared(ab);
    double t = l2 > 0 ? dot(p - mA, ab) / l2 : 0.0;
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    const Vec3d c = mA + ab * t;
    const Vec3d d = p - c;
    const double l = length(d);
    if (normal) {
        if (l > 1e-300) {
            *normal = d / l;
        } else {
            // On the axis: any direction perpendicular to it is a shortest way out.
            const Vec3d axis = normalizedOr(ab, Vec3d(0, 1, 0));
            Vec3d trial = std::fabs(axis.x) < 0.9 ? Vec3d(1, 0, 0) : Vec3d(0, 0, 1);
            *normal = normalizedOr(cross(axis, trial), Vec3d(0, 1, 0));
        }
    }
    return l - mRadius;
}

}  // namespace hairsr
