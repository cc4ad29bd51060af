// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/bake_job.h"

#include <algorithm>
#include <chrono>
#include <optional>
#include <utility>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "core/base/error.h"
#include "core/pipeline/dense_frames.h"
#include "core/pipeline/simulate.h"
#include "io/alembic/curve_cache.h"
#include "plugin/cli/guide_source.h"
#include "plugin/cli/preview_output.h"
#include "plugin/cli/run_context.h"
#include "plugin/cli/sr_bridge.h"
#include "io/scene/scene_file.h"

namespace hairsr::cli {

namespace fs = std::filesystem;

FrameWriterThread::FrameWriterThread(Sink sink, size_t capacity)
    : mSink(std::move(sink)), mCapacity(std::max<size_t>(1, capacity)) {
    mThread = std::thread([this] { run(); });
}

FrameWriterThread::~FrameWriterThread() {
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mStop = true;
        mQueue.clear();
    }
    mHasWork.notify_all();
    mHasRoom.notify_all();
    if (mThread.joinable()) mThread.join();
}

void FrameWriterThread::run() {
    for (;;) {
        Frame f;
        {
            std::unique_lock<std::mutex> lock(mMutex);
            mHasWork.wait(lock, [&] { return mStop || mClosing || !mQueue.empty(); });
            if (mStop || mError || mQueue.empty()) return;  // empty here: closing and drained
            f = std::move(mQueue.front());
            mQueue.pop_front();
            mBusy = true;
        }
        mHasRoom.notify_all();
        const auto t0 = std::chrono::steady_clock::now();
        std::exception_ptr error;
        try {
            mSink(f);
        } catch (...) {
            error = std::current_exception();
        }
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        {
            std::lock_guard<std::mutex> lock(mMutex);
            mBusy = false;
            mSinkMs += ms;
            if (error) {
                mError = error;
                mQueue.clear();
            } else {
                ++mWritten;
            }
        }
        mHasRoom.notify_all();
        if (error) return;
    }
}

void FrameWriterThread::rethrowIfFailed() {
    if (mError) std::rethrow_exception(mError);
}

void FrameWriterThread::push(Frame frame) {
    const auto t0 = std::chrono::steady_clock::now();
    {
        std::unique_lock<std::mutex> lock(mMutex);
        if (mClosing) throw ValueError("frame writer: push() after finish()");
        mHasRoom.wait(lock, [&] { return mError || mQueue.size() < mCapacity; });
        mWaitMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        rethrowIfFailed();
        mQueue.push_back(std::move(frame));
    }
    mHasWork.notify_one();
}

void FrameWriterThread::finish() {
    const auto t0 = std::chrono::steady_clock::now();
    {
        std::lock_guard<std::mutex> lock(mMutex);
        mClosing = true;
    }
    mHasWork.notify_all();
    if (!mJoined) {
        if (mThread.joinable()) mThread.join();
        mJoined = true;
    }
    std::lock_guard<std::mutex> lock(mMutex);
    mWaitMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    rethrowIfFailed();
}

int FrameWriterThread::framesWritten() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return mWritten;
}

double FrameWriterThread::sinkMs() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return mSinkMs;
}

double FrameWriterThread::waitMs() const {
    std::lock_guard<std::mutex> lock(mMutex);
    return mWaitMs;
}

namespace {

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

}  // namespace

