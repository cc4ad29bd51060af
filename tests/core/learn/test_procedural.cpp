// SPDX-License-Identifier: GPL-3.0-or-later
// The procedural scene family: determinism, the explicit split, motions, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/base/error.h"
#include "core/learn/procedural.h"

using namespace hairsr;

namespace {
ProceduralOptions small() {
    ProceduralOptions o;
    o.denseStrands = 200;
    o.samples = 8;
    o.frames = 6;
    return o;
}
double maxAngle(const RigidMotion& m, int first, int last) {
    double a = 0;
    for (int f = first; f <= last; ++f) a = std::max(a, 2 * std::acos(std::min(1.0, std::abs(m.at(f).rotation.w))));
    return a;
}
}  // namespace

TEST(Procedural, SameSeedSameScene) {
    ProceduralScene a = buildScene(sampleSceneSpec(DataSplit::Train, MotionRange::InRange, 3, 7, small()));
    ProceduralScene b = buildScene(sampleSceneSpec(DataSplit::Train, MotionRange::InRange, 3, 7, small()));
    ASSERT_EQ(a.groom.positions.size(), b.groom.positions.size());
    for (size_t i = 0; i < a.groom.positions.size(); ++i) ASSERT_EQ(a.groom.positions[i], b.groom.positions[i]);
    EXPECT_EQ(a.groom.strandCount(), 200u);
    EXPECT_EQ(a.desc.colliders.size(), a.colliderMeshes.size());
    EXPECT_GT(a.colliderMeshes[0].triangleCount(), 0u);
}

TEST(Procedural, SplitsDrawDisjointScenes) {
    const ProceduralOptions o = small();
    for (int i = 0; i < 4; ++i) {
        ProceduralSceneSpec t = sampleSceneSpec(DataSplit::Train, MotionRange::InRange, i, 1, o);
        ProceduralSceneSpec v = sampleSceneSpec(DataSplit::Val, MotionRange::InRange, i, 1, o);
        ProceduralSceneSpec b = sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, i, 1, o);
        EXPECT_NE(t.groom.seed, v.groom.seed);
        EXPECT_NE(t.groom.seed, b.groom.seed);
        EXPECT_NE(t.groom.length, v.groom.length);
        EXPECT_GE(t.groom.length, 0.02 - 1e-12);
        EXPECT_LE(t.groom.length, 0.6 + 1e-12);
    }
}

TEST(Procedural, MotionRangesAreWhatTheSplitSays) {
    for (uint64_t s = 0; s < 50; ++s) {
        MotionSpec t = sampleMotion(DataSplit::Train, MotionRange::Beyond, s);  // range ignored for train
        EXPECT_GE(t.amplitude, 0.2);
        EXPECT_LE(t.amplitude, 0.8);
        EXPECT_NE(t.kind, MotionKind::Turn);
        EXPECT_NE(t.kind, MotionKind::Jump);
        MotionSpec e = sampleMotion(DataSplit::Bench, MotionRange::Edge, s);
        EXPECT_GE(e.amplitude, 0.8);
        EXPECT_LE(e.amplitude, 1.0);
        MotionSpec b = sampleMotion(DataSplit::Bench, MotionRange::Beyond, s);
        EXPECT_GT(b.amplitude, 1.0 - 1e-12);
        EXPECT_GT(b.speed, 1.25 - 1e-12);
        MotionSpec n = sampleMotion(DataSplit::Bench, MotionRange::Novel, s);
        EXPECT_TRUE(n.kind == MotionKind::Turn || n.kind == MotionKind::Jump);
    }
}

