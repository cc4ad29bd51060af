// SPDX-License-Identifier: GPL-3.0-or-later
// Held-out benchmark scenes of `hairsr bench`: the benchmark split of the procedural scene
// family that also makes the SR network's training data (core/learn/procedural.h,
// DataSplit::Bench: grooms and motions never trained on), written to disk as ordinary scenes
// (scene.json + scalp OBJ + head OBJ + cyHair groom), so that every method is run by
// `hairsr-bake` exactly as a user would run it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/scene/scene.h"
#include "core/strand/strand_set.h"

namespace hairsr {

/// One benchmark scene at one dense strand count.
struct BenchSceneSpec {
    uint32_t strands = 4000;       ///< dense strands
    uint32_t samples = 32;         ///< points per strand (>= 4)
    uint32_t guides = 256;         ///< guides chosen from the dense groom (farthest in UV)
    int frames = 24;               ///< frames 1..frames
    int lrSize = 16, hrSize = 32;  ///< geometry-image grids of the scene's upres settings
    /// Throws ValueError naming the field and its unit.
    void validate() const;
};

struct BenchScene {
    BenchSceneSpec spec;
    std::string name;               ///< the split's scene name ("bench-in-0")
    SceneDesc desc;                 ///< paths absolute, inside the scene folder
    StrandSet groom;                ///< rest pose, metres, [strands x samples]
    std::filesystem::path file;     ///< the written scene.json
};

/// The `index`-th held-out scene of the procedural family's benchmark split (in-range motions)
/// at `spec.strands` dense strands, written to `dir` (created). Throws IoError when the folder
/// cannot be written, ValueError for a bad spec.
BenchScene writeBenchScene(const BenchSceneSpec& spec, int index, const std::filesystem::path& dir);

/// Writes a copy of `scene`'s description with other solver settings to `file` (beside the
/// scene, so its relative paths stay valid); returns `file`.
std::filesystem::path writeSceneVariant(const BenchScene& scene, int substeps, int iterations,
                                        const std::filesystem::path& file);
/// Writes a copy of `scene`'s description whose guides are simulated at `guideSubsteps`
/// (`guides.substeps`; kGuideSubstepsAuto for auto) to `file`; returns `file`.
std::filesystem::path writeGuideVariant(const BenchScene& scene, int guideSubsteps, const std::filesystem::path& file);

}  // namespace hairsr
