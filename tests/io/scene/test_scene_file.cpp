// SPDX-License-Identifier: GPL-3.0-or-later
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "core/base/error.h"
#include "io/scene/scene_data.h"
#include "io/scene/scene_file.h"

using namespace hairsr;
namespace fs = std::filesystem;

namespace {
const char* kGood = R"({
  "hairsr_scene": 1,
  "metres_per_unit": 0.01,
  "frames": {"start": 5, "end": 20, "fps": 30},
  "scalp": {"mesh": "meshes/head.obj", "object": "scalp"},
  "groom": {"file": "groom.hair", "format": "hair", "unit_scale": 2.0, "samples": 16},
  "colliders": [
    {"name": "head", "type": "mesh", "mesh": "meshes/head.obj", "attach": "head"},
    {"type": "sphere", "center": [0, 1, 0], "radius": 0.5, "attach": "static"},
    {"type": "capsule", "a": [0, 0, 0], "b": [0, 1, 0], "radius": 0.1, "attach": "own",
     "motion": {"keys": [{"frame": 1, "translation": [0, 0, 0]}, {"frame": 10, "translation": [1, 0, 0]}]}}
  ],
  "head_motion": {"pivot": [0, 1.6, 0], "keys": [
    {"frame": 1, "rotation_euler_deg": [0, 0, 0]},
    {"frame": 10, "rotation_euler_deg": [0, 90, 0], "translation": [0, 0.1, 0]}]},
  "sim": {"substeps": 8, "damping": 0.8, "gravity": [0, -9.81, 0], "hair_hair": true},
  "output": "out/shot.abc"
})";

std::string messageOf(const std::string& text) {
    try {
        parseScene(text, "/scenes/shot.json");
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(SceneFile, ParsesEverySection) {
    SceneDesc s = parseScene(kGood, "/scenes/shot.json");
    EXPECT_DOUBLE_EQ(s.metresPerUnit, 0.01);
    EXPECT_EQ(s.frameStart, 5);
    EXPECT_EQ(s.frameEnd, 20);
    EXPECT_EQ(s.frameCount(), 16);
    EXPECT_DOUBLE_EQ(s.fps, 30);
    EXPECT_EQ(s.scalp.path, fs::path("/scenes/meshes/head.obj"));
    EXPECT_EQ(s.scalp.object, "scalp");
    EXPECT_EQ(s.groom.path, fs::path("/scenes/groom.hair"));
    EXPECT_DOUBLE_EQ(s.groom.unitScale, 2.0);
    EXPECT_EQ(s.samples, 16u);
    ASSERT_EQ(s.colliders.size(), 3u);
    EXPECT_EQ(s.colliders[0].shape, ColliderShape::Mesh);
    EXPECT_EQ(s.colliders[1].attach, ColliderAttach::Static);
    EXPECT_EQ(s.colliders[2].attach, ColliderAttach::Own);
    EXPECT_NEAR(s.colliderTransform(s.colliders[2], 10).translation.x, 1.0, 1e-12);
    EXPECT_EQ(s.headMotion.keys().size(), 2u);
    Vec3d p = s.headMotion.at(10).apply({1, 1.6, 0});
    EXPECT_NEAR(p.x, 0.0, 1e-12);
    EXPECT_NEAR(p.z, -1.0, 1e-12);
    EXPECT_NEAR(p.y, 1.7, 1e-12);
    EXPECT_EQ(s.sim.substeps, 8);
    EXPECT_DOUBLE_EQ(s.sim.damping, 0.8);
    EXPECT_TRUE(s.sim.hairHair);
    EXPECT_EQ(s.output, fs::path("/scenes/out/shot.abc"));
}

TEST(SceneFile, RoundTripsThroughJson) {
    SceneDesc s = parseScene(kGood, "/scenes/shot.json");
    SceneDesc t = parseScene(sceneToJson(s, "/scenes"), "/scenes/shot.json");
    EXPECT_EQ(t.groom.path, s.groom.path);
    EXPECT_EQ(t.colliders.size(), s.colliders.size());
    EXPECT_EQ(t.sim.substeps, s.sim.substeps);
    EXPECT_NEAR(t.headMotion.at(7).apply({1, 2, 3}).x, s.headMotion.at(7).apply({1, 2, 3}).x, 1e-12);
}

TEST(SceneFile, UnknownKeysNameTheirPath) {
    EXPECT_NE(messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"colour":1})").find(": colour: unknown key"), std::string::npos);
    EXPECT_NE(messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair","unitscale":1}})").find("groom.unitscale: unknown key"), std::string::npos);
    std::string m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},
        "colliders":[{"type":"sphere","center":[0,0,0],"radius":1},{"type":"sphere","center":[0,0,0],"radius":1,"radus":2}]})");
    EXPECT_NE(m.find("colliders[1].radus: unknown key"), std::string::npos) << m;
    m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"sim":{"substep":3}})");
    EXPECT_NE(m.find("sim.substep: unknown key"), std::string::npos) << m;
}

