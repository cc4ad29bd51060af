// SPDX-License-Identifier: GPL-3.0-or-later
// The cache commands as a user runs them: `convert` of a cache honours every option and keeps
// object names, writes Ogawa on request and round-trips HDF5 -> Ogawa -> HDF5 unchanged;
// `info` shows the back end, units, uv and ids; an Ogawa groom works in info, convert and as a
// scene's groom file; `compare` says what differs.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/alembic/curve_cache.h"
#include "io/curves/curve_formats.h"

namespace fs = std::filesystem;

namespace {

struct Result {
    int code = -1;
    std::string out, err;
};

Result run(const std::string& args) {
    static int n = 0;
    const fs::path dir = fs::temp_directory_path();
    const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(n++);
    const fs::path o = dir / ("hairsr_clic_out_" + tag), e = dir / ("hairsr_clic_err_" + tag);
    const int status = std::system((args + " >" + o.string() + " 2>" + e.string() + " </dev/null").c_str());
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
std::string q(const fs::path& p) { return "\"" + p.string() + "\""; }
fs::path refFile(const std::string& name) {
    return fs::path(HAIRSR_SOURCE_DIR) / "tests/data/alembic" / name;
}

class CliCache : public ::testing::Test {
protected:
    void SetUp() override {
        mDir = fs::temp_directory_path() /
               ("hairsr_clic_" + std::to_string(::getpid()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }

    /// 3 curves of 3, 4, 5 points, 3 frames at 30 fps from frame 5, centimetres, named
    /// /hair/guides, with uv and ids.
    fs::path source() {
        const fs::path f = mDir / "src.abc";
        hairsr::CurveCacheOptions o;
        o.fps = 30;
        o.firstFrame = 5;
        o.curvesName = "guides";
        o.metresPerUnit = 0.01;
        o.rootUVs = {{0.1f, 0.2f}, {0.3f, 0.4f}, {0.5f, 0.6f}};
        o.strandIds = {7, 8, 9};
        o.guideIds = {0, 1, 2};
        hairsr::CurveCacheWriter w(f, {3, 4, 5}, {}, o);
        std::vector<hairsr::Vec3f> p(12);
        for (int j = 0; j < 3; ++j) {
            for (size_t i = 0; i < p.size(); ++i)
                p[i] = hairsr::Vec3f(float(i), float(j) * 0.5f, float(i * i) * 0.25f);
            w.writeFrame(p.data());
        }
        w.finish();
        return f;
    }
    Result convert(const fs::path& in, const std::string& out, const std::string& opts) {
        return run(hairsrBin() + " convert " + q(in) + " -o " + q(mDir / out) + " " + opts + " --progress none");
    }
    fs::path mDir;
};

std::vector<std::vector<hairsr::Vec3f>> positions(const hairsr::CurveCacheReader& r) {
    std::vector<std::vector<hairsr::Vec3f>> out(size_t(r.info().frames));
    for (int j = 0; j < r.info().frames; ++j) r.readPositions(j, out[size_t(j)]);
    return out;
}

std::vector<std::vector<hairsr::Vec3f>> velocities(const hairsr::CurveCacheReader& r) {
    std::vector<std::vector<hairsr::Vec3f>> out(size_t(r.info().frames));
    for (int j = 0; j < r.info().frames; ++j) r.readVelocities(j, out[size_t(j)]);
    return out;
}

}  // namespace

TEST_F(CliCache, ConvertOfACacheHonoursEveryOption) {
    const fs::path src = source();
    hairsr::CurveCacheReader a(src);
    const auto p0 = positions(a), v0 = velocities(a);

    ASSERT_EQ(convert(src, "plain.abc", "").code, 0);
    hairsr::CurveCacheReader plain(mDir / "plain.abc");
    EXPECT_EQ(plain.info().curvesPath, "/hair/guides");  // not renamed to /hair/dense
    EXPECT_EQ(plain.info().fps, 30);
    EXPECT_EQ(plain.info().firstFrame, 5);
    EXPECT_EQ(plain.info().metresPerUnit, 0.01);
    EXPECT_EQ(positions(plain), p0);
    EXPECT_EQ(plain.strandIds(), (std::vector<int32_t>{7, 8, 9}));
    EXPECT_EQ(plain.guideIds(), (std::vector<int32_t>{0, 1, 2}));
    EXPECT_EQ(plain.rootUVs(), a.rootUVs());

    // Each option reaches its own field (the library tests check each one alone and that it
    // changes nothing else): coordinates x10, 60 fps, frame 100 ...
    Result r = convert(src, "abc.abc", "--unit-scale 10 --fps 60 --first-frame 100");
    ASSERT_EQ(r.code, 0) << r.err;
    hairsr::CurveCacheReader s(mDir / "abc.abc");
    EXPECT_EQ(s.info().curvesPath, "/hair/guides");
    EXPECT_DOUBLE_EQ(s.info().metresPerUnit, 0.001);
    EXPECT_EQ(s.info().fps, 60);
    EXPECT_EQ(s.info().firstFrame, 100);
    EXPECT_EQ(s.info().frames, 3);
    EXPECT_FLOAT_EQ(positions(s)[2][11].z, p0[2][11].z * 10);
    EXPECT_FLOAT_EQ(velocities(s)[1][3].y, v0[1][3].y * 10 * 2);  // units and retiming
    EXPECT_FLOAT_EQ(s.widths()[0], a.widths()[0] * 10);
    EXPECT_EQ(s.rootUVs(), a.rootUVs());
    // ... one sample, resampled, other units, Ogawa.
    r = convert(src, "one.abc", "--frame 2 --samples 6 --metres-per-unit 0.001 --cache-format ogawa");
    ASSERT_EQ(r.code, 0) << r.err;
    hairsr::CurveCacheReader one(mDir / "one.abc");
    EXPECT_EQ(one.info().format, hairsr::CacheFormat::Ogawa);
    ASSERT_EQ(one.info().frames, 1);
    EXPECT_EQ(one.info().firstFrame, 7);
    EXPECT_EQ(one.info().fps, 30);
    EXPECT_EQ(one.info().nVertices, (std::vector<int32_t>{6, 6, 6}));
    EXPECT_EQ(positions(one)[0][0], p0[2][0]);    // roots and tips stay where they were
    EXPECT_EQ(positions(one)[0][17], p0[2][11]);
    EXPECT_EQ(one.info().metresPerUnit, 0.001);
    EXPECT_EQ(one.strandIds(), a.strandIds());

    // Options of a written cache are refused when no cache is written, not ignored.
    r = convert(src, "x.hair", "--fps 60");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("--fps applies to a written cache"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(mDir / "x.hair"));
    r = convert(src, "bad.abc", "--cache-format usd");
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("hdf5 or ogawa"), std::string::npos) << r.err;
}

TEST_F(CliCache, OgawaOnRequestRoundTripsThroughHdf5Unchanged) {
    const fs::path src = source();
    ASSERT_EQ(convert(src, "o.abc", "--cache-format ogawa").code, 0);
    ASSERT_EQ(convert(mDir / "o.abc", "h.abc", "").code, 0);
    hairsr::CurveCacheReader a(src), o(mDir / "o.abc"), h(mDir / "h.abc");
    EXPECT_EQ(o.info().format, hairsr::CacheFormat::Ogawa);
    EXPECT_EQ(h.info().format, hairsr::CacheFormat::Hdf5);
    for (const auto* r : {&o, &h}) {
        EXPECT_EQ(positions(*r), positions(a));
        EXPECT_EQ(velocities(*r), velocities(a));
        EXPECT_EQ(r->widths(), a.widths());
        EXPECT_EQ(r->rootUVs(), a.rootUVs());
        EXPECT_EQ(r->strandIds(), a.strandIds());
        EXPECT_EQ(r->info().curvesPath, a.info().curvesPath);
        EXPECT_EQ(r->info().fps, a.info().fps);
        EXPECT_EQ(r->info().firstFrame, a.info().firstFrame);
        EXPECT_EQ(r->info().metresPerUnit, a.info().metresPerUnit);
    }
    Result r = run(hairsrBin() + " compare --json " + q(mDir / "h.abc") + " " + q(src) + " --progress none");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("\"pos_err_max\": 0.0"), std::string::npos) << r.out;
}

TEST_F(CliCache, InfoShowsTheBackEndUnitsUvAndIds) {
    const fs::path src = source();
    hairsr::CurveCacheCopyOptions toOgawa;
    toOgawa.format = hairsr::CacheFormat::Ogawa;
    hairsr::copyCurveCache(src, mDir / "o.abc", toOgawa);
    Result r = run(hairsrBin() + " info " + q(mDir / "o.abc"));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("kind: Alembic (Ogawa) curve cache, object /hair/guides"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("units: 0.01 metres per unit (centimetres)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("uv: one per curve (uni)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("strand ids: 7..9"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("guide ids: 3 curves have a guide"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("widths: yes"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("written by: hairsr (Alembic 1.8.12 (built "), std::string::npos) << r.out;
    r = run(hairsrBin() + " info --json " + q(src));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("\"format\": \"hdf5\""), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"metres_per_unit\": 0.01"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"uv_scope\": \"uni\""), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"name\": \"strand_id\""), std::string::npos) << r.out;
}

TEST_F(CliCache, AnOgawaGroomWorksInInfoConvertAndAScene) {
    // Written by Alembic itself; copied without its extension: the magic bytes decide.
    const fs::path groom = mDir / "sintel_groom.bin";
    fs::copy_file(refFile("ref_hairsr_sintel_ogawa.abc"), groom);
    Result r = run(hairsrBin() + " info " + q(groom));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("Alembic (Ogawa)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("strands: 228"), std::string::npos) << r.out;
    r = convert(groom, "sintel.hair", "--unit-scale 0.01");
    ASSERT_EQ(r.code, 0) << r.err;
    hairsr::StrandSet s = hairsr::readCurves(mDir / "sintel.hair");
    EXPECT_EQ(s.strandCount(), 228u);
    EXPECT_EQ(s.pointCount(), 228u * 32u);
    // The full simulation needs no scalp: scene check runs the bake's set-up on the groom alone.
    std::ofstream(mDir / "scene.json") << R"({"hairsr_scene": 1, "metres_per_unit": 0.01,
        "groom": {"file": "sintel_groom.bin"}, "upres": {"method": "sim"}})";
    r = run(hairsrBin() + " scene check " + q(mDir / "scene.json"));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("groom 228 strands"), std::string::npos) << r.out;
}

