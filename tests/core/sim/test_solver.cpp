// SPDX-License-Identifier: GPL-3.0-or-later
// DFTL solver: inextensibility, rest, energy, kinematic roots, determinism, input errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/base/error.h"
#include "core/collide/analytic.h"
#include "tests/core/sim/sim_test_util.h"

using namespace hairsr;
using namespace hairsr::test;

namespace {
RigidTransform spin(double angle, const Vec3d& t = {}) {
    return {Quatd::fromAxisAngle({0.3, 1, 0.2}, angle), t};
}
}  // namespace

TEST(Solver, InextensibleAfterEveryFrame) {
    for (int projection : {4, 0}) {  // the default, and pure DFTL
        SimParams p;
        p.constraintIterations = projection;
        p.turbulence = 3;
        p.wind = {2, 0, 1};
        p.hairHair = true;
        p.hairRepulsion = 0.2;
        p.globalShape = 0.1;
        StrandSet g = straightGroom(25, 24, 0.3, {1, -0.3, 0});
        Solver sim(g, p, 1.0, 24);
        ColliderSet cs;
        // The ball cuts through the groom's rest pose: contacts from the first frame.
        cs.add(std::make_unique<SphereCollider>(Vec3d(0.15, -0.12, 0.02), 0.1));
        sim.setColliders(&cs);
        for (int f = 1; f <= 40; ++f) {
            sim.stepFrame(spin(0.15 * f, {0.01 * f, 0, 0}), {spin(0.15 * f, {0.01 * f, 0, 0})});
            ASSERT_LE(maxLengthError(sim), 1e-5) << "frame " << f << " projection " << projection;
            ASSERT_TRUE(allFinite(sim));
        }
        EXPECT_EQ(sim.stats().frames, 40);
        EXPECT_EQ(sim.stats().steps, 40 * p.substeps);
        EXPECT_GT(sim.stats().contacts, 0);
        EXPECT_GT(sim.stats().totalMs, 0);
    }
}

TEST(Solver, RootsFollowTheirTransformExactly) {
    StrandSet g = straightGroom(9, 8, 0.2, {0, -1, 0}, {1, 2, 3});
    Solver sim(g, SimParams(), 1.0, 30);
    for (int f = 1; f <= 10; ++f) {
        RigidTransform t = spin(0.3 * f, {0, 0.1 * f, 0});
        sim.stepFrame(t);
        for (size_t s = 0; s < sim.strandCount(); ++s) {
            const Vec3d want = t.apply(Vec3d(g.positions[g.first(s)]));
            EXPECT_LT(distance(sim.positions()[sim.offsets()[s]], want), 1e-12);
        }
    }
}

TEST(Solver, HangingStrandStaysExactlyStillEvenAtOneStepPerFrameAndFullDamping) {
    // The DFTL trap: with s_damping = 1 and a large dt, the child's correction keeps a
    // velocity alive in a strand that hangs still.
    SimParams p;
    p.substeps = 1;
    p.damping = 1.0;
    p.drag = 0;
    StrandSet g = straightGroom(4, 32, 0.5, {0, -1, 0});
    Solver sim(g, p, 1.0, 24);
    for (int f = 0; f < 50; ++f) sim.stepFrame(RigidTransform::identity());
    EXPECT_LT(maxSpeed(sim), 1e-9);
    for (size_t i = 0; i < g.pointCount(); ++i)
        EXPECT_LT(distance(sim.positions()[i], Vec3d(g.positions[i])), 1e-9);
}

TEST(Solver, BentStrandSettlesUnderGravityWithoutDrift) {
    for (int substeps : {1, 4, 16}) {
        SimParams p;
        p.substeps = substeps;
        p.bendStiffness = 0.9;
        p.drag = 2;
        StrandSet g = straightGroom(4, 16, 0.2, {1, 0.2, 0});
        Solver sim(g, p, 1.0, 24);
        std::vector<Vec3d> prev2, prev1;
        for (int f = 0; f < 240; ++f) {
            prev2 = prev1;
            prev1 = sim.positions();
            sim.stepFrame(RigidTransform::identity());
        }
        EXPECT_LT(maxSpeed(sim), 1e-4) << "substeps " << substeps;
        double second = 0;
        for (size_t i = 0; i < prev1.size(); ++i) {
            const Vec3d d2 = sim.positions()[i] - prev1[i] * 2.0 + prev2[i];
            second = std::max(second, length(d2));
        }
        EXPECT_LT(second, 1e-7) << "substeps " << substeps;
        // It sagged (gravity acts) but stays near the rest shape (bending acts).
        const auto& x = sim.positions();
        const size_t tip = sim.offsets()[1] - 1;
        EXPECT_LT(x[tip].y, double(g.positions[tip].y) - 1e-4);
        EXPECT_GT(x[tip].y, double(g.positions[tip].y) - 0.2);
        // No drift: another 60 frames move nothing.
        const std::vector<Vec3d> settled = x;
        for (int f = 0; f < 60; ++f) sim.stepFrame(RigidTransform::identity());
        for (size_t i = 0; i < settled.size(); ++i)
            ASSERT_LT(distance(settled[i], sim.positions()[i]), 1e-6) << "substeps " << substeps;
    }
}

