// SPDX-License-Identifier: GPL-3.0-or-later
// Deforming mesh colliders: the level set follows each frame's mesh, the surface velocity comes
// from the vertex motion, a frame reached directly equals one reached frame by frame.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/base/error.h"
#include "core/collide/closest_point.h"
#include "core/collide/collider_set.h"
#include "core/collide/deforming_mesh.h"
#include "mesh_shapes.h"

using namespace hairsr;

namespace {

/// A sphere of radius 1 whose centre rises by 0.1 per frame from frame 1, and whose radius
/// grows by 0.05 per frame from frame 5 on.
TriMesh sphereAt(int frame) {
    const double r = 1.0 + (frame >= 5 ? 0.05 * (frame - 4) : 0.0);
    TriMesh m = test::icosphere({0, 0.1 * (frame - 1), 0}, r, 3);
    m.name = "ball";
    return m;
}

DeformingMeshOptions coarse() {
    DeformingMeshOptions o;
    o.levelSet.voxelSize = 0.08;
    o.fps = 10;
    o.firstFrame = 1;
    return o;
}

class Counter : public Progress {};

}  // namespace

TEST(ClosestPointGrid, MatchesBruteForce) {
    const TriMesh m = test::icosphere({0.3, -0.2, 0.1}, 1.0, 2);
    const ClosestPointGrid grid(m);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-2.5, 2.5);
    for (int k = 0; k < 300; ++k) {
        const Vec3d p(u(rng), u(rng), u(rng));
        double best = std::numeric_limits<double>::infinity();
        for (const auto& t : m.triangles) {
            double a, b, c;
            const Vec3d q = closestPointOnTriangle(p, Vec3d(m.vertices[size_t(t[0])]), Vec3d(m.vertices[size_t(t[1])]),
                                                   Vec3d(m.vertices[size_t(t[2])]), &a, &b, &c);
            best = std::min(best, length(q - p));
        }
        const ClosestPoint c = grid.closest(p);
        ASSERT_GE(c.triangle, 0);
        EXPECT_NEAR(c.distance, best, 1e-9) << k;
        EXPECT_NEAR(c.weights[0] + c.weights[1] + c.weights[2], 1.0, 1e-12);
    }
}

TEST(DeformingMesh, LevelSetFollowsEachFramesMesh) {
    int reads = 0;
    DeformingMeshCollider col(sphereAt(1), coarse(), [&](int f) { ++reads; return sphereAt(f); });
    EXPECT_TRUE(col.deforms());
    EXPECT_EQ(col.frame(), DeformingMeshCollider::kRestFrame);
    EXPECT_NEAR(col.signedDistance({0, 0, 0}), -1.0, 0.03);  // the rest pose
    col.setFrame(1);
    EXPECT_FALSE(col.hasVelocities());  // the first frame has no frame before it
    EXPECT_NEAR(length(col.deformationVelocity({0, 1, 0})), 0.0, 1e-12);
    col.setFrame(4);  // reached directly: frames 3 and 4 are read
    EXPECT_EQ(col.frame(), 4);
    EXPECT_NEAR(col.signedDistance({0, 0.3, 0}), -1.0, 0.03);
    EXPECT_NEAR(col.signedDistance({0, 1.3, 0}), 0.0, 0.03);
    EXPECT_NEAR(col.signedDistance({0, -0.7, 0}), 0.0, 0.03);
    EXPECT_GT(col.signedDistance({0, -0.8, 0}), 0.05);  // where the rest pose was inside
    // Rising at 0.1 per frame at 10 fps: 1 unit/s everywhere on the surface.
    for (const Vec3d p : {Vec3d(1, 0.3, 0), Vec3d(0, 1.3, 0), Vec3d(0, 0.3, -1.02)}) {
        const Vec3d v = col.deformationVelocity(p);
        EXPECT_NEAR(v.x, 0.0, 1e-5);
        EXPECT_NEAR(v.y, 1.0, 1e-5);
        EXPECT_NEAR(v.z, 0.0, 1e-5);
    }
    // Frame 5 after 4: only frame 5 is read; the radius grows too (0.5 unit/s outward at the
    // equator, on top of the rise).
    const int before = reads;
    col.setFrame(5);
    EXPECT_EQ(reads, before + 1);
    col.setFrame(5);
    EXPECT_EQ(reads, before + 1);
    const Vec3d v = col.deformationVelocity({1.05, 0.4, 0});
    EXPECT_NEAR(v.x, 0.5, 0.05);
    EXPECT_NEAR(v.y, 1.0, 0.05);
    EXPECT_EQ(col.rebuilds(), 4);  // rest, 1, 4, 5
}

TEST(DeformingMesh, AFrameReachedDirectlyEqualsFrameByFrame) {
    DeformingMeshCollider a(sphereAt(1), coarse(), sphereAt), b(sphereAt(1), coarse(), sphereAt);
    for (int f = 1; f <= 6; ++f) a.setFrame(f);
    b.setFrame(6);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.6, 1.6);
    for (int k = 0; k < 200; ++k) {
        const Vec3d p(u(rng), 0.5 + u(rng), u(rng));
        EXPECT_EQ(a.signedDistance(p), b.signedDistance(p));
        const Vec3d va = a.deformationVelocity(p), vb = b.deformationVelocity(p);
        EXPECT_EQ(va.x, vb.x);
        EXPECT_EQ(va.y, vb.y);
        EXPECT_EQ(va.z, vb.z);
    }
}

