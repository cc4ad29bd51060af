// SPDX-License-Identifier: GPL-3.0-or-later
// copyCurveCache(): HDF5 -> Ogawa -> HDF5 changes no sample, and each option changes exactly
// what it says and nothing else.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/base/error.h"
#include "core/strand/resample.h"
#include "io/alembic/curve_cache.h"
#include "tests/io/alembic/test_util.h"

namespace hairsr {
namespace {

using test::ScratchDir;

/// Everything a reader can see of a cache, sample by sample.
struct Snapshot {
    CurveCacheInfo info;
    std::vector<std::vector<Vec3f>> p, v;
    std::vector<Box3d> bounds;
    std::vector<double> times;
    std::vector<float> widths;
    std::vector<Vec2f> uv;
    std::vector<int32_t> ids, guides;
    std::vector<float> clump;
};

Snapshot snap(const std::filesystem::path& f) {
    CurveCacheReader r(f);
    Snapshot s;
    s.info = r.info();
    for (int j = 0; j < s.info.frames; ++j) {
        s.p.emplace_back();
        s.v.emplace_back();
        r.readPositions(j, s.p.back());
        r.readVelocities(j, s.v.back());
        s.bounds.push_back(r.bounds(j));
        s.times.push_back(r.sampleTime(j));
    }
    s.widths = r.widths();
    s.uv = r.rootUVs();
    s.ids = r.strandIds();
    s.guides = r.guideIds();
    if (s.info.attribute("clump")) s.clump = r.attribute("clump").floats;
    return s;
}

/// A random 5-frame cache with every convention: units, uv, ids, an attribute, widths, given
/// velocities on some frames.
std::filesystem::path makeSource(const ScratchDir& dir) {
    std::mt19937 rng(99);
    std::uniform_real_distribution<float> u(-3.f, 3.f);
    std::vector<int32_t> nv(23);
    size_t points = 0;
    for (auto& n : nv) points += size_t(n = 2 + int32_t(rng() % 9));
    CurveCacheOptions o;
    o.fps = 30;
    o.firstFrame = -2;
    o.xformName = "hair";
    o.curvesName = "guides";
    o.metresPerUnit = 0.01;
    for (size_t c = 0; c < nv.size(); ++c) {
        o.rootUVs.push_back({float(c) / 23.f, 0.5f});
        o.strandIds.push_back(int32_t(c) * 3);
        o.guideIds.push_back(int32_t(c % 4) - 1);
    }
    CurveAttribute clump;
    clump.name = "clump";
    for (size_t c = 0; c < nv.size(); ++c) clump.floats.push_back(float(c) * 0.125f);
    o.attributes.push_back(clump);
    std::vector<float> widths(points);
    for (auto& w : widths) w = std::abs(u(rng)) * 0.01f;
    const auto file = dir / "source.abc";
    CurveCacheWriter w(file, nv, widths, o);
    std::vector<Vec3f> p(points), v(points);
    for (int j = 0; j < 5; ++j) {
        for (auto& q : p) q = {u(rng), u(rng), u(rng)};
        for (auto& q : v) q = {u(rng), u(rng), u(rng)};
        w.writeFrame(p.data(), j % 2 ? v.data() : nullptr);
    }
    w.finish();
    return file;
}

void expectSameSamples(const Snapshot& a, const Snapshot& b) {
    EXPECT_EQ(a.info.curvesPath, b.info.curvesPath);
    EXPECT_EQ(a.info.frames, b.info.frames);
    EXPECT_EQ(a.info.fps, b.info.fps);
    EXPECT_EQ(a.info.firstFrame, b.info.firstFrame);
    EXPECT_EQ(a.info.nVertices, b.info.nVertices);
    EXPECT_EQ(a.info.metresPerUnit, b.info.metresPerUnit);
    EXPECT_EQ(a.times, b.times);
    EXPECT_EQ(a.p, b.p);
    EXPECT_EQ(a.v, b.v);
    ASSERT_EQ(a.bounds.size(), b.bounds.size());
    for (size_t j = 0; j < a.bounds.size(); ++j) {
        EXPECT_EQ(a.bounds[j].min, b.bounds[j].min);
        EXPECT_EQ(a.bounds[j].max, b.bounds[j].max);
    }
    EXPECT_EQ(a.widths, b.widths);
    EXPECT_EQ(a.uv, b.uv);
    EXPECT_EQ(a.ids, b.ids);
    EXPECT_EQ(a.guides, b.guides);
    EXPECT_EQ(a.clump, b.clump);
}

TEST(CurveCacheCopy, Hdf5ToOgawaToHdf5ChangesNoSample) {
    ScratchDir dir;
    const auto src = makeSource(dir);
    CurveCacheCopyOptions toOgawa;
    toOgawa.format = CacheFormat::Ogawa;
    EXPECT_EQ(copyCurveCache(src, dir / "mid.abc", toOgawa), 5);
    CurveCacheCopyOptions back;  // HDF5 is the default
    EXPECT_EQ(copyCurveCache(dir / "mid.abc", dir / "back.abc", back), 5);
    const Snapshot a = snap(src), m = snap(dir / "mid.abc"), b = snap(dir / "back.abc");
    EXPECT_EQ(m.info.format, CacheFormat::Ogawa);
    EXPECT_EQ(b.info.format, CacheFormat::Hdf5);
    EXPECT_EQ(a.info.curvesPath, "/hair/guides");  // names are kept
    ASSERT_EQ(a.p.size(), 5u);
    EXPECT_FALSE(a.uv.empty());
    EXPECT_FALSE(a.clump.empty());
    expectSameSamples(a, m);
    expectSameSamples(a, b);
    EXPECT_EQ(test::dump(CurveCacheReader(src)).size(), test::dump(CurveCacheReader(dir / "back.abc")).size());
}

TEST(CurveCacheCopy, EachOptionChangesExactlyWhatItSays) {
    ScratchDir dir;
    const auto src = makeSource(dir);
    const Snapshot a = snap(src);
    auto copy = [&](const CurveCacheCopyOptions& o, const std::string& name) {
        copyCurveCache(src, dir / name, o);
        return snap(dir / name);
    };
    auto scaled = [](std::vector<std::vector<Vec3f>> x, double s) {
        for (auto& f : x)
            for (auto& q : f) q = Vec3f(Vec3d(q) * s);
        return x;
    };
    {  // unit scale: coordinates, velocities, widths, bounds; the units follow
        CurveCacheCopyOptions o;
        o.unitScale = 100;
        Snapshot b = copy(o, "scale.abc");
        EXPECT_EQ(b.p, scaled(a.p, 100));
        EXPECT_EQ(b.v, scaled(a.v, 100));
        for (size_t i = 0; i < a.widths.size(); ++i)
            EXPECT_EQ(b.widths[i], float(double(a.widths[i]) * 100));
        EXPECT_DOUBLE_EQ(b.info.metresPerUnit, 0.0001);
        Box3d box;
        for (auto& q : b.p[3]) box.extend(Vec3d(q));
        EXPECT_EQ(b.bounds[3].max, box.max);
        EXPECT_EQ(b.times, a.times);
        EXPECT_EQ(b.uv, a.uv);
        EXPECT_EQ(b.ids, a.ids);
        EXPECT_EQ(b.info.curvesPath, a.info.curvesPath);
    }
    {  // fps: the same samples, retimed; velocities (units/s) follow the new rate
        CurveCacheCopyOptions o;
        o.fps = 60;
        Snapshot b = copy(o, "fps.abc");
        EXPECT_EQ(b.info.fps, 60);
        EXPECT_EQ(b.info.firstFrame, -2);
        EXPECT_DOUBLE_EQ(b.times[1], -1.0 / 60);
        EXPECT_EQ(b.p, a.p);
        EXPECT_EQ(b.v, scaled(a.v, 2));
        EXPECT_EQ(b.widths, a.widths);
        EXPECT_EQ(b.info.metresPerUnit, a.info.metresPerUnit);
    }
    {  // first frame: the time of sample 0, nothing else
        CurveCacheCopyOptions o;
        o.firstFrame = 101;
        Snapshot b = copy(o, "first.abc");
        EXPECT_EQ(b.info.firstFrame, 101);
        EXPECT_DOUBLE_EQ(b.times[0], 101.0 / 30);
        EXPECT_EQ(b.info.fps, 30);
        EXPECT_EQ(b.p, a.p);
        EXPECT_EQ(b.v, a.v);
        EXPECT_EQ(b.widths, a.widths);
    }
    {  // one frame: that sample, at its own frame number
        CurveCacheCopyOptions o;
        o.frame = 3;
        Snapshot b = copy(o, "frame.abc");
        ASSERT_EQ(b.info.frames, 1);
        EXPECT_EQ(b.p[0], a.p[3]);
        EXPECT_EQ(b.v[0], a.v[3]);
        EXPECT_EQ(b.info.firstFrame, 1);
        EXPECT_THROW(copy([] { CurveCacheCopyOptions x; x.frame = 5; return x; }(), "no.abc"),
                     ValueError);
    }
    {  // samples: every curve resampled by arc length in every frame
        CurveCacheCopyOptions o;
        o.samples = 4;
        Snapshot b = copy(o, "samples.abc");
        EXPECT_EQ(b.info.nVertices, std::vector<int32_t>(a.info.nVertices.size(), 4));
        StrandSet s;
        s.offsets = {0};
        for (int32_t n : a.info.nVertices) s.offsets.push_back(s.offsets.back() + uint32_t(n));
        s.positions = a.p[2];
        EXPECT_EQ(b.p[2], resampleByArcLength(s, 4).positions);
        EXPECT_EQ(b.uv, a.uv);
        EXPECT_EQ(b.times, a.times);
    }
    {  // back end and units only
        CurveCacheCopyOptions o;
        o.format = CacheFormat::Ogawa;
        o.metresPerUnit = 0.001;
        Snapshot b = copy(o, "units.abc");
        EXPECT_EQ(b.info.format, CacheFormat::Ogawa);
        EXPECT_EQ(b.info.metresPerUnit, 0.001);
        EXPECT_EQ(b.p, a.p);
        EXPECT_EQ(b.v, a.v);
    }
    CurveCacheCopyOptions bad;
    bad.unitScale = 0;
    EXPECT_THROW(copyCurveCache(src, dir / "bad.abc", bad), ValueError);
    bad.unitScale = 1;
    bad.samples = 1;
    EXPECT_THROW(copyCurveCache(src, dir / "bad.abc", bad), ValueError);
}

}  // namespace
}  // namespace hairsr