TEST(SceneFile, WrongTypesAndValues) {
    std::string m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"colliders":[{"type":"sphere","center":[0,0,0],"radius":"big"}]})");
    EXPECT_NE(m.find("colliders[0].radius: expected a number, got a string"), std::string::npos) << m;
    m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"frames":{"start":1.5}})");
    EXPECT_NE(m.find("frames.start: expected an integer"), std::string::npos) << m;
    m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"sim":{"damping":2}})");
    EXPECT_NE(m.find("sim.damping"), std::string::npos) << m;
    m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"head_motion":{"keys":[{"frame":2},{"frame":1}]}})");
    EXPECT_NE(m.find("head_motion.keys[1].frame"), std::string::npos) << m;
    m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"colliders":[{"type":"cube"}]})");
    EXPECT_NE(m.find("colliders[0].type"), std::string::npos) << m;
    m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"colliders":[{"type":"sphere","center":[0,0],"radius":1}]})");
    EXPECT_NE(m.find("colliders[0].center: expected an array of 3 numbers"), std::string::npos) << m;
    m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"upres":{"field":"twist"}})");
    EXPECT_NE(m.find("upres.field: must be displacement or rotation"), std::string::npos) << m;
}

TEST(SceneFile, UpresFieldModeDefaultsToDisplacementAndRoundTrips) {
    SceneDesc s = parseScene(R"({"hairsr_scene":1,"groom":{"file":"g.hair"}})", "/scenes/a.json");
    EXPECT_EQ(s.upres.field, GiMode::Deformation);
    s = parseScene(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"upres":{"field":"rotation"}})", "/scenes/a.json");
    EXPECT_EQ(s.upres.field, GiMode::Rotation);
    EXPECT_EQ(parseScene(sceneToJson(s, "/scenes"), "/scenes/a.json").upres.field, GiMode::Rotation);
}

TEST(SceneFile, MeshColliderVoxelSizeIsOptionalPositiveAndRoundTrips) {
    const std::string head = R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"colliders":[)";
    SceneDesc s = parseScene(head + R"({"type":"mesh","mesh":"b.obj","voxel_size":0.002}]})", "/s/a.json");
    EXPECT_DOUBLE_EQ(s.colliders[0].voxelSize, 0.002);
    EXPECT_DOUBLE_EQ(parseScene(sceneToJson(s, "/s"), "/s/a.json").colliders[0].voxelSize, 0.002);
    EXPECT_EQ(parseScene(head + R"({"type":"mesh","mesh":"b.obj"}]})", "/s/a.json").colliders[0].voxelSize, 0.0);
    for (const char* bad : {"0", "-1", "1e999"}) {
        const std::string m = messageOf(head + R"({"type":"mesh","mesh":"b.obj","voxel_size":)" + bad + "}]}");
        EXPECT_NE(m.find("colliders[0].voxel_size"), std::string::npos) << bad << ": " << m;
    }
    // Only mesh colliders have voxels.
    const std::string m = messageOf(head + R"({"type":"sphere","center":[0,0,0],"radius":1,"voxel_size":1}]})");
    EXPECT_NE(m.find("colliders[0].voxel_size: unknown key"), std::string::npos) << m;
}

