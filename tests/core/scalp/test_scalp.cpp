// SPDX-License-Identifier: GPL-3.0-or-later
// Scalp parameterisation (CGAL LSCM / ARAP), topology errors, patch extraction, root binding
// and root frames.
#include <gtest/gtest.h>

#include <random>

#include "core/base/error.h"
#include "core/scalp/scalp.h"
#include "tests/core/scalp/test_geometry.h"

using namespace hairsr;

namespace {

const Scalp& hemisphere(ParamMethod m) {
    static Scalp lscm = Scalp::build(testgeo::sphereCap(1.0, 12, 32, M_PI / 2), {ParamMethod::Lscm});
    static Scalp arap = Scalp::build(testgeo::sphereCap(1.0, 12, 32, M_PI / 2), {ParamMethod::Arap});
    return m == ParamMethod::Lscm ? lscm : arap;
}

RootBinding randomBinding(const Scalp& s, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> U(0, 1);
    RootBinding b;
    b.triangle = int32_t(rng() % s.mesh().triangleCount());
    double r1 = std::sqrt(U(rng)), r2 = U(rng);
    b.bary[0] = float(1 - r1); b.bary[1] = float(r1 * (1 - r2)); b.bary[2] = float(r1 * r2);
    return b;
}

}  // namespace

class ScalpMethods : public ::testing::TestWithParam<ParamMethod> {};

TEST_P(ScalpMethods, HemisphereIsBijectiveWithBoundedDistortion) {
    const Scalp& s = hemisphere(GetParam());
    const ParamQuality& q = s.quality();
    EXPECT_EQ(q.flippedTriangles, 0u);
    EXPECT_EQ(q.degenerateTriangles, 0u);
    EXPECT_LT(q.maxAngleDistortion, GetParam() == ParamMethod::Lscm ? 1.6 : 2.5);
    EXPECT_LT(q.meanAngleDistortion, 1.3);
    EXPECT_GT(q.minAreaRatio, 0.2);
    EXPECT_LT(q.maxAreaRatio, 4.0);
    for (const Vec2f& uv : s.uvs()) {
        EXPECT_GE(uv.x, 0.0f); EXPECT_LE(uv.x, 1.0f);
        EXPECT_GE(uv.y, 0.0f); EXPECT_LE(uv.y, 1.0f);
    }
    // Fills the square along its longer side, and the chart of a disk covers about pi/4.
    float minU = 1, maxU = 0, minV = 1, maxV = 0;
    for (const Vec2f& uv : s.uvs()) {
        minU = std::min(minU, uv.x); maxU = std::max(maxU, uv.x);
        minV = std::min(minV, uv.y); maxV = std::max(maxV, uv.y);
    }
    EXPECT_GT(std::max(maxU - minU, maxV - minV), 0.999f);
    EXPECT_NEAR(q.chartArea, M_PI / 4, 0.08);
    EXPECT_NEAR(s.area(), 2 * M_PI, 0.1);  // hemisphere of radius 1, polygonal
}

INSTANTIATE_TEST_SUITE_P(Both, ScalpMethods, ::testing::Values(ParamMethod::Lscm, ParamMethod::Arap));

TEST(Scalp, ArapHasLessAreaDistortionThanLscm) {
    const ParamQuality& l = hemisphere(ParamMethod::Lscm).quality();
    const ParamQuality& a = hemisphere(ParamMethod::Arap).quality();
    EXPECT_LT(a.maxAreaRatio / a.minAreaRatio, l.maxAreaRatio / l.minAreaRatio);
}

TEST(Scalp, BindingRoundTrips) {
    const Scalp& s = hemisphere(ParamMethod::Lscm);
    std::mt19937_64 rng(7);
    for (int i = 0; i < 300; ++i) {
        RootBinding b = randomBinding(s, rng);
        Vec3d p = s.positionOf(b);
        // Position -> binding -> position.
        RootBinding b2 = s.bind(Vec3f(p));
        ASSERT_TRUE(b2.bound());
        EXPECT_LT(distance(s.positionOf(b2), p), 1e-5);
        // Binding -> UV -> binding -> position.
        Vec2f uv = s.uvOf(b);
        RootBinding b3 = s.locate(uv);
        ASSERT_TRUE(b3.bound()) << "uv " << uv.x << ", " << uv.y;
        EXPECT_LT(distance(s.positionOf(b3), p), 1e-4);
        // A point off the (convex) surface along its face normal binds to its foot.
        const auto& tri = s.mesh().triangles[b.triangle];
        Vec3d v0(s.mesh().vertices[tri[0]]), v1(s.mesh().vertices[tri[1]]), v2(s.mesh().vertices[tri[2]]);
        Vec3d faceN = normalizedOr(cross(v1 - v0, v2 - v0), Vec3d());
        RootBinding b4 = s.bind(Vec3f(p + faceN * 0.05));
        EXPECT_LT(distance(s.positionOf(b4), p), 1e-5);
    }
}

