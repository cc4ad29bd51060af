// SPDX-License-Identifier: GPL-3.0-or-later
// The per-strand decoder (core/sr/sr_strand_features.h, core/learn/sr_strand_train.h) on a small
// procedural scene: descriptors (nearest guides, weights summing to 1, unit-free channels), the
// rest groom reproduced exactly under any head pose, an untrained model is inverse-distance
// interpolation, save/load keeps the weights, the shard round trip, training beats the
// inverse-distance weights on its scene, and the SR stage runs it through DenseFrames.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "core/learn/dataset_gen.h"
#include "core/learn/evaluate.h"
#include "core/learn/sr_strand_train.h"
#include "core/learn/strand_data.h"
#include "core/pipeline/dense_frames.h"
#include "core/sr/sr_stage.h"
#include "core/sr/sr_strand_features.h"

using namespace hairsr;
namespace fs = std::filesystem;

namespace {

struct Fixture {
    PreparedScene scene;
    PairedFrames frames;
    StrandScene data;
};

Fixture& fixture() {
    static Fixture f = [] {
        Fixture x;
        ProceduralOptions o;
        o.denseStrands = 800;
        o.frames = 10;
        ProceduralSceneSpec spec = sampleSceneSpec(DataSplit::Train, MotionRange::InRange, 2, 7, o);
        spec.motion.kind = MotionKind::Shake;
        spec.motion.amplitude = 0.8;
        x.scene = prepareProceduralScene(spec);
        x.frames = simulatePaired(x.scene.scene.desc, x.scene.groom, &x.scene.colliders);
        x.data = strandScene(x.scene.scene.desc, x.scene.groom, x.frames, "{\"test\":1}");
        return x;
    }();
    return f;
}

fs::path tempFile(const std::string& name) { return fs::temp_directory_path() / ("hairsr_test_strand_" + name); }

SrModel untrained(int K = 6) {
    SrConfig c = SrConfig::strandPreset("small");
    c.neighbours = K;
    c.pairChannels = kSrPairChannels;
    c.strandChannels = kSrStrandChannels;
    return SrModel::create(c, 3);
}

}  // namespace

TEST(StrandDecoder, DescriptorsAreNearestGuidesWithUnitFreeChannels) {
    const Upres& up = *fixture().scene.groom.upres;
    SrStrandFeatureOptions o;
    o.neighbours = 6;
    const SrStrandFeatures f = srStrandFeatures(up.guides(), up.dense(), o);
    ASSERT_EQ(f.strands, up.denseCount());
    ASSERT_EQ(f.neighbours, 6);
    ASSERT_EQ(f.pair.size(), f.strands * 6 * size_t(kSrPairChannels));
    for (size_t s = 0; s < f.strands; s += 37) {
        double sum = 0, last = 0;
        const Vec3d root(up.dense().strand(s)[0]);
        for (int k = 0; k < 6; ++k) {
            sum += f.idw[s * 6 + size_t(k)];
            const double d = distance(Vec3d(up.guides().strand(size_t(f.neighbour[s * 6 + size_t(k)]))[0]), root);
            EXPECT_GE(d + 1e-9, last) << "strand " << s << ": neighbours nearest first";
            last = d;
        }
        EXPECT_NEAR(sum, 1.0, 1e-5) << "strand " << s;
    }
    // The same groom in millimetres: every channel but the absolute length reads the same.
    BoundStrands g = up.guides(), d = up.dense();
    for (BoundStrands* b : {&g, &d}) {
        for (Vec3f& p : b->rest) p = p * 1000.0f;
        for (float& l : b->restLengths) l *= 1000.0f;
        for (Frame& fr : b->frames) fr.origin = fr.origin * 1000.0;
    }
    o.metresPerUnit = 1e-3;
    const SrStrandFeatures mm = srStrandFeatures(g, d, o);
    ASSERT_EQ(mm.neighbour, f.neighbour);
    for (size_t i = 0; i < f.pair.size(); i += 7) EXPECT_NEAR(mm.pair[i], f.pair[i], 2e-3) << i;
    for (size_t i = 0; i < f.strand.size(); ++i) EXPECT_NEAR(mm.strand[i], f.strand[i], 2e-3) << i;
    o.neighbours = 0;
    EXPECT_THROW(srStrandFeatures(up.guides(), up.dense(), o), ValueError);
}

TEST(StrandDecoder, GuidesAtRestGiveTheRestGroomUnderAnyHeadPose) {
    const Upres& up = *fixture().scene.groom.upres;
    SrModel m = untrained();
    const SrStrandFeatures f = srStrandFeatures(up.guides(), up.dense(), {6});
    const std::vector<float> w = m.strandWeights(f);
    const RigidTransform head{Quatd::fromAxisAngle({0.2, 1, 0.1}, 0.9), {0.3, -0.2, 0.1}};
    std::vector<Vec3f> guides;
    for (const Vec3f& p : up.guides().rest) guides.push_back(Vec3f(head.apply(Vec3d(p))));
    const std::vector<Vec3f> o = headSpaceOffsets(up.guides(), guides, head);
    const std::vector<Vec3f> out = mixStrands(up.dense(), f, w, o, o, head);
    ASSERT_EQ(out.size(), up.dense().rest.size());
    double worst = 0;
    for (size_t i = 0; i < out.size(); ++i)
        worst = std::max(worst, distance(Vec3d(out[i]), head.apply(Vec3d(up.dense().rest[i]))));
    EXPECT_LT(worst, 1e-5);
}

