// SPDX-License-Identifier: GPL-3.0-or-later
// A root frame: an orthonormal basis at a point of the scalp (tangent along dP/du, bitangent,
// outward normal). Strand deformations are stored in this frame so that they do not change when
// the head moves rigidly (docs/architecture.md).
#pragma once

#include "core/base/transform.h"

namespace hairsr {

struct Frame {
    Vec3d origin;                 ///< scene units, world space
    Vec3d tangent{1, 0, 0};       ///< unit, along dP/du projected onto the tangent plane
    Vec3d bitangent{0, 1, 0};     ///< unit, normal x tangent (roughly dP/dv)
    Vec3d normal{0, 0, 1};        ///< unit, outward scalp normal

    /// Local coordinates (t, b, n) of a world vector.
    Vec3d vectorToLocal(const Vec3d& w) const {
        return {dot(w, tangent), dot(w, bitangent), dot(w, normal)};
    }
    Vec3d vectorToWorld(const Vec3d& l) const {
        return tangent * l.x + bitangent * l.y + normal * l.z;
    }
    Vec3d pointToLocal(const Vec3d& p) const { return vectorToLocal(p - origin); }
    Vec3d pointToWorld(const Vec3d& l) const { return origin + vectorToWorld(l); }
    /// The frame carried by a rigid transform.
    Frame transformed(const RigidTransform& t) const {
        return {t.apply(origin), t.applyVector(tangent), t.applyVector(bitangent),
                t.applyVector(normal)};
    }
};

}  // namespace hairsr
