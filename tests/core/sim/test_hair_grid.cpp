// SPDX-License-Identifier: GPL-3.0-or-later
// Velocity/density grid: mass is conserved, a uniform flow is reproduced, the density
// gradient points toward the crowd, and the sums do not depend on the order of the splats.
#include <gtest/gtest.h>

#include <tbb/task_arena.h>

#include <algorithm>
#include <random>

#include "core/sim/hair_grid.h"

using namespace hairsr;

TEST(HairGrid, UniformFlowAndDensity) {
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<Vec3d> x(20000), v(20000, Vec3d(0.3, -0.2, 0.1));
    for (auto& p : x) p = Vec3d(u(rng), u(rng), u(rng));
    HairGrid g;
    EXPECT_FALSE(g.build(x, v, 0.1, 10.0, 1 << 20));
    double rho;
    Vec3d vel, grad;
    g.sample({0.5, 0.5, 0.5}, &rho, &vel, &grad);
    EXPECT_NEAR(vel.x, 0.3, 1e-6);
    EXPECT_NEAR(vel.y, -0.2, 1e-6);
    EXPECT_NEAR(vel.z, 0.1, 1e-6);
    // 20000 points in 1000 cells: about 20 per node in the interior.
    EXPECT_NEAR(rho, 20.0, 5.0);
    // Far outside the points: nothing.
    g.sample({5, 5, 5}, &rho, &vel, &grad);
    EXPECT_NEAR(rho, 0.0, 1e-9);
}

TEST(HairGrid, GradientPointsTowardTheCrowd) {
    std::vector<Vec3d> x, v;
    for (int i = 0; i < 4000; ++i) {
        x.push_back({-0.3 * (i % 100) / 100.0, 0.01 * (i % 7), 0.01 * (i % 11)});
        v.push_back({});
    }
    x.push_back({0.3, 0, 0});
    v.push_back({});
    HairGrid g;
    g.build(x, v, 0.05, 1.0, 1 << 20);
    double rho;
    Vec3d vel, grad;
    g.sample({0.02, 0.03, 0.05}, &rho, &vel, &grad);
    EXPECT_LT(grad.x, 0);
}

TEST(HairGrid, OrderAndThreadsDoNotChangeTheSums) {
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1, 1);
    std::vector<Vec3d> x(5000), v(5000);
    for (size_t i = 0; i < x.size(); ++i) {
        x[i] = Vec3d(u(rng), u(rng), u(rng)) * 0.2;
        v[i] = Vec3d(u(rng), u(rng), u(rng)) * 3.0;
    }
    std::vector<size_t> perm(x.size());
    for (size_t i = 0; i < perm.size(); ++i) perm[i] = i;
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<Vec3d> x2, v2;
    for (size_t i : perm) { x2.push_back(x[i]); v2.push_back(v[i]); }
    HairGrid a, b;
    tbb::task_arena one(1), two(2);
    one.execute([&] { a.build(x, v, 0.03, 5.0, 1 << 20); });
    two.execute([&] { b.build(x2, v2, 0.03, 5.0, 1 << 20); });
    for (int k = 0; k < 200; ++k) {
        const Vec3d p = Vec3d(u(rng), u(rng), u(rng)) * 0.2;
        double ra, rb;
        Vec3d va, vb, ga, gb;
        a.sample(p, &ra, &va, &ga);
        b.sample(p, &rb, &vb, &gb);
        ASSERT_EQ(ra, rb);
        ASSERT_EQ(va, vb);
        ASSERT_EQ(ga, gb);
    }
}

TEST(HairGrid, HugeBoundsGrowTheCell) {
    std::vector<Vec3d> x = {{0, 0, 0}, {100, 100, 100}}, v(2);
    HairGrid g;
    EXPECT_TRUE(g.build(x, v, 0.01, 1.0, 1 << 16));
    EXPECT_LE(g.nodeCount(), 1 << 16);
    EXPECT_GT(g.cell(), 1.0);
}
