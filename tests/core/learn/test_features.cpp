// SPDX-License-Identifier: GPL-3.0-or-later
// SR features and targets on a small procedural scene: shapes and closed-form channels, the
// least-squares target reproduces the simulated dense strands through Upres::fromField (the
// representation is not the bottleneck), rigid motion gives a zero target, paired data set
// generation and its HDF5 round trip, model/feature mismatches.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "core/learn/dataset_gen.h"
#include "core/learn/evaluate.h"
#include "core/learn/sr_target.h"
#include "core/sr/sr_stage.h"
#include "core/upres/post_process.h"

using namespace hairsr;

namespace {

ProceduralOptions smallOptions() {
    ProceduralOptions o;
    o.denseStrands = 1500;
    o.samples = 16;
    o.frames = 10;
    o.lrSize = 16;
    o.hrSize = 32;
    return o;
}

struct Fixture {
    PreparedScene scene;
    PairedFrames frames;
};

const Fixture& fixture() {
    static Fixture f = [] {
        Fixture x;
        ProceduralSceneSpec spec = sampleSceneSpec(DataSplit::Train, MotionRange::InRange, 1, 5, smallOptions());
        spec.motion.kind = MotionKind::Shake;
        spec.motion.amplitude = 0.8;
        spec.groom.length = 0.25;
        // Straight hair: a curl with a random phase per strand is a per-strand shape that no
        // field sampled at the root can carry (measured: perfect field 12.1 mm vs bilinear
        // 18.0 mm with curl 0.06, 2.9 mm vs 5.8 mm without; docs/model.md).
        spec.groom.curl = 0;
        x.scene = prepareProceduralScene(spec);
        x.frames = simulatePaired(x.scene.scene.desc, x.scene.groom, &x.scene.colliders);
        return x;
    }();
    return f;
}

}  // namespace

TEST(SrFeatures, ShapesAndClosedFormChannels) {
    const Upres& up = *fixture().scene.groom.upres;
    SrStaticFeatures f = srStaticFeatures(up);
    EXPECT_EQ(f.channels, 48);
    EXPECT_EQ(f.factor, 2);
    const size_t T = size_t(f.hrW) * size_t(f.hrH);
    ASSERT_EQ(f.stat.size(), size_t(kSrStaticChannels) * T);
    ASSERT_EQ(f.support.size(), T);
    for (size_t t = 0; t < T; ++t) {
        const Vec2f uv = up.options().hr.texelUV(t);
        EXPECT_FLOAT_EQ(f.stat[14 * T + t], uv.x);
        EXPECT_FLOAT_EQ(f.stat[15 * T + t], uv.y);
        EXPECT_EQ(f.stat[16 * T + t], float(up.hrMask()[t]));
        EXPECT_GE(f.stat[17 * T + t], 0.0f);
        EXPECT_LE(f.stat[17 * T + t], 1.0f);
        if (up.hrMask()[t]) EXPECT_GT(f.stat[12 * T + t], 0.0f) << "rest length at texel " << t;
        else EXPECT_EQ(f.support[t], 0.0f);
    }
    // Channels 18..29: the guide-interpolated rest shape. Its tip (27..29) is a chord of the
    // interpolated guide, no longer than the interpolated guide length (12 minus 13), and
    // adding the dense strand's difference (9..11) gives a chord of the dense strand, no longer
    // than its rest length (12): averages of chords are no longer than averages of lengths.
    size_t checked = 0;
    for (size_t t = 0; t < T; ++t) {
        if (!f.support[t]) continue;
        auto ch = [&](int c) { return double(f.stat[size_t(c) * T + t]); };
        const double guideTip = std::sqrt(ch(27) * ch(27) + ch(28) * ch(28) + ch(29) * ch(29));
        const double ownTip = std::sqrt(std::pow(ch(27) + ch(9), 2) + std::pow(ch(28) + ch(10), 2) + std::pow(ch(29) + ch(11), 2));
        EXPECT_GT(guideTip, 0.1 * (ch(12) - ch(13))) << "texel " << t;
        EXPECT_LE(guideTip, (ch(12) - ch(13)) * (1 + 1e-4)) << "texel " << t;
        EXPECT_LE(ownTip, ch(12) * (1 + 1e-4)) << "texel " << t;
        ++checked;
    }
    EXPECT_GT(checked, T / 4);
    // The first feature set is the first 18 channels of the current one.
    SrStaticFeatures v1 = srStaticFeatures(up, kSrStaticChannelsV1);
    ASSERT_EQ(v1.stat.size(), size_t(kSrStaticChannelsV1) * T);
    EXPECT_TRUE(std::equal(v1.stat.begin(), v1.stat.end(), f.stat.begin()));
    EXPECT_EQ(srShapeConfig(v1).staticChannels, kSrStaticChannelsV1);
    EXPECT_THROW(srStaticFeatures(up, 20), ValueError);
    SrSample s = srSample(up, f, fixture().frames.guides[3], fixture().frames.heads[3]);
    EXPECT_NO_THROW(s.validate("test", false));
    SrConfig c = srShapeConfig(f);
    EXPECT_EQ(c.staticChannels, kSrStaticChannels);
    EXPECT_EQ(c.lrWidth, 16);
}

