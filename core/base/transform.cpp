// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/base/transform.h"

#include <cmath>

namespace hairsr {

Quatd Quatd::fromAxisAngle(const Vec3d& axis, double angle) {
    double l = length(axis);
    if (l < 1e-300) return {};
    double s = std::sin(0.5 * angle) / l;
    return {std::cos(0.5 * angle), axis.x * s, axis.y * s, axis.z * s};
}

Quatd Quatd::fromRotationVector(const Vec3d& r) {
    const double a = length(r);
    if (a < 1e-8) return Quatd{1, 0.5 * r.x, 0.5 * r.y, 0.5 * r.z}.normalized();  // sin(a/2)/a ~ 1/2
    return fromAxisAngle(r, a);
}

Quatd Quatd::fromEulerXYZ(const Vec3d& r) {
    Quatd qx = fromAxisAngle({1, 0, 0}, r.x);
    Quatd qy = fromAxisAngle({0, 1, 0}, r.y);
    Quatd qz = fromAxisAngle({0, 0, 1}, r.z);
    return (qz * qy * qx).normalized();
}

Quatd Quatd::operator*(const Quatd& o) const {
    return {w * o.w - x * o.x - y * o.y - z * o.z, w * o.x + x * o.w + y * o.z - z * o.y,
            w * o.y - x * o.z + y * o.w + z * o.x, w * o.z + x * o.y - y * o.x + z * o.w};
}

Quatd Quatd::normalized() const {
    double n = std::sqrt(w * w + x * x + y * y + z * z);
    if (n < 1e-300) return {};
    return {w / n, x / n, y / n, z / n};
}

void Quatd::toMatrix(double m[9]) const {
    m[0] = 1 - 2 * (y * y + z * z); m[1] = 2 * (x * y - w * z);     m[2] = 2 * (x * z + w * y);
    m[3] = 2 * (x * y + w * z);     m[4] = 1 - 2 * (x * x + z * z); m[5] = 2 * (y * z - w * x);
    m[6] = 2 * (x * z - w * y);     m[7] = 2 * (y * z + w * x);     m[8] = 1 - 2 * (x * x + y * y);
}

Quatd slerp(const Quatd& a, const Quatd& bIn, double t) {
    Quatd b = bIn;
    double c = a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
    if (c < 0) { b = {-b.w, -b.x, -b.y, -b.z}; c = -c; }
    double wa, wb;
    if (c > 0.9995) {
        wa = 1 - t; wb = t;  // nearly parallel: lerp, then normalise
    } else {
        double theta = std::acos(c);
        double s = std::sin(theta);
        wa = std::sin((1 - t) * theta) / s;
        wb = std::sin(t * theta) / s;
    }
    return Quatd{wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y,
                 wa * a.z + wb * b.z}.normalized();
}

RigidTransform RigidTransform::inverse() const {
    Quatd inv = rotation.conjugate();
    return {inv, -inv.rotate(translation)};
}

RigidTransform RigidTransform::operator*(const RigidTransform& o) const {
    return {(rotation * o.rotation).normalized(), rotation.rotate(o.translation) + translation};
}

RigidTransform interpolate(const RigidTransform& a, const RigidTransform& b, double t) {
    return {slerp(a.rotation, b.rotation, t), a.translation * (1 - t) + b.translation * t};
}

}  // namespace hairsr
