// SPDX-License-Identifier: GPL-3.0-or-later
// Time-step convergence of the DFTL solver: refining the substeps must change the result less
// and less (the stiffness, friction and damping parameters mean the same per unit of time
// whatever the step), so that a "ground truth" setting exists.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/collide/analytic.h"
#include "tests/core/sim/sim_test_util.h"

using namespace hairsr;
using namespace hairsr::test;

namespace {

constexpr double kLen = 0.25;  // strand length, m

// A head-shake-like motion: roots turn +-35 degrees about y with a 24-frame period.
RigidTransform shake(int frame) {
    const double a = 35.0 * M_PI / 180 * std::sin(2 * M_PI * frame / 24.0);
    return {Quatd::fromAxisAngle({0, 1, 0}, a), {}};
}

struct SimRun {
    std::vector<std::vector<Vec3d>> frames;  // [frame][point]
    double lengthError = 0;
};

SimRun simulate(int substeps, const SimParams& base, bool withCollider, int frames) {
    SimParams p = base;
    p.substeps = substeps;
    // 36 strands sticking out sideways from a ring of roots, so gravity and the shake swing
    // them and the bending constraint works against both.
    StrandSet g;
    for (int s = 0; s < 36; ++s) {
        const double phi = 2 * M_PI * s / 36;
        const Vec3d out(std::cos(phi), 0.3, std::sin(phi));
        const Vec3d root = Vec3d(std::cos(phi), 0, std::sin(phi)) * 0.08;
        std::vector<Vec3f> pts;
        for (int i = 0; i < 16; ++i) pts.push_back(Vec3f(root + out * (kLen * i / 15 / length(out))));
        g.addStrand(pts.data(), uint32_t(pts.size()));
    }
    Solver sim(g, p, 1.0, 24);
    ColliderSet cs;
    if (withCollider) {
        cs.add(std::make_unique<SphereCollider>(Vec3d(0, -0.12, 0), 0.12));
        sim.setColliders(&cs);
    }
    SimRun r;
    for (int f = 1; f <= frames; ++f) {
        if (withCollider) sim.stepFrame(shake(f), {shake(f)});
        else sim.stepFrame(shake(f));
        r.frames.push_back(sim.positions());
        r.lengthError = std::max(r.lengthError, maxLengthError(sim));
    }
    return r;
}

// Largest distance between the two runs over all frames and points, in strand lengths.
double difference(const SimRun& a, const SimRun& b) {
    double worst = 0;
    for (size_t f = 0; f < a.frames.size(); ++f)
        for (size_t i = 0; i < a.frames[f].size(); ++i)
            worst = std::max(worst, distance(a.frames[f][i], b.frames[f][i]) / kLen);
    return worst;
}

double meanDifference(const SimRun& a, const SimRun& b) {
    double sum = 0; size_t n = 0;
    for (size_t f = 0; f < a.frames.size(); ++f)
        for (size_t i = 0; i < a.frames[f].size(); ++i, ++n)
            sum += distance(a.frames[f][i], b.frames[f][i]) / kLen;
    return sum / double(n);
}

// Refining the substeps must settle the result: the mean move (over samples and frames) when
// the substeps double shrinks and ends small, and the largest move shrinks too.
void expectConvergence(const SimParams& p, bool withCollider, const char* what) {
    std::vector<SimRun> runs;
    for (int s : {4, 8, 16, 32}) runs.push_back(simulate(s, p, withCollider, 18));
    double mean[3], worst[3];
    for (int k = 0; k < 3; ++k) {
        mean[k] = meanDifference(runs[k], runs[k + 1]);
        worst[k] = difference(runs[k], runs[k + 1]);
    }
    std::printf("[%s] mean / max move in strand lengths: 4-8 %.4f / %.4f, 8-16 %.4f / %.4f, "
                "16-32 %.4f / %.4f\n", what, mean[0], worst[0], mean[1], worst[1], mean[2], worst[2]);
    EXPECT_LT(mean[2], 0.75 * mean[0]) << what;
    EXPECT_LT(mean[2], mean[1]) << what;
    EXPECT_LT(mean[2], 0.03) << what;
    EXPECT_LT(worst[2], worst[0]) << what;
    for (const SimRun& r : runs) EXPECT_LT(r.lengthError, 1e-5) << what;
}

}  // namespace

TEST(SolverConvergence, DefaultParametersConvergeWhenSubstepsDouble) {
    expectConvergence(SimParams(), false, "defaults");
}

TEST(SolverConvergence, StiffBendingAndHairFrictionConverge) {
    SimParams p;
    p.bendStiffness = 0.9;
    p.hairHair = true;
    p.hairFriction = 0.3;
    p.gridCell = 0.03;
    expectConvergence(p, false, "stiff + hair-hair");
}

TEST(SolverConvergence, CollisionsWithFrictionConverge) {
    SimParams p;
    p.friction = 0.6;
    expectConvergence(p, true, "sphere collider");
}

TEST(SolverConvergenceScratch, DISABLED_Table) {
    // A table for tuning: GTEST_ALSO_RUN_DISABLED_TESTS=1 BEND=0.9 COL=1 test_sim ...
    auto env = [](const char* n, double d) { const char* v = std::getenv(n); return v ? std::atof(v) : d; };
    SimParams p;
    p.bendStiffness = env("BEND", 0.5);
    p.damping = env("DAMP", 0.9);
    p.drag = env("DRAG", 0.5);
    p.iterations = int(env("ITER", 2));
    p.constraintIterations = int(env("CITER", 4));
    p.globalShape = env("GLOBAL", 0);
    p.hairHair = env("HH", 0) > 0;
    p.hairFriction = env("HH", 0);
    p.gridCell = 0.03;
    p.friction = env("FRIC", 0.3);
    const bool col = env("COL", 0) > 0;
    const int frames = int(env("FRAMES", 18));
    std::vector<SimRun> runs;
    for (int s : {1, 2, 4, 8, 16, 32, 64}) runs.push_back(simulate(s, p, col, frames));
    for (size_t k = 0; k + 1 < runs.size(); ++k)
        std::printf("%d-%d: max %.4f mean %.4f\n", 1 << k, 2 << k, difference(runs[k], runs[k + 1]),
                    meanDifference(runs[k], runs[k + 1]));
}