TEST(Scalp, BindManyMatchesBindOne) {
    const Scalp& s = hemisphere(ParamMethod::Lscm);
    std::vector<Vec3f> pts;
    std::mt19937_64 rng(3);
    for (int i = 0; i < 200; ++i) pts.push_back(Vec3f(s.positionOf(randomBinding(s, rng)) * 1.1));
    auto many = s.bind(pts);
    for (size_t i = 0; i < pts.size(); ++i) {
        RootBinding one = s.bind(pts[i]);
        EXPECT_EQ(many[i].triangle, one.triangle);
    }
    pts.push_back(Vec3f(NAN, 0, 0));
    EXPECT_THROW(s.bind(pts), ValueError);
}

TEST(Scalp, FramesAreOrthonormalOutwardAndMoveWithTheHead) {
    const Scalp& s = hemisphere(ParamMethod::Lscm);
    std::mt19937_64 rng(11);
    RigidTransform head{Quatd::fromAxisAngle({0.3, 1, -0.2}, 1.1), {5, -2, 3}};
    for (int i = 0; i < 100; ++i) {
        RootBinding b = randomBinding(s, rng);
        Frame f = s.frameOf(b);
        EXPECT_NEAR(length(f.normal), 1, 1e-9);
        EXPECT_NEAR(length(f.tangent), 1, 1e-9);
        EXPECT_NEAR(dot(f.normal, f.tangent), 0, 1e-9);
        EXPECT_NEAR(dot(cross(f.tangent, f.bitangent), f.normal), 1, 1e-9);
        EXPECT_GT(dot(f.normal, normalizedOr(f.origin, Vec3d())), 0.95);  // outward on the sphere
        // Tangent follows dP/du: moving a little in +u moves along +tangent.
        Vec2f uv = s.uvOf(b);
        RootBinding bu = s.locate({uv.x + 0.01f, uv.y});
        if (bu.bound()) EXPECT_GT(dot(normalizedOr(s.positionOf(bu) - f.origin, Vec3d()), f.tangent), 0.9);
        Frame g = s.frameOf(b, head);
        EXPECT_LT(distance(g.origin, head.apply(f.origin)), 1e-9);
        EXPECT_LT(distance(g.normal, head.applyVector(f.normal)), 1e-9);
        EXPECT_LT(distance(g.tangent, head.applyVector(f.tangent)), 1e-9);
    }
}

TEST(Scalp, LocateOutsideTheChartIsUnbound) {
    const Scalp& s = hemisphere(ParamMethod::Lscm);
    EXPECT_FALSE(s.locate({0.001f, 0.001f}).bound());  // corner of the square, off the disk chart
    EXPECT_FALSE(s.locate({-0.5f, 0.5f}).bound());
    EXPECT_FALSE(s.locate({NAN, 0.5f}).bound());
    EXPECT_TRUE(s.locate({0.5f, 0.5f}).bound());
}

TEST(Scalp, NonDiskPatchesAreClearErrors) {
    auto expectError = [](const TriMesh& m, const char* words) {
        try {
            Scalp::build(m);
            ADD_FAILURE() << "expected ParameterizationError containing '" << words << "'";
        } catch (const ParameterizationError& e) {
            EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
        }
    };
    expectError(testgeo::sphereCap(1, 8, 16, M_PI), "closed");
    // Annulus: remove the pole fan.
    TriMesh annulus = testgeo::sphereCap(1, 8, 16, M_PI / 2);
    annulus.triangles.erase(annulus.triangles.begin(), annulus.triangles.begin() + 16);
    expectError(annulus, "hole");
    // Two pieces.
    TriMesh two = testgeo::sphereCap(1, 4, 8, M_PI / 3);
    TriMesh other = testgeo::sphereCap(1, 4, 8, M_PI / 3, {5, 0, 0});
    int32_t base = int32_t(two.vertices.size());
    two.vertices.insert(two.vertices.end(), other.vertices.begin(), other.vertices.end());
    for (auto t : other.triangles) two.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
    expectError(two, "pieces");
    // Inconsistent winding.
    TriMesh flipped = testgeo::sphereCap(1, 4, 8, M_PI / 3);
    std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
    expectError(flipped, "wound");
    // A fin: a third triangle on an edge.
    TriMesh fin = testgeo::sphereCap(1, 4, 8, M_PI / 3);
    fin.vertices.push_back({0, 0, 3});
    fin.triangles.push_back({fin.triangles[20][1], fin.triangles[20][0], int32_t(fin.vertices.size() - 1)});
    fin.triangles.push_back({fin.triangles[20][0], fin.triangles[20][1], int32_t(fin.vertices.size() - 1)});
    EXPECT_THROW(Scalp::build(fin), ParameterizationError);

    TriMesh empty;
    EXPECT_THROW(Scalp::build(empty), ValueError);
    TriMesh nan = testgeo::sphereCap(1, 4, 8, M_PI / 3);
    nan.vertices[3].y = NAN;
    EXPECT_THROW(Scalp::build(nan), ValueError);
    TriMesh bad = testgeo::sphereCap(1, 4, 8, M_PI / 3);
    bad.triangles[0][1] = 9999;
    EXPECT_THROW(Scalp::build(bad), ValueError);
    EXPECT_THROW(Scalp::build(testgeo::sphereCap(1, 4, 8, M_PI / 3), {ParamMethod::Lscm, -1}), ValueError);
}

