// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>

#include "core/base/error.h"
#include "core/scene/motion.h"

using namespace hairsr;

static void expectNear(const Vec3d& a, const Vec3d& b, double tol = 1e-12) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

TEST(Transform, QuaternionRotatesAndInverts) {
    Quatd q = Quatd::fromAxisAngle({0, 0, 1}, M_PI / 2);
    expectNear(q.rotate({1, 0, 0}), {0, 1, 0});
    RigidTransform t{q, {1, 2, 3}};
    Vec3d p{0.3, -0.7, 2.0};
    expectNear(t.inverse().apply(t.apply(p)), p);
    expectNear((t * t.inverse()).apply(p), p);
    double m[9];
    q.toMatrix(m);
    EXPECT_NEAR(m[1], -1.0, 1e-12);  // row 0: (0, -1, 0)
}

TEST(Transform, EulerXYZMatchesComposition) {
    Vec3d e{0.3, -0.5, 1.1};
    Quatd q = Quatd::fromEulerXYZ(e);
    Vec3d v{0.2, 0.4, -0.9};
    Vec3d expected = Quatd::fromAxisAngle({0, 0, 1}, e.z).rotate(
        Quatd::fromAxisAngle({0, 1, 0}, e.y).rotate(Quatd::fromAxisAngle({1, 0, 0}, e.x).rotate(v)));
    expectNear(q.rotate(v), expected);
}

TEST(Transform, SlerpHalfwayAndShortArc) {
    Quatd a = Quatd::identity();
    Quatd b = Quatd::fromAxisAngle({0, 1, 0}, 1.0);
    Quatd h = slerp(a, b, 0.5);
    expectNear(h.rotate({1, 0, 0}), Quatd::fromAxisAngle({0, 1, 0}, 0.5).rotate({1, 0, 0}));
    // -b is the same rotation: slerp must take the short way.
    Quatd nb{-b.w, -b.x, -b.y, -b.z};
    expectNear(slerp(a, nb, 0.5).rotate({1, 0, 0}), h.rotate({1, 0, 0}));
}

TEST(RigidMotion, InterpolatesAboutPivotAndClamps) {
    RigidKey k0{1, {0, 0, 0}, Quatd::identity()};
    RigidKey k1{3, {2, 0, 0}, Quatd::fromAxisAngle({0, 0, 1}, M_PI / 2)};
    RigidMotion m({k0, k1}, {0, 1, 0});
    // The pivot stays put under pure rotation; translation halves at the midpoint.
    expectNear(m.at(2).apply({0, 1, 0}), {1, 1, 0});
    expectNear(m.at(3).apply({1, 1, 0}), {2, 2, 0});
    expectNear(m.at(-5).apply({5, 5, 5}), {5, 5, 5});
    expectNear(m.at(10).apply({1, 1, 0}), {2, 2, 0});
    EXPECT_FALSE(m.isIdentity());
    EXPECT_TRUE(RigidMotion().isIdentity());
}

TEST(RigidMotion, RejectsUnsortedKeys) {
    RigidKey k0{2, {}, {}};
    RigidKey k1{1, {}, {}};
    EXPECT_THROW(RigidMotion({k0, k1}), ValueError);
}
