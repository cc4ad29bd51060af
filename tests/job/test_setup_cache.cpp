// SPDX-License-Identifier: GPL-3.0-or-later
// The set-up cache (job/setup_cache.h): mesh level sets written to a .vdb file and read back
// answer every query bit for bit as the built ones, a bake that reads them is bit-identical to
// one that builds them, and a file that does not match the scene (voxel size, mesh, unit scale,
// a damaged file) is rebuilt with a warning naming the file, the collider and what differs.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "core/collide/mesh_level_set.h"
#include "core/pipeline/colliders.h"
#include "io/scene/scene_data.h"
#include "io/scene/scene_file.h"
#include "job/bake_job.h"
#include "job/setup_cache.h"

using namespace hairsr;
namespace fs = std::filesystem;

namespace {

const fs::path kExample = fs::path(HAIRSR_SOURCE_DIR) / "examples" / "01_head_shake" / "scene.json";

fs::path freshDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("hairsr_test_setup_cache_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

/// The example with a coarse head level set (fast to build) and a few frames.
SceneDesc smallScene(double voxel = 0.01) {
    SceneDesc s = loadScene(kExample);
    s.frameEnd = 4;
    for (ColliderDesc& c : s.colliders)
        if (c.shape == ColliderShape::Mesh) c.voxelSize = voxel;
    return s;
}

struct MemorySink : FrameSink {
    std::map<int, std::pair<std::vector<Vec3f>, std::vector<Vec3f>>> frames;
    void write(int f, const std::vector<Vec3f>& p, const std::vector<Vec3f>& v) override { frames[f] = {p, v}; }
};

bool sameBits(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3f)) == 0;
}

struct Baked {
    MemorySink sink;
    BakeSetupStats setup;
    BakeStats stats;
    std::map<std::string, int64_t> warnings;
};

Baked bake(const SceneDesc& scene, const fs::path& setupCache) {
    BakeOptions o;
    o.method = Method::InterpFtl;  // no model needed; the post-process pushes hair out of the head
    o.threads = 2;
    o.setupCache = setupCache;
    Progress progress;
    BakeJob job(scene, planBake(scene, o), &progress);
    Baked b;
    b.stats = job.run(b.sink);
    b.setup = job.setupStats();
    for (const auto& [w, n] : progress.warnings())
        if (w.rfind("set-up cache", 0) == 0) b.warnings[w] = n;  // the cache's own warnings
    return b;
}

std::string allWarnings(const Baked& b) {
    std::string s;
    for (const auto& [w, n] : b.warnings) s += w + "\n";
    return s;
}

void expectSameFrames(const Baked& a, const Baked& b, const std::string& what) {
    ASSERT_EQ(a.sink.frames.size(), b.sink.frames.size()) << what;
    for (const auto& [f, pv] : a.sink.frames) {
        EXPECT_TRUE(sameBits(pv.first, b.sink.frames.at(f).first)) << what << ": frame " << f << " positions";
        EXPECT_TRUE(sameBits(pv.second, b.sink.frames.at(f).second)) << what << ": frame " << f << " velocities";
    }
}

}  // namespace

TEST(SetupCache, StoredLevelSetAnswersEveryQueryBitForBit) {
    const fs::path dir = freshDir("roundtrip");
    const SceneData data = loadSceneData(smallScene());
    const TriMesh& head = data.colliderMeshes.at(0);
    const auto built = makeMeshCollider(head, 0.01);
    ASSERT_TRUE(isMeshLevelSet(*built));
    writeMeshLevelSets(dir / "ls.vdb", {{"head", {{"k", "v"}}, built.get()}}, {{"file", "key"}});
    LevelSetKey fileKey;
    std::vector<StoredLevelSet> read = readMeshLevelSets(dir / "ls.vdb", &fileKey);
    ASSERT_EQ(read.size(), 1u);
    EXPECT_EQ(read[0].name, "head");
    EXPECT_EQ(read[0].key, (LevelSetKey{{"k", "v"}}));
    EXPECT_EQ(fileKey, (LevelSetKey{{"file", "key"}}));
    ASSERT_TRUE(isMeshLevelSet(*read[0].collider));
    const Box3d b = built->restBounds(), r = read[0].collider->restBounds();
    EXPECT_TRUE(b.min == r.min && b.max == r.max);
    // Inside, near the surface, in the band and far outside: distance and normal, as bits.
    std::mt19937 rng(7);
    const Vec3d lo = b.min - b.size() * 0.3, hi = b.max + b.size() * 0.3;
    std::uniform_real_distribution<double> ux(lo.x, hi.x), uy(lo.y, hi.y), uz(lo.z, hi.z);
    int inside = 0;
    for (int i = 0; i < 20000; ++i) {
        const Vec3d p(ux(rng), uy(rng), uz(rng));
        Vec3d na, nb;
        const double da = built->signedDistance(p, &na), db = read[0].collider->signedDistance(p, &nb);
        inside += da < 0;
        ASSERT_EQ(std::memcmp(&da, &db, sizeof da), 0) << "distance at point " << i;
        ASSERT_TRUE(na == nb) << "normal at point " << i;
    }
    EXPECT_GT(inside, 100);  // the sample reaches inside the head
    // Not a mesh level set, and not a level-set file.
    std::ofstream(dir / "junk.vdb") << "not an OpenVDB file";
    EXPECT_THROW(readMeshLevelSets(dir / "junk.vdb"), FormatError);
    EXPECT_THROW(readMeshLevelSets(dir / "missing.vdb"), IoError);
}

