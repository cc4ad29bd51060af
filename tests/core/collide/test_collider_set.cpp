// SPDX-License-Identifier: GPL-3.0-or-later
// ColliderSet: minimum over colliders, transforms, surface velocity.
#include <gtest/gtest.h>

#include <cmath>

#include "core/base/error.h"
#include "core/collide/analytic.h"
#include "core/collide/collider_set.h"

using namespace hairsr;

TEST(ColliderSet, EmptyIsInfinitelyFar) {
    ColliderSet set;
    int which = 7;
    EXPECT_TRUE(std::isinf(set.signedDistance({0, 0, 0}, nullptr, &which)));
    EXPECT_EQ(which, -1);
    EXPECT_THROW(set.add(nullptr), ValueError);
}

TEST(ColliderSet, MinimumOverColliders) {
    ColliderSet set;
    set.add(std::make_unique<SphereCollider>(Vec3d(0, 0, 0), 1));
    set.add(std::make_unique<CapsuleCollider>(Vec3d(3, 0, 0), Vec3d(3, 1, 0), 0.5));
    int which;
    Vec3d n;
    EXPECT_NEAR(set.signedDistance({2, 0, 0}, &n, &which), 0.5, 1e-12);
    EXPECT_EQ(which, 1);
    EXPECT_NEAR(n.x, -1, 1e-12);
    EXPECT_NEAR(set.signedDistance({0.5, 0, 0}, &n, &which), -0.5, 1e-12);
    EXPECT_EQ(which, 0);
}

TEST(ColliderSet, TransformsAndSurfaceVelocity) {
    ColliderSet set;
    set.add(std::make_unique<SphereCollider>(Vec3d(0, 0, 0), 1));
    EXPECT_THROW(set.setTransforms({}), ValueError);
    RigidTransform bad;
    bad.translation.x = NAN;
    EXPECT_THROW(set.setTransforms({bad}), ValueError);
    set.setTransforms({RigidTransform{Quatd(), {0.5, 0, 0}}});
    // Moved 0.5 in x in 0.25 s: 2 units/s everywhere.
    Vec3d v = set.surfaceVelocity(0, {1.5, 0, 0}, 0.25);
    EXPECT_NEAR(v.x, 2, 1e-12);
    EXPECT_NEAR(v.y, 0, 1e-12);
    set.resetPrevious();
    EXPECT_NEAR(length(set.surfaceVelocity(0, {1.5, 0, 0}, 0.25)), 0, 1e-12);
    // Spin about z by 0.1 rad in 0.1 s: surface speed ~ r * omega tangentially.
    set.setTransforms({RigidTransform{Quatd::fromAxisAngle({0, 0, 1}, 0.1), {0.5, 0, 0}}});
    v = set.surfaceVelocity(0, {1.5, 0, 0}, 0.1);
    EXPECT_NEAR(v.y, 1.0, 0.01);
    EXPECT_EQ(set.surfaceVelocity(-1, {0, 0, 0}, 0.1), Vec3d());
}