namespace {
// Kinetic + gravitational potential energy per unit mass, summed over dynamic points.
double energy(const Solver& sim, const Vec3d& g) {
    double e = 0;
    const auto& off = sim.offsets();
    for (size_t s = 0; s + 1 < off.size(); ++s)
        for (uint32_t i = off[s] + 1; i < off[s + 1]; ++i)
            e += 0.5 * lengthSquared(sim.velocities()[i]) - dot(g, sim.positions()[i]);
    return e;
}
}  // namespace

TEST(Solver, NoEnergyGainWithoutInput) {
    // A horizontal chain falls and swings with no drag and no shape: only gravity acts, so
    // the energy may only fall, whatever the step and damping.
    for (int substeps : {1, 4, 40}) {
        for (double damping : {0.0, 0.5, 0.9, 1.0}) {
            SimParams p;
            p.substeps = substeps;
            p.damping = damping;
            p.drag = 0;
            p.bendStiffness = 0;
            StrandSet g = straightGroom(1, 20, 0.5, {1, 0, 0});
            Solver sim(g, p, 1.0, 24);
            const double e0 = energy(sim, p.gravity);
            double worst = -1e30;
            for (int f = 0; f < 96; ++f) {
                sim.stepFrame(RigidTransform::identity());
                worst = std::max(worst, energy(sim, p.gravity) - e0);
            }
            // Scale: the potential energy the chain can release (~ 19 points x 9.81 x 0.25).
            EXPECT_LE(worst, 1e-3 * 19 * 9.81 * 0.25)
                << "substeps " << substeps << " damping " << damping;
        }
    }
}

TEST(Solver, BitIdenticalForAnyThreadCount) {
    auto run = [](int threads) {
        SimParams p;
        p.threads = threads;
        p.hairHair = true;
        p.hairFriction = 0.2;
        p.hairRepulsion = 0.5;
        p.gridCell = 0.02;
        p.turbulence = 2;
        p.wind = {1, 0, 0};
        StrandSet g = straightGroom(300, 16, 0.25, {0.2, -1, 0.1}, {}, 0.005);
        Solver sim(g, p, 1.0, 24);
        ColliderSet cs;
        cs.add(std::make_unique<CapsuleCollider>(Vec3d(0, -0.2, -0.1), Vec3d(0.1, -0.2, 0.2), 0.05));
        sim.setColliders(&cs);
        for (int f = 1; f <= 12; ++f) sim.stepFrame(spin(0.2 * f), {RigidTransform::identity()});
        return std::make_pair(sim.positions(), sim.velocities());
    };
    const auto a = run(1), b = run(2), c = run(3);
    ASSERT_EQ(a.first.size(), b.first.size());
    EXPECT_EQ(0, std::memcmp(a.first.data(), b.first.data(), a.first.size() * sizeof(Vec3d)));
    EXPECT_EQ(0, std::memcmp(a.second.data(), b.second.data(), a.second.size() * sizeof(Vec3d)));
    EXPECT_EQ(0, std::memcmp(a.first.data(), c.first.data(), a.first.size() * sizeof(Vec3d)));
}

TEST(Solver, HairHairChangesTheMotionAndIsOffByDefault) {
    auto run = [](bool on) {
        SimParams p;
        p.hairHair = on;
        p.hairFriction = 0.5;
        p.gridCell = 0.02;
        StrandSet g = straightGroom(64, 12, 0.2, {1, 0, 0}, {}, 0.004);
        Solver sim(g, p, 1.0, 24);
        for (int f = 1; f <= 6; ++f) sim.stepFrame(spin(0.3 * f));
        EXPECT_EQ(sim.stats().gridCells > 0, on);
        return sim.positions();
    };
    EXPECT_FALSE(SimParams().hairHair);
    const auto off = run(false), on = run(true);
    double diff = 0;
    for (size_t i = 0; i < off.size(); ++i) diff = std::max(diff, distance(off[i], on[i]));
    EXPECT_GT(diff, 1e-4);
}

