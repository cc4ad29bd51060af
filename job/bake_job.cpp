// SPDX-License-Identifier: GPL-3.0-or-later
#include "job/bake_job.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <optional>
#include <utility>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <tbb/global_control.h>

#include "core/base/error.h"
#include "core/collide/collider_set.h"
#include "core/pipeline/colliders.h"
#include "core/pipeline/dense_frames.h"
#include "core/pipeline/groom_checks.h"
#include "core/pipeline/groom_setup.h"
#include "core/pipeline/simulate.h"
#include "core/sr/sr_stage.h"
#include "io/scene/scene_data.h"
#include "job/frame_writer.h"
#include "job/guide_frames.h"
#include "job/setup_cache.h"

namespace hairsr {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// A frame's buffers (38.4 MB at 100k strands x 32 samples) are larger than the most glibc's
/// adaptive mmap threshold grows to (32 MiB), so every one would be a fresh mmap that
/// page-faults on each 4 KiB it touches and is unmapped when freed: measured at 100k strands
/// that doubled the upres stage. Served from the heap instead, they are reused frame after
/// frame. Memory stays bounded by the few frames alive at once.
void keepFrameBuffersOnTheHeap() {
#if defined(__GLIBC__)
    static const bool once = [] {
        mallopt(M_MMAP_THRESHOLD, 1 << 30);
        mallopt(M_TRIM_THRESHOLD, 1 << 30);
        return true;
    }();
    (void)once;
#endif
}

/// Frames whose post-process shortfall gets a warning line of its own; the rest are counted in
/// the closing warning and listed in BakeStats::shortfalls.
constexpr size_t kShortfallWarnings = 10;

/// One line for a frame whose post-process did not converge, depths in scene units and mm.
std::string describeShortfall(const PostProcessShortfall& s, double margin, double mmPerUnit) {
    char buf[320];
    if (s.samplesInside == 0) {
        std::snprintf(buf, sizeof buf,
                      "frame %d: every sample is outside the colliders' margin, lengths given up by up to %.3g%%",
                      s.frame, 100.0 * s.maxLengthError);
    } else {
        const double below = margin - s.minSignedDistance;  // depth below the margin
        const double inside = std::max(0.0, -s.minSignedDistance);
        std::snprintf(buf, sizeof buf,
                      "frame %d: %zu sample(s) left closer than the collision margin, the deepest %.3g scene units "
                      "(%.3g mm) below it and %.3g mm inside the collider; worst segment length error %.3g%%",
                      s.frame, s.samplesInside, below, below * mmPerUnit, inside * mmPerUnit,
                      100.0 * s.maxLengthError);
    }
    return buf;
}

std::vector<int32_t> curvePoints(const StrandSet& s) {
    std::vector<int32_t> c(s.strandCount());
    for (size_t i = 0; i < c.size(); ++i) c[i] = int32_t(s.pointsOf(i));
    return c;
}

}  // namespace

struct BakeJob::Impl {
    SceneDesc scene;
    BakePlan plan;
    std::unique_ptr<tbb::global_control> threadLimit;
    SceneData data;
    ColliderSet colliders;
    std::unique_ptr<GroomSetup> groom;  ///< guide methods only
    SuperResolve sr;
    std::unique_ptr<GuideFrames> guides;
    BakeLayout layout;
    BakeSetupStats setup;
    std::vector<std::string> stagesRun, stagesSkipped;
    bool ran = false;

    const StrandSet& outputStrands() const {
        return !groom ? data.groom : plan.guidesOnly ? groom->guides : groom->dense;
    }
};

