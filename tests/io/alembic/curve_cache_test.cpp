// SPDX-License-Identifier: GPL-3.0-or-later
// CurveCacheWriter / CurveCacheReader behaviour: reading Alembic's own files exactly as its
// ICurves reader prints them, write/read round trips, repeats and dedup through the curve
// writer, abandoned caches, bad values, malformed files, size limits and bounded memory.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <random>
#include <sstream>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"
#include "tests/io/alembic/h5_walk.h"
#include "tests/io/alembic/test_util.h"

namespace hairsr {
namespace {

using test::fixture;
using test::ScratchDir;

using test::dump;

TEST(CurveCacheReader, ReadsTheAlembicReferenceExactlyAsAlembicDoes) {
    CurveCacheReader r(fixture("ref_curves_hdf5.abc"));
    auto ref = test::loadRefCurves().lines;
    std::vector<std::string> want;
    for (auto& l : ref) {
        if (l.rfind("xform ", 0) == 0 || l.rfind(" ts0 ", 0) == 0) continue;
        if (l.rfind("curves ", 0) == 0) l = l.substr(0, l.find(" topology="));
        want.push_back(l);
    }
    EXPECT_EQ(dump(r), want);
    const CurveCacheInfo& in = r.info();
    EXPECT_EQ(in.maxSamples, (std::vector<int64_t>{0, 3}));
    EXPECT_EQ(in.firstFrame, 1);
    EXPECT_DOUBLE_EQ(in.fps, 24.0);
    EXPECT_EQ(in.description, "reference curves for layout study");
    EXPECT_TRUE(in.hasWidths);
    EXPECT_TRUE(in.hasVelocities);
    StrandSet s = r.frame(2);
    EXPECT_EQ(s.offsets, (std::vector<uint32_t>{0, 4, 9, 15}));
    EXPECT_EQ(s.widths.size(), 15u);
    EXPECT_FLOAT_EQ(s.positions[14].z, 0.3f);
}

TEST(CurveCacheReader, ReadsTheTwelveFrameReference) {
    CurveCacheReader r(fixture("ref_curves_hdf5_12f.abc"));
    ASSERT_EQ(r.info().frames, 12);
    std::vector<Vec3f> p, v;
    for (int j = 0; j < 12; ++j) {
        r.readPositions(j, p);
        r.readVelocities(j, v);  // constant in the file: only .smp0 exists
        ASSERT_EQ(p.size(), 15u);
        EXPECT_EQ(p[7].z, 0.1f * float(j + 1)) << j;
        EXPECT_EQ(v[3], Vec3f(0, 0, 2.4f)) << j;
        EXPECT_DOUBLE_EQ(r.bounds(j).max.z, double(0.1f * float(j + 1)));
    }
    EXPECT_THROW(r.readPositions(12, p), ValueError);
    EXPECT_THROW(r.readPositions(-1, p), ValueError);
}

TEST(CurveCacheReader, ReadsWhatTheWriterWritesRandomData) {
    ScratchDir dir;
    std::mt19937 rng(1234);
    std::uniform_int_distribution<int> count(1, 20);
    std::uniform_real_distribution<float> u(-100.f, 100.f);
    std::vector<int32_t> nv(57);
    size_t points = 0;
    for (auto& n : nv) points += size_t(n = count(rng));
    std::vector<float> widths(points);
    for (auto& w : widths) w = std::abs(u(rng)) * 1e-3f;
    CurveCacheOptions o;
    o.fps = 30;
    o.firstFrame = -5;
    o.xformName = "groom";
    o.curvesName = "strands";
    o.description = "random round trip";
    std::vector<std::vector<Vec3f>> frames(6, std::vector<Vec3f>(points));
    std::vector<Vec3f> given(points);
    for (auto& v : given) v = {u(rng), u(rng), u(rng)};
    {
        CurveCacheWriter w(dir / "rt.abc", nv, widths, o);
        for (int j = 0; j < 6; ++j) {
            for (auto& p : frames[size_t(j)]) p = {u(rng), u(rng), u(rng)};
            w.writeFrame(frames[size_t(j)].data(), j == 4 ? given.data() : nullptr);
        }
        EXPECT_EQ(w.framesWritten(), 6);
        w.finish();
    }
    CurveCacheReader r(dir / "rt.abc");
    const auto& in = r.info();
    EXPECT_EQ(in.curvesPath, "/groom/strands");
    EXPECT_EQ(in.frames, 6);
    EXPECT_EQ(in.firstFrame, -5);
    EXPECT_DOUBLE_EQ(in.fps, 30.0);
    EXPECT_DOUBLE_EQ(in.startTime, -5.0 / 30.0);
    EXPECT_EQ(in.nVertices, nv);
    EXPECT_EQ(in.application, "hairsr");
    EXPECT_EQ(in.description, "random round trip");
    EXPECT_EQ(in.curveType, 1);
    EXPECT_EQ(in.widthScope, "vtx");
    EXPECT_EQ(r.widths(), widths);
    std::vector<Vec3f> p, v;
    for (int j = 0; j < 6; ++j) {
        r.readPositions(j, p);
        EXPECT_EQ(p, frames[size_t(j)]) << j;
        r.readVelocities(j, v);
        ASSERT_EQ(v.size(), points);
        for (size_t i = 0; i < points; ++i) {
            Vec3f want = j == 0 ? Vec3f() : j == 4 ? given[i]
                                          : (frames[size_t(j)][i] - frames[size_t(j - 1)][i]) * 30.f;
            ASSERT_EQ(v[i], want) << "sample " << j << " point " << i;
        }
        Box3d b;
        for (auto& q : frames[size_t(j)]) b.extend(Vec3d(q));
        EXPECT_EQ(r.bounds(j).min, b.min);
        EXPECT_EQ(r.bounds(j).max, b.max);
        StrandSet s = r.frame(j);
        EXPECT_EQ(s.strandCount(), nv.size());
        EXPECT_EQ(s.positions, frames[size_t(j)]);
        EXPECT_EQ(s.widths, widths);
    }
}

TEST(CurveCacheWriter, RepeatedFramesFollowAlembicsChangeIndices) {
    ScratchDir dir;
    const std::vector<Vec3f> A{{0, 0, 0}, {0, 1, 0}}, B{{1, 0, 0}, {1, 1, 0}}, C{{2, 0, 0}, {2, 1, 0}};
    const std::vector<Vec3f> still(2, Vec3f(0, 0, 1));
    auto write = [&](const std::string& name, std::vector<const std::vector<Vec3f>*> seq) {
        CurveCacheWriter w(dir / name, {2}, {}, {});
        for (auto* f : seq) w.writeFrame(f->data(), still.data());
        w.finish();
        return (dir / name).string();
    };
    auto info = [](const std::string& file, const std::string& prop) {
        for (auto& l : test::walkHdf5(file))
            if (l.rfind("A /ABC/hair/dense/.prop/.geom@" + prop + ".info ", 0) == 0)
                return l.substr(l.find(" = ") + 3);
        return std::string("<none>");
    };
    auto exists = [](const std::string& file, const std::string& rel) {
        for (auto& l : test::walkHdf5(file))
            if (l.rfind("D /ABC/hair/dense/.prop/.geom/" + rel + " ", 0) == 0) return true;
        return false;
    };
    // a b b c: the repeat is written as a hard link when c comes
    std::string f = write("abbc.abc", {&A, &B, &B, &C});
    EXPECT_EQ(info(f, "P"), "1002 4 1 ");
    EXPECT_TRUE(test::sameObject(f, "/ABC/hair/dense/.prop/.geom/P.smpi/0002",
                                 "/ABC/hair/dense/.prop/.geom/P.smpi/0001"));
    EXPECT_EQ(info(f, "nVertices"), "347 4 1 ");  // constant, one curve: scalar-like
    EXPECT_EQ(info(f, ".velocities"), "874 4 1 ");
    // a a b b: nothing before the first change, nothing after the last
    f = write("aabb.abc", {&A, &A, &B, &B});
    EXPECT_EQ(info(f, "P"), "874 4 2 2 1 ");
    EXPECT_FALSE(exists(f, "P.smpi/0001"));
    EXPECT_TRUE(exists(f, "P.smpi/0002"));
    EXPECT_FALSE(exists(f, "P.smpi/0003"));
    EXPECT_EQ(info(f, ".selfBnds"), "1645 4 2 2 1 ");
    CurveCacheReader r(f);
    std::vector<Vec3f> p;
    const std::vector<Vec3f>* want[4] = {&A, &A, &B, &B};
    for (int j = 0; j < 4; ++j) {
        r.readPositions(j, p);
        EXPECT_EQ(p, *want[j]) << j;
        EXPECT_EQ(r.bounds(j).min.x, double((*want[j])[0].x));
    }
    // all equal: the constant form, only .smp0
    f = write("aaa.abc", {&A, &A, &A});
    EXPECT_EQ(info(f, "P"), "874 3 1 ");
    EXPECT_FALSE(exists(f, "P.smpi/0001"));
    // a b a: the third sample is a link to the first (archive-wide dedup)
    f = write("aba.abc", {&A, &B, &A});
    EXPECT_TRUE(test::sameObject(f, "/ABC/hair/dense/.prop/.geom/P.smpi/0002",
                                 "/ABC/hair/dense/.prop/.geom/P.smp0"));
}

TEST(CurveCacheWriter, AbandonedCacheLeavesNoFile) {
    ScratchDir dir;
    std::vector<Vec3f> p(6, Vec3f(1, 2, 3));
    {
        CurveCacheWriter w(dir / "gone.abc", {3, 3}, {}, {});
        w.writeFrame(p.data());
        w.writeFrame(p.data());
        EXPECT_EQ(dir.entries(), 1u);  // the temporary file, not the target
        EXPECT_FALSE(std::filesystem::exists(dir / "gone.abc"));
    }
    EXPECT_EQ(dir.entries(), 0u);
    // finish without frames is an error, and leaves nothing either
    {
        CurveCacheWriter w(dir / "empty.abc", {3, 3}, {}, {});
        EXPECT_THROW(w.finish(), ValueError);
    }
    EXPECT_EQ(dir.entries(), 0u);
    // a finished cache replaces an older file at the target
    { std::ofstream(dir / "old.abc") << "old"; }
    {
        CurveCacheWriter w(dir / "old.abc", {3, 3}, {}, {});
        w.writeFrame(p.data());
        w.finish();
        EXPECT_THROW(w.writeFrame(p.data()), ValueError);
    }
    EXPECT_EQ(dir.entries(), 1u);
    EXPECT_EQ(CurveCacheReader(dir / "old.abc").info().frames, 1);
}

TEST(CurveCacheWriter, NonFiniteInputNamesFrameStrandAndPoint) {
    ScratchDir dir;
    CurveCacheOptions o;
    o.firstFrame = 10;
    CurveCacheWriter w(dir / "nan.abc", {4, 5}, {}, o);
    std::vector<Vec3f> p(9, Vec3f(0, 0, 0));
    w.writeFrame(p.data());
    p[6].y = std::nanf("");
    try {
        w.writeFrame(p.data());
        FAIL() << "no error";
    } catch (const ValueError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("nan.abc"), std::string::npos) << m;
        EXPECT_NE(m.find("frame 11"), std::string::npos) << m;
        EXPECT_NE(m.find("strand 1"), std::string::npos) << m;
        EXPECT_NE(m.find("point 2"), std::string::npos) << m;
        EXPECT_NE(m.find("position"), std::string::npos) << m;
    }
    p[6].y = 0;
    std::vector<Vec3f> v(9);
    v[0].z = INFINITY;
    try {
        w.writeFrame(p.data(), v.data());
        FAIL() << "no error";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("strand 0, point 0: velocity"), std::string::npos)
            << e.what();
    }
    // huge but finite positions whose difference overflows
    std::vector<Vec3f> big(9, Vec3f(3e38f, 0, 0));
    std::vector<Vec3f> nbig(9, Vec3f(-3e38f, 0, 0));
    std::vector<Vec3f> v0(9);
    w.writeFrame(big.data(), v0.data());
    EXPECT_THROW(w.writeFrame(nbig.data()), ValueError);
    // the failed frames wrote nothing: the writer is still usable
    EXPECT_EQ(w.framesWritten(), 2);
    w.finish();
    EXPECT_EQ(CurveCacheReader(dir / "nan.abc").info().frames, 2);
}

