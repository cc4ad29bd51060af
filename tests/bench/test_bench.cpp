// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr bench`: the metrics against closed forms (a cache against itself, a rigid shift, a
// quadratic motion, samples inside a sphere), the held-out scene builder, a tiny bench run
// end to end (JSON schema and sane metrics), and the command line's exit codes.
#include <gtest/gtest.h>

#include <algorithm>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "core/collide/analytic.h"
#include "io/alembic/curve_cache.h"
#include "bench/suite/bench_metrics.h"
#include "bench/suite/bench_run.h"
#include "bench/suite/bench_scenes.h"

namespace fs = std::filesystem;
using namespace hairsr;

namespace {

fs::path tempDir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("hairsr_test_bench_" + name + "_" + std::to_string(getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

// Straight strands along +x of `samples` points spaced 1 apart, moved by `at(frame, point)`.
template <class F>
void writeCache(const fs::path& p, int strands, int samples, int frames, F at) {
    CurveCacheOptions opt;
    opt.dateWritten = "test";
    CurveCacheWriter w(p, std::vector<int32_t>(strands, samples), {}, opt);
    std::vector<Vec3f> x(size_t(strands) * samples);
    for (int f = 0; f < frames; ++f) {
        for (int s = 0; s < strands; ++s)
            for (int i = 0; i < samples; ++i) x[size_t(s) * samples + i] = Vec3f(float(i), float(s), 0) + at(f, s, i);
        w.writeFrame(x.data());
    }
    w.finish();
}

int runCommand(const std::string& cmd) {
    const int st = std::system(cmd.c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

std::string readText(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

const fs::path kBin = fs::path(HAIRSR_BINARY_DIR) / "bin";

}  // namespace

TEST(BenchMetrics, CacheAgainstItselfHasNoErrorAndItsOwnLengths) {
    const fs::path d = tempDir("self");
    writeCache(d / "a.abc", 5, 4, 4, [](int f, int, int i) { return Vec3f(0, 0.1f * f * i, 0); });
    // Rest length 3 (straight, spacing 1); frame f tilts point i by 0.1 f i: length 3 sqrt(1 + 0.01 f^2).
    const CacheMetrics m = compareCaches(d / "a.abc", d / "a.abc", std::vector<double>(5, 3.0), nullptr, nullptr);
    EXPECT_EQ(m.strands, 5u);
    EXPECT_EQ(m.frames, 4);
    EXPECT_EQ(m.posErrMean, 0.0);
    EXPECT_EQ(m.posErrP95, 0.0);
    double lenMean = 0;
    for (int f = 0; f < 4; ++f) lenMean += std::sqrt(1 + 0.01 * f * f) - 1;
    EXPECT_NEAR(m.lenErrMean, lenMean / 4, 1e-6);
    EXPECT_NEAR(m.lenErrMax, std::sqrt(1.09) - 1, 1e-6);
    // Linear motion in time: no second difference.
    EXPECT_NEAR(m.jitter, 0.0, 1e-6);
    fs::remove_all(d);
}

TEST(BenchMetrics, RigidShiftGivesThatErrorEverywhere) {
    const fs::path d = tempDir("shift");
    writeCache(d / "gt.abc", 8, 6, 3, [](int, int, int) { return Vec3f(); });
    writeCache(d / "m.abc", 8, 6, 3, [](int, int, int) { return Vec3f(0, 0, 0.25f); });
    const CacheMetrics m = compareCaches(d / "m.abc", d / "gt.abc", std::vector<double>(8, 5.0), nullptr, nullptr);
    EXPECT_NEAR(m.posErrMean, 0.25, 1e-7);
    EXPECT_NEAR(m.posErrMax, 0.25, 1e-7);
    EXPECT_NEAR(m.posErrP95, 0.25, 0.25 * 0.012);
    EXPECT_NEAR(m.posErrMeanRel, 0.05, 1e-7);
    EXPECT_NEAR(m.lenErrMax, 0.0, 1e-6);
    fs::remove_all(d);
}

TEST(BenchMetrics, QuadraticMotionHasClosedFormJitter) {
    const fs::path d = tempDir("jitter");
    // x(f) = c f^2: |x(f+1) - 2 x(f) + x(f-1)| = 2c at every sample.
    const float c = 0.01f;
    writeCache(d / "q.abc", 3, 5, 6, [&](int f, int, int) { return Vec3f(0, c * f * f, 0); });
    const CacheMetrics m = compareCaches(d / "q.abc", d / "q.abc", std::vector<double>(3, 4.0), nullptr, nullptr);
    EXPECT_NEAR(m.jitter, 2 * c, 1e-5);
    fs::remove_all(d);
}

TEST(BenchMetrics, PenetrationCountsSamplesInsideTheColliders) {
    const fs::path d = tempDir("pen");
    // One strand of 4 points along +x from the origin, a sphere of radius 1.5 at the origin:
    // points 0 and 1 are inside (SDF -1.5 and -0.5), points 2 and 3 outside.
    writeCache(d / "p.abc", 1, 4, 3, [](int, int, int) { return Vec3f(); });
    SceneDesc scene;
    scene.frameStart = 1;
    scene.frameEnd = 3;
    ColliderDesc cd;
    cd.name = "ball";
    cd.shape = ColliderShape::Sphere;
    cd.radius = 1.5;
    cd.attach = ColliderAttach::Static;
    scene.colliders = {cd};
    ColliderSet set;
    set.add(std::make_unique<SphereCollider>(Vec3d(0, 0, 0), 1.5));
    const CacheMetrics m = compareCaches(d / "p.abc", d / "p.abc", {3.0}, &scene, &set);
    EXPECT_DOUBLE_EQ(m.penetration, 0.5);
    EXPECT_DOUBLE_EQ(m.penetrationStrands, 1.0);  // 50% > 30%
    fs::remove_all(d);
}

TEST(BenchMetrics, MismatchedCachesAndBadRestLengthsAreErrors) {
    const fs::path d = tempDir("bad");
    writeCache(d / "a.abc", 4, 4, 3, [](int, int, int) { return Vec3f(); });
    writeCache(d / "b.abc", 5, 4, 3, [](int, int, int) { return Vec3f(); });
    writeCache(d / "c.abc", 4, 4, 4, [](int, int, int) { return Vec3f(); });
    EXPECT_THROW(compareCaches(d / "a.abc", d / "b.abc", std::vector<double>(4, 3.0), nullptr, nullptr), ValueError);
    EXPECT_THROW(compareCaches(d / "a.abc", d / "c.abc", std::vector<double>(4, 3.0), nullptr, nullptr), ValueError);
    EXPECT_THROW(compareCaches(d / "a.abc", d / "a.abc", std::vector<double>(3, 3.0), nullptr, nullptr), ValueError);
    EXPECT_THROW(compareCaches(d / "a.abc", d / "a.abc", {3.0, 0.0, 3.0, 3.0}, nullptr, nullptr), ValueError);
    EXPECT_THROW(compareCaches(d / "missing.abc", d / "a.abc", std::vector<double>(4, 3.0), nullptr, nullptr), Error);
    fs::remove_all(d);
}

TEST(BenchMetrics, LogHistogramPercentiles) {
    LogHistogram h;
    EXPECT_EQ(h.percentile(0.95), 0.0);
    for (int i = 1; i <= 1000; ++i) h.add(i * 1e-3);
    EXPECT_NEAR(h.percentile(0.95), 0.95, 0.95 * 0.012);
    EXPECT_NEAR(h.percentile(0.5), 0.5, 0.5 * 0.012);
    for (int i = 0; i < 100000; ++i) h.add(0.0);
    EXPECT_EQ(h.percentile(0.5), 0.0);
}

TEST(BenchScenes, ProceduralBenchScenesAreDeterministicAndWrittenAsScenes) {
    const fs::path d = tempDir("scenes");
    BenchSceneSpec s;
    s.strands = 300;
    s.samples = 16;
    s.guides = 40;
    s.frames = 5;
    BenchScene a = writeBenchScene(s, 0, d / "a"), b = writeBenchScene(s, 0, d / "b");
    ASSERT_EQ(a.groom.strandCount(), 300u);
    EXPECT_EQ(a.groom.pointCount(), 300u * 16);
    EXPECT_EQ(a.groom.positions, b.groom.positions);
    EXPECT_EQ(a.name, "bench-in-0");
    EXPECT_NO_THROW(a.groom.validate("bench"));
    EXPECT_EQ(a.desc.frameEnd, 5);
    EXPECT_NEAR(a.desc.upres.guideRatio * 300, 40, 1e-9);
    for (const char* f : {"scene.json", "scalp.obj", "groom.hair", "head.obj"}) EXPECT_TRUE(fs::exists(d / "a" / f)) << f;
    EXPECT_NE(writeBenchScene(s, 1, d / "c").groom.positions, a.groom.positions);
    s.frames = 2;
    EXPECT_THROW(writeBenchScene(s, 0, d / "x"), ValueError);
    s.frames = 5;
    s.guides = 400;
    EXPECT_THROW(writeBenchScene(s, 0, d / "x"), ValueError);
    fs::remove_all(d);
}

TEST(BenchOptions, BadOptionsAreValueErrors) {
    BenchOptions o;
    EXPECT_NO_THROW(o.validate());
    BenchOptions a = o;
    a.sizes = {};
    EXPECT_THROW(a.validate(), ValueError);
    a = o;
    a.frames = 2;
    EXPECT_THROW(a.validate(), ValueError);
    a = o;
    a.methods = {};
    EXPECT_THROW(a.validate(), ValueError);
    a = o;
    a.substepCandidates = {2, 1};
    EXPECT_THROW(a.validate(), ValueError);
    a = o;
    a.sizes = {100};
    a.guides = 200;
    EXPECT_THROW(a.validate(), ValueError);
}

// A tiny bench end to end: the ground truth against itself has zero error and jitter ratio 1,
// interp has an error and a length error that interp-ftl removes, every record has the schema.
TEST(BenchRun, TinyBenchEndToEnd) {
    const fs::path d = tempDir("run");
    BenchOptions o;
    o.sizes = {200};
    o.samples = 8;
    o.guides = 24;
    o.frames = 4;
    o.lrSize = 8;
    o.hrSize = 16;
    o.methods = {Method::Sim, Method::Interp, Method::InterpFtl, Method::Field, Method::Sr};
    o.substepCandidates = {1, 2};
    o.convergence = 0.5;  // any: the first candidate wins
    o.work = d / "work";
    o.threads = 2;
    o.bakeExe = kBin / "hairsr-bake";
    Progress progress;
    const BenchReport rep = runBench(o, progress);

    ASSERT_EQ(rep.groundTruth.size(), 1u);
    EXPECT_TRUE(rep.groundTruth[0].converged);
    EXPECT_EQ(rep.groundTruth[0].substeps, 1);
    const nlohmann::json j = nlohmann::json::parse(benchJson(rep));
    ASSERT_TRUE(j.contains("machine"));
    EXPECT_GE(j["machine"]["nproc"].get<int>(), 1);
    EXPECT_FALSE(j["machine"]["cpu"].get<std::string>().empty());
    ASSERT_TRUE(j["results"].is_array());
    std::map<std::string, nlohmann::json> byMethod;
    for (auto& r : j["results"]) {
        for (const char* k : {"scene", "strands", "method", "variant", "pos_err_mean", "pos_err_mean_rel", "pos_err_p95",
                              "len_err_mean", "len_err_max", "penetration", "jitter_ratio", "ms_per_frame",
                              "peak_rss_mb"})
            ASSERT_TRUE(r.contains(k)) << k;
        EXPECT_EQ(r["strands"].get<int>(), 200);
        EXPECT_GT(r["ms_per_frame"].get<double>(), 0);
        EXPECT_GT(r["peak_rss_mb"].get<double>(), 1);
        EXPECT_GE(r["penetration"].get<double>(), 0);
        EXPECT_LE(r["penetration"].get<double>(), 1);
        byMethod[r["method"].get<std::string>() + "/" + r["variant"].get<std::string>()] = r;
    }
    ASSERT_TRUE(byMethod.count("sim/gt"));
    const auto& gt = byMethod["sim/gt"];
    EXPECT_EQ(gt["pos_err_mean"].get<double>(), 0.0);
    EXPECT_EQ(gt["pos_err_p95"].get<double>(), 0.0);
    EXPECT_EQ(gt["jitter_ratio"].get<double>(), 1.0);
    EXPECT_LT(gt["len_err_max"].get<double>(), 1e-3);  // DFTL keeps lengths
    ASSERT_TRUE(byMethod.count("interp/guides=24"));
    ASSERT_TRUE(byMethod.count("interp-ftl/guides=24"));
    const auto& ip = byMethod["interp/guides=24"];
    const auto& ftl = byMethod["interp-ftl/guides=24"];
    EXPECT_GT(ip["pos_err_mean"].get<double>(), 0.0);
    EXPECT_GE(ip["pos_err_p95"].get<double>(), 0.0);
    EXPECT_LT(ftl["len_err_max"].get<double>(), 1e-3);
    EXPECT_GT(ip["len_err_max"].get<double>(), ftl["len_err_max"].get<double>());
    EXPECT_GT(ip["jitter_ratio"].get<double>(), 0.0);
    // Guide methods ran on guides at the ground truth's substeps (1); field once more on the
    // scene's cheap guides (sim.substeps, 4), and the two differ.
    EXPECT_EQ(j["ground_truth"][0]["guide_substeps"].get<int>(), 1);
    EXPECT_EQ(j["ground_truth"][0]["cheap_guide_substeps"].get<int>(), 4);
    ASSERT_TRUE(byMethod.count("field/guides=24"));
    ASSERT_TRUE(byMethod.count("field/guides=24,substeps=4"));
    EXPECT_NE(byMethod["field/guides=24"]["pos_err_mean"].get<double>(),
              byMethod["field/guides=24,substeps=4"]["pos_err_mean"].get<double>());
    EXPECT_FALSE(byMethod.count("interp-ftl/guides=24,substeps=4"));
    EXPECT_NE(benchMarkdown(rep).find("uses the scene's cheap 4-substep guides"), std::string::npos);
    // A cheaper setting below the ground truth's single substep: iterations 1.
    EXPECT_TRUE(byMethod.count("sim/substeps=1,iterations=1"));
    // sr either ran or is listed as skipped with its reason; never silently missing.
    bool srSeen = false;
    for (auto& [k, r] : byMethod) srSeen |= k.rfind("sr/", 0) == 0;
    for (auto& s : j["skipped"]) {
        EXPECT_FALSE(s["reason"].get<std::string>().empty());
        srSeen |= s["method"] == "sr";
    }
    EXPECT_TRUE(srSeen);
    ASSERT_EQ(j["write_only"].size(), 1u);
    EXPECT_GT(j["write_only"][0]["ms_per_frame"].get<double>(), 0);
    // The write-only figure is the median of its writes.
    std::vector<double> runs = j["write_only"][0]["runs_ms_per_frame"].get<std::vector<double>>();
    ASSERT_EQ(runs.size(), 3u);
    std::sort(runs.begin(), runs.end());
    EXPECT_EQ(runs[1], j["write_only"][0]["ms_per_frame"].get<double>());
    // The frame loop's cost, read from each child's --stats: its set-up (load, colliders, scalp
    // and guides, model) is taken out, so the loop is below the end-to-end figure.
    for (auto& [k, r] : byMethod) {
        EXPECT_GT(r["setup_ms"].get<double>(), 0) << k;
        EXPECT_GT(r["loop_ms_per_frame"].get<double>(), 0) << k;
        EXPECT_LT(r["loop_ms_per_frame"].get<double>(), r["ms_per_frame"].get<double>()) << k;
    }
    const std::string md = benchMarkdown(rep);
    EXPECT_NE(md.find("| interp-ftl |"), std::string::npos);
    EXPECT_NE(md.find("Ground truth of bench-in-0"), std::string::npos);
    // Method caches are removed after evaluation (no --keep); the scene stays in --work.
    EXPECT_TRUE(fs::exists(d / "work/scene0/n200/scene.json"));
    EXPECT_FALSE(fs::exists(d / "work/scene0/n200/interp.abc"));
    // The plot: its CSV beside it, one row per result with the documented header; the picture
    // when Debian's matplotlib is there (scripts/setup.sh installs it), else the command.
    const BenchPlot plot = writeBenchPlot(rep, d / "plot.png");
    EXPECT_EQ(plot.csv, d / "plot.csv");
    {
        std::ifstream in(plot.csv);
        std::string line;
        ASSERT_TRUE(std::getline(in, line));
        EXPECT_EQ(line, kBenchCsvHeader);
        size_t rows = 0;
        bool quotedVariant = false;
        while (std::getline(in, line)) {
            ++rows;
            quotedVariant |= line.find(",\"guides=24,substeps=4\",") != std::string::npos;
        }
        EXPECT_EQ(rows, j["results"].size());
        EXPECT_TRUE(quotedVariant);  // a variant with a comma is one quoted cell
    }
    if (std::system("/usr/bin/python3 -c 'import matplotlib' >/dev/null 2>&1") == 0) {
        EXPECT_TRUE(plot.run.drawn) << plot.run.reason;
        EXPECT_GT(fs::file_size(d / "plot.png"), 1000u);
    } else {
        EXPECT_FALSE(plot.run.drawn);
        EXPECT_NE(plot.run.command.find("plot_bench.py"), std::string::npos);
    }
    EXPECT_THROW(writeBenchPlot(rep, d / "plot.csv"), ValueError);
    fs::remove_all(d);
}

TEST(BenchCli, UsageErrorsExit2AndAMissingBakeExits1) {
    const std::string hairsr = (kBin / "hairsr").string();
    const std::string quiet = " >/dev/null 2>&1";
    EXPECT_EQ(runCommand(hairsr + " bench --help" + quiet), 0);
    EXPECT_EQ(runCommand(hairsr + " bench --sizes abc" + quiet), 2);
    EXPECT_EQ(runCommand(hairsr + " bench --sizes 0" + quiet), 2);
    EXPECT_EQ(runCommand(hairsr + " bench --frames 2" + quiet), 2);
    EXPECT_EQ(runCommand(hairsr + " bench --methods interp,magic" + quiet), 2);
    EXPECT_EQ(runCommand(hairsr + " bench --models small" + quiet), 2);
    const fs::path d = tempDir("cli");
    EXPECT_EQ(runCommand(hairsr + " bench --quick --bake " + (d / "nope").string() + " --json " +
                         (d / "b.json").string() + quiet),
              1);
    EXPECT_FALSE(fs::exists(d / "b.json"));
    fs::remove_all(d);
}
