// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/scene/motion.h"

#include <algorithm>
#include <string>

#include "core/base/error.h"

namespace hairsr {

RigidMotion::RigidMotion(std::vector<RigidKey> keys, Vec3d pivot)
    : mKeys(std::move(keys)), mPivot(pivot) {
    for (size_t i = 1; i < mKeys.size(); ++i)
        if (!(mKeys[i].frame > mKeys[i - 1].frame))
            throw ValueError("motion key " + std::to_string(i) + " at frame " +
                             std::to_string(mKeys[i].frame) +
                             " does not come after the previous key");
    for (auto& k : mKeys) k.rotation = k.rotation.normalized();
}

static RigidTransform keyTransform(const Quatd& q, const Vec3d& t, const Vec3d& pivot) {
    // x' = q (x - pivot) + pivot + t
    return {q, pivot - q.rotate(pivot) + t};
}

RigidTransform RigidMotion::at(double frame) const {
    if (mKeys.empty()) return RigidTransform::identity();
    if (frame <= mKeys.front().frame)
        return keyTransform(mKeys.front().rotation, mKeys.front().translation, mPivot);
    if (frame >= mKeys.back().frame)
        return keyTransform(mKeys.back().rotation, mKeys.back().translation, mPivot);
    auto it = std::upper_bound(mKeys.begin(), mKeys.end(), frame,
                               [](double f, const RigidKey& k) { return f < k.frame; });
    const RigidKey& b = *it;
    const RigidKey& a = *(it - 1);
    const double t = (frame - a.frame) / (b.frame - a.frame);
    const Quatd q = slerp(a.rotation, b.rotation, t);
    const Vec3d tr = a.translation * (1 - t) + b.translation * t;
    return keyTransform(q, tr, mPivot);
}

bool RigidMotion::isIdentity() const {
    for (const auto& k : mKeys) {
        if (k.translation != Vec3d()) return false;
        if (std::abs(std::abs(k.rotation.w) - 1.0) > 1e-15) return false;
    }
    return true;
}

}  // namespace hairsr
