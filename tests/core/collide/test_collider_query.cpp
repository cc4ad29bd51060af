// SPDX-License-Identifier: GPL-3.0-or-later
// ColliderQuery: the inlined query answers as ColliderSet does, bit for bit; its bounds and
// block minima are lower bounds that are exact below the margin.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/base/error.h"
#include "core/collide/analytic.h"
#include "core/collide/collider_query.h"
#include "core/collide/deforming_mesh.h"
#include "core/collide/mesh_level_set.h"
#include "tests/core/collide/mesh_shapes.h"

using namespace hairsr;

namespace {

bool sameBits(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }
bool sameBits(const Vec3d& a, const Vec3d& b) { return sameBits(a.x, b.x) && sameBits(a.y, b.y) && sameBits(a.z, b.z); }

/// A head-like set: a mesh level set (rotated and moved), a capsule neck, a box mesh and a
/// sphere (a shoulder).
ColliderSet headSet() {
    ColliderSet set;
    set.add(makeMeshCollider(test::icosphere({0, 0, 0}, 1.0, 3), 0.05));
    set.add(std::make_unique<CapsuleCollider>(Vec3d(0, -1.8, 0), Vec3d(0, -0.8, 0), 0.4));
    set.add(makeMeshCollider(test::boxMesh({1.2, -0.5, -0.5}, {1.8, 0.5, 0.5}), 0.04));
    set.add(std::make_unique<SphereCollider>(Vec3d(-1.2, -1.4, 0.2), 0.5));
    RigidTransform t;
    t.rotation = Quatd::fromAxisAngle(Vec3d(0.6, 0.8, 0.0), 0.6);
    t.translation = Vec3d(0.2, -0.1, 0.05);
    set.setTransforms({t, t, t, t});
    return set;
}

std::vector<Vec3d> randomPoints(size_t n, double extent, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-extent, extent);
    std::vector<Vec3d> p(n);
    for (auto& x : p) x = Vec3d(u(rng), u(rng), u(rng));
    return p;
}

/// Points within `band` of the set's surface (where hair meets the head).
std::vector<Vec3d> nearSurface(const ColliderSet& set, size_t n, double band, uint64_t seed) {
    std::vector<Vec3d> out;
    for (const Vec3d& p : randomPoints(40 * n, 2.6, seed)) {
        if (std::fabs(set.signedDistance(p)) < band) out.push_back(p);
        if (out.size() == n) break;
    }
    return out;
}

}  // namespace

TEST(ColliderQuery, AnswersAsTheSetBitForBit) {
    const ColliderSet set = headSet();
    const ColliderQuery q(set);
    EXPECT_FALSE(q.empty());
    EXPECT_EQ(q.inlined(), 4u);  // the two mesh level sets, the capsule and the sphere
    std::vector<Vec3d> pts = randomPoints(20000, 4.0, 1);
    const std::vector<Vec3d> near = nearSurface(set, 20000, 0.1, 2);
    ASSERT_GT(near.size(), 5000u);
    pts.insert(pts.end(), near.begin(), near.end());
    // On the capsule's axis and at the sphere's centre the normal is a fallback direction.
    const RigidTransform& t = set[1].transform();
    for (double y : {-1.8, -1.5, -0.8}) pts.push_back(t.apply(Vec3d(0, y, 0)));
    pts.push_back(set[3].transform().apply(Vec3d(-1.2, -1.4, 0.2)));
    for (const Vec3d& p : pts) {
        Vec3d na, nb;
        const double a = set.signedDistance(p, &na);
        const double b = q(p, &nb);
        ASSERT_TRUE(sameBits(a, b)) << p.x << " " << p.y << " " << p.z << ": " << a << " vs " << b;
        ASSERT_TRUE(sameBits(na, nb));
        ASSERT_TRUE(sameBits(set.signedDistance(p), q(p, nullptr)));
    }
    EXPECT_TRUE(ColliderQuery().empty());
}

TEST(ColliderQuery, LowerBoundsHoldAndAnswerMostPointsAwayFromTheSurface) {
    const ColliderSet set = headSet();
    ColliderQuery q(set);
    std::vector<Vec3d> pts = randomPoints(30000, 3.0, 3);
    const std::vector<Vec3d> near = nearSurface(set, 20000, 0.2, 4);
    pts.insert(pts.end(), near.begin(), near.end());
    size_t farFromSurface = 0, provedFar = 0;
    const double margin = 0.02;
    for (const Vec3d& p : pts) {
        const double d = q(p, nullptr);
        const double lb = q.lowerBound(p);
        ASSERT_LE(lb, d) << p.x << " " << p.y << " " << p.z;
        if (d > 0.3) {
            ++farFromSurface;
            provedFar += lb > margin;
        }
    }
    ASSERT_GT(farFromSurface, 1000u);
    // The block minima are coarse (4 voxels and an apron) but must settle most far points.
    EXPECT_GT(double(provedFar), 0.9 * double(farFromSurface));
}

