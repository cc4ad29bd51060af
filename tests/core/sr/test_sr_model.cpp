// SPDX-License-Identifier: GPL-3.0-or-later
// SR network: shapes, parameter count, residual formulation, guide texels, model files.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "core/base/error.h"
#include "core/sr/sr_model.h"
#include "sr_test_util.h"

using namespace hairsr;
using namespace hairsr::test;

namespace {

// Closed-form parameter count of the architecture documented in sr_net.h.
int64_t expectedParameters(const SrConfig& c) {
    auto conv = [](int64_t in, int64_t out) { return 9 * in * out + out; };
    const int64_t F = c.features;
    int64_t n = conv(c.channels, F) + 2 * c.blocks * conv(F, F);
    n += (c.factor == 4 ? 2 : 1) * conv(F, 4 * F);
    for (int t = 0; t < c.tailConvs; ++t)
        n += conv(t == 0 ? F + c.staticChannels + c.channels : F, t + 1 == c.tailConvs ? c.channels : F);
    return n;
}

void expectNear(const std::vector<float>& a, const std::vector<float>& b, float tol) {
    ASSERT_EQ(a.size(), b.size());
    float worst = 0;
    for (size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
    EXPECT_LE(worst, tol);
}

}  // namespace

TEST(SrModel, OutputShapesForX2AndX4AndConfigurableSize) {
    for (int factor : {2, 4})
        for (int features : {4, 12})
            for (int blocks : {0, 2})
                for (int tail : {1, 3}) {
                    SrConfig c = tinyConfig(factor);
                    c.features = features;
                    c.blocks = blocks;
                    c.tailConvs = tail;
                    c.zeroInitLast = false;
                    SrModel m = SrModel::create(c, 3);
                    EXPECT_EQ(m.parameterCount(), expectedParameters(c));
                    SrSample s = syntheticSample(1, 5, 7, factor);
                    std::vector<float> out = m.predict(s);
                    ASSERT_EQ(out.size(), size_t(6) * 5 * factor * 7 * factor);
                    for (float v : out) ASSERT_TRUE(std::isfinite(v));
                }
}

TEST(SrModel, WorksWithoutStaticChannels) {
    SrConfig c = tinyConfig(2);
    c.staticChannels = 0;
    c.zeroInitLast = false;
    SrModel m = SrModel::create(c, 2);
    EXPECT_EQ(m.parameterCount(), expectedParameters(c));
    SrSample s = syntheticSample(1);
    s.staticChannels = 0;
    s.stat.clear();
    EXPECT_EQ(m.predict(s).size(), size_t(6) * 16 * 16);
    EXPECT_THROW(m.predict(syntheticSample(1)), ModelError);  // 3 static channels given
}

TEST(SrModel, ZeroLastLayerGivesExactlyTheUpsampledInput) {
    SrConfig c = tinyConfig(4);
    c.zeroInitLast = true;
    // A non-trivial normalisation must not change that (the residual is scaled, up() is not).
    c.mean = {0.1f, -0.2f, 0.3f, 0, 0, 1};
    c.scale = {0.5f, 2, 1, 1, 3, 0.1f};
    c.staticMean = {0, 0.5f, 0.5f};
    c.staticScale = {1, 0.3f, 0.3f};
    SrModel m = SrModel::create(c, 7);
    SrSample s = syntheticSample(2, 6, 5, 4);
    expectNear(m.predict(s), upsampleBilinear(s.lr, 6, 6, 5, 4), 1e-6f);

    // Without the zero layer the output is not the bilinear image (this test can fail).
    c.zeroInitLast = false;
    SrModel r = SrModel::create(c, 7);
    std::vector<float> a = r.predict(s), b = upsampleBilinear(s.lr, 6, 6, 5, 4);
    double diff = 0;
    for (size_t i = 0; i < a.size(); ++i) diff = std::max(diff, double(std::abs(a[i] - b[i])));
    EXPECT_GT(diff, 1e-3);
}

TEST(SrModel, UpsampleBilinearKeepsConstantsAndLinearFieldsInside) {
    const int h = 4, w = 6, f = 2;
    std::vector<float> src(size_t(2) * h * w);
    for (int i = 0; i < h; ++i)
        for (int j = 0; j < w; ++j) {
            src[size_t(i) * w + j] = 3.5f;
            src[size_t(h * w) + size_t(i) * w + j] = 2.0f * j - 1.0f * i;  // linear in texel index
        }
    std::vector<float> up = upsampleBilinear(src, 2, h, w, f);
    const int H = h * f, W = w * f;
    for (int i = 0; i < H; ++i)
        for (int j = 0; j < W; ++j) {
            EXPECT_FLOAT_EQ(up[size_t(i) * W + j], 3.5f);
            // Interior destination texels (not clamped) reproduce the linear field exactly.
            if (i >= 1 && i < H - 1 && j >= 1 && j < W - 1) {
                const float x = (j + 0.5f) / f - 0.5f, y = (i + 0.5f) / f - 0.5f;
                EXPECT_NEAR(up[size_t(H * W) + size_t(i) * W + j], 2.0f * x - y, 1e-5f);
            }
        }
    EXPECT_THROW(upsampleBilinear(src, 3, h, w, f), ValueError);
}

TEST(SrModel, GuideTexelsTakeTheExactGuideValues) {
    SrConfig c = tinyConfig(2);
    c.zeroInitLast = false;
    SrModel m = SrModel::create(c, 5);
    SrSample s = syntheticSample(3);
    const size_t hw = size_t(s.hrH()) * s.hrW();
    s.guideMask.assign(hw, 0.0f);
    s.guideValues.assign(6 * hw, 0.0f);
    for (size_t k = 0; k < hw; k += 5) {
        s.guideMask[k] = 1;
        for (int c2 = 0; c2 < 6; ++c2) s.guideValues[c2 * hw + k] = 0.123f * float(c2) - float(k) * 1e-3f;
    }
    std::vector<float> out = m.predict(s);
    int others = 0;
    for (size_t k = 0; k < hw; ++k)
        for (int c2 = 0; c2 < 6; ++c2) {
            if (s.guideMask[k] > 0) EXPECT_EQ(out[c2 * hw + k], s.guideValues[c2 * hw + k]);
            else others += out[c2 * hw + k] != s.guideValues[c2 * hw + k];
        }
    EXPECT_GT(others, 0);
}

TEST(SrModel, BatchedAndThreadedPredictionsMatchSingleOnes) {
    SrConfig c = tinyConfig(2);
    c.zeroInitLast = false;
    SrModel m = SrModel::create(c, 11);
    std::vector<SrSample> s;
    for (int i = 0; i < 5; ++i) s.push_back(syntheticSample(10 + i));
    std::vector<const SrSample*> ptr;
    for (auto& x : s) ptr.push_back(&x);
    m.setBatchSize(3);
    m.setThreads(2);
    std::vector<std::vector<float>> out;
    m.predict(ptr, out);
    ASSERT_EQ(out.size(), 5u);
    m.setBatchSize(1);
    m.setThreads(1);
    for (int i = 0; i < 5; ++i) expectNear(out[i], m.predict(s[i]), 1e-5f);
    EXPECT_THROW(m.setBatchSize(0), ValueError);
    EXPECT_THROW(m.setThreads(-1), ValueError);
}

TEST(SrModel, SaveLoadRoundTripGivesIdenticalPredictions) {
    SrConfig c = tinyConfig(4);
    c.zeroInitLast = false;
    c.mean = {1, 2, 3, 4, 5, 6};
    c.scale = {1, 1, 2, 2, 3, 3};
    c.lrWidth = 8;
    c.lrHeight = 8;
    SrModel m = SrModel::create(c, 9);
    const std::string f = tempPath("roundtrip.hsrm");
    m.save(f);
    SrModel r = SrModel::load(f);
    EXPECT_EQ(r.config().toJson(), m.config().toJson());
    EXPECT_EQ(r.parameters(), m.parameters());
    SrSample s = syntheticSample(4, 8, 8, 4);
    EXPECT_EQ(r.predict(s), m.predict(s));
    std::filesystem::remove(f);
}

TEST(SrModel, ConfigMismatchIsAModelErrorThatSaysWhatDiffers) {
    SrConfig c = tinyConfig(2);
    c.lrWidth = 8;
    c.lrHeight = 8;
    SrModel m = SrModel::create(c);
    const std::string f = tempPath("mismatch.hsrm");
    m.save(f);
    SrConfig want = c;
    EXPECT_NO_THROW(SrModel::load(f, want));
    // The field mode: a model of one mode never serves data of the other.
    {
        SrConfig rot = c;
        rot.field = "rotation";
        const std::string fr = tempPath("mismatch_rot.hsrm");
        SrModel::create(rot).save(fr);
        EXPECT_EQ(SrModel::load(fr).config().field, "rotation");
        SrConfig disp = want;
        disp.field = "displacement";
        try {
            SrModel::load(fr, disp);
            FAIL() << "no ModelError";
        } catch (const ModelError& e) {
            EXPECT_NE(std::string(e.what()).find("field: model rotation, data displacement"), std::string::npos)
                << e.what();
        }
        std::filesystem::remove(fr);
        rot.field = "twist";
        EXPECT_THROW(rot.validate(), ValueError);
    }
    want.channels = 9;
    want.factor = 4;
    try {
        SrModel::load(f, want);
        FAIL() << "no ModelError";
    } catch (const ModelError& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("channels: model 6, data 9"), std::string::npos) << msg;
        EXPECT_NE(msg.find("factor: model 2, data 4"), std::string::npos) << msg;
        EXPECT_NE(msg.find("mismatch.hsrm"), std::string::npos) << msg;
    }
    // Samples that do not fit: other grid, other channel count, other factor.
    EXPECT_THROW(m.predict(syntheticSample(1, 8, 9, 2)), ModelError);
    SrSample s = syntheticSample(1, 8, 8, 4);
    try {
        m.predict(s);
        FAIL() << "no ModelError";
    } catch (const ModelError& e) {
        EXPECT_NE(std::string(e.what()).find("factor"), std::string::npos) << e.what();
    }
    // A sample whose arrays do not match its dimensions is a ValueError.
    SrSample bad = syntheticSample(1);
    bad.lr.pop_back();
    EXPECT_THROW(m.predict(bad), ValueError);
    bad = syntheticSample(1);
    bad.lr[3] = std::nanf("");
    EXPECT_THROW(m.predict(bad), ValueError);
    std::filesystem::remove(f);
}

