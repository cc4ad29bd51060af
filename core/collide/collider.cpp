// SPDX-License-Identifier: GPL-3.0-or-later
// Collider: world-space queries through the rest-frame signed distance.
#include "core/collide/collider.h"

namespace hairsr {

namespace {
// RigidTransform::apply's formula (v' = v + 2w (q x v) + 2 q x (q x v)), inlined here: every
// collision query of every sample goes through it.
inline Vec3d rotateInline(const Quatd& r, const Vec3d& v) {
    const Vec3d q{r.x, r.y, r.z};
    const Vec3d t = cross(q, v) * 2.0;
    return v + t * r.w + cross(q, t);
}
}  // namespace

double Collider::signedDistance(const Vec3d& p, Vec3d* normal) const {
    const Vec3d q = rotateInline(mRestFromWorld.rotation, p) + mRestFromWorld.translation;
    Vec3d n;
    const double d = restSignedDistance(q, normal ? &n : nullptr);
    if (normal) *normal = rotateInline(mWorldFromRest.rotation, n);
    return d;
}

}  // namespace hairsr
