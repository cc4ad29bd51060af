// SPDX-License-Identifier: GPL-3.0-or-later
// The bake: the one door into the pipeline that every front end shares (hairsr-bake, hairsr
// upres, hairsr scene check, and through hairsr-bake the Blender add-on and farm chunks). A
// BakeJob is built from a parsed scene and a BakePlan (job/bake_options.h); its constructor does
// the whole set-up (scene data, colliders, scalp and guides, the SR stage, the guide source),
// so every error of the scene shows before the first frame; run() streams the frames through a
// FrameSink on a writer thread of its own:
//
//   guide frames (simulated or from a cache) -> per frame: method (LR field -> SR -> HR field
//   -> dense strands, or a baseline) -> length + collision projection -> sink (writer thread)
//
// Method::Sim instead simulates every dense strand. Frames are stateless given their guides, so a
// frame range of a job (a farm chunk) is bit-identical in every sample to the same frames of the
// whole job, velocities of its first frame included (they need the frame before it, which the
// job makes but does not write).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/base/progress.h"
#include "core/pipeline/guide_sim.h"
#include "core/scene/scene.h"
#include "core/sim/solver.h"
#include "core/strand/strand_set.h"
#include "job/bake_options.h"

namespace hairsr {

struct SceneData;
struct GroomSetup;

/// What a sink is given before the first frame: the output's topology and timing.
struct BakeLayout {
    std::vector<int32_t> curvePoints;   ///< [curves] points of each strand
    std::vector<float> widths;          ///< [points] diameters, scene units (may be empty)
    std::vector<Vec2f> rootUVs;         ///< [curves] scalp UV of each root (empty for Method::Sim)
    std::vector<int32_t> guideIds;      ///< [curves] the guide a strand is, or -1 (empty for Method::Sim)
    double fps = 24;
    double metresPerUnit = 1;
    FrameRange frames;
    Method method = Method::Sr;
    bool guidesOnly = false;            ///< the frames are the guides themselves, not dense hair
};

/// Receives the frames of a run.
class FrameSink {
public:
    virtual ~FrameSink() = default;
    /// Called once, on the calling thread, before the first frame.
    virtual void begin(const BakeLayout& layout) {}
    /// One frame, in order, on the job's writer thread: positions [points] scene units,
    /// velocities [points] units/s.
    virtual void write(int frame, const std::vector<Vec3f>& positions, const std::vector<Vec3f>& velocities) = 0;
    /// Called on the calling thread after every frame was written, only when the run
    /// succeeded (a sink keeps its output hidden until then).
    virtual void finish() {}
};

/// Times (ms) and counters of the set-up.
struct BakeSetupStats {
    double loadMs = 0, collidersMs = 0, groomMs = 0, modelMs = 0;
    /// With a set-up cache (BakePlan::setupCache): mesh level sets read from it and built,
    /// whether the file was written, and the time reading and writing it (inside collidersMs).
    bool setupCache = false;
    int levelSetsLoaded = 0, levelSetsBuilt = 0;
    bool setupCacheWritten = false;
    double setupCacheReadMs = 0, setupCacheWriteMs = 0;
};

/// What the post-process could not meet on one frame: lengths and collisions were not both
/// met, so either samples stayed too close to (or inside) a collider or lengths gave way.
struct PostProcessShortfall {
    int frame = 0;
    size_t samplesInside = 0;          ///< non-root samples left closer than the collision margin
    double minSignedDistance = 1e300;  ///< scene units; below 0 is inside a collider
    double maxLengthError = 0;         ///< worst |L - L0| / L0 of a segment on this frame
};

/// Times (ms) and counters of one run. Stage times of the writer are measured on its thread.
struct BakeStats {
    int frames = 0;                    ///< frames written
    int extraFrames = 0;               ///< frames made only for the first frame's velocities
    double guideMs = 0;                ///< guide simulation (the auto substep search included) or
                                       ///< cache reading (full simulation for sim)
    /// The guides' substeps (guides.substeps, or what auto chose, with its sweep); substeps 0
    /// when the guides came from a cache or method sim ran.
    GuideSubstepChoice guideSubsteps;
    double upresMs = 0, srMs = 0, postMs = 0;
    double writeMs = 0;                ///< inside the sink (writer thread) and its finish()
    double writeWaitMs = 0;            ///< the frame loop blocked on the writer
    double totalMs = 0;                ///< the whole run()
    int postRounds = 0;                ///< post-process passes, summed over frames (per frame: the most any strand took)
    size_t samplesPushed = 0;          ///< samples moved out by collision projection, all frames
    int postNotConverged = 0;          ///< frames where lengths and collisions were not both met
    double maxLengthError = 0;         ///< worst |L - L0| / L0 of a segment after the post-process
    /// Smallest signed distance of a non-root sample to the colliders after the post-process,
    /// scene units (1e300 when no collisions ran): below -margin means hair inside a collider.
    double minSignedDistance = 1e300;
    size_t samplesInside = 0;          ///< samples left closer than the margin, summed over frames
    /// Every frame where the post-process did not converge, in frame order.
    std::vector<PostProcessShortfall> shortfalls;
    /// The solver's own stage times and counters (Method::Sim and guides-only runs).
    SolverStats solver;
    int framesSimulated = 0;           ///< frames stepped by the solver (Method::Sim, guides only)
};

class BakeJob {
public:
    /// Loads the scene's data and sets everything up for `plan` (planBake). Throws the typed
    /// errors of each stage, naming the file, key, strand; Cancelled through `progress`.
    BakeJob(const SceneDesc& scene, const BakePlan& plan, Progress* progress = nullptr);
    ~BakeJob();
    BakeJob(const BakeJob&) = delete;
    BakeJob& operator=(const BakeJob&) = delete;

    const SceneDesc& scene() const;
    const BakePlan& plan() const;
    const BakeLayout& layout() const;
    const BakeSetupStats& setupStats() const;
    size_t strands() const;            ///< dense strands written
    size_t points() const;
    size_t guides() const;             ///< 0 for Method::Sim
    /// Stages that will run and that are skipped, for --stats ("guide simulation", "collisions", ...).
    const std::vector<std::string>& stagesRun() const;
    const std::vector<std::string>& stagesSkipped() const;
    /// The scene data the job loaded (groom, scalp, collider meshes), e.g. for a preview.
    const SceneData& data() const;
    /// The groom set-up (scalp patch and parameterisation, guides, dense strands, Upres); null
    /// for Method::Sim.
    const GroomSetup* groom() const;

    /// Makes plan().frames and hands them to `sink` on a writer thread (at most one frame
    /// waits, so memory stays bounded by about three frames). On an error or a cancel the
    /// sink's finish() is not called. May be called once.
    BakeStats run(FrameSink& sink, Progress* progress = nullptr);

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace hairsr