TEST(SrFeatures, TargetFieldReproducesTheDenseSimulation) {
    const Fixture& x = fixture();
    const GroomSetup& groom = x.scene.groom;
    // The same groom in both field modes: the fixture's (displacement, the default) and rotation.
    ASSERT_EQ(groom.upres->options().fieldMode, GiMode::Deformation);
    UpresOptions rotOptions = groom.upres->options();
    rotOptions.fieldMode = GiMode::Rotation;
    const Upres rot(groom.scalp, groom.guides, groom.dense, rotOptions);
    PositionError target[2], field[2];
    for (int m = 0; m < 2; ++m) {
        const Upres& up = m == 0 ? rot : *groom.upres;
        SrTargetBuilder tb(up);
        PositionErrorAccumulator t = makeAccumulators(groom, 1)[0], f = makeAccumulators(groom, 1)[0];
        for (size_t i = 1; i < x.frames.frames(); ++i) {
            const RigidTransform& h = x.frames.heads[i];
            std::vector<Vec3f> p = up.fromField(hrFieldImage(up, tb.target(x.frames.dense[i], h)), x.frames.guides[i], h);
            lengthProjection(p, up.denseOffsets(), up.denseRestLengths());
            t.add(p, x.frames.dense[i]);
            std::vector<Vec3f> q = up.apply(Method::Field, x.frames.guides[i], h);
            lengthProjection(q, up.denseOffsets(), up.denseRestLengths());
            f.add(q, x.frames.dense[i]);
        }
        target[m] = t.result();
        field[m] = f.result();
        std::printf("%s: perfect field mean %.3f mm (%.2f%% of length), p95 %.3f mm; bilinear field mean %.3f mm\n",
                    m == 0 ? "rotation" : "displacement", target[m].mean * 1e3, target[m].meanPercent,
                    target[m].p95 * 1e3, field[m].mean * 1e3);
    }
    EXPECT_GT(target[0].samples, 0);
    EXPECT_GT(field[1].mean, 1e-4);  // the motion really deforms the hair
    // In both modes the HR representation (with the length projection) halves the bilinear
    // baseline's error; what remains is per-strand variation a root-sampled field cannot hold.
    // Which mode is closer depends on the groom (docs/model.md): on this straight one they are
    // within 5% (measured rotation 5.15 mm, displacement 4.95 mm, 1.98% of length).
    for (int m = 0; m < 2; ++m) {
        EXPECT_LT(target[m].mean, 0.6 * field[m].mean) << m;
        EXPECT_LT(target[m].meanPercent, 2.5) << m;
    }
}

