// SPDX-License-Identifier: GPL-3.0-or-later
// SR data sets: validation on append, normalisation statistics, HDF5 round trip, bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/base/error.h"
#include "core/learn/sr_dataset.h"
#include "tests/core/learn/sr_train_test_util.h"

using namespace hairsr;
using namespace hairsr::test;

TEST(SrDataset, AppendValidatesShapeAndValues) {
    SrDataset ds;
    ds.append(syntheticSample(1));
    EXPECT_THROW(ds.append(syntheticSample(2, 8, 6)), ValueError);  // other grid
    SrSample s = syntheticSample(3);
    s.hr.clear();
    EXPECT_THROW(ds.append(s), ValueError);  // training needs the target
    s = syntheticSample(3);
    s.stat[5] = INFINITY;
    try {
        ds.append(s);
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("sample 1"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("stat"), std::string::npos) << e.what();
    }
    s = syntheticSample(3);
    s.mask.clear();
    ds.append(s);  // an empty mask means all texels
    EXPECT_EQ(ds.get(1).mask.size(), size_t(16 * 16));
    EXPECT_EQ(ds.get(1).mask[0], 1.0f);
    EXPECT_EQ(ds.size(), 2u);
    SrConfig c = ds.shapeConfig();
    EXPECT_EQ(c.channels, 6);
    EXPECT_EQ(c.staticChannels, 3);
    EXPECT_EQ(c.lrWidth, 8);
}

namespace {
/// One sample: channel 0 LR all 1, HR all 3 inside the mask and 100 outside (ignored); static
/// channel 0 constant `stat0`, channel 1 0/1 alternating.
SrDataset closedFormSet(float stat0) {
    SrSample s;
    s.h = s.w = 2;
    s.factor = 2;
    s.channels = 1;
    s.staticChannels = 2;
    s.lr.assign(4, 1.0f);
    s.hr.assign(16, 3.0f);
    s.mask.assign(16, 1.0f);
    for (int k = 0; k < 4; ++k) {
        s.mask[k] = 0;
        s.hr[k] = 100;
    }
    s.stat.assign(32, stat0);
    for (int k = 0; k < 16; ++k) s.stat[16 + k] = float(k % 2);
    SrDataset ds;
    ds.append(s);
    return ds;
}
}  // namespace

TEST(SrDataset, NormalisationMatchesClosedForm) {
    SrDataset ds = closedFormSet(7.0f);
    SrConfig c = ds.shapeConfig();
    ds.computeNormalisation(c);
    // 4 values of 1 and 12 of 3: mean 2.5, var = (4*2.25 + 12*0.25)/16 = 0.75
    EXPECT_NEAR(c.mean[0], 2.5, 1e-6);
    EXPECT_NEAR(c.scale[0], std::sqrt(0.75), 1e-6);
    EXPECT_NEAR(c.staticMean[0], 7, 1e-6);
    EXPECT_EQ(c.staticScale[0], 1.0f);  // constant channel
    EXPECT_NEAR(c.staticMean[1], 0.5, 1e-6);
    EXPECT_NEAR(c.staticScale[1], 0.5, 1e-6);
    SrDataset empty;
    EXPECT_THROW(empty.computeNormalisation(c), ValueError);
}

TEST(SrDataset, NormalisationInLengthUnitsIsOfTheDividedValues) {
    // The sample above with static channel 0 = 2 everywhere as the unit: deformation 1/2 and
    // 3/2, the length channel 1 halved; the unit channel itself stays as it is.
    SrDataset ds = closedFormSet(2.0f);
    SrConfig c = ds.shapeConfig();
    c.unitChannel = 0;
    c.lengthChannels = {1};
    ds.computeNormalisation(c);
    EXPECT_NEAR(c.mean[0], 1.25, 1e-6);
    EXPECT_NEAR(c.scale[0], std::sqrt(0.75) / 2, 1e-6);
    EXPECT_NEAR(c.staticMean[0], 2, 1e-6);
    EXPECT_NEAR(c.staticMean[1], 0.25, 1e-6);
    EXPECT_NEAR(c.staticScale[1], 0.25, 1e-6);
    // Rotation fields are in radians: only the static length channels are divided.
    c = ds.shapeConfig();
    c.field = "rotation";
    c.unitChannel = 0;
    c.lengthChannels = {1};
    ds.computeNormalisation(c);
    EXPECT_NEAR(c.mean[0], 2.5, 1e-6);
    EXPECT_NEAR(c.staticMean[1], 0.25, 1e-6);
}

TEST(SrDataset, Hdf5RoundTripIsExact) {
    SrDataset ds = syntheticSet(20, 3, 4, 6, 4);
    SrSample g = syntheticSample(30, 4, 6, 4);
    const size_t hw = size_t(g.hrH()) * g.hrW();
    g.guideMask.assign(hw, 0);
    g.guideValues.assign(6 * hw, 0);
    g.guideMask[7] = 1;
    g.guideValues[7] = 0.25f;
    ds.append(g);
    EXPECT_EQ(ds.field(), "displacement");  // the default, and what files without the field read as
    ds.setField("displacement");
    EXPECT_THROW(ds.setField("rotation"), ValueError);  // samples of one field only
    EXPECT_THROW(ds.setField("paper"), ValueError);
    const std::string f = tempPath("dataset.h5");
    ds.save(f);
    SrDataset r = SrDataset::load(f);
    ASSERT_EQ(r.size(), 4u);
    EXPECT_EQ(r.field(), "displacement");
    EXPECT_EQ(r.shapeConfig().field, "displacement");
    {
        SrDataset rot;
        rot.setField("rotation");
        rot.append(syntheticSample(31, 4, 6, 4));
        rot.save(f);
        EXPECT_EQ(SrDataset::load(f).field(), "rotation");
    }
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(r.get(i).lr, ds.get(i).lr);
        EXPECT_EQ(r.get(i).stat, ds.get(i).stat);
        EXPECT_EQ(r.get(i).hr, ds.get(i).hr);
        EXPECT_EQ(r.get(i).mask, ds.get(i).mask);
        EXPECT_EQ(r.get(i).guideMask, ds.get(i).guideMask);
        EXPECT_EQ(r.get(i).guideValues, ds.get(i).guideValues);
        EXPECT_EQ(r.get(i).factor, 4);
    }
    std::filesystem::remove(f);
}

TEST(SrDataset, BadFilesAreClearErrors) {
    EXPECT_THROW(SrDataset::load(tempPath("missing.h5")), IoError);
    const std::string f = tempPath("not_hdf5.h5");
    { std::ofstream(f) << "plain text"; }
    EXPECT_THROW(SrDataset::load(f), FormatError);
    std::filesystem::remove(f);
    EXPECT_THROW(syntheticSet(1, 1).save(tempPath("no_such_dir/x.h5")), IoError);
}
