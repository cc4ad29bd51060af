// SPDX-License-Identifier: GPL-3.0-or-later
// ColliderSet: minimum of signed distances, per-collider previous transforms.
#include "core/collide/collider_set.h"

#include <cmath>
#include <limits>

#include "core/base/error.h"

namespace hairsr {

bool isFiniteTransform(const RigidTransform& t) {
    const Quatd& q = t.rotation;
    return isFinite(t.translation) && std::isfinite(q.w) && std::isfinite(q.x) &&
           std::isfinite(q.y) && std::isfinite(q.z) &&
           (q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z) > 1e-12;
}

size_t ColliderSet::add(std::unique_ptr<Collider> collider) {
    if (!collider) throw ValueError("ColliderSet::add: null collider");
    mPrevious.push_back(collider->transform());
    mColliders.push_back(std::move(collider));
    return mColliders.size() - 1;
}

void ColliderSet::setTransforms(const std::vector<RigidTransform>& t) {
    if (t.size() != mColliders.size())
        throw ValueError("collider transforms: got " + std::to_string(t.size()) + " for " +
                         std::to_string(mColliders.size()) + " colliders");
    for (size_t i = 0; i < t.size(); ++i)
        if (!isFiniteTransform(t[i]))
            throw ValueError("collider " + std::to_string(i) + " ('" + mColliders[i]->name() +
                             "'): transform is not finite");
    for (size_t i = 0; i < t.size(); ++i) {
        mPrevious[i] = mColliders[i]->transform();
        RigidTransform n = t[i];
        n.rotation = n.rotation.normalized();
        mColliders[i]->setTransform(n);
    }
}

void ColliderSet::resetPrevious() {
    for (size_t i = 0; i < mColliders.size(); ++i) mPrevious[i] = mColliders[i]->transform();
}

void ColliderSet::setFrame(int frame, Progress* progress) {
    for (auto& c : mColliders)
        if (c->deforms()) c->setFrame(frame, progress);
}

bool ColliderSet::anyDeforming() const {
    for (const auto& c : mColliders)
        if (c->deforms()) return true;
    return false;
}

double ColliderSet::signedDistance(const Vec3d& p, Vec3d* normal, int* which) const {
    double best = std::numeric_limits<double>::infinity();
    int bestIndex = -1;
    Vec3d n, bestN;
    for (size_t i = 0; i < mColliders.size(); ++i) {
        const double d = mColliders[i]->signedDistance(p, normal ? &n : nullptr);
        if (d < best) { best = d; bestIndex = int(i); bestN = n; }
    }
    if (normal) *normal = bestN;
    if (which) *which = bestIndex;
    return best;
}

Vec3d ColliderSet::surfaceVelocity(int which, const Vec3d& p, double dt) const {
    if (which < 0 || size_t(which) >= mColliders.size() || !(dt > 0)) return {};
    const Collider& c = *mColliders[size_t(which)];
    const Vec3d rest = c.transform().inverse().apply(p);
    Vec3d v = (p - mPrevious[size_t(which)].apply(rest)) / dt;
    if (c.deforms()) v += c.deformationVelocity(p);
    return v;
}

}  // namespace hairsr
