// SPDX-License-Identifier: GPL-3.0-or-later
// The command-line side of a bake: what hairsr-bake, hairsr upres and hairsr sim share on top of
// the job layer (job/bake_job.h): read the scene once, resolve the options (usage errors before
// any set-up), check the output, set up, write the cache, the preview and the --stats table.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "io/alembic/curve_cache.h"
#include "job/bake_job.h"
#include "job/setup_cache.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/cli_util.h"

namespace hairsr::cli {

struct BakeRequest {
    std::string scene;                   ///< scene .json
    BakeOptions options;
    std::filesystem::path output;        ///< empty: the scene's output
    std::filesystem::path preview;       ///< PNG of a few frames; empty: none
    bool dryRun = false;                 ///< set up and check everything, write nothing
    std::string tool = "hairsr-bake";    ///< for the cache's description
    std::string curvesName = "dense";    ///< the curves object of the cache
    bool methodInDescription = true;     ///< "TOOL (METHOD) of SCENE", else "TOOL of SCENE"
    CacheFormat format = CacheFormat::Hdf5;  ///< the cache's back end (--format)
    bool cachedWrites = false;           ///< every write through the page cache (--cached-writes)
};

struct BakeOutcome {
    std::filesystem::path output;
    Method method = Method::Sr;
    FrameRange frames;
    size_t strands = 0, points = 0, guides = 0;
    BakeStats stats;
    std::vector<std::string> stagesRun, stagesSkipped;
    StatsTable table;                    ///< every stage time and counter, for --stats
    double totalMs = 0;
};

/// Runs `request`. Throws UsageError (options against the scene, the output path: exit 2) before
/// any set-up, the job's typed errors after it, Cancelled.
BakeOutcome runBakeRequest(const BakeRequest& request, CliProgress& progress);

/// hairsr-bake --setup-only: loads the scene's data and builds or reads its mesh level sets
/// through the set-up cache (job/setup_cache.h), writing the file when anything was built; no
/// frames. UsageError without a setup cache.
SetupCacheReport runSetupOnly(const BakeRequest& request, CliProgress& progress);

/// Prints the --stats table and the stages that ran and were skipped to stderr.
void printBakeStats(const BakeOutcome& outcome, const char* title);

}  // namespace hairsr::cli
