// SPDX-License-Identifier: GPL-3.0-or-later
// Deforming colliders through the whole bake: long hair over shoulders that rise and come back
// under it (a mesh sequence written by examples/03_shoulders/make_scene.py). On the written
// cache no dense sample is inside that frame's shoulders by more than the collision margin,
// measured by brute force against the frame's OBJ; the same shoulders taken as a static
// collider leave hair inside (so the measure can fail); a chunk equals the same frames of the
// whole bake; the shipped example passes on its first frames.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>

#include "io/alembic/curve_cache.h"
#include "io/mesh/mesh_import.h"
#include "io/scene/scene_data.h"
#include "io/scene/scene_file.h"
#include "job/bake_job.h"
#include "job/cache_sink.h"
#include "mesh_inside.h"

using namespace hairsr;
namespace fs = std::filesystem;

namespace {

const fs::path kSource(HAIRSR_SOURCE_DIR);

fs::path freshDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("hairsr_test_deform_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

/// Writes the shoulders scene into `dir` (8 frames, coarse voxels) with the body's `attach`.
fs::path writeScene(const fs::path& dir, const std::string& attach) {
    const std::string cmd = "/usr/bin/python3 '" + (kSource / "examples/03_shoulders/make_scene.py").string() + "' '" +
                            dir.string() + "' --frames 8 --dense 1200 --voxel 0.5 --method interp-ftl --attach " + attach;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return dir / "scene.json";
}

fs::path bakeToCache(const fs::path& sceneFile, const fs::path& out, std::optional<FrameRange> frames = {}) {
    const SceneDesc scene = loadScene(sceneFile);
    BakeOptions o;
    o.threads = 2;
    o.frames = frames;
    BakeJob job(scene, planBake(scene, o));
    CacheSink sink(out);
    job.run(sink);
    return out;
}

struct Inside {
    size_t samples = 0;       ///< dense samples deeper than the margin inside the body
    double deepest = 0;       ///< scene units (>= 0)
    int frames = 0;           ///< frames checked
};

/// Every sample of every frame of `cache` against that frame's body mesh in `sceneDir`.
Inside measure(const fs::path& cache, const fs::path& sceneDir, double margin) {
    CurveCacheReader r(cache);
    Inside in;
    std::vector<Vec3f> p;
    for (int s = 0; s < r.info().frames; ++s) {
        const int frame = r.info().firstFrame + s;
        const TriMesh body = readMesh(sequenceFramePath(sceneDir / "body/body.####.obj", frame));
        Box3d box;
        for (const Vec3f& v : body.vertices) box.extend(Vec3d(v));
        r.readPositions(s, p);
        for (const Vec3f& q : p) {
            const Vec3d x(q);
            if (x.x < box.min.x || x.y < box.min.y || x.z < box.min.z || x.x > box.max.x || x.y > box.max.y ||
                x.z > box.max.z)
                continue;
            const double d = test::bruteSignedDistance(body, x);
            if (d < -margin) {
                ++in.samples;
                in.deepest = std::max(in.deepest, -d);
            }
        }
        ++in.frames;
    }
    std::printf("%s: %zu sample(s) deeper than the margin inside the body over %d frames, deepest %.3f cm\n",
                cache.filename().string().c_str(), in.samples, in.frames, in.deepest);
    return in;
}

constexpr double kMargin = 0.05;  // the default sim.collision_margin, 0.5 mm, in centimetres

}  // namespace

TEST(DeformingColliders, NoDenseSampleInsideTheMovingShoulders) {
    const fs::path dir = freshDir("moving");
    const fs::path cache = bakeToCache(writeScene(dir, "deforming"), dir / "out.abc");
    const Inside in = measure(cache, dir, kMargin);
    EXPECT_EQ(in.frames, 8);
    EXPECT_EQ(in.samples, 0u) << "deepest " << in.deepest << " cm";
    fs::remove_all(dir);
}

TEST(DeformingColliders, TheSameShouldersAsAStaticColliderLeaveHairInside) {
    const fs::path dir = freshDir("static");
    const fs::path cache = bakeToCache(writeScene(dir, "static"), dir / "out.abc");
    const Inside in = measure(cache, dir, kMargin);
    EXPECT_GT(in.samples, 100u);
    EXPECT_GT(in.deepest, 1.0);  // cm
    fs::remove_all(dir);
}

TEST(DeformingColliders, AChunkEqualsTheSameFramesOfTheWholeBake) {
    const fs::path dir = freshDir("chunk");
    const fs::path sceneFile = writeScene(dir, "deforming");
    const fs::path whole = bakeToCache(sceneFile, dir / "whole.abc");
    const fs::path chunk = bakeToCache(sceneFile, dir / "chunk.abc", FrameRange{5, 8});
    CurveCacheReader a(whole), b(chunk);
    ASSERT_EQ(b.info().frames, 4);
    std::vector<Vec3f> pa, pb;
    for (int s = 0; s < 4; ++s) {
        a.readPositions(s + 4, pa);
        b.readPositions(s, pb);
        ASSERT_EQ(pa.size(), pb.size());
        EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Vec3f)), 0) << "positions, frame " << 5 + s;
        a.readVelocities(s + 4, pa);
        b.readVelocities(s, pb);
        EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Vec3f)), 0) << "velocities, frame " << 5 + s;
    }
    fs::remove_all(dir);
}

TEST(DeformingColliders, MissingFramesFailTheSetUpListingThem) {
    const fs::path dir = freshDir("missing");
    const fs::path sceneFile = writeScene(dir, "deforming");
    fs::remove(dir / "body/body.0003.obj");
    fs::remove(dir / "body/body.0006.obj");
    const SceneDesc scene = loadScene(sceneFile);
    BakeOptions o;
    o.frames = FrameRange{1, 2};
    EXPECT_NO_THROW(BakeJob(scene, planBake(scene, o)));  // frames 1-2 need only 1 and 2
    o.frames.reset();
    try {
        BakeJob job(scene, planBake(scene, o));
        ADD_FAILURE() << "no error";
    } catch (const IoError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("colliders[1].sequence"), std::string::npos) << m;
        EXPECT_NE(m.find("2 of frames 1-8 missing"), std::string::npos) << m;
        EXPECT_NE(m.find("body.0003.obj, "), std::string::npos) << m;
        EXPECT_NE(m.find("body.0006.obj"), std::string::npos) << m;
    }
    fs::remove_all(dir);
}

TEST(DeformingColliders, TheShoulderExampleKeepsHairOutOnItsFirstFrames) {
    const fs::path example = kSource / "examples/03_shoulders";
    const fs::path dir = freshDir("example");
    const fs::path cache = bakeToCache(example / "scene.json", dir / "shoulders.abc", FrameRange{1, 6});
    const Inside in = measure(cache, example, kMargin);
    EXPECT_EQ(in.frames, 6);
    EXPECT_EQ(in.samples, 0u) << "deepest " << in.deepest << " cm";
    fs::remove_all(dir);
}