BakeJob::BakeJob(const SceneDesc& scene, const BakePlan& plan, Progress* progress) : mImpl(std::make_unique<Impl>()) {
    keepFrameBuffersOnTheHeap();
    Impl& m = *mImpl;
    m.scene = scene;
    m.plan = plan;
    m.threadLimit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                          size_t(std::max(1, plan.threads)));
    const bool fromGuides = usesGuides(plan.method);

    auto t0 = std::chrono::steady_clock::now();
    m.data = loadSceneData(m.scene, progress);
    m.setup.loadMs = msSince(t0);

    // Deforming colliders: every frame the bake steps through (the simulations start at the
    // scene's first frame) must have its mesh; each is read when the bake reaches it.
    checkColliderSequences(m.data.desc, m.scene.frameStart, plan.frames.last);
    t0 = std::chrono::steady_clock::now();
    const SceneDesc* desc = &m.data.desc;
    const ColliderFrameFn frames = [desc](size_t i, int f) { return readColliderFrame(*desc, i, f); };
    if (plan.setupCache.empty()) {
        m.colliders = buildColliders(m.data.desc, m.data.colliderMeshes, progress, hairSegmentScale(m.data.groom), frames);
    } else {
        SetupCacheReport rep;
        m.colliders = buildCollidersWithSetupCache(m.data, plan.setupCache, frames, progress, &rep);
        m.setup.setupCache = true;
        m.setup.levelSetsLoaded = rep.loaded;
        m.setup.levelSetsBuilt = rep.built;
        m.setup.setupCacheWritten = rep.written;
        m.setup.setupCacheReadMs = rep.readMs;
        m.setup.setupCacheWriteMs = rep.writeMs;
    }
    m.setup.collidersMs = msSince(t0);
    // A groom made elsewhere: say what the bake would otherwise handle silently.
    if (progress)
        for (const GroomFinding& f : checkGroom(m.data.groom, m.data.desc, m.colliders))
            progress->warn(describeFinding(f, m.data.desc.groom.path.string()));

    if (fromGuides) {
        t0 = std::chrono::steady_clock::now();
        const int head = headMeshCollider(m.data.desc);
        m.groom = std::make_unique<GroomSetup>(prepareGroom(m.data.desc, m.data.groom, m.data.scalp,
                                                            head >= 0 ? &m.data.colliderMeshes[size_t(head)] : nullptr,
                                                            !plan.guidesOnly, progress));
        m.setup.groomMs = msSince(t0);
        if (plan.method == Method::Sr && !plan.guidesOnly) {
            t0 = std::chrono::steady_clock::now();
            auto model = std::make_shared<SrModel>(SrModel::load(plan.model));
            try {
                m.sr = makeSrStage(model, *m.groom->upres, srStageOptions(m.data.desc, plan.threads));
            } catch (const ModelError& e) {
                throw ModelError(plan.model.string() + ": " + e.what());
            }
            m.setup.modelMs = msSince(t0);
        }
        m.guides = plan.guides == GuideSource::Cache ? cachedGuides(plan.guideCache, m.data.desc, *m.groom)
                                                     : simulatedGuides(m.data.desc, m.groom->guides, &m.colliders);
    }

    const StrandSet& out = m.outputStrands();
    m.layout.curvePoints = curvePoints(out);
    m.layout.widths = out.widths;
    if (fromGuides) {
        m.layout.rootUVs = out.rootUVs;
        m.layout.guideIds = out.guideIds;
    }
    m.layout.fps = m.scene.fps;
    m.layout.metresPerUnit = m.scene.metresPerUnit;
    m.layout.frames = plan.frames;
    m.layout.method = plan.method;
    m.layout.guidesOnly = plan.guidesOnly;

    const bool colliders = !m.colliders.empty();
    if (!fromGuides) {
        m.stagesRun.push_back("full simulation");
    } else if (plan.guidesOnly) {
        m.stagesRun.push_back("guide simulation");
    } else {
        m.stagesRun.push_back(plan.guides == GuideSource::Cache ? "guides from cache" : "guide simulation");
        m.stagesSkipped.push_back(plan.guides == GuideSource::Cache ? "guide simulation" : "guides from cache");
        if (plan.method == Method::Sr) m.stagesRun.push_back("super-resolution");
        (isRawBaseline(plan.method) ? m.stagesSkipped : m.stagesRun).push_back("length projection");
    }
    (colliders && (plan.guidesOnly || !isRawBaseline(plan.method)) ? m.stagesRun : m.stagesSkipped).push_back("collisions");
    (m.scene.sim.hairHair ? m.stagesRun : m.stagesSkipped).push_back("hair-hair");
    (m.scene.sim.wind != Vec3d() || m.scene.sim.turbulence > 0 ? m.stagesRun : m.stagesSkipped).push_back("wind");
}

