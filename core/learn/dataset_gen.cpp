// SPDX-License-Identifier: GPL-3.0-or-later
// Paired simulations and SR samples (see dataset_gen.h).
#include "core/learn/dataset_gen.h"

#include <chrono>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/pipeline/colliders.h"
#include "core/pipeline/guide_sim.h"
#include "core/pipeline/simulate.h"

namespace hairsr {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Forwards cancel and warnings to a parent, drops the inner stages' progress reports.
class InnerProgress : public Progress {
public:
    explicit InnerProgress(Progress* parent) : mParent(parent) {}
    bool cancelled() const override { return mParent && mParent->cancelled(); }

protected:
    void onWarning(const std::string& message, int64_t count) override {
        if (mParent && count == 1) mParent->warn(message);
    }

private:
    Progress* mParent;
};

}  // namespace

PairedFrames simulatePaired(const SceneDesc& scene, const GroomSetup& groom, ColliderSet* colliders,
                            Progress* progress, int denseSubsteps) {
    if (denseSubsteps < 0 || denseSubsteps > 1000)
        throw ValueError("paired simulation: dense substeps = " + std::to_string(denseSubsteps) + " must be in [0, 1000]");
    InnerProgress inner(progress);
    PairedFrames out;
    out.firstFrame = scene.frameStart;
    auto t0 = std::chrono::steady_clock::now();
    // The guides at the scene's guides.substeps (auto: converged), as a bake simulates them.
    runGuideSimulation(scene, groom.guides, colliders, scene.frameStart, scene.frameEnd,
                       [&](int frame, const std::vector<Vec3f>& p, const std::vector<Vec3f>&) {
                           out.guides.push_back(p);
                           out.heads.push_back(scene.headMotion.at(frame));
                       },
                       &inner);
    out.guideSimMs = secondsSince(t0) * 1000;
    t0 = std::chrono::steady_clock::now();
    SceneDesc denseScene = scene;
    if (denseSubsteps > 0) denseScene.sim.substeps = denseSubsteps;
    runSimulation(denseScene, groom.dense, colliders, scene.frameStart, scene.frameEnd,
                  [&](int, const std::vector<Vec3f>& p, const std::vector<Vec3f>&) { out.dense.push_back(p); }, &inner);
    out.denseSimMs = secondsSince(t0) * 1000;
    if (out.dense.size() != out.guides.size())
        throw ValueError("paired simulation: " + std::to_string(out.guides.size()) + " guide frames but " +
                         std::to_string(out.dense.size()) + " dense frames");
    return out;
}

PreparedScene prepareProceduralScene(const ProceduralSceneSpec& spec, Progress* progress) {
    InnerProgress inner(progress);
    PreparedScene p;
    p.scene = buildScene(spec);
    p.groom = prepareGroom(p.scene.desc, p.scene.groom, p.scene.scalp, &p.scene.colliderMeshes[0], true, &inner);
    p.colliders = buildColliders(p.scene.desc, p.scene.colliderMeshes, &inner);
    return p;
}

void appendSamples(const Upres& up, const PairedFrames& frames, SrDataset& out, int staticChannels, double smoothness) {
    const SrStaticFeatures f = srStaticFeatures(up, staticChannels);
    const SrTargetBuilder target(up, smoothness);
    out.setField(giModeName(up.options().fieldMode));
    for (size_t i = 0; i < frames.frames(); ++i) {
        SrSample s = srSample(up, f, frames.guides[i], frames.heads[i]);
        s.hr = target.target(frames.dense[i], frames.heads[i]);
        out.append(std::move(s));
    }
}

void DatasetOptions::validate() const {
    if (scenes < 1 || scenes > 100000)
        throw ValueError("dataset: scenes = " + std::to_string(scenes) + " must be in [1, 100000]");
    if (!(smoothness > 0) || !std::isfinite(smoothness))
        throw ValueError("dataset: smoothness = " + std::to_string(smoothness) + " must be > 0");
    if (denseSubsteps < 0 || denseSubsteps > 1000)
        throw ValueError("dataset: dense substeps = " + std::to_string(denseSubsteps) + " must be in [0, 1000]");
    sizes.validate();
}

SrDataset generateDataset(const DatasetOptions& o, Progress* progress, DatasetReport* report) {
    o.validate();
    const auto t0 = std::chrono::steady_clock::now();
    DatasetReport rep;
    SrDataset data;
    reportProgress(progress, "dataset", 0, o.scenes);
    for (int i = 0; i < o.scenes; ++i) {
        checkCancelled(progress);
        auto ts = std::chrono::steady_clock::now();
        PreparedScene p = prepareProceduralScene(sampleSceneSpec(o.split, o.range, i, o.seed, o.sizes), progress);
        rep.setupSeconds += secondsSince(ts);
        ts = std::chrono::steady_clock::now();
        PairedFrames frames = simulatePaired(p.scene.desc, p.groom, &p.colliders, progress, o.denseSubsteps);
        rep.simSeconds += secondsSince(ts);
        ts = std::chrono::steady_clock::now();
        appendSamples(*p.groom.upres, frames, data, kSrStaticChannels, o.smoothness);
        rep.featureSeconds += secondsSince(ts);
        rep.denseStrands = p.groom.dense.strandCount();
        rep.guides = p.groom.guides.strandCount();
        ++rep.scenes;
        reportProgress(progress, "dataset", i + 1, o.scenes);
    }
    rep.samples = data.size();
    rep.seconds = secondsSince(t0);
    if (report) *report = rep;
    return data;
}

std::vector<SceneDesc> sceneWithMotions(const SceneDesc& scene, DataSplit split, MotionRange range, int count,
                                        int frames, uint64_t seed) {
    if (count < 1 || frames < 2) throw ValueError("scene motions: count must be >= 1 and frames >= 2");
    std::vector<SceneDesc> out;
    const Vec3d pivot = scene.headMotion.empty() ? Vec3d(0, kNeckPivotY, 0) : scene.headMotion.pivot();
    for (int i = 0; i < count; ++i) {
        SceneDesc d = scene;
        d.frameStart = 1;
        d.frameEnd = frames;
        const uint64_t ms = seed * 7919u + uint64_t(split) * 104729u + uint64_t(i);
        const MotionSpec m = split == DataSplit::Bench ? sampleMotion(split, range, ms) : sampleMotionUpTo(split, range, ms);
        RigidMotion motion = makeMotion(m, d.frameStart, d.frameEnd, d.fps, pivot);
        if (scene.metresPerUnit != 1.0) {  // the motion's translations are metres
            std::vector<RigidKey> keys = motion.keys();
            for (RigidKey& k : keys) k.translation = k.translation / scene.metresPerUnit;
            motion = RigidMotion(std::move(keys), pivot);
        }
        d.headMotion = std::move(motion);
        out.push_back(std::move(d));
    }
    return out;
}

}  // namespace hairsr
