// SPDX-License-Identifier: GPL-3.0-or-later
// Building a scene's colliders: the mesh collider's voxel size, from the scene or derived from
// the mesh and the hair's scale.
#include <gtest/gtest.h>

#include <string>

#include "core/base/error.h"
#include "core/pipeline/colliders.h"
#include "tests/core/collide/mesh_shapes.h"

using namespace hairsr;

namespace {

/// `strands` straight strands of `points` points spaced `step` apart.
StrandSet straightGroom(int strands, int points, float step) {
    StrandSet g;
    for (int s = 0; s < strands; ++s) {
        std::vector<Vec3f> p;
        for (int i = 0; i < points; ++i) p.push_back(Vec3f(float(s), step * float(i), 0));
        g.addStrand(p.data(), uint32_t(p.size()));
    }
    return g;
}

SceneDesc metreScene() {
    SceneDesc s;
    s.metresPerUnit = 1.0;
    s.sim.collisionMargin = 0.0005;
    return s;
}

}  // namespace

TEST(Colliders, HairScaleIsTheMedianSegmentLength) {
    StrandSet g = straightGroom(3, 5, 0.01f);
    std::vector<Vec3f> longOne = {{0, 0, 0}, {0, 1, 0}};
    g.addStrand(longOne.data(), 2);  // one long segment does not move the median
    EXPECT_NEAR(hairSegmentScale(g), 0.01, 1e-7);
    EXPECT_EQ(hairSegmentScale(StrandSet{}), 0.0);
    std::vector<Vec3f> single = {{0, 0, 0}};
    StrandSet points;
    points.addStrand(single.data(), 1);
    EXPECT_EQ(hairSegmentScale(points), 0.0);  // 1-point strands have no segment
}

TEST(Colliders, DefaultVoxelFollowsTheHairOnALargeBody) {
    const SceneDesc scene = metreScene();
    const TriMesh head = test::boxMesh({0, 0, 0}, {0.24, 0.24, 0.24});   // a head, metres
    const TriMesh body = test::boxMesh({0, 0, 0}, {2.0, 1.0, 1.0});      // a large animal
    // Long hair: the mesh's extent decides (extent / 160).
    EXPECT_NEAR(defaultVoxelSize(head, scene, 0.012), 0.24 / 160, 1e-9);
    EXPECT_NEAR(defaultVoxelSize(head, scene), 0.24 / 160, 1e-9);
    // Short fur (5 mm segments) on a 2 m body: half the segment, not 12.5 mm voxels ...
    EXPECT_NEAR(defaultVoxelSize(body, scene, 0.005), 0.0025, 1e-9);
    // ... but never finer than extent / 1000, and never under half the collision margin.
    EXPECT_NEAR(defaultVoxelSize(body, scene, 1e-4), 0.002, 1e-9);
    SceneDesc wide = scene;
    wide.sim.collisionMargin = 0.01;
    EXPECT_NEAR(defaultVoxelSize(head, wide, 0.012), 0.005, 1e-9);
}

TEST(Colliders, TheScenesVoxelSizeIsUsed) {
    SceneDesc scene = metreScene();
    ColliderDesc c;
    c.name = "body";
    c.shape = ColliderShape::Mesh;
    scene.colliders.push_back(c);
    const std::vector<TriMesh> meshes = {test::boxMesh({0, 0, 0}, {1, 1, 1})};
    EXPECT_EQ(buildColliders(scene, meshes).size(), 1u);
    // A voxel so fine the grid is refused proves the setting reaches the level set, and the
    // error names the collider.
    scene.colliders[0].voxelSize = 1e-4;
    try {
        buildColliders(scene, meshes);
        FAIL() << "a 10^12-voxel grid was accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("collider body"), std::string::npos) << e.what();
    }
}
