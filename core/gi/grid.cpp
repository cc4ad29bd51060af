// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/gi/grid.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <string>

#include "core/base/error.h"
#include "core/scalp/scalp.h"

namespace hairsr {

void GridSpec::validate(const char* what) const {
    if (width < 1 || height < 1 || width > 8192 || height > 8192)
        throw ValueError(std::string(what) + ": grid size must be 1..8192 texels per side, got " +
                         std::to_string(width) + "x" + std::to_string(height));
}

std::vector<uint8_t> chartMask(const Scalp& scalp, const GridSpec& grid) {
    grid.validate("chart mask");
    std::vector<uint8_t> mask(grid.texels(), 0);
    for (size_t i = 0; i < mask.size(); ++i) mask[i] = scalp.inChart(grid.texelUV(i)) ? 1 : 0;
    return mask;
}

TexelSampler::TexelSampler(const GridSpec& grid, std::vector<uint8_t> mask)
    : mGrid(grid), mMask(std::move(mask)) {
    grid.validate("texel sampler");
    if (mMask.size() != grid.texels())
        throw ValueError("texel sampler: mask has " + std::to_string(mMask.size()) +
                         " entries for a " + std::to_string(grid.width) + "x" +
                         std::to_string(grid.height) + " grid");
    // Multi-source BFS (4-neighbour) from the valid texels: nearest valid texel in grid steps.
    mNearestValid.assign(grid.texels(), -1);
    std::deque<int32_t> queue;
    for (size_t i = 0; i < mMask.size(); ++i)
        if (mMask[i]) { mNearestValid[i] = int32_t(i); queue.push_back(int32_t(i)); }
    if (queue.empty()) throw ValueError("texel sampler: the chart mask has no valid texel");
    while (!queue.empty()) {
        int32_t i = queue.front();
        queue.pop_front();
        int x = i % grid.width, y = i / grid.width;
        const int dx[4] = {1, -1, 0, 0}, dy[4] = {0, 0, 1, -1};
        for (int k = 0; k < 4; ++k) {
            int nx = x + dx[k], ny = y + dy[k];
            if (nx < 0 || ny < 0 || nx >= grid.width || ny >= grid.height) continue;
            int32_t j = ny * grid.width + nx;
            if (mNearestValid[j] < 0) { mNearestValid[j] = mNearestValid[i]; queue.push_back(j); }
        }
    }
}

Stencil TexelSampler::stencil(const Vec2f& uv) const {
    const int W = mGrid.width, H = mGrid.height;
    float u = std::isfinite(uv.x) ? std::clamp(uv.x, 0.0f, 1.0f) : 0.5f;
    float v = std::isfinite(uv.y) ? std::clamp(uv.y, 0.0f, 1.0f) : 0.5f;
    float fx = u * W - 0.5f, fy = v * H - 0.5f;
    int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
    float tx = fx - x0, ty = fy - y0;
    int xs[2] = {std::clamp(x0, 0, W - 1), std::clamp(x0 + 1, 0, W - 1)};
    int ys[2] = {std::clamp(y0, 0, H - 1), std::clamp(y0 + 1, 0, H - 1)};
    float wx[2] = {1 - tx, tx}, wy[2] = {1 - ty, ty};
    Stencil s;
    float total = 0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            int32_t idx = ys[j] * W + xs[i];
            float w = wx[i] * wy[j];
            if (!mMask[idx] || w <= 0) continue;
            // Clamped corners can repeat: merge.
            int found = -1;
            for (int k = 0; k < s.count; ++k) if (s.index[k] == idx) found = k;
            if (found >= 0) s.weight[found] += w; else s.add(idx, w);
            total += w;
        }
    if (s.count == 0 || total <= 0) {
        int nx = std::clamp(int(std::floor(u * W)), 0, W - 1), ny = std::clamp(int(std::floor(v * H)), 0, H - 1);
        Stencil one;
        one.add(mNearestValid[size_t(ny) * W + nx], 1.0f);
        return one;
    }
    for (int k = 0; k < s.count; ++k) s.weight[k] /= total;
    return s;
}

}  // namespace hairsr
