// SPDX-License-Identifier: GPL-3.0-or-later
// Running the simulator over a scene's frame range and streaming the frames out.
#pragma once

#include <functional>

#include "core/base/progress.h"
#include "core/collide/collider_set.h"
#include "core/scene/scene.h"
#include "core/sim/solver.h"
#include "core/strand/strand_set.h"

namespace hairsr {

/// Receives each written frame: the frame number, [points] positions and velocities in scene
/// units (and units/s).
using SimFrameFn = std::function<void(int frame, const std::vector<Vec3f>& positions,
                                     const std::vector<Vec3f>& velocities)>;

struct SimRunStats {
    double collidersMs = 0;   ///< level-set building
    double simMs = 0;         ///< solver
    double sinkMs = 0;        ///< the sink (writing)
    int framesSimulated = 0;
    int framesWritten = 0;
    SolverStats solver;
};

/// Simulates `rest` (the groom at its rest pose, scene units) under the scene's head motion and
/// colliders from scene.frameStart, calling `sink` for every frame in [writeFirst, writeLast]
/// (clamped to the scene's range). The first frame is the groom placed by the head transform
/// at frameStart. `colliders` may be null (no collisions) and is posed per frame.
SimRunStats runSimulation(const SceneDesc& scene, const StrandSet& rest, ColliderSet* colliders,
                          int writeFirst, int writeLast, const SimFrameFn& sink,
                          Progress* progress = nullptr);

}  // namespace hairsr
