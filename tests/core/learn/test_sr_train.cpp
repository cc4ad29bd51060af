// SPDX-License-Identifier: GPL-3.0-or-later
// SR training: learns beyond bilinear, masked loss, determinism, checkpoints and resume.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/learn/sr_dataset.h"
#include "core/learn/sr_train.h"
#include "tests/core/learn/sr_train_test_util.h"

using namespace hairsr;
using namespace hairsr::test;

namespace {

TrainOptions quickOptions(int steps) {
    TrainOptions o;
    o.steps = steps;
    o.batch = 4;
    o.patch = 0;
    o.learningRate = 3e-3;
    o.threads = 1;
    o.seed = 42;
    o.validateEvery = 0;
    return o;
}

/// Cancels once `at` steps have been reported.
class CancelAt : public Progress {
public:
    explicit CancelAt(int at) : mAt(at) {}
    void report(const std::string& stage, int64_t done, int64_t total) override {
        EXPECT_EQ(stage, "train");
        last = done;
        if (done >= mAt) requestCancel();
    }
    int64_t last = 0;

private:
    int mAt;
};

}  // namespace

TEST(SrTrain, BeatsBilinearOnHeldOutDataWithinSeconds) {
    SrDataset train = syntheticSet(0, 8), val = syntheticSet(100, 4);
    TrainOptions o = quickOptions(150);
    o.validateEvery = 50;
    const std::string model = tempPath("learned.hsrm");
    TrainReport r = trainSrModel(tinyConfig(), train, &val, o, model);
    ASSERT_EQ(r.trainLoss.size(), 150u);
    ASSERT_EQ(r.valSteps, (std::vector<int>{50, 100, 150}));
    EXPECT_GT(r.baselineValRms, 0);
    // The untrained model equals bilinear (zero last layer); training must clearly beat it.
    EXPECT_LT(r.valRms.back(), 0.5 * r.baselineValRms)
        << "val " << r.valRms.back() << " baseline " << r.baselineValRms;
    EXPECT_LT(r.trainLoss.back(), r.trainLoss.front());
    // The file holds the trained model with its normalisation, and it checks its inputs.
    SrModel m = SrModel::load(model, train.shapeConfig());
    EXPECT_EQ(m.config().mean.size(), 6u);
    SrError e = evaluateSrModel(m, val);
    // keepBest (the default): the file holds the best-validated weights.
    const double best = *std::min_element(r.valRms.begin(), r.valRms.end());
    EXPECT_EQ(r.keptValRms, best);
    EXPECT_NEAR(e.rms, best, 1e-6 * r.baselineValRms + 1e-9);
    EXPECT_EQ(m.config().trainedSteps, 150);
    EXPECT_EQ(m.config().weightsStep, r.keptStep);
    EXPECT_NEAR(e.baselineRms, r.baselineValRms, 1e-9);
    std::filesystem::remove(model);
}

namespace {
/// The synthetic problem at "groom length" L: deformations and the detail channel times L, and
/// a 4th static channel holding L (the length unit).
SrSample scaledSample(uint64_t index, float L) {
    SrSample s = syntheticSample(index);
    for (float& v : s.lr) v *= L;
    for (float& v : s.hr) v *= L;
    const size_t hw = s.mask.size();
    for (size_t t = 0; t < hw; ++t) s.stat[t] *= L;
    s.stat.insert(s.stat.end(), hw, L);
    s.staticChannels = 4;
    return s;
}
}  // namespace

