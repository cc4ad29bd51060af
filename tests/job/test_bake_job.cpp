// SPDX-License-Identifier: GPL-3.0-or-later
// The job layer: options resolved against the scene before any set-up (usage errors), output
// paths checked, guide caches validated, and farm chunks: frame ranges of one job reading one
// guide cache are bit-identical, positions and velocities, to the same frames of the whole job.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"
#include "io/scene/scene_file.h"
#include "job/bake_job.h"
#include "job/cache_sink.h"

using namespace hairsr;
namespace fs = std::filesystem;

namespace {

const fs::path kExample = fs::path(HAIRSR_SOURCE_DIR) / "examples" / "01_head_shake" / "scene.json";

fs::path freshDir(const std::string& name) {
    // Per process: ctest runs the cases of this file in parallel processes.
    const fs::path d = fs::temp_directory_path() / ("hairsr_test_job_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

/// Keeps every frame in memory.
struct MemorySink : FrameSink {
    BakeLayout layout;
    std::map<int, std::pair<std::vector<Vec3f>, std::vector<Vec3f>>> frames;
    bool finished = false;
    void begin(const BakeLayout& l) override { layout = l; }
    void write(int f, const std::vector<Vec3f>& p, const std::vector<Vec3f>& v) override { frames[f] = {p, v}; }
    void finish() override { finished = true; }
};

bool sameBits(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3f)) == 0;
}

MemorySink bake(const SceneDesc& scene, BakeOptions o) {
    o.threads = 2;
    BakeJob job(scene, planBake(scene, o));
    MemorySink sink;
    job.run(sink);
    EXPECT_TRUE(sink.finished);
    return sink;
}

/// The example's guides simulated once into a cache (shared by the tests, as farm chunks share it).
const fs::path& guideCache() {
    static const fs::path file = [] {
        const fs::path dir = freshDir("guides");
        const SceneDesc scene = loadScene(kExample);
        BakeOptions o;
        o.guidesOnly = true;
        o.threads = 2;
        BakeJob job(scene, planBake(scene, o));
        CacheSink sink(dir / "guides.abc");
        job.run(sink);
        return dir / "guides.abc";
    }();
    return file;
}

/// Bakes frames [1, last] whole and as the two halves.
void expectChunksEqualWhole(Method method, bool fromCache, int last) {
    SceneDesc scene = loadScene(kExample);
    scene.frameEnd = last;
    BakeOptions o;
    o.method = method;
    if (fromCache) o.guideCache = guideCache();
    const MemorySink whole = bake(scene, o);
    ASSERT_EQ(int(whole.frames.size()), last);
    for (FrameRange chunk : {FrameRange{1, last / 2}, FrameRange{last / 2 + 1, last}}) {
        o.frames = chunk;
        const MemorySink part = bake(scene, o);
        ASSERT_EQ(int(part.frames.size()), chunk.count());
        EXPECT_EQ(part.layout.curvePoints, whole.layout.curvePoints);
        EXPECT_EQ(part.layout.frames.first, chunk.first);
        for (const auto& [f, pv] : part.frames) {
            const auto& w = whole.frames.at(f);
            EXPECT_TRUE(sameBits(pv.first, w.first)) << methodName(method) << " frame " << f << " positions";
            EXPECT_TRUE(sameBits(pv.second, w.second)) << methodName(method) << " frame " << f << " velocities";
        }
    }
    // The chunk's first frame moves: its velocities came from the frame before it.
    bool moving = false;
    for (const Vec3f& v : whole.frames.at(last / 2 + 1).second) moving |= length(v) > 1e-3f;
    EXPECT_TRUE(moving);
}

}  // namespace

// Frames 1-24 and 25-48 as two jobs from one guide cache: exactly the frames of one 1-48 bake.
TEST(BakeJobChunks, SrChunksFromOneGuideCacheEqualTheWholeBake) { expectChunksEqualWhole(Method::Sr, true, 48); }

TEST(BakeJobChunks, BaselineChunksWithSimulatedGuidesEqualTheWholeBake) {
    expectChunksEqualWhole(Method::InterpFtl, false, 12);
}

TEST(BakeJobChunks, FullSimulationChunkEqualsTheSameFramesOfTheWholeSimulation) {
    SceneDesc scene = loadScene(kExample);
    scene.frameEnd = 10;
    BakeOptions o;
    o.method = Method::Sim;
    const MemorySink whole = bake(scene, o);
    o.frames = FrameRange{7, 10};
    const MemorySink part = bake(scene, o);
    ASSERT_EQ(part.frames.size(), 4u);
    for (const auto& [f, pv] : part.frames) {
        EXPECT_TRUE(sameBits(pv.first, whole.frames.at(f).first)) << f;
        EXPECT_TRUE(sameBits(pv.second, whole.frames.at(f).second)) << f;
    }
}