TEST(SrModel, BrokenModelFilesAreClearErrors) {
    EXPECT_THROW(SrModel::load(tempPath("does_not_exist.hsrm")), IoError);
    const std::string f = tempPath("broken.hsrm");
    { std::ofstream(f) << "this is not a model"; }
    EXPECT_THROW(SrModel::load(f), ModelError);

    SrModel m = SrModel::create(tinyConfig());
    m.save(f);
    std::string bytes;
    {
        std::ifstream in(f, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    auto writeBytes = [&](const std::string& b) { std::ofstream(f, std::ios::binary) << b; };
    writeBytes(bytes.substr(0, bytes.size() - 100));  // truncated weights
    EXPECT_THROW(SrModel::load(f), ModelError);

    std::string v = bytes;
    const size_t at = v.find("\"version\":1");
    ASSERT_NE(at, std::string::npos);
    v[at + 10] = '7';
    writeBytes(v);
    try {
        SrModel::load(f);
        FAIL() << "no ModelError";
    } catch (const ModelError& e) {
        EXPECT_NE(std::string(e.what()).find("version 7"), std::string::npos) << e.what();
    }

    // Config claims more features than the weights have: a ModelError, not a crash.
    std::string w = bytes;
    const size_t ft = w.find("\"features\":8");
    ASSERT_NE(ft, std::string::npos);
    w[ft + 11] = '9';
    writeBytes(w);
    EXPECT_THROW(SrModel::load(f), ModelError);
    std::filesystem::remove(f);
}

TEST(SrConfig, ValidateNamesTheFieldAndPresetsDiffer) {
    SrConfig c = tinyConfig();
    EXPECT_NO_THROW(c.validate());
    c.factor = 3;
    EXPECT_THROW(c.validate(), ValueError);
    c = tinyConfig();
    c.features = 0;
    try {
        c.validate();
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("features"), std::string::npos);
    }
    c = tinyConfig();
    c.scale = {1, 1, 0, 1, 1, 1};
    c.mean = {0, 0, 0, 0, 0, 0};
    EXPECT_THROW(c.validate(), ValueError);
    c = tinyConfig();
    c.mean = {0, 0};
    c.scale = {1, 1};
    EXPECT_THROW(c.validate(), ValueError);
    EXPECT_THROW(SrModel::create(c), ValueError);
    EXPECT_THROW(SrConfig::preset("huge"), ValueError);
    SrConfig s = SrConfig::preset("small"), d = SrConfig::preset("default"), l = SrConfig::preset("large");
    EXPECT_LT(s.features, d.features);
    EXPECT_LT(d.features, l.features);
    EXPECT_EQ(d.blocks, 10);
    EXPECT_EQ(d.tailConvs, 4);
    EXPECT_THROW(SrConfig::fromJson("{", "x.json"), FormatError);
    EXPECT_THROW(SrConfig::fromJson("{\"format\":\"other\"}", "x.json"), FormatError);
    SrConfig j = SrConfig::fromJson(tinyConfig().toJson(), "mem");
    EXPECT_EQ(j.toJson(), tinyConfig().toJson());
}

TEST(SrConfig, LengthUnitsValidateAndRoundTrip) {
    SrConfig c = tinyConfig();
    EXPECT_FALSE(c.lengthUnits());
    c.unitChannel = 1;
    c.lengthChannels = {0};
    EXPECT_NO_THROW(c.validate());
    EXPECT_TRUE(c.deformationInLengthUnits());
    c.field = "rotation";
    EXPECT_TRUE(c.lengthUnits());
    EXPECT_FALSE(c.deformationInLengthUnits());  // rotation vectors are in radians
    c.field.clear();
    SrConfig j = SrConfig::fromJson(c.toJson(), "mem");
    EXPECT_EQ(j.unitChannel, 1);
    EXPECT_EQ(j.lengthChannels, std::vector<int>{0});
    auto expectInvalid = [](SrConfig bad, const char* names) {
        try {
            bad.validate();
            ADD_FAILURE() << "accepted";
        } catch (const ValueError& e) {
            EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
        }
    };
    SrConfig bad = c;
    bad.unitChannel = 3;  // 3 static channels: 0..2
    expectInvalid(bad, "unitChannel");
    bad = c;
    bad.lengthChannels = {0, 0};
    expectInvalid(bad, "lengthChannels");
    bad = c;
    bad.lengthChannels = {1};  // the unit channel itself
    expectInvalid(bad, "lengthChannels");
    bad = c;
    bad.unitChannel = -1;
    expectInvalid(bad, "unitChannel is -1");
    // Files written before length units existed read with them off.
    nlohmann::json old = nlohmann::json::parse(tinyConfig().toJson());
    ASSERT_EQ(old.erase("unit_channel") + old.erase("length_channels"), 2u);
    SrConfig o = SrConfig::fromJson(old.dump(), "old.json");
    EXPECT_EQ(o.unitChannel, -1);
    EXPECT_TRUE(o.lengthChannels.empty());
}

TEST(SrModel, LengthUnitsKeepTheBilinearStartAndTheUnitMaps) {
    SrConfig c = tinyConfig(2);
    c.unitChannel = 1;  // the u channel of the synthetic sample: 1/32 .. 31/32, clamped below at 1 mm
    c.lengthChannels = {0};
    c.mean = {0.1f, -0.2f, 0.3f, 0, 0, 1};
    c.scale = {0.5f, 2, 1, 1, 3, 0.1f};
    SrModel m = SrModel::create(c, 7);
    SrSample s = syntheticSample(2, 6, 5, 2);
    expectNear(m.predict(s), upsampleBilinear(s.lr, 6, 6, 5, 2), 1e-6f);
    std::vector<float> hrUnit, lrUnit;
    srUnitMaps(c, s, hrUnit, lrUnit);
    ASSERT_EQ(hrUnit.size(), 12u * 10u);
    ASSERT_EQ(lrUnit.size(), 6u * 5u);
    const size_t hw = 120;
    for (size_t t = 0; t < hw; ++t) EXPECT_EQ(hrUnit[t], std::max(s.stat[hw + t], kSrMinUnitLength));
    // LR texel (row 1, col 2) is the mean of HR texels (2..3, 4..5).
    const float want = (hrUnit[2 * 10 + 4] + hrUnit[2 * 10 + 5] + hrUnit[3 * 10 + 4] + hrUnit[3 * 10 + 5]) / 4;
    EXPECT_FLOAT_EQ(lrUnit[1 * 5 + 2], want);
    SrConfig off = tinyConfig(2);
    srUnitMaps(off, s, hrUnit, lrUnit);
    EXPECT_TRUE(hrUnit.empty() && lrUnit.empty());
}
