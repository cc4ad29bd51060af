// SPDX-License-Identifier: GPL-3.0-or-later
// What a groom made elsewhere may carry that the bake would handle without a word: strands too
// short to see, roots and samples inside the colliders at rest, duplicate points. Each finding
// is one warning line with its count and the first few strand indices, for the set-up of every
// run (job/bake_job.cpp) and so for `hairsr scene check`.
#pragma once

#include <string>
#include <vector>

#include "core/collide/collider_set.h"
#include "core/scene/scene.h"
#include "core/strand/strand_set.h"

namespace hairsr {

/// Strands shorter than this (metres) are reported as tiny.
constexpr double kTinyStrandMetres = 0.001;

/// Roots and samples count as inside a collider when deeper than this (metres): roots sit on
/// the skin, and a level set's distance near its surface is good to a fraction of a voxel.
constexpr double kInsideToleranceMetres = 0.001;

/// One kind of finding: how many strands it concerns and the first few of them.
struct GroomFinding {
    std::string what;              ///< a sentence without strand ids, e.g. "strand(s) shorter than 1 mm"
    size_t strands = 0;            ///< strands concerned
    std::vector<size_t> first;     ///< up to kFirstStrands strand indices, ascending
    std::string detail;            ///< an extreme value with its unit ("the shortest 0.0075 mm")
    static constexpr size_t kFirstStrands = 5;
};

/// Checks the rest groom (scene units) against the scene's units and `colliders` at their rest
/// pose (transforms as built: identity). Strands of fewer than 2 points are not checked here
/// (the groom's set-up refuses them). Deterministic; parallel over strands.
std::vector<GroomFinding> checkGroom(const StrandSet& groom, const SceneDesc& scene, const ColliderSet& colliders);

/// "FILE: 9 strand(s) shorter than 1 mm (strands 3, 17, 40, 41, 77, ...; the shortest 0.0075 mm)".
std::string describeFinding(const GroomFinding& f, const std::string& file);

}  // namespace hairsr
