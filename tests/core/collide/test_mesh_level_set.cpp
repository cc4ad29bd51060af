// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh level-set colliders: sign and distance near the surface and deep inside, transforms,
// large offsets from the origin, and the errors a careless user meets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "core/base/error.h"
#include "core/collide/mesh_level_set.h"
#include "tests/core/collide/mesh_shapes.h"

using namespace hairsr;

namespace {
// Exact signed distance of the box [-h, h]^3.
double boxSdf(const Vec3d& p, double h) {
    Vec3d q(std::fabs(p.x) - h, std::fabs(p.y) - h, std::fabs(p.z) - h);
    Vec3d o(std::max(q.x, 0.0), std::max(q.y, 0.0), std::max(q.z, 0.0));
    return length(o) + std::min(std::max({q.x, q.y, q.z}), 0.0);
}
}  // namespace

TEST(MeshLevelSet, BoxDistanceInsideAndNearTheSurface) {
    const double voxel = 0.05;
    auto c = makeMeshCollider(test::boxMesh({-1, -1, -1}, {1, 1, 1}), voxel);
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.12, 1.12);
    int checked = 0;
    for (int k = 0; k < 3000; ++k) {
        Vec3d p(u(rng), u(rng), u(rng));
        const double want = boxSdf(p, 1);
        if (want > 2.5 * voxel) continue;  // beyond the exterior band
        Vec3d n;
        const double d = c->signedDistance(p, &n);
        // Trilinear interpolation of a kinked field: within about a voxel near edges.
        ASSERT_NEAR(d, want, 1.0 * voxel) << p.x << " " << p.y << " " << p.z;
        if (want < -0.05 || want > 0.0) EXPECT_EQ(d < 0, want < 0);
        ASSERT_NEAR(length(n), 1.0, 1e-9);
        ++checked;
    }
    EXPECT_GT(checked, 2000);
    // Deep inside, far from any band: the centre is one unit from every face.
    EXPECT_NEAR(c->signedDistance({0, 0, 0}), -1.0, 0.5 * voxel);
    EXPECT_NEAR(c->signedDistance({0.5, 0.2, -0.3}), -0.5, 0.5 * voxel);
    // The gradient deep inside points to the nearest face.
    Vec3d n;
    c->signedDistance({0.7, 0.1, 0.0}, &n);
    EXPECT_GT(n.x, 0.9);
}

TEST(MeshLevelSet, SphereIsNegativeEverywhereInsideAndNormalsPointOut) {
    const double voxel = 0.04;
    auto c = makeMeshCollider(test::icosphere({0, 0, 0}, 1.0, 3), voxel);
    for (double r : {0.0, 0.2, 0.5, 0.8, 0.95, 1.05, 1.1}) {
        for (int k = 0; k < 20; ++k) {
            Vec3d dir = normalizedOr(Vec3d(std::sin(k * 1.3), std::cos(k * 0.7), std::sin(k * 2.1)),
                                     Vec3d(1, 0, 0));
            Vec3d n;
            const double d = c->signedDistance(dir * r, &n);
            EXPECT_NEAR(d, r - 1.0, voxel + 0.02) << "r=" << r;
            if (r > 0.3) EXPECT_GT(dot(n, dir), 0.9) << "r=" << r;
        }
    }
    // Far outside: positive, and never more than the true distance.
    for (double r : {1.5, 3.0, 100.0}) {
        const double d = c->signedDistance({r, 0.1, 0}, nullptr);
        EXPECT_GT(d, 0);
        EXPECT_LE(d, r - 0.99);
    }
}

TEST(MeshLevelSet, RigidTransformAndFarFromOrigin) {
    // A box 10^4 units away, then turned and moved by its transform.
    auto c = makeMeshCollider(test::boxMesh({1e4 - 1, -1, -1}, {1e4 + 1, 1, 1}), 0.05);
    EXPECT_NEAR(c->signedDistance({1e4, 0, 0}), -1.0, 0.03);
    EXPECT_NEAR(c->signedDistance({1e4 + 1.05, 0, 0}), 0.05, 0.03);
    RigidTransform t{Quatd::fromAxisAngle({0, 0, 1}, M_PI / 4), {-1e4, 5, 0}};
    c->setTransform(t);
    const Vec3d centre = t.apply({1e4, 0, 0});
    EXPECT_NEAR(c->signedDistance(centre), -1.0, 0.03);
    // Along the rotated x axis, 1.05 from the centre: just outside the face.
    const Vec3d ax = t.applyVector({1, 0, 0});
    Vec3d n;
    EXPECT_NEAR(c->signedDistance(centre + ax * 1.05, &n), 0.05, 0.03);
    EXPECT_GT(dot(n, ax), 0.95);
}

