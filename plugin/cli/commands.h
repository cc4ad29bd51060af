// SPDX-License-Identifier: GPL-3.0-or-later
// The `hairsr` subcommands. Each register function adds one subcommand to the app and, when
// that subcommand is chosen, sets `run` to the function that does the work and returns the
// exit code (0 ok, 1 failure). Usage errors are CLI11's (exit 2); hairsr::Error thrown by
// `run` becomes one "hairsr: error: ..." line and exit 1.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "core/scene/enums.h"
#include "io/alembic/curve_cache.h"
#include "job/bake_options.h"

namespace hairsr::cli {

struct GlobalOptions {
    int threads = 0;                 ///< 0 = all cores
    std::string progress = "auto";   ///< auto|bar|plain|json|none
    bool quiet = false;
    bool verbose = false;
    std::function<int()> run;
};

void registerInfo(CLI::App& app, GlobalOptions& g);
void registerConvert(CLI::App& app, GlobalOptions& g);
void registerScene(CLI::App& app, GlobalOptions& g);
void registerSim(CLI::App& app, GlobalOptions& g);
void registerUpres(CLI::App& app, GlobalOptions& g);
void registerGi(CLI::App& app, GlobalOptions& g);
void registerDataset(CLI::App& app, GlobalOptions& g);
void registerTrain(CLI::App& app, GlobalOptions& g);
void registerBench(CLI::App& app, GlobalOptions& g);
void registerCompare(CLI::App& app, GlobalOptions& g);
void registerExportNpy(CLI::App& app, GlobalOptions& g);
void registerImportNpy(CLI::App& app, GlobalOptions& g);
void registerMerge(CLI::App& app, GlobalOptions& g);
void registerFarm(CLI::App& app, GlobalOptions& g);

/// Adds --threads, --progress, -q, -v to a (sub)command.
void addCommonOptions(CLI::App& cmd, GlobalOptions& g);

/// Adds `--method NAME` (kMethodNames; a bad name is a usage error naming every method).
CLI::Option* addMethodOption(CLI::App& cmd, std::optional<Method>& method, const std::string& help);
/// Adds `--frames A-B` (parseFrameRange; a bad range is a usage error).
CLI::Option* addFramesOption(CLI::App& cmd, std::optional<FrameRange>& frames, const std::string& help);
/// Adds `--format hdf5|ogawa` (the cache's Alembic back end; kCacheFormatNames).
CLI::Option* addCacheFormatOption(CLI::App& cmd, CacheFormat& format);
/// `--cached-writes`: the cache's samples through the page cache too (CurveCacheOptions::
/// bypassPageCache off).
CLI::Option* addCachedWritesOption(CLI::App& cmd, bool& cachedWrites);
/// "sim, interp, ... or sr" with one line per method, for --help.
std::string methodHelp();

}  // namespace hairsr::cli
