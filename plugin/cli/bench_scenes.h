// SPDX-License-Identifier: GPL-3.0-or-later
// Held-out benchmark scenes of `hairsr bench`: a sphere head with a scalp cap, a neck capsule,
// a dense groom of equal-segment strands grown over the cap, and a keyed head motion. The
// scenes are built in code from their own seed family (never one of the training families)
// and written to disk as an ordinary scene (scene.json + scalp OBJ + cyHair groom), so that
// every method is run by `hairsr-bake` exactly as a user would run it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/scene/scene.h"
#include "core/strand/strand_set.h"

namespace hairsr::cli {

/// One benchmark scene at one dense strand count.
struct BenchSceneSpec {
    std::string name = "bench0";   ///< used in file names and in the results
    uint32_t strands = 4000;       ///< dense strands
    uint32_t samples = 32;         ///< points per strand (>= 4)
    uint32_t guides = 256;         ///< guides chosen from the dense groom (farthest in UV)
    int frames = 24;               ///< frames 1..frames
    double fps = 24;
    std::string motion = "shake";  ///< "shake" (about +y), "nod" (about +x) or "tilt" (about +z)
    double amplitude = 0.8;        ///< peak head rotation, radians
    double frequency = 1.1;        ///< motion frequency, Hz
    double length = 0.22;          ///< mean strand length, m
    double bend = 0.55;            ///< how far strands bend from the scalp normal toward -y, [0, 1)
    uint64_t seed = 3;             ///< per-strand length jitter and root jitter
    int lrSize = 16, hrSize = 32;  ///< geometry-image grids of the scene's upres settings
    /// Throws ValueError naming the field and its unit.
    void validate() const;
};

constexpr double kBenchHeadRadius = 0.1;  ///< m
constexpr double kBenchHeadCentreY = 1.6; ///< m
constexpr double kBenchPivotY = 1.48;     ///< m, the neck: the head rotates about it

struct BenchScene {
    BenchSceneSpec spec;
    SceneDesc desc;                 ///< paths absolute, inside the scene folder
    StrandSet groom;                ///< rest pose, metres, [strands x samples]
    std::filesystem::path file;     ///< the written scene.json
};

/// Builds the scene in memory (no files). Deterministic from the spec.
BenchScene buildBenchScene(const BenchSceneSpec& spec);

/// Builds the built-in scene and writes `dir`/scene.json, `dir`/scalp.obj, `dir`/groom.hair (creating
/// `dir`). Throws IoError when the folder cannot be written.
BenchScene writeBenchScene(const BenchSceneSpec& spec, const std::filesystem::path& dir);

/// The `index`-th held-out scene of the procedural family's benchmark split (core/learn/
/// procedural.h, DataSplit::Bench, in-range motions: grooms and motions never trained on) at
/// `strands` dense strands, written to `dir` like writeBenchScene() (plus head.obj, the head
/// collider mesh). `spec` gives strands, samples, guides, frames and grids; its motion and
/// groom fields are not used. The scene's name becomes the split's ("bench-in-0").
BenchScene writeProceduralBenchScene(const BenchSceneSpec& spec, int index, const std::filesystem::path& dir);

/// Writes a copy of `scene`'s description with other solver settings to `file` (beside the
/// scene, so its relative paths stay valid); returns `file`.
std::filesystem::path writeSceneVariant(const BenchScene& scene, int substeps, int iterations,
                                        const std::filesystem::path& file);

}  // namespace hairsr::cli
