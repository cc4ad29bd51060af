// SPDX-License-Identifier: GPL-3.0-or-later
// Nothing stays inside a sphere, capsule or mesh collider: draped hair, a strand started
// inside (eased out, not launched), a head that teleports, a collider that teleports into hair.
#include <gtest/gtest.h>

#include "core/collide/analytic.h"
#include "core/collide/mesh_level_set.h"
#include "tests/core/collide/mesh_shapes.h"
#include "tests/core/sim/sim_test_util.h"

using namespace hairsr;
using namespace hairsr::test;

namespace {
// Deepest penetration (most negative SDF) over non-root points.
double deepest(const Solver& sim, const ColliderSet& cs) {
    double worst = 1e30;
    const auto& off = sim.offsets();
    for (size_t s = 0; s + 1 < off.size(); ++s)
        for (uint32_t i = off[s] + 1; i < off[s + 1]; ++i)
            worst = std::min(worst, cs.signedDistance(sim.positions()[i]));
    return worst;
}

// Strands rooted on top of a ball of radius r at the origin, combed sideways so gravity drapes
// them over the ball.
StrandSet drapedGroom(double r, int strands, int samples, double len) {
    StrandSet g;
    for (int s = 0; s < strands; ++s) {
        const double a = 0.6 * s / strands - 0.3;
        const Vec3d n(std::sin(a), std::cos(a), 0.1 * std::sin(3.0 * s));
        const Vec3d root = normalizedOr(n, Vec3d(0, 1, 0)) * (r * 1.001);
        // Along the surface, tilted a little outward: the groom starts outside.
        const Vec3d tangent(std::cos(a), -std::sin(a), 0.2 * std::cos(1.0 * s));
        const Vec3d dir = normalizedOr(tangent + Vec3d(std::sin(a), std::cos(a), 0) * 0.3,
                                       Vec3d(1, 0, 0));
        std::vector<Vec3f> pts;
        for (int i = 0; i < samples; ++i) pts.push_back(Vec3f(root + dir * (len * i / (samples - 1))));
        g.addStrand(pts.data(), uint32_t(pts.size()));
    }
    return g;
}

const double kTol = 2e-4;  // metres: the 0.5 mm margin may be eaten, no more
}  // namespace

class DrapeOver : public ::testing::TestWithParam<int> {};

TEST_P(DrapeOver, NothingStaysInside) {
    const double r = 0.1;
    ColliderSet cs;
    if (GetParam() == 0) cs.add(std::make_unique<SphereCollider>(Vec3d(), r));
    if (GetParam() == 1)
        cs.add(std::make_unique<CapsuleCollider>(Vec3d(0, 0, -0.1), Vec3d(0, 0, 0.1), r));
    if (GetParam() == 2) cs.add(makeMeshCollider(icosphere({}, r, 3), 0.004));
    SimParams p;
    p.bendStiffness = 0.2;
    Solver sim(drapedGroom(r, 20, 24, 0.3), p, 1.0, 24);
    sim.setColliders(&cs);
    ASSERT_GT(deepest(sim, cs), 0);
    for (int f = 1; f <= 48; ++f) {
        // The head nods a little; the collider is attached to it.
        RigidTransform t{Quatd::fromAxisAngle({0, 0, 1}, 0.3 * std::sin(0.2 * f)), {}};
        sim.stepFrame(t, {t});
        ASSERT_GT(deepest(sim, cs), -kTol) << "frame " << f;
        ASSERT_LE(maxLengthError(sim), 1e-5);
    }
    EXPECT_GT(sim.stats().contacts, 100);  // it did drape onto the solid
}

INSTANTIATE_TEST_SUITE_P(Colliders, DrapeOver, ::testing::Values(0, 1, 2),
                         [](const auto& i) {
                             return std::string(i.param == 0 ? "Sphere"
                                                : i.param == 1 ? "Capsule" : "Mesh");
                         });

