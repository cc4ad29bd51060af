// SPDX-License-Identifier: GPL-3.0-or-later
// Runs the built tools as a user would and checks exit codes, the one-line errors, stdout
// carrying data only, and that a failed run leaves no output file behind.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/alembic/curve_cache.h"

namespace fs = std::filesystem;

namespace {

struct Result {
    int code = -1;
    std::string out, err;
};

Result run(const std::string& args) {
    static int n = 0;
    const fs::path dir = fs::temp_directory_path();
    const fs::path o = dir / ("hairsr_cli_out_" + std::to_string(::getpid()) + "_" + std::to_string(n));
    const fs::path e = dir / ("hairsr_cli_err_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    const std::string cmd = args + " >" + o.string() + " 2>" + e.string() + " </dev/null";
    int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    auto slurp = [](const fs::path& p) {
        std::ifstream in(p);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    };
    r.out = slurp(o);
    r.err = slurp(e);
    fs::remove(o);
    fs::remove(e);
    return r;
}

std::string hairsrBin() { return std::string(HAIRSR_BIN_DIR) + "/hairsr"; }
std::string bakeBin() { return std::string(HAIRSR_BIN_DIR) + "/hairsr-bake"; }
std::string example() { return std::string(HAIRSR_SOURCE_DIR) + "/examples/01_head_shake"; }

class CliTest : public ::testing::Test {
protected:
    void SetUp() override {
        mDir = fs::temp_directory_path() / ("hairsr_cli_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    /// Writes a scene into the temp dir that uses the example's files.
    fs::path scene(const std::string& body, const std::string& name = "scene.json") {
        fs::path p = mDir / name;
        std::ofstream(p) << body;
        return p;
    }
    std::string ex(const std::string& f) const { return "\"" + (fs::path(example()) / f).string() + "\""; }
    /// No file at all in the temp dir except the scene and named inputs (no partial cache).
    size_t abcFiles() const {
        size_t n = 0;
        for (auto& e : fs::directory_iterator(mDir))
            if (e.path().string().find(".abc") != std::string::npos) ++n;
        return n;
    }
    fs::path mDir;
};

std::string readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::string lines(const std::string& s) {
    size_t n = 0;
    for (char c : s) n += c == '\n';
    return std::to_string(n);
}

}  // namespace

TEST_F(CliTest, HelpAndVersionExitZero) {
    EXPECT_EQ(run(hairsrBin() + " --help").code, 0);
    EXPECT_EQ(run(bakeBin() + " --help").code, 0);
    Result v = run(hairsrBin() + " --version");
    EXPECT_EQ(v.code, 0);
    EXPECT_NE(v.out.find("hairsr"), std::string::npos);
}

TEST_F(CliTest, UsageErrorsExitTwoWithOneLine) {
    Result r = run(hairsrBin() + " frobnicate");
    EXPECT_EQ(r.code, 2);
    EXPECT_EQ(lines(r.err), "1") << r.err;
    r = run(hairsrBin() + " info");
    EXPECT_EQ(r.code, 2);
    r = run(bakeBin());
    EXPECT_EQ(r.code, 2);
    r = run(bakeBin() + " scene.json --progress=sideways");
    EXPECT_EQ(r.code, 2);
}

TEST_F(CliTest, InfoOnMissingOrGarbageFileFails) {
    Result r = run(hairsrBin() + " info " + (mDir / "nope.hair").string());
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("nope.hair"), std::string::npos);
    std::ofstream(mDir / "junk.hair") << "this is not a hair file";
    r = run(hairsrBin() + " info " + (mDir / "junk.hair").string());
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(lines(r.err), "1") << r.err;
    EXPECT_TRUE(r.out.empty());
}

TEST_F(CliTest, ConvertThenInfoJson) {
    const fs::path out = mDir / "groom.abc";
    Result r = run(hairsrBin() + " convert " + ex("groom.hair") + " --samples 8 -o " + out.string() + " --progress none");
    ASSERT_EQ(r.code, 0) << r.err;
    r = run(hairsrBin() + " info --json " + out.string());
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("\"strands\": 3000"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"max\": 8"), std::string::npos) << r.out;
    // And back: a cache read as a groom (its first frame).
    const fs::path back = mDir / "back.data";
    r = run(hairsrBin() + " convert " + out.string() + " -o " + back.string() + " --progress none");
    ASSERT_EQ(r.code, 0) << r.err;
    r = run(hairsrBin() + " info --json " + back.string());
    EXPECT_NE(r.out.find("\"strands\": 3000"), std::string::npos) << r.out;
}

TEST_F(CliTest, SceneCheckNamesTheKeyPath) {
    fs::path s = scene(R"({"hairsr_scene": 1, "groom": {"file": )" + ex("groom.hair") + R"(, "samples": 8},
        "colliders": [{"type": "sphere", "center": [0, 1.6, 0], "radius": 0.1, "radus": 3}]})");
    Result r = run(hairsrBin() + " scene check " + s.string());
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("colliders[0].radus: unknown key"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), "1") << r.err;
}

