// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/gi/guide_select.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/base/error.h"

namespace hairsr {

size_t guideCountForRatio(size_t strands, double ratio) {
    if (!(ratio > 0 && ratio <= 1))
        throw ValueError("guide selection: ratio must be in (0, 1] (fraction of the strands), got " +
                         std::to_string(ratio));
    return std::max<size_t>(1, size_t(std::llround(ratio * double(strands))));
}

namespace {
void checkUVs(const std::vector<Vec2f>& uvs) {
    if (uvs.empty()) throw ValueError("guide selection: no strands (root UVs) to choose from");
    for (size_t i = 0; i < uvs.size(); ++i)
        if (!(std::isfinite(uvs[i].x) && std::isfinite(uvs[i].y)))
            throw ValueError("guide selection: strand " + std::to_string(i) + " has a non-finite root UV");
}
}  // namespace

std::vector<uint32_t> selectGuidesFarthestPoint(const std::vector<Vec2f>& uvs, size_t count, uint64_t seed) {
    checkUVs(uvs);
    const size_t n = uvs.size();
    count = std::min(count, n);
    std::vector<uint32_t> out;
    if (count == 0) return out;
    std::mt19937_64 rng(seed);
    uint32_t cur = uint32_t(rng() % n);
    std::vector<double> dist(n, 1e300);
    std::vector<uint8_t> taken(n, 0);
    out.reserve(count);
    while (out.size() < count) {
        out.push_back(cur);
        taken[cur] = 1;
        double best = -1;
        uint32_t next = 0;
        const Vec2f c = uvs[cur];
        for (size_t i = 0; i < n; ++i) {
            double dx = double(uvs[i].x) - c.x, dy = double(uvs[i].y) - c.y;
            dist[i] = std::min(dist[i], dx * dx + dy * dy);
            if (!taken[i] && dist[i] > best) { best = dist[i]; next = uint32_t(i); }
        }
        cur = next;
    }
    return out;
}

std::vector<uint32_t> selectGuidesNearGrid(const std::vector<Vec2f>& uvs, const GridSpec& grid) {
    checkUVs(uvs);
    grid.validate("guide selection grid");
    std::vector<int64_t> best(grid.texels(), -1);
    std::vector<double> bestD(grid.texels(), 1e300);
    for (size_t i = 0; i < uvs.size(); ++i) {
        int x = std::clamp(int(std::floor(uvs[i].x * grid.width)), 0, grid.width - 1);
        int y = std::clamp(int(std::floor(uvs[i].y * grid.height)), 0, grid.height - 1);
        size_t t = size_t(y) * grid.width + x;
        Vec2f c = grid.texelUV(x, y);
        double dx = double(uvs[i].x) - c.x, dy = double(uvs[i].y) - c.y, d = dx * dx + dy * dy;
        if (d < bestD[t]) { bestD[t] = d; best[t] = int64_t(i); }
    }
    std::vector<uint32_t> out;
    for (int64_t b : best) if (b >= 0) out.push_back(uint32_t(b));
    std::sort(out.begin(), out.end());
    return out;
}

std::vector<uint32_t> selectGuidesNearGrid(const std::vector<Vec2f>& uvs, size_t count) {
    checkUVs(uvs);
    count = std::max<size_t>(1, std::min(count, uvs.size()));
    // Occupied cells grow (roughly) with the grid size: bisect on the side length.
    int lo = 1, hi = 1;
    while (hi < 8192 && selectGuidesNearGrid(uvs, GridSpec{hi, hi}).size() < count) hi *= 2;
    hi = std::min(hi, 8192);
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (selectGuidesNearGrid(uvs, GridSpec{mid, mid}).size() < count) lo = mid; else hi = mid;
    }
    auto a = selectGuidesNearGrid(uvs, GridSpec{lo, lo});
    auto b = selectGuidesNearGrid(uvs, GridSpec{hi, hi});
    auto gap = [&](size_t k) { return k > count ? k - count : count - k; };
    return gap(a.size()) <= gap(b.size()) ? a : b;
}

std::vector<uint32_t> selectGuides(const std::vector<Vec2f>& uvs, double ratio, GuideSelection method,
                                   uint64_t seed) {
    size_t count = guideCountForRatio(uvs.size(), ratio);
    if (method == GuideSelection::FarthestPoint) return selectGuidesFarthestPoint(uvs, count, seed);
    return selectGuidesNearGrid(uvs, count);
}

StrandSet extractGuides(StrandSet& dense, const std::vector<uint32_t>& indices) {
    const size_t n = dense.strandCount();
    std::vector<int32_t> guideOf(n, -1);
    for (size_t g = 0; g < indices.size(); ++g) {
        if (indices[g] >= n)
            throw ValueError("extract guides: guide " + std::to_string(g) + " is strand " +
                             std::to_string(indices[g]) + " of " + std::to_string(n));
        if (guideOf[indices[g]] >= 0)
            throw ValueError("extract guides: strand " + std::to_string(indices[g]) + " is chosen twice");
        guideOf[indices[g]] = int32_t(g);
    }
    StrandSet guides;
    for (uint32_t s : indices) {
        guides.addStrand(dense.positions.data() + dense.first(s), dense.pointsOf(s),
                         dense.widths.empty() ? nullptr : dense.widths.data() + dense.first(s));
        if (!dense.restLengths.empty())
            guides.restLengths.insert(guides.restLengths.end(), dense.restLengths.begin() + dense.first(s),
                                      dense.restLengths.begin() + dense.first(s) + dense.pointsOf(s));
        if (!dense.roots.empty()) guides.roots.push_back(dense.roots[s]);
        if (!dense.rootUVs.empty()) guides.rootUVs.push_back(dense.rootUVs[s]);
        if (!dense.sourcePointCounts.empty()) guides.sourcePointCounts.push_back(dense.sourcePointCounts[s]);
    }
    guides.isGuide.assign(indices.size(), 1);
    guides.guideIds.assign(indices.size(), -1);
    dense.isGuide.assign(n, 0);
    dense.guideIds.assign(n, -1);
    for (size_t s = 0; s < n; ++s)
        if (guideOf[s] >= 0) { dense.isGuide[s] = 1; dense.guideIds[s] = guideOf[s]; }
    return guides;
}

}  // namespace hairsr
