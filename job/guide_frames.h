// SPDX-License-Identifier: GPL-3.0-or-later
// Where a bake's guide positions come from, frame by frame: the guide simulation (sequential:
// frame f needs every frame before it) or an animated guide cache (a DCC's simulation, or
// `hairsr sim --guides`, shared by every farm chunk of a shot).
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <vector>

#include "core/base/progress.h"
#include "core/collide/collider_set.h"
#include "core/pipeline/groom_setup.h"
#include "core/pipeline/guide_sim.h"
#include "core/scene/scene.h"

namespace hairsr {

class GuideFrames {
public:
    /// Receives frame `frame`'s guide positions [guides x samples], world, scene units.
    using Emit = std::function<void(int frame, const std::vector<Vec3f>& positions)>;

    virtual ~GuideFrames() = default;
    /// The earliest frame this source can give.
    virtual int firstFrame() const = 0;
    /// Calls `emit` for every frame of [first, last] in order (first >= firstFrame()). Throws
    /// Cancelled through `progress`.
    virtual void run(int first, int last, const Emit& emit, Progress* progress) = 0;
    /// Time spent making guide frames (simulating or reading), ms, not counting `emit`.
    double ms() const { return mMs; }
    /// The substeps the guides were simulated at and how they were chosen (the scene's
    /// guides.substeps; auto runs its search in run()); substeps 0 for a cache.
    const GuideSubstepChoice& substeps() const { return mSubsteps; }

protected:
    double mMs = 0;
    GuideSubstepChoice mSubsteps;
};

/// The scene's guide simulation of `guides` (rest pose) at the scene's guide substeps
/// (runGuideSimulation: `guides.substeps`, auto by default), from the scene's first frame; frames
/// before `first` are simulated but not emitted. `colliders` may be null.
std::unique_ptr<GuideFrames> simulatedGuides(const SceneDesc& scene, const StrandSet& guides, ColliderSet* colliders);

/// Guide frames read from the animated cache `path`. Checks at once that it holds the groom's
/// guides (count and points per guide) and, per frame, that every position is finite and every
/// guide's root is where the scene's head motion puts it (within 5% of the guide's length):
/// a cache of another scene, or a frame shifted by a crashed export, is a ValueError naming the
/// file, frame and guide instead of hair baked into the head.
std::unique_ptr<GuideFrames> cachedGuides(const std::filesystem::path& path, const SceneDesc& scene,
                                          const GroomSetup& groom);

}  // namespace hairsr
