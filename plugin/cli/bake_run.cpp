// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/bake_run.h"

#include <algorithm>
#include <cstdio>

#include "core/base/error.h"
#include "core/base/stopwatch.h"
#include "core/pipeline/groom_setup.h"
#include "io/scene/scene_data.h"
#include "io/scene/scene_file.h"
#include "job/cache_sink.h"
#include "plugin/cli/preview_output.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

BakeOutcome runBakeRequest(const BakeRequest& rq, CliProgress& progress) {
    Stopwatch total;
    BakeOutcome r;
    // The scene is read once; every option is checked against it before any set-up.
    const SceneDesc desc = loadScene(rq.scene);
    const BakePlan plan = planBake(desc, rq.options);
    r.output = rq.output.empty() ? desc.output : rq.output;
    checkOutputPath(desc, r.output, &plan);
    r.method = plan.method;
    r.frames = plan.frames;

    BakeJob job(desc, plan, &progress);
    const BakeSetupStats& su = job.setupStats();
    progress.stageDone("load", su.loadMs / 1000);
    progress.stageDone("colliders", su.collidersMs / 1000);
    if (usesGuides(plan.method)) progress.stageDone("scalp", su.groomMs / 1000);
    if (plan.method == Method::Sr && !plan.guidesOnly) progress.stageDone("model", su.modelMs / 1000);
    r.strands = job.strands();
    r.points = job.points();
    r.guides = job.guides();
    r.stagesRun = job.stagesRun();
    r.stagesSkipped = job.stagesSkipped();
    StatsTable& t = r.table;
    t.add("load", su.loadMs, "ms");
    t.add("colliders", su.collidersMs, "ms");
    if (su.setupCache) {
        t.add("  level sets from the set-up cache", su.levelSetsLoaded, "");
        t.add("  level sets built", su.levelSetsBuilt, "");
        t.add("  set-up cache read", su.setupCacheReadMs, "ms");
        if (su.setupCacheWritten) t.add("  set-up cache written", su.setupCacheWriteMs, "ms");
    }
    if (usesGuides(plan.method)) t.add("scalp+guides", su.groomMs, "ms");
    if (plan.method == Method::Sr && !plan.guidesOnly) t.add("model", su.modelMs, "ms");
    if (const GroomSetup* gs = job.groom()) {
        const ScalpReport sr = reportScalp(*gs);
        const double cm = 100.0 * desc.metresPerUnit;
        t.add("scalp triangles", double(sr.triangles), "");
        t.add("scalp area", sr.area * cm * cm, "cm^2");
        t.add("roots bound to the scalp", double(sr.rootsBound), "");
        t.add("farthest root from the scalp", sr.farthestRoot * 1000.0 * desc.metresPerUnit, "mm");
    }
    const std::string what = plan.guidesOnly ? "guides" : std::string("strands by ") + methodName(plan.method);
    if (rq.dryRun) {
        progress.info("dry run: " + std::to_string(plan.frames.count()) + " frames of " + std::to_string(r.strands) + " " +
                      what + " would be written to " + r.output.string());
        r.totalMs = total.ms();
        return r;
    }

    CurveCacheOptions opt;
    opt.description = rq.tool + (rq.methodInDescription ? std::string(" (") + methodName(plan.method) + ")" : std::string()) +
                      " of " + fs::path(rq.scene).filename().string();
    opt.curvesName = rq.curvesName;
    opt.format = rq.format;
    opt.bypassPageCache = !rq.cachedWrites;
    CacheSink sink(r.output, opt);
    r.stats = job.run(sink, &progress);
    const BakeStats& s = r.stats;
    const bool sim = plan.method == Method::Sim || plan.guidesOnly;
    progress.stageDone("simulate", s.guideMs / 1000);
    if (!sim) {
        progress.stageDone("upres", s.upresMs / 1000);
        progress.stageDone("sr", s.srMs / 1000);
        progress.stageDone("post-process", s.postMs / 1000);
    }
    progress.stageDone("write", s.writeMs / 1000);

    if (!rq.preview.empty()) {
        Stopwatch ps;
        writePreview(r.output, rq.preview, job.data(), plan.frames.first, plan.frames.last);
        t.add("preview", ps.ms(), "ms");
        progress.stageDone("preview", ps.ms() / 1000);
        r.stagesRun.push_back("preview");
    }

    t.add(plan.method == Method::Sim ? "full simulation" : plan.guidesOnly ? "guide simulation"
          : plan.guides == GuideSource::Cache ? "read guides" : "guide simulation",
          s.guideMs, "ms");
    if (s.guideSubsteps.substeps > 0) {
        const GuideSubstepChoice& g = s.guideSubsteps;
        t.add(g.automatic ? "guide substeps (auto)" : "guide substeps", g.substeps, "");
        for (const auto& [n, move] : g.sweep)
            t.add("  guide move " + std::to_string(n) + "->" + std::to_string(2 * n) + " substeps", 100 * move, "% of length");
        if (g.automatic) {
            t.add("  guide substep search", g.searchMs, "ms");
            t.add("  guides in the search", double(g.searchGuides), "");
        }
        progress.info("guides simulated at " + std::to_string(g.substeps) + " substeps" +
                      (g.automatic ? std::string(g.converged ? " (auto: the cheapest count that moves < 1% when doubled)"
                                                             : " (auto: not converged within the candidates)")
                                   : std::string(" (guides.substeps)")));
    }
    if (!sim) {
        t.add("upres", s.upresMs, "ms");
        t.add("sr", s.srMs, "ms");
        t.add("post-process", s.postMs, "ms");
    }
    t.add("write", s.writeMs, "ms");
    t.add("write wait", s.writeWaitMs, "ms");
    if (!sim) {
        t.add("post-process passes", s.postRounds, "");
        t.add("samples pushed out", double(s.samplesPushed), "");
        t.add("frames not converged", s.postNotConverged, "");
        t.add("worst length error", 100 * s.maxLengthError, "%");
        if (s.minSignedDistance < 1e299) t.add("min signed distance", s.minSignedDistance, "units");
        t.add("samples left inside margin", double(s.samplesInside), "");
        if (s.extraFrames) t.add("frames made for velocities", s.extraFrames, "");
    }
    r.totalMs = total.ms();
    t.add("total", r.totalMs, "ms");
    t.add("per frame (all stages)", r.totalMs / std::max(1, s.frames), "ms");
    t.add("frames", s.frames, "");
    t.add(plan.guidesOnly ? "guides" : "dense strands", double(r.strands), "");
    t.add("points", double(r.points), "");
    if (!plan.guidesOnly) t.add("guides", double(r.guides), "");
    t.add("threads", plan.threads, "");
    t.add("peak RSS", peakRssMb(), "MiB");
    return r;
}