TEST_F(CliTest, BakeMissingFileExitsOneAndLeavesNoCache) {
    fs::path s = scene(R"({"hairsr_scene": 1, "groom": {"file": "missing.hair"}})");
    const fs::path out = mDir / "out.abc";
    Result r = run(bakeBin() + " " + s.string() + " -o " + out.string() + " --method interp --progress none");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("missing.hair"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), "1") << r.err;
    EXPECT_EQ(abcFiles(), 0u);
}

TEST_F(CliTest, BakeWrongKeyExitsOne) {
    fs::path s = scene(R"({"hairsr_scene": 1, "groom": {"file": )" + ex("groom.hair") + R"(}, "frmaes": {"start": 1}})");
    Result r = run(bakeBin() + " " + s.string() + " -o " + (mDir / "out.abc").string() + " --progress none");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("frmaes: unknown key"), std::string::npos) << r.err;
    EXPECT_EQ(abcFiles(), 0u);
}

TEST_F(CliTest, BakeNaNInGroomNamesTheStrand) {
    // A cyHair file of two strands, the second with a NaN point.
    std::ofstream f(mDir / "nan.hair", std::ios::binary);
    char header[128] = {'H', 'A', 'I', 'R'};
    uint32_t counts[4] = {2, 6, 1 | 2, 0};
    std::memcpy(header + 4, counts, sizeof counts);
    f.write(header, 128);
    uint16_t segs[2] = {2, 2};
    f.write(reinterpret_cast<char*>(segs), sizeof segs);
    float p[18] = {0, 1.7f, 0, 0, 1.6f, 0, 0, 1.5f, 0, 0.01f, 1.7f, 0, 0.01f, NAN, 0, 0.01f, 1.5f, 0};
    f.write(reinterpret_cast<char*>(p), sizeof p);
    f.close();
    fs::path s = scene(R"({"hairsr_scene": 1, "groom": {"file": "nan.hair"}})");
    Result r = run(bakeBin() + " " + s.string() + " -o " + (mDir / "out.abc").string() + " --method interp --progress none");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("strand 1"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), "1") << r.err;
    EXPECT_EQ(abcFiles(), 0u);
}

TEST_F(CliTest, BakeNonDiskScalpExitsOne) {
    // The closed head sphere as the scalp: not a disk.
    fs::path s = scene(R"({"hairsr_scene": 1, "scalp": {"mesh": )" + ex("head.obj") + R"(},
        "groom": {"file": )" + ex("groom.hair") + R"(, "samples": 8}})");
    Result r = run(bakeBin() + " " + s.string() + " -o " + (mDir / "out.abc").string() + " --method interp --progress none");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("scalp"), std::string::npos) << r.err;
    EXPECT_EQ(lines(r.err), "1") << r.err;
    EXPECT_EQ(abcFiles(), 0u);
}

TEST_F(CliTest, BakeInterpFtlWritesReadableCacheAndJsonProgress) {
    fs::path s = scene(R"({"hairsr_scene": 1, "frames": {"start": 3, "end": 6, "fps": 30},
        "scalp": {"mesh": )" + ex("scalp.obj") + R"(},
        "groom": {"file": )" + ex("groom.hair") + R"(, "samples": 8},
        "upres": {"guide_ratio": 0.05},
        "colliders": [{"type": "sphere", "center": [0, 1.6, 0], "radius": 0.1}],
        "head_motion": {"pivot": [0, 1.5, 0], "keys": [{"frame": 3}, {"frame": 6, "rotation_euler_deg": [0, 20, 0]}]}})");
    const fs::path out = mDir / "dense.abc";
    Result r = run(bakeBin() + " " + s.string() + " -o " + out.string() + " --method interp-ftl --progress json --threads 1");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << "stdout carries data only: " << r.out;
    EXPECT_NE(r.err.find("{\"event\":\"progress\""), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("{\"event\":\"done\",\"ok\":true"), std::string::npos) << r.err;
    hairsr::CurveCacheReader reader(out);
    EXPECT_EQ(reader.info().frames, 4);
    EXPECT_EQ(reader.info().firstFrame, 3);
    EXPECT_DOUBLE_EQ(reader.info().fps, 30);
    EXPECT_EQ(reader.info().nVertices.size(), 3000u);
    EXPECT_EQ(abcFiles(), 1u);  // no temporary left beside it
}

