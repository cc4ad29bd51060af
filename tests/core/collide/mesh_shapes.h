// SPDX-License-Identifier: GPL-3.0-or-later
// Closed test meshes built in code: an axis-aligned box and an icosphere.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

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
    const double t = (1 + std::sqrt(5.0)) / 2;
    std::vector<Vec3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                            {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                            {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& p : v) p = p / length(p);
    std::vector<std::array<int32_t, 3>> f = {
        {0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
        {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
        {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            auto key = std::make_pair(std::min(a, b), std::max(a, b));
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            Vec3d m = (v[size_t(a)] + v[size_t(b)]) * 0.5;
            v.push_back(m / length(m));
            mid[key] = int(v.size() - 1);
            return int(v.size() - 1);
        };
        std::vector<std::array<int32_t, 3>> g;
        for (auto& tri : f) {
            int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                c = midpoint(tri[2], tri[0]);
            g.push_back({tri[0], a, c});
            g.push_back({tri[1], b, a});
            g.push_back({tri[2], c, b});
            g.push_back({a, b, c});
        }
        f.swap(g);
    }
    TriMesh m;
    m.name = "icosphere";
    for (auto& p : v) m.vertices.push_back(Vec3f(center + p * radius));
    m.triangles = f;
    return m;
}

}  // namespace hairsr::test
