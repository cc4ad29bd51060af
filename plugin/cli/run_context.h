// SPDX-License-Identifier: GPL-3.0-or-later
// What every scene-driven command sets up first: the scene, its data, its colliders, the
// thread limit and (when asked) the groom prepared for up-resolution.
#pragma once

#include <memory>
#include <optional>

#include <tbb/global_control.h>

#include "core/collide/collider_set.h"
#include "core/pipeline/groom_setup.h"
#include "io/scene/scene_data.h"
#include "plugin/cli/cli_progress.h"
#include "plugin/cli/cli_util.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

struct RunContext {
    SceneData data;
    ColliderSet colliders;
    std::unique_ptr<GroomSetup> groom;
    std::unique_ptr<tbb::global_control> threadLimit;
    StatsTable stats;

    const SceneDesc& scene() const { return data.desc; }
};

/// Loads `sceneFile`, applies --threads, builds colliders (when `withColliders`) and prepares
/// the groom (when `withGroom`, with the Upres object when `withUpres`). Stage times go into
/// ctx.stats and to `progress`.
std::unique_ptr<RunContext> openScene(const std::string& sceneFile, const GlobalOptions& g, CliProgress& progress,
                                      bool withColliders, bool withGroom, bool withUpres);

/// Topology of a strand set for a cache writer.
std::vector<int32_t> curveCounts(const StrandSet& s);

}  // namespace hairsr::cli
