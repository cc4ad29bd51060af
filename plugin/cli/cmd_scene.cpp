// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr scene check FILE`: validate a scene file and everything it refers to.
#include <cstdio>

#include "core/base/error.h"
#include "core/pipeline/groom_setup.h"
#include "io/scene/scene_data.h"
#include "io/scene/scene_file.h"
#include "job/bake_job.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

namespace {

/// `scene check` is the bake's own set-up (job/bake_job.h) without the frames: everything a
/// bake of this scene would reject before its first frame is rejected here, with the same
/// message. A usage error of the bake is a fault of the scene here (exit 1).
int runSceneCheck(const std::string& file, bool load, const GlobalOptions& g) {
    SceneDesc s = loadScene(file);
    auto missing = missingSceneFiles(s);
    if (!missing.empty()) {
        std::string all;
        for (auto& m : missing) all += (all.empty() ? "" : "; ") + m;
        throw IoError(file + ": missing files: " + all);
    }
    if (!load) {
        std::printf("%s: ok (keys and files; scene version %d, frames %d-%d at %g fps, %zu colliders)\n",
                    file.c_str(), kSceneVersion, s.frameStart, s.frameEnd, s.fps, s.colliders.size());
        return 0;
    }
    CliProgress progress(parseProgressMode(g.progress), g.quiet);
    progress.installSignalHandlers();
    BakeOptions o;
    o.threads = g.threads;
    std::unique_ptr<BakeJob> job;
    try {
        const BakePlan plan = planBake(s, o);
        if (!s.output.empty()) checkOutputPath(s, s.output, &plan);
        job = std::make_unique<BakeJob>(s, plan, &progress);
    } catch (const UsageError& e) {
        throw ValueError(e.what());
    }
    // Printed only once everything passed: a failed check writes one error line and nothing else.
    std::printf("%s: ok (scene version %d, frames %d-%d at %g fps, %zu colliders, groom %zu strands, method %s",
                file.c_str(), kSceneVersion, s.frameStart, s.frameEnd, s.fps, s.colliders.size(), job->data().groom.strandCount(),
                methodName(job->plan().method));
    if (const GroomSetup* gs = job->groom())
        std::printf(", %zu guides, %zu dense strands", gs->guides.strandCount(), gs->dense.strandCount());
    if (job->plan().method == Method::Sr) std::printf(", model %s", job->plan().model.string().c_str());
    if (job->groom() && job->plan().guides == GuideSource::Simulate)
        std::printf(", guide substeps %s",
                    s.guideSubsteps == kGuideSubstepsAuto ? "auto" : std::to_string(s.guideSubsteps).c_str());
    std::printf(", up %s", enumName(kUpAxisNames, s.upAxis));
    std::printf(")\n");
    if (const GroomSetup* gs = job->groom()) {
        // The scalp, derived or given: what the hair grows from.
        const ScalpReport r = reportScalp(*gs);
        const double cm = 100.0 * s.metresPerUnit, mm = 1000.0 * s.metresPerUnit;
        std::printf("  scalp: %zu triangles, %.4g cm^2, from %s\n", r.triangles, r.area * cm * cm,
                    gs->scalpSource.c_str());
        std::printf("  roots: %zu of %zu bound to the scalp, the farthest %.3g mm from it (strand %zu)\n",
                    r.rootsBound, r.roots, r.farthestRoot * mm, r.farthestStrand);
        if (gs->upres) {
            // The geometry images' grids (upres.grid: square, or a window when the roots are a strip).
            const GridSpec &lr = gs->upres->options().lr, &hr = gs->upres->options().hr;
            std::printf("  grids: LR %d x %d, HR %d x %d, over UV [%.3g, %.3g] x [%.3g, %.3g]%s\n", lr.width,
                        lr.height, hr.width, hr.height, lr.origin.x, lr.origin.x + lr.extent.x, lr.origin.y,
                        lr.origin.y + lr.extent.y, lr.wholeSquare() ? " (the whole chart)" : " (adapted to the roots)");
        }
    }
    return 0;
}

struct ParamRow {
    std::string& out;
    template <class T>
    void operator()(const char* name, const T& value, const char* unit, double lo, double hi) const {
        char buf[256];
        std::string def, range;
        if constexpr (std::is_same_v<T, Vec3d>) {
            std::snprintf(buf, sizeof buf, "[%g, %g, %g]", value.x, value.y, value.z);
            def = buf;
            range = "any";
        } else if constexpr (std::is_same_v<T, bool>) {
            def = value ? "true" : "false";
            range = "true, false";
        } else {
            std::snprintf(buf, sizeof buf, "%g", double(value));
            def = buf;
            std::snprintf(buf, sizeof buf, "[%g, %g]", lo, hi);
            range = buf;
        }
        out += std::string("| `") + name + "` | " + def + " | " + unit + " | " + range + " |\n";
    }
};

int runSceneParams() {
    std::string out = "| key | default | unit | range |\n|---|---|---|---|\n";
    SimParams().visitFields(ParamRow{out});
    std::printf("%s", out.c_str());
    return 0;
}

}  // namespace

void registerScene(CLI::App& app, GlobalOptions& g) {
    auto* scene = app.add_subcommand("scene", "Scene file tools");
    scene->require_subcommand(1);
    auto* check = scene->add_subcommand("check", "Validate a scene file (keys, types, values, referenced files)");
    auto file = std::make_shared<std::string>();
    auto noLoad = std::make_shared<bool>(false);
    check->add_option("FILE", *file, "scene .json")->required();
    check->add_flag("--no-load", *noLoad, "check keys and files exist, but do not set the bake up (groom, meshes, "
                                          "colliders, scalp, guides, model)");
    addCommonOptions(*check, g);
    check->callback([=, &g] { g.run = [=, &g] { return runSceneCheck(*file, !*noLoad, g); }; });
    auto* params = scene->add_subcommand("params", "Print the simulator parameters (the `sim` section) as a Markdown table");
    params->callback([&g] { g.run = [] { return runSceneParams(); }; });
}

}  // namespace hairsr::cli