SetupCacheReport runSetupOnly(const BakeRequest& rq, CliProgress& progress) {
    if (rq.options.setupCache.empty()) throw UsageError("--setup-only needs --setup-cache FILE");
    const SceneDesc desc = loadScene(rq.scene);
    const BakePlan plan = planBake(desc, rq.options);
    Stopwatch sw;
    const SceneData data = loadSceneData(desc, &progress);
    progress.stageDone("load", sw.ms() / 1000);
    sw.restart();
    SetupCacheReport rep;
    buildCollidersWithSetupCache(data, plan.setupCache, [&data](size_t i, int f) { return readColliderFrame(data.desc, i, f); },
                                 &progress, &rep);
    progress.stageDone("colliders", sw.ms() / 1000);
    return rep;
}

void printBakeStats(const BakeOutcome& r, const char* title) {
    r.table.print(title);
    std::string ran, skipped;
    for (auto& s : r.stagesRun) ran += (ran.empty() ? "" : ", ") + s;
    for (auto& s : r.stagesSkipped) skipped += (skipped.empty() ? "" : ", ") + s;
    std::fprintf(stderr, "  stages run: %s\n  stages skipped: %s\n", ran.c_str(), skipped.empty() ? "none" : skipped.c_str());
    // Every frame the post-process could not settle: what was left inside, what length gave way.
    for (const PostProcessShortfall& f : r.stats.shortfalls)
        std::fprintf(stderr, "  frame %d not converged: %zu sample(s) inside the margin, min signed distance %.4g units, "
                     "worst length error %.3g%%\n",
                     f.frame, f.samplesInside, f.minSignedDistance < 1e299 ? f.minSignedDistance : 0.0,
                     100.0 * f.maxLengthError);
}

}  // namespace hairsr::cli