TEST(SrFeatures, ADenseReferenceAtMoreSubstepsLeavesTheGuidesAsTheyWere) {
    const Fixture& x = fixture();
    // The colliders are posed anew from the scene's head motion every frame of a simulation.
    PairedFrames fine = simulatePaired(x.scene.scene.desc, x.scene.groom, const_cast<ColliderSet*>(&x.scene.colliders),
                                       nullptr, 4 * x.scene.scene.desc.sim.substeps);
    ASSERT_EQ(fine.frames(), x.frames.frames());
    EXPECT_EQ(fine.guides, x.frames.guides);  // the guides keep the scene's substeps
    double moved = 0;
    const size_t last = fine.frames() - 1;
    for (size_t k = 0; k < fine.dense[last].size(); ++k) moved = std::max(moved, double(distance(fine.dense[last][k], x.frames.dense[last][k])));
    EXPECT_GT(moved, 1e-4) << "the dense reference was not re-simulated";
    EXPECT_THROW(simulatePaired(x.scene.scene.desc, x.scene.groom, nullptr, nullptr, -1), ValueError);
    DatasetOptions o;
    o.denseSubsteps = 1001;
    EXPECT_THROW(o.validate(), ValueError);
    o.denseSubsteps = 0;
    o.smoothness = 0;
    EXPECT_THROW(o.validate(), ValueError);
}

TEST(SrFeatures, RigidMotionGivesAZeroTarget) {
    const Fixture& x = fixture();
    const Upres& up = *x.scene.groom.upres;
    SrTargetBuilder tb(up);
    RigidTransform h{Quatd::fromAxisAngle({0.3, 1, 0}, 0.7), {0.2, -0.1, 0.5}};
    std::vector<Vec3f> moved;
    for (const Vec3f& p : up.dense().rest) moved.push_back(Vec3f(h.apply(Vec3d(p))));
    std::vector<float> t = tb.target(moved, h);
    float worst = 0;
    for (float v : t) worst = std::max(worst, std::abs(v));
    EXPECT_LT(worst, 1e-4f);
    std::vector<Vec3f> bad = moved;
    bad[5].x = NAN;
    EXPECT_THROW(tb.target(bad, h), ValueError);
    bad.pop_back();
    EXPECT_THROW(tb.target(bad, h), ValueError);
    EXPECT_THROW(SrTargetBuilder(up, 0.0), ValueError);
}

