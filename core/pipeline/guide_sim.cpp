// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/pipeline/guide_sim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/base/error.h"
#include "core/base/stopwatch.h"

namespace hairsr {

namespace {

/// Forwards cancel, warnings and info lines; the inner simulations' "sim" stage reports are
/// dropped (the search reports its own stage).
class SearchProgress : public Progress {
public:
    explicit SearchProgress(Progress* parent) : mParent(parent) {}
    bool cancelled() const override { return mParent && mParent->cancelled(); }
    void info(const std::string& line) override {
        if (mParent) mParent->info(line);
    }

protected:
    void onWarning(const std::string& message, int64_t count) override {
        if (mParent && count == 1) mParent->warn(message);
    }

private:
    Progress* mParent;
};

/// At most this many bytes of one simulation's frames are kept for the comparison.
constexpr double kSearchBytes = 64.0 * 1024 * 1024;

}  // namespace

double meanRelativeMove(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b, const std::vector<uint32_t>& offsets,
                        const std::vector<double>& restLengths) {
    if (a.size() != b.size() || offsets.empty() || offsets.back() != a.size() || restLengths.size() + 1 != offsets.size())
        throw ValueError("guide substeps: frames of " + std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                         " points do not match the strands' layout");
    double sum = 0;
    for (size_t s = 0; s + 1 < offsets.size(); ++s) {
        const double inv = restLengths[s] > 0 ? 1.0 / restLengths[s] : 0.0;
        for (uint32_t i = offsets[s]; i < offsets[s + 1]; ++i) sum += distance(Vec3d(a[i]), Vec3d(b[i])) * inv;
    }
    return a.empty() ? 0.0 : sum / double(a.size());
}

SceneDesc guideSimulationScene(const SceneDesc& scene, int substeps) {
    SceneDesc s = scene;
    s.sim.substeps = substeps;
    return s;
}

GuideSubstepChoice chooseGuideSubsteps(const SceneDesc& scene, const StrandSet& guides, ColliderSet* colliders,
                                       Progress* progress) {
    GuideSubstepChoice c;
    if (scene.guideSubsteps != kGuideSubstepsAuto) {
        if (scene.guideSubsteps < 1 || scene.guideSubsteps > 1000)
            throw ValueError("guides.substeps = " + std::to_string(scene.guideSubsteps) + " must be auto or in [1, 1000]");
        c.substeps = scene.guideSubsteps;
        return c;
    }
    const Stopwatch watch;
    c.automatic = true;
    const int last = std::min(scene.frameEnd, scene.frameStart + kGuideSearchFrames - 1);
    c.searchFrames = last - scene.frameStart + 1;
    constexpr size_t kCandidates = sizeof(kGuideSubstepCandidates) / sizeof(kGuideSubstepCandidates[0]);
    if (c.searchFrames < 2 || guides.strandCount() == 0) {
        // One frame is the rest pose whatever the step: nothing to converge.
        c.substeps = kGuideSubstepCandidates[0];
        return c;
    }

    // The search simulates every k-th guide, at most kSearchGuides of them (guides do not
    // interact without hair-hair, so a subset converges as the whole set does), and all of them
    // when hair-hair interaction couples them; k also keeps one simulation's frames within
    // kSearchBytes.
    size_t stride = scene.sim.hairHair ? 1 : (guides.strandCount() + kSearchGuides - 1) / kSearchGuides;
    const double bytes = double(guides.pointCount()) / double(std::max<size_t>(1, stride)) * sizeof(Vec3f) * c.searchFrames;
    if (bytes > kSearchBytes) stride = size_t(std::ceil(double(std::max<size_t>(1, stride)) * bytes / kSearchBytes));
    stride = std::max<size_t>(1, stride);
    StrandSet subset;
    std::vector<double> lengths;
    for (size_t s = 0; s < guides.strandCount(); s += stride) {
        const uint32_t a = guides.offsets[s], n = guides.pointsOf(s);
        subset.addStrand(guides.positions.data() + a, n, guides.widths.empty() ? nullptr : guides.widths.data() + a);
        lengths.push_back(guides.strandLength(s));
    }
    subset.computeRestLengths();
    const std::vector<uint32_t>& offsets = subset.offsets;
    c.searchGuides = subset.strandCount();

    SearchProgress inner(progress);
    SceneDesc window = scene;
    window.frameEnd = last;
    const int runs = int(kCandidates) + 1;
    int runsDone = 0;
    reportProgress(progress, "guide substeps", 0, runs);
    // Frames of the previous count (S) and the current one (2S), subset only.
    std::vector<std::vector<Vec3f>> previous, current;
    double moveSum = 0;
    auto simulate = [&](int substeps, bool compare) {
        current.clear();
        moveSum = 0;
        window.sim.substeps = substeps;
        runSimulation(window, subset, colliders, window.frameStart, window.frameEnd,
                      [&](int frame, const std::vector<Vec3f>& p, const std::vector<Vec3f>&) {
                          if (compare) moveSum += meanRelativeMove(p, previous[size_t(frame - window.frameStart)], offsets, lengths);
                          current.push_back(p);
                      },
                      &inner);
        reportProgress(progress, "guide substeps", ++runsDone, runs);
    };
    simulate(kGuideSubstepCandidates[0], false);
    c.converged = false;
    for (size_t k = 0; k < kCandidates; ++k) {
        const int S = kGuideSubstepCandidates[k];
        previous.swap(current);
        simulate(2 * S, true);
        const double move = moveSum / double(c.searchFrames);
        c.sweep.emplace_back(S, move);
        char line[160];
        std::snprintf(line, sizeof line, "guide substeps %d -> %d: the guides move %.3f%% of their length", S, 2 * S,
                      100 * move);
        if (progress) progress->info(line);
        if (move < kGuideConvergence) {
            c.substeps = S;
            c.converged = true;
            break;
        }
        // The next candidate must be this one's double for the frames to be reused.
        if (k + 1 < kCandidates && kGuideSubstepCandidates[k + 1] != 2 * S)
            throw ValueError("guide substeps: each candidate must double the one before");
    }
    if (!c.converged) {
        c.substeps = 2 * kGuideSubstepCandidates[kCandidates - 1];
        if (progress)
            progress->warn("the guide simulation moves more than 1% of strand length even from " +
                           std::to_string(c.substeps / 2) + " to " + std::to_string(c.substeps) +
                           " substeps; the guides run at " + std::to_string(c.substeps) +
                           " (set guides.substeps to choose)");
    }
    c.searchMs = watch.ms();
    return c;
}

SimRunStats runGuideSimulation(const SceneDesc& scene, const StrandSet& guides, ColliderSet* colliders, int writeFirst,
                               int writeLast, const SimFrameFn& sink, Progress* progress, GuideSubstepChoice* choice) {
    const GuideSubstepChoice c = chooseGuideSubsteps(scene, guides, colliders, progress);
    if (choice) *choice = c;
    return runSimulation(guideSimulationScene(scene, c.substeps), guides, colliders, writeFirst, writeLast, sink, progress);
}

}  // namespace hairsr
