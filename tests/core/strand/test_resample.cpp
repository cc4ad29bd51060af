// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/base/error.h"
#include "core/strand/resample.h"

using namespace hairsr;

TEST(Resample, KeepsArcLengthRootAndTipOnAStraightLine) {
    StrandSet s;
    Vec3f a[4] = {{0, 0, 0}, {0, 0.1f, 0}, {0, 0.7f, 0}, {0, 1, 0}};
    s.addStrand(a, 4);
    StrandSet r = resampleByArcLength(s, 11);
    ASSERT_EQ(r.pointsOf(0), 11u);
    for (uint32_t j = 0; j < 11; ++j) EXPECT_NEAR(r.positions[j].y, j * 0.1, 1e-6);
    EXPECT_EQ(r.sourcePointCounts.at(0), 4u);
    ASSERT_EQ(r.restLengths.size(), 11u);
    EXPECT_NEAR(r.restLengths[5], 0.1, 1e-6);
}

TEST(Resample, EqualSpacingAndLengthOnACurve) {
    // A helix sampled densely: resampled spacing is even and total length is kept
    // (chord shortening bounded by the sampling).
    StrandSet s;
    std::vector<Vec3f> pts;
    for (int i = 0; i <= 400; ++i) {
        double t = i / 400.0 * 4 * M_PI;
        pts.push_back(Vec3f(float(std::cos(t)), float(t * 0.2), float(std::sin(t))));
    }
    s.addStrand(pts.data(), uint32_t(pts.size()));
    const double len = s.strandLength(0);
    StrandSet r = resampleByArcLength(s, 64);
    EXPECT_NEAR(r.strandLength(0), len, len * 2e-3);
    EXPECT_EQ(r.positions.front(), pts.front());
    EXPECT_EQ(r.positions.back(), pts.back());
    double seg0 = distance(Vec3d(r.positions[1]), Vec3d(r.positions[0]));
    for (uint32_t j = 1; j < 64; ++j)
        EXPECT_NEAR(distance(Vec3d(r.positions[j]), Vec3d(r.positions[j - 1])), seg0, seg0 * 0.01);
}

TEST(Resample, RecordsCountsInterpolatesWidthsAndCopiesPerStrandData) {
    StrandSet s;
    Vec3f a[2] = {{0, 0, 0}, {0, 2, 0}};
    float w[2] = {1.0f, 0.0f};
    Vec3f b[5] = {{1, 0, 0}, {1, 1, 0}, {1, 2, 0}, {1, 3, 0}, {1, 4, 0}};
    float wb[5] = {1, 1, 1, 1, 1};
    s.addStrand(a, 2, w);
    s.addStrand(b, 5, wb);
    s.isGuide = {1, 0};
    s.guideIds = {0, 0};
    StrandSet r = resampleByArcLength(s, 5);
    EXPECT_TRUE(r.uniform());
    EXPECT_EQ(r.sourcePointCounts, (std::vector<uint32_t>{2, 5}));
    EXPECT_NEAR(r.widths[2], 0.5f, 1e-6);
    EXPECT_EQ(r.isGuide, s.isGuide);
    EXPECT_EQ(r.guideIds, s.guideIds);
    // Resampling again keeps the original counts.
    StrandSet r2 = resampleByArcLength(r, 3);
    EXPECT_EQ(r2.sourcePointCounts, (std::vector<uint32_t>{2, 5}));
}

TEST(Resample, DegenerateStrands) {
    StrandSet s;
    Vec3f one[1] = {{1, 2, 3}};
    Vec3f same[3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    Vec3f dup[4] = {{0, 0, 0}, {0, 1, 0}, {0, 1, 0}, {0, 2, 0}};
    s.addStrand(one, 1);
    s.addStrand(same, 3);
    s.addStrand(dup, 4);
    StrandSet r = resampleByArcLength(s, 4);
    for (uint32_t j = 0; j < 4; ++j) EXPECT_EQ(r.positions[j], one[0]);
    for (const Vec3f& p : r.positions) EXPECT_TRUE(isFinite(p));
    EXPECT_NEAR(r.strandLength(2), 2.0, 1e-6);
    EXPECT_THROW(resampleByArcLength(s, 1), ValueError);
}