TEST_F(CliTest, BakeUsageErrorsAreFoundBeforeAnySetUpAndExit2) {
    fs::path s = scene(R"({"hairsr_scene": 1, "frames": {"start": 1, "end": 4}, "scalp": {"mesh": )" + ex("scalp.obj") +
                       R"(}, "groom": {"file": )" + ex("groom.hair") + R"(, "samples": 8}})");
    const std::string bake = bakeBin() + " " + s.string() + " --progress none";
    struct Case {
        std::string args, says;
    };
    const fs::path groomCopy = mDir / "g.abc";
    ASSERT_EQ(run(hairsrBin() + " convert " + ex("groom.hair") + " --samples 8 -o " + groomCopy.string() + " --progress none").code, 0);
    fs::path s2 = scene(R"({"hairsr_scene": 1, "frames": {"start": 1, "end": 4}, "scalp": {"mesh": )" + ex("scalp.obj") +
                            R"(}, "groom": {"file": ")" + groomCopy.string() + R"("}})",
                        "scene2.json");
    const std::string before = readFile(groomCopy);
    for (const Case& c : std::vector<Case>{{" -o " + (mDir / "o.abc").string() + " --frames 3-9", "outside"},
                                           {" -o " + (mDir / "o.abc").string() + " --frames 5-3", "comes after"},
                                           {" -o " + (mDir / "o.abc").string() + " --frames a-b", "A-B"},
                                           {" -o " + (mDir / "o.abc").string() + " --frames 2147483647", "within"},
                                           {" -o " + mDir.string(), "folder"},
                                           {" -o " + (mDir / "nope" / "o.abc").string(), "folder does not exist"},
                                           {" -o " + (mDir / "o.txt").string(), ".abc"},
                                           {" -o " + (mDir / "o.abc").string() + " --method cubic", "interp-ftl"}}) {
        Result r = run(bake + c.args + (c.args.find("--method") == std::string::npos ? " --method interp" : ""));
        EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
        EXPECT_EQ(lines(r.err), "1") << r.err;
        EXPECT_EQ(r.err.find("internal"), std::string::npos) << r.err;
    }
    // The output names the groom: refused, the groom untouched.
    Result r = run(bakeBin() + " " + s2.string() + " --method interp --progress none -o " + groomCopy.string());
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("groom.file"), std::string::npos) << r.err;
    EXPECT_EQ(readFile(groomCopy), before);
    EXPECT_EQ(abcFiles(), 1u);  // only the groom copy
}

TEST_F(CliTest, ABakesCacheCarriesUnitsUvIdsAndWidthsInEitherBackEnd) {
    fs::path s = scene(R"({"hairsr_scene": 1, "metres_per_unit": 0.5, "frames": {"start": 1, "end": 3, "fps": 24},
        "scalp": {"mesh": )" + ex("scalp.obj") + R"(},
        "groom": {"file": )" + ex("groom.hair") + R"(, "samples": 8},
        "upres": {"guide_ratio": 0.05}})");
    const fs::path hdf = mDir / "dense.abc", oga = mDir / "dense_ogawa.abc";
    const std::string bake = bakeBin() + " " + s.string() + " --method field --progress none --threads 1";
    Result r = run(bake + " -o " + hdf.string());
    ASSERT_EQ(r.code, 0) << r.err;
    r = run(bake + " -o " + oga.string() + " --format ogawa");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(run(bake + " -o " + oga.string() + " --format fbx").code, 2);
    hairsr::CurveCacheReader a(hdf), b(oga);
    EXPECT_EQ(a.info().format, hairsr::CacheFormat::Hdf5);
    EXPECT_EQ(b.info().format, hairsr::CacheFormat::Ogawa);
    const size_t curves = a.info().nVertices.size();
    ASSERT_EQ(curves, 3000u);
    for (const hairsr::CurveCacheReader* c : {&a, &b}) {
        EXPECT_DOUBLE_EQ(c->info().metresPerUnit, 0.5);
        const std::vector<hairsr::Vec2f> uv = c->rootUVs();
        ASSERT_EQ(uv.size(), curves);
        for (const auto& u : uv) {
            EXPECT_GE(u.x, 0.f);
            EXPECT_LE(u.x, 1.f);
        }
        const std::vector<int32_t> ids = c->strandIds(), guides = c->guideIds();
        ASSERT_EQ(ids.size(), curves);
        ASSERT_EQ(guides.size(), curves);
        size_t guideCount = 0;
        for (size_t i = 0; i < curves; ++i) {
            EXPECT_EQ(ids[i], int32_t(i));
            guideCount += guides[i] >= 0;
        }
        EXPECT_EQ(guideCount, 150u);  // guide_ratio 0.05 of 3000
        EXPECT_EQ(c->widths().size(), c->info().pointCount());
    }
    std::vector<hairsr::Vec3f> pa, pb;
    for (int f = 0; f < 3; ++f) {
        a.readPositions(f, pa);
        b.readPositions(f, pb);
        EXPECT_EQ(pa, pb) << f;
        a.readVelocities(f, pa);
        b.readVelocities(f, pb);
        EXPECT_EQ(pa, pb) << f;
    }
}

