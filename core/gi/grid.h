// SPDX-License-Identifier: GPL-3.0-or-later
// UV grids over the scalp chart: texel centres, the chart mask (texels whose centre lies on the
// scalp) and stencils (up to four indices with weights) for bilinear sampling that never reads a
// masked-out texel. Texel (x, y) covers u in [x/W, (x+1)/W), v in [y/H, (y+1)/H); its index is
// y * W + x (row-major from v = 0).
#pragma once

#include <cstdint>
#include <vector>

#include "core/base/vec.h"

namespace hairsr {

class Scalp;

struct GridSpec {
    int width = 0, height = 0;
    size_t texels() const { return size_t(width) * size_t(height); }
    /// UV of the centre of texel (x, y).
    Vec2f texelUV(int x, int y) const { return {(x + 0.5f) / float(width), (y + 0.5f) / float(height)}; }
    Vec2f texelUV(size_t index) const { return texelUV(int(index % width), int(index / width)); }
    /// Throws ValueError naming `what` unless 1 <= width, height <= 8192.
    void validate(const char* what) const;
    bool operator==(const GridSpec& o) const { return width == o.width && height == o.height; }
};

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
