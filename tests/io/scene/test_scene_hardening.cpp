// SPDX-License-Identifier: GPL-3.0-or-later
// Hostile scene files: numbers no double holds, huge strings and keys, files larger than any
// scene, absurd nesting, integers that do not fit. Each gives one short SceneError naming the
// file and the key; none becomes an "internal error", a huge message or a huge allocation.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/base/error.h"
#include "io/scene/scene_file.h"

using namespace hairsr;
namespace fs = std::filesystem;

namespace {

std::string sceneWith(const std::string& frames, const std::string& groomFormat = "hair") {
    return R"({"hairsr_scene": 1, "frames": )" + frames +
           R"(, "groom": {"file": "g.hair", "format": ")" + groomFormat + R"("}})";
}

/// The message of the SceneError parseScene throws (fails the test for anything else).
std::string sceneError(const std::string& text) {
    try {
        parseScene(text, "/scenes/shot.json");
    } catch (const SceneError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "not a SceneError: " << e.what();
        return e.what();
    }
    ADD_FAILURE() << "no error";
    return "";
}

class SceneFiles : public ::testing::Test {
protected:
    void SetUp() override {
        mDir = fs::temp_directory_path() / ("hairsr_scene_hard_" + std::to_string(::getpid()));
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    fs::path write(const std::string& name, const std::string& text) {
        const fs::path p = mDir / name;
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }
    fs::path mDir;
};

TEST(SceneHardening, NumberOverflowNamesTheKey) {
    const std::string m = sceneError(sceneWith(R"({"start": 1, "end": 2, "fps": 1e999})"));
    EXPECT_EQ(m.rfind("/scenes/shot.json: frames.fps: ", 0), 0u) << m;
    EXPECT_NE(m.find("1e999"), std::string::npos) << m;
}

TEST(SceneHardening, NumberOverflowInAnArrayNamesTheElement) {
    const std::string m = sceneError(
        R"({"hairsr_scene": 1, "groom": {"file": "g.hair"}, "colliders": [{"type": "sphere", "center": [0, 1, 0], "radius": 1}, {"type": "sphere", "center": [0, -1e400, 0], "radius": 1}]})");
    EXPECT_EQ(m.rfind("/scenes/shot.json: colliders[1].center[1]: ", 0), 0u) << m;
}

TEST(SceneHardening, SyntaxErrorNamesTheKeyItIsIn) {
    const std::string m = sceneError(R"({"hairsr_scene": 1, "frames": {"start": 1, "fps": 2x}})");
    EXPECT_EQ(m.rfind("/scenes/shot.json: not valid JSON (in frames.fps): ", 0), 0u) << m;
}

TEST(SceneHardening, HugeStringValueIsQuotedShort) {
    const std::string huge(8u << 20, 'q');  // 8 MiB: parsed (below the file size limit)
    const std::string m = sceneError(sceneWith(R"({"start": 1})", huge));
    EXPECT_LT(m.size(), 400u);
    EXPECT_NE(m.find("groom.format"), std::string::npos) << m.substr(0, 300);
    EXPECT_NE(m.find("(8388608 bytes)"), std::string::npos) << m.substr(0, 300);
}

TEST(SceneHardening, HugeUnknownKeyIsQuotedShort) {
    const std::string key(1u << 20, 'k');
    const std::string m = sceneError(R"({"hairsr_scene": 1, "groom": {"file": "g.hair"}, ")" + key + R"(": 1})");
    EXPECT_LT(m.size(), 400u);
    EXPECT_NE(m.find("unknown key"), std::string::npos) << m.substr(0, 300);
}

TEST(SceneHardening, IntegerThatDoesNotFitIsRefused) {
    // 2^32 + 5 would read as 5 through a silent int conversion.
    const std::string m = sceneError(sceneWith(R"({"start": 4294967301})"));
    EXPECT_EQ(m.rfind("/scenes/shot.json: frames.start: integer out of range", 0), 0u) << m;
    EXPECT_NE(sceneError(sceneWith(R"({"start": -9223372036854775807})")).find("out of range"),
              std::string::npos);
    const std::string v = sceneError(R"({"hairsr_scene": 4294967297, "groom": {"file": "g"}})");
    EXPECT_NE(v.find("version 4294967297 is not supported"), std::string::npos) << v;
}

TEST(SceneHardening, DeepNestingIsRefused) {
    const std::string deep = R"({"hairsr_scene": 1, "x": )" + std::string(100000, '[') +
                             std::string(100000, ']') + "}";
    const std::string m = sceneError(deep);
    EXPECT_NE(m.find("nested deeper than"), std::string::npos) << m.substr(0, 300);
}

TEST_F(SceneFiles, TooLargeFileIsRefusedBeforeParsing) {
    // A 100 MB string value (issue 16): refused by its size before it is read, with a short
    // message.
    std::string text = R"({"hairsr_scene": 1, "groom": {"file": "g.hair", "format": ")";
    text += std::string(100u << 20, 'z');
    text += R"("}})";
    const fs::path p = write("big.json", text);
    text.clear();
    text.shrink_to_fit();
    try {
        loadScene(p);
        FAIL() << "no error";
    } catch (const SceneError& e) {
        const std::string m = e.what();
        EXPECT_EQ(m.rfind(p.string() + ": ", 0), 0u) << m;
        EXPECT_NE(m.find("too large for a scene file"), std::string::npos) << m;
        EXPECT_LT(m.size(), 300u);
    }
}

TEST_F(SceneFiles, OverflowInAFileNamesFileAndKey) {
    const fs::path p = write("fps.json", sceneWith(R"({"fps": 1e999})"));
    try {
        loadScene(p);
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(std::string(e.what()).rfind(p.string() + ": frames.fps: ", 0), 0u) << e.what();
    }
}

}  // namespace
