// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/gi/guide_field.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/base/error.h"
#include "core/scalp/disk_param.h"

namespace hairsr {

GuideTriangulation::GuideTriangulation(const std::vector<Vec2f>& guideUVs) {
    if (guideUVs.empty()) throw ValueError("guide triangulation: no guides");
    mUV.reserve(guideUVs.size());
    for (size_t i = 0; i < guideUVs.size(); ++i) {
        if (!(std::isfinite(guideUVs[i].x) && std::isfinite(guideUVs[i].y)))
            throw ValueError("guide triangulation: guide " + std::to_string(i) + " has a non-finite UV");
        mUV.push_back({guideUVs[i].x, guideUVs[i].y});
    }
    mTriangles = detail::delaunay2dCgal(mUV);
    if (mTriangles.empty()) return;
    // Hull: edges used by one triangle.
    std::map<std::pair<int32_t, int32_t>, int> edges;
    for (const auto& t : mTriangles)
        for (int k = 0; k < 3; ++k) {
            int32_t a = t[k], b = t[(k + 1) % 3];
            ++edges[{std::min(a, b), std::max(a, b)}];
        }
    for (const auto& [e, n] : edges)
        if (n == 1) mHull.push_back({e.first, e.second});
    // Uniform grid over the triangles' UV box.
    double minU = 1e300, minV = 1e300, maxU = -1e300, maxV = -1e300;
    for (const Vec2d& p : mUV) {
        minU = std::min(minU, p.x); maxU = std::max(maxU, p.x);
        minV = std::min(minV, p.y); maxV = std::max(maxV, p.y);
    }
    mGridN = std::max(1, std::min(512, int(std::sqrt(double(mTriangles.size())))));
    mMinU = minU; mMinV = minV;
    mCell = std::max({maxU - minU, maxV - minV, 1e-12}) / mGridN;
    auto cellOf = [&](double v, double lo) { return std::clamp(int(std::floor((v - lo) / mCell)), 0, mGridN - 1); };
    std::vector<uint32_t> counts(size_t(mGridN) * mGridN + 1, 0);
    auto forCells = [&](const std::array<int32_t, 3>& t, auto&& fn) {
        double u0 = std::min({mUV[t[0]].x, mUV[t[1]].x, mUV[t[2]].x}), u1 = std::max({mUV[t[0]].x, mUV[t[1]].x, mUV[t[2]].x});
        double v0 = std::min({mUV[t[0]].y, mUV[t[1]].y, mUV[t[2]].y}), v1 = std::max({mUV[t[0]].y, mUV[t[1]].y, mUV[t[2]].y});
        for (int y = cellOf(v0, mMinV); y <= cellOf(v1, mMinV); ++y)
            for (int x = cellOf(u0, mMinU); x <= cellOf(u1, mMinU); ++x) fn(size_t(y) * mGridN + x);
    };
    for (const auto& t : mTriangles) forCells(t, [&](size_t c) { ++counts[c + 1]; });
    mStart.assign(counts.size(), 0);
    for (size_t i = 1; i < counts.size(); ++i) mStart[i] = mStart[i - 1] + counts[i];
    mItems.assign(mStart.back(), 0);
    std::vector<uint32_t> fill(mStart.begin(), mStart.end() - 1);
    for (size_t i = 0; i < mTriangles.size(); ++i) forCells(mTriangles[i], [&](size_t c) { mItems[fill[c]++] = int32_t(i); });
}

Stencil GuideTriangulation::stencil(const Vec2f& uvf) const {
    Stencil s;
    const Vec2d p(uvf.x, uvf.y);
    if (mTriangles.empty()) {  // degenerate layout: nearest guide
        size_t best = 0;
        double bd = 1e300;
        for (size_t i = 0; i < mUV.size(); ++i) {
            Vec2d d = mUV[i] - p;
            double dd = d.x * d.x + d.y * d.y;
            if (dd < bd) { bd = dd; best = i; }
        }
        s.add(int32_t(best), 1.0f);
        return s;
    }
    if (p.x >= mMinU && p.y >= mMinV && p.x <= mMinU + mCell * mGridN && p.y <= mMinV + mCell * mGridN) {
        int cx = std::clamp(int(std::floor((p.x - mMinU) / mCell)), 0, mGridN - 1);
        int cy = std::clamp(int(std::floor((p.y - mMinV) / mCell)), 0, mGridN - 1);
        size_t c = size_t(cy) * mGridN + cx;
        for (uint32_t i = mStart[c]; i < mStart[c + 1]; ++i) {
            const auto& t = mTriangles[mItems[i]];
            const Vec2d a = mUV[t[0]], b = mUV[t[1]], cc = mUV[t[2]];
            double det = (b.x - a.x) * (cc.y - a.y) - (cc.x - a.x) * (b.y - a.y);
            if (std::fabs(det) < 1e-300) continue;
            double l1 = ((p.x - a.x) * (cc.y - a.y) - (cc.x - a.x) * (p.y - a.y)) / det;
            double l2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / det;
            double l0 = 1 - l1 - l2;
            const double eps = -1e-9;
            if (l0 >= eps && l1 >= eps && l2 >= eps) {
                l0 = std::max(l0, 0.0); l1 = std::max(l1, 0.0); l2 = std::max(l2, 0.0);
                double sum = l0 + l1 + l2;
                const double w[3] = {l0 / sum, l1 / sum, l2 / sum};
                for (int k = 0; k < 3; ++k)
                    if (w[k] > 0) s.add(t[k], float(w[k]));
                if (s.count == 0) s.add(t[0], 1.0f);
                return s;
            }
        }
    }
    // Outside the hull: closest point on the border edges.
    double best = 1e300, bestT = 0;
    int32_t ea = 0, eb = 0;
    for (const auto& e : mHull) {
        Vec2d a = mUV[e[0]], b = mUV[e[1]], ab = b - a, ap = p - a;
        double len2 = ab.x * ab.x + ab.y * ab.y;
        double t = len2 > 0 ? std::clamp((ap.x * ab.x + ap.y * ab.y) / len2, 0.0, 1.0) : 0.0;
        Vec2d q = a + ab * t, d = p - q;
        double dd = d.x * d.x + d.y * d.y;
        if (dd < best) { best = dd; bestT = t; ea = e[0]; eb = e[1]; }
    }
    if (bestT <= 0) s.add(ea, 1.0f);
    else if (bestT >= 1) s.add(eb, 1.0f);
    else { s.add(ea, float(1 - bestT)); s.add(eb, float(bestT)); }
    return s;
}

std::vector<Stencil> guideStencilsForGrid(const GuideTriangulation& tri, const GridSpec& grid,
                                          const std::vector<uint8_t>& mask) {
    if (mask.size() != grid.texels())
        throw ValueError("guide stencils: mask size " + std::to_string(mask.size()) + " does not match the grid");
    std::vector<Stencil> out(grid.texels());
    for (size_t t = 0; t < out.size(); ++t)
        if (mask[t]) out[t] = tri.stencil(grid.texelUV(t));
    return out;
}

}  // namespace hairsr
