// SPDX-License-Identifier: GPL-3.0-or-later
// The signed distances of the analytic colliders (analytic.h) as plain inline data: a sphere
// or a capsule in its rest frame. SphereCollider and CapsuleCollider answer through it, and
// ColliderQuery (collider_query.h) calls it inline, so both give the same bits.
#pragma once

#include <cmath>

#include "core/base/vec.h"

namespace hairsr {

struct AnalyticShape {
    enum class Kind { Sphere, Capsule };
    Kind kind = Kind::Sphere;
    Vec3d a, b;         ///< sphere: the centre is `a`; capsule: the segment [a, b]
    double radius = 1;  ///< scene units, > 0

    /// Signed distance at rest-frame point `p` (negative inside); the outward unit normal to
    /// `normal` when non-null.
    double signedDistance(const Vec3d& p, Vec3d* normal) const {
        if (kind == Kind::Sphere) return ballDistance(p, a, radius, normal);
        const Vec3d ab = b - a;
        const double l2 = lengthSquared(ab);
        double t = l2 > 0 ? dot(p - a, ab) / l2 : 0.0;
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        const Vec3d c = a + ab * t;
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
        return l - radius;
    }

    /// Distance from `p` to the point `c` minus `r`; the normal points away from `c` (any unit
    /// vector when `p` sits on `c`, so a particle at the very centre still gets pushed out).
    static double ballDistance(const Vec3d& p, const Vec3d& c, double r, Vec3d* normal) {
        const Vec3d d = p - c;
        const double l = length(d);
        if (normal) *normal = l > 1e-300 ? d / l : Vec3d(0, 1, 0);
        return l - r;
    }
};

}  // namespace hairsr