TEST(DeformingMesh, FramesReachedAgainAreKeptNotRebuiltAndAnswerTheSame) {
    // A frame range run twice (the guide substep search does): the second pass reads no mesh
    // and builds nothing, and every answer equals the first pass's; with nothing kept it
    // rebuilds every frame and still answers the same.
    for (const size_t keepBytes : {size_t(512) << 20, size_t(0)}) {
        DeformingMeshOptions o = coarse();
        o.keepBytes = keepBytes;
        int reads = 0;
        DeformingMeshCollider col(sphereAt(1), o, [&](int f) { ++reads; return sphereAt(f); });
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(-1.6, 1.6);
        std::vector<Vec3d> points;
        for (int k = 0; k < 50; ++k) points.emplace_back(u(rng), 0.5 + u(rng), u(rng));
        std::vector<double> first;
        std::vector<Vec3d> firstVelocity;
        for (int f = 1; f <= 5; ++f) {
            col.setFrame(f);
            for (const Vec3d& p : points) first.push_back(col.signedDistance(p)), firstVelocity.push_back(col.deformationVelocity(p));
        }
        const int readsBefore = reads, rebuildsBefore = col.rebuilds();
        size_t n = 0;
        for (int f = 1; f <= 5; ++f) {
            col.setFrame(f);
            EXPECT_EQ(col.hasVelocities(), f > 1);
            for (const Vec3d& p : points) {
                EXPECT_EQ(col.signedDistance(p), first[n]) << "frame " << f;
                const Vec3d v = col.deformationVelocity(p);
                EXPECT_EQ(v.x, firstVelocity[n].x);
                EXPECT_EQ(v.y, firstVelocity[n].y);
                EXPECT_EQ(v.z, firstVelocity[n].z);
                ++n;
            }
        }
        if (keepBytes > 0) {
            EXPECT_EQ(reads, readsBefore);
            EXPECT_EQ(col.rebuilds(), rebuildsBefore);
            EXPECT_EQ(col.reuses(), 5);
        } else {
            EXPECT_GT(reads, readsBefore);
            EXPECT_EQ(col.rebuilds(), rebuildsBefore + 5);
            EXPECT_EQ(col.reuses(), 0);
        }
    }
}

TEST(DeformingMesh, DifferentVertexCountsGiveZeroVelocityAndOneWarning) {
    auto frames = [](int f) { return test::icosphere({0, 0.1 * f, 0}, 1.0, f >= 3 ? 2 : 3); };
    DeformingMeshCollider col(frames(1), coarse(), frames);
    col.setName("ball");
    Counter progress;
    col.setFrame(2, &progress);
    EXPECT_TRUE(col.hasVelocities());
    col.setFrame(3, &progress);
    EXPECT_FALSE(col.hasVelocities());
    EXPECT_EQ(length(col.deformationVelocity({0, 1.3, 0})), 0.0);
    col.setFrame(5, &progress);  // frames 4 and 5 both at level 2: velocities again
    EXPECT_TRUE(col.hasVelocities());
    const auto w = progress.warnings();
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w.begin()->first.find("collider ball: frames 2 and 3 have different vertex counts"), std::string::npos)
        << w.begin()->first;
}

TEST(DeformingMesh, ErrorsNameTheColliderAndFrame) {
    DeformingMeshCollider col(sphereAt(1), coarse(), [](int f) -> TriMesh {
        if (f == 3) throw IoError("body.0003.obj: cannot open");
        return sphereAt(f);
    });
    col.setName("body");
    try {
        col.setFrame(3);
        ADD_FAILURE() << "no error";
    } catch (const IoError& e) {
        EXPECT_NE(std::string(e.what()).find("collider body: frame 3: body.0003.obj"), std::string::npos) << e.what();
    }
    EXPECT_THROW(DeformingMeshCollider(sphereAt(1), coarse(), MeshFrameFn{}), ValueError);
}

TEST(ColliderSet, SurfaceVelocityOfADeformingColliderComesFromItsVertices) {
    ColliderSet set;
    set.add(std::make_unique<DeformingMeshCollider>(sphereAt(1), coarse(), sphereAt));
    EXPECT_TRUE(set.anyDeforming());
    set.setFrame(2);
    set.setTransforms({RigidTransform::identity()});
    int which = -1;
    EXPECT_NEAR(set.signedDistance({0, 1.1, 0}, nullptr, &which), 0.0, 0.03);
    EXPECT_EQ(which, 0);
    const Vec3d v = set.surfaceVelocity(0, {0, 1.1, 0}, 0.01);  // any substep: units / s
    EXPECT_NEAR(v.y, 1.0, 1e-5);
}
