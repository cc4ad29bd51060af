// SPDX-License-Identifier: GPL-3.0-or-later
// Small scenes whose trajectories were recorded with an earlier build of the solver
// (reference_trajectory.h): the current solver must reproduce them within float rounding.
// Only the public Solver API is used, so the same code runs against any build.
#pragma once

#include <cmath>
#include <vector>

#include "core/sim/solver.h"
#include "core/strand/strand_set.h"

namespace hairsr::test {

/// Eleven strands (one full group of eight and a partial one) of 1 to 21 points, wavy, some
/// pointing up against gravity, strand 6 with a repeated point (a zero-length rest segment).
inline StrandSet referenceGroom() {
    StrandSet g;
    for (int s = 0; s < 11; ++s) {
        const int n = s == 9 ? 1 : 2 + (s * 7) % 20;
        const double phi = 2 * M_PI * s / 11;
        Vec3d p(std::cos(phi) * 0.08, 0.01 * s, std::sin(phi) * 0.08);
        std::vector<Vec3f> pts;
        for (int i = 0; i < n; ++i) {
            pts.push_back(Vec3f(p));
            if (s == 6 && i == n / 2) continue;  // the next point repeats this one
            const double up = s % 3 == 0 ? 0.006 : -0.004;
            p += Vec3d(std::cos(phi) * 0.007 + 0.002 * std::sin(1.3 * i), up,
                       std::sin(phi) * 0.007 + 0.002 * std::cos(0.9 * i));
        }
        g.addStrand(pts.data(), uint32_t(pts.size()));
    }
    return g;
}

/// The root motion: a turn about a tilted axis and a sideways sway.
inline RigidTransform referenceMotion(int frame) {
    const double t = frame / 24.0;
    return {Quatd::fromAxisAngle({0.2, 1, 0.1}, 0.9 * std::sin(2 * M_PI * 1.5 * t)),
            {0.03 * std::sin(2 * M_PI * t), 0, 0}};
}

struct ReferenceCase {
    const char* name;
    SimParams params;
    int frames;
};

/// (a) defaults with global shape and bend damping, 4 substeps; (b) one substep per frame
/// (8 sweeps), stiff bending without damping; (c) pure DFTL (no length projection).
inline std::vector<ReferenceCase> referenceCases() {
    std::vector<ReferenceCase> out;
    SimParams a;
    a.globalShape = 0.1;
    out.push_back({"defaults+global", a, 8});
    SimParams b;
    b.substeps = 1;
    b.bendStiffness = 0.9;
    b.bendDamping = 0;
    out.push_back({"one-substep-stiff", b, 4});
    SimParams c;
    c.constraintIterations = 0;
    c.substeps = 4;
    out.push_back({"pure-dftl", c, 6});
    return out;
}

/// Positions after the case's last frame.
inline std::vector<Vec3d> runReference(const ReferenceCase& rc, int threads = 0) {
    SimParams p = rc.params;
    p.threads = threads;
    Solver sim(referenceGroom(), p, 1.0, 24);
    for (int f = 1; f <= rc.frames; ++f) sim.stepFrame(referenceMotion(f));
    return sim.positions();
}

}  // namespace hairsr::test
