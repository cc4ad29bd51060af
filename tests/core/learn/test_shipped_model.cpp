// SPDX-License-Identifier: GPL-3.0-or-later
// The shipped default model (models/default.hsrm): a per-strand decoder (docs/model.md,
// "Per-strand decoding") whose file records how it was made, that serves any grid and sample
// count, and that on a held-out procedural scene (benchmark grooms, unseen motion) beats
// interpolation + length fix.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "core/learn/evaluate.h"
#include "core/learn/sr_target.h"
#include "core/sr/sr_stage.h"
#include "core/sr/sr_strand_features.h"

using namespace hairsr;

namespace {
std::filesystem::path modelFile() { return std::filesystem::path(HAIRSR_SOURCE_DIR) / "models" / "default.hsrm"; }
}  // namespace

TEST(ShippedModel, ConfigIsARecordedPerStrandDecoder) {
    ASSERT_TRUE(std::filesystem::exists(modelFile())) << modelFile();
    SrModel m = SrModel::load(modelFile());
    const SrConfig& c = m.config();
    EXPECT_TRUE(c.strandDecoder());
    EXPECT_EQ(c.neighbours, 8);
    EXPECT_TRUE(c.temporal);
    EXPECT_EQ(c.pairChannels, kSrPairChannels);
    EXPECT_EQ(c.strandChannels, kSrStrandChannels);
    EXPECT_EQ(c.pairMean.size(), size_t(kSrPairChannels));
    EXPECT_EQ(c.strandMean.size(), size_t(kSrStrandChannels));
    EXPECT_NE(c.recipe.find("hairsr train"), std::string::npos) << c.recipe;
    EXPECT_NE(c.recipe.find("\"substeps\":16"), std::string::npos) << c.recipe;
    EXPECT_GT(c.weightsStep, 0);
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
    std::vector<EvalMethod> methods = {{"sr", Method::Sr, makeSrStage(model, *p.groom.upres, srStageOptions(p.scene.desc, 1))},
                                       {"interp-ftl", Method::InterpFtl, {}}};
    std::vector<MethodResult> r = evaluateMethods(p.scene.desc, p.groom, &p.colliders, f, methods);
    std::printf("held-out scene %s (%s, amplitude %.2f): sr %.2f mm (%.2f%%), interp-ftl %.2f mm (%.2f%%)\n",
                spec.name.c_str(), motionKindName(spec.motion.kind), spec.motion.amplitude, r[0].error.mean * 1e3,
                r[0].error.meanPercent, r[1].error.mean * 1e3, r[1].error.meanPercent);
    ASSERT_GT(r[1].error.samples, 0);
    EXPECT_GT(r[1].error.mean, 1e-4);
    EXPECT_LT(r[0].error.mean, r[1].error.mean);

    // Another grid and another sample count: the per-strand stage does not depend on either.
    ProceduralOptions other = o;
    other.lrSize = 8;
    other.hrSize = 16;
    other.samples = 24;
    other.denseStrands = 300;
    PreparedScene q = prepareProceduralScene(sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, 1, 1, other));
    SuperResolve stage = makeSrStage(model, *q.groom.upres, srStageOptions(q.scene.desc, 1));
    SrGuideFrame g;
    g.positions = &q.groom.upres->guides().rest;
    const std::vector<Vec3f> rest = stage.strands(GeometryImage(), *q.groom.upres, g);
    ASSERT_EQ(rest.size(), q.groom.upres->dense().rest.size());
    double worst = 0;
    for (size_t i = 0; i < rest.size(); ++i) worst = std::max(worst, double(distance(rest[i], q.groom.upres->dense().rest[i])));
    EXPECT_LT(worst, 1e-5);  // guides at rest, head at rest: the rest groom
}
