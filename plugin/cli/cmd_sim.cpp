// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr sim SCENE.json -o CACHE.abc [--frames A-B] [--guides]`: simulate every strand of the
// scene's groom (the full simulation, the ground truth), or only its guides, and write the
// animated cache.
#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "core/pipeline/simulate.h"
#include "io/alembic/curve_cache.h"
#include "plugin/cli/run_context.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

struct SimArgs {
    std::string scene, output, frames;
    bool stats = false, guides = false;
};

int runSim(const SimArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    Stopwatch total;
    auto ctx = openScene(a.scene, g, progress, true, a.guides, false);
    const SceneDesc& desc = ctx->scene();
    auto [first, last] = a.frames.empty() ? std::make_pair(desc.frameStart, desc.frameEnd) : parseFrameRange(a.frames);
    fs::path out = a.output.empty() ? desc.output : fs::path(a.output);
    if (out.empty()) throw ValueError(a.scene + ": no output: give -o or set \"output\" in the scene");
    const StrandSet& strands = a.guides ? ctx->groom->guides : ctx->data.groom;
    if (a.guides)
        progress.info("simulating " + std::to_string(strands.strandCount()) + " guides of " +
                      std::to_string(ctx->groom->dense.strandCount()) + " strands");

    CurveCacheOptions opt;
    opt.fps = desc.fps;
    opt.firstFrame = std::max(first, desc.frameStart);
    opt.description = std::string(a.guides ? "hairsr guide sim of " : "hairsr sim of ") + fs::path(a.scene).filename().string();
    opt.curvesName = a.guides ? "guides" : "strands";
    CurveCacheWriter writer(out, curveCounts(strands), strands.widths, opt);
    SimRunStats st = runSimulation(
        desc, strands, &ctx->colliders, first, last,
        [&](int, const std::vector<Vec3f>& p, const std::vector<Vec3f>& v) { writer.writeFrame(p.data(), v.data()); },
        &progress);
    Stopwatch sw;
    writer.finish();
    const double finishMs = sw.ms();
    progress.stageDone("sim", st.simMs / 1000);
    progress.stageDone("write", (st.sinkMs + finishMs) / 1000);
    progress.info("wrote " + out.string() + ": " + std::to_string(st.framesWritten) + " frames of " +
                  std::to_string(strands.strandCount()) + (a.guides ? " guides" : " strands"));
    if (a.stats) {
        StatsTable& t = ctx->stats;
        t.add("sim", st.simMs, "ms");
        t.add("sim per frame", st.framesSimulated ? st.simMs / st.framesSimulated : 0, "ms");
        t.add("  roots", st.solver.rootsMs, "ms");
        t.add("  predict", st.solver.predictMs, "ms");
        t.add("  hair-hair grid", st.solver.hairHairMs, "ms");
        t.add("  shape", st.solver.shapeMs, "ms");
        t.add("  project+collide", st.solver.projectMs, "ms");
        t.add("  velocity", st.solver.velocityMs, "ms");
        t.add("write", st.sinkMs + finishMs, "ms");
        t.add("frames simulated", st.framesSimulated, "");
        t.add("frames written", st.framesWritten, "");
        t.add("substeps", double(st.solver.steps), "");
        t.add("contacts", double(st.solver.contacts), "particle-substeps");
        t.add("teleports", double(st.solver.teleports), "");
        t.add("strands", double(strands.strandCount()), "");
        t.add("points", double(strands.pointCount()), "");
        t.add("colliders", double(ctx->colliders.size()), "");
        t.add("hair-hair", desc.sim.hairHair ? 1 : 0, desc.sim.hairHair ? "on" : "off");
        t.add("total", total.ms(), "ms");
        t.add("peak RSS", peakRssMb(), "MiB");
        t.print("hairsr sim --stats:");
    }
    progress.finish(true, out.string());
    return 0;
}

}  // namespace

void registerSim(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("sim", "Simulate every strand (or only the guides) of a scene and write the cache");
    auto a = std::make_shared<SimArgs>();
    cmd->add_option("SCENE", a->scene, "scene .json")->required();
    cmd->add_option("-o,--output", a->output, "output cache .abc (default: the scene's output)");
    cmd->add_option("--frames", a->frames, "frames to write, A-B (inclusive) or A; simulation always starts at the scene's first frame");
    cmd->add_flag("--guides", a->guides, "simulate only the guides (the groom's own, or those chosen from a dense groom)");
    cmd->add_flag("--stats", a->stats, "print per-stage times and counters on stderr");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runSim(*a, g); }; });
}

}  // namespace hairsr::cli
