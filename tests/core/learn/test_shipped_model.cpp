// SPDX-License-Identifier: GPL-3.0-or-later
// The shipped default model (models/default.hsrm): its config fits the example scenes' shapes
// (lr 16, hr 32, 16 samples per strand), a mismatching scene is a ModelError, and on a held-out
// procedural scene (benchmark grooms, unseen motion) it beats interpolation + length fix.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "core/learn/evaluate.h"
#include "core/learn/sr_target.h"
#include "core/sr/sr_stage.h"

using namespace hairsr;

namespace {
std::filesystem::path modelFile() { return std::filesystem::path(HAIRSR_SOURCE_DIR) / "models" / "default.hsrm"; }
}  // namespace

TEST(ShippedModel, ConfigFitsTheExampleScenes) {
    ASSERT_TRUE(std::filesystem::exists(modelFile())) << modelFile();
    SrModel m = SrModel::load(modelFile());
    const SrConfig& c = m.config();
    EXPECT_EQ(c.channels, 48);
    EXPECT_EQ(c.staticChannels, kSrStaticChannels);
    EXPECT_EQ(c.factor, 2);
    EXPECT_EQ(c.lrWidth, 16);
    EXPECT_EQ(c.lrHeight, 16);
    EXPECT_EQ(c.mean.size(), 48u);
    EXPECT_EQ(c.staticMean.size(), size_t(c.staticChannels));
    EXPECT_LT(std::filesystem::file_size(modelFile()), 8u << 20);
}

TEST(ShippedModel, BeatsInterpolationWithLengthFixOnAHeldOutScene) {
    ProceduralOptions o;
    o.denseStrands = 1200;
    o.frames = 16;
    ProceduralSceneSpec spec = sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, 0, 1, o);
    PreparedScene p = prepareProceduralScene(spec);
    PairedFrames f = simulatePaired(p.scene.desc, p.groom, &p.colliders);
    auto model = std::make_shared<SrModel>(SrModel::load(modelFile()));
    std::vector<EvalMethod> methods = {{"sr", Method::Sr, makeSrStage(model, *p.groom.upres, 1)},
                                       {"interp-ftl", Method::InterpFtl, {}}};
    std::vector<MethodResult> r = evaluateMethods(p.scene.desc, p.groom, &p.colliders, f, methods);
    std::printf("held-out scene %s (%s, amplitude %.2f): sr %.2f mm (%.2f%%), interp-ftl %.2f mm (%.2f%%)\n",
                spec.name.c_str(), motionKindName(spec.motion.kind), spec.motion.amplitude, r[0].error.mean * 1e3,
                r[0].error.meanPercent, r[1].error.mean * 1e3, r[1].error.meanPercent);
    ASSERT_GT(r[1].error.samples, 0);
    EXPECT_GT(r[1].error.mean, 1e-4);
    EXPECT_LT(r[0].error.mean, r[1].error.mean);

    // Another grid is a ModelError naming what differs.
    ProceduralOptions other = o;
    other.lrSize = 8;
    other.hrSize = 16;
    other.denseStrands = 300;
    PreparedScene q = prepareProceduralScene(sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, 1, 1, other));
    try {
        makeSrStage(model, *q.groom.upres);
        FAIL() << "expected ModelError";
    } catch (const ModelError& e) {
        EXPECT_NE(std::string(e.what()).find("lr"), std::string::npos) << e.what();
    }
}