TEST(MeshLevelSet, BadInputIsAValueError) {
    TriMesh box = test::boxMesh({-1, -1, -1}, {1, 1, 1});
    EXPECT_THROW(makeMeshCollider(box, 0.0), ValueError);
    EXPECT_THROW(makeMeshCollider(box, -0.1), ValueError);
    EXPECT_THROW(makeMeshCollider(box, NAN), ValueError);
    EXPECT_THROW(makeMeshCollider(box, 1e-5), ValueError);  // far too many voxels
    EXPECT_THROW(makeMeshCollider(TriMesh{}, 0.1), ValueError);
    TriMesh broken = box;
    broken.triangles[3][1] = 99;
    EXPECT_THROW(makeMeshCollider(broken, 0.1), ValueError);
    TriMesh nan = box;
    nan.vertices[2].y = NAN;
    EXPECT_THROW(makeMeshCollider(nan, 0.1), ValueError);
    // An open patch (a single quad) encloses nothing.
    TriMesh patch;
    patch.name = "scalp";
    patch.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    patch.triangles = {{0, 1, 2}, {0, 2, 3}};
    try {
        makeMeshCollider(patch, 0.05);
        FAIL() << "an open patch must not make a collider";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("scalp"), std::string::npos) << e.what();
    }
}

namespace {
// The icosphere with every triangle whose centroid lies in one of the given caps
// (direction, cos of half-angle) removed: a ball with round holes, like a bust's eye holes
// and open bottom.
TriMesh holedSphere(const std::vector<std::pair<Vec3d, double>>& holes) {
    TriMesh s = test::icosphere({0, 0, 0}, 1.0, 3);
    TriMesh out = s;
    out.name = "bust";
    out.triangles.clear();
    for (const auto& t : s.triangles) {
        const Vec3d c = (Vec3d(s.vertices[size_t(t[0])]) + Vec3d(s.vertices[size_t(t[1])]) +
                         Vec3d(s.vertices[size_t(t[2])])) / 3.0;
        bool cut = false;
        for (const auto& [dir, cosAngle] : holes)
            if (dot(normalizedOr(c, Vec3d(1, 0, 0)), dir) > cosAngle) cut = true;
        if (!cut) out.triangles.push_back(t);
    }
    return out;
}
}  // namespace

TEST(MeshLevelSet, OpenMeshWithHolesStillHasAnInterior) {
    // Two small "eye holes" and a wide open bottom (60 degrees half-angle).
    const Vec3d eyeL = normalizedOr(Vec3d(-0.35, 0.2, 1), Vec3d(0, 0, 1));
    const Vec3d eyeR = normalizedOr(Vec3d(0.35, 0.2, 1), Vec3d(0, 0, 1));
    TriMesh bust = holedSphere({{eyeL, std::cos(0.25)}, {eyeR, std::cos(0.25)},
                                {Vec3d(0, -1, 0), std::cos(1.05)}});
    int loops = 0;
    const TriMesh closed = capOpenBorders(bust, &loops);
    EXPECT_EQ(loops, 3);
    EXPECT_EQ(closed.vertices.size(), bust.vertices.size() + 3);
    EXPECT_GT(closed.triangles.size(), bust.triangles.size());
    // Closed now: every edge used by exactly two triangles, in opposite directions.
    std::map<std::pair<int, int>, int> directed;
    for (const auto& t : closed.triangles)
        for (int e = 0; e < 3; ++e) ++directed[{t[size_t(e)], t[size_t((e + 1) % 3)]}];
    for (const auto& [e, n] : directed) {
        EXPECT_EQ(n, 1) << e.first << "-" << e.second;
        EXPECT_EQ(directed.count({e.second, e.first}), 1u) << e.first << "-" << e.second;
    }

    const double voxel = 0.04;
    auto c = makeMeshCollider(bust, voxel);
    EXPECT_EQ(c->name(), "bust");
    // The interior is inside, deep down and just under the intact surface.
    EXPECT_NEAR(c->signedDistance({0, 0, 0}), -0.5, 0.1);  // the bottom cap is at y = -0.5
    EXPECT_NEAR(c->signedDistance({0, 0.5, 0}), -0.5, 0.05);
    for (double r : {0.2, 0.5, 0.8}) {
        Vec3d n;
        EXPECT_LT(c->signedDistance({0, r, 0}, &n), 0) << "r=" << r;
        EXPECT_LT(c->signedDistance({r, 0.1, 0}), 0) << "r=" << r;
        EXPECT_LT(c->signedDistance({0, 0.1, -r}), 0) << "r=" << r;
    }
    Vec3d n;
    EXPECT_NEAR(c->signedDistance({0, 0.9, 0}, &n), -0.1, voxel + 0.02);
    EXPECT_GT(n.y, 0.9);  // the top of the head pushes out, up
    // Behind an eye hole, inside the head: inside; in front of it: outside.
    EXPECT_LT(c->signedDistance(eyeL * 0.8), 0);
    EXPECT_GT(c->signedDistance(eyeL * 1.1), 0);
    // Below the open bottom: outside.
    EXPECT_GT(c->signedDistance({0, -0.8, 0}), 0);
    EXPECT_GT(c->signedDistance({0, 1.2, 0}), 0);
}