TEST(CurveCacheWriter, GivenVelocitiesKeepNoPreviousFrameAndAreRequired) {
    // velocitiesGiven (a bake): no copy of the frame before is kept, the velocities are stored as
    // given, and a frame without them is a ValueError that leaves the writer usable.
    ScratchDir dir;
    CurveCacheOptions o;
    o.velocitiesGiven = true;
    o.firstFrame = 3;
    CurveCacheWriter w(dir / "given.abc", {4, 5}, {}, o);
    std::vector<Vec3f> p(9, Vec3f(1, 2, 3)), v(9, Vec3f(0.5f, 0, 0));
    w.writeFrame(p.data(), v.data());
    p[4].x = 7;
    w.writeFrame(p.data(), v.data());
    EXPECT_EQ(w.bufferedBytes(), 0u);
    try {
        w.writeFrame(p.data());
        FAIL() << "no error";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("frame 5"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("velocities"), std::string::npos) << e.what();
    }
    EXPECT_EQ(w.framesWritten(), 2);
    w.finish();
    CurveCacheReader r(dir / "given.abc");
    std::vector<Vec3f> q, qv;
    r.readPositions(1, q);
    r.readVelocities(1, qv);
    EXPECT_EQ(q, p);
    EXPECT_EQ(qv, v);
}

