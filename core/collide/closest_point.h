// SPDX-License-Identifier: GPL-3.0-or-later
// Closest point on a triangle mesh, through a uniform grid of triangle buckets. Used by the
// deforming mesh collider to find where on its surface a contact is, so that the surface
// velocity there can be interpolated from the vertex velocities.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/base/tri_mesh.h"

namespace hairsr {

/// Closest point of triangle (a, b, c) to p, with its barycentric weights (wa + wb + wc = 1).
Vec3d closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, double* wa,
                             double* wb, double* wc);

struct ClosestPoint {
    int32_t triangle = -1;  ///< -1 when the mesh has no triangles
    double weights[3] = {0, 0, 0};  ///< barycentric weights of the triangle's vertices
    Vec3d point;
    double distance = 0;    ///< scene units
};

class ClosestPointGrid {
public:
    ClosestPointGrid() = default;
    /// Buckets the triangles of `mesh` (scene units) in a grid of at most 64 cells per side.
    explicit ClosestPointGrid(const TriMesh& mesh);
    /// The exact closest point of the mesh to `p` (any distance). Thread-safe.
    ClosestPoint closest(const Vec3d& p) const;

private:
    std::vector<Vec3d> mV;
    std::vector<std::array<int32_t, 3>> mT;
    Vec3d mLo;
    double mCell = 1;
    int mDim[3] = {0, 0, 0};
    std::vector<uint32_t> mStart;  ///< [cells + 1] offsets into mItems
    std::vector<int32_t> mItems;   ///< triangle indices per cell
};

}  // namespace hairsr