TEST(Procedural, TrainingMotionsCanBeWidenedUpToARange) {
    double maxAmp = 0, maxSpeed = 0;
    for (uint64_t s = 0; s < 200; ++s) {
        const MotionSpec in = sampleMotion(DataSplit::Train, MotionRange::InRange, s);
        const MotionSpec same = sampleMotionUpTo(DataSplit::Train, MotionRange::InRange, s);
        EXPECT_EQ(same.kind, in.kind);
        EXPECT_EQ(same.amplitude, in.amplitude);  // "in" is exactly the in-range family
        EXPECT_EQ(same.speed, in.speed);
        const MotionSpec wide = sampleMotionUpTo(DataSplit::Train, MotionRange::Beyond, s);
        EXPECT_EQ(wide.kind, in.kind);
        EXPECT_EQ(wide.seed, in.seed);
        EXPECT_GE(wide.amplitude, 0.2 - 1e-12);
        EXPECT_LE(wide.amplitude, 1.5 + 1e-12);
        EXPECT_GE(wide.amplitude, in.amplitude);
        EXPECT_LE(wide.speed, 1.6 + 1e-12);
        const MotionSpec edge = sampleMotionUpTo(DataSplit::Val, MotionRange::Edge, s);
        EXPECT_LE(edge.amplitude, 1.0 + 1e-12);
        EXPECT_LE(edge.speed, 1.25 + 1e-12);
        maxAmp = std::max(maxAmp, wide.amplitude);
        maxSpeed = std::max(maxSpeed, wide.speed);
    }
    EXPECT_GT(maxAmp, 1.3);  // the widened draws do reach the beyond range
    EXPECT_GT(maxSpeed, 1.4);
    EXPECT_THROW(sampleMotionUpTo(DataSplit::Bench, MotionRange::Edge, 1), ValueError);
    EXPECT_THROW(sampleMotionUpTo(DataSplit::Train, MotionRange::Novel, 1), ValueError);
}

TEST(Procedural, MotionsStartAtRestAndScaleWithAmplitude) {
    for (int k = 0; k < 7; ++k) {
        MotionSpec m;
        m.kind = MotionKind(k);
        m.amplitude = 0.5;
        RigidMotion a = makeMotion(m, 1, 24, 24, {0, 1.5, 0});
        RigidTransform t0 = a.at(1);
        EXPECT_NEAR(t0.rotation.w, 1.0, 1e-9) << motionKindName(m.kind);
        EXPECT_NEAR(length(t0.translation), 0.0, 1e-9) << motionKindName(m.kind);
        m.amplitude = 0;
        RigidMotion z = makeMotion(m, 1, 24, 24, {0, 1.5, 0});
        EXPECT_TRUE(z.isIdentity()) << motionKindName(m.kind);
        EXPECT_EQ(parseMotionKind(motionKindName(m.kind)), m.kind);
    }
    MotionSpec shake;
    shake.kind = MotionKind::Shake;
    shake.amplitude = 1.0;
    // 60 degrees at amplitude 1, reached within a second at speed 1.
    EXPECT_NEAR(maxAngle(makeMotion(shake, 1, 25, 24, {}), 1, 25), M_PI / 3, 0.02);
}

TEST(Procedural, BadInputIsAnError) {
    ProceduralOptions o = small();
    o.hrSize = 24;
    EXPECT_THROW(sampleSceneSpec(DataSplit::Train, MotionRange::InRange, 0, 1, o), ValueError);
    EXPECT_THROW(sampleSceneSpec(DataSplit::Train, MotionRange::InRange, -1, 1, small()), ValueError);
    EXPECT_THROW(parseSplit("test"), ValueError);
    EXPECT_THROW(parseMotionRange("far"), ValueError);
    EXPECT_THROW(parseMotionKind("spin"), ValueError);
    MotionSpec m;
    m.speed = 0;
    EXPECT_THROW(makeMotion(m, 1, 10, 24, {}), ValueError);
    m.speed = 1;
    m.amplitude = NAN;
    EXPECT_THROW(makeMotion(m, 1, 10, 24, {}), ValueError);
    ProceduralSceneSpec s = sampleSceneSpec(DataSplit::Train, MotionRange::InRange, 0, 1, small());
    s.groom.headRadii.y = 0;
    EXPECT_THROW(buildScene(s), ValueError);
}