TEST(MeshLevelSet, ClosedMeshIsNotCapped) {
    int loops = -1;
    const TriMesh s = test::icosphere({0, 0, 0}, 1.0, 2);
    const TriMesh c = capOpenBorders(s, &loops);
    EXPECT_EQ(loops, 0);
    EXPECT_EQ(c.vertices.size(), s.vertices.size());
    EXPECT_EQ(c.triangles, s.triangles);
}

TEST(MeshLevelSet, CancelThrows) {
    Progress p;
    p.requestCancel();
    EXPECT_THROW(makeMeshCollider(test::icosphere({0, 0, 0}, 1, 2), 0.02, &p), Cancelled);
}

namespace {
// Exact signed distance of the axis-aligned box centred at c with half-extents h.
double boxSdf3(const Vec3d& p, const Vec3d& c, const Vec3d& h) {
    Vec3d q(std::fabs(p.x - c.x) - h.x, std::fabs(p.y - c.y) - h.y, std::fabs(p.z - c.z) - h.z);
    Vec3d o(std::max(q.x, 0.0), std::max(q.y, 0.0), std::max(q.z, 0.0));
    return length(o) + std::min(std::max({q.x, q.y, q.z}), 0.0);
}
}  // namespace

TEST(MeshLevelSet, LongFlatBoxKeepsItsAxesAndEdges) {
    // A box of unequal sides off the origin: a level set whose axes were mixed up (in the tree
    // or in a dense copy of it) would answer for a turned box. Points are taken over the whole
    // queried region, out to where answers become lower bounds, so the edges of the region
    // where values are read are crossed too.
    const Vec3d c(0.3, -0.2, 0.1), h(0.8, 0.4, 0.2);
    const double voxel = 0.04;
    auto col = makeMeshCollider(test::boxMesh(c - h, c + h), voxel);
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    int near = 0, far = 0;
    for (int k = 0; k < 20000; ++k) {
        const Vec3d p = c + Vec3d(u(rng) * (h.x + 0.4), u(rng) * (h.y + 0.4), u(rng) * (h.z + 0.4));
        const double want = boxSdf3(p, c, h);
        Vec3d n;
        const double d = col->signedDistance(p, &n);
        ASSERT_TRUE(std::isfinite(d));
        ASSERT_NEAR(length(n), 1.0, 1e-9);
        if (want < 3.0 * voxel) {  // inside or within the exterior band (3 voxels)
            ASSERT_NEAR(d, want, voxel) << p.x << " " << p.y << " " << p.z;
            if (want < -0.1) {
                // Deep inside: the gradient points to the nearest face.
                const Vec3d q = p - c;
                const Vec3d gap(h.x - std::fabs(q.x), h.y - std::fabs(q.y), h.z - std::fabs(q.z));
                Vec3d face;
                if (gap.x < gap.y && gap.x < gap.z) face = Vec3d(q.x > 0 ? 1 : -1, 0, 0);
                else if (gap.y < gap.z) face = Vec3d(0, q.y > 0 ? 1 : -1, 0);
                else face = Vec3d(0, 0, q.z > 0 ? 1 : -1);
                const double second = std::min({gap.x + gap.y + gap.z - std::max({gap.x, gap.y, gap.z}) -
                                                std::min({gap.x, gap.y, gap.z})});
                if (second - std::min({gap.x, gap.y, gap.z}) > 2 * voxel) EXPECT_GT(dot(n, face), 0.9);
            }
            ++near;
        } else {
            // Beyond the band: positive and a lower bound of the distance.
            ASSERT_GT(d, 0);
            ASSERT_LE(d, want + 1e-6);
            ++far;
        }
    }
    EXPECT_GT(near, 5000);
    EXPECT_GT(far, 1000);
}
