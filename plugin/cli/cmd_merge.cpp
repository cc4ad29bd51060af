// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr merge CHUNK.abc... -o SHOT.abc [--frames A-B]`: chunk caches of one shot (contiguous
// frame ranges, same curves, time sampling and attributes) into one cache, sample by sample
// as stored (io/alembic/cache_merge.h).
#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "io/alembic/cache_merge.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/cli_util.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

struct MergeArgs {
    std::vector<std::string> chunks;
    std::string output, frames;
};

int runMerge(const MergeArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    try {
        CacheMergeOptions opt;
        if (!a.frames.empty()) {
            const FrameRange r = parseFrameRange(a.frames);
            opt.expectFirst = r.first;
            opt.expectLast = r.last;
            if (opt.expectFirst == 0 && opt.expectLast == 0)
                throw ValueError("merge: --frames 0-0 cannot be told from no range; give the chunks' frames");
        }
        std::vector<fs::path> chunks(a.chunks.begin(), a.chunks.end());
        Stopwatch sw;
        const CacheMergeResult r = mergeCurveCaches(chunks, a.output, opt, &progress);
        progress.stageDone("merge", sw.ms() / 1000);
        progress.info("merged " + std::to_string(r.chunks) + " chunk(s) into " + a.output + ": frames " +
                      std::to_string(r.firstFrame) + "-" + std::to_string(r.lastFrame) + " of " +
                      std::to_string(r.curves) + " curves");
        progress.finish(true, a.output);
        return 0;
    } catch (const Cancelled&) {
        progress.finish(false, "", "cancelled");
        throw;
    } catch (const Error& e) {
        progress.finish(false, "", e.what());
        throw;
    }
}

}  // namespace

void registerMerge(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("merge", "Merge the chunk caches of one shot into one cache, sample by sample");
    auto a = std::make_shared<MergeArgs>();
    cmd->add_option("CHUNK", a->chunks, "chunk caches .abc (any order; contiguous frames)")->required();
    cmd->add_option("-o,--output", a->output, "the merged cache .abc")->required();
    cmd->add_option("--frames", a->frames, "frames the merged cache must hold exactly, A-B (an incomplete set is an error)");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runMerge(*a, g); }; });
}

}  // namespace hairsr::cli
