// SPDX-License-Identifier: GPL-3.0-or-later
// A triangle mesh in scene units: the scalp, the head, mesh colliders.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/vec.h"

namespace hairsr {

struct TriMesh {
    std::string name;                              ///< object name in its file, if any
    std::vector<Vec3f> vertices;                   ///< [vertices] scene units
    std::vector<std::array<int32_t, 3>> triangles; ///< [triangles x 3] vertex indices

    size_t vertexCount() const { return vertices.size(); }
    size_t triangleCount() const { return triangles.size(); }
    Box3f bounds() const;
    /// Throws ValueError naming `where` and the triangle / vertex when an index is out of
    /// range or a vertex is not finite.
    void validate(const std::string& where) const;
};

/// A closed sphere of `radius` about `center` (scene units): the icosahedron subdivided
/// `levels` times, 20 * 4^levels outward-facing triangles. Named "icosphere".
TriMesh icosphereMesh(const Vec3d& center, double radius, int levels);

}  // namespace hairsr
