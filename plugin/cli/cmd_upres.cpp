// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr upres SCENE.json --guides GUIDES.abc --method M -o DENSE.abc`: dense strands from a
// guide cache, frame by frame, with the post-process.
#include <cstdio>
#include <filesystem>

#include "core/base/error.h"
#include "core/pipeline/dense_frames.h"
#include "io/alembic/curve_cache.h"
#include "plugin/cli/guide_source.h"
#include "plugin/cli/run_context.h"
#include "plugin/cli/sr_bridge.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

namespace {

struct UpresArgs {
    std::string scene, guides, method, output, frames, model;
    bool stats = false;
};

int runUpres(const UpresArgs& a, const GlobalOptions& g) {
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    Stopwatch total;
    auto ctx = openScene(a.scene, g, progress, true, true, true);
    const SceneDesc& desc = ctx->scene();
    DenseMethod method = DenseMethod::parse(a.method.empty() ? desc.upres.method : a.method);
    SuperResolve sr;
    if (method.isSr) sr = makeSuperResolve(a.model.empty() ? desc.upres.model : fs::path(a.model), *ctx->groom->upres);
    GuideCache guides(a.guides, *ctx->groom);
    auto [first, last] = a.frames.empty() ? std::make_pair(guides.firstFrame(), guides.lastFrame())
                                          : parseFrameRange(a.frames);
    fs::path out = a.output.empty() ? desc.output : fs::path(a.output);
    if (out.empty()) throw ValueError(a.scene + ": no output: give -o or set \"output\" in the scene");

    DenseFrames frames(desc, *ctx->groom, &ctx->colliders, method, sr);
    CurveCacheOptions opt;
    opt.fps = desc.fps;
    opt.firstFrame = first;
    opt.description = "hairsr upres (" + method.name + ") of " + fs::path(a.scene).filename().string();
    CurveCacheWriter writer(out, curveCounts(ctx->groom->dense), ctx->groom->dense.widths, opt);
    std::vector<Vec3f> gp;
    DenseFrameStats st;
    double readMs = 0, writeMs = 0;
    int notConverged = 0;
    for (int f = first; f <= last; ++f) {
        checkCancelled(&progress);
        Stopwatch sw;
        guides.read(f, gp);
        readMs += sw.ms();
        std::vector<Vec3f> dense = frames.make(f, gp, &st, &progress);
        if (!st.post.converged) ++notConverged;
        sw.restart();
        writer.writeFrame(dense.data(), nullptr);
        writeMs += sw.ms();
        progress.report("upres", f - first + 1, last - first + 1);
    }
    Stopwatch sw;
    writer.finish();
    writeMs += sw.ms();
    if (notConverged)
        progress.warn(std::to_string(notConverged) + " frame(s) where lengths and collisions could not both be met; "
                      "samples were left outside the colliders");
    progress.info("wrote " + out.string() + ": " + std::to_string(last - first + 1) + " frames of " +
                  std::to_string(ctx->groom->dense.strandCount()) + " strands (" + method.name + ")");
    if (a.stats) {
        StatsTable& t = ctx->stats;
        const int n = last - first + 1;
        t.add("read guides", readMs, "ms");
        t.add("upres", st.upresMs, "ms");
        t.add("sr", st.srMs, "ms");
        t.add("post-process", st.postMs, "ms");
        t.add("write", writeMs, "ms");
        t.add("per frame", (readMs + st.upresMs + st.srMs + st.postMs + writeMs) / n, "ms");
        t.add("stage lengths", frames.lengthsStage() ? 1 : 0, frames.lengthsStage() ? "ran" : "skipped");
        t.add("stage collisions", frames.collisionsStage() ? 1 : 0, frames.collisionsStage() ? "ran" : "skipped");
        t.add("guides", double(ctx->groom->guides.strandCount()), "");
        t.add("dense strands", double(ctx->groom->dense.strandCount()), "");
        t.add("total", total.ms(), "ms");
        t.add("peak RSS", peakRssMb(), "MiB");
        t.print("hairsr upres --stats:");
    }
    progress.finish(true, out.string());
    return 0;
}

}  // namespace

void registerUpres(CLI::App& app, GlobalOptions& g) {
    auto* cmd = app.add_subcommand("upres", "Dense strands from a guide cache");
    auto a = std::make_shared<UpresArgs>();
    cmd->add_option("SCENE", a->scene, "scene .json")->required();
    cmd->add_option("--guides", a->guides, "guide cache (from `hairsr sim SCENE --guides`)")->required();
    cmd->add_option("--method", a->method,
                    "interp, interp-ftl, follow, paper, paper-tri, delaunay, field or sr (default: the scene's)");
    cmd->add_option("--model", a->model, "SR model file (default: the scene's, else the shipped model)");
    cmd->add_option("-o,--output", a->output, "output cache .abc (default: the scene's output)");
    cmd->add_option("--frames", a->frames, "frames A-B (default: every frame of the guide cache)");
    cmd->add_flag("--stats", a->stats, "print per-stage times and counters on stderr");
    addCommonOptions(*cmd, g);
    cmd->callback([a, &g] { g.run = [a, &g] { return runUpres(*a, g); }; });
}

}  // namespace hairsr::cli
