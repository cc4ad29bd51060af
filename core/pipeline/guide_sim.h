// SPDX-License-Identifier: GPL-3.0-or-later
// The guide simulation at the scene's guide substeps (`guides.substeps`, SceneDesc::guideSubsteps):
// a fixed count, or "auto", the cheapest count whose result moves by less than 1% of strand
// length (mean over samples and frames) when the substeps double, the rule `hairsr bench` uses
// for its ground truth (docs/benchmarks.md). The guides are a tenth of the strands or fewer, so a
// converged guide simulation is cheap next to the dense frames; its time step, not the synthesis,
// dominated every guide method's error at the old fixed 4 substeps (docs/model.md).
//
// Every front end that simulates guides goes through runGuideSimulation (the bake's simulated
// guide source in job/guide_frames.cpp, `hairsr sim --guides`, the SR data set), so a scene's
// guides move the same everywhere.
#pragma once

#include <utility>
#include <vector>

#include "core/pipeline/simulate.h"

namespace hairsr {

/// Substep counts `auto` tries, increasing; each is compared with its double.
inline constexpr int kGuideSubstepCandidates[] = {2, 4, 8, 16, 32};
/// Mean move (fraction of strand length) below which a count counts as converged.
constexpr double kGuideConvergence = 0.01;
/// `auto` searches on the scene's first frames, at most this many (the choice must not depend on
/// a farm chunk's range; 10 s at 24 fps).
constexpr int kGuideSearchFrames = 240;
/// `auto` simulates every k-th guide, at most this many (all of them with hair-hair interaction,
/// which couples them): the guides' own motion decides, not their count.
constexpr size_t kSearchGuides = 64;

/// What the guide simulation runs at, and how that was chosen.
struct GuideSubstepChoice {
    int substeps = 0;              ///< the count the guides are simulated at
    bool automatic = false;        ///< chosen by the `auto` search
    bool converged = true;         ///< auto: some candidate met the rule (else the largest's double)
    int searchFrames = 0;          ///< auto: frames the search simulated, from the scene's first
    size_t searchGuides = 0;       ///< auto: guides the search simulated (a strided subset)
    std::vector<std::pair<int, double>> sweep;  ///< auto: (S, mean move S -> 2S / strand length)
    double searchMs = 0;           ///< auto: time of the search (not counting the final simulation)
};

/// The mean distance between two frames of the same strands [points], each sample divided by
/// its strand's rest length `restLengths` [strands]; `offsets` [strands + 1].
double meanRelativeMove(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b, const std::vector<uint32_t>& offsets,
                        const std::vector<double>& restLengths);

/// The guides' substep count for `scene`: its guideSubsteps when fixed; for kGuideSubstepsAuto
/// the search: simulates every k-th of `guides` (rest pose; at most kSearchGuides, all with
/// hair-hair) over the scene's first min(frames, kGuideSearchFrames) frames at each candidate S
/// and 2S and takes the first S whose mean move is below kGuideConvergence (the largest
/// candidate's double, with a warning, when none is).
/// Deterministic (the solver is). `colliders` may be null. Cancelled through `progress`, which
/// also gets one info line per comparison and a "guide substeps" progress stage.
GuideSubstepChoice chooseGuideSubsteps(const SceneDesc& scene, const StrandSet& guides, ColliderSet* colliders,
                                       Progress* progress = nullptr);

/// `scene` with the guides' substep count as its solver's (what the guide solver runs).
SceneDesc guideSimulationScene(const SceneDesc& scene, int substeps);

/// runSimulation of `guides` at the scene's guide substeps (chosen first when auto; `choice`
/// receives how). Frames [writeFirst, writeLast] go to `sink` exactly as runSimulation gives
/// them, so a chunk's frames equal the same frames of the whole run.
SimRunStats runGuideSimulation(const SceneDesc& scene, const StrandSet& guides, ColliderSet* colliders,
                               int writeFirst, int writeLast, const SimFrameFn& sink, Progress* progress = nullptr,
                               GuideSubstepChoice* choice = nullptr);

}  // namespace hairsr
