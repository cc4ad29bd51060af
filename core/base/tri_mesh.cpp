// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/base/tri_mesh.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "core/base/error.h"

namespace hairsr {

Box3f TriMesh::bounds() const {
    Box3f b;
    for (const Vec3f& v : vertices) b.extend(v);
    return b;
}

void TriMesh::validate(const std::string& where) const {
    for (size_t i = 0; i < vertices.size(); ++i)
        if (!isFinite(vertices[i]))
            throw ValueError(where + ": vertex " + std::to_string(i) + " is not finite");
    const int64_t n = int64_t(vertices.size());
    for (size_t t = 0; t < triangles.size(); ++t)
        for (int32_t i : triangles[t])
            if (i < 0 || i >= n)
                throw ValueError(where + ": triangle " + std::to_string(t) +
                                 " refers to vertex " + std::to_string(i) + " of " +
                                 std::to_string(n));
}

TriMesh icosphereMesh(const Vec3d& center, double radius, int levels) {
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
        // Each edge's midpoint once, pushed out to the unit sphere.
        std::map<std::pair<int, int>, int> mid;
        auto midpoint = [&](int a, int b) {
            const auto key = std::make_pair(std::min(a, b), std::max(a, b));
            const auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            const Vec3d m = (v[size_t(a)] + v[size_t(b)]) * 0.5;
            v.push_back(m / length(m));
            return mid[key] = int(v.size() - 1);
        };
        std::vector<std::array<int32_t, 3>> g;
        g.reserve(f.size() * 4);
        for (const auto& tri : f) {
            const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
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
    m.vertices.reserve(v.size());
    for (const auto& p : v) m.vertices.push_back(Vec3f(center + p * radius));
    m.triangles = std::move(f);
    return m;
}

}  // namespace hairsr