TEST(SrTrain, LengthUnitsLearnShortAndLongGroomsAlike) {
    // Half the grooms 2 cm, half 60 cm: in metres the loss is all the long ones'; in length
    // units both are the same problem.
    SrDataset train, shortVal, longVal;
    for (int i = 0; i < 8; ++i) train.append(scaledSample(uint64_t(i), i % 2 ? 0.6f : 0.02f));
    for (int i = 0; i < 4; ++i) {
        shortVal.append(scaledSample(uint64_t(100 + i), 0.02f));
        longVal.append(scaledSample(uint64_t(200 + i), 0.6f));
    }
    SrConfig metres = tinyConfig();
    metres.staticChannels = 4;
    SrConfig units = metres;
    units.unitChannel = 3;
    units.lengthChannels = {0};
    const TrainOptions o = quickOptions(150);
    trainSrModel(metres, train, nullptr, o, tempPath("metres.hsrm"));
    trainSrModel(units, train, nullptr, o, tempPath("units.hsrm"));
    auto ratio = [](const std::string& file, const SrDataset& d) {
        const SrError e = evaluateSrModel(SrModel::load(file), d);
        return e.rms / e.baselineRms;
    };
    const double mShort = ratio(tempPath("metres.hsrm"), shortVal), uShort = ratio(tempPath("units.hsrm"), shortVal);
    const double mLong = ratio(tempPath("metres.hsrm"), longVal), uLong = ratio(tempPath("units.hsrm"), longVal);
    std::printf("val RMS / bilinear: metres short %.3f long %.3f; length units short %.3f long %.3f\n", mShort, mLong,
                uShort, uLong);
    EXPECT_EQ(SrModel::load(tempPath("units.hsrm")).config().unitChannel, 3);
    EXPECT_LT(uShort, 0.5);
    EXPECT_LT(uLong, 0.5);
    EXPECT_LT(uShort, mShort);
    std::filesystem::remove(tempPath("metres.hsrm"));
    std::filesystem::remove(tempPath("units.hsrm"));
}

TEST(SrTrain, MaskedLossIgnoresTexelsOutsideTheChart) {
    SrDataset a = syntheticSet(0, 4), b, c;
    for (size_t i = 0; i < a.size(); ++i) {
        SrSample s = a.get(i), t = a.get(i);
        for (size_t k = 0; k < s.mask.size(); ++k)
            if (s.mask[k] == 0)
                for (int ch = 0; ch < 6; ++ch) s.hr[ch * s.mask.size() + k] = 1e3f;  // garbage outside
        b.append(s);
        const size_t inside = 8 * 16 + 8;  // the chart centre
        ASSERT_EQ(t.mask[inside], 1.0f);
        t.hr[inside] += 0.05f;
        c.append(t);
    }
    SrConfig cfg = tinyConfig();
    a.computeNormalisation(cfg);  // the same normalisation for all three runs
    TrainOptions o = quickOptions(5);
    TrainReport ra = trainSrModel(cfg, a, nullptr, o, tempPath("mask_a.hsrm"));
    TrainReport rb = trainSrModel(cfg, b, nullptr, o, tempPath("mask_b.hsrm"));
    TrainReport rc = trainSrModel(cfg, c, nullptr, o, tempPath("mask_c.hsrm"));
    EXPECT_EQ(ra.trainLoss, rb.trainLoss);
    EXPECT_EQ(SrModel::load(tempPath("mask_a.hsrm")).parameters(),
              SrModel::load(tempPath("mask_b.hsrm")).parameters());
    EXPECT_NE(ra.trainLoss, rc.trainLoss);  // a texel inside does count
    EXPECT_EQ(evaluateSrModel(SrModel::load(tempPath("mask_a.hsrm")), a).rms,
              evaluateSrModel(SrModel::load(tempPath("mask_a.hsrm")), b).rms);
    for (const char* n : {"mask_a.hsrm", "mask_b.hsrm", "mask_c.hsrm"}) std::filesystem::remove(tempPath(n));
}

TEST(SrTrain, SameSeedSameWeightsOtherSeedOtherWeights) {
    SrDataset train = syntheticSet(0, 6);
    TrainOptions o = quickOptions(8);
    o.patch = 8;  // random crops exercise the data-order generator too
    SrConfig cfg = tinyConfig();
    trainSrModel(cfg, train, nullptr, o, tempPath("det1.hsrm"));
    trainSrModel(cfg, train, nullptr, o, tempPath("det2.hsrm"));
    o.seed = 43;
    trainSrModel(cfg, train, nullptr, o, tempPath("det3.hsrm"));
    auto p1 = SrModel::load(tempPath("det1.hsrm")).parameters();
    EXPECT_EQ(p1, SrModel::load(tempPath("det2.hsrm")).parameters());
    EXPECT_NE(p1, SrModel::load(tempPath("det3.hsrm")).parameters());
    for (const char* n : {"det1.hsrm", "det2.hsrm", "det3.hsrm"}) std::filesystem::remove(tempPath(n));
}