TEST(SrFeatures, DatasetRoundTripAndModelMismatch) {
    const Fixture& x = fixture();
    const Upres& up = *x.scene.groom.upres;
    SrDataset data;
    appendSamples(up, x.frames, data);
    ASSERT_EQ(data.size(), x.frames.frames());
    const auto file = std::filesystem::path(HAIRSR_BINARY_DIR) / "tests" / "learn_roundtrip.h5";
    data.save(file);
    SrDataset back = SrDataset::load(file);
    ASSERT_EQ(back.size(), data.size());
    EXPECT_EQ(back.get(4).hr, data.get(4).hr);
    EXPECT_EQ(back.get(4).stat, data.get(4).stat);
    std::filesystem::remove(file);

    // An untrained model is the bilinear baseline and runs as the pipeline's SR stage.
    SrConfig c = SrConfig::preset("small");
    SrConfig shape = srShapeConfig(srStaticFeatures(up));
    c.channels = shape.channels;
    c.staticChannels = shape.staticChannels;
    c.factor = shape.factor;
    c.lrWidth = shape.lrWidth;
    c.lrHeight = shape.lrHeight;
    auto model = std::make_shared<SrModel>(SrModel::create(c, 3));
    SuperResolve sr = makeSrStage(model, up, 1);
    GeometryImage lr = up.lrDeformation(x.frames.guides[5], x.frames.heads[5]);
    GeometryImage hr = sr(lr, up);
    std::vector<float> bil = upsampleBilinear(lr.data, lr.channels, lr.height, lr.width, 2);
    ASSERT_EQ(hr.data.size(), bil.size());
    double worst = 0, size = 0;
    for (size_t i = 0; i < bil.size(); ++i) {
        worst = std::max(worst, double(std::abs(hr.data[i] - bil[i])));
        size = std::max(size, double(std::abs(bil[i])));
    }
    EXPECT_GT(size, 1e-3);
    EXPECT_LT(worst, 1e-5);

    // A model trained at another strand sample count runs: its deformation channels are
    // resampled along the strand. An untrained one is still bilinear, up to the resampling
    // (which is exact for offsets linear along the strand, and close for these).
    SrConfig fewer = c;
    fewer.channels = 3 * 4;
    SuperResolve sr4 = makeSrStage(std::make_shared<SrModel>(SrModel::create(fewer, 1)), up, 1);
    GeometryImage hr4 = sr4(lr, up);
    ASSERT_EQ(hr4.data.size(), bil.size());
    // Root and tip samples survive resampling exactly (they are samples of both layouts).
    const size_t texels = size_t(hr4.width) * hr4.height;
    const int P = lr.channels / 3;
    for (int k = 0; k < 3; ++k)
        for (size_t t = 0; t < texels; ++t) {
            EXPECT_NEAR(hr4.data[size_t(k) * texels + t], bil[size_t(k) * texels + t], 1e-5);
            EXPECT_NEAR(hr4.data[size_t(3 * (P - 1) + k) * texels + t], bil[size_t(3 * (P - 1) + k) * texels + t], 1e-5);
        }
    // A model of the first feature set (18 static channels) gets that set: a randomly
    // initialised one (last layer not zero) gives the same field as on a sample built with it.
    SrConfig v1 = c;
    v1.staticChannels = kSrStaticChannelsV1;
    v1.zeroInitLast = false;
    auto v1Model = std::make_shared<SrModel>(SrModel::create(v1, 5));
    const GeometryImage hrV1 = makeSrStage(v1Model, up, 1)(lr, up);
    EXPECT_EQ(hrV1.data, v1Model->predict(srSample(srStaticFeatures(up, kSrStaticChannelsV1), lr)));
    SrConfig wrong = c;
    wrong.staticChannels = 20;  // neither feature set
    EXPECT_THROW(makeSrStage(std::make_shared<SrModel>(SrModel::create(wrong, 1)), up), ModelError);
    wrong = c;
    wrong.channels = 25;  // not three per sample
    EXPECT_THROW(makeSrStage(std::make_shared<SrModel>(SrModel::create(wrong, 1)), up), ModelError);
    wrong = c;
    wrong.lrWidth = wrong.lrHeight = 8;
    EXPECT_THROW(makeSrStage(std::make_shared<SrModel>(SrModel::create(wrong, 1)), up), ModelError);
    EXPECT_THROW(makeSrStage(nullptr, up), ModelError);
}

