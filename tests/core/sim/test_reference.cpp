// SPDX-License-Identifier: GPL-3.0-or-later
// The solver against recorded trajectories and against itself: the shape stage runs eight
// strands at a time in SIMD lanes, with kernels for several instruction sets; none of that
// may change the result beyond float rounding, nor make it depend on the threads, the
// instruction set or the strands packed beside a strand.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "core/collide/analytic.h"
#include "tests/core/sim/reference_scenes.h"
#include "tests/core/sim/reference_trajectory.h"
#include "tests/core/sim/sim_test_util.h"

using namespace hairsr;
using namespace hairsr::test;

namespace {

// Tolerance against the recorded trajectories, scene units (strands are 0.01-0.15 long):
// the runs differ by about 1e-16 (rounding); a change of the scheme moves them by far more.
constexpr double kReferenceTolerance = 1e-10;

// Sets HAIRSR_SIM_SIMD for the solvers constructed while it lives.
class KernelChoice {
public:
    explicit KernelChoice(const char* value) {
        const char* old = std::getenv("HAIRSR_SIM_SIMD");
        mHad = old != nullptr;
        if (mHad) mOld = old;
        if (value) setenv("HAIRSR_SIM_SIMD", value, 1);
        else unsetenv("HAIRSR_SIM_SIMD");
    }
    ~KernelChoice() {
        if (mHad) setenv("HAIRSR_SIM_SIMD", mOld.c_str(), 1);
        else unsetenv("HAIRSR_SIM_SIMD");
    }

private:
    bool mHad = false;
    std::string mOld;
};

// A groom with every kind of group: 45 strands (5 full groups of eight and a partial one),
// lengths 1 to 30 points, zero-length segments, strands crossing a capsule; hair-hair on.
std::pair<std::vector<Vec3d>, std::vector<Vec3d>> runMixed(int threads) {
    StrandSet g;
    for (int s = 0; s < 45; ++s) {
        const int n = s % 13 == 5 ? 1 : 2 + (s * 11) % 29;
        const double phi = 2 * M_PI * s / 45;
        Vec3d p(std::cos(phi) * 0.06, 0, std::sin(phi) * 0.06);
        std::vector<Vec3f> pts;
        for (int i = 0; i < n; ++i) {
            pts.push_back(Vec3f(p));
            if (s % 7 == 2 && i % 5 == 1) continue;  // a repeated point
            p += Vec3d(std::cos(phi) * 0.008, -0.003, std::sin(phi) * 0.008);
        }
        g.addStrand(pts.data(), uint32_t(pts.size()));
    }
    SimParams p;
    p.threads = threads;
    p.substeps = 3;
    p.globalShape = 0.05;
    p.hairHair = true;
    p.hairFriction = 0.2;
    p.gridCell = 0.02;
    Solver sim(g, p, 1.0, 24);
    ColliderSet cs;
    cs.add(std::make_unique<CapsuleCollider>(Vec3d(-0.2, -0.08, 0), Vec3d(0.2, -0.08, 0), 0.03));
    sim.setColliders(&cs);
    for (int f = 1; f <= 10; ++f) sim.stepFrame(referenceMotion(f), {RigidTransform::identity()});
    EXPECT_GT(sim.stats().contacts, 0);
    EXPECT_LT(maxLengthError(sim), 1e-5);
    return {sim.positions(), sim.velocities()};
}

bool sameBits(const std::vector<Vec3d>& a, const std::vector<Vec3d>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3d)) == 0;
}

}  // namespace