TEST(ColliderQuery, BoundingBoxesAreExactBelowTheirMargin) {
    ColliderSet set = headSet();
    std::vector<Box3d> boxes;
    for (size_t c = 0; c < set.size(); ++c) boxes.push_back(worldBounds(set[c]));
    ColliderQuery q(set);
    const double grow = 0.05;
    q.setBounds(boxes, grow);
    std::vector<Vec3d> pts = randomPoints(30000, 4.0, 5);
    const std::vector<Vec3d> near = nearSurface(set, 20000, 0.1, 6);
    pts.insert(pts.end(), near.begin(), near.end());
    size_t below = 0;
    for (const Vec3d& p : pts) {
        Vec3d ne, nb;
        const double exact = set.signedDistance(p, &ne);
        const double boxed = q(p, &nb);
        // (Above the margin either may be a lower bound of the true distance, and they differ.)
        ASSERT_LE(q.lowerBound(p), boxed);
        if (boxed < grow) {
            ++below;
            ASSERT_TRUE(sameBits(exact, boxed));
            ASSERT_TRUE(sameBits(ne, nb));
        }
    }
    EXPECT_GT(below, 5000u);
    EXPECT_THROW(q.setBounds({}, grow), ValueError);
    EXPECT_THROW(q.setBounds(boxes, -1.0), ValueError);
    // An unbounded collider (an empty box) turns the boxes off: the set's exact answers.
    boxes[1] = Box3d();
    q.setBounds(boxes, grow);
    for (const Vec3d& p : randomPoints(2000, 4.0, 7)) ASSERT_TRUE(sameBits(set.signedDistance(p), q(p, nullptr)));
}

TEST(ColliderQuery, DeformingMeshAnswersAsItsCurrentFrame) {
    DeformingMeshOptions o;
    o.levelSet.voxelSize = 0.08;
    o.fps = 10;
    o.firstFrame = 1;
    auto frames = [](int f) { return test::icosphere({0, 0.1 * f, 0}, 1.0 + 0.05 * f, 3); };
    ColliderSet set;
    set.add(std::make_unique<DeformingMeshCollider>(frames(1), o, frames));
    RigidTransform t;
    t.translation = Vec3d(0.1, 0.2, -0.3);
    set.setTransforms({t});
    for (int f : {1, 4}) {
        set.setFrame(f);
        const ColliderQuery q(set);
        EXPECT_EQ(q.inlined(), 1u);
        for (const Vec3d& p : randomPoints(5000, 2.5, uint64_t(10 + f))) {
            Vec3d na, nb;
            ASSERT_TRUE(sameBits(set.signedDistance(p, &na), q(p, &nb)));
            ASSERT_TRUE(sameBits(na, nb));
            ASSERT_LE(q.lowerBound(p), q(p, nullptr));
        }
    }
}

TEST(ColliderQuery, BatchesAnswerAsOnePointAtATimeBitForBit) {
    // batch() and lowerBounds() (AVX2 where the processor has it) against operator() and
    // lowerBound(), with and without boxes, on points everywhere, near the surfaces, in
    // batches of every size up to kBatch.
    ColliderSet set = headSet();
    std::vector<Box3d> boxes;
    for (size_t c = 0; c < set.size(); ++c) boxes.push_back(worldBounds(set[c]));
    std::vector<Vec3d> pts = randomPoints(12000, 4.0, 21);
    const std::vector<Vec3d> near = nearSurface(set, 12000, 0.1, 22);
    pts.insert(pts.end(), near.begin(), near.end());
    const RigidTransform& t = set[1].transform();
    for (double y : {-1.8, -1.2, -0.8}) pts.push_back(t.apply(Vec3d(0, y, 0)));  // the capsule's axis
    pts.push_back(set[3].transform().apply(Vec3d(-1.2, -1.4, 0.2)));            // the sphere's centre
    pts.push_back(Vec3d(0, 0, 0));
    for (bool boxed : {false, true}) {
        ColliderQuery q(set);
        if (boxed) q.setBounds(boxes, 0.05);
        size_t k = 0, size = 1;
        while (k < pts.size()) {
            const size_t n = std::min(size, pts.size() - k);
            double d[ColliderQuery::kBatch], dn[ColliderQuery::kBatch], lb[ColliderQuery::kBatch];
            Vec3d nrm[ColliderQuery::kBatch];
            int which[ColliderQuery::kBatch];
            q.batch(&pts[k], n, d, nullptr);
            q.batch(&pts[k], n, dn, nrm, which);
            q.lowerBounds(&pts[k], n, lb);
            for (size_t j = 0; j < n; ++j) {
                const Vec3d& p = pts[k + j];
                Vec3d ne;
                int we = -2;
                const double e = q(p, &ne, &we);
                ASSERT_EQ(which[j], we);
                ASSERT_TRUE(sameBits(d[j], q(p, nullptr))) << p.x << " " << p.y << " " << p.z;
                ASSERT_TRUE(sameBits(dn[j], e)) << p.x << " " << p.y << " " << p.z;
                ASSERT_TRUE(sameBits(nrm[j], ne)) << p.x << " " << p.y << " " << p.z;
                ASSERT_TRUE(sameBits(lb[j], q.lowerBound(p))) << p.x << " " << p.y << " " << p.z;
            }
            k += n;
            size = size % ColliderQuery::kBatch + 1;
        }
    }
    RecordProperty("vectorized", ColliderQuery::vectorized() ? "avx2" : "scalar");
}