TEST(SceneFile, EveryMeshHasItsOwnUnitScale) {
    // A centimetre body in a metre scene: the scalp and the collider meshes scale on load.
    const fs::path dir = fs::temp_directory_path() / ("hairsr_scene_units_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::ofstream(dir / "tri.obj") << "v 0 0 0\nv 100 0 0\nv 0 100 0\nv 0 0 100\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::ofstream(dir / "g.obj") << "v 0 1 0\nv 0 1.1 0\nl 1 2\n";
    const std::string text = R"({"hairsr_scene":1,"groom":{"file":"g.obj"},
        "scalp":{"mesh":"tri.obj","unit_scale":0.01},
        "colliders":[{"type":"mesh","mesh":"tri.obj","unit_scale":0.01},{"type":"mesh","mesh":"tri.obj"}]})";
    const SceneDesc s = parseScene(text, dir / "scene.json");
    EXPECT_DOUBLE_EQ(s.scalp.unitScale, 0.01);
    EXPECT_DOUBLE_EQ(s.colliders[0].mesh.unitScale, 0.01);
    EXPECT_DOUBLE_EQ(s.colliders[1].mesh.unitScale, 1.0);
    const SceneDesc t = parseScene(sceneToJson(s, dir), dir / "scene.json");
    EXPECT_DOUBLE_EQ(t.scalp.unitScale, 0.01);
    EXPECT_DOUBLE_EQ(t.colliders[0].mesh.unitScale, 0.01);
    const SceneData d = loadSceneData(s);
    EXPECT_FLOAT_EQ(d.scalp.bounds().size().x, 1.0f);
    EXPECT_FLOAT_EQ(d.colliderMeshes[0].bounds().size().y, 1.0f);
    EXPECT_FLOAT_EQ(d.colliderMeshes[1].bounds().size().y, 100.0f);
    for (const char* bad : {"0", "-2", "\"cm\""}) {
        const std::string m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"scalp":{"mesh":"a.obj","unit_scale":)" +
                                        std::string(bad) + "}}");
        EXPECT_NE(m.find("scalp.unit_scale"), std::string::npos) << bad << ": " << m;
    }
    fs::remove_all(dir);
}

TEST(SceneFile, VersionAndRequiredFields) {
    EXPECT_NE(messageOf(R"({"groom":{"file":"g.hair"}})").find("hairsr_scene"), std::string::npos);
    EXPECT_NE(messageOf(R"({"hairsr_scene":2,"groom":{"file":"g.hair"}})").find("version 2 is not supported"), std::string::npos);
    EXPECT_NE(messageOf(R"({"hairsr_scene":1})").find("groom: missing"), std::string::npos);
    EXPECT_NE(messageOf("{not json").find("not valid JSON"), std::string::npos);
    EXPECT_NE(messageOf("[1,2]").find("expected an object"), std::string::npos);
    EXPECT_NE(messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"colliders":[{"type":"capsule","a":[0,0,0],"b":[0,1,0],"radius":1,"attach":"own"}]})").find("colliders[0].motion: missing"), std::string::npos);
}

TEST(SceneFile, MissingFileIsIoError) {
    EXPECT_THROW(loadScene("/nonexistent/dir/scene.json"), IoError);
}

TEST(SceneFile, SaveAndLoad) {
    SceneDesc s = parseScene(kGood, "/scenes/shot.json");
    fs::path dir = fs::temp_directory_path() / ("hairsr_scene_test_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    s.groom.path = dir / "groom.hair";
    saveScene(s, dir / "shot.json");
    SceneDesc t = loadScene(dir / "shot.json");
    EXPECT_EQ(t.groom.path, dir / "groom.hair");
    auto missing = missingSceneFiles(t);
    EXPECT_FALSE(missing.empty());
    fs::remove_all(dir);
}

TEST(SceneFile, GuideSubstepsAreAutoByDefaultAFixedCountOrAuto) {
    SceneDesc s = parseScene(R"({"hairsr_scene":1,"groom":{"file":"g.hair"}})", "/scenes/a.json");
    EXPECT_EQ(s.guideSubsteps, kGuideSubstepsAuto);
    EXPECT_TRUE(s.guideCache.empty());
    s = parseScene(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"guides":{"substeps":16}})", "/scenes/a.json");
    EXPECT_EQ(s.guideSubsteps, 16);
    EXPECT_EQ(s.sim.substeps, 4);  // the full simulation keeps its own
    EXPECT_TRUE(s.guideCache.empty());
    EXPECT_EQ(parseScene(sceneToJson(s, "/scenes"), "/scenes/a.json").guideSubsteps, 16);
    s = parseScene(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"guides":{"substeps":"auto","cache":"g.abc"}})", "/scenes/a.json");
    EXPECT_EQ(s.guideSubsteps, kGuideSubstepsAuto);
    EXPECT_EQ(s.guideCache, fs::path("/scenes/g.abc"));
    const SceneDesc t = parseScene(sceneToJson(s, "/scenes"), "/scenes/a.json");
    EXPECT_EQ(t.guideSubsteps, kGuideSubstepsAuto);
    EXPECT_EQ(t.guideCache, s.guideCache);
    for (const char* bad : {R"("fast")", "0", "1001", "2.5", "true"}) {
        const std::string m =
            messageOf(std::string(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"guides":{"substeps":)") + bad + "}}");
        EXPECT_NE(m.find("guides.substeps: must be \"auto\" or an integer in [1, 1000]"), std::string::npos) << bad << ": " << m;
    }
    EXPECT_NE(messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"guides":{"cache":""}})").find("guides.cache: must not be empty"),
              std::string::npos);
    EXPECT_NE(messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"guides":{"sub":1}})").find("guides.sub: unknown key"),
              std::string::npos);
}

