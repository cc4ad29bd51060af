// SPDX-License-Identifier: GPL-3.0-or-later
// Brute-force signed distance to a closed triangle mesh, for tests that must not trust the
// collider code they check: the distance to every triangle, the sign by the parity of a ray's
// crossings.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/tri_mesh.h"

namespace hairsr::test {

inline double segmentDistance(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
    const Vec3d ab = b - a;
    const double t = std::clamp(dot(p - a, ab) / std::max(1e-300, dot(ab, ab)), 0.0, 1.0);
    return length(p - (a + ab * t));
}

inline double triangleDistance(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    const Vec3d n = cross(b - a, c - a);
    const double nn = dot(n, n);
    if (nn > 1e-300) {
        const Vec3d q = p - n * (dot(p - a, n) / nn);  // p projected on the plane
        const double s0 = dot(cross(b - a, q - a), n), s1 = dot(cross(c - b, q - b), n),
                     s2 = dot(cross(a - c, q - c), n);
        if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) return length(p - q);
    }
    return std::min({segmentDistance(p, a, b), segmentDistance(p, b, c), segmentDistance(p, c, a)});
}

/// Does the ray p + t d (t > 0) cross triangle (a, b, c)? (Moller-Trumbore.)
inline bool rayCrosses(const Vec3d& p, const Vec3d& d, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
    const Vec3d e1 = b - a, e2 = c - a, h = cross(d, e2);
    const double det = dot(e1, h);
    if (std::abs(det) < 1e-14) return false;
    const Vec3d s = p - a;
    const double u = dot(s, h) / det;
    if (u < 0 || u > 1) return false;
    const Vec3d q = cross(s, e1);
    const double v = dot(d, q) / det;
    if (v < 0 || u + v > 1) return false;
    return dot(e2, q) / det > 0;
}

/// Signed distance of p to the closed mesh m (negative inside), scene units.
inline double bruteSignedDistance(const TriMesh& m, const Vec3d& p) {
    double d = std::numeric_limits<double>::infinity();
    int crossings = 0;
    const Vec3d dir = normalizedOr(Vec3d(0.5773, 0.6157, 0.5362), Vec3d(1, 0, 0));  // off every axis and edge
    for (const auto& t : m.triangles) {
        const Vec3d a(m.vertices[size_t(t[0])]), b(m.vertices[size_t(t[1])]), c(m.vertices[size_t(t[2])]);
        d = std::min(d, triangleDistance(p, a, b, c));
        if (rayCrosses(p, dir, a, b, c)) ++crossings;
    }
    return crossings % 2 ? -d : d;
}

}  // namespace hairsr::test
