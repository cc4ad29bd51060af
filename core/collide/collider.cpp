// SPDX-License-Identifier: GPL-3.0-or-later
// Collider: world-space queries through the rest-frame signed distance.
#include "core/collide/collider.h"

namespace hairsr {

double Collider::signedDistance(const Vec3d& p, Vec3d* normal) const {
    const Vec3d q = mRestFromWorld.apply(p);
    Vec3d n;
    const double d = restSignedDistance(q, normal ? &n : nullptr);
    if (normal) *normal = mWorldFromRest.applyVector(n);
    return d;
}

}  // namespace hairsr