TEST(SceneFile, UpAxisSetsGravitysDefaultUnlessGravityIsGiven) {
    SceneDesc s = parseScene(R"({"hairsr_scene":1,"groom":{"file":"g.hair"}})", "/scenes/a.json");
    EXPECT_EQ(s.upAxis, UpAxis::PosY);
    EXPECT_EQ(s.sim.gravity, Vec3d(0, -9.81, 0));
    const std::pair<const char*, Vec3d> cases[] = {{"+Z", {0, 0, -9.81}}, {"+X", {-9.81, 0, 0}}, {"-Y", {0, 9.81, 0}},
                                                   {"-Z", {0, 0, 9.81}}, {"-X", {9.81, 0, 0}}, {"+Y", {0, -9.81, 0}}};
    for (const auto& [name, g] : cases) {
        s = parseScene(std::string(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"up_axis":")") + name + "\"}", "/scenes/a.json");
        EXPECT_EQ(enumName(kUpAxisNames, s.upAxis), std::string(name));
        EXPECT_EQ(s.sim.gravity, g) << name;
        EXPECT_EQ(s.up() * -9.81, g) << name;
        const SceneDesc t = parseScene(sceneToJson(s, "/scenes"), "/scenes/a.json");
        EXPECT_EQ(t.upAxis, s.upAxis);
        EXPECT_EQ(t.sim.gravity, g);
    }
    // An explicit gravity wins whatever the up axis.
    s = parseScene(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"up_axis":"+Z","sim":{"gravity":[0,-1,0]}})", "/scenes/a.json");
    EXPECT_EQ(s.upAxis, UpAxis::PosZ);
    EXPECT_EQ(s.sim.gravity, Vec3d(0, -1, 0));
    const std::string m = messageOf(R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"up_axis":"z"})");
    EXPECT_NE(m.find("up_axis: must be +Y, +Z, +X, -X, -Y or -Z, got \"z\""), std::string::npos) << m;
}