TEST(BakeJobChunks, CacheChunkEqualsTheWholeCacheInEveryProperty) {
    const fs::path dir = freshDir("cache_chunks");
    SceneDesc scene = loadScene(kExample);
    scene.frameEnd = 16;
    auto write = [&](const fs::path& out, std::optional<FrameRange> frames) {
        BakeOptions o;
        o.method = Method::Field;
        o.guideCache = guideCache();
        o.frames = frames;
        o.threads = 1;
        BakeJob job(scene, planBake(scene, o));
        CurveCacheOptions co;
        co.dateWritten = "test";
        CacheSink sink(out, co);
        job.run(sink);
    };
    write(dir / "whole.abc", std::nullopt);
    write(dir / "chunk.abc", FrameRange{9, 16});
    CurveCacheReader a(dir / "whole.abc"), b(dir / "chunk.abc");
    ASSERT_EQ(b.info().frames, 8);
    EXPECT_EQ(b.info().firstFrame, 9);
    EXPECT_EQ(a.info().nVertices, b.info().nVertices);
    EXPECT_EQ(a.info().fps, b.info().fps);
    EXPECT_EQ(a.widths(), b.widths());
    std::vector<Vec3f> pa, pb;
    for (int i = 0; i < 8; ++i) {
        a.readPositions(8 + i, pa);
        b.readPositions(i, pb);
        EXPECT_TRUE(sameBits(pa, pb)) << "frame " << 9 + i;
        a.readVelocities(8 + i, pa);
        b.readVelocities(i, pb);
        EXPECT_TRUE(sameBits(pa, pb)) << "frame " << 9 + i << " velocities";
        EXPECT_DOUBLE_EQ(a.sampleTime(8 + i), b.sampleTime(i));
        const Box3d ba = a.bounds(8 + i), bb = b.bounds(i);
        EXPECT_EQ(ba.min, bb.min);
        EXPECT_EQ(ba.max, bb.max);
    }
}

TEST(BakeOptions, FrameRangesParseOrAreUsageErrors) {
    EXPECT_EQ(parseFrameRange("5").first, 5);
    EXPECT_EQ(parseFrameRange("3-7").last, 7);
    EXPECT_EQ(parseFrameRange("-5--2").first, -5);
    EXPECT_EQ(parseFrameRange("-5--2").last, -2);
    for (const char* bad : {"5-3", "a-b", "", "1-", "-", "1-2-3", "2147483647", "1 - 2", "99999999999999999999"})
        EXPECT_THROW(parseFrameRange(bad), UsageError) << bad;
    try {
        parseFrameRange("5-3");
    } catch (const UsageError& e) {
        EXPECT_NE(std::string(e.what()).find("--frames \"5-3\""), std::string::npos) << e.what();
    }
}

TEST(BakeOptions, PlanResolvesTheSceneAndRefusesWhatContradictsIt) {
    const SceneDesc scene = loadScene(kExample);
    const BakePlan p = planBake(scene, {});
    EXPECT_EQ(p.method, Method::Sr);
    EXPECT_TRUE(fs::is_regular_file(p.model));
    EXPECT_EQ(p.frames.first, 1);
    EXPECT_EQ(p.frames.last, 48);
    EXPECT_EQ(p.guides, GuideSource::Simulate);
    BakeOptions o;
    o.frames = FrameRange{40, 60};
    EXPECT_THROW(planBake(scene, o), UsageError);
    o = {};
    o.method = Method::Sim;
    o.guideCache = guideCache();
    EXPECT_THROW(planBake(scene, o), UsageError);
    o = {};
    o.model = "no_such_model.hsrm";
    EXPECT_THROW(planBake(scene, o), ModelError);
    o = {};
    o.guideCache = guideCache();
    o.frames = FrameRange{1, 48};
    EXPECT_EQ(planBake(scene, o).guides, GuideSource::Cache);
    o.method = Method::Field;
    EXPECT_TRUE(planBake(scene, o).model.empty());
}

TEST(BakeOptions, OutputPathsAreCheckedBeforeAnyWork) {
    const fs::path dir = freshDir("outputs");
    const SceneDesc scene = loadScene(kExample);
    EXPECT_NO_THROW(checkOutputPath(scene, dir / "out.abc"));
    EXPECT_THROW(checkOutputPath(scene, dir, nullptr), UsageError);                     // a folder
    EXPECT_THROW(checkOutputPath(scene, dir / "out.txt"), UsageError);                  // not .abc
    EXPECT_THROW(checkOutputPath(scene, dir / "missing" / "out.abc"), UsageError);      // no folder
    EXPECT_THROW(checkOutputPath(scene, {}), UsageError);                               // none
    SceneDesc withCache = scene;
    withCache.guideCache = guideCache();
    EXPECT_THROW(checkOutputPath(withCache, guideCache()), UsageError);                 // an input
    fs::create_directories(dir / "x.abc");
    EXPECT_THROW(checkOutputPath(scene, dir / "x.abc"), UsageError);                    // a folder named .abc
}

TEST(GuideCaches, AShiftedFrameIsAnErrorNamingTheFrameAndGuide) {
    const fs::path dir = freshDir("shifted");
    // Copy the guide cache with frame 10 moved by 5 m.
    CurveCacheReader in(guideCache());
    CurveCacheOptions co;
    co.fps = in.info().fps;
    co.firstFrame = in.info().firstFrame;
    co.curvesName = "guides";
    co.dateWritten = "test";
    {
        CurveCacheWriter out(dir / "shifted.abc", in.info().nVertices, in.widths(), co);
        std::vector<Vec3f> p;
        for (int i = 0; i < in.info().frames; ++i) {
            in.readPositions(i, p);
            if (i == 9)
                for (Vec3f& x : p) x.x += 5.0f;
            out.writeFrame(p.data(), nullptr);
        }
        out.finish();
    }
    const SceneDesc scene = loadScene(kExample);
    BakeOptions o;
    o.method = Method::Field;
    o.guideCache = dir / "shifted.abc";
    o.threads = 1;
    BakeJob job(scene, planBake(scene, o));
    MemorySink sink;
    try {
        job.run(sink);
        FAIL() << "a guide cache with a shifted frame was baked";
    } catch (const ValueError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("frame 10"), std::string::npos) << m;
        EXPECT_NE(m.find("guide 0"), std::string::npos) << m;
    }
    EXPECT_FALSE(sink.finished);
    EXPECT_LT(sink.frames.size(), 10u);
}
