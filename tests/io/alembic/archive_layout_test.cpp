// SPDX-License-Identifier: GPL-3.0-or-later
// The writer's files against the Alembic-written reference files, at the HDF5 level: every
// group, attribute and dataset, their types, dataspaces, values, link creation order and
// hard-link reference counts; MurmurHash3 against the stored sample keys.
#include <gtest/gtest.h>

#include <cstring>

#include "io/alembic/abc_archive.h"
#include "io/alembic/curve_cache.h"
#include "tests/io/alembic/h5_walk.h"
#include "tests/io/alembic/test_util.h"

namespace hairsr {
namespace {

using test::fixture;
using test::ScratchDir;
using test::walkHdf5;

const std::set<std::string> kIgnoreMeta = {"/ABC@.prop.meta"};

/// The listing without hairsr's additions to Alembic's curves (the `.userProperties` compound
/// with the scene units, docs/formats.md): what is left must be Alembic's layout exactly.
std::vector<std::string> withoutHairsrExtras(std::vector<std::string> lines) {
    std::vector<std::string> out;
    for (auto& l : lines)
        if (l.find(".userProperties") == std::string::npos) out.push_back(std::move(l));
    return out;
}

/// Writes the reference cache's data (3 curves of 4, 5, 6 points, widths, constant
/// velocities) for `frames` frames: P at frame j is the reference frame 0 with z = 0.1 (j+1).
void writeRefData(const std::filesystem::path& out, int frames) {
    const auto ref = test::loadRefCurves();
    ASSERT_EQ(ref.positions.size(), 3u);
    ASSERT_EQ(ref.widths.size(), 15u);
    CurveCacheOptions o;
    o.application = "RefCurvesWriter";
    o.description = "reference curves for layout study";
    CurveCacheWriter w(out, {4, 5, 6}, ref.widths, o);
    std::vector<Vec3f> vel(15, ref.velocity);
    for (int j = 0; j < frames; ++j) {
        std::vector<Vec3f> p = ref.positions[0];
        for (auto& q : p) q.z = 0.1f * float(j + 1);
        if (j < 3) ASSERT_EQ(p, ref.positions[size_t(j)]) << "frame " << j;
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
        if (a != b) break;  // one mismatch shifts the rest; report the first
    }
}

TEST(AlembicLayout, ThreeFramesMatchTheAlembicReference) {
    ScratchDir dir;
    writeRefData(dir / "ours.abc", 3);
    auto all = walkHdf5((dir / "ours.abc").string(), kIgnoreMeta);
    auto ours = withoutHairsrExtras(all);
    EXPECT_GT(all.size(), ours.size());  // the extras are there, and only they are left out
    auto ref = walkHdf5(fixture("ref_curves_hdf5.abc").string(), kIgnoreMeta);
    ASSERT_GT(ref.size(), 50u);
    expectSameListing(ours, ref);
    // The walk itself must see what we claim it compares.
    auto has = [&](const std::string& prefix) {
        for (auto& l : ours)
            if (l.rfind(prefix, 0) == 0) return true;
        return false;
    };
    EXPECT_TRUE(has("superblock=0"));
    EXPECT_TRUE(has("G /ABC/hair/dense/.prop/.geom crt_order=3"));
    EXPECT_TRUE(has("A /@abc_max_samples INT size=8 sign=1"));
    EXPECT_TRUE(has("A /ABC/hair/.prop/.xform@.inherits.smp0 INT size=1 sign=0 prec=1"));
    EXPECT_TRUE(has("D /ABC/hair/dense/.prop/.geom/P.smpi/0002 FLOAT size=4"));
    EXPECT_TRUE(has("A /ABC/hair/dense/.prop/.geom/P.smpi/0002@key INT size=1 sign=0"));
}

TEST(AlembicLayout, TwelveFramesMatchTheAlembicReference) {
    ScratchDir dir;
    writeRefData(dir / "ours12.abc", 12);
    expectSameListing(withoutHairsrExtras(walkHdf5((dir / "ours12.abc").string(), kIgnoreMeta)),
                      walkHdf5(fixture("ref_curves_hdf5_12f.abc").string(), kIgnoreMeta));
}

TEST(AlembicLayout, ArchiveMetadataIsSortedAndComplete) {
    ScratchDir dir;
    writeRefData(dir / "ours.abc", 1);
    std::string meta;
    for (auto& l : walkHdf5((dir / "ours.abc").string()))
        if (l.rfind("A /ABC@.prop.meta", 0) == 0) meta = l;
    ASSERT_FALSE(meta.empty());
    const char* keys[] = {"'_ai_AlembicVersion=Alembic 1.8.12 (built ",
                          ";_ai_Application=RefCurvesWriter;", ";_ai_DCC_FPS=24.000000;",
                          ";_ai_DateWritten=", ";_ai_Description=reference curves for layout study;",
                          ";hairsr_metres_per_unit=1;", ";hairsr_version="};
    size_t pos = 0;
    for (const char* k : keys) {
        size_t at = meta.find(k, pos);
        EXPECT_NE(at, std::string::npos) << k << " in " << meta;
        if (at != std::string::npos) pos = at;
    }
    EXPECT_NE(meta.find("STRING size="), std::string::npos);
    EXPECT_NE(meta.find(" SCALAR "), std::string::npos);
}

/// The pattern file of the reference: four array properties with repeat patterns aab_, abab,
/// abbb, abbc, a scalar one with a repeat (7,7,8,8), a constant scalar and a constant array
/// sharing its data with the others, written sample by sample as Alembic interleaves them.
TEST(AlembicLayout, RepeatAndDedupPatternsMatchTheAlembicReference) {
    ScratchDir dir;
    const auto file = dir / "patterns.abc";
    {
        using abc::Pod;
        abc::ArchiveWriter a(file, "_ai_AlembicVersion=whatever");
        const uint32_t ts = a.addUniformTimeSampling(1.0 / 24.0, 1.0 / 24.0);
        auto obj = a.createObject(a.top(), "patterns", "");
        auto props = a.properties(obj);
        auto aab = a.createArray(props, "aab_", Pod::F32, 1, "", ts);
        auto abab = a.createArray(props, "abab", Pod::F32, 1, "", ts);
        auto abbb = a.createArray(props, "abbb", Pod::F32, 1, "", ts);
        auto abbc = a.createArray(props, "abbc", Pod::F32, 1, "", ts);
        auto scal = a.createScalar(props, "scal", Pod::I32, 1, "", ts);
        auto scalconst = a.createScalar(props, "scalconst", Pod::I32, 1, "", ts);
        auto shared = a.createArray(props, "shared", Pod::F32, 1, "", ts);
        const std::vector<float> A{1, 2}, B{3, 4, 5}, C{6};
        auto set = [&](abc::ArchiveWriter::Handle h, const std::vector<float>& v) {
            a.setArraySample(h, v.data(), v.size());
        };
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
            set(shared, A);
        }
        a.close();
        EXPECT_EQ(a.datasetsWritten(), 3u);  // [1,2], [3,4,5], [6]
    }
    auto ours = walkHdf5(file.string(), kIgnoreMeta);
    expectSameListing(ours, walkHdf5(fixture("ref_patterns_hdf5.abc").string(), kIgnoreMeta));
    bool sawRefcount6 = false;
    for (auto& l : ours)
        if (l.find("/aab_.smp0 ") != std::string::npos && l.find("refcount=6") != std::string::npos)
            sawRefcount6 = true;
    EXPECT_TRUE(sawRefcount6);
    EXPECT_TRUE(test::sameObject(file.string(), "/ABC/patterns/.prop/abbc.smpi/0002",
                                 "/ABC/patterns/.prop/abbc.smpi/0001"));
}

TEST(AlembicLayout, DedupKeepsPodTypesApart) {
    // An int32 sample with the same bytes as a float32 one must not become a link to it.
    ScratchDir dir;
    const auto file = dir / "pods.abc";
    {
        abc::ArchiveWriter a(file, "");
        auto props = a.properties(a.createObject(a.top(), "o", ""));
        auto f = a.createArray(props, "f", abc::Pod::F32, 1, "", 0);
        auto i = a.createArray(props, "i", abc::Pod::I32, 1, "", 0);
        const uint32_t bits[2] = {0x3f800000u, 0x40000000u};
        a.setArraySample(f, bits, 2);
        a.setArraySample(i, bits, 2);
        a.close();
        EXPECT_EQ(a.datasetsWritten(), 2u);
        EXPECT_EQ(a.hardLinksWritten(), 0u);
    }
    EXPECT_FALSE(test::sameObject(file.string(), "/ABC/o/.prop/f.smp0", "/ABC/o/.prop/i.smp0"));
}

TEST(AlembicLayout, InfoDecodingRoundTripsTheReferenceForms) {
    abc::PropertyInfo pi;
    const uint32_t p[] = {1002, 3, 1};
    ASSERT_TRUE(abc::decodeInfo(p, 3, true, pi));
    EXPECT_EQ(pi.kind, 2);
    EXPECT_EQ(pi.pod, abc::Pod::F32);
    EXPECT_EQ(pi.extent, 3);
    EXPECT_EQ(pi.numSamples, 3u);
    EXPECT_EQ(pi.firstChanged, 1u);
    EXPECT_EQ(pi.lastChanged, 2u);
    EXPECT_EQ(pi.timeSampling, 1u);
    const uint32_t c[] = {874, 3, 1};
    ASSERT_TRUE(abc::decodeInfo(c, 3, true, pi));
    EXPECT_EQ(pi.firstChanged, 0u);
    EXPECT_EQ(pi.lastChanged, 0u);
    const uint32_t five[] = {362, 4, 2, 2, 1};
    ASSERT_TRUE(abc::decodeInfo(five, 5, true, pi));
    EXPECT_EQ(pi.firstChanged, 2u);
    EXPECT_EQ(pi.lastChanged, 2u);
    const uint32_t one[] = {321, 1};
    ASSERT_TRUE(abc::decodeInfo(one, 2, true, pi));
    EXPECT_EQ(pi.kind, 1);
    EXPECT_EQ(pi.pod, abc::Pod::Bool);
    EXPECT_EQ(pi.numSamples, 1u);
    // malformed: extent 0, last >= n, 4 words with a ts flag, no words
    const uint32_t bad1[] = {0x0042, 3, 1};
    EXPECT_FALSE(abc::decodeInfo(bad1, 3, true, pi));
    const uint32_t bad2[] = {362, 4, 1, 4, 1};
    EXPECT_FALSE(abc::decodeInfo(bad2, 5, true, pi));
    const uint32_t bad3[] = {362, 4, 1, 1};
    EXPECT_FALSE(abc::decodeInfo(bad3, 4, true, pi));
    EXPECT_FALSE(abc::decodeInfo(nullptr, 0, true, pi));
    EXPECT_EQ(abc::sampleName(1), "0001");
    EXPECT_EQ(abc::sampleName(9999), "9999");
    EXPECT_EQ(abc::sampleName(10000), "10000");
}

TEST(Murmur3, MatchesEveryKeyStoredByAlembic) {
    int checked = 0;
    std::set<size_t> lengths;
    for (const char* f : {"ref_curves_hdf5.abc", "ref_curves_hdf5_12f.abc", "ref_patterns_hdf5.abc"}) {
        test::forEachKeyedDataset(
            fixture(f).string(),
            [&](const std::string& path, const std::vector<uint8_t>& bytes,
                const std::array<uint8_t, 16>& key) {
                uint64_t h[2];
                murmur3x64_128(bytes.data(), bytes.size(), h);
                std::array<uint8_t, 16> ours{};
                for (int i = 0; i < 8; ++i) {
                    ours[size_t(i)] = uint8_t(h[0] >> (8 * i));
                    ours[size_t(8 + i)] = uint8_t(h[1] >> (8 * i));
                }
                EXPECT_EQ(ours, key) << f << " " << path;
                lengths.insert(bytes.size());
                ++checked;
            });
    }
    EXPECT_GE(checked, 20);
    // tails of 4, 8 and 12 bytes and several 16-byte blocks are among them
    EXPECT_TRUE(lengths.count(4) && lengths.count(8) && lengths.count(12) && lengths.count(180));
}

TEST(Murmur3, EmptyInputAndSensitivity) {
    uint64_t h[2] = {1, 1};
    murmur3x64_128(nullptr, 0, h);
    EXPECT_EQ(h[0], 0u);
    EXPECT_EQ(h[1], 0u);
    // every byte of every tail length changes the hash
    uint8_t buf[40] = {0};
    for (size_t n = 1; n <= sizeof buf; ++n) {
        uint64_t base[2];
        murmur3x64_128(buf, n, base);
        for (size_t i = 0; i < n; ++i) {
            buf[i] ^= 0x10;
            uint64_t x[2];
            murmur3x64_128(buf, n, x);
            EXPECT_FALSE(x[0] == base[0] && x[1] == base[1]) << n << " " << i;
            buf[i] ^= 0x10;
        }
    }
}

}  // namespace
}  // namespace hairsr
