// SPDX-License-Identifier: GPL-3.0-or-later
// Velocity/density grid for hair-hair interaction (Petrovic, Henne & Anderson 2005, "Volumetric
// Methods for Simulation and Rendering of Hair"): particles splat their velocity and a unit
// density trilinearly onto grid nodes; the solver then blends each particle's velocity toward
// the grid velocity (friction) and pushes it down the density gradient (repulsion).
//
// Sums are accumulated in 64-bit fixed point with atomic adds, which are associative, so the
// grid is bit-identical whatever the number of threads and the order of the splats.
#pragma once

#include <cstdint>
#include <vector>

#include "core/base/vec.h"

namespace hairsr {

class HairGrid {
public:
    /// Splats `points` ([n] scene units) with velocities `velocities` ([n] scene units / s,
    /// clamped to `maxSpeed`) onto a grid of cell `cell` scene units over their bounds. When
    /// the bounds need more than `maxCells` nodes the cell grows to fit (returns true then).
    /// Must be called from inside the caller's TBB arena (it runs parallel loops).
    bool build(const std::vector<Vec3d>& points, const std::vector<Vec3d>& velocities,
               double cell, double maxSpeed, int64_t maxCells);

    /// Trilinear density (particles per node, dimensionless), grid velocity (scene units / s;
    /// zero where the density is zero) and density gradient (1 / scene unit) at `p`.
    void sample(const Vec3d& p, double* density, Vec3d* velocity, Vec3d* gradient) const;

    double cell() const { return mCell; }
    int64_t nodeCount() const { return int64_t(mNodes.size()); }

private:
    struct Node { int64_t w, mx, my, mz; };
    std::vector<Node> mNodes;
    Vec3d mOrigin;
    int mDims[3] = {0, 0, 0};
    double mCell = 1;
    double mMaxSpeed = 1;
};

}  // namespace hairsr
