// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr upres SCENE.json --guides GUIDES.abc [--method M] -o DENSE.abc`: dense strands from a
// guide cache, frame by frame, with the post-process: the bake of job/bake_job.h reading its
// guides from the cache, over the frames the cache holds unless --frames says otherwise.
#include <cstdio>

#include "plugin/cli/bake_run.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace {

struct UpresArgs {
    BakeRequest rq;
    std::string guides, output, model;
    bool stats = false;
};

int runUpres(UpresArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    BakeRequest rq = a.rq;
    rq.tool = "hairsr upres";
    rq.output = a.output;
    rq.options.guideCache = a.guides;
    rq.options.framesFromGuideCache = true;
    rq.options.model = a.model;
    rq.options.threads = g.threads;
    BakeOutcome r = runBakeRequest(rq, progress);
    progress.info("wrote " + r.output.string() + ": " + std::to_string(r.stats.frames) + " frames of " +
                  std::to_string(r.strands) + " strands (" + methodName(r.method) + ")");
    if (a.stats) printBakeStats(r, "hairsr upres --stats:");
    progress.finish(true, r.output.string());
    return 0;
}

}  // namespace

void registerUpres(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("upres", "Dense strands from a guide cache");
    auto a = std::make_shared<UpresArgs>();
    cmd->add_option("SCENE", a->rq.scene, "scene .json")->required();
    cmd->add_option("--guides", a->guides, "guide cache (from `hairsr sim SCENE --guides`)")->required();
    addMethodOption(*cmd, a->rq.options.method, "how dense strands are made (default: the scene's upres.method)");
    cmd->add_option("--model", a->model, "SR model file, or 'default' (default: the scene's, else the shipped model)");
    cmd->add_option("-o,--output", a->output, "output cache .abc (default: the scene's output)");
    addFramesOption(*cmd, a->rq.options.frames, "frames A-B (default: every frame of the guide cache)");
    addCacheFormatOption(*cmd, a->rq.format);
    addCachedWritesOption(*cmd, a->rq.cachedWrites);
    cmd->add_flag("--stats", a->stats, "print per-stage times and counters on stderr");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runUpres(*a, g); }; });
}

}  // namespace hairsr::cli