TEST(Solver, WindPushesAndDragBoundsTheSpeed) {
    SimParams p;
    p.gravity = {0, 0, 0};
    p.wind = {3, 0, 0};
    p.drag = 5;
    p.bendStiffness = 0;
    StrandSet g = straightGroom(1, 10, 0.3, {0, -1, 0});
    Solver sim(g, p, 1.0, 24);
    for (int f = 0; f < 48; ++f) sim.stepFrame(RigidTransform::identity());
    const Vec3d tip = sim.positions().back();
    EXPECT_GT(tip.x, 0.25);  // blown downwind, nearly horizontal
    EXPECT_LT(maxSpeed(sim), 3.0 + 1e-9);
}

TEST(Solver, UnitsScaleWithMetresPerUnit) {
    // The same groom in metres and in millimetres moves the same (in metres).
    auto tipY = [](double mpu) {
        StrandSet g = straightGroom(1, 12, 0.2 / mpu, {1, 0, 0});
        SimParams p;
        Solver sim(g, p, mpu, 24);
        for (int f = 0; f < 10; ++f) sim.stepFrame(RigidTransform::identity());
        return sim.positions().back().y * mpu;
    };
    const double m = tipY(1.0), mm = tipY(0.001);
    EXPECT_LT(m, -0.01);
    EXPECT_NEAR(m, mm, 1e-6);  // float rest positions in mm round at ~1e-8 m
}

TEST(Solver, BadInputNamesTheProblem) {
    StrandSet g = straightGroom(5, 6, 0.1, {0, -1, 0});
    auto message = [](auto&& f) {
        try { f(); } catch (const ValueError& e) { return std::string(e.what()); }
        return std::string("no error");
    };
    StrandSet nan = g;
    nan.positions[nan.first(3) + 2].y = NAN;
    EXPECT_NE(message([&] { Solver s(nan, SimParams(), 1, 24); }).find("strand 3, point 2"),
              std::string::npos);
    StrandSet inf = g;
    inf.positions[inf.first(4)].x = INFINITY;
    EXPECT_NE(message([&] { Solver s(inf, SimParams(), 1, 24); }).find("strand 4"),
              std::string::npos);
    SimParams bad;
    bad.substeps = 0;
    EXPECT_NE(message([&] { Solver s(g, bad, 1, 24); }).find("substeps"), std::string::npos);
    bad = SimParams();
    bad.damping = 1.5;
    EXPECT_NE(message([&] { Solver s(g, bad, 1, 24); }).find("damping"), std::string::npos);
    EXPECT_THROW(Solver(g, SimParams(), 0.0, 24), ValueError);
    EXPECT_THROW(Solver(g, SimParams(), NAN, 24), ValueError);
    EXPECT_THROW(Solver(g, SimParams(), 1, 0), ValueError);
    StrandSet empty = g;
    empty.offsets.push_back(empty.offsets.back());
    EXPECT_NE(message([&] { Solver s(empty, SimParams(), 1, 24); }).find("strand 5"),
              std::string::npos);

    Solver sim(g, SimParams(), 1, 24);
    RigidTransform t;
    t.translation.y = NAN;
    EXPECT_NE(message([&] { sim.stepFrame(t); }).find("frame 1"), std::string::npos);
    EXPECT_THROW(sim.stepFrame(RigidTransform::identity(), {RigidTransform()}), ValueError);
    ColliderSet cs;
    cs.add(std::make_unique<SphereCollider>(Vec3d(0, -1, 0), 0.1));
    sim.setColliders(&cs);
    EXPECT_THROW(sim.stepFrame(RigidTransform::identity(), {t}), ValueError);
    EXPECT_THROW(sim.stepFrame(RigidTransform::identity(), {RigidTransform(), RigidTransform()}),
                 ValueError);
    sim.stepFrame(RigidTransform::identity(), {RigidTransform()});  // still usable
    EXPECT_EQ(sim.frame(), 1);
}

TEST(Solver, CancelThrows) {
    StrandSet g = straightGroom(5, 6, 0.1, {0, -1, 0});
    Solver sim(g, SimParams(), 1, 24);
    Progress p;
    p.requestCancel();
    EXPECT_THROW(sim.stepFrame(RigidTransform::identity(), {}, &p), Cancelled);
}

TEST(Solver, SingleRootStrandsAreKinematic) {
    StrandSet g;
    Vec3f one(1, 2, 3);
    g.addStrand(&one, 1);
    Solver sim(g, SimParams(), 1, 24);
    sim.stepFrame({Quatd(), {1, 0, 0}});
    EXPECT_NEAR(sim.positions()[0].x, 2, 1e-12);
}
