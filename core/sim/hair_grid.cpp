// SPDX-License-Identifier: GPL-3.0-or-later
// HairGrid: fixed-point trilinear splatting and sampling.
#include "core/sim/hair_grid.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace hairsr {

namespace {
constexpr double kWeightScale = double(1 << 20);     // density fixed point
constexpr double kMomentumScale = double(1 << 28);   // momentum fixed point, per maxSpeed

inline void atomicAdd(int64_t& target, int64_t v) {
    __atomic_fetch_add(&target, v, __ATOMIC_RELAXED);
}
}  // namespace

bool HairGrid::build(const std::vector<Vec3d>& x, const std::vector<Vec3d>& v, double cell,
                     double maxSpeed, int64_t maxCells) {
    mMaxSpeed = maxSpeed;
    Box3d box = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, x.size(), 4096), Box3d(),
        [&](const tbb::blocked_range<size_t>& r, Box3d b) {
            for (size_t i = r.begin(); i != r.end(); ++i) b.extend(x[i]);
            return b;
        },
        [](Box3d a, const Box3d& b) { a.extend(b); return a; });
    if (box.empty()) { mNodes.clear(); mDims[0] = mDims[1] = mDims[2] = 0; return false; }
    bool grew = false;
    const Vec3d size = box.size();
    for (;;) {
        for (int a = 0; a < 3; ++a) mDims[a] = int(std::floor(size[a] / cell)) + 3;
        const double n = double(mDims[0]) * mDims[1] * mDims[2];
        if (n <= double(maxCells)) break;
        cell *= std::cbrt(n / double(maxCells)) * 1.01;
        grew = true;
    }
    mCell = cell;
    mOrigin = box.min - Vec3d(cell, cell, cell);
    mNodes.assign(size_t(mDims[0]) * mDims[1] * mDims[2], Node{0, 0, 0, 0});
    const int nx = mDims[0], ny = mDims[1];
    const double inv = 1.0 / cell;
    const double mScale = kMomentumScale / maxSpeed;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, x.size(), 2048),
                      [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
            const Vec3d g = (x[i] - mOrigin) * inv;
            const int bx = int(g.x), by = int(g.y), bz = int(g.z);
            const double f[3] = {g.x - bx, g.y - by, g.z - bz};
            Vec3d vel = v[i];
            const double s = length(vel);
            if (s > maxSpeed) vel *= maxSpeed / s;
            for (int c = 0; c < 8; ++c) {
                const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
                const double w = (dx ? f[0] : 1 - f[0]) * (dy ? f[1] : 1 - f[1]) *
                                 (dz ? f[2] : 1 - f[2]);
                Node& node = mNodes[(size_t(bz + dz) * ny + (by + dy)) * nx + (bx + dx)];
                atomicAdd(node.w, std::llround(w * kWeightScale));
                atomicAdd(node.mx, std::llround(w * vel.x * mScale));
                atomicAdd(node.my, std::llround(w * vel.y * mScale));
                atomicAdd(node.mz, std::llround(w * vel.z * mScale));
            }
        }
    });
    return grew;
}

void HairGrid::sample(const Vec3d& p, double* density, Vec3d* velocity, Vec3d* gradient) const {
    *density = 0; *velocity = Vec3d(); *gradient = Vec3d();
    if (mNodes.empty()) return;
    const Vec3d g = (p - mOrigin) / mCell;
    for (int a = 0; a < 3; ++a)
        if (!(g[a] >= 0 && g[a] <= mDims[a] - 1)) return;  // outside the grid: no hair there
    int b[3];
    double f[3];
    for (int a = 0; a < 3; ++a) {
        b[a] = std::clamp(int(std::floor(g[a])), 0, mDims[a] - 2);
        f[a] = std::clamp(g[a] - b[a], 0.0, 1.0);
    }
    double w = 0, gw[3] = {0, 0, 0};
    double m[3] = {0, 0, 0};
    for (int c = 0; c < 8; ++c) {
        const int d[3] = {c & 1, (c >> 1) & 1, (c >> 2) & 1};
        const Node& n = mNodes[(size_t(b[2] + d[2]) * mDims[1] + (b[1] + d[1])) * mDims[0] +
                               (b[0] + d[0])];
        double wt[3], dw[3];
        for (int a = 0; a < 3; ++a) {
            wt[a] = d[a] ? f[a] : 1 - f[a];
            dw[a] = d[a] ? 1.0 : -1.0;
        }
        const double nw = double(n.w) / kWeightScale;
        const double t = wt[0] * wt[1] * wt[2];
        w += t * nw;
        gw[0] += dw[0] * wt[1] * wt[2] * nw;
        gw[1] += wt[0] * dw[1] * wt[2] * nw;
        gw[2] += wt[0] * wt[1] * dw[2] * nw;
        m[0] += t * double(n.mx);
        m[1] += t * double(n.my);
        m[2] += t * double(n.mz);
    }
    *density = w;
    *gradient = Vec3d(gw[0], gw[1], gw[2]) / mCell;
    if (w > 1e-9) {
        const double s = mMaxSpeed / kMomentumScale / w;
        *velocity = Vec3d(m[0] * s, m[1] * s, m[2] * s);
    }
}

}  // namespace hairsr
