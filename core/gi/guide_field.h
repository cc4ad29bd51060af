// SPDX-License-Identifier: GPL-3.0-or-later
// Interpolation over guides at arbitrary positions in UV: a Delaunay triangulation of the guide
// roots' UVs (CGAL), so that any layout of guides works (the seed paper needed guides on a
// quad grid). Inside the convex hull a UV gets the barycentric weights of its triangle's three
// guides; outside, the weights of the closest point on the hull (two guides, or one at a corner).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/gi/grid.h"

namespace hairsr {

class GuideTriangulation {
public:
    GuideTriangulation() = default;
    /// `guideUVs` [guides]; throws ValueError when empty or not finite. With fewer than three
    /// non-collinear distinct guides, every UV takes its nearest guide (one weight).
    explicit GuideTriangulation(const std::vector<Vec2f>& guideUVs);

    /// Interpolation weights of the guides at `uv` (count 1 to 3, weights sum to 1).
    Stencil stencil(const Vec2f& uv) const;
    /// [triangles x 3] guide indices.
    const std::vector<std::array<int32_t, 3>>& triangles() const { return mTriangles; }
    size_t guideCount() const { return mUV.size(); }

private:
    std::vector<Vec2d> mUV;
    std::vector<std::array<int32_t, 3>> mTriangles;
    std::vector<std::array<int32_t, 2>> mHull;     ///< border edges
    int mGridN = 1;
    std::vector<uint32_t> mStart;
    std::vector<int32_t> mItems;
    double mMinU = 0, mMinV = 0, mCell = 1;
};

/// Per-texel guide weights for filling a grid from guides: one stencil per texel
/// (grid.texels()), empty where mask is 0.
std::vector<Stencil> guideStencilsForGrid(const GuideTriangulation& tri, const GridSpec& grid,
                                          const std::vector<uint8_t>& mask);

}  // namespace hairsr
