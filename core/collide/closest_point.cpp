// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/collide/closest_point.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hairsr {

Vec3d closestPointOnTriangle(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c, double* wa,
                             double* wb, double* wc) {
    // Voronoi regions of the vertices, edges and face, tested in turn.
    auto set = [&](double x, double y, double z) { *wa = x; *wb = y; *wc = z; return a * x + b * y + c * z; };
    const Vec3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return set(1, 0, 0);
    const Vec3d bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return set(0, 1, 0);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double t = d1 / (d1 - d3);
        return set(1 - t, t, 0);
    }
    const Vec3d cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return set(0, 0, 1);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double t = d2 / (d2 - d6);
        return set(1 - t, 0, t);
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return set(0, 1 - t, t);
    }
    const double sum = va + vb + vc;
    if (!(std::abs(sum) > 0)) return set(1, 0, 0);  // degenerate triangle
    const double v = vb / sum, w = vc / sum;
    return set(1 - v - w, v, w);
}

ClosestPointGrid::ClosestPointGrid(const TriMesh& mesh) {
    mV.reserve(mesh.vertices.size());
    for (const Vec3f& v : mesh.vertices) mV.push_back(Vec3d(v));
    mT = mesh.triangles;
    if (mT.empty()) return;
    Box3d b;
    for (const Vec3d& v : mV) b.extend(v);
    const Vec3d size = b.size();
    const double extent = std::max({size.x, size.y, size.z, 1e-12});
    // Cells about a triangle across (a few triangles each), at most 64 per side.
    double edges = 0;
    for (const auto& t : mT)
        for (int i = 0; i < 3; ++i) edges += length(mV[size_t(t[i])] - mV[size_t(t[(i + 1) % 3])]);
    mCell = std::max(extent / 64.0, edges / double(3 * mT.size()));
    mLo = b.min;
    for (int k = 0; k < 3; ++k) {
        const double s = k == 0 ? size.x : k == 1 ? size.y : size.z;
        mDim[k] = std::clamp(int(std::ceil(s / mCell)), 1, 64);
    }
    auto cellOf = [&](double x, int k) {
        const double lo = k == 0 ? mLo.x : k == 1 ? mLo.y : mLo.z;
        return std::clamp(int(std::floor((x - lo) / mCell)), 0, mDim[k] - 1);
    };
    const size_t cells = size_t(mDim[0]) * mDim[1] * mDim[2];
    std::vector<uint32_t> count(cells + 1, 0);
    auto forCells = [&](size_t t, auto&& fn) {
        Box3d tb;
        for (int i = 0; i < 3; ++i) tb.extend(mV[size_t(mT[t][i])]);
        const int x0 = cellOf(tb.min.x, 0), x1 = cellOf(tb.max.x, 0), y0 = cellOf(tb.min.y, 1),
                  y1 = cellOf(tb.max.y, 1), z0 = cellOf(tb.min.z, 2), z1 = cellOf(tb.max.z, 2);
        for (int x = x0; x <= x1; ++x)
            for (int y = y0; y <= y1; ++y)
                for (int z = z0; z <= z1; ++z) fn((size_t(x) * mDim[1] + size_t(y)) * mDim[2] + size_t(z));
    };
    for (size_t t = 0; t < mT.size(); ++t) forCells(t, [&](size_t c) { ++count[c + 1]; });
    for (size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
    mStart = count;
    mItems.resize(count[cells]);
    for (size_t t = 0; t < mT.size(); ++t) forCells(t, [&](size_t c) { mItems[count[c]++] = int32_t(t); });
}

ClosestPoint ClosestPointGrid::closest(const Vec3d& p) const {
    ClosestPoint best;
    if (mT.empty()) return best;
    double bestD2 = std::numeric_limits<double>::infinity();
    // The grid cell of p's projection onto the grid's box: a triangle in a cell k rings away is
    // at least (k - 1) cells from the projection, hence from p.
    int c[3];
    const double pc[3] = {p.x, p.y, p.z}, lo[3] = {mLo.x, mLo.y, mLo.z};
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(int(std::floor((pc[k] - lo[k]) / mCell)), 0, mDim[k] - 1);
    const int maxRing = std::max({mDim[0], mDim[1], mDim[2]});
    auto test = [&](size_t cell) {
        for (uint32_t i = mStart[cell]; i < mStart[cell + 1]; ++i) {
            const int32_t t = mItems[i];
            double w[3];
            const Vec3d q = closestPointOnTriangle(p, mV[size_t(mT[size_t(t)][0])], mV[size_t(mT[size_t(t)][1])],
                                                   mV[size_t(mT[size_t(t)][2])], &w[0], &w[1], &w[2]);
            const double d2 = lengthSquared(q - p);
            if (d2 < bestD2) {
                bestD2 = d2;
                best.triangle = t;
                best.point = q;
                for (int k = 0; k < 3; ++k) best.weights[k] = w[k];
            }
        }
    };
    for (int r = 0; r <= maxRing; ++r) {
        // The cells of the shell of ring r that lie in the grid.
        const int x0 = std::max(0, c[0] - r), x1 = std::min(mDim[0] - 1, c[0] + r);
        const int y0 = std::max(0, c[1] - r), y1 = std::min(mDim[1] - 1, c[1] + r);
        for (int x = x0; x <= x1; ++x) {
            const bool xEdge = std::abs(x - c[0]) == r;
            for (int y = y0; y <= y1; ++y) {
                const size_t row = (size_t(x) * mDim[1] + size_t(y)) * mDim[2];
                if (xEdge || std::abs(y - c[1]) == r) {
                    for (int z = std::max(0, c[2] - r); z <= std::min(mDim[2] - 1, c[2] + r); ++z) test(row + size_t(z));
                } else {
                    if (c[2] - r >= 0) test(row + size_t(c[2] - r));
                    if (r > 0 && c[2] + r < mDim[2]) test(row + size_t(c[2] + r));
                }
            }
        }
        // Everything in ring r + 1 and beyond is at least r cells away.
        if (best.triangle >= 0 && bestD2 <= (r * mCell) * (r * mCell)) break;
    }
    best.distance = std::sqrt(bestD2);
    return best;
}

}  // namespace hairsr