TEST(SrFeatures, GuideTexelsTakeTheExactGuideValues) {
    const Fixture& x = fixture();
    const Upres& up = *x.scene.groom.upres;
    const BoundStrands& G = up.guides();
    SrStaticFeatures f = srStaticFeatures(up);
    ASSERT_EQ(f.guideTexel.size(), G.count());
    const GridSpec hr = up.options().hr;
    const size_t T = hr.texels();
    std::vector<int> owners(T, 0);
    size_t held = 0;
    for (size_t g = 0; g < G.count(); ++g) {
        const int32_t t = f.guideTexel[g];
        if (t < 0) continue;
        ++held;
        ++owners[size_t(t)];
        EXPECT_EQ(int(G.uvs[g].x * hr.width), t % hr.width) << "guide " << g;
        EXPECT_EQ(int(G.uvs[g].y * hr.height), t / hr.width) << "guide " << g;
        EXPECT_TRUE(up.hrMask()[size_t(t)]);
    }
    EXPECT_GT(held, G.count() / 2);
    for (int n : owners) EXPECT_LE(n, 1);

    // The pipeline's stage: with the frame's guides, their texels hold the exact deformation,
    // every other texel is the network's (here an untrained one: bilinear).
    SrConfig c = SrConfig::preset("small");
    SrConfig shape = srShapeConfig(f);
    c.channels = shape.channels;
    c.staticChannels = shape.staticChannels;
    c.lrWidth = shape.lrWidth;
    c.lrHeight = shape.lrHeight;
    auto model = std::make_shared<SrModel>(SrModel::create(c, 3));
    const int frame = 6;
    const std::vector<Vec3f>& guides = x.frames.guides[frame];
    SrGuideFrame gf;
    gf.positions = &guides;
    gf.head = x.frames.heads[frame];
    GeometryImage lr = up.lrDeformation(guides, gf.head);
    const std::vector<float> exact = encodeField(up.options().fieldMode, G, guides, gf.head);
    const int C = lr.channels;
    auto checkStage = [&](const SuperResolve& sr, const char* what) {
        GeometryImage plain = sr(lr, up), withGuides = sr(lr, up, gf);
        ASSERT_EQ(plain.data.size(), withGuides.data.size());
        std::vector<uint8_t> isGuide(T, 0);
        double changed = 0;
        for (size_t g = 0; g < G.count(); ++g) {
            const int32_t t = f.guideTexel[g];
            if (t < 0) continue;
            isGuide[size_t(t)] = 1;
            for (int ch = 0; ch < C; ++ch) {
                ASSERT_EQ(withGuides.data[size_t(ch) * T + size_t(t)], exact[g * size_t(C) + size_t(ch)]) << what;
                changed = std::max(changed, double(std::abs(plain.data[size_t(ch) * T + size_t(t)] -
                                                             exact[g * size_t(C) + size_t(ch)])));
            }
        }
        EXPECT_GT(changed, 1e-4) << what << ": the frame moves the guides off the bilinear field";
        for (size_t t = 0; t < T; ++t)
            if (!isGuide[t])
                for (int ch = 0; ch < C; ++ch)
                    ASSERT_EQ(withGuides.data[size_t(ch) * T + t], plain.data[size_t(ch) * T + t]) << what;
    };
    checkStage(makeSrStage(model, up, 1), "same samples");
    SrConfig fewer = c;
    fewer.channels = 3 * 4;  // resampled along the strand: guide values still exact
    checkStage(makeSrStage(std::make_shared<SrModel>(SrModel::create(fewer, 1)), up, 1), "resampled");
    // exactGuides = false: the network's field everywhere.
    SuperResolve off = makeSrStage(model, up, 1, GuideValues::Off);
    EXPECT_EQ(off(lr, up, gf).data, off(lr, up).data);
    // AtRoot: the field sampled at a guide's root is the guide's deformation (guides whose
    // stencil holds no other guide's texel; those are solved one after the other).
    GeometryImage atRoot = makeSrStage(model, up, 1, GuideValues::AtRoot)(lr, up, gf);
    std::vector<int> holder(T, -1);
    for (size_t g = 0; g < G.count(); ++g)
        if (f.guideTexel[g] >= 0) holder[size_t(f.guideTexel[g])] = int(g);
    size_t checked = 0;
    for (size_t g = 0; g < G.count(); ++g) {
        const int32_t t = f.guideTexel[g];
        if (t < 0) continue;
        const Stencil& st = f.guideStencil[g];
        bool alone = true;
        for (int k = 0; k < st.count; ++k) alone = alone && (st.index[k] == t || holder[size_t(st.index[k])] < 0);
        if (!alone) continue;
        ++checked;
        for (int ch = 0; ch < C; ch += 7) {
            double v = 0;
            for (int k = 0; k < st.count; ++k) v += st.weight[k] * atRoot.data[size_t(ch) * T + size_t(st.index[k])];
            EXPECT_NEAR(v, exact[g * size_t(C) + size_t(ch)], 1e-5) << "guide " << g;
        }
    }
    EXPECT_GT(checked, held / 2);

    // Data samples carry the same guide values (training ignores those texels).
    SrSample s = srSample(up, f, guides, gf.head);
    ASSERT_EQ(s.guideMask.size(), T);
    for (size_t g = 0; g < G.count(); ++g)
        if (f.guideTexel[g] >= 0) {
            EXPECT_EQ(s.guideMask[size_t(f.guideTexel[g])], 1.0f);
            EXPECT_EQ(s.guideValues[size_t(f.guideTexel[g])], exact[g * size_t(C)]);
        }
}