TEST(SrTrain, ResumeFromACheckpointContinuesIdentically) {
    SrDataset train = syntheticSet(0, 6), val = syntheticSet(50, 2);
    SrConfig cfg = tinyConfig();
    TrainOptions o = quickOptions(20);
    o.patch = 8;
    o.validateEvery = 5;
    o.checkpointEvery = 7;
    const std::filesystem::path dir = tempPath("ckpt_dir");
    std::filesystem::remove_all(dir);
    TrainReport straight = trainSrModel(cfg, train, &val, o, tempPath("straight.hsrm"));

    o.checkpointDir = dir;
    CancelAt cancel(12);  // between two periodic checkpoints: the cancel writes one
    EXPECT_THROW(trainSrModel(cfg, train, &val, o, tempPath("resumed.hsrm"), &cancel), Cancelled);
    EXPECT_EQ(cancel.last, 12);
    EXPECT_TRUE(std::filesystem::exists(dir / "checkpoint.hsrc"));
    EXPECT_FALSE(std::filesystem::exists(tempPath("resumed.hsrm")));

    o.resume = true;
    TrainReport resumed = trainSrModel(cfg, train, &val, o, tempPath("resumed.hsrm"));
    EXPECT_EQ(resumed.startStep, 12);
    EXPECT_EQ(resumed.steps, 20);
    EXPECT_EQ(resumed.trainLoss, straight.trainLoss);
    EXPECT_EQ(resumed.valRms, straight.valRms);
    EXPECT_EQ(SrModel::load(tempPath("resumed.hsrm")).parameters(),
              SrModel::load(tempPath("straight.hsrm")).parameters());

    // A resume with a different setup is refused, naming the option.
    o.learningRate = 1e-2;
    try {
        trainSrModel(cfg, train, &val, o, tempPath("resumed.hsrm"));
        FAIL() << "no ModelError";
    } catch (const ModelError& e) {
        EXPECT_NE(std::string(e.what()).find("learning_rate"), std::string::npos) << e.what();
    }
    std::filesystem::remove_all(dir);
    std::filesystem::remove(tempPath("straight.hsrm"));
    std::filesystem::remove(tempPath("resumed.hsrm"));
}

TEST(SrTrain, SchedulesAndLossLog) {
    SrDataset train = syntheticSet(0, 2);
    TrainOptions o = quickOptions(10);
    o.warmupSteps = 2;
    TrainReport r = trainSrModel(tinyConfig(), train, nullptr, o, {});
    ASSERT_EQ(r.learningRate.size(), 10u);
    EXPECT_DOUBLE_EQ(r.learningRate[0], 0.5 * o.learningRate);
    EXPECT_DOUBLE_EQ(r.learningRate[2], o.learningRate);
    for (size_t i = 3; i < 10; ++i) EXPECT_LT(r.learningRate[i], r.learningRate[i - 1]);
    EXPECT_GE(r.learningRate.back(), 0.01 * o.learningRate);
    o.schedule = "step";
    o.warmupSteps = 0;
    r = trainSrModel(tinyConfig(), train, nullptr, o, {});
    EXPECT_DOUBLE_EQ(r.learningRate[4], o.learningRate);
    EXPECT_DOUBLE_EQ(r.learningRate[5], 0.1 * o.learningRate);
    EXPECT_DOUBLE_EQ(r.learningRate[9], 0.01 * o.learningRate);
    TrainOptions a = quickOptions(40);
    a.warmupSteps = -1;  // automatic: steps / 20 = 2
    TrainReport ra = trainSrModel(tinyConfig(), train, nullptr, a, {});
    EXPECT_DOUBLE_EQ(ra.learningRate[0], 0.5 * a.learningRate);
    EXPECT_DOUBLE_EQ(ra.learningRate[1], a.learningRate);
    a.warmupSteps = 40;
    EXPECT_THROW(trainSrModel(tinyConfig(), train, nullptr, a, {}), ValueError);

    r.valSteps = {10};
    r.valRms = {0.5};
    const std::string csv = tempPath("loss.csv");
    writeLossCsv(csv, r);
    std::ifstream in(csv);
    std::string line;
    int lines = 0;
    std::getline(in, line);
    EXPECT_EQ(line, "step,train_loss,learning_rate,val_rms,kept");
    std::string last;
    while (std::getline(in, line)) {
        ++lines;
        last = line;
    }
    EXPECT_EQ(lines, 10);
    EXPECT_EQ(last.substr(last.size() - 6), ",0.5,1");  // keptStep = 10: the last
    std::filesystem::remove(csv);
}