BakeJob::~BakeJob() = default;

const SceneDesc& BakeJob::scene() const { return mImpl->scene; }
const BakePlan& BakeJob::plan() const { return mImpl->plan; }
const BakeLayout& BakeJob::layout() const { return mImpl->layout; }
const BakeSetupStats& BakeJob::setupStats() const { return mImpl->setup; }
size_t BakeJob::strands() const { return mImpl->outputStrands().strandCount(); }
size_t BakeJob::points() const { return mImpl->outputStrands().pointCount(); }
size_t BakeJob::guides() const { return mImpl->groom ? mImpl->groom->guides.strandCount() : 0; }
const std::vector<std::string>& BakeJob::stagesRun() const { return mImpl->stagesRun; }
const std::vector<std::string>& BakeJob::stagesSkipped() const { return mImpl->stagesSkipped; }
const SceneData& BakeJob::data() const { return mImpl->data; }
const GroomSetup* BakeJob::groom() const { return mImpl->groom.get(); }

BakeStats BakeJob::run(FrameSink& sink, Progress* progress) {
    Impl& m = *mImpl;
    if (m.ran) throw ValueError("bake job: run() may be called once");
    m.ran = true;
    const auto t0 = std::chrono::steady_clock::now();
    BakeStats st;
    const FrameRange fr = m.plan.frames;
    sink.begin(m.layout);
    // Frame N is written on its own thread while frame N+1 is computed; at most one frame
    // waits, so memory stays bounded by about three frames. On an error or a cancel the
    // thread stops after the frame in progress and the sink never sees finish().
    FrameWriterThread writer([&sink](const FrameWriterThread::Frame& f) { sink.write(f.frame, f.positions, f.velocities); });
    int done = 0;
    if (m.plan.method == Method::Sim || m.plan.guidesOnly) {
        // The solver starts at the scene's first frame whatever the range, and gives its own
        // velocities: a chunk equals the same frames of the whole simulation. The guides run
        // at the scene's guide substeps, the full simulation at sim.substeps.
        const SimFrameFn sinkFrame = [&](int f, const std::vector<Vec3f>& p, const std::vector<Vec3f>& v) {
            checkCancelled(progress);
            writer.push({f, p, v});
            reportProgress(progress, "bake", ++done, fr.count());
        };
        SimRunStats ss = m.plan.guidesOnly ? runGuideSimulation(m.data.desc, m.outputStrands(), &m.colliders, fr.first,
                                                                fr.last, sinkFrame, progress, &st.guideSubsteps)
                                           : runSimulation(m.data.desc, m.outputStrands(), &m.colliders, fr.first,
                                                           fr.last, sinkFrame, progress);
        st.guideMs = ss.simMs + st.guideSubsteps.searchMs;
        st.solver = ss.solver;
        st.framesSimulated = ss.framesSimulated;
    } else {
        DenseFrames frames(m.data.desc, *m.groom, &m.colliders, m.plan.method, m.sr);
        DenseFrameStats ds;
        // Velocities are the backward difference against the frame before, times fps (zero on
        // the first frame the guides have): the frame before a chunk is made but not written.
        const int start = fr.first > m.guides->firstFrame() ? fr.first - 1 : fr.first;
        // A temporal SR model also reads the guides of the frame before (none on the guides'
        // first frame): they are read one frame earlier still, so a chunk sees what the whole
        // bake sees.
        const int guideStart = start > m.guides->firstFrame() ? start - 1 : start;
        const float fps = float(m.scene.fps);
        const double margin = m.scene.sim.collisionMargin / m.scene.metresPerUnit;
        const double mmPerUnit = 1000.0 * m.scene.metresPerUnit;
        std::vector<Vec3f> previous, previousGuides;
        bool havePreviousGuides = false;
        m.guides->run(
            guideStart, fr.last,
            [&](int f, const std::vector<Vec3f>& guidePositions) {
                checkCancelled(progress);
                if (f < start) {
                    previousGuides = guidePositions;
                    havePreviousGuides = true;
                    return;
                }
                std::vector<Vec3f> p = frames.make(f, guidePositions, &ds, progress,
                                                   havePreviousGuides ? &previousGuides : nullptr,
                                                   frames.fillsBuffer() ? writer.spareBuffer() : std::vector<Vec3f>());
                previousGuides = guidePositions;
                havePreviousGuides = true;
                // Velocities into a buffer the writer is done with, and this frame kept for the
                // next one's, in one parallel sweep (these are frames of tens of megabytes).
                std::vector<Vec3f> v = writer.spareBuffer();
                v.resize(p.size());
                const bool haveVelocity = previous.size() == p.size();
                previous.resize(p.size());
                tbb::parallel_for(tbb::blocked_range<size_t>(0, p.size(), size_t(1) << 15),
                                  [&](const tbb::blocked_range<size_t>& r) {
                                      for (size_t i = r.begin(); i != r.end(); ++i) {
                                          v[i] = haveVelocity ? (p[i] - previous[i]) * fps : Vec3f();
                                          previous[i] = p[i];
                                      }
                                  });
                if (f < fr.first) {
                    ++st.extraFrames;
                    return;
                }
                if (!ds.post.converged) {
                    ++st.postNotConverged;
                    st.samplesInside += ds.post.samplesInside;
                    st.shortfalls.push_back({f, ds.post.samplesInside, ds.post.minSignedDistance,
                                             ds.post.maxLengthError});
                    if (progress && st.shortfalls.size() <= kShortfallWarnings)
                        progress->warn(describeShortfall(st.shortfalls.back(), margin, mmPerUnit));
                }
                st.postRounds += ds.post.iterations;
                st.samplesPushed += ds.post.samplesPushed;
                st.maxLengthError = std::max(st.maxLengthError, ds.post.maxLengthError);
                if (ds.post.collisionsRun) st.minSignedDistance = std::min(st.minSignedDistance, ds.post.minSignedDistance);
                writer.push({f, std::move(p), std::move(v)});
                reportProgress(progress, "bake", ++done, fr.count());
            },
            progress);
        st.guideMs = m.guides->ms();
        st.guideSubsteps = m.guides->substeps();
        st.upresMs = ds.upresMs;
        st.srMs = ds.srMs;
        st.postMs = ds.postMs;
    }
    writer.finish();
    const auto tf = std::chrono::steady_clock::now();
    sink.finish();
    const double finishMs = msSince(tf);
    st.frames = writer.framesWritten();
    st.writeMs = writer.sinkMs() + finishMs;
    st.writeWaitMs = writer.waitMs() + finishMs;
    if (st.postNotConverged && progress) {
        const size_t more = st.shortfalls.size() > kShortfallWarnings ? st.shortfalls.size() - kShortfallWarnings : 0;
        char buf[400];
        std::snprintf(buf, sizeof buf,
                      "%d frame(s) where lengths and collisions could not both be met: %zu sample(s) left closer "
                      "than the collision margin in all, worst segment length error %.3g%%%s",
                      st.postNotConverged, st.samplesInside, 100.0 * st.maxLengthError,
                      more ? " (the first frames are named above, every frame in --stats)" : "");
        progress->warn(buf);
    }
    st.totalMs = msSince(t0);
    return st;
}

}  // namespace hairsr