TEST(Collisions, StrandStartedInsideIsEasedOutNotLaunched) {
    const double r = 0.1;
    for (int kind = 0; kind < 2; ++kind) {
        ColliderSet cs;
        if (kind == 0) cs.add(std::make_unique<SphereCollider>(Vec3d(), r));
        else cs.add(makeMeshCollider(icosphere({}, r, 3), 0.004));
        // Roots on the top of the ball, strands grown straight down through it.
        StrandSet g;
        for (int s = 0; s < 6; ++s) {
            const Vec3d root(0.01 * s - 0.025, r * 1.001, 0.01 * (s % 2));
            std::vector<Vec3f> pts;
            for (int i = 0; i < 20; ++i) pts.push_back(Vec3f(root + Vec3d(0.002 * i, -0.015 * i, 0)));
            g.addStrand(pts.data(), uint32_t(pts.size()));
        }
        SimParams p;
        ASSERT_GT(p.easeInFrames, 0);
        Solver sim(g, p, 1.0, 24);
        sim.setColliders(&cs);
        ASSERT_LT(deepest(sim, cs), -0.05);  // really inside at the start
        double fastest = 0;
        for (int f = 1; f <= 30; ++f) {
            sim.stepFrame(RigidTransform::identity(), {RigidTransform::identity()});
            fastest = std::max(fastest, maxSpeed(sim));
            ASSERT_TRUE(allFinite(sim));
            ASSERT_LE(maxLengthError(sim), 1e-5);
            if (f > p.easeInFrames + 1) ASSERT_GT(deepest(sim, cs), -kTol) << "frame " << f;
        }
        // Eased: the strand crosses about its own length (0.3 m) over the ease-in frames,
        // far from the tens of m/s of an explosion.
        EXPECT_LT(fastest, 8.0) << "kind " << kind;
    }
}

TEST(Collisions, HeadThatTeleportsCarriesTheGroomAlong) {
    const double r = 0.1;
    ColliderSet cs;
    cs.add(std::make_unique<SphereCollider>(Vec3d(), r));
    cs.add(makeMeshCollider(boxMesh({-0.05, -0.3, -0.05}, {0.05, -0.1, 0.05}), 0.005));
    SimParams p;
    Solver sim(drapedGroom(r, 16, 20, 0.25), p, 1.0, 24);
    sim.setColliders(&cs);
    RigidTransform t;
    for (int f = 1; f <= 40; ++f) {
        if (f == 15) t = {Quatd::fromAxisAngle({0, 1, 0}, 2.5), {40, -3, 12}};  // a cut
        else t = {t.rotation * Quatd::fromAxisAngle({0, 0, 1}, 0.02), t.translation};
        sim.stepFrame(t, {t, t});
        ASSERT_GT(deepest(sim, cs), -kTol) << "frame " << f;
        ASSERT_LT(maxSpeed(sim), 5.0) << "frame " << f;
        ASSERT_LE(maxLengthError(sim), 1e-5);
    }
    EXPECT_EQ(sim.stats().teleports, 1);
    // The groom is with the head, not left behind 40 m away.
    EXPECT_LT(distance(sim.positions().back(), t.apply({0, 0, 0})), 0.5);
}

TEST(Collisions, ColliderTeleportingIntoHairPushesItOut) {
    ColliderSet cs;
    cs.add(std::make_unique<SphereCollider>(Vec3d(), 0.05));
    cs.add(makeMeshCollider(icosphere({}, 0.05, 2), 0.004));
    cs[0].setTransform({Quatd(), {5, 0, 0}});
    cs[1].setTransform({Quatd(), {-5, 0, 0}});
    StrandSet g = straightGroom(9, 16, 0.3, {0, -1, 0}, {-0.02, 0, -0.02}, 0.02);
    SimParams p;
    Solver sim(g, p, 1.0, 24);
    sim.setColliders(&cs);
    for (int f = 1; f <= 20; ++f) {
        std::vector<RigidTransform> ct = {cs[0].transform(), cs[1].transform()};
        if (f == 5) ct[0] = {Quatd(), {0, -0.12, 0}};   // lands in the hair
        if (f == 9) ct[1] = {Quatd(), {0.01, -0.22, 0}};
        sim.stepFrame(RigidTransform::identity(), ct);
        if (f >= 5) ASSERT_GT(deepest(sim, cs), -kTol) << "frame " << f;
        ASSERT_TRUE(allFinite(sim));
        ASSERT_LT(maxSpeed(sim), p.maxSpeed * (1 + 1e-12));
    }
}

TEST(Collisions, FrictionSlowsSlidingAlongAMovingSurface) {
    // Strands lying on a box floor that slides sideways: with friction they are dragged
    // along, without they stay behind.
    auto travel = [](double friction) {
        ColliderSet cs;
        cs.add(std::make_unique<CapsuleCollider>(Vec3d(-5, -1, 0), Vec3d(5, -1, 0), 1.0));
        SimParams p;
        p.friction = friction;
        p.bendStiffness = 0;
        p.drag = 0;
        StrandSet g = straightGroom(1, 20, 0.4, {0, 0, 1}, {0, 0.0015, 0});
        Solver sim(g, p, 1.0, 24);
        sim.setColliders(&cs);
        for (int f = 1; f <= 24; ++f)
            sim.stepFrame(RigidTransform::identity(), {RigidTransform{Quatd(), {0.02 * f, 0, 0}}});
        return sim.positions().back().x;
    };
    const double stick = travel(1.0), slide = travel(0.0);
    EXPECT_GT(stick, slide + 0.05);
}