TEST(CurveCacheWriter, RejectsBadArguments) {
    ScratchDir dir;
    const auto f = dir / "bad.abc";
    EXPECT_THROW(CurveCacheWriter(f, {3, 0}, {}, {}), ValueError);
    EXPECT_THROW(CurveCacheWriter(f, {3, -1}, {}, {}), ValueError);
    EXPECT_THROW(CurveCacheWriter(f, {3}, {0.1f, 0.1f}, {}), ValueError);
    EXPECT_THROW(CurveCacheWriter(f, {2}, {0.1f, NAN}, {}), ValueError);
    EXPECT_THROW(CurveCacheWriter(f, {2}, {0.1f, -1.f}, {}), ValueError);
    CurveCacheOptions o;
    o.fps = 0;
    EXPECT_THROW(CurveCacheWriter(f, {2}, {}, o), ValueError);
    o = {};
    o.fps = NAN;
    EXPECT_THROW(CurveCacheWriter(f, {2}, {}, o), ValueError);
    o = {};
    o.description = "a=b";
    EXPECT_THROW(CurveCacheWriter(f, {2}, {}, o), ValueError);
    o = {};
    o.xformName = "a/b";
    EXPECT_THROW(CurveCacheWriter(f, {2}, {}, o), ValueError);
    o = {};
    o.curvesName = ".prop";
    EXPECT_THROW(CurveCacheWriter(f, {2}, {}, o), ValueError);
    EXPECT_THROW(CurveCacheWriter(dir / "no" / "such" / "dir.abc", {2}, {}, {}), IoError);
    EXPECT_EQ(dir.entries(), 0u);
    CurveCacheWriter w(f, {2}, {}, {});
    EXPECT_THROW(w.writeFrame(nullptr), ValueError);
}

