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
    const bool finite = std::isfinite(origin.x) && std::isfinite(origin.y) && std::isfinite(extent.x) &&
                        std::isfinite(extent.y);
    if (!finite || extent.x <= 0 || extent.y <= 0 || origin.x < 0 || origin.y < 0 || origin.x + extent.x > 1.0001f ||
        origin.y + extent.y > 1.0001f)
        throw ValueError(std::string(what) + ": the grid's UV window must be a non-empty part of [0,1]^2, got origin (" +
                         std::to_string(origin.x) + ", " + std::to_string(origin.y) + ") extent (" +
                         std::to_string(extent.x) + ", " + std::to_string(extent.y) + ")");
}

std::pair<GridSpec, GridSpec> adaptGrids(const std::vector<Vec2f>& uvs, int lr, int hr, GridLayout layout) {
    const std::pair<GridSpec, GridSpec> square{GridSpec(lr, lr), GridSpec(hr, hr)};
    if (layout == GridLayout::Square || uvs.empty() || lr < 2) return square;
    Vec2f lo{1, 1}, hi{0, 0};
    for (const Vec2f& uv : uvs) {
        if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) continue;
        lo = {std::min(lo.x, uv.x), std::min(lo.y, uv.y)};
        hi = {std::max(hi.x, uv.x), std::max(hi.y, uv.y)};
    }
    // Degenerate boxes (one root, roots on a line) get one LR texel of the square's size.
    const float minSide = 1.0f / float(lr);
    const Vec2f size{std::max(hi.x - lo.x, minSide), std::max(hi.y - lo.y, minSide)};
    const float aspect = std::max(size.x, size.y) / std::min(size.x, size.y);
    if (!(aspect >= kAdaptGridAspect)) return square;
    // lr^2 square texels over the box (with a margin of one texel each side): w * h = lr^2 and
    // w / h = (box x + 2 texels) / (box y + 2 texels). Solve for the texel edge t in UV:
    // (size.x / t + 2) (size.y / t + 2) = lr^2.
    const double n = double(lr) * double(lr), a = size.x, b = size.y;
    // (a + 2t)(b + 2t) = n t^2  ->  (n - 4) t^2 - 2 (a + b) t - a b = 0
    const double t = (2 * (a + b) + std::sqrt(4 * (a + b) * (a + b) + 4 * (n - 4) * a * b)) / (2 * (n - 4));
    int w = std::max(2, int(std::lround(a / t + 2))), h = std::max(2, int(std::lround(b / t + 2)));
    auto window = [&](float l, float s, int texels, float edge) {
        // A window of `texels` texels of `edge` centred on [l, l + s], kept inside [0, 1].
        float e = std::min(1.0f, float(texels) * edge);
        float o = std::clamp(l + 0.5f * s - 0.5f * e, 0.0f, 1.0f - e);
        return std::pair<float, float>{o, e};
    };
    const auto [ox, ex] = window(lo.x, size.x, w, float(t));
    const auto [oy, ey] = window(lo.y, size.y, h, float(t));
    const double scale = double(hr) / double(lr);
    const GridSpec l(w, h, {ox, oy}, {ex, ey});
    const GridSpec r(std::max(1, int(std::lround(w * scale))), std::max(1, int(std::lround(h * scale))), {ox, oy}, {ex, ey});
    l.validate("adapted LR grid");
    r.validate("adapted HR grid");
    return {l, r};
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
    const Vec2f c = mGrid.texelCoord({u, v});
    float fx = c.x - 0.5f, fy = c.y - 0.5f;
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
        int nx = std::clamp(int(std::floor(c.x)), 0, W - 1), ny = std::clamp(int(std::floor(c.y)), 0, H - 1);
        Stencil one;
        one.add(mNearestValid[size_t(ny) * W + nx], 1.0f);
        return one;
    }
    for (int k = 0; k < s.count; ++k) s.weight[k] /= total;
    return s;
}

}  // namespace hairsr
