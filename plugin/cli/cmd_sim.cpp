// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr sim SCENE.json -o CACHE.abc [--frames A-B] [--guides]`: simulate every strand of the
// scene's groom (the full simulation, the ground truth), or only its guides (the guide cache
// that `hairsr upres`, `hairsr-bake --guides` and farm chunks read), and write the animated
// cache: the bake of job/bake_job.h with method sim, or guides only.
#include <cstdio>

#include "plugin/cli/bake_run.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace {

struct SimArgs {
    BakeRequest rq;
    std::string output;
    bool stats = false, guides = false;
};

int runSim(const SimArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    BakeRequest rq = a.rq;
    rq.tool = a.guides ? "hairsr guide sim" : "hairsr sim";
    rq.curvesName = a.guides ? "guides" : "strands";
    rq.methodInDescription = false;
    rq.output = a.output;
    rq.options.threads = g.threads;
    if (a.guides) rq.options.guidesOnly = true;
    else rq.options.method = Method::Sim;
    BakeOutcome r = runBakeRequest(rq, progress);
    progress.info("wrote " + r.output.string() + ": " + std::to_string(r.stats.frames) + " frames of " +
                  std::to_string(r.strands) + (a.guides ? " guides" : " strands"));
    if (a.stats) {
        const BakeStats& s = r.stats;
        StatsTable& t = r.table;
        t.add("sim per frame", s.framesSimulated ? s.guideMs / s.framesSimulated : 0, "ms");
        t.add("  roots", s.solver.rootsMs, "ms");
        t.add("  predict", s.solver.predictMs, "ms");
        t.add("  hair-hair grid", s.solver.hairHairMs, "ms");
        t.add("  shape", s.solver.shapeMs, "ms");
        t.add("  project+collide", s.solver.projectMs, "ms");
        t.add("  velocity", s.solver.velocityMs, "ms");
        t.add("frames simulated", s.framesSimulated, "");
        t.add("substeps", double(s.solver.steps), "");
        t.add("contacts", double(s.solver.contacts), "particle-substeps");
        t.add("teleports", double(s.solver.teleports), "");
        printBakeStats(r, "hairsr sim --stats:");
    }
    progress.finish(true, r.output.string());
    return 0;
}

}  // namespace

void registerSim(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("sim", "Simulate every strand (or only the guides) of a scene and write the cache");
    auto a = std::make_shared<SimArgs>();
    cmd->add_option("SCENE", a->rq.scene, "scene .json")->required();
    cmd->add_option("-o,--output", a->output, "output cache .abc (default: the scene's output)");
    addFramesOption(*cmd, a->rq.options.frames,
                    "frames to write, A-B (inclusive) or A; simulation always starts at the scene's first frame");
    cmd->add_flag("--guides", a->guides, "simulate only the guides (the groom's own, or those chosen from a dense groom)");
    addCacheFormatOption(*cmd, a->rq.format);
    addCachedWritesOption(*cmd, a->rq.cachedWrites);
    cmd->add_flag("--stats", a->stats, "print per-stage times and counters on stderr");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runSim(*a, g); }; });
}

}  // namespace hairsr::cli
