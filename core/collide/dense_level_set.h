// SPDX-License-Identifier: GPL-3.0-or-later
// A level set's values copied into a dense box of voxels and queried by trilinear
// interpolation: the inner loop of every collision query against a mesh collider. It holds no
// OpenVDB type, and its query is inline, so that the post-process (core/collide/collider_query.h)
// can call it without a virtual call per sample; core/collide/mesh_level_set.cpp fills it from
// the sparse tree and answers from the tree what the copy does not cover.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/base/vec.h"

namespace hairsr {

struct DenseLevelSet {
    // What the grid is (rest frame, scene units).
    Vec3d origin;         ///< position of index (0, 0, 0): voxel centres sit at integer indices
    double voxel = 1;     ///< voxel edge
    Box3d bounds;         ///< the mesh's bounds
    Box3d search;         ///< bounds padded by the background (the exterior band width)
    double background = 0;  ///< the value outside the band

    // The copy: values[a * strideX + b * strideY + c] is index (lo + (a, b, c)); z fastest.
    // Empty when the box was too large to copy (every query then goes to the tree).
    std::vector<float> values;
    int lo[3] = {0, 0, 0};
    int size[3] = {0, 0, 0};
    int64_t strideX = 0, strideY = 0;

    // Block bounds: blockMin[(a * blocks[1] + b) * blocks[2] + c] is at most every value at the
    // corners of the cells of block (a, b, c) of the copy (its corners included, and one voxel
    // more on every side), so at most the interpolant anywhere in it (trilinear values are convex
    // combinations of corners). One read of a small array that stays in the cache answers
    // "farther than the margin" for most samples (lowerBound()). Empty: none built.
    std::vector<float> blockMin;
    int blockShift = 0;  ///< blocks are 2^blockShift cells a side
    int blocks[3] = {0, 0, 0};
    double invVoxel = 1;

    /// Fills blockMin from the copy, 2^`log2Cells` cells per block side. Each block's bound
    /// covers one more voxel on every side than its cells use, so that lowerBound(), which finds
    /// the cell with a multiplication instead of query()'s division, may land in the next cell
    /// and still hold.
    void buildBlockBounds(int log2Cells) {
        blockMin.clear();
        blockShift = 0;
        if (values.empty() || log2Cells < 0 || log2Cells > 8) return;
        blockShift = log2Cells;
        const int cells = 1 << log2Cells;
        for (int a = 0; a < 3; ++a) blocks[a] = std::max(1, (size[a] - 1 + cells - 1) / cells);
        blockMin.assign(size_t(blocks[0]) * size_t(blocks[1]) * size_t(blocks[2]), 0.0f);
        invVoxel = 1.0 / voxel;
        for (int bi = 0; bi < blocks[0]; ++bi)
            for (int bj = 0; bj < blocks[1]; ++bj)
                for (int bk = 0; bk < blocks[2]; ++bk) {
                    float m = std::numeric_limits<float>::infinity();
                    const int i0 = std::max(bi * cells - 1, 0), i1 = std::min(bi * cells + cells + 1, size[0] - 1);
                    const int j0 = std::max(bj * cells - 1, 0), j1 = std::min(bj * cells + cells + 1, size[1] - 1);
                    const int k0 = std::max(bk * cells - 1, 0), k1 = std::min(bk * cells + cells + 1, size[2] - 1);
                    for (int i = i0; i <= i1; ++i)
                        for (int j = j0; j <= j1; ++j) {
                            const float* row = values.data() + i * strideX + j * strideY;
                            for (int k = k0; k <= k1; ++k) m = std::min(m, row[k]);
                        }
                    // A hair below, so that the double-precision interpolation's round-off
                    // cannot dip under it.
                    blockMin[(size_t(bi) * size_t(blocks[1]) + size_t(bj)) * size_t(blocks[2]) + size_t(bk)] =
                        m - 1e-6f * (1.0f + std::fabs(m));
                }
    }

    /// A lower bound of query()'s distance at rest-frame point `p` from the block bounds alone,
    /// or -infinity when there is none (no bounds, or `p` outside the copy). Beyond the padded
    /// bounds: the exact (cheap) far distance.
    double lowerBound(const Vec3d& p) const {
        constexpr double kNone = -std::numeric_limits<double>::infinity();
        if (blockMin.empty()) return kNone;
        const double far = farDistance(p, nullptr);
        if (far >= 0) return far;
        const Vec3d q = (p - origin) * invVoxel;
        const unsigned a = unsigned(floorInt(q.x) - lo[0]), b = unsigned(floorInt(q.y) - lo[1]),
                       c = unsigned(floorInt(q.z) - lo[2]);
        if (a >= unsigned(size[0] - 1) || b >= unsigned(size[1] - 1) || c >= unsigned(size[2] - 1)) return kNone;
        return double(blockMin[(size_t(a >> blockShift) * size_t(blocks[1]) + size_t(b >> blockShift)) * size_t(blocks[2]) +
                               size_t(c >> blockShift)]);
    }

    /// floor(x) as an int, for |x| well inside the int range (an index into the grid): no call
    /// into the maths library, which is what std::floor is without SSE4.1.
    static int floorInt(double x) {
        const int i = int(x);
        return i - int(x < double(i));
    }

