// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/bake_job.h"

#include <algorithm>
#include <optional>

#include "core/base/error.h"
#include "core/pipeline/dense_frames.h"
#include "core/pipeline/simulate.h"
#include "io/alembic/curve_cache.h"
#include "plugin/cli/guide_source.h"
#include "plugin/cli/preview_output.h"
#include "plugin/cli/run_context.h"
#include "plugin/cli/sr_bridge.h"
#include "io/scene/scene_file.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

BakeResult runBake(const BakeJob& job, const GlobalOptions& g, CliProgress& progress) {
    Stopwatch total;
    BakeResult r;
    // Set-up: the method decides which stages exist at all.
    SceneDesc peek = loadScene(job.scene);
    const std::string methodName = job.method.empty() ? peek.upres.method : job.method;
    const bool fullSim = methodName == "sim";
    std::optional<DenseMethod> method;
    if (!fullSim) method = DenseMethod::parse(methodName);
    r.method = methodName;
    // Check the output before any heavy set-up, so a typo fails at once.
    {
        const fs::path out = job.output.empty() ? peek.output : job.output;
        if (out.empty()) throw ValueError(job.scene + ": no output: give -o or set \"output\" in the scene");
        if (out.extension() != ".abc") throw ValueError(out.string() + ": the output must be an Alembic cache (.abc)");
        if (!out.parent_path().empty() && !fs::is_directory(out.parent_path()))
            throw IoError(out.string() + ": the output folder does not exist");
    }

    auto ctx = openScene(job.scene, g, progress, true, !fullSim, !fullSim);
    const SceneDesc& desc = ctx->scene();
    auto [first, last] = job.frames.empty() ? std::make_pair(desc.frameStart, desc.frameEnd) : parseFrameRange(job.frames);
    if (first < desc.frameStart || last > desc.frameEnd)
        throw ValueError(job.scene + ": --frames " + std::to_string(first) + "-" + std::to_string(last) +
                         " lies outside the scene's frames " + std::to_string(desc.frameStart) + "-" +
                         std::to_string(desc.frameEnd));
    r.output = job.output.empty() ? desc.output : job.output;

    const bool colliders = !ctx->colliders.empty();
    (colliders ? r.stagesRun : r.stagesSkipped).push_back("collisions");
    (desc.sim.hairHair ? r.stagesRun : r.stagesSkipped).push_back("hair-hair");
    (desc.sim.wind != Vec3d() || desc.sim.turbulence > 0 ? r.stagesRun : r.stagesSkipped).push_back("wind");

    SuperResolve sr;
    if (method && method->isSr)
        sr = makeSuperResolve(job.model.empty() ? desc.upres.model : job.model, *ctx->groom->upres);

    const StrandSet& dense = fullSim ? ctx->data.groom : ctx->groom->dense;
    r.strands = dense.strandCount();
    r.points = dense.pointCount();
    r.guides = fullSim ? 0 : ctx->groom->guides.strandCount();
    r.frames = last - first + 1;
    if (job.dryRun) {
        progress.info("dry run: " + std::to_string(r.frames) + " frames of " + std::to_string(r.strands) +
                      " strands by " + methodName + " would be written to " + r.output.string());
        r.totalMs = total.ms();
        return r;
    }

    CurveCacheOptions opt;
    opt.fps = desc.fps;
    opt.firstFrame = first;
    opt.description = "hairsr-bake (" + methodName + ") of " + fs::path(job.scene).filename().string();
    CurveCacheWriter writer(r.output, curveCounts(dense), dense.widths, opt);
    DenseFrameStats dstats;
    double guideMs = 0;
    int done = 0;

    if (fullSim) {
        r.stagesRun.push_back("full simulation");
        SimRunStats st = runSimulation(
            desc, dense, &ctx->colliders, first, last,
            [&](int, const std::vector<Vec3f>& p, const std::vector<Vec3f>& v) {
                Stopwatch sw;
                writer.writeFrame(p.data(), v.data());
                r.writeMs += sw.ms();
                progress.report("bake", ++done, r.frames);
            },
            nullptr);
        guideMs = st.simMs;
    } else {
        DenseFrames frames(desc, *ctx->groom, &ctx->colliders, *method, sr);
        (frames.lengthsStage() ? r.stagesRun : r.stagesSkipped).push_back("length projection");
        if (method->isSr) r.stagesRun.push_back("super-resolution");
        auto emit = [&](int f, const std::vector<Vec3f>& guides) {
            checkCancelled(&progress);
            std::vector<Vec3f> p = frames.make(f, guides, &dstats, &progress);
            if (!dstats.post.converged) ++r.postNotConverged;
            Stopwatch sw;
            writer.writeFrame(p.data(), nullptr);
            r.writeMs += sw.ms();
            progress.report("bake", ++done, r.frames);
        };
        if (!desc.guideCache.empty()) {
            r.stagesRun.push_back("guides from cache");
            r.stagesSkipped.push_back("guide simulation");
            GuideCache cache(desc.guideCache, *ctx->groom);
            std::vector<Vec3f> gp;
            for (int f = first; f <= last; ++f) {
                Stopwatch sw;
                cache.read(f, gp);
                guideMs += sw.ms();
                emit(f, gp);
            }
        } else {
            r.stagesRun.push_back("guide simulation");
            // The solver reports its own time; the sink's time is the dense stages.
            SimRunStats st = runSimulation(
                desc, ctx->groom->guides, &ctx->colliders, first, last,
                [&](int f, const std::vector<Vec3f>& p, const std::vector<Vec3f>&) { emit(f, p); }, nullptr);
            guideMs = st.simMs;
        }
    }
    Stopwatch sw;
    writer.finish();
    r.writeMs += sw.ms();
    if (r.postNotConverged)
        progress.warn(std::to_string(r.postNotConverged) +
                      " frame(s) where lengths and collisions could not both be met exactly; samples were left outside the colliders");
    progress.stageDone("simulate", guideMs / 1000);
    progress.stageDone("upres", dstats.upresMs / 1000);
    progress.stageDone("sr", dstats.srMs / 1000);
    progress.stageDone("post-process", dstats.postMs / 1000);
    progress.stageDone("write", r.writeMs / 1000);

    if (!job.preview.empty()) {
        Stopwatch ps;
        writePreview(r.output, job.preview, ctx->data, first, last);
        ctx->stats.add("preview", ps.ms(), "ms");
        progress.stageDone("preview", ps.ms() / 1000);
        r.stagesRun.push_back("preview");
    }

    StatsTable& t = ctx->stats;
    t.add(fullSim ? "full simulation" : "guide simulation", guideMs, "ms");
    if (!fullSim) {
        t.add("upres", dstats.upresMs, "ms");
        t.add("sr", dstats.srMs, "ms");
        t.add("post-process", dstats.postMs, "ms");
    }
    t.add("write", r.writeMs, "ms");
    r.totalMs = total.ms();
    t.add("total", r.totalMs, "ms");
    t.add("per frame (all stages)", r.totalMs / std::max(1, r.frames), "ms");
    t.add("frames", r.frames, "");
    t.add("dense strands", double(r.strands), "");
    t.add("points", double(r.points), "");
    t.add("guides", double(r.guides), "");
    r.peakRssMb = peakRssMb();
    t.add("peak RSS", r.peakRssMb, "MiB");
    r.stats = t;
    return r;
}

}  // namespace hairsr::cli
