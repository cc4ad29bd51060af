// SPDX-License-Identifier: GPL-3.0-or-later
// Rotations (unit quaternions) and rigid transforms, used for head motion, moving colliders
// and root frames. Double precision: scenes can sit 10^4 units from the origin.
#pragma once

#include "core/base/vec.h"

namespace hairsr {

/// Unit quaternion w + (x, y, z).
struct Quatd {
    double w = 1, x = 0, y = 0, z = 0;

    static Quatd identity() { return {}; }
    /// Rotation of `angle` radians about `axis` (need not be unit; zero axis gives identity).
    static Quatd fromAxisAngle(const Vec3d& axis, double angle);
    /// Intrinsic XYZ Euler angles in radians, as Blender's default "XYZ" rotation mode:
    /// R = Rz * Ry * Rx.
    static Quatd fromEulerXYZ(const Vec3d& radians);
    /// Rotation of |r| radians about r (the exponential map).
    static Quatd fromRotationVector(const Vec3d& r);

    Quatd operator*(const Quatd& o) const;
    Quatd conjugate() const { return {w, -x, -y, -z}; }
    Quatd normalized() const;
    Vec3d rotate(const Vec3d& v) const {
        // v' = v + 2w (q x v) + 2 q x (q x v), q the vector part. Inline: every collision
        // query and every shape-constraint step goes through it.
        const Vec3d q{x, y, z};
        const Vec3d t = cross(q, v) * 2.0;
        return v + t * w + cross(q, t);
    }
    /// Rotation matrix, row-major [3x3].
    void toMatrix(double m[9]) const;
};

/// Spherical linear interpolation along the shorter arc; t in [0, 1].
Quatd slerp(const Quatd& a, const Quatd& b, double t);

/// x' = rotation * x + translation.
struct RigidTransform {
    Quatd rotation;
    Vec3d translation;

    static RigidTransform identity() { return {}; }
    Vec3d apply(const Vec3d& p) const { return rotation.rotate(p) + translation; }
    Vec3d applyVector(const Vec3d& v) const { return rotation.rotate(v); }
    RigidTransform inverse() const;
    /// (this * o)(x) = this(o(x)).
    RigidTransform operator*(const RigidTransform& o) const;
};

/// Interpolates two rigid transforms: translation linearly, rotation by slerp.
RigidTransform interpolate(const RigidTransform& a, const RigidTransform& b, double t);

}  // namespace hairsr