TEST_F(CliTest, ABakedChunkEqualsTheSameFramesOfTheWholeBakeInEveryProperty) {
    fs::path s = scene(R"({"hairsr_scene": 1, "frames": {"start": 1, "end": 6, "fps": 24},
        "scalp": {"mesh": )" + ex("scalp.obj") + R"(},
        "groom": {"file": )" + ex("groom.hair") + R"(, "samples": 8},
        "upres": {"guide_ratio": 0.05},
        "colliders": [{"type": "sphere", "center": [0, 1.6, 0], "radius": 0.1}],
        "head_motion": {"pivot": [0, 1.5, 0], "keys": [{"frame": 1}, {"frame": 6, "rotation_euler_deg": [0, 40, 0]}]}})");
    const fs::path whole = mDir / "whole.abc", chunk = mDir / "chunk.abc";
    const std::string bake = bakeBin() + " " + s.string() + " --method field --progress none --threads 1";
    ASSERT_EQ(run(bake + " -o " + whole.string()).code, 0);
    Result r = run(bake + " -o " + chunk.string() + " --frames 4-6");
    ASSERT_EQ(r.code, 0) << r.err;
    hairsr::CurveCacheReader a(whole), b(chunk);
    ASSERT_EQ(b.info().frames, 3);
    EXPECT_EQ(b.info().firstFrame, 4);
    EXPECT_EQ(a.info().nVertices, b.info().nVertices);
    EXPECT_EQ(a.info().fps, b.info().fps);
    EXPECT_EQ(a.widths(), b.widths());
    std::vector<hairsr::Vec3f> pa, pb;
    bool moving = false;
    for (int i = 0; i < 3; ++i) {
        a.readPositions(3 + i, pa);
        b.readPositions(i, pb);
        EXPECT_EQ(pa, pb) << "frame " << 4 + i;
        a.readVelocities(3 + i, pa);
        b.readVelocities(i, pb);
        EXPECT_EQ(pa, pb) << "frame " << 4 + i << " velocities";
        for (const auto& v : pb) moving |= hairsr::length(v) > 1e-3f;
        EXPECT_DOUBLE_EQ(a.sampleTime(3 + i), b.sampleTime(i));
        EXPECT_EQ(a.bounds(3 + i).min, b.bounds(i).min);
        EXPECT_EQ(a.bounds(3 + i).max, b.bounds(i).max);
    }
    EXPECT_TRUE(moving);
}

TEST_F(CliTest, CompareMeasuresTheDistanceBetweenCaches) {
    // The groom at 8 samples, then a copy of it converted again at 8 samples: identical; a
    // cache of another topology is a clear error.
    const fs::path a = mDir / "a.abc", b = mDir / "b.abc", c = mDir / "c.abc";
    ASSERT_EQ(run(hairsrBin() + " convert " + ex("groom.hair") + " --samples 8 -o " + a.string() + " --progress none").code, 0);
    ASSERT_EQ(run(hairsrBin() + " convert " + ex("groom.hair") + " --samples 8 -o " + b.string() + " --progress none").code, 0);
    ASSERT_EQ(run(hairsrBin() + " convert " + ex("groom.hair") + " --samples 6 -o " + c.string() + " --progress none").code, 0);
    Result r = run(hairsrBin() + " compare --json " + a.string() + " " + b.string() + " --progress none");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("\"pos_err_mean\": 0.0"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"strands\": 3000"), std::string::npos) << r.out;
    r = run(hairsrBin() + " compare " + a.string() + " " + c.string() + " --progress none");
    EXPECT_EQ(r.code, 1);
    EXPECT_EQ(lines(r.err), "1") << r.err;
    EXPECT_NE(r.err.find(c.string()), std::string::npos) << r.err;
    r = run(hairsrBin() + " compare " + a.string() + " " + (mDir / "missing.abc").string());
    EXPECT_EQ(r.code, 2);
}

