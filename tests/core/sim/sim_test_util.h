// SPDX-License-Identifier: GPL-3.0-or-later
// Grooms and checks shared by the simulator tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/sim/solver.h"
#include "core/strand/strand_set.h"

namespace hairsr::test {

/// `strands` straight strands of `samples` points and `len` units, roots on a `spacing` grid
/// in the xz plane about `origin`, pointing along `dir`.
inline StrandSet straightGroom(int strands, int samples, double len, const Vec3d& dir,
                               const Vec3d& origin = {}, double spacing = 0.01) {
    StrandSet g;
    const int side = int(std::ceil(std::sqrt(double(strands))));
    const Vec3d d = normalizedOr(dir, Vec3d(0, -1, 0));
    for (int s = 0; s < strands; ++s) {
        const Vec3d root = origin + Vec3d((s % side) * spacing, 0, (s / side) * spacing);
        std::vector<Vec3f> pts;
        for (int i = 0; i < samples; ++i)
            pts.push_back(Vec3f(root + d * (len * i / std::max(1, samples - 1))));
        g.addStrand(pts.data(), uint32_t(pts.size()));
    }
    return g;
}

/// Largest |L - L0| / L0 over segments with L0 > 0, from the double state; for L0 == 0 the
/// length itself divided by the longest segment.
inline double maxLengthError(const Solver& sim) {
    const auto& x = sim.positions();
    const auto& L0 = sim.restLengths();
    const auto& off = sim.offsets();
    double longest = 0;
    for (double l : L0) longest = std::max(longest, l);
    double worst = 0;
    for (size_t s = 0; s + 1 < off.size(); ++s)
        for (uint32_t i = off[s] + 1; i < off[s + 1]; ++i) {
            const double l = distance(x[i], x[i - 1]);
            worst = std::max(worst, L0[i] > 0 ? std::fabs(l - L0[i]) / L0[i]
                                              : (longest > 0 ? l / longest : l));
        }
    return worst;
}

inline bool allFinite(const Solver& sim) {
    for (const auto& p : sim.positions()) if (!isFinite(p)) return false;
    for (const auto& v : sim.velocities()) if (!isFinite(v)) return false;
    return true;
}

inline double maxSpeed(const Solver& sim) {
    double m = 0;
    for (const auto& v : sim.velocities()) m = std::max(m, length(v));
    return m;
}

}  // namespace hairsr::test