TEST(SrTrain, BadOptionsAndDataAreClearErrors) {
    SrDataset train = syntheticSet(0, 2), empty;
    TrainOptions o = quickOptions(2);
    EXPECT_THROW(trainSrModel(tinyConfig(), empty, nullptr, o, {}), ValueError);
    o.patch = 7;  // not a multiple of the factor
    EXPECT_THROW(trainSrModel(tinyConfig(), train, nullptr, o, {}), ValueError);
    o.patch = 64;  // larger than the 16 x 16 image
    EXPECT_THROW(trainSrModel(tinyConfig(), train, nullptr, o, {}), ValueError);
    o = quickOptions(2);
    o.schedule = "linear";
    EXPECT_THROW(trainSrModel(tinyConfig(), train, nullptr, o, {}), ValueError);
    o = quickOptions(2);
    o.learningRate = -1;
    EXPECT_THROW(trainSrModel(tinyConfig(), train, nullptr, o, {}), ValueError);
    o = quickOptions(2);
    o.resume = true;  // without a folder
    EXPECT_THROW(trainSrModel(tinyConfig(), train, nullptr, o, {}), ValueError);
    o = quickOptions(2);
    SrConfig cfg = tinyConfig(4);  // the data is x2
    EXPECT_THROW(trainSrModel(cfg, train, nullptr, o, {}), ModelError);
    SrDataset other = syntheticSet(0, 1, 8, 8, 4);
    EXPECT_THROW(trainSrModel(tinyConfig(), train, &other, o, {}), ModelError);
    o.learningRate = 1e30;  // diverges: a ValueError naming the step, never NaN weights
    EXPECT_THROW(trainSrModel(tinyConfig(), train, nullptr, o, {}), ValueError);
}

namespace {

/// A briefly trained tiny model on the synthetic problem, as a file (shared by the tests below).
const std::string& trainedTiny() {
    static const std::string file = [] {
        SrDataset train = syntheticSet(0, 8);
        TrainOptions o = quickOptions(60);
        const std::string f = tempPath("init_base.hsrm");
        trainSrModel(tinyConfig(), train, nullptr, o, f);
        return f;
    }();
    return file;
}

}  // namespace

TEST(SrTrain, FineTuningStartsAtTheInitialModel) {
    SrDataset train = syntheticSet(200, 8), val = syntheticSet(100, 4);
    SrModel base = SrModel::load(trainedTiny());
    const double baseRms = evaluateSrModel(base, val).rms;
    TrainOptions o = quickOptions(20);
    o.validateEvery = 10;
    o.init = trainedTiny();
    TrainReport tuned = trainSrModel(tinyConfig(), train, &val, o, tempPath("tuned.hsrm"));
    ASSERT_EQ(tuned.valSteps, (std::vector<int>{0, 10, 20}));
    // The first validation is the loaded model's: the weights and normalisation were taken over.
    EXPECT_NEAR(tuned.valRms[0], baseRms, 1e-6 * baseRms);
    EXPECT_LT(tuned.valRms[0], 0.9 * tuned.baselineValRms);  // it is a trained model, not bilinear
    EXPECT_EQ(tuned.config.mean, base.config().mean);
    EXPECT_EQ(tuned.config.staticScale, base.config().staticScale);
    // From scratch the same run starts at the bilinear baseline with a larger training loss.
    o.init.clear();
    TrainReport fresh = trainSrModel(tinyConfig(), train, &val, o, {});
    EXPECT_EQ(fresh.valSteps.front(), 10);
    EXPECT_LT(tuned.trainLoss.front(), 0.5 * fresh.trainLoss.front());
    // The loss log has the step-0 row.
    writeLossCsv(tempPath("tuned.csv"), tuned);
    std::ifstream in(tempPath("tuned.csv"));
    std::string header, first;
    std::getline(in, header);
    std::getline(in, first);
    EXPECT_EQ(first.rfind("0,,,", 0), 0u) << first;
    std::filesystem::remove(tempPath("tuned.hsrm"));
    std::filesystem::remove(tempPath("tuned.csv"));
}

