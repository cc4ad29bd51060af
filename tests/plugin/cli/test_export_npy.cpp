// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr export-npy` and `hairsr import-npy` run as a user would: the .npy files hold exactly
// the cache's float32 positions in [frames x points x 3] C order with a header NumPy accepts,
// a cache survives the round trip bit for bit, and bad folders fail with one line and no output.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "io/alembic/curve_cache.h"

namespace fs = std::filesystem;
using hairsr::CurveCacheOptions;
using hairsr::CurveCacheReader;
using hairsr::CurveCacheWriter;
using hairsr::Vec3f;

namespace {

struct Result {
    int code = -1;
    std::string err;
};

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

Result run(const std::string& args, const fs::path& dir) {
    const fs::path e = dir / "stderr.txt";
    const std::string cmd = std::string(HAIRSR_BIN_DIR) + "/hairsr " + args + " >/dev/null 2>" + e.string() + " </dev/null";
    const int status = std::system(cmd.c_str());
    Result r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.err = slurp(e);
    fs::remove(e);
    return r;
}

/// A parsed .npy file: the header's dict text and the raw data bytes after it.
struct Npy {
    std::string dict;
    std::string data;
    size_t headerBytes = 0;
};

Npy readNpy(const fs::path& p) {
    const std::string s = slurp(p);
    Npy n;
    EXPECT_GE(s.size(), 10u) << p;
    if (s.size() < 10) return n;
    EXPECT_EQ(s.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8)) << p;
    const size_t len = size_t(uint8_t(s[8])) | (size_t(uint8_t(s[9])) << 8);
    n.headerBytes = 10 + len;
    n.dict = s.substr(10, len);
    n.data = s.substr(10 + len);
    return n;
}