TEST(SolverReference, MatchesTheRecordedTrajectoriesWithinRounding) {
    const auto cases = referenceCases();
    ASSERT_EQ(cases.size(), sizeof(kReferencePositions) / sizeof(kReferencePositions[0]));
    for (size_t k = 0; k < cases.size(); ++k) {
        const std::vector<Vec3d> x = runReference(cases[k]);
        ASSERT_EQ(x.size(), size_t(kReferencePoints)) << cases[k].name;
        double worst = 0, moved = 0;
        for (size_t i = 0; i < x.size(); ++i) {
            const Vec3d want(kReferencePositions[k][i][0], kReferencePositions[k][i][1],
                             kReferencePositions[k][i][2]);
            worst = std::max(worst, distance(x[i], want));
            moved = std::max(moved, distance(want, Vec3d(referenceGroom().positions[i])));
        }
        std::printf("[%s] largest distance to the recording %.3g (scene units)\n", cases[k].name,
                    worst);
        EXPECT_LT(worst, kReferenceTolerance) << cases[k].name;
        EXPECT_GT(moved, 0.01) << cases[k].name << ": the recording should show motion";
    }
}

TEST(SolverReference, TheRecordingIsSensitiveToTheShapeStage) {
    // The tolerance is meaningful: a small change of a shape parameter moves far past it.
    ReferenceCase c = referenceCases()[0];
    c.params.bendStiffness *= 1.001;
    const std::vector<Vec3d> x = runReference(c);
    double worst = 0;
    for (size_t i = 0; i < x.size(); ++i)
        worst = std::max(worst, distance(x[i], Vec3d(kReferencePositions[0][i][0],
                                                     kReferencePositions[0][i][1],
                                                     kReferencePositions[0][i][2])));
    EXPECT_GT(worst, 1e3 * kReferenceTolerance);
}

TEST(SolverReference, EveryKernelGivesTheSameBits) {
    // HAIRSR_SIM_SIMD=generic / avx2 forces the narrower kernels; without it the widest the
    // processor has runs. On a processor without them the runs coincide trivially.
    std::pair<std::vector<Vec3d>, std::vector<Vec3d>> best, avx2, generic;
    { KernelChoice k(nullptr); best = runMixed(2); }
    { KernelChoice k("avx2"); avx2 = runMixed(2); }
    { KernelChoice k("generic"); generic = runMixed(2); }
    EXPECT_TRUE(sameBits(best.first, generic.first));
    EXPECT_TRUE(sameBits(best.second, generic.second));
    EXPECT_TRUE(sameBits(avx2.first, generic.first));
    EXPECT_TRUE(sameBits(avx2.second, generic.second));
}

TEST(SolverReference, MixedGroupsAreBitIdenticalForAnyThreadCount) {
    const auto a = runMixed(1), b = runMixed(2), c = runMixed(3);
    EXPECT_TRUE(sameBits(a.first, b.first));
    EXPECT_TRUE(sameBits(a.second, b.second));
    EXPECT_TRUE(sameBits(a.first, c.first));
    EXPECT_TRUE(sameBits(a.second, c.second));
}

TEST(SolverReference, AStrandDoesNotDependOnTheStrandsGroupedWithIt) {
    // Strand 3 alone and among others: of the mixed reference groom (a partial group of
    // unequal strands), and of eight equal strands (a full group, the kernel's unmasked
    // path). The same bits each time.
    const StrandSet grooms[] = {referenceGroom(), straightGroom(8, 12, 0.12, {1, -0.2, 0.3})};
    for (const StrandSet& all : grooms) {
        StrandSet one;
        std::vector<Vec3f> pts(all.positions.begin() + all.first(3),
                               all.positions.begin() + all.first(3) + all.pointsOf(3));
        one.addStrand(pts.data(), uint32_t(pts.size()));
        SimParams p;
        p.globalShape = 0.1;
        Solver a(all, p, 1.0, 24), b(one, p, 1.0, 24);
        for (int f = 1; f <= 8; ++f) {
            a.stepFrame(referenceMotion(f));
            b.stepFrame(referenceMotion(f));
        }
        for (uint32_t i = 0; i < one.pointCount(); ++i)
            EXPECT_EQ(0, std::memcmp(&a.positions()[all.first(3) + i], &b.positions()[i],
                                     sizeof(Vec3d)))
                << all.strandCount() << " strands, point " << i;
    }
}