BakeResult runBake(const BakeJob& job, const GlobalOptions& g, CliProgress& progress) {
    keepFrameBuffersOnTheHeap();
    Stopwatch total;
    BakeResult r;
    // Set-up: the method decides which stages exist at all.
    SceneDesc peek = loadScene(job.scene);
    const std::string methodName = job.method.empty() ? peek.upres.method : job.method;
    const bool fullSim = methodName == "sim";
    std::optional<DenseMethod> method;
    if (!fullSim) method = DenseMethod::parse(methodName);
    r.method = methodName;
    // Check the output before any heavy set-up, so a typo fails at once.
    {
        const fs::path out = job.output.empty() ? peek.output : job.output;
        if (out.empty()) throw ValueError(job.scene + ": no output: give -o or set \"output\" in the scene");
        if (out.extension() != ".abc") throw ValueError(out.string() + ": the output must be an Alembic cache (.abc)");
        if (!out.parent_path().empty() && !fs::is_directory(out.parent_path()))
            throw IoError(out.string() + ": the output folder does not exist");
    }

    auto ctx = openScene(job.scene, g, progress, true, !fullSim, !fullSim);
    const SceneDesc& desc = ctx->scene();
    auto [first, last] = job.frames.empty() ? std::make_pair(desc.frameStart, desc.frameEnd) : parseFrameRange(job.frames);
    if (first < desc.frameStart || last > desc.frameEnd)
        throw ValueError(job.scene + ": --frames " + std::to_string(first) + "-" + std::to_string(last) +
                         " lies outside the scene's frames " + std::to_string(desc.frameStart) + "-" +
                         std::to_string(desc.frameEnd));
    r.output = job.output.empty() ? desc.output : job.output;

    const bool colliders = !ctx->colliders.empty();
    (colliders ? r.stagesRun : r.stagesSkipped).push_back("collisions");
    (desc.sim.hairHair ? r.stagesRun : r.stagesSkipped).push_back("hair-hair");
    (desc.sim.wind != Vec3d() || desc.sim.turbulence > 0 ? r.stagesRun : r.stagesSkipped).push_back("wind");

    SuperResolve sr;
    if (method && method->isSr)
        sr = makeSuperResolve(job.model.empty() ? desc.upres.model : job.model, *ctx->groom->upres);

    const StrandSet& dense = fullSim ? ctx->data.groom : ctx->groom->dense;
    r.strands = dense.strandCount();
    r.points = dense.pointCount();
    r.guides = fullSim ? 0 : ctx->groom->guides.strandCount();
    r.frames = last - first + 1;
    if (job.dryRun) {
        progress.info("dry run: " + std::to_string(r.frames) + " frames of " + std::to_string(r.strands) +
                      " strands by " + methodName + " would be written to " + r.output.string());
        r.totalMs = total.ms();
        return r;
    }

    CurveCacheOptions opt;
    opt.fps = desc.fps;
    opt.firstFrame = first;
    opt.description = "hairsr-bake (" + methodName + ") of " + fs::path(job.scene).filename().string();
    CurveCacheWriter writer(r.output, curveCounts(dense), dense.widths, opt);
    // Frame N is written on its own thread while frame N+1 is computed; at most one frame
    // waits, so memory stays bounded by about three frames. Declared after `writer`, so that
    // on an error or a cancel the thread stops before the unfinished cache is removed.
    FrameWriterThread frameWriter([&writer](const FrameWriterThread::Frame& f) {
        writer.writeFrame(f.positions.data(), f.velocities.empty() ? nullptr : f.velocities.data());
    });
    DenseFrameStats dstats;
    double guideMs = 0;
    int done = 0;

    if (fullSim) {
        r.stagesRun.push_back("full simulation");
        SimRunStats st = runSimulation(
            desc, dense, &ctx->colliders, first, last,
            [&](int, const std::vector<Vec3f>& p, const std::vector<Vec3f>& v) {
                checkCancelled(&progress);
                frameWriter.push({p, v});
                progress.report("bake", ++done, r.frames);
            },
            nullptr);
        guideMs = st.simMs;
    } else {
        DenseFrames frames(desc, *ctx->groom, &ctx->colliders, *method, sr);
        (frames.lengthsStage() ? r.stagesRun : r.stagesSkipped).push_back("length projection");
        if (method->isSr) r.stagesRun.push_back("super-resolution");
        auto emit = [&](int f, const std::vector<Vec3f>& guides) {
            checkCancelled(&progress);
            std::vector<Vec3f> p = frames.make(f, guides, &dstats, &progress);
            if (!dstats.post.converged) ++r.postNotConverged;
            r.postRounds += dstats.post.iterations;
            r.samplesPushed += dstats.post.samplesPushed;
            frameWriter.push({std::move(p), {}});
            progress.report("bake", ++done, r.frames);
        };
        if (!desc.guideCache.empty()) {
            r.stagesRun.push_back("guides from cache");
            r.stagesSkipped.push_back("guide simulation");
            GuideCache cache(desc.guideCache, *ctx->groom);
            std::vector<Vec3f> gp;
            for (int f = first; f <= last; ++f) {
                Stopwatch sw;
                cache.read(f, gp);
                guideMs += sw.ms();
                emit(f, gp);
            }
        } else {
            r.stagesRun.push_back("guide simulation");
            // The solver reports its own time; the sink's time is the dense stages.
            SimRunStats st = runSimulation(
                desc, ctx->groom->guides, &ctx->colliders, first, last,
                [&](int f, const std::vector<Vec3f>& p, const std::vector<Vec3f>&) { emit(f, p); }, nullptr);
            guideMs = st.simMs;
        }
    }
    frameWriter.finish();
    Stopwatch sw;
    writer.finish();
    r.writeMs = frameWriter.sinkMs() + sw.ms();
    r.writeWaitMs = frameWriter.waitMs() + sw.ms();
    if (r.postNotConverged)
        progress.warn(std::to_string(r.postNotConverged) +
                      " frame(s) where lengths and collisions could not both be met exactly; samples were left outside the colliders");
    progress.stageDone("simulate", guideMs / 1000);
    progress.stageDone("upres", dstats.upresMs / 1000);
    progress.stageDone("sr", dstats.srMs / 1000);
    progress.stageDone("post-process", dstats.postMs / 1000);
    progress.stageDone("write", r.writeMs / 1000);

    if (!job.preview.empty()) {
        Stopwatch ps;
        writePreview(r.output, job.preview, ctx->data, first, last);
        ctx->stats.add("preview", ps.ms(), "ms");
        progress.stageDone("preview", ps.ms() / 1000);
        r.stagesRun.push_back("preview");
    }

    StatsTable& t = ctx->stats;
    t.add(fullSim ? "full simulation" : "guide simulation", guideMs, "ms");
    if (!fullSim) {
        t.add("upres", dstats.upresMs, "ms");
        t.add("sr", dstats.srMs, "ms");
        t.add("post-process", dstats.postMs, "ms");
    }
    t.add("write", r.writeMs, "ms");
    t.add("write wait", r.writeWaitMs, "ms");
    if (!fullSim) {
        t.add("post-process rounds", r.postRounds, "");
        t.add("samples pushed out", double(r.samplesPushed), "");
    }
    r.totalMs = total.ms();
    t.add("total", r.totalMs, "ms");
    t.add("per frame (all stages)", r.totalMs / std::max(1, r.frames), "ms");
    t.add("frames", r.frames, "");
    t.add("dense strands", double(r.strands), "");
    t.add("points", double(r.points), "");
    t.add("guides", double(r.guides), "");
    r.peakRssMb = peakRssMb();
    t.add("peak RSS", r.peakRssMb, "MiB");
    r.stats = t;
    return r;
}

}  // namespace hairsr::cli
