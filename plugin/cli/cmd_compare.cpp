// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr compare CACHE REFERENCE`: how far one animated curve cache is from another, with the
// metrics of `hairsr bench` (docs/benchmarks.md). Used to check that a simulation has
// converged (the same scene at N and 2N substeps) or how close a bake comes to a reference.
#include <cmath>
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"
#include "bench/suite/bench_metrics.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace {

// Rest length of each curve: its polyline length in the reference's first frame.
std::vector<double> lengthsOfFirstFrame(const std::string& path) {
    CurveCacheReader reader(path);
    const auto& nv = reader.info().nVertices;
    if (reader.info().frames < 1) throw FormatError(path + ": the cache has no frames");
    std::vector<Vec3f> p;
    reader.readPositions(0, p);
    std::vector<double> len(nv.size(), 0.0);
    size_t o = 0;
    for (size_t s = 0; s < nv.size(); ++s) {
        for (int32_t i = 1; i < nv[s]; ++i) len[s] += length(Vec3d(p[o + i]) - Vec3d(p[o + i - 1]));
        if (!(len[s] > 0))
            throw ValueError(path + ": frame 0: strand " + std::to_string(s) +
                             " has zero length; relative errors need a length");
        o += size_t(nv[s]);
    }
    return len;
}

/// Empty when the two caches have the same curves and frame count; otherwise what differs,
/// e.g. "topology: 100 curves each, but point counts differ at curve 3 (32 vs 16)".
std::string structureDifference(const CurveCacheInfo& a, const CurveCacheInfo& b) {
    if (a.nVertices.size() != b.nVertices.size())
        return "topology: " + std::to_string(a.nVertices.size()) + " vs " +
               std::to_string(b.nVertices.size()) + " curves (" + std::to_string(a.pointCount()) +
               " vs " + std::to_string(b.pointCount()) + " points)";
    size_t firstDiff = a.nVertices.size(), diffs = 0;
    for (size_t c = 0; c < a.nVertices.size(); ++c)
        if (a.nVertices[c] != b.nVertices[c]) {
            if (diffs++ == 0) firstDiff = c;
        }
    if (diffs > 0) {
        std::string out = "topology: " + std::to_string(a.nVertices.size()) +
                          " curves each, but point counts differ at curve " +
                          std::to_string(firstDiff) + " (" +
                          std::to_string(a.nVertices[firstDiff]) + " vs " +
                          std::to_string(b.nVertices[firstDiff]) + ")";
        if (diffs > 1) out += " and at " + std::to_string(diffs - 1) + " more curves";
        return out + "; points " + std::to_string(a.pointCount()) + " vs " +
               std::to_string(b.pointCount());
    }
    if (a.frames != b.frames)
        return "frames: " + std::to_string(a.frames) + " vs " + std::to_string(b.frames) +
               " (same " + std::to_string(a.nVertices.size()) + " curves)";
    return "";
}

int runCompare(const std::string& cache, const std::string& reference, bool asJson,
               const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    {
        CurveCacheReader a(cache), b(reference);
        const std::string diff = structureDifference(a.info(), b.info());
        if (!diff.empty())
            throw ValueError(cache + " against " + reference + ": the caches differ in " + diff);
    }
    const std::vector<double> L0 = lengthsOfFirstFrame(reference);
    const CacheMetrics m = compareCaches(cache, reference, L0, nullptr, nullptr, {}, &progress);
    if (asJson) {
        nlohmann::json j{{"cache", cache},
                         {"reference", reference},
                         {"strands", m.strands},
                         {"points", m.points},
                         {"frames", m.frames},
                         {"pos_err_mean", m.posErrMean},
                         {"pos_err_mean_rel", m.posErrMeanRel},
                         {"pos_err_p95", m.posErrP95},
                         {"pos_err_max", m.posErrMax},
                         {"len_err_mean", m.lenErrMean},
                         {"len_err_max", m.lenErrMax},
                         {"jitter", m.jitter}};
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }
    std::printf("strands: %zu, points: %zu, frames: %d\n", m.strands, m.points, m.frames);
    std::printf("position error: mean %.6g (%.3f%% of strand length), p95 %.6g, max %.6g\n",
                m.posErrMean, 100 * m.posErrMeanRel, m.posErrP95, m.posErrMax);
    std::printf("length error of the cache (vs the reference's first frame): mean %.3g, max %.3g\n",
                m.lenErrMean, m.lenErrMax);
    std::printf("jitter of the cache: %.6g per frame^2\n", m.jitter);
    return 0;
}

}  // namespace

void registerCompare(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand(
        "compare", "How far a curve cache is from a reference cache (same curves and frames)");
    auto cache = std::make_shared<std::string>();
    auto reference = std::make_shared<std::string>();
    auto asJson = std::make_shared<bool>(false);
    cmd->add_option("CACHE", *cache, "the cache to measure (.abc)")->required()->check(CLI::ExistingFile);
    cmd->add_option("REFERENCE", *reference, "the reference cache (.abc); its first frame gives "
                                             "the strand lengths")
        ->required()
        ->check(CLI::ExistingFile);
    cmd->add_flag("--json", *asJson, "print JSON on stdout");
    addCommonOptions(*cmd, g);
    cmd->callback([=, &g] { g.run = [=, &g] { return runCompare(*cache, *reference, *asJson, g); }; });
}

}  // namespace hairsr::cli