TEST(SrFeatures, DenseFramesPassTheFramesGuidesToTheSrStage) {
    const Fixture& x = fixture();
    const Upres& up = *x.scene.groom.upres;
    const int frame = 4;
    const std::vector<Vec3f>& guides = x.frames.guides[frame];
    int calls = 0;
    SuperResolve spy(SuperResolve::Function([&](const GeometryImage& lr, const Upres& u, const SrGuideFrame* g) {
        ++calls;
        EXPECT_EQ(&u, &up);
        EXPECT_TRUE(g && g->positions);
        if (g && g->positions) {
            EXPECT_EQ(*g->positions, guides);
            const RigidTransform h = x.scene.scene.desc.headMotion.at(frame);
            EXPECT_EQ(g->head.apply(Vec3d(1, 2, 3)).x, h.apply(Vec3d(1, 2, 3)).x);
        }
        return hrFieldImage(u, upsampleBilinear(lr.data, lr.channels, lr.height, lr.width, 2));
    }));
    DenseFrames frames(x.scene.scene.desc, x.scene.groom, nullptr, Method::Sr, spy);
    std::vector<Vec3f> dense = frames.make(frame, guides);
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(dense.size(), up.dense().rest.size());
}

TEST(SrFeatures, DenseFramesCanUseTheGroomInTheOtherFieldMode) {
    const Fixture& x = fixture();
    const GroomSetup& groom = x.scene.groom;
    UpresOptions o = groom.upres->options();
    o.fieldMode = GiMode::Rotation;
    auto rot = std::make_shared<const Upres>(groom.scalp, groom.guides, groom.dense, o);
    const int frame = 5;
    const std::vector<Vec3f>& guides = x.frames.guides[size_t(frame - x.frames.firstFrame)];
    const RigidTransform head = x.scene.scene.desc.headMotion.at(frame);
    DenseFrames own(x.scene.scene.desc, groom, nullptr, Method::Field);
    DenseFrames other(x.scene.scene.desc, groom, nullptr, Method::Field);
    other.setUpres(rot.get());
    std::vector<Vec3f> expected = rot->apply(Method::Field, guides, head);
    lengthProjection(expected, rot->denseOffsets(), rot->denseRestLengths());
    EXPECT_EQ(other.make(frame, guides), expected);
    EXPECT_NE(own.make(frame, guides), expected);
    // The evaluation runs a method on the Upres object it names.
    std::vector<EvalMethod> m = {{"own", Method::Field, {}, nullptr}, {"rotation", Method::Field, {}, rot}};
    std::vector<MethodResult> r = evaluateMethods(x.scene.scene.desc, groom, nullptr, x.frames, m);
    ASSERT_EQ(r.size(), 2u);
    EXPECT_NE(r[0].error.mean, r[1].error.mean);
    // An Upres object of other strands (the guides as the dense set) does not fit.
    const Upres guidesOnly(groom.scalp, groom.guides, groom.guides, o);
    ASSERT_NE(guidesOnly.denseCount(), groom.upres->denseCount());
    EXPECT_THROW(other.setUpres(&guidesOnly), ValueError);
    other.setUpres(nullptr);  // back to the groom's own
    EXPECT_EQ(other.make(frame, guides), own.make(frame, guides));
}
