// SPDX-License-Identifier: GPL-3.0-or-later
// Closed test meshes built in code: an axis-aligned box and an icosphere (core/base).
#pragma once

#include <algorithm>
#include <cmath>

#include "core/base/tri_mesh.h"

namespace hairsr::test {

/// Box [lo, hi] as 12 outward-facing triangles.
inline TriMesh boxMesh(const Vec3d& lo, const Vec3d& hi) {
    TriMesh m;
    m.name = "box";
    for (int c = 0; c < 8; ++c)
        m.vertices.push_back(Vec3f(float((c & 1) ? hi.x : lo.x), float((c & 2) ? hi.y : lo.y),
                                   float((c & 4) ? hi.z : lo.z)));
    const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                         {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (auto& f : q) {
        m.triangles.push_back({f[0], f[1], f[2]});
        m.triangles.push_back({f[0], f[2], f[3]});
    }
    return m;
}

/// Icosphere of `radius` about `center`, `levels` subdivisions (20 * 4^levels triangles).
inline TriMesh icosphere(const Vec3d& center, double radius, int levels) {
    return icosphereMesh(center, radius, levels);
}

}  // namespace hairsr::test