TEST(SceneFile, DeformingCollidersNeedASequenceAndOnlyTheyHaveOne) {
    const std::string head = R"({"hairsr_scene":1,"groom":{"file":"g.hair"},"colliders":[)";
    const SceneDesc s = parseScene(
        head + R"({"type":"mesh","name":"body","mesh":"body_rest.obj","attach":"deforming","sequence":"body/body.####.obj"}]})",
        "/s/a.json");
    ASSERT_EQ(s.colliders.size(), 1u);
    EXPECT_EQ(s.colliders[0].attach, ColliderAttach::Deforming);
    EXPECT_EQ(s.colliders[0].sequence, fs::path("/s/body/body.####.obj"));
    EXPECT_TRUE(s.colliderTransform(s.colliders[0], 7).translation == Vec3d());
    // Round trip keeps the pattern, relative to the scene.
    EXPECT_NE(sceneToJson(s, "/s").find("\"sequence\": \"body/body.####.obj\""), std::string::npos);
    EXPECT_EQ(parseScene(sceneToJson(s, "/s"), "/s/a.json").colliders[0].sequence, s.colliders[0].sequence);

    std::string m = messageOf(head + R"({"type":"mesh","mesh":"b.obj","attach":"deforming"}]})");
    EXPECT_NE(m.find("colliders[0].sequence: missing"), std::string::npos) << m;
    m = messageOf(head + R"({"type":"mesh","mesh":"b.obj","attach":"static","sequence":"b.##.obj"}]})");
    EXPECT_NE(m.find("colliders[0].sequence: only a collider with \"attach\": \"deforming\""), std::string::npos) << m;
    m = messageOf(head + R"({"type":"mesh","mesh":"b.obj","sequence":"b.##.obj"}]})");  // attach defaults to head
    EXPECT_NE(m.find("colliders[0].sequence"), std::string::npos) << m;
    m = messageOf(head + R"({"type":"sphere","center":[0,0,0],"radius":1,"attach":"deforming","sequence":"b.#.obj"}]})");
    EXPECT_NE(m.find("colliders[0].attach: \"deforming\" needs \"type\": \"mesh\""), std::string::npos) << m;
    for (const char* bad : {"body.obj", "b#.##.obj", "\"\""}) {
        const std::string v = bad[0] == '"' ? std::string(bad) : "\"" + std::string(bad) + "\"";
        m = messageOf(head + R"({"type":"mesh","mesh":"b.obj","attach":"deforming","sequence":)" + v + "}]}");
        EXPECT_NE(m.find("colliders[0].sequence"), std::string::npos) << bad << ": " << m;
    }
    m = messageOf(head + R"({"type":"mesh","mesh":"b.obj","attach":"deforming","sequence":7}]})");
    EXPECT_NE(m.find("colliders[0].sequence"), std::string::npos) << m;
}

TEST(SceneFile, SequenceFramesArePaddedToTheRunOfHashes) {
    EXPECT_EQ(sequenceFramePath("/a/body.####.obj", 7), fs::path("/a/body.0007.obj"));
    EXPECT_EQ(sequenceFramePath("/a/body_#.obj", 12), fs::path("/a/body_12.obj"));
    EXPECT_EQ(sequenceFramePath("/a/##/b.###.obj", 3), fs::path("/a/##/b.003.obj"));  // only the file name
    EXPECT_EQ(sequenceFramePath("b.####.obj", -7), fs::path("b.-007.obj"));
}

TEST(SceneFile, MissingSequenceFramesAreListedInOneError) {
    const fs::path dir = fs::temp_directory_path() / ("hairsr_scene_seq_" + std::to_string(::getpid()));
    fs::create_directories(dir / "body");
    const char* tet = "v 0 0 0\nv 100 0 0\nv 0 100 0\nv 0 0 100\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    std::ofstream(dir / "rest.obj") << tet;
    for (int f : {1, 2, 4}) std::ofstream(sequenceFramePath(dir / "body/b.##.obj", f)) << tet;
    const SceneDesc s = parseScene(
        R"({"hairsr_scene":1,"groom":{"file":"g.obj"},"frames":{"start":1,"end":9},"colliders":[
            {"type":"mesh","mesh":"rest.obj","unit_scale":0.01,"attach":"deforming","sequence":"body/b.##.obj"}]})",
        dir / "scene.json");
    EXPECT_NO_THROW(checkColliderSequences(s, 1, 2));
    try {
        checkColliderSequences(s, 1, 9);
        ADD_FAILURE() << "no error for missing frames";
    } catch (const IoError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("colliders[0].sequence"), std::string::npos) << m;
        EXPECT_NE(m.find("6 of frames 1-9 missing"), std::string::npos) << m;
        EXPECT_NE(m.find("b.03.obj"), std::string::npos) << m;
        EXPECT_EQ(m.find("b.04.obj"), std::string::npos) << m;
        EXPECT_NE(m.find("..."), std::string::npos) << m;  // more than the first few
    }
    // A frame is read in the collider's units, scaled into scene units.
    const TriMesh m = readColliderFrame(s, 0, 4);
    EXPECT_FLOAT_EQ(m.bounds().size().x, 1.0f);
    EXPECT_THROW(readColliderFrame(s, 0, 5), IoError);
    fs::remove_all(dir);
}