class ExportNpyTest : public ::testing::Test {
protected:
    void SetUp() override {
        mDir = fs::temp_directory_path() / ("hairsr_npy_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }

    /// 3 curves of 2, 3, 4 points, `frames` frames starting at frame 5, 30 fps; frames 0 and 1
    /// are equal (the cache stores a repeat) and every later frame moves.
    fs::path makeCache(int frames, bool widths) {
        const fs::path p = mDir / "in.abc";
        CurveCacheOptions o;
        o.fps = 30;
        o.firstFrame = 5;
        o.dateWritten = "Thu Jan  1 00:00:00 2026";
        std::vector<float> w;
        if (widths)
            for (int i = 0; i < 9; ++i) w.push_back(0.001f * float(i + 1));
        CurveCacheWriter writer(p, {2, 3, 4}, w, o);
        for (int f = 0; f < frames; ++f) {
            std::vector<Vec3f> pts;
            const float t = f < 2 ? 0.0f : float(f) * 0.37f;
            for (int i = 0; i < 9; ++i) pts.push_back(Vec3f(float(i) + t, 1.0f / float(i + 3), -t * float(i)));
            writer.writeFrame(pts.data());
        }
        writer.finish();
        return p;
    }
    fs::path mDir;
};

TEST_F(ExportNpyTest, PositionsAreTheCacheFloatsInFramePointOrder) {
    const fs::path cache = makeCache(4, true);
    const Result r = run("export-npy " + cache.string() + " -o " + (mDir / "npy").string() + " -q", mDir);
    ASSERT_EQ(r.code, 0) << r.err;

    const Npy pos = readNpy(mDir / "npy" / "positions.npy");
    EXPECT_EQ(pos.headerBytes % 64, 0u);
    EXPECT_NE(pos.dict.find("'descr': '<f4'"), std::string::npos) << pos.dict;
    EXPECT_NE(pos.dict.find("'fortran_order': False"), std::string::npos) << pos.dict;
    EXPECT_NE(pos.dict.find("'shape': (4, 9, 3)"), std::string::npos) << pos.dict;
    EXPECT_EQ(pos.dict.back(), '\n');
    ASSERT_EQ(pos.data.size(), 4u * 9u * 3u * sizeof(float));

    CurveCacheReader reader(cache);
    std::vector<Vec3f> p;
    for (int f = 0; f < 4; ++f) {
        reader.readPositions(f, p);
        ASSERT_EQ(p.size(), 9u);
        EXPECT_EQ(std::memcmp(pos.data.data() + size_t(f) * 9 * sizeof(Vec3f), p.data(), 9 * sizeof(Vec3f)), 0)
            << "frame " << f;
    }

    const Npy counts = readNpy(mDir / "npy" / "curves.npy");
    EXPECT_NE(counts.dict.find("'descr': '<i4'"), std::string::npos);
    EXPECT_NE(counts.dict.find("'shape': (3,)"), std::string::npos) << counts.dict;
    ASSERT_EQ(counts.data.size(), 3 * sizeof(int32_t));
    int32_t nv[3];
    std::memcpy(nv, counts.data.data(), sizeof nv);
    EXPECT_EQ(nv[0], 2);
    EXPECT_EQ(nv[1], 3);
    EXPECT_EQ(nv[2], 4);

    const Npy widths = readNpy(mDir / "npy" / "widths.npy");
    ASSERT_EQ(widths.data.size(), 9 * sizeof(float));
    float w[9];
    std::memcpy(w, widths.data.data(), sizeof w);
    EXPECT_FLOAT_EQ(w[8], 0.009f);

    const std::string meta = slurp(mDir / "npy" / "meta.json");
    EXPECT_NE(meta.find("\"first_frame\": 5"), std::string::npos) << meta;
    EXPECT_NE(meta.find("\"frames\": 4"), std::string::npos) << meta;
    EXPECT_NE(meta.find("\"fps\": 30.0"), std::string::npos) << meta;
    EXPECT_NE(meta.find("\"has_widths\": true"), std::string::npos) << meta;
    EXPECT_NE(meta.find("\"curves_name\": \"dense\""), std::string::npos) << meta;
    // No temporary file is left in the folder.
    for (auto& e : fs::directory_iterator(mDir / "npy"))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(ExportNpyTest, FrameRangeAndNoWidths) {
    // hairsr's writer always writes widths (docs/formats.md): given none, every point gets the
    // default hair width, and the export carries it.
    const fs::path cache = makeCache(5, false);
    const Result r = run("export-npy " + cache.string() + " -o " + (mDir / "npy").string() + " --frames 7-8 -q", mDir);
    ASSERT_EQ(r.code, 0) << r.err;
    ASSERT_TRUE(fs::exists(mDir / "npy" / "widths.npy"));
    EXPECT_EQ(CurveCacheReader(cache).widths(), std::vector<float>(9, float(hairsr::kDefaultHairWidthMetres)));
    const Npy pos = readNpy(mDir / "npy" / "positions.npy");
    EXPECT_NE(pos.dict.find("'shape': (2, 9, 3)"), std::string::npos) << pos.dict;
    CurveCacheReader reader(cache);
    std::vector<Vec3f> p;
    reader.readPositions(2, p);  // frame 7
    EXPECT_EQ(std::memcmp(pos.data.data(), p.data(), 9 * sizeof(Vec3f)), 0);
    const std::string meta = slurp(mDir / "npy" / "meta.json");
    EXPECT_NE(meta.find("\"first_frame\": 7"), std::string::npos) << meta;
    EXPECT_NE(meta.find("\"has_widths\": true"), std::string::npos) << meta;

    // A cache from another writer may have no widths (this one was written by Alembic): a stale
    // widths.npy in the folder is removed, since it would not match.
    const fs::path foreign = fs::path(HAIRSR_TEST_DATA) / "alembic" / "ref_hairsr_sintel_ogawa.abc";
    ASSERT_TRUE(CurveCacheReader(foreign).widths().empty());
    fs::create_directories(mDir / "npy3");
    std::ofstream(mDir / "npy3" / "widths.npy") << "stale";
    const Result f = run("export-npy " + foreign.string() + " -o " + (mDir / "npy3").string() + " -q", mDir);
    ASSERT_EQ(f.code, 0) << f.err;
    EXPECT_FALSE(fs::exists(mDir / "npy3" / "widths.npy"));
    EXPECT_NE(slurp(mDir / "npy3" / "meta.json").find("\"has_widths\": false"), std::string::npos);

    const Result bad = run("export-npy " + cache.string() + " -o " + (mDir / "npy2").string() + " --frames 8-12", mDir);
    EXPECT_EQ(bad.code, 1);
    EXPECT_NE(bad.err.find("hairsr: error: "), std::string::npos) << bad.err;
    EXPECT_NE(bad.err.find("outside the cache's frames 5-9"), std::string::npos) << bad.err;
}

TEST_F(ExportNpyTest, ImportRoundTripIsExact) {
    const fs::path cache = makeCache(4, true);
    ASSERT_EQ(run("export-npy " + cache.string() + " -o " + (mDir / "npy").string() + " -q", mDir).code, 0);
    const fs::path back = mDir / "back.abc";
    const Result r = run("import-npy " + (mDir / "npy").string() + " -o " + back.string() + " --name strands -q", mDir);
    ASSERT_EQ(r.code, 0) << r.err;
    CurveCacheReader a(cache), b(back);
    EXPECT_EQ(b.info().curvesPath, "/hair/strands");
    EXPECT_EQ(b.info().firstFrame, 5);
    EXPECT_DOUBLE_EQ(b.info().fps, 30.0);
    ASSERT_EQ(b.info().frames, 4);
    EXPECT_EQ(b.info().nVertices, a.info().nVertices);
    EXPECT_EQ(b.widths(), a.widths());
    std::vector<Vec3f> pa, pb;
    for (int f = 0; f < 4; ++f) {
        a.readPositions(f, pa);
        b.readPositions(f, pb);
        EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(Vec3f)), 0) << "frame " << f;
    }
    // --first-frame and --fps override meta.json.
    ASSERT_EQ(run("import-npy " + (mDir / "npy").string() + " -o " + back.string() + " --first-frame 0 --fps 25 -q", mDir).code, 0);
    CurveCacheReader c(back);
    EXPECT_EQ(c.info().firstFrame, 0);
    EXPECT_DOUBLE_EQ(c.info().fps, 25.0);
}

TEST_F(ExportNpyTest, BadFoldersFailWithOneLineAndNoCache) {
    const fs::path cache = makeCache(2, false);
    ASSERT_EQ(run("export-npy " + cache.string() + " -o " + (mDir / "npy").string() + " -q", mDir).code, 0);
    const fs::path out = mDir / "out.abc";
    auto cacheFiles = [&] {
        size_t n = 0;
        for (auto& e : fs::directory_iterator(mDir))
            if (e.path().filename().string().find("out.abc") != std::string::npos) ++n;
        return n;
    };

    // Truncated positions.
    const fs::path pos = mDir / "npy" / "positions.npy";
    const std::string full = slurp(pos);
    std::ofstream(pos, std::ios::binary | std::ios::trunc) << full.substr(0, full.size() - 4);
    Result r = run("import-npy " + (mDir / "npy").string() + " -o " + out.string(), mDir);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("hairsr: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("positions.npy: truncated"), std::string::npos) << r.err;
    EXPECT_EQ(cacheFiles(), 0u);

    // Curve counts that do not add up to the points.
    std::ofstream(pos, std::ios::binary | std::ios::trunc) << full;
    const fs::path counts = mDir / "npy" / "curves.npy";
    std::string c = slurp(counts);
    const int32_t five = 5;
    std::memcpy(&c[c.size() - 4], &five, 4);
    std::ofstream(counts, std::ios::binary | std::ios::trunc) << c;
    r = run("import-npy " + (mDir / "npy").string() + " -o " + out.string(), mDir);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("curves.npy adds up to 10"), std::string::npos) << r.err;
    EXPECT_EQ(cacheFiles(), 0u);

    // Not a .npy file at all.
    std::ofstream(counts, std::ios::binary | std::ios::trunc) << "hello";
    r = run("import-npy " + (mDir / "npy").string() + " -o " + out.string(), mDir);
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("not a .npy file"), std::string::npos) << r.err;
    EXPECT_EQ(cacheFiles(), 0u);

    // A missing cache is a usage error.
    EXPECT_EQ(run("export-npy " + (mDir / "missing.abc").string() + " -o " + (mDir / "x").string(), mDir).code, 2);
}

}  // namespace