    /// The value at index (i, j, k), or null outside the copy.
    const float* at(int i, int j, int k) const {
        const unsigned a = unsigned(i - lo[0]), b = unsigned(j - lo[1]), c = unsigned(k - lo[2]);
        if (values.empty() || a >= unsigned(size[0]) || b >= unsigned(size[1]) || c >= unsigned(size[2]))
            return nullptr;
        return values.data() + a * strideX + b * strideY + c;
    }
    /// The corner (i, j, k) of a cell whose 8 corners all lie in the copy, or null.
    const float* cell(int i, int j, int k) const {
        const unsigned a = unsigned(i - lo[0]), b = unsigned(j - lo[1]), c = unsigned(k - lo[2]);
        if (values.empty() || a >= unsigned(size[0] - 1) || b >= unsigned(size[1] - 1) ||
            c >= unsigned(size[2] - 1))
            return nullptr;
        return values.data() + a * strideX + b * strideY + c;
    }

    /// Beyond the padded bounds the distance to them plus the background is a lower bound of
    /// the distance; returns it (and a normal pointing away from the centre) when `p` is there,
    /// a negative number when `p` is inside the padded bounds.
    double farDistance(const Vec3d& p, Vec3d* normal) const {
        if (p.x >= search.min.x && p.x <= search.max.x && p.y >= search.min.y && p.y <= search.max.y &&
            p.z >= search.min.z && p.z <= search.max.z)
            return -1;  // most queries: no square root
        const Vec3d out(std::max({search.min.x - p.x, 0.0, p.x - search.max.x}),
                        std::max({search.min.y - p.y, 0.0, p.y - search.max.y}),
                        std::max({search.min.z - p.z, 0.0, p.z - search.max.z}));
        const double outside = length(out);
        if (!(outside > 0)) return -1;
        if (normal) *normal = normalizedOr(p - bounds.center(), Vec3d(0, 1, 0));
        return outside + background;
    }

    /// The trilinear signed distance at rest-frame point `p` (and the unit normal, the
    /// gradient of the interpolant, when `normal` is non-null), from the copy alone. Returns
    /// false, writing nothing, when the answer needs a voxel the copy lacks: the caller then
    /// asks the tree, which gives the same answer where the copy has it.
    bool query(const Vec3d& p, Vec3d* normal, double& distance) const {
        const double far = farDistance(p, normal);
        if (far >= 0) {
            distance = far;
            return true;
        }
        double v[2][2][2];
        Vec3d t;
        const Vec3d q = (p - origin) / voxel;
        // q lies inside the padded bounds (far distance above), so its floor fits an int.
        const double fx = floorInt(q.x), fy = floorInt(q.y), fz = floorInt(q.z);
        t = Vec3d(q.x - fx, q.y - fy, q.z - fz);
        const float* d0 = cell(int(fx), int(fy), int(fz));
        if (!d0) return false;
        for (int i = 0; i < 2; ++i)
            for (int j = 0; j < 2; ++j) {
                const float* row = d0 + i * strideX + j * strideY;
                v[i][j][0] = double(row[0]);
                v[i][j][1] = double(row[1]);
            }
        Vec3d g;
        const double d = interpolate(v, t, normal ? &g : nullptr);
        if (normal) {
            if (lengthSquared(g) < 1e-24) {
                const int cx = int(std::lround(q.x)), cy = int(std::lround(q.y)), cz = int(std::lround(q.z));
                const float* c[6] = {at(cx + 1, cy, cz), at(cx - 1, cy, cz), at(cx, cy + 1, cz),
                                     at(cx, cy - 1, cz), at(cx, cy, cz + 1), at(cx, cy, cz - 1)};
                for (const float* e : c)
                    if (!e) return false;
                g = flatGradient(*c[0], *c[1], *c[2], *c[3], *c[4], *c[5]);
            }
            *normal = normalFrom(g, p);
        }
        distance = d;
        return true;
    }

    /// Trilinear interpolation of the 8 corner values v[x][y][z] at fractions `t`; writes the
    /// interpolant's gradient (per voxel) to `gradient` when non-null.
    static double interpolate(const double (&v)[2][2][2], const Vec3d& t, Vec3d* gradient) {
        auto lerp = [](double a, double b, double s) { return a + (b - a) * s; };
        const double x00 = lerp(v[0][0][0], v[1][0][0], t.x), x10 = lerp(v[0][1][0], v[1][1][0], t.x);
        const double x01 = lerp(v[0][0][1], v[1][0][1], t.x), x11 = lerp(v[0][1][1], v[1][1][1], t.x);
        const double y0 = lerp(x00, x10, t.y), y1 = lerp(x01, x11, t.y);
        if (gradient) {
            const double gx = lerp(lerp(v[1][0][0] - v[0][0][0], v[1][1][0] - v[0][1][0], t.y),
                                   lerp(v[1][0][1] - v[0][0][1], v[1][1][1] - v[0][1][1], t.y), t.z);
            const double gy = lerp(lerp(v[0][1][0] - v[0][0][0], v[1][1][0] - v[1][0][0], t.x),
                                   lerp(v[0][1][1] - v[0][0][1], v[1][1][1] - v[1][0][1], t.x), t.z);
            *gradient = Vec3d(gx, gy, y1 - y0);
        }
        return lerp(y0, y1, t.z);
    }
    /// A flat spot of the interpolant (a medial plane, or the background beyond the band):
    /// central differences one voxel apart, from the values at +x, -x, +y, -y, +z, -z.
    static Vec3d flatGradient(double px, double mx, double py, double my, double pz, double mz) {
        return Vec3d(px - mx, py - my, pz - mz);
    }
    /// The unit normal from a gradient, else the direction from the centre of the bounds.
    Vec3d normalFrom(const Vec3d& g, const Vec3d& p) const {
        const double l = length(g);
        if (l > 1e-30) return g / l;  // normalizedOr(g, ...), the fallback made only when needed
        return normalizedOr(p - bounds.center(), Vec3d(0, 1, 0));
    }
};

}  // namespace hairsr