TEST(Scalp, SeamSplitVerticesAreWelded) {
    // Duplicate the vertices of half the triangles, as an OBJ exporter does along UV seams.
    TriMesh m = testgeo::sphereCap(1, 6, 16, M_PI / 2);
    for (size_t t = 0; t < m.triangles.size(); t += 2)
        for (int32_t& v : m.triangles[t]) {
            m.vertices.push_back(m.vertices[v]);
            v = int32_t(m.vertices.size() - 1);
        }
    Scalp s = Scalp::build(m);
    EXPECT_GT(s.quality().weldedVertices, 0u);
    EXPECT_EQ(s.quality().flippedTriangles, 0u);
    EXPECT_EQ(s.mesh().vertexCount(), 1u + 6 * 16);
}

TEST(Scalp, ExtractPatchFindsTheScalpOfAHead) {
    TriMesh head = testgeo::sphereCap(1.0, 24, 48, M_PI);  // a closed head
    head.name = "head";
    // Sparse roots on the upper cap leave gaps between them; the patch fills them.
    StrandSet groom = testgeo::radialGroom(60, 2, 0.1, 1.0, M_PI / 3, 5);
    std::vector<Vec3f> roots;
    for (size_t s = 0; s < groom.strandCount(); ++s) roots.push_back(groom.positions[groom.first(s)]);
    TriMesh patch = Scalp::extractPatch(head, roots, 0.12);
    ASSERT_FALSE(patch.triangles.empty());
    EXPECT_LT(patch.triangles.size(), head.triangles.size());
    Scalp s = Scalp::build(patch);  // a disk: no throw
    EXPECT_EQ(s.quality().flippedTriangles, 0u);
    for (const Vec3f& r : roots) {
        RootBinding b = s.bind(r);
        EXPECT_LT(distance(s.positionOf(b), Vec3d(r)), 0.02);
    }
    EXPECT_THROW(Scalp::extractPatch(head, {Vec3f(10, 10, 10)}, 0.1), ParameterizationError);
    EXPECT_THROW(Scalp::extractPatch(head, roots, 0.0), ValueError);
    EXPECT_THROW(Scalp::extractPatch(head, {}, 0.1), ValueError);
}

TEST(Scalp, ClosestPointOnTriangleRegions) {
    Vec3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    double w[3];
    EXPECT_LT(distance(closestPointOnTriangle({0.2, 0.2, 1}, a, b, c, w), Vec3d(0.2, 0.2, 0)), 1e-12);
    EXPECT_NEAR(w[0] + w[1] + w[2], 1, 1e-12);
    EXPECT_LT(distance(closestPointOnTriangle({-1, -1, 0}, a, b, c, w), a), 1e-12);
    EXPECT_LT(distance(closestPointOnTriangle({2, -1, 0}, a, b, c, w), b), 1e-12);
    EXPECT_LT(distance(closestPointOnTriangle({1, 1, 0}, a, b, c, w), Vec3d(0.5, 0.5, 0)), 1e-12);
    EXPECT_LT(distance(closestPointOnTriangle({0.5, -1, 0}, a, b, c, w), Vec3d(0.5, 0, 0)), 1e-12);
    // Degenerate triangle.
    closestPointOnTriangle({1, 1, 1}, a, a, a, w);
    EXPECT_NEAR(w[0] + w[1] + w[2], 1, 1e-12);
}