TEST(StrandDecoder, AnUntrainedModelIsInverseDistanceInterpolationAndSurvivesSaveLoad) {
    const Upres& up = *fixture().scene.groom.upres;
    SrModel m = untrained();
    const SrStrandFeatures f = srStrandFeatures(up.guides(), up.dense(), {6});
    const std::vector<float> w = m.strandWeights(f);
    ASSERT_EQ(w.size(), f.strands * 6 * 2);
    for (size_t i = 0; i < f.idw.size(); ++i) {
        EXPECT_NEAR(w[2 * i], f.idw[i], 1e-6) << i;
        EXPECT_EQ(w[2 * i + 1], 0.0f) << i;
    }
    const fs::path file = tempFile("model.hsrm");
    m.save(file);
    SrModel back = SrModel::load(file);
    EXPECT_TRUE(back.config().strandDecoder());
    EXPECT_EQ(back.parameters(), m.parameters());
    EXPECT_EQ(back.strandWeights(f), w);
    fs::remove(file);
    // Features of another K are a clear error; an image model has no strand weights.
    EXPECT_THROW(m.strandWeights(srStrandFeatures(up.guides(), up.dense(), {4})), ModelError);
    SrConfig bad = SrConfig::strandPreset("small");
    bad.decoder = "texels";
    EXPECT_THROW(bad.validate(), ValueError);
    EXPECT_THROW(SrConfig::strandPreset("huge"), ValueError);
}

TEST(StrandDecoder, ShardRoundTripIsExactAndBadFilesAreClearErrors) {
    const StrandScene& s = fixture().data;
    EXPECT_EQ(s.frames, int(fixture().frames.frames()));
    const fs::path dir = tempFile("shards");
    fs::remove_all(dir);
    fs::create_directories(dir);
    saveStrandScene(dir / strandShardName(3), s);
    // Image samples beside a shard are not shards.
    { std::FILE* fp = std::fopen((dir / "shard-00003.img.h5").c_str(), "w"); std::fputs("x", fp); std::fclose(fp); }
    ASSERT_EQ(strandShards(dir).size(), 1u);
    const StrandScene b = loadStrandScene(strandShards(dir)[0]);
    EXPECT_EQ(b.spec, s.spec);
    EXPECT_EQ(b.guideOffsets, s.guideOffsets);
    EXPECT_EQ(b.denseOffsets, s.denseOffsets);
    EXPECT_EQ(b.dense.rest, s.dense.rest);
    EXPECT_EQ(b.isGuide, s.isGuide);
    EXPECT_THROW(loadStrandScene(dir / "shard-00003.img.h5"), Error);
    EXPECT_THROW(loadStrandScene(dir / "missing.h5"), IoError);
    fs::remove_all(dir);
    EXPECT_THROW(strandShards(dir), IoError);
}

TEST(StrandDecoder, TrainingOnPositionsBeatsInverseDistanceWeights) {
    const std::vector<StrandScene> train = {fixture().data};
    SrConfig c = SrConfig::strandPreset("small");
    c.neighbours = 6;
    StrandTrainOptions o;
    o.steps = 150;
    o.batchStrands = 128;
    o.framesPerStrand = 4;
    o.learningRate = 3e-3;
    o.threads = 1;
    o.validateEvery = 50;
    const fs::path file = tempFile("trained.hsrm");
    TrainReport r = trainStrandModel(c, train, train, o, file);
    ASSERT_EQ(r.valRms.size(), 4u);
    EXPECT_NEAR(r.valRms[0], r.baselineValRms, 1e-9);  // step 0 is inverse-distance weighting
    EXPECT_LT(r.keptValRms, 0.97 * r.baselineValRms);
    SrModel m = SrModel::load(file);
    m.setThreads(1);
    const StrandError e = evaluateStrandModel(m, train);
    EXPECT_NEAR(e.model, r.keptValRms, 1e-3 * r.keptValRms);
    std::printf("strand decoder on its training scene: %.3f mm, inverse distance %.3f mm\n", e.model * 1e3,
                e.baseline * 1e3);
    // Through the pipeline: the SR stage of a strand model makes the dense strands itself, and
    // the first frame (guides at rest) is the rest groom.
    Fixture& x = fixture();
    auto model = std::make_shared<SrModel>(std::move(m));
    SuperResolve stage = makeSrStage(model, *x.scene.groom.upres, srStageOptions(x.scene.scene.desc, 1));
    ASSERT_TRUE(stage.makesStrands());
    EXPECT_THROW(stage(GeometryImage(), *x.scene.groom.upres), ModelError);
    SrGuideFrame g;
    g.positions = &x.frames.guides[0];
    g.head = x.frames.heads[0];
    const std::vector<Vec3f> rest = stage.strands(GeometryImage(), *x.scene.groom.upres, g);
    double worst = 0;
    for (size_t i = 0; i < rest.size(); ++i) worst = std::max(worst, double(distance(rest[i], x.frames.dense[0][i])));
    EXPECT_LT(worst, 1e-4);
    std::vector<EvalMethod> methods = {{"sr strand", Method::Sr, stage}, {"interp", Method::Interp, {}}};
    std::vector<MethodResult> res = evaluateMethods(x.scene.scene.desc, x.scene.groom, &x.scene.colliders, x.frames, methods);
    ASSERT_EQ(res.size(), 2u);
    EXPECT_GT(res[0].error.samples, 0);
    EXPECT_TRUE(std::isfinite(res[0].error.mean));
    fs::remove(file);
}
