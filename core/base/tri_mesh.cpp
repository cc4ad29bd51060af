// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/base/tri_mesh.h"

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

}  // namespace hairsr
