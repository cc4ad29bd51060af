// SPDX-License-Identifier: GPL-3.0-or-later
// Paired simulations and SR samples (see dataset_gen.h).
#include "core/learn/dataset_gen.h"

#include <chrono>
#include <cstdio>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/pipeline/colliders.h"
#include "core/pipeline/guide_sim.h"
#include "core/pipeline/simulate.h"
#include "core/sr/sr_strand_features.h"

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
    const GuideSubstepChoice choice = chooseGuideSubsteps(scene, groom.guides, colliders, &inner);
    out.guideSubsteps = choice.substeps;
    runSimulation(guideSimulationScene(scene, choice.substeps), groom.guides, colliders, scene.frameStart,
                  scene.frameEnd,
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

StrandScene strandScene(const SceneDesc& scene, const GroomSetup& groom, const PairedFrames& frames,
                        const std::string& spec) {
    if (!groom.upres) throw ValueError("strand scene: the groom has no Upres object");
    const Upres& up = *groom.upres;
    StrandScene s;
    s.spec = spec;
    s.metresPerUnit = scene.metresPerUnit;
    s.down = length(scene.sim.gravity) > 0 ? scene.sim.gravity : Vec3d(0, -1, 0);
    s.frames = int(frames.frames());
    s.guides = up.guides();
    s.dense = up.dense();
    // The root bindings stay (BoundStrands::count() is theirs); a shard does not store them.
    s.isGuide.assign(up.denseCount(), 0);
    for (size_t i = 0; i < groom.dense.isGuide.size() && i < s.isGuide.size(); ++i) s.isGuide[i] = groom.dense.isGuide[i];
    auto append = [](std::vector<float>& out, const std::vector<Vec3f>& v) {
        for (const Vec3f& x : v) {
            out.push_back(x.x);
            out.push_back(x.y);
            out.push_back(x.z);
        }
    };
    for (size_t t = 0; t < frames.frames(); ++t) {
        append(s.guideOffsets, headSpaceOffsets(up.guides(), frames.guides[t], frames.heads[t]));
        append(s.denseOffsets, headSpaceOffsets(up.dense(), frames.dense[t], frames.heads[t]));
    }
    s.validate("strand scene " + spec);
    return s;
}

ShardReport writeStrandShard(const DatasetOptions& o, int index, const std::filesystem::path& folder, bool images,
                             Progress* progress) {
    o.validate();
    const auto t0 = std::chrono::steady_clock::now();
    ShardReport rep;
    rep.index = index;
    const std::filesystem::path file = folder / strandShardName(index);
    const std::filesystem::path imageFile = folder / (file.stem().string() + ".img.h5");
    std::error_code ec;
    if (std::filesystem::exists(file, ec) && (!images || std::filesystem::exists(imageFile, ec))) {
        try {
            StrandScene old = loadStrandScene(file);
            rep.skipped = true;
            rep.denseStrands = old.dense.count();
            rep.guides = old.guides.count();
            return rep;
        } catch (const Error&) {
            // unreadable (a crash mid-write cannot leave one, but a copy can): made again
        }
    }
    const ProceduralSceneSpec spec = sampleSceneSpec(o.split, o.range, index, o.seed, o.sizes);
    rep.name = spec.name;
    auto ts = std::chrono::steady_clock::now();
    PreparedScene p = prepareProceduralScene(spec, progress);
    rep.setupSeconds = secondsSince(ts);
    PairedFrames frames = simulatePaired(p.scene.desc, p.groom, &p.colliders, progress, o.denseSubsteps);
    rep.guideSimSeconds = frames.guideSimMs / 1000;
    rep.denseSimSeconds = frames.denseSimMs / 1000;
    rep.substeps = frames.guideSubsteps;
    rep.denseSubsteps = o.denseSubsteps > 0 ? o.denseSubsteps : p.scene.desc.sim.substeps;
    char text[1024];
    std::snprintf(text, sizeof text,
                  "{\"name\":\"%s\",\"split\":\"%s\",\"seed\":%llu,\"index\":%d,\"dense\":%u,\"guide_ratio\":%.4f,"
                  "\"samples\":%u,\"frames\":%d,\"length\":%.5f,\"length_jitter\":%.4f,\"bend\":%.4f,\"curl\":%.5f,"
                  "\"curl_turns\":%.3f,\"motion\":\"%s\",\"amplitude\":%.4f,\"speed\":%.4f,\"wind\":[%.3f,%.3f,%.3f],"
                  "\"turbulence\":%.3f,\"hair_hair\":%s,\"body\":%s,\"substeps\":%d,\"dense_substeps\":%d}",
                  spec.name.c_str(), splitName(o.split), (unsigned long long)o.seed, index, spec.groom.strands,
                  spec.guideRatio, spec.groom.samples, spec.frames, spec.groom.length, spec.groom.lengthJitter,
                  spec.groom.bend, spec.groom.curl, spec.groom.curlTurns, motionKindName(spec.motion.kind),
                  spec.motion.amplitude, spec.motion.speed, spec.wind.x, spec.wind.y, spec.wind.z, spec.turbulence,
                  spec.hairHair ? "true" : "false", spec.body ? "true" : "false", rep.substeps, rep.denseSubsteps);
    StrandScene s = strandScene(p.scene.desc, p.groom, frames, text);
    rep.denseStrands = s.dense.count();
    rep.guides = s.guides.count();
    if (images) {
        SrDataset d;
        appendSamples(*p.groom.upres, frames, d, kSrStaticChannels, o.smoothness);
        d.save(imageFile);
    }
    saveStrandScene(file, s);
    rep.seconds = secondsSince(t0);
    return rep;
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
