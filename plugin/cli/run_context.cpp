// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/run_context.h"

#include <tbb/info.h>

#include "core/pipeline/colliders.h"
#include "io/scene/scene_file.h"

namespace hairsr::cli {

std::unique_ptr<RunContext> openScene(const std::string& sceneFile, const GlobalOptions& g, CliProgress& progress,
                                      bool withColliders, bool withGroom, bool withUpres) {
    auto ctx = std::make_unique<RunContext>();
    Stopwatch sw;
    SceneDesc desc = loadScene(sceneFile);
    if (g.threads > 0) desc.sim.threads = g.threads;
    ctx->threadLimit = std::make_unique<tbb::global_control>(
        tbb::global_control::max_allowed_parallelism,
        desc.sim.threads > 0 ? size_t(desc.sim.threads) : size_t(tbb::info::default_concurrency()));
    ctx->data = loadSceneData(desc, &progress);
    ctx->stats.add("load", sw.ms(), "ms");
    progress.stageDone("load", sw.ms() / 1000);
    if (withColliders) {
        sw.restart();
        const SceneDesc* d = &ctx->data.desc;
        ctx->colliders = buildColliders(ctx->data.desc, ctx->data.colliderMeshes, &progress,
                                        hairSegmentScale(ctx->data.groom),
                                        [d](size_t i, int f) { return readColliderFrame(*d, i, f); });
        ctx->stats.add("colliders", sw.ms(), "ms");
        progress.stageDone("colliders", sw.ms() / 1000);
    }
    if (withGroom) {
        sw.restart();
        const int head = headMeshCollider(ctx->data.desc);
        ctx->groom = std::make_unique<GroomSetup>(prepareGroom(ctx->data.desc, ctx->data.groom, ctx->data.scalp,
                                                               head >= 0 ? &ctx->data.colliderMeshes[size_t(head)] : nullptr,
                                                               withUpres, &progress));
        ctx->stats.add("scalp+guides", sw.ms(), "ms");
        progress.stageDone("scalp", sw.ms() / 1000);
    }
    return ctx;
}

std::vector<int32_t> curveCounts(const StrandSet& s) {
    std::vector<int32_t> c(s.strandCount());
    for (size_t i = 0; i < c.size(); ++i) c[i] = int32_t(s.pointsOf(i));
    return c;
}

}  // namespace hairsr::cli
