// SPDX-License-Identifier: GPL-3.0-or-later
#include "job/guide_frames.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/base/error.h"
#include "core/pipeline/guide_sim.h"
#include "io/alembic/curve_cache.h"

namespace hairsr {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

class SimulatedGuides : public GuideFrames {
public:
    SimulatedGuides(const SceneDesc& scene, const StrandSet& guides, ColliderSet* colliders)
        : mScene(scene), mGuides(guides), mColliders(colliders) {}
    int firstFrame() const override { return mScene.frameStart; }
    void run(int first, int last, const Emit& emit, Progress* progress) override {
        // The solver reports its own time; the sink's time is the dense stages.
        SimRunStats st = runGuideSimulation(
            mScene, mGuides, mColliders, first, last,
            [&](int f, const std::vector<Vec3f>& p, const std::vector<Vec3f>&) { emit(f, p); }, progress, &mSubsteps);
        mMs += st.simMs + mSubsteps.searchMs;
    }

private:
    const SceneDesc& mScene;
    const StrandSet& mGuides;
    ColliderSet* mColliders;
};

class CachedGuides : public GuideFrames {
public:
    CachedGuides(const std::filesystem::path& path, const SceneDesc& scene, const GroomSetup& groom)
        : mPath(path), mScene(scene), mGroom(groom), mReader(std::make_unique<CurveCacheReader>(path)) {
        const CurveCacheInfo& info = mReader->info();
        const size_t want = groom.guides.strandCount();
        if (info.nVertices.size() != want)
            throw ValueError(path.string() + ": holds " + std::to_string(info.nVertices.size()) +
                             " curves, but the scene's groom set-up has " + std::to_string(want) +
                             " guides (was it made with `hairsr sim --guides` from this scene?)");
        for (size_t s = 0; s < want; ++s)
            if (uint32_t(info.nVertices[s]) != groom.guides.pointsOf(s))
                throw ValueError(path.string() + ": guide " + std::to_string(s) + " has " +
                                 std::to_string(info.nVertices[s]) + " points, the scene's guides have " +
                                 std::to_string(groom.guides.pointsOf(s)));
        if (info.frames < 1) throw ValueError(path.string() + ": the guide cache has no frames");
        // Root tolerance per guide: 5% of its rest length (a root follows the scalp exactly in
        // hairsr's own guide simulation; a DCC's skinning may move it a little).
        const StrandSet& g = groom.guides;
        mTolerance.resize(want);
        for (size_t s = 0; s < want; ++s) {
            double L = 0;
            for (uint32_t i = g.offsets[s] + 1; i < g.offsets[s + 1]; ++i) L += distance(Vec3d(g.positions[i]), Vec3d(g.positions[i - 1]));
            mTolerance[s] = std::max(0.05 * L, 1e-6);
        }
    }
    int firstFrame() const override { return mReader->info().firstFrame; }
    void run(int first, int last, const Emit& emit, Progress* progress) override {
        const int lastFrame = firstFrame() + mReader->info().frames - 1;
        std::vector<Vec3f> p;
        for (int f = first; f <= last; ++f) {
            checkCancelled(progress);
            const auto t0 = std::chrono::steady_clock::now();
            if (f < firstFrame() || f > lastFrame)
                throw ValueError(mPath.string() + ": frame " + std::to_string(f) + " is not in the guide cache (frames " +
                                 std::to_string(firstFrame()) + "-" + std::to_string(lastFrame) + ")");
            mReader->readPositions(f - firstFrame(), p);
            check(f, p);
            mMs += msSince(t0);
            emit(f, p);
        }
    }

private:
    void check(int frame, const std::vector<Vec3f>& p) const {
        for (size_t i = 0; i < p.size(); ++i)
            if (!isFinite(p[i]))
                throw ValueError(mPath.string() + ": frame " + std::to_string(frame) + ", point " + std::to_string(i) +
                                 ": guide position is not finite");
        const StrandSet& g = mGroom.guides;
        const RigidTransform head = mScene.headMotion.at(frame);
        for (size_t s = 0; s < g.strandCount(); ++s) {
            const uint32_t r = g.offsets[s];
            const Vec3d want = head.apply(Vec3d(g.positions[r]));
            const double d = distance(Vec3d(p[r]), want);
            if (!(d <= mTolerance[s]))
                throw ValueError(mPath.string() + ": frame " + std::to_string(frame) + ", guide " + std::to_string(s) +
                                 ": its root is " + std::to_string(d) + " scene units from where the scene's head motion "
                                 "puts it (more than 5% of the guide's length): the cache does not follow this scene");
        }
    }

    std::filesystem::path mPath;
    const SceneDesc& mScene;
    const GroomSetup& mGroom;
    std::unique_ptr<CurveCacheReader> mReader;
    std::vector<double> mTolerance;
};

}  // namespace

std::unique_ptr<GuideFrames> simulatedGuides(const SceneDesc& scene, const StrandSet& guides, ColliderSet* colliders) {
    return std::make_unique<SimulatedGuides>(scene, guides, colliders);
}

std::unique_ptr<GuideFrames> cachedGuides(const std::filesystem::path& path, const SceneDesc& scene,
                                          const GroomSetup& groom) {
    return std::make_unique<CachedGuides>(path, scene, groom);
}

}  // namespace hairsr
