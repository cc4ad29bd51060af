// SPDX-License-Identifier: GPL-3.0-or-later
// The up axis: unit vectors, gravity's default, and the warning for a groom that hangs along
// another axis than the scene's up axis.
#include <gtest/gtest.h>

#include <cmath>

#include "core/scene/scene.h"
#include "core/scene/up_axis.h"

using namespace hairsr;

namespace {

// `n` straight strands of 5 points from roots spread on a plane, along `dir` with a little
// per-strand spread.
StrandSet strandsAlong(const Vec3d& dir, int n = 40) {
    StrandSet s;
    for (int i = 0; i < n; ++i) {
        const Vec3d root(0.01 * (i % 7), 0.013 * (i % 5), 0.007 * (i % 3));
        const Vec3d d = normalizedOr(dir + Vec3d(0.1 * std::sin(i), 0.1 * std::cos(i), 0.05), dir);
        Vec3f p[5];
        for (int j = 0; j < 5; ++j) p[j] = Vec3f(root + d * (0.05 * j));
        s.addStrand(p, 5);
    }
    return s;
}

const UpAxis kAxes[] = {UpAxis::PosX, UpAxis::NegX, UpAxis::PosY, UpAxis::NegY, UpAxis::PosZ, UpAxis::NegZ};

}  // namespace

TEST(UpAxis, VectorsAndGravity) {
    EXPECT_EQ(upVector(UpAxis::PosY), Vec3d(0, 1, 0));
    EXPECT_EQ(upVector(UpAxis::NegZ), Vec3d(0, 0, -1));
    EXPECT_EQ(upVector(UpAxis::PosX), Vec3d(1, 0, 0));
    for (UpAxis a : kAxes) {
        EXPECT_NEAR(length(upVector(a)), 1.0, 0);
        EXPECT_EQ(defaultGravity(a), upVector(a) * -9.81) << enumName(kUpAxisNames, a);
    }
    EXPECT_EQ(defaultGravity(UpAxis::PosY), SimParams().gravity);
    SceneDesc s;
    EXPECT_EQ(s.upAxis, UpAxis::PosY);
    EXPECT_EQ(s.up(), Vec3d(0, 1, 0));
}

TEST(UpAxis, HangingDownOrStandingUpAlongTheUpAxisIsNotWarned) {
    for (UpAxis a : kAxes) {
        const Vec3d up = upVector(a);
        EXPECT_EQ(upAxisWarning(strandsAlong(up * -1.0), a), "") << enumName(kUpAxisNames, a);  // hangs down
        EXPECT_EQ(upAxisWarning(strandsAlong(up), a), "") << enumName(kUpAxisNames, a);         // a mohawk
    }
    // No clear direction (strands every way, a ball of hair): nothing to say.
    StrandSet ball;
    for (UpAxis a : kAxes) {
        const StrandSet s = strandsAlong(upVector(a), 10);
        for (size_t i = 0; i < s.strandCount(); ++i) ball.addStrand(s.positions.data() + s.offsets[i], s.pointsOf(i));
    }
    EXPECT_LT(length(groomDirection(ball)->mean), 0.3);
    EXPECT_EQ(upAxisWarning(ball, UpAxis::PosY), "");
    EXPECT_FALSE(groomDirection(StrandSet()).has_value());
    EXPECT_EQ(upAxisWarning(StrandSet(), UpAxis::PosY), "");
}

TEST(UpAxis, AGroomHangingAlongAnotherAxisIsWarnedWithTheAxisToSet) {
    // Bangs made in a +X-up tool hang along -X; in a +Y-up scene they would fall sideways.
    const StrandSet bangs = strandsAlong({-1, 0, 0});
    const auto d = groomDirection(bangs);
    ASSERT_TRUE(d.has_value());
    EXPECT_EQ(d->axis, UpAxis::NegX);
    EXPECT_GT(length(d->mean), 0.9);
    const std::string w = upAxisWarning(bangs, UpAxis::PosY);
    EXPECT_NE(w.find("run mostly along -X"), std::string::npos) << w;
    EXPECT_NE(w.find("up axis +Y"), std::string::npos) << w;
    EXPECT_NE(w.find("\"up_axis\": \"+X\""), std::string::npos) << w;
    EXPECT_EQ(upAxisWarning(bangs, UpAxis::PosX), "");
    // A Blender (+Z up) groom read into a +Y scene.
    const std::string z = upAxisWarning(strandsAlong({0.2, 0.1, -1}), UpAxis::PosY);
    EXPECT_NE(z.find("\"up_axis\": \"+Z\""), std::string::npos) << z;
}
