// SPDX-License-Identifier: GPL-3.0-or-later
// Preparing a scene's groom for up-resolution (docs/architecture.md): the scalp patch and its
// UV parameterisation, every root bound to it, the guides chosen from the dense groom (or the
// dense hair grown from a guides-only groom), and the Upres object that turns simulated guides
// into dense strands. Built once per run; shared by sim --guides, upres, bake, bench, dataset.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/base/progress.h"
#include "core/base/tri_mesh.h"
#include "core/scalp/scalp.h"
#include "core/scene/scene.h"
#include "core/strand/strand_set.h"
#include "core/upres/upres.h"

namespace hairsr {

struct GroomSetup {
    Scalp scalp;                       ///< parameterised scalp patch (rest pose)
    TriMesh scalpPatch;                ///< the patch that was parameterised
    StrandSet dense;                   ///< rest pose, uniform samples, bound, UVs, guide marks
    StrandSet guides;                  ///< rest pose, uniform samples, bound, UVs
    std::vector<uint32_t> guideIndices;///< dense strand of each guide (-1 free when grown)
    bool grown = false;                ///< dense strands were grown from a guides-only groom
    std::unique_ptr<Upres> upres;      ///< built when requested
    std::string scalpSource;           ///< where the scalp came from, for messages
};

/// How the groom sits on its scalp: printed by `scene check` and `--stats`, so a scalp that was
/// derived from a body mesh is seen, not only used.
struct ScalpReport {
    size_t triangles = 0;
    double area = 0;               ///< scene units^2
    size_t roots = 0;              ///< strands of the groom file (guides when dense hair was grown)
    size_t rootsBound = 0;         ///< of those, bound to a scalp triangle
    double farthestRoot = 0;       ///< scene units: largest distance of a groom root from its scalp point
    size_t farthestStrand = 0;     ///< the strand with that root
};

/// The report of a prepared groom.
ScalpReport reportScalp(const GroomSetup& setup);

/// The head mesh the scalp is searched on when the scene names no scalp: the first mesh
/// collider attached to the head (or static). Returns -1 when there is none.
int headMeshCollider(const SceneDesc& scene);

/// Builds the scalp, binds roots, chooses guides / grows dense strands. `groom` is the scene's
/// rest groom (resampled to `scene.samples`, or to 16 samples when its strands differ in point
/// count). `scalpMesh` is the scene's scalp (may be empty: then `headMesh`, a mesh collider, is
/// searched for the faces near the roots). When `buildUpres` is set, the Upres object is made
/// with the scene's grid sizes. Throws ParameterizationError / ValueError naming the scene.
GroomSetup prepareGroom(const SceneDesc& scene, const StrandSet& groom, const TriMesh& scalpMesh,
                        const TriMesh* headMesh, bool buildUpres, Progress* progress = nullptr);

}  // namespace hairsr