TEST(SetupCache, BakeReadingTheCacheIsBitIdenticalToOneBuildingIt) {
    const fs::path dir = freshDir("bake");
    const fs::path file = dir / "setup.vdb";
    const SceneDesc scene = smallScene();
    const Baked plain = bake(scene, {});
    EXPECT_FALSE(plain.setup.setupCache);
    EXPECT_GT(plain.stats.samplesPushed, 0u) << "the head must push hair out, or the level set is not tested";

    const Baked first = bake(scene, file);  // no file yet: built and written
    EXPECT_TRUE(first.setup.setupCache);
    EXPECT_EQ(first.setup.levelSetsBuilt, 1);
    EXPECT_EQ(first.setup.levelSetsLoaded, 0);
    EXPECT_TRUE(first.setup.setupCacheWritten);
    ASSERT_TRUE(fs::is_regular_file(file));
    EXPECT_TRUE(first.warnings.empty()) << allWarnings(first);

    const auto written = fs::last_write_time(file);
    const Baked second = bake(scene, file);  // read back
    EXPECT_EQ(second.setup.levelSetsLoaded, 1);
    EXPECT_EQ(second.setup.levelSetsBuilt, 0);
    EXPECT_FALSE(second.setup.setupCacheWritten);
    EXPECT_EQ(fs::last_write_time(file), written);
    EXPECT_TRUE(second.warnings.empty()) << allWarnings(second);

    expectSameFrames(plain, first, "building the cache");
    expectSameFrames(plain, second, "reading the cache");
    // No temporary file left beside it.
    int files = 0;
    for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 1);
}

TEST(SetupCache, AMismatchIsRebuiltWithAWarningNamingFileColliderAndField) {
    const fs::path dir = freshDir("mismatch");
    const fs::path file = dir / "setup.vdb";
    SceneDesc scene = smallScene(0.01);
    bake(scene, file);

    auto expectRebuilt = [&](const SceneDesc& s, const std::vector<std::string>& named) {
        const Baked b = bake(s, file);
        EXPECT_EQ(b.setup.levelSetsBuilt, 1);
        EXPECT_EQ(b.setup.levelSetsLoaded, 0);
        EXPECT_TRUE(b.setup.setupCacheWritten);
        ASSERT_EQ(b.warnings.size(), 1u) << allWarnings(b);
        const std::string w = b.warnings.begin()->first;
        for (const std::string& n : named) EXPECT_NE(w.find(n), std::string::npos) << n << " not in: " << w;
        // The rewritten file now matches: the next bake reads it, bit-identical to a plain bake.
        const Baked again = bake(s, file);
        EXPECT_EQ(again.setup.levelSetsLoaded, 1);
        EXPECT_TRUE(again.warnings.empty()) << allWarnings(again);
        expectSameFrames(b, again, "after the rebuild");
    };
    // Another voxel size.
    expectRebuilt(smallScene(0.012), {file.string(), "'head' (colliders[0])", "voxel_size", "does not match"});
    // The mesh scaled (unit_scale, and so its content).
    SceneDesc scaled = smallScene(0.012);
    scaled.colliders[0].mesh.unitScale = 1.001;
    expectRebuilt(scaled, {"'head'", "unit_scale", "mesh_hash"});
    // A damaged file.
    { std::ofstream(file, std::ios::trunc) << "garbage"; }
    expectRebuilt(smallScene(0.012), {file.string(), "not a readable OpenVDB file"});
}

TEST(SetupCache, ASceneWithoutMeshCollidersWritesNothing) {
    const fs::path dir = freshDir("nomesh");
    SceneDesc scene = smallScene();
    std::vector<ColliderDesc> analytic;
    for (const ColliderDesc& c : scene.colliders)
        if (c.shape != ColliderShape::Mesh) analytic.push_back(c);
    scene.colliders = analytic;
    const Baked b = bake(scene, dir / "setup.vdb");
    EXPECT_EQ(b.setup.levelSetsBuilt, 0);
    EXPECT_FALSE(fs::exists(dir / "setup.vdb"));
}
