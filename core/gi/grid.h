// SPDX-License-Identifier: GPL-3.0-or-later
// UV grids over the scalp chart: texel centres, the chart mask (texels whose centre lies on the
// scalp) and stencils (up to four indices with weights) for bilinear sampling that never reads a
// masked-out texel. Texel (x, y) covers u in [x/W, (x+1)/W), v in [y/H, (y+1)/H); its index is
// y * W + x (row-major from v = 0).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "core/base/vec.h"
#include "core/scene/enums.h"

namespace hairsr {

class Scalp;

/// A grid of width x height texels over a window of the chart's UV square: [origin, origin +
/// extent] (the whole square by default). A window lets a long, narrow chart (a strip of hair)
/// keep square texels and still spend the texel budget on the hair (adaptGrid()).
struct GridSpec {
    int width = 0, height = 0;
    Vec2f origin{0, 0};  ///< UV of the window's corner (texel (0, 0)'s outer corner)
    Vec2f extent{1, 1};  ///< UV size of the window, > 0 on both axes

    GridSpec() = default;
    GridSpec(int w, int h) : width(w), height(h) {}
    GridSpec(int w, int h, Vec2f o, Vec2f e) : width(w), height(h), origin(o), extent(e) {}
    size_t texels() const { return size_t(width) * size_t(height); }
    /// UV of the centre of texel (x, y).
    Vec2f texelUV(int x, int y) const {
        return {(x + 0.5f) / float(width) * extent.x + origin.x, (y + 0.5f) / float(height) * extent.y + origin.y};
    }
    Vec2f texelUV(size_t index) const { return texelUV(int(index % width), int(index / width)); }
    /// Continuous texel coordinates of `uv` (texel (x, y) spans [x, x + 1) x [y, y + 1)).
    Vec2f texelCoord(const Vec2f& uv) const {
        return {(uv.x - origin.x) / extent.x * float(width), (uv.y - origin.y) / extent.y * float(height)};
    }
    /// True when the window is the whole UV square.
    bool wholeSquare() const { return origin.x == 0 && origin.y == 0 && extent.x == 1 && extent.y == 1; }
    /// Throws ValueError naming `what` unless 1 <= width, height <= 8192 and the window is a
    /// finite, non-empty part of the UV square.
    void validate(const char* what) const;
    bool operator==(const GridSpec& o) const {
        return width == o.width && height == o.height && origin.x == o.origin.x && origin.y == o.origin.y &&
               extent.x == o.extent.x && extent.y == o.extent.y;
    }
};

/// The roots' UV bounding box's long side over its short side above which GridLayout::Auto
/// adapts the grid (a head's scalp is 1.0-1.3; a strip of hair 4-6).
constexpr float kAdaptGridAspect = 1.5f;

/// The LR and HR grids for roots at `uvs` (every strand's root UV): with Square, or Auto on a
/// chart whose roots' box has an aspect below kAdaptGridAspect, lr x lr and hr x hr texels over
/// the whole square (the grids of every head). Otherwise a window around the roots (plus one LR
/// texel each side, within the square) with about the same LR texel count (lr^2) in square
/// texels, and the HR grid the same window at hr / lr times the LR resolution.
std::pair<GridSpec, GridSpec> adaptGrids(const std::vector<Vec2f>& uvs, int lr, int hr, GridLayout layout);

/// Up to four (index, weight) pairs; the weights sum to 1 when count > 0.
struct Stencil {
    int32_t index[4] = {-1, -1, -1, -1};
    float weight[4] = {0, 0, 0, 0};
    int count = 0;
    void add(int32_t i, float w) { index[count] = i; weight[count] = w; ++count; }
};

/// [height x width] 1 where the texel centre lies on the chart (Scalp::locate), 0 outside.
std::vector<uint8_t> chartMask(const Scalp& scalp, const GridSpec& grid);

/// Bilinear sampling of a masked grid, built once per grid.
class TexelSampler {
public:
    TexelSampler() = default;
    /// `mask` [height x width]; throws ValueError when its size is wrong or it is all zero.
    TexelSampler(const GridSpec& grid, std::vector<uint8_t> mask);

    /// Bilinear weights of the (up to) four texel centres around `uv`, masked-out texels
    /// dropped and the rest renormalised; when all four are masked out, the nearest valid texel.
    /// UVs outside [0,1]^2 clamp to the border texels.
    Stencil stencil(const Vec2f& uv) const;
    const GridSpec& grid() const { return mGrid; }
    const std::vector<uint8_t>& mask() const { return mMask; }

private:
    GridSpec mGrid;
    std::vector<uint8_t> mMask;
    std::vector<int32_t> mNearestValid;  ///< [texels] nearest texel with mask 1
};

}  // namespace hairsr
