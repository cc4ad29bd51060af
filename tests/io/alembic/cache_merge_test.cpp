// SPDX-License-Identifier: GPL-3.0-or-later
// mergeCurveCaches: chunks of one shot merge into a cache whose HDF5 listing (every sample's
// bytes, keys, hard-link dedup, time sampling) equals a cache of the whole range written in
// one go; every mismatch between chunks is an error that names the files and leaves nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "core/base/error.h"
#include "io/alembic/cache_merge.h"
#include "io/alembic/curve_cache.h"
#include "tests/io/alembic/h5_walk.h"
#include "tests/io/alembic/test_util.h"

namespace hairsr {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

const std::vector<int32_t> kCounts = {3, 5, 1, 4};
constexpr size_t kPoints = 13;

/// Positions of frame `f`: a smooth motion, except that frames 4 and 5 are equal (a repeat)
/// and frame 8 equals frame 2 (the same sample bytes far apart: dedup by hard link).
std::vector<Vec3f> positionsAt(int f) {
    if (f == 5) f = 4;
    if (f == 8) f = 2;
    std::vector<Vec3f> p(kPoints);
    for (size_t i = 0; i < kPoints; ++i)
        p[i] = Vec3f(0.1f * float(i), std::sin(0.3f * float(f) + float(i)), 0.01f * float(f * f));
    return p;
}
std::vector<Vec3f> velocitiesAt(int f) {
    std::vector<Vec3f> v = positionsAt(f);
    for (auto& x : v) x = x * 2.5f;
    return v;
}
std::vector<float> widths() {
    std::vector<float> w(kPoints);
    for (size_t i = 0; i < kPoints; ++i) w[i] = 0.001f * float(i + 1);
    return w;
}

CurveCacheOptions options(int first, double fps) {
    CurveCacheOptions o;
    o.fps = fps;
    o.firstFrame = first;
    o.description = "merge test";
    o.dateWritten = "Thu Jan  1 00:00:00 2026";
    return o;
}

/// Frames [a, b] into `path`; `explicitVelocities` false lets the writer take backward
/// differences (zero on the file's first frame, as a chunk baked alone has them).
void writeRange(const fs::path& path, int a, int b, double fps = 24,
                bool explicitVelocities = true, std::vector<int32_t> counts = kCounts,
                std::vector<float> w = widths()) {
    CurveCacheWriter wr(path, counts, w, options(a, fps));
    for (int f = a; f <= b; ++f) {
        auto p = positionsAt(f);
        auto v = velocitiesAt(f);
        p.resize(wr.pointCount());
        v.resize(wr.pointCount());
        wr.writeFrame(p.data(), explicitVelocities ? v.data() : nullptr);
    }
    wr.finish();
}

const std::set<std::string> kNone;

TEST(CacheMerge, ChunksMergeIntoTheWholeCacheByteForByte) {
    ScratchDir dir;
    writeRange(dir / "whole.abc", 1, 10);
    writeRange(dir / "c2.abc", 4, 6);
    writeRange(dir / "c1.abc", 1, 3);
    writeRange(dir / "c3.abc", 7, 10);
    CacheMergeOptions mo;
    mo.dateWritten = "Thu Jan  1 00:00:00 2026";
    mo.expectFirst = 1;
    mo.expectLast = 10;
    // Given out of order: sorted by first frame.
    CacheMergeResult r =
        mergeCurveCaches({dir / "c3.abc", dir / "c1.abc", dir / "c2.abc"}, dir / "merged.abc", mo);
    EXPECT_EQ(r.firstFrame, 1);
    EXPECT_EQ(r.lastFrame, 10);
    EXPECT_EQ(r.frames, 10);
    EXPECT_EQ(r.chunks, 3u);
    EXPECT_EQ(r.points, kPoints);
    // Same listing: every dataset's bytes and key, the repeat (frame 5), the hard link of
    // frame 8 to frame 2's sample, the time sampling and the archive metadata.
    const auto whole = test::walkHdf5((dir / "whole.abc").string());
    const auto merged = test::walkHdf5((dir / "merged.abc").string());
    ASSERT_GT(whole.size(), 40u);
    EXPECT_EQ(merged, whole);
    EXPECT_TRUE(test::sameObject((dir / "merged.abc").string(),
                                 "/ABC/hair/dense/.prop/.geom/P.smpi/0007",  // frame 8
                                 "/ABC/hair/dense/.prop/.geom/P.smpi/0001"));  // frame 2
    // And through the reader, sample by sample.
    CurveCacheReader a(dir / "whole.abc"), b(dir / "merged.abc");
    ASSERT_EQ(b.info().frames, 10);
    std::vector<Vec3f> pa, pb, va, vb;
    for (int s = 0; s < 10; ++s) {
        a.readPositions(s, pa);
        b.readPositions(s, pb);
        a.readVelocities(s, va);
        b.readVelocities(s, vb);
        EXPECT_EQ(0, std::memcmp(pa.data(), pb.data(), kPoints * sizeof(Vec3f))) << "sample " << s;
        EXPECT_EQ(0, std::memcmp(va.data(), vb.data(), kPoints * sizeof(Vec3f))) << "sample " << s;
        EXPECT_EQ(a.bounds(s).min, b.bounds(s).min);
        EXPECT_EQ(a.bounds(s).max, b.bounds(s).max);
    }
    EXPECT_EQ(a.widths(), b.widths());
}

TEST(CacheMerge, KeepsTheExactTimeSamplingOfFractionalRates) {
    // At 29.97 fps 1 / (1 / fps) is not fps: the merge must copy the stored seconds.
    ScratchDir dir;
    const double fps = 30000.0 / 1001.0 * 1.0000001;
    writeRange(dir / "whole.abc", 101, 106, fps);
    writeRange(dir / "a.abc", 101, 102, fps);
    writeRange(dir / "b.abc", 103, 106, fps);
    CacheMergeOptions mo;
    mo.dateWritten = "Thu Jan  1 00:00:00 2026";
    mergeCurveCaches({dir / "a.abc", dir / "b.abc"}, dir / "m.abc", mo);
    EXPECT_EQ(test::walkHdf5((dir / "m.abc").string()), test::walkHdf5((dir / "whole.abc").string()));
    CurveCacheReader r(dir / "m.abc");
    EXPECT_EQ(r.info().firstFrame, 101);
}

TEST(CacheMerge, CarriesTheChunksVelocitiesAsStored) {
    // Chunks whose writer took backward differences have zero velocities on their first
    // frame; the merge keeps what the chunks hold (it does not invent velocities).
    ScratchDir dir;
    writeRange(dir / "a.abc", 1, 3, 24, false);
    writeRange(dir / "b.abc", 4, 6, 24, false);
    mergeCurveCaches({dir / "a.abc", dir / "b.abc"}, dir / "m.abc");
    CurveCacheReader m(dir / "m.abc"), b(dir / "b.abc");
    std::vector<Vec3f> vm, vb;
    m.readVelocities(3, vm);
    b.readVelocities(0, vb);
    EXPECT_EQ(vm, vb);
    EXPECT_EQ(vm[1], Vec3f());
}

void expectMergeError(const ScratchDir& dir, const std::vector<fs::path>& chunks,
                      const std::vector<std::string>& needles, CacheMergeOptions mo = {}) {
    const size_t before = dir.entries();
    try {
        mergeCurveCaches(chunks, dir / "m.abc", mo);
        ADD_FAILURE() << "no error";
    } catch (const ValueError& e) {
        for (const auto& n : needles)
            EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " lacks " << n;
    }
    EXPECT_FALSE(fs::exists(dir / "m.abc"));
    EXPECT_EQ(dir.entries(), before) << "a temporary file was left behind";
}

TEST(CacheMerge, RefusesGapsOverlapsAndAnIncompleteShot) {
    ScratchDir dir;
    writeRange(dir / "a.abc", 1, 3);
    writeRange(dir / "b.abc", 4, 6);
    writeRange(dir / "c.abc", 8, 9);
    writeRange(dir / "d.abc", 3, 5);
    expectMergeError(dir, {dir / "a.abc", dir / "c.abc"}, {"c.abc", "frames 4-7 are missing"});
    expectMergeError(dir, {dir / "a.abc", dir / "d.abc"}, {"d.abc", "overlap", "a.abc"});
    CacheMergeOptions mo;
    mo.expectFirst = 1;
    mo.expectLast = 9;
    expectMergeError(dir, {dir / "a.abc", dir / "b.abc"}, {"frames 1-6", "expected 1-9", "last frames"}, mo);
    expectMergeError(dir, {}, {"no chunk"});
    expectMergeError(dir, {dir / "a.abc", dir / "a.abc"}, {"overlap"});
}

TEST(CacheMerge, RefusesChunksThatDisagree) {
    ScratchDir dir;
    writeRange(dir / "a.abc", 1, 3);
    writeRange(dir / "topo.abc", 4, 6, 24, true, {3, 5, 2, 3});
    writeRange(dir / "rate.abc", 4, 6, 25);
    auto w = widths();
    w[7] = 0.5f;
    writeRange(dir / "width.abc", 4, 6, 24, true, kCounts, w);
    writeRange(dir / "nowidth.abc", 4, 6, 24, true, kCounts, {});
    expectMergeError(dir, {dir / "a.abc", dir / "topo.abc"}, {"topo.abc", "nVertices", "a.abc"});
    expectMergeError(dir, {dir / "a.abc", dir / "rate.abc"}, {"rate.abc", "time per sample", "25 fps"});
    expectMergeError(dir, {dir / "a.abc", dir / "width.abc"}, {"width.abc", "widths"});
    expectMergeError(dir, {dir / "a.abc", dir / "nowidth.abc"}, {"nowidth.abc", "width"});
    // The attribute list names everything compared, so a new reader attribute is noticed.
    std::vector<std::string> names;
    for (auto& a : cacheStaticAttributes(dir / "a.abc")) names.push_back(a.name);
    EXPECT_EQ(names, (std::vector<std::string>{"curves object", "application", "description",
                                                "time per sample", "nVertices", "curve type", "wrap",
                                                "basis", "width scope", "widths", "velocities stored", "back end",
                                                "metres per unit", "uv"}));
}

TEST(CacheMerge, RefusesToOverwriteAChunkAndStopsOnCancel) {
    ScratchDir dir;
    writeRange(dir / "a.abc", 1, 3);
    writeRange(dir / "b.abc", 4, 6);
    EXPECT_THROW(mergeCurveCaches({dir / "a.abc", dir / "b.abc"}, dir / "b.abc"), ValueError);
    CurveCacheReader still(dir / "b.abc");
    EXPECT_EQ(still.info().frames, 3);

    struct CancelAfter : Progress {
        void report(const std::string&, int64_t done, int64_t) override {
            if (done == 4) requestCancel();
        }
    } cancel;
    const size_t before = dir.entries();
    EXPECT_THROW(mergeCurveCaches({dir / "a.abc", dir / "b.abc"}, dir / "m.abc", {}, &cancel),
                 Cancelled);
    EXPECT_FALSE(fs::exists(dir / "m.abc"));
    EXPECT_EQ(dir.entries(), before);
}

}  // namespace
}  // namespace hairsr
