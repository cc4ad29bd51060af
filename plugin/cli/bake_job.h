// SPDX-License-Identifier: GPL-3.0-or-later
// The main job, as a function both `hairsr-bake` and `hairsr bench` call: scene to dense
// animated curve cache, streamed frame by frame (memory bounded by a frame):
//   import -> scalp + guides -> guide simulation (or a DCC's guide cache) -> per frame:
//   LR geometry image -> SR -> HR field -> dense strands -> length + collision projection
//   -> write.
// `method` "sim" instead simulates every dense strand (the full simulation).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "plugin/cli/cli_progress.h"
#include "plugin/cli/cli_util.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

struct BakeJob {
    std::string scene;
    std::filesystem::path output;        ///< empty: the scene's output
    std::string frames;                  ///< "A-B", "A" or empty (the scene's range)
    std::string method;                  ///< empty: the scene's upres.method
    std::filesystem::path model;         ///< empty: the scene's, else the shipped default
    std::filesystem::path preview;       ///< PNG of a few frames; empty: none
    bool dryRun = false;                 ///< set up and check everything, write nothing
};

struct BakeResult {
    std::filesystem::path output;
    int frames = 0;
    size_t strands = 0, points = 0, guides = 0;
    std::string method;
    StatsTable stats;                    ///< per-stage times and counters
    std::vector<std::string> stagesRun, stagesSkipped;
    double totalMs = 0, writeMs = 0;
    double peakRssMb = 0;
    int postNotConverged = 0;
};

BakeResult runBake(const BakeJob& job, const GlobalOptions& g, CliProgress& progress);

}  // namespace hairsr::cli
