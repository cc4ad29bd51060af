// SPDX-License-Identifier: GPL-3.0-or-later
// Rigid keyframed motion (the head, a moving collider): keys at frames, translation
// interpolated linearly, rotation by slerp, about a pivot. Before the first key the first
// key holds, after the last the last holds.
#pragma once

#include <vector>

#include "core/base/transform.h"

namespace hairsr {

struct RigidKey {
    double frame = 0;       ///< frame number (may be fractional)
    Vec3d translation;      ///< scene units
    Quatd rotation;         ///< about the motion's pivot
};

class RigidMotion {
public:
    RigidMotion() = default;
    /// Keys must be sorted by strictly increasing frame (checked: ValueError).
    RigidMotion(std::vector<RigidKey> keys, Vec3d pivot = {});

    /// World-from-rest transform at `frame`: x' = R (x - pivot) + pivot + t.
    RigidTransform at(double frame) const;
    bool empty() const { return mKeys.empty(); }
    /// True when every key is the identity (no motion at all).
    bool isIdentity() const;
    const std::vector<RigidKey>& keys() const { return mKeys; }
    const Vec3d& pivot() const { return mPivot; }

private:
    std::vector<RigidKey> mKeys;
    Vec3d mPivot;
};

}  // namespace hairsr
