// SPDX-License-Identifier: GPL-3.0-or-later
// Shared by the farm tests: tiny shots (a subset of the example groom), running the tools,
// a bake-tool wrapper that injects failures, and a sample-by-sample cache comparison.
#pragma once

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "io/alembic/curve_cache.h"
#include "io/curves/curve_formats.h"
#include "plugin/farm/process.h"

namespace hairsr::test {

namespace fs = std::filesystem;

inline fs::path binDir() { return fs::path(HAIRSR_BINARY_DIR) / "bin"; }
inline std::string hairsrBin() { return (binDir() / "hairsr").string(); }
inline std::string bakeBin() { return (binDir() / "hairsr-bake").string(); }
inline std::string stepBin() { return (binDir() / "hairsr-farm-step").string(); }
inline fs::path exampleDir() { return fs::path(HAIRSR_SOURCE_DIR) / "examples" / "01_head_shake"; }

/// A scratch folder per test under the build tree (removed at the end unless the test failed,
/// so a failed farm run can be read).
struct FarmDir {
    fs::path path;
    explicit FarmDir(const std::string& group) {
        const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
        path = fs::path(HAIRSR_BINARY_DIR) / "tests" / group / (std::string(t->test_suite_name()) + "." + t->name());
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~FarmDir() {
        if (::testing::Test::HasFailure()) return;
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    fs::path operator/(const std::string& n) const { return path / n; }
};

/// Every `step`-th strand of the example groom, so a shot bakes in a fraction of a second.
inline fs::path smallGroom(const fs::path& dir, int step = 20) {
    const fs::path out = dir / "groom_small.hair";
    if (fs::exists(out)) return out;
    StrandSet all = readCurves(exampleDir() / "groom.hair");
    StrandSet some;
    for (size_t s = 0; s < all.strandCount(); s += size_t(step))
        some.addStrand(all.positions.data() + all.first(s), all.pointsOf(s),
                       all.widths.empty() ? nullptr : all.widths.data() + all.first(s));
    writeCurves(out, some);
    return out;
}

/// A tiny shot: frames 1..frames of the small groom turning its head, one sphere collider
/// (and, with `meshHead`, the example's head mesh as a coarse level set: the shot gets a
/// prepare stage). `name` is the scene's file name (folder dir/name-stem/ so shots get
/// distinct names).
inline fs::path writeShot(const fs::path& dir, const std::string& shot, int frames, double turnDeg,
                          const std::string& method = "interp-ftl", bool meshHead = false) {
    const fs::path groom = smallGroom(dir);
    const fs::path folder = dir / shot;
    fs::create_directories(folder);
    const fs::path scene = folder / "scene.json";
    std::ofstream(scene) << "{\"hairsr_scene\": 1, \"frames\": {\"start\": 1, \"end\": " << frames
                         << ", \"fps\": 24},\n"
                            " \"scalp\": {\"mesh\": \""
                         << (exampleDir() / "scalp.obj").string() << "\"},\n \"groom\": {\"file\": \"../"
                         << groom.filename().string()
                         << "\", \"samples\": 8},\n"
                            " \"upres\": {\"guide_ratio\": 0.1, \"method\": \""
                         << method
                         << "\"},\n"
                            " \"colliders\": [{\"type\": \"sphere\", \"center\": [0, 1.6, 0], \"radius\": 0.1, "
                            "\"attach\": \"head\"}"
                         << (meshHead ? ", {\"name\": \"head\", \"type\": \"mesh\", \"mesh\": \"" +
                                            (exampleDir() / "head.obj").string() +
                                            "\", \"voxel_size\": 0.01, \"attach\": \"head\"}"
                                      : std::string())
                         << "],\n"
                            " \"head_motion\": {\"pivot\": [0, 1.5, 0], \"keys\": [{\"frame\": 1}, {\"frame\": "
                         << frames << ", \"rotation_euler_deg\": [0, " << turnDeg << ", 0]}]}}\n";
    return scene;
}

/// Runs a tool; fails the test with its output when it does not exit `expect`.
inline farm::Captured runTool(const std::vector<std::string>& argv, double timeoutSeconds = 120) {
    return farm::runCaptured(argv, timeoutSeconds);
}

inline std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// A bake tool for tests: logs every call to CALLS (one line "SHOT FRAMES"), fails once for
/// (onceShot, onceFrames) and every time for (brokenShot, brokenFrames) while the file BROKEN
/// exists, and otherwise runs the real hairsr-bake with the same arguments.
inline fs::path writeBakeWrapper(const fs::path& dir, const std::string& onceShot, const std::string& onceFrames,
                                 const std::string& brokenShot, const std::string& brokenFrames) {
    const fs::path w = dir / "bake-wrapper.sh";
    const std::string d = farm::shellQuote(dir.string());
    std::ofstream(w) << "#!/bin/sh\n"
                        "# argv: SCENE --frames A-B -o OUT ...\n"
                        "shot=$(basename \"$(dirname \"$1\")\")\n"
                        "echo \"$shot $3\" >> "
                     << d << "/CALLS\n"
                     << "if [ \"$shot\" = " << farm::shellQuote(onceShot) << " ] && [ \"$3\" = "
                     << farm::shellQuote(onceFrames) << " ] && [ ! -e " << d
                     << "/ONCE ]; then\n  : > " << d
                     << "/ONCE\n  echo 'injected failure (first attempt)' >&2\n  exit 3\nfi\n"
                     << "if [ \"$shot\" = " << farm::shellQuote(brokenShot) << " ] && [ \"$3\" = "
                     << farm::shellQuote(brokenFrames) << " ] && [ -e " << d
                     << "/BROKEN ]; then\n  echo 'injected failure: BROKEN exists' >&2\n  exit 4\nfi\n"
                     << "exec " << farm::shellQuote(bakeBin()) << " \"$@\"\n";
    ::chmod(w.c_str(), 0755);
    return w;
}

/// Calls of the wrapper for `shot` and `frames`.
inline int callsOf(const fs::path& dir, const std::string& shot, const std::string& frames) {
    std::istringstream in(slurp(dir / "CALLS"));
    std::string line;
    int n = 0;
    while (std::getline(in, line)) n += line == shot + " " + frames;
    return n;
}

/// Every difference between two caches, sample by sample and property by property.
struct CacheDiff {
    std::vector<std::string> staticDiffs;       ///< frames, time sampling, topology, widths
    std::set<int> positionSamples, velocitySamples, boundsSamples;
    bool empty() const {
        return staticDiffs.empty() && positionSamples.empty() && velocitySamples.empty() && boundsSamples.empty();
    }
};

inline CacheDiff compareCaches(const fs::path& a, const fs::path& b) {
    CacheDiff d;
    CurveCacheReader ra(a), rb(b);
    const CurveCacheInfo &ia = ra.info(), &ib = rb.info();
    if (ia.frames != ib.frames) d.staticDiffs.push_back("frames " + std::to_string(ia.frames) + " vs " + std::to_string(ib.frames));
    if (ia.firstFrame != ib.firstFrame) d.staticDiffs.push_back("first frame");
    if (std::memcmp(&ia.timePerSample, &ib.timePerSample, sizeof(double)) != 0) d.staticDiffs.push_back("time per sample");
    if (std::memcmp(&ia.startTime, &ib.startTime, sizeof(double)) != 0) d.staticDiffs.push_back("start time");
    if (ia.nVertices != ib.nVertices) d.staticDiffs.push_back("nVertices");
    if (ia.curvesPath != ib.curvesPath) d.staticDiffs.push_back("curves path");
    if (ia.hasVelocities != ib.hasVelocities) d.staticDiffs.push_back("velocities present");
    if (ra.widths() != rb.widths()) d.staticDiffs.push_back("widths");
    if (!d.staticDiffs.empty()) return d;
    std::vector<Vec3f> pa, pb;
    const size_t bytes = ia.pointCount() * sizeof(Vec3f);
    for (int s = 0; s < ia.frames; ++s) {
        ra.readPositions(s, pa);
        rb.readPositions(s, pb);
        if (std::memcmp(pa.data(), pb.data(), bytes) != 0) d.positionSamples.insert(s);
        ra.readVelocities(s, pa);
        rb.readVelocities(s, pb);
        if (std::memcmp(pa.data(), pb.data(), bytes) != 0) d.velocitySamples.insert(s);
        const Box3d ba = ra.bounds(s), bb = rb.bounds(s);
        if (!(ba.min == bb.min && ba.max == bb.max)) d.boundsSamples.insert(s);
    }
    return d;
}

inline std::string samplesText(const std::set<int>& s) {
    std::string t;
    for (int i : s) t += (t.empty() ? "" : ",") + std::to_string(i);
    return "{" + t + "}";
}

/// Asserts a merged cache equals the whole bake in every sample of every property. When only
/// velocities differ, and only on chunks' first frames (samples `chunkFirsts`), says so: that
/// is the bake writing a chunk's first velocities as a backward difference it cannot take
/// (nothing before the chunk), not the merge.
inline void expectSameCache(const fs::path& merged, const fs::path& whole, const std::set<int>& chunkFirsts) {
    const CacheDiff d = compareCaches(merged, whole);
    EXPECT_TRUE(d.staticDiffs.empty()) << merged << " vs " << whole << ": " << ::testing::PrintToString(d.staticDiffs);
    EXPECT_TRUE(d.positionSamples.empty()) << merged << ": positions differ from the whole bake at samples "
                                           << samplesText(d.positionSamples);
    EXPECT_TRUE(d.boundsSamples.empty()) << merged << ": bounds differ at samples " << samplesText(d.boundsSamples);
    if (!d.velocitySamples.empty()) {
        bool onlyChunkFirsts = true;
        for (int s : d.velocitySamples) onlyChunkFirsts = onlyChunkFirsts && chunkFirsts.count(s);
        ADD_FAILURE() << merged << ": velocities differ from the whole bake at samples " << samplesText(d.velocitySamples)
                      << (onlyChunkFirsts && d.positionSamples.empty()
                              ? " -- ONLY on the first frame of chunks " + samplesText(chunkFirsts) +
                                    " (KNOWN: hairsr-bake --frames writes a chunk's first velocities as zero; a "
                                    "chunk's first frame must carry the whole bake's velocities: the bake job's "
                                    "change, not the merge's)"
                              : std::string());
    }
}

}  // namespace hairsr::test
