// SPDX-License-Identifier: GPL-3.0-or-later
// Guides: Delaunay interpolation in UV, LR grid filling, guide selection from a dense groom.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "core/base/error.h"
#include "core/gi/geometry_image.h"
#include "core/gi/guide_field.h"
#include "core/gi/guide_select.h"

using namespace hairsr;

namespace {
std::vector<Vec2f> randomUVs(size_t n, uint64_t seed, float lo = 0.1f, float hi = 0.9f) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> U(lo, hi);
    std::vector<Vec2f> uv(n);
    for (auto& p : uv) p = {U(rng), U(rng)};
    return uv;
}
float linear(const Vec2f& p) { return 3 * p.x - 2 * p.y + 0.25f; }
}  // namespace

TEST(GuideTriangulation, ExactAtGuidesAndLinearInside) {
    std::vector<Vec2f> uv = randomUVs(60, 1);
    GuideTriangulation tri(uv);
    EXPECT_GT(tri.triangles().size(), 60u);
    for (size_t g = 0; g < uv.size(); ++g) {
        Stencil s = tri.stencil(uv[g]);
        float w = 0;
        for (int k = 0; k < s.count; ++k) if (s.index[k] == int32_t(g)) w += s.weight[k];
        ASSERT_NEAR(w, 1.0f, 1e-5f) << "guide " << g;
    }
    // Barycentric interpolation reproduces linear functions, inside and (on the hull) outside.
    std::vector<Vec2f> q = randomUVs(500, 2, 0.0f, 1.0f);
    size_t inside = 0;
    for (const Vec2f& p : q) {
        Stencil s = tri.stencil(p);
        ASSERT_GE(s.count, 1);
        float sum = 0, f = 0;
        for (int k = 0; k < s.count; ++k) { sum += s.weight[k]; f += s.weight[k] * linear(uv[s.index[k]]); }
        ASSERT_NEAR(sum, 1.0f, 1e-5f);
        if (s.count == 3) { ++inside; ASSERT_NEAR(f, linear(p), 1e-4f); }
        else ASSERT_LE(s.count, 2);
    }
    EXPECT_GT(inside, 100u);
}

TEST(GuideTriangulation, DegenerateLayoutsFallBackToNearest) {
    GuideTriangulation one({{0.5f, 0.5f}});
    EXPECT_EQ(one.stencil({0.1f, 0.9f}).count, 1);
    GuideTriangulation line({{0.1f, 0.1f}, {0.5f, 0.5f}, {0.9f, 0.9f}});
    Stencil s = line.stencil({0.45f, 0.5f});
    ASSERT_EQ(s.count, 1);
    EXPECT_EQ(s.index[0], 1);
    // Duplicate UVs are kept once; interpolation still works.
    GuideTriangulation dup({{0.1f, 0.1f}, {0.9f, 0.1f}, {0.5f, 0.9f}, {0.1f, 0.1f}});
    EXPECT_EQ(dup.triangles().size(), 1u);
    EXPECT_THROW(GuideTriangulation(std::vector<Vec2f>{}), ValueError);
    EXPECT_THROW(GuideTriangulation({{NAN, 0.f}}), ValueError);
}

TEST(GuideTriangulation, FillsTheLowResGridFromGuides) {
    std::vector<Vec2f> uv = randomUVs(80, 3, 0.0f, 1.0f);
    uv.push_back({0, 0}); uv.push_back({1, 0}); uv.push_back({0, 1}); uv.push_back({1, 1});  // hull = square
    GuideTriangulation tri(uv);
    GridSpec g{16, 16};
    std::vector<uint8_t> mask(g.texels(), 1);
    mask[5] = 0;
    auto stencils = guideStencilsForGrid(tri, g, mask);
    std::vector<float> data;
    for (const Vec2f& p : uv) { data.push_back(linear(p)); data.push_back(p.x); data.push_back(p.y); }
    GeometryImage img = fillImage(g, mask, GiMode::Deformation, 1, stencils, data, uv.size());
    for (size_t t = 0; t < g.texels(); ++t) {
        if (!mask[t]) { EXPECT_EQ(img.at(0, t), 0.0f); continue; }
        ASSERT_NEAR(img.at(0, t), linear(g.texelUV(t)), 1e-4f);
        ASSERT_NEAR(img.at(1, t), g.texelUV(t).x, 1e-5f);
    }
}

