// SPDX-License-Identifier: GPL-3.0-or-later
// Warnings for grooms made elsewhere: tiny strands, repeated points, roots and samples inside
// the colliders at rest; counted, with the first strand indices, in the scene's units.
#include <gtest/gtest.h>

#include <memory>

#include "core/collide/analytic.h"
#include "core/pipeline/groom_checks.h"

using namespace hairsr;

namespace {

/// A straight strand of `points` points from `root` along `dir`, `step` apart.
void addStraight(StrandSet& g, Vec3f root, Vec3f dir, float step, int points) {
    std::vector<Vec3f> p;
    for (int i = 0; i < points; ++i) p.push_back(root + dir * (step * float(i)));
    g.addStrand(p.data(), uint32_t(p.size()));
}

SceneDesc sceneIn(double metresPerUnit) {
    SceneDesc s;
    s.metresPerUnit = metresPerUnit;
    return s;
}

}  // namespace

TEST(GroomChecks, ACleanGroomHasNoFinding) {
    StrandSet g;
    for (int s = 0; s < 20; ++s) addStraight(g, {float(s) * 0.01f, 0.1f, 0}, {0, 1, 0}, 0.01f, 8);
    ColliderSet none;
    EXPECT_TRUE(checkGroom(g, sceneIn(1), none).empty());
    ColliderSet head;
    head.add(std::make_unique<SphereCollider>(Vec3d(0, 0, 0), 0.1));  // roots on its surface
    StrandSet onSkin;
    addStraight(onSkin, {0, 0.1f, 0}, {0, 1, 0}, 0.01f, 8);
    EXPECT_TRUE(checkGroom(onSkin, sceneIn(1), head).empty());
}

TEST(GroomChecks, TinyStrandsAreCountedInTheScenesUnits) {
    // Millimetre scene: strands of 0.5 mm (tiny) and 20 mm (fine); strand indices 1, 3, 5, ...
    StrandSet g;
    for (int s = 0; s < 14; ++s) addStraight(g, {float(s), 0, 0}, {0, 1, 0}, s % 2 ? 0.5f / 7 : 20.0f / 7, 8);
    ColliderSet none;
    const auto f = checkGroom(g, sceneIn(0.001), none);
    ASSERT_EQ(f.size(), 1u);
    EXPECT_EQ(f[0].strands, 7u);
    EXPECT_EQ(f[0].first, (std::vector<size_t>{1, 3, 5, 7, 9}));
    const std::string line = describeFinding(f[0], "bangs.hair");
    EXPECT_EQ(line.rfind("bangs.hair: 7 strand(s) shorter than 1 mm (strands 1, 3, 5, 7, 9, ...; the shortest 0.5", 0), 0u)
        << line;
    // The same strands in metres are half a metre long: nothing to say.
    EXPECT_TRUE(checkGroom(g, sceneIn(1), none).empty());
}

TEST(GroomChecks, RepeatedPointsRootsAndSamplesInsideAreNamed) {
    ColliderSet head;
    head.add(std::make_unique<SphereCollider>(Vec3d(0, 0, 0), 0.1));
    StrandSet g;
    addStraight(g, {0, 0.1f, 0}, {0, 1, 0}, 0.01f, 8);       // 0: fine
    addStraight(g, {0, 0.05f, 0}, {0, 1, 0}, 0.02f, 8);      // 1: root 50 mm inside, samples inside
    addStraight(g, {0.1f, 0.001f, 0}, {-1, 0, 0}, 0.01f, 8); // 2: root on the skin, hair dives in
    std::vector<Vec3f> dup = {{0, 0.2f, 0}, {0, 0.3f, 0}, {0, 0.3f, 0}, {0, 0.4f, 0}};
    g.addStrand(dup.data(), 4);                              // 3: a repeated point
    std::vector<Vec3f> one = {{0, 0.5f, 0}};
    g.addStrand(one.data(), 1);                              // 4: one point, not checked here
    const auto f = checkGroom(g, sceneIn(1), head);
    ASSERT_EQ(f.size(), 3u);
    EXPECT_EQ(f[0].what, "strand(s) with repeated points (zero-length segments)");
    EXPECT_EQ(f[0].first, (std::vector<size_t>{3}));
    EXPECT_EQ(f[1].first, (std::vector<size_t>{1}));
    EXPECT_NE(describeFinding(f[1], "g.hair").find("the deepest 50 mm inside"), std::string::npos)
        << describeFinding(f[1], "g.hair");
    EXPECT_EQ(f[2].first, (std::vector<size_t>{1, 2}));
    EXPECT_EQ(describeFinding(f[0], "g.hair"),
              "g.hair: 1 strand(s) with repeated points (zero-length segments) (strand 3; 1 zero-length segment(s) in all)");
}