TEST(CurveCacheWriter, EmptyCacheRoundTrips) {
    ScratchDir dir;
    {
        CurveCacheWriter w(dir / "none.abc", {}, {}, {});
        w.writeFrame(nullptr);
        w.writeFrame(nullptr);
        w.finish();
    }
    CurveCacheReader r(dir / "none.abc");
    EXPECT_EQ(r.info().frames, 2);
    EXPECT_TRUE(r.info().nVertices.empty());
    std::vector<Vec3f> p{{1, 1, 1}};
    r.readPositions(1, p);
    EXPECT_TRUE(p.empty());
    EXPECT_EQ(r.frame(0).strandCount(), 0u);
}

void expectFormatError(const std::filesystem::path& f, const std::string& fragment) {
    try {
        CurveCacheReader r(f);
        FAIL() << f << " opened";
    } catch (const FormatError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find(f.filename().string()), std::string::npos) << m;
        EXPECT_NE(m.find(fragment), std::string::npos) << m;
    }
}

TEST(CurveCacheReader, MalformedFilesGiveFormatError) {
    ScratchDir dir;
    std::ifstream in(fixture("ref_curves_hdf5.abc"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (size_t cut : {size_t(4), size_t(100), size_t(800), bytes.size() / 2, bytes.size() - 1}) {
        const auto f = dir / ("cut" + std::to_string(cut) + ".abc");
        std::ofstream(f, std::ios::binary).write(bytes.data(), std::streamsize(cut));
        EXPECT_THROW(CurveCacheReader{f}, FormatError) << cut;
    }
    std::mt19937 rng(7);
    std::string garbage(5000, '\0');
    for (auto& c : garbage) c = char(rng());
    std::ofstream(dir / "garbage.abc", std::ios::binary) << garbage;
    expectFormatError(dir / "garbage.abc", "neither the HDF5 signature nor the Ogawa magic");
    std::ofstream(dir / "text.abc") << "this is not an archive at all\n";
    expectFormatError(dir / "text.abc", "neither the HDF5 signature nor the Ogawa magic");
    std::ofstream(dir / "empty.abc").close();
    expectFormatError(dir / "empty.abc", "too short");
    // HDF5 header followed by garbage
    std::string hdr = bytes.substr(0, 96) + garbage;
    std::ofstream(dir / "hdrgarbage.abc", std::ios::binary) << hdr;
    EXPECT_THROW(CurveCacheReader{dir / "hdrgarbage.abc"}, FormatError);
    EXPECT_THROW(CurveCacheReader{dir / "missing.abc"}, IoError);
    EXPECT_THROW(CurveCacheReader{dir.path}, IoError);
}

TEST(CurveCacheReader, CorruptedBytesNeverCrash) {
    // Flip bytes all over a valid archive: each copy either reads or throws a library error.
    ScratchDir dir;
    std::ifstream in(fixture("ref_curves_hdf5.abc"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    int errors = 0;
    for (size_t at = 0; at < bytes.size(); at += 97) {
        std::string b = bytes;
        for (size_t i = at; i < std::min(b.size(), at + 8); ++i) b[i] = char(b[i] ^ 0x5a);
        const auto f = dir / "flip.abc";
        std::ofstream(f, std::ios::binary | std::ios::trunc) << b;
        try {
            CurveCacheReader r(f);
            std::vector<Vec3f> p;
            for (int j = 0; j < r.info().frames; ++j) {
                r.readPositions(j, p);
                r.readVelocities(j, p);
                r.bounds(j);
            }
            r.widths();
        } catch (const Error&) {
            ++errors;
        }
    }
    EXPECT_GT(errors, 0);
}

TEST(CurveCacheReader, NotAnAlembicHdf5File) {
    ScratchDir dir;
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    auto make = [&](const std::string& name, bool version, int32_t value, bool scalar) {
        const auto f = dir / name;
        hid_t file = H5Fcreate(f.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
        if (version) {
            hsize_t one = 1;
            hid_t sp = scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &one, nullptr);
            hid_t a = H5Acreate2(file, "abc_version", H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT);
            H5Awrite(a, H5T_NATIVE_INT32, &value);
            H5Aclose(a);
            H5Sclose(sp);
        }
        H5Fclose(file);
        return f;
    };
    expectFormatError(make("plain.h5", false, 0, false), "no abc_version");
    expectFormatError(make("v7.abc", true, -7, false), "version -7");
    expectFormatError(make("scalar.abc", true, -8, true), "SCALAR");
    expectFormatError(make("noabc.abc", true, -8, false), "no /ABC");
    // an Alembic archive without curves
    std::ifstream in(fixture("ref_patterns_hdf5.abc"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "patterns.abc", std::ios::binary) << bytes;
    expectFormatError(dir / "patterns.abc", "no curves object");
}

}  // namespace
}  // namespace hairsr