TEST(GuideSelection, FarthestPointIsDeterministicDistinctAndSpread) {
    std::vector<Vec2f> uv = randomUVs(2000, 4, 0.0f, 1.0f);
    auto a = selectGuidesFarthestPoint(uv, 100, 9);
    auto b = selectGuidesFarthestPoint(uv, 100, 9);
    EXPECT_EQ(a, b);
    EXPECT_EQ(std::set<uint32_t>(a.begin(), a.end()).size(), 100u);
    // Spread: every strand is within a small UV distance of a guide (covering radius of 100
    // well-spread points in the unit square is about 0.07).
    double worst = 0;
    for (const Vec2f& p : uv) {
        double best = 1e9;
        for (uint32_t g : a) best = std::min(best, std::hypot(double(p.x - uv[g].x), double(p.y - uv[g].y)));
        worst = std::max(worst, best);
    }
    EXPECT_LT(worst, 0.12);
    EXPECT_EQ(selectGuidesFarthestPoint(uv, 5000, 1).size(), uv.size());
}

TEST(GuideSelection, NearGridAndRatios) {
    std::vector<Vec2f> uv = randomUVs(5000, 5, 0.0f, 1.0f);
    auto grid = selectGuidesNearGrid(uv, GridSpec{10, 10});
    EXPECT_EQ(grid.size(), 100u);  // 5000 random points occupy every cell
    EXPECT_TRUE(std::is_sorted(grid.begin(), grid.end()));
    for (uint32_t g : grid) {  // each guide is the closest in its cell to the centre
        int x = int(uv[g].x * 10), y = int(uv[g].y * 10);
        Vec2f c{(x + 0.5f) / 10, (y + 0.5f) / 10};
        float dg = std::hypot(uv[g].x - c.x, uv[g].y - c.y);
        for (const Vec2f& p : uv)
            if (int(p.x * 10) == x && int(p.y * 10) == y) ASSERT_GE(std::hypot(p.x - c.x, p.y - c.y), dg);
    }
    for (double ratio : {0.05, 0.1, 0.2}) {
        auto s = selectGuides(uv, ratio, GuideSelection::NearestToGrid);
        EXPECT_NEAR(double(s.size()), ratio * 5000, ratio * 5000 * 0.15) << ratio;
        auto f = selectGuides(uv, ratio, GuideSelection::FarthestPoint, 3);
        EXPECT_EQ(f.size(), size_t(ratio * 5000 + 0.5));
    }
    EXPECT_THROW(guideCountForRatio(100, 0.0), ValueError);
    EXPECT_THROW(guideCountForRatio(100, 1.5), ValueError);
    EXPECT_THROW(selectGuidesNearGrid({}, GridSpec{4, 4}), ValueError);
}

TEST(GuideSelection, ExtractGuidesMarksTheDenseGroom) {
    StrandSet dense;
    for (int s = 0; s < 10; ++s) {
        Vec3f pts[3] = {{float(s), 0, 0}, {float(s), 0, 1}, {float(s), 0, 2}};
        dense.addStrand(pts, 3);
        dense.rootUVs.push_back({s / 10.0f, 0.5f});
    }
    StrandSet guides = extractGuides(dense, {7, 2});
    ASSERT_EQ(guides.strandCount(), 2u);
    EXPECT_EQ(guides.positions[0].x, 7.0f);
    EXPECT_EQ(guides.rootUVs[1].x, 0.2f);
    EXPECT_EQ(dense.isGuide[7], 1);
    EXPECT_EQ(dense.guideIds[7], 0);
    EXPECT_EQ(dense.guideIds[2], 1);
    EXPECT_EQ(dense.guideIds[3], -1);
    EXPECT_NO_THROW(guides.validate("guides"));
    EXPECT_THROW(extractGuides(dense, {3, 3}), ValueError);
    EXPECT_THROW(extractGuides(dense, {10}), ValueError);
}