TEST(SrTrain, AnInitialModelOfAnotherShapeIsAClearError) {
    SrDataset train = syntheticSet(0, 2);
    TrainOptions o = quickOptions(2);
    o.init = trainedTiny();
    SrConfig wider = tinyConfig();
    wider.features = 12;
    try {
        trainSrModel(wider, train, nullptr, o, {});
        FAIL() << "no ModelError";
    } catch (const ModelError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("features: init model 8, config 12"), std::string::npos) << m;
        EXPECT_NE(m.find("init_base.hsrm"), std::string::npos) << m;
    }
    SrDataset x4 = syntheticSet(0, 2, 8, 8, 4);  // the init model is x2
    try {
        trainSrModel(tinyConfig(4), x4, nullptr, o, {});
        FAIL() << "no ModelError";
    } catch (const ModelError& e) {
        EXPECT_NE(std::string(e.what()).find("factor"), std::string::npos) << e.what();
    }
    o.init = tempPath("no_such_model.hsrm");
    EXPECT_THROW(trainSrModel(tinyConfig(), train, nullptr, o, {}), IoError);
}

TEST(SrTrain, KeepBestWritesTheBestValidatedWeights) {
    // Fine-tuning with a far too large constant learning rate on other data only makes the
    // validation worse: keepBest writes the initial weights back, keepLast the damaged ones.
    SrDataset train = syntheticSet(300, 2), val = syntheticSet(100, 4);
    TrainOptions o = quickOptions(12);
    o.learningRate = 0.05;
    o.schedule = "constant";
    o.warmupSteps = 0;
    o.validateEvery = 4;
    o.init = trainedTiny();
    TrainReport best = trainSrModel(tinyConfig(), train, &val, o, tempPath("best.hsrm"));
    ASSERT_EQ(best.valSteps, (std::vector<int>{0, 4, 8, 12}));
    ASSERT_GT(best.valRms.back(), best.valRms.front());  // the setup does what it says
    const size_t arg = size_t(std::min_element(best.valRms.begin(), best.valRms.end()) - best.valRms.begin());
    EXPECT_EQ(best.keptStep, best.valSteps[arg]);
    EXPECT_EQ(best.keptValRms, best.valRms[arg]);
    SrModel kept = SrModel::load(tempPath("best.hsrm"));
    EXPECT_NEAR(evaluateSrModel(kept, val).rms, best.keptValRms, 1e-6 * best.keptValRms);
    EXPECT_EQ(kept.config().weightsStep, best.keptStep);
    EXPECT_EQ(kept.config().trainedSteps, 12);
    if (best.keptStep == 0) EXPECT_EQ(kept.parameters(), SrModel::load(trainedTiny()).parameters());

    o.keepBest = false;
    TrainReport last = trainSrModel(tinyConfig(), train, &val, o, tempPath("last.hsrm"));
    EXPECT_EQ(last.valRms, best.valRms);  // keepBest does not change the training itself
    EXPECT_EQ(last.keptStep, 12);
    SrModel l = SrModel::load(tempPath("last.hsrm"));
    EXPECT_NEAR(evaluateSrModel(l, val).rms, best.valRms.back(), 1e-6 * best.valRms.back());
    EXPECT_NE(l.parameters(), kept.parameters());
    writeLossCsv(tempPath("best.csv"), best);
    std::ifstream in(tempPath("best.csv"));
    std::string line;
    int keptRows = 0;
    while (std::getline(in, line))
        if (line.size() > 2 && line.substr(line.size() - 2) == ",1") ++keptRows;
    EXPECT_EQ(keptRows, 1);
    for (const char* n : {"best.hsrm", "last.hsrm", "best.csv"}) std::filesystem::remove(tempPath(n));
}
