// SPDX-License-Identifier: GPL-3.0-or-later
// Sphere and capsule signed distances against their closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/base/error.h"
#include "core/collide/analytic.h"

using namespace hairsr;

TEST(Analytic, SphereMatchesFormulaEverywhere) {
    SphereCollider s({1, 2, 3}, 0.5);
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(-2, 2);
    for (int k = 0; k < 1000; ++k) {
        Vec3d p(1 + u(rng), 2 + u(rng), 3 + u(rng));
        Vec3d n;
        double d = s.signedDistance(p, &n);
        EXPECT_NEAR(d, distance(p, Vec3d(1, 2, 3)) - 0.5, 1e-12);
        EXPECT_NEAR(length(n), 1.0, 1e-12);
        EXPECT_GT(dot(n, p - Vec3d(1, 2, 3)), 0);
    }
    Vec3d n;
    EXPECT_DOUBLE_EQ(s.signedDistance({1, 2, 3}, &n), -0.5);  // deep inside: the centre
    EXPECT_NEAR(length(n), 1.0, 1e-12);
}

TEST(Analytic, CapsuleMatchesFormula) {
    CapsuleCollider c({0, 0, 0}, {0, 2, 0}, 0.25);
    EXPECT_NEAR(c.signedDistance({1, 1, 0}), 0.75, 1e-12);      // beside the segment
    EXPECT_NEAR(c.signedDistance({0, 3, 0}), 0.75, 1e-12);      // beyond end b
    EXPECT_NEAR(c.signedDistance({0, -1, 0}), 0.75, 1e-12);     // beyond end a
    EXPECT_NEAR(c.signedDistance({0.1, 1, 0}), -0.15, 1e-12);   // inside
    Vec3d n;
    EXPECT_NEAR(c.signedDistance({0, 1, 0}, &n), -0.25, 1e-12); // on the axis
    EXPECT_NEAR(length(n), 1.0, 1e-12);
    EXPECT_NEAR(dot(n, Vec3d(0, 1, 0)), 0.0, 1e-12);            // perpendicular to the axis
    c.signedDistance({1, 3, 0}, &n);
    EXPECT_NEAR(n.x, std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(n.y, std::sqrt(0.5), 1e-12);
    // Degenerate capsule is a sphere.
    CapsuleCollider ball({1, 1, 1}, {1, 1, 1}, 1);
    EXPECT_NEAR(ball.signedDistance({1, 4, 1}), 2.0, 1e-12);
}

TEST(Analytic, TransformMovesTheSolid) {
    SphereCollider s({0, 0, 0}, 1);
    RigidTransform t{Quatd::fromAxisAngle({0, 0, 1}, 1.0), {1e4, 0, 0}};
    s.setTransform(t);
    Vec3d n;
    EXPECT_NEAR(s.signedDistance({1e4 + 2, 0, 0}, &n), 1.0, 1e-9);
    EXPECT_NEAR(n.x, 1.0, 1e-9);
    CapsuleCollider c({0, 0, 0}, {1, 0, 0}, 0.1);
    c.setTransform({Quatd::fromAxisAngle({0, 0, 1}, M_PI / 2), {}});
    EXPECT_NEAR(c.signedDistance({0, 1, 0}), -0.1, 1e-12);  // the segment now runs along +y
    EXPECT_NEAR(c.signedDistance({1, 0, 0}), 0.9, 1e-12);
}

TEST(Analytic, BadInputIsAValueError) {
    EXPECT_THROW(SphereCollider({0, 0, 0}, 0), ValueError);
    EXPECT_THROW(SphereCollider({0, 0, 0}, -1), ValueError);
    EXPECT_THROW(SphereCollider({0, NAN, 0}, 1), ValueError);
    EXPECT_THROW(CapsuleCollider({0, 0, 0}, {INFINITY, 0, 0}, 1), ValueError);
    EXPECT_THROW(CapsuleCollider({0, 0, 0}, {1, 0, 0}, NAN), ValueError);
    try {
        SphereCollider({0, 0, 0}, -2);
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos);
    }
}
