// SPDX-License-Identifier: GPL-3.0-or-later
// Paired simulations and SR training samples (docs/model.md): for each scene the guides
// (chosen from the dense groom by prepareGroom) and the full dense groom are simulated under the
// same motion and colliders; every frame gives one SrSample (srSample of the guides, target from
// the dense strands, sr_features.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/collide/collider_set.h"
#include "core/learn/procedural.h"
#include "core/learn/sr_target.h"
#include "core/sr/sr_stage.h"
#include "core/pipeline/groom_setup.h"
#include "core/learn/sr_dataset.h"
#include "core/learn/strand_data.h"

namespace hairsr {

class Progress;

/// Simulated frames of one scene, both resolutions.
struct PairedFrames {
    int firstFrame = 1;
    std::vector<std::vector<Vec3f>> guides;  ///< [frames][guides x samples] world
    std::vector<std::vector<Vec3f>> dense;   ///< [frames][dense x samples] world
    std::vector<RigidTransform> heads;       ///< [frames] head transform
    double guideSimMs = 0, denseSimMs = 0;
    int guideSubsteps = 0;  ///< the count the guides ran at (guides.substeps, auto resolved)
    size_t frames() const { return guides.size(); }
};

/// Runs the guide and the dense simulation of `scene` (frames frameStart..frameEnd).
/// `colliders` may be null. Reports "sim" through `progress` only for cancel/warnings.
/// The guides run at the scene's guides.substeps (core/pipeline/guide_sim.h; auto by default),
/// as a bake runs them. `denseSubsteps` > 0 runs the dense simulation (the reference) at that
/// many substeps instead of the scene's sim.substeps.
PairedFrames simulatePaired(const SceneDesc& scene, const GroomSetup& groom, ColliderSet* colliders,
                            Progress* progress = nullptr, int denseSubsteps = 0);

/// A procedural scene made ready to simulate and upres.
struct PreparedScene {
    ProceduralScene scene;
    GroomSetup groom;       ///< with its Upres object
    ColliderSet colliders;
};
PreparedScene prepareProceduralScene(const ProceduralSceneSpec& spec, Progress* progress = nullptr);

/// Appends one sample per frame of `frames` to `out` (the first, rest frame included), with the
/// static channels of feature set `staticChannels` (srStaticFeatures) and the target of
/// SrTargetBuilder at `smoothness`.
void appendSamples(const Upres& up, const PairedFrames& frames, SrDataset& out,
                   int staticChannels = kSrStaticChannels, double smoothness = kSrTargetSmoothness);

struct DatasetOptions {
    DataSplit split = DataSplit::Train;
    MotionRange range = MotionRange::InRange;  ///< bench only
    int scenes = 24;
    uint64_t seed = 1;
    ProceduralOptions sizes;
    double smoothness = kSrTargetSmoothness;  ///< of the target (SrTargetBuilder), > 0
    int denseSubsteps = 0;  ///< substeps of the dense reference simulation (0 = the scene's)
    void validate() const;
};

struct DatasetReport {
    int scenes = 0;
    size_t samples = 0;
    size_t denseStrands = 0, guides = 0;  ///< of the last scene
    double setupSeconds = 0, simSeconds = 0, featureSeconds = 0, seconds = 0;
};

/// Generates a data set of `options.scenes` procedural scenes. Reports
/// progress->report("dataset", scenes done, scenes) and honours cancel.
SrDataset generateDataset(const DatasetOptions& options, Progress* progress = nullptr, DatasetReport* report = nullptr);

/// The per-strand decoder's data of one simulated scene (core/learn/strand_data.h): the rest
/// pose of `groom`'s Upres object and every frame's head-space offsets. `spec` is stored as is.
StrandScene strandScene(const SceneDesc& scene, const GroomSetup& groom, const PairedFrames& frames,
                        const std::string& spec);

/// What writing one shard did (writeStrandShard).
struct ShardReport {
    int index = 0;
    bool skipped = false;               ///< the shard existed and read back
    size_t denseStrands = 0, guides = 0;
    int substeps = 0, denseSubsteps = 0;  ///< the guides' (auto resolved) and the dense reference's
    double setupSeconds = 0, guideSimSeconds = 0, denseSimSeconds = 0, seconds = 0;
    std::string name;                   ///< the procedural scene's name
};

/// Simulates procedural scene `index` of `options` and writes it as `folder`/shard-NNNNN.h5
/// (strandShardName), and with `images` also the image network's samples of the same frames
/// as shard-NNNNN.img.h5 (SrDataset). A shard that exists and reads back is kept (resume).
ShardReport writeStrandShard(const DatasetOptions& options, int index, const std::filesystem::path& folder,
                             bool images, Progress* progress = nullptr);

/// A user's scene under procedural motions of `split` / `range`: `count` copies of `scene`
/// with the head motion replaced (pivot: the scene's own head-motion pivot), `frames` each.
/// For the train and val splits `range` widens the motions up to that range (sampleMotionUpTo);
/// for the bench split it picks the range (sampleMotion).
std::vector<SceneDesc> sceneWithMotions(const SceneDesc& scene, DataSplit split, MotionRange range, int count,
                                        int frames, uint64_t seed);

}  // namespace hairsr