TEST_F(CliTest, TrainSceneTrainsAPerStrandDecoderThatBakesItsScene) {
    // The default decoder: trained on the scene's own simulated dense strands, then baked.
    fs::path s = scene(R"({"hairsr_scene": 1, "frames": {"start": 1, "end": 6, "fps": 24},
        "scalp": {"mesh": )" + ex("scalp.obj") + R"(},
        "groom": {"file": )" + ex("groom.hair") + R"(, "samples": 8},
        "upres": {"guide_ratio": 0.05, "lr_size": 8, "hr_size": 16},
        "colliders": [{"type": "sphere", "center": [0, 1.6, 0], "radius": 0.1, "attach": "head"}]})");
    const fs::path model = mDir / "strand.hsrm";
    Result r = run(hairsrBin() + " train --scene " + s.string() + " -o " + model.string() +
                   " --motions 2 --val-motions 1 --frames 6 --steps 20 --threads 1 --compare none --progress plain");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.err.find("per-strand decoder"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("| interp-ftl |"), std::string::npos) << r.err;
    const fs::path out = mDir / "dense.abc";
    r = run(bakeBin() + " " + s.string() + " -o " + out.string() + " --method sr --model " + model.string() +
            " --threads 1 --progress none");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(hairsr::CurveCacheReader(out).info().frames, 6);
}

TEST_F(CliTest, TrainSceneWritesAModelThatBakesAndRefusesAModelOfAnotherShape) {
    // The example's groom at 8 samples on a small grid, a few short motions, a few steps: the
    // whole --scene path (paired simulations, training, the held-out table) in seconds, for the
    // paper's image network (its grid and channels are fixed by the model; the per-strand
    // decoder serves any grid, tests/core/learn/test_strand_decoder.cpp).
    auto sceneWithSamples = [&](int samples) {
        return scene(R"({"hairsr_scene": 1, "frames": {"start": 1, "end": 6, "fps": 24},
            "scalp": {"mesh": )" + ex("scalp.obj") + R"(},
            "groom": {"file": )" + ex("groom.hair") + R"(, "samples": )" + std::to_string(samples) + R"(},
            "upres": {"guide_ratio": 0.05, "lr_size": 8, "hr_size": 16},
            "colliders": [{"type": "sphere", "center": [0, 1.6, 0], "radius": 0.1, "attach": "head"}]})");
    };
    fs::path s = sceneWithSamples(8);
    const fs::path model = mDir / "groom.hsrm";
    Result r = run(hairsrBin() + " train --scene " + s.string() + " -o " + model.string() +
                   " --decoder image --from-scratch --size small --units length --motions 2 --val-motions 1 --frames 6"
                   " --steps 20 --threads 1 --compare none --progress plain");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_TRUE(r.out.empty()) << "stdout carries data only: " << r.out;
    EXPECT_NE(r.err.find("wrote " + model.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("in length units"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("| interp-ftl |"), std::string::npos) << r.err;  // the held-out table
    EXPECT_TRUE(fs::is_regular_file(model));
    EXPECT_TRUE(fs::is_regular_file(model.string() + ".loss.csv"));
    // The model bakes its scene.
    const fs::path out = mDir / "dense.abc";
    r = run(bakeBin() + " " + s.string() + " -o " + out.string() + " --method sr --model " + model.string() +
            " --threads 1 --progress none");
    ASSERT_EQ(r.code, 0) << r.err;
    hairsr::CurveCacheReader reader(out);
    EXPECT_EQ(reader.info().frames, 6);
    // Fine-tuning it on a groom of other samples per strand: one line naming what differs,
    // and no model file.
    fs::path other = sceneWithSamples(6);
    const fs::path bad = mDir / "bad.hsrm";
    r = run(hairsrBin() + " train --scene " + other.string() + " -o " + bad.string() + " --init " + model.string() +
            " --decoder image --motions 1 --val-motions 0 --frames 4 --steps 2 --threads 1 --progress none");
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(lines(r.err), "1") << r.err;
    EXPECT_NE(r.err.find("channels"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(bad));
}
