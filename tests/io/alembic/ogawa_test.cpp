// SPDX-License-Identifier: GPL-3.0-or-later
// The Ogawa back end against the files Alembic itself wrote (tests/data/alembic/README.md):
// the reader sees what Alembic's ICurves reader printed and exactly the samples and keys of
// the HDF5 twins; the writer reproduces the reference archives property by property and
// sample by sample; streaming keeps memory bounded.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <regex>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"
#include "io/alembic/ogawa_archive.h"
#include "tests/io/alembic/h5_walk.h"
#include "tests/io/alembic/ogawa_listing.h"
#include "tests/io/alembic/test_util.h"

namespace hairsr {
namespace {

using test::fixture;
using test::ScratchDir;

std::shared_ptr<const abc::ogawa::Reader> open(const std::string& name) {
    return std::make_shared<const abc::ogawa::Reader>(fixture(name));
}

/// The Ogawa property at an HDF5 sample path ("/ABC/hair/dense/.prop/.geom/P.smpi/0002"), and
/// the sample index it names.
abc::OgawaProperty propertyAt(const abc::OgawaArchiveReader& a, const std::string& h5path,
                              uint32_t* sample) {
    std::vector<std::string> parts;
    size_t pos = 1;
    while (pos <= h5path.size()) {
        size_t end = h5path.find('/', pos);
        if (end == std::string::npos) end = h5path.size();
        parts.push_back(h5path.substr(pos, end - pos));
        pos = end + 1;
    }
    // parts: ABC, objects..., .prop, compounds..., name.smp0 | name.smpi, NNNN
    abc::OgawaObject o = a.top();
    size_t i = 1;
    for (; i < parts.size() && parts[i] != ".prop"; ++i) {
        bool found = false;
        for (auto& c : a.children(o))
            if (c.name == parts[i]) {
                o = c;
                found = true;
            }
        if (!found) throw std::runtime_error("no object " + parts[i] + " in " + h5path);
    }
    auto props = a.properties(o);
    std::string last = parts.back();
    *sample = 0;
    size_t end = parts.size() - 1;
    if (parts.size() >= 2 && parts[parts.size() - 2].size() > 5 &&
        parts[parts.size() - 2].compare(parts[parts.size() - 2].size() - 5, 5, ".smpi") == 0) {
        *sample = uint32_t(std::stoul(last));
        last = parts[parts.size() - 2];
        end = parts.size() - 2;
    }
    const std::string name = last.substr(0, last.rfind('.'));
    for (size_t k = i + 1; k < end; ++k) {
        bool found = false;
        for (auto& p : props)
            if (p.name == parts[k] && p.kind == 0) {
                props = a.properties(p);
                found = true;
                break;
            }
        if (!found) throw std::runtime_error("no compound " + parts[k] + " in " + h5path);
    }
    for (auto& p : props)
        if (p.name == name) return p;
    throw std::runtime_error("no property " + name + " for " + h5path);
}

/// Every array sample of the HDF5 twin (its bytes and its key) is in the Ogawa file, at the
/// same property and sample index, with the same bytes and key.
void expectSameArraySamples(const std::string& ogawa, const std::string& hdf5, size_t atLeast) {
    abc::OgawaArchiveReader a(open(ogawa));
    size_t checked = 0;
    test::forEachKeyedDataset(
        fixture(hdf5).string(),
        [&](const std::string& path, const std::vector<uint8_t>& bytes,
            const std::array<uint8_t, 16>& key) {
            uint32_t sample = 0;
            const abc::OgawaProperty p = propertyAt(a, path, &sample);
            ASSERT_EQ(p.kind, 2) << path;
            const size_t element = abc::podBytes(abc::Pod(p.pod)) * size_t(p.extent);
            ASSERT_EQ(a.arrayElements(p, sample) * element, bytes.size()) << path;
            std::vector<uint8_t> ours(bytes.size());
            a.readArray(p, sample, ours.data(), bytes.size() / element);
            EXPECT_EQ(ours, bytes) << path;
            EXPECT_EQ(a.sampleKey(p, sample), key) << path;
            ++checked;
        });
    EXPECT_GE(checked, atLeast) << ogawa;
}

TEST(OgawaReference, TwelveFramesReadExactlyAsAlembicPrintsThem) {
    CurveCacheReader r(fixture("ref_curves_ogawa_12f.abc"));
    EXPECT_EQ(r.info().format, CacheFormat::Ogawa);
    const auto want =
        test::comparableRefLines(test::readLines(fixture("ref_curves_ogawa_12f.read.txt")));
    ASSERT_GT(want.size(), 40u);
    EXPECT_EQ(test::dump(r), want);
}

TEST(OgawaReference, CurvesEqualTheirHdf5TwinsValueByValue) {
    for (auto [og, h5] : {std::pair{"ref_curves_ogawa.abc", "ref_curves_hdf5.abc"},
                          std::pair{"ref_curves_ogawa_12f.abc", "ref_curves_hdf5_12f.abc"}}) {
        CurveCacheReader o(fixture(og)), h(fixture(h5));
        const CurveCacheInfo &a = o.info(), &b = h.info();
        EXPECT_EQ(a.format, CacheFormat::Ogawa);
        EXPECT_EQ(b.format, CacheFormat::Hdf5);
        EXPECT_EQ(a.curvesPath, b.curvesPath);
        EXPECT_EQ(a.application, b.application);
        EXPECT_EQ(a.description, b.description);
        EXPECT_EQ(a.frames, b.frames);
        EXPECT_EQ(a.fps, b.fps);
        EXPECT_EQ(a.startTime, b.startTime);
        EXPECT_EQ(a.firstFrame, b.firstFrame);
        EXPECT_EQ(a.nVertices, b.nVertices);
        EXPECT_EQ(a.hasWidths, b.hasWidths);
        EXPECT_EQ(a.widthScope, b.widthScope);
        EXPECT_EQ(a.hasVelocities, b.hasVelocities);
        EXPECT_EQ(a.curveType, b.curveType);
        EXPECT_EQ(a.basis, b.basis);
        EXPECT_EQ(a.timeSamplings, b.timeSamplings);
        EXPECT_EQ(a.maxSamples, b.maxSamples);
        EXPECT_EQ(o.widths(), h.widths());
        std::vector<Vec3f> p, q;
        for (int j = 0; j < a.frames; ++j) {
            o.readPositions(j, p);
            h.readPositions(j, q);
            EXPECT_EQ(p, q) << og << " sample " << j;
            o.readVelocities(j, p);
            h.readVelocities(j, q);
            EXPECT_EQ(p, q) << og << " sample " << j;
            EXPECT_EQ(o.bounds(j).min, h.bounds(j).min);
            EXPECT_EQ(o.bounds(j).max, h.bounds(j).max);
            EXPECT_EQ(o.sampleTime(j), h.sampleTime(j));
        }
        // 3 frames: P x3, nVertices, width, .velocities; 12 frames: P x12 + 3.
        expectSameArraySamples(og, h5, size_t(a.frames) + 3);
    }
}

TEST(OgawaReference, PatternsShareDataAsAlembicStoresThem) {
    // the HDF5 file holds its three distinct arrays once each (hard links)
    expectSameArraySamples("ref_patterns_ogawa.abc", "ref_patterns_hdf5.abc", 3);
    abc::OgawaArchiveReader a(open("ref_patterns_ogawa.abc"));
    auto kids = a.children(a.top());
    ASSERT_EQ(kids.size(), 1u);
    EXPECT_EQ(kids[0].path, "/patterns");
    std::map<std::string, abc::OgawaProperty> by;
    for (auto& p : a.properties(kids[0])) by[p.name] = p;
    ASSERT_EQ(by.size(), 7u);
    // scal = 7, 7, 8, 8: change indices 2..2; scalconst = 5 throughout.
    EXPECT_EQ(by["scal"].firstChanged, 2u);
    EXPECT_EQ(by["scal"].lastChanged, 2u);
    int32_t v = 0;
    const int32_t scal[4] = {7, 7, 8, 8};
    for (uint32_t i = 0; i < 4; ++i) {
        a.readScalar(by["scal"], i, &v);
        EXPECT_EQ(v, scal[i]) << i;
        a.readScalar(by["scalconst"], i, &v);
        EXPECT_EQ(v, 5);
    }
    // abab: A and B stored twice each, as shared blocks; `shared` reads the same A block.
    EXPECT_EQ(a.sampleRef(by["abab"], 0), a.sampleRef(by["abab"], 2));
    EXPECT_EQ(a.sampleRef(by["abab"], 1), a.sampleRef(by["abab"], 3));
    EXPECT_EQ(a.sampleRef(by["shared"], 3), a.sampleRef(by["abab"], 0));
    EXPECT_NE(a.sampleRef(by["abab"], 0), a.sampleRef(by["abab"], 1));
    // abbc = A, B, B, C: the repeated B inside the change range is a second reference.
    EXPECT_EQ(by["abbc"].storedSamples(), 4u);
    EXPECT_EQ(a.sampleRef(by["abbc"], 1), a.sampleRef(by["abbc"], 2));
    float c = 0;
    a.readArray(by["abbc"], 3, &c, 1);
    EXPECT_EQ(c, 6.f);
}

TEST(OgawaReference, TimeSamplingKindsMatchTheHdf5Twin) {
    abc::OgawaArchiveReader a(open("ref_tskinds_ogawa.abc"));
    const auto& ts = a.timeSamplings();
    ASSERT_EQ(ts.size(), 4u);
    // identity, then as ref_tskinds_hdf5.abc stores them: 1.ttpc/1.time, 2.tspc = 2 with
    // 2.ttpc and two times, 3.tspc = acyclic with three times.
    EXPECT_EQ(ts[0].timePerCycle, 1.0);
    EXPECT_EQ(ts[0].times, std::vector<double>{0.0});
    EXPECT_TRUE(ts[1].uniform());
    EXPECT_DOUBLE_EQ(ts[1].timePerCycle, 1.0 / 24);
    EXPECT_DOUBLE_EQ(ts[1].times.at(0), 1.0 / 24);
    EXPECT_FALSE(ts[2].uniform());
    EXPECT_FALSE(ts[2].acyclic());
    ASSERT_EQ(ts[2].times.size(), 2u);
    EXPECT_DOUBLE_EQ(ts[2].times[1], 5.0 / 96);
    EXPECT_TRUE(ts[3].acyclic());
    EXPECT_EQ(ts[3].times, (std::vector<double>{0.0, 0.5, 2.0}));
    for (size_t i = 1; i < 4; ++i) EXPECT_EQ(ts[i].maxSamples, 3u);
    auto kids = a.children(a.top());
    ASSERT_EQ(kids.size(), 1u);
    for (auto& p : a.properties(kids[0])) {
        EXPECT_EQ(p.timeSampling, p.name == "u" ? 1u : p.name == "c" ? 2u : 3u) << p.name;
        for (uint32_t i = 0; i < 3; ++i) {
            int32_t v = -1;
            a.readScalar(p, i, &v);
            EXPECT_EQ(v, int32_t(i)) << p.name;
        }
    }
}

TEST(OgawaReference, XformsAndScalarLikeArrays) {
    abc::OgawaArchiveReader a(open("ref_xforms_ogawa.abc"));
    auto kids = a.children(a.top());
    ASSERT_EQ(kids.size(), 3u);
    EXPECT_EQ(kids[0].name, "identity");
    EXPECT_EQ(kids[2].name, "anim_t");
    EXPECT_EQ(kids[2].meta, "schema=AbcGeom_Xform_v3;schemaObjTitle=AbcGeom_Xform_v3:.xform");
    auto xf = a.properties(kids[2]);
    ASSERT_EQ(xf.size(), 1u);
    std::map<std::string, abc::OgawaProperty> by;
    for (auto& p : a.properties(xf[0])) by[p.name] = p;
    EXPECT_TRUE(by[".animChans"].scalarLike);
    EXPECT_EQ(by[".animChans"].kind, 2);
    for (uint32_t i = 0; i < 3; ++i) {
        double t[3];
        a.readScalar(by[".vals"], i, t);
        EXPECT_EQ(t[0], double(i + 1));
        EXPECT_EQ(t[1], 0.0);
    }
    uint8_t op = 0;
    a.readScalar(by[".ops"], 2, &op);
    EXPECT_EQ(op, 16);  // translate
}

TEST(OgawaReference, HairsrContentConvertedByAlembic) {
    // A hairsr cache (Sintel, 228 curves x 32 points, one frame) that Alembic's abcconvert
    // rewrote as Ogawa: a real Ogawa groom.
    CurveCacheReader r(fixture("ref_hairsr_sintel_ogawa.abc"));
    const CurveCacheInfo& in = r.info();
    EXPECT_EQ(in.format, CacheFormat::Ogawa);
    EXPECT_EQ(in.curvesPath, "/hair/dense");
    EXPECT_EQ(in.application, "hairsr");
    EXPECT_EQ(in.frames, 1);
    ASSERT_EQ(in.nVertices.size(), 228u);
    for (int32_t n : in.nVertices) EXPECT_EQ(n, 32);
    EXPECT_FALSE(in.hasWidths);
    StrandSet s = r.frame(0);
    s.validate("sintel");
    EXPECT_EQ(s.pointCount(), 228u * 32u);
    Box3d b;
    for (auto& p : s.positions) b.extend(Vec3d(p));
    EXPECT_EQ(b.min, r.bounds(0).min);
    EXPECT_EQ(b.max, r.bounds(0).max);
}

/// Writes the reference cache's data (as archive_layout_test.cpp does) in the Ogawa back end.
void writeRefData(const std::filesystem::path& out, int frames) {
    const auto ref = test::loadRefCurves();
    CurveCacheOptions o;
    o.format = CacheFormat::Ogawa;
    o.application = "RefCurvesWriter";
    o.description = "reference curves for layout study";
    CurveCacheWriter w(out, {4, 5, 6}, ref.widths, o);
    std::vector<Vec3f> vel(15, ref.velocity);
    for (int j = 0; j < frames; ++j) {
        std::vector<Vec3f> p = ref.positions[0];
        for (auto& q : p) q.z = 0.1f * float(j + 1);
        w.writeFrame(p.data(), vel.data());
    }
    w.finish();
}

void expectSameListing(const std::vector<std::string>& ours, const std::vector<std::string>& ref) {
    EXPECT_EQ(ours.size(), ref.size());
    for (size_t i = 0; i < std::max(ours.size(), ref.size()); ++i) {
        const std::string a = i < ours.size() ? ours[i] : "<missing>";
        const std::string b = i < ref.size() ? ref[i] : "<missing>";
        EXPECT_EQ(a, b) << "line " << i;
        if (a != b) break;
    }
}

TEST(OgawaWriter, ReproducesTheAlembicReferenceSampleBySample) {
    ScratchDir dir;
    for (int frames : {3, 12}) {
        const auto f = dir / ("ours" + std::to_string(frames) + ".abc");
        writeRefData(f, frames);
        test::OgawaListingOptions skip;
        skip.skip = {".userProperties"};  // hairsr's units: checked in cache_conventions_test
        const auto ours = test::ogawaListing(f.string(), skip);
        const auto ref = test::ogawaListing(
            fixture(frames == 3 ? "ref_curves_ogawa.abc" : "ref_curves_ogawa_12f.abc").string());
        ASSERT_GT(ref.size(), size_t(20 + 2 * frames));
        expectSameListing(ours, ref);
        // ... and it reads as the reference does, value by value.
        EXPECT_EQ(test::dump(CurveCacheReader(f)),
                  test::dump(CurveCacheReader(fixture(frames == 3 ? "ref_curves_ogawa.abc"
                                                                  : "ref_curves_ogawa_12f.abc"))));
    }
}

TEST(OgawaWriter, RepeatAndDedupPatternsMatchTheReference) {
    ScratchDir dir;
    const auto file = dir / "patterns.abc";
    size_t written = 0, shared = 0;
    {
        using abc::Pod;
        abc::OgawaArchiveWriter a(file, "_ai_AlembicVersion=whatever");
        const uint32_t ts = a.addUniformTimeSampling(1.0 / 24.0, 1.0 / 24.0);
        auto obj = a.createObject(a.top(), "patterns", "");
        auto props = a.properties(obj);
        // The reference lists them in this order (abcconvert copied them from HDF5).
        auto shared_ = a.createArray(props, "shared", Pod::F32, 1, "", ts);
        auto abbc = a.createArray(props, "abbc", Pod::F32, 1, "", ts);
        auto abab = a.createArray(props, "abab", Pod::F32, 1, "", ts);
        auto abbb = a.createArray(props, "abbb", Pod::F32, 1, "", ts);
        auto aab = a.createArray(props, "aab_", Pod::F32, 1, "", ts);
        auto scalconst = a.createScalar(props, "scalconst", Pod::I32, 1, "", ts);
        auto scal = a.createScalar(props, "scal", Pod::I32, 1, "", ts);
        const std::vector<float> A{1, 2}, B{3, 4, 5}, C{6};
        auto set = [&](int h, const std::vector<float>& v) { a.setArraySample(h, v.data(), v.size()); };
        const std::vector<float>* pat[4][4] = {
            {&A, &A, &B, &B}, {&A, &B, &A, &B}, {&A, &B, &B, &B}, {&A, &B, &B, &C}};
        const int32_t scalars[4] = {7, 7, 8, 8}, five = 5;
        for (int j = 0; j < 4; ++j) {
            set(aab, *pat[0][j]);
            set(abab, *pat[1][j]);
            set(abbb, *pat[2][j]);
            set(abbc, *pat[3][j]);
            a.setScalarSample(scal, &scalars[j]);
            a.setScalarSample(scalconst, &five);
            set(shared_, A);
        }
        a.close();
        written = a.blocksWritten();
        shared = a.blocksShared();
    }
    EXPECT_EQ(written, 6u);  // [1,2], [3,4,5], [6], 7, 8, 5
    EXPECT_GT(shared, 0u);
    expectSameListing(test::ogawaListing(file.string()),
                      test::ogawaListing(fixture("ref_patterns_ogawa.abc").string()));
}

TEST(OgawaWriter, AlembicVersionHasAlembicsForm) {
    // "Alembic 1.8.12 (built Dec 14 2026 16:16:27)": __DATE__ pads one-digit days with a space.
    const std::regex form(R"(Alembic \d+\.\d+\.\d+ \(built [A-Z][a-z]{2} [ \d]\d \d{4} \d\d:\d\d:\d\d\))");
    EXPECT_TRUE(std::regex_match(CurveCacheReader(fixture("ref_curves_ogawa.abc")).info().alembicVersion, form));
    EXPECT_TRUE(std::regex_match(CurveCacheReader(fixture("ref_curves_hdf5.abc")).info().alembicVersion, form));
    ScratchDir dir;
    for (CacheFormat f : {CacheFormat::Hdf5, CacheFormat::Ogawa}) {
        CurveCacheOptions o;
        o.format = f;
        const auto file = dir / (std::string(cacheFormatName(f)) + ".abc");
        CurveCacheWriter w(file, {2}, {}, o);
        const Vec3f p[2] = {{0, 0, 0}, {0, 1, 0}};
        w.writeFrame(p);
        w.finish();
        const std::string v = CurveCacheReader(file).info().alembicVersion;
        EXPECT_TRUE(std::regex_match(v, form)) << v;
        EXPECT_EQ(detectCacheFormat(file), f);
    }
}

TEST(OgawaWriter, StreamsWithBoundedMemoryAndReadsBack) {
    ScratchDir dir;
    const size_t strands = 200, n = 8;
    std::vector<Vec3f> p(strands * n);
    size_t early = 0;
    {
        CurveCacheOptions o;
        o.format = CacheFormat::Ogawa;
        CurveCacheWriter w(dir / "stream.abc", std::vector<int32_t>(strands, int32_t(n)), {}, o);
        for (int j = 0; j < 60; ++j) {
            for (size_t i = 0; i < p.size(); ++i)
                p[i] = Vec3f(float(i % n), float(j), float(i / n) * 0.5f + std::sin(float(j)));
            w.writeFrame(p.data());
            if (j == 2) early = w.bufferedBytes();
        }
        EXPECT_EQ(w.bufferedBytes(), early);  // one frame's buffers, whatever the frame count
        EXPECT_LE(early, 2 * p.size() * sizeof(Vec3f) + 4096);
        w.finish();
    }
    CurveCacheReader r(dir / "stream.abc");
    ASSERT_EQ(r.info().frames, 60);
    std::vector<Vec3f> q;
    r.readPositions(59, q);
    EXPECT_EQ(q, p);
    r.readVelocities(0, q);
    EXPECT_EQ(q[5], Vec3f());
}

}  // namespace
}  // namespace hairsr