TEST_F(CliCache, InfoOnAMeshGivesItsBoundsAndAUnitHint) {
    const fs::path head = fs::path(HAIRSR_SOURCE_DIR) / "examples/01_head_shake/head.obj";
    Result r = run(hairsrBin() + " info " + q(head));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("kind: mesh"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("bounds: ["), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("a head or a body in metres"), std::string::npos) << r.out;
    // The same head in millimetres, and a 0.01 scale that makes it a doll's head.
    r = run(hairsrBin() + " info " + q(head) + " --unit-scale 1000");
    EXPECT_NE(r.out.find("millimetres"), std::string::npos) << r.out;
    r = run(hairsrBin() + " info " + q(head) + " --unit-scale 0.01 --json");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("\"unit_hint\": \"largest extent"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("not the size of a head"), std::string::npos) << r.out;
}

TEST_F(CliCache, CompareSaysWhatDiffers) {
    auto make = [&](const std::string& name, std::vector<int32_t> nv, int frames) {
        hairsr::CurveCacheWriter w(mDir / name, nv, {}, {});
        size_t n = 0;
        for (int32_t k : nv) n += size_t(k);
        std::vector<hairsr::Vec3f> p(n);
        for (size_t i = 0; i < n; ++i) p[i] = hairsr::Vec3f(float(i), float(i % 3), 0);
        for (int j = 0; j < frames; ++j) w.writeFrame(p.data());
        w.finish();
    };
    make("a.abc", {4, 4, 4, 4}, 2);
    make("b.abc", {4, 2, 4, 3}, 2);
    make("c.abc", {4, 4}, 2);
    Result r = run(hairsrBin() + " compare " + q(mDir / "a.abc") + " " + q(mDir / "b.abc"));
    EXPECT_EQ(r.code, 1);
    EXPECT_NE(r.err.find("topology: 4 curves each, but point counts differ at curve 1 (4 vs 2) "
                         "and at 1 more curves"),
              std::string::npos)
        << r.err;
    r = run(hairsrBin() + " compare " + q(mDir / "a.abc") + " " + q(mDir / "c.abc"));
    EXPECT_NE(r.err.find("topology: 4 vs 2 curves (16 vs 8 points)"), std::string::npos) << r.err;
}
