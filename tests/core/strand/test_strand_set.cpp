// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/base/error.h"
#include "core/strand/stats.h"
#include "core/strand/strand_set.h"

using namespace hairsr;

namespace {
StrandSet twoStrands() {
    StrandSet s;
    Vec3f a[3] = {{0, 0, 0}, {0, 1, 0}, {0, 3, 0}};
    Vec3f b[2] = {{1, 0, 0}, {1, 0, 2}};
    s.addStrand(a, 3);
    s.addStrand(b, 2);
    return s;
}
}  // namespace

TEST(StrandSet, AddAndCount) {
    StrandSet s = twoStrands();
    EXPECT_EQ(s.strandCount(), 2u);
    EXPECT_EQ(s.pointCount(), 5u);
    EXPECT_EQ(s.pointsOf(0), 3u);
    EXPECT_EQ(s.pointsOf(1), 2u);
    EXPECT_EQ(s.first(1), 3u);
    EXPECT_FALSE(s.uniform());
    EXPECT_DOUBLE_EQ(s.strandLength(0), 3.0);
    EXPECT_DOUBLE_EQ(s.strandLength(1), 2.0);
    s.computeRestLengths();
    EXPECT_FLOAT_EQ(s.restLengths[0], 0.0f);
    EXPECT_FLOAT_EQ(s.restLengths[2], 2.0f);
    EXPECT_NO_THROW(s.validate("test"));
}

TEST(StrandSet, WidthsAddedLaterKeepAlignment) {
    StrandSet s;
    Vec3f a[2] = {{0, 0, 0}, {0, 1, 0}};
    float w[2] = {0.5f, 0.25f};
    s.addStrand(a, 2);
    s.addStrand(a, 2, w);
    ASSERT_EQ(s.widths.size(), 4u);
    EXPECT_FLOAT_EQ(s.widths[2], 0.5f);
    EXPECT_FLOAT_EQ(s.widths[3], 0.25f);
}

TEST(StrandSet, ValidateNamesStrandAndPoint) {
    StrandSet s = twoStrands();
    s.positions[4].y = std::numeric_limits<float>::quiet_NaN();
    try {
        s.validate("groom.hair");
        FAIL() << "NaN accepted";
    } catch (const ValueError& e) {
        std::string m = e.what();
        EXPECT_NE(m.find("groom.hair"), std::string::npos) << m;
        EXPECT_NE(m.find("strand 1"), std::string::npos) << m;
        EXPECT_NE(m.find("point 1"), std::string::npos) << m;
    }
}

TEST(StrandSet, ValidateCatchesInconsistentArrays) {
    StrandSet s = twoStrands();
    s.isGuide.assign(3, 0);
    EXPECT_THROW(s.validate("x"), ValueError);
    s = twoStrands();
    s.positions.pop_back();
    EXPECT_THROW(s.validate("x"), ValueError);
}

TEST(StrandStats, LengthsSegmentsBounds) {
    StrandSet s = twoStrands();
    StrandStats st = computeStats(s);
    EXPECT_EQ(st.strands, 2u);
    EXPECT_EQ(st.points, 5u);
    EXPECT_EQ(st.minPoints, 2u);
    EXPECT_EQ(st.maxPoints, 3u);
    EXPECT_DOUBLE_EQ(st.minLength, 2.0);
    EXPECT_DOUBLE_EQ(st.maxLength, 3.0);
    EXPECT_DOUBLE_EQ(st.meanLength, 2.5);
    EXPECT_DOUBLE_EQ(st.minSegment, 1.0);
    EXPECT_DOUBLE_EQ(st.maxSegment, 2.0);
    EXPECT_DOUBLE_EQ(st.bounds.max.y, 3.0);
    EXPECT_DOUBLE_EQ(st.bounds.max.z, 2.0);
}

TEST(StrandStats, Empty) {
    StrandSet s;
    StrandStats st = computeStats(s);
    EXPECT_EQ(st.strands, 0u);
    EXPECT_TRUE(st.bounds.empty());
}
