// SPDX-License-Identifier: GPL-3.0-or-later
// The main job, as a function both `hairsr-bake` and `hairsr bench` call: scene to dense
// animated curve cache, streamed frame by frame (memory bounded by a frame):
//   import -> scalp + guides -> guide simulation (or a DCC's guide cache) -> per frame:
//   LR geometry image -> SR -> HR field -> dense strands -> length + collision projection
//   -> write.
// `method` "sim" instead simulates every dense strand (the full simulation).
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/base/vec.h"

#include "plugin/cli/cli_progress.h"
#include "plugin/cli/cli_util.h"
#include "plugin/cli/commands.h"

namespace hairsr::cli {

struct BakeJob {
    std::string scene;
    std::filesystem::path output;        ///< empty: the scene's output
    std::string frames;                  ///< "A-B", "A" or empty (the scene's range)
    std::string method;                  ///< empty: the scene's upres.method
    std::filesystem::path model;         ///< empty: the scene's, else the shipped default
    std::filesystem::path preview;       ///< PNG of a few frames; empty: none
    bool dryRun = false;                 ///< set up and check everything, write nothing
};

struct BakeResult {
    std::filesystem::path output;
    int frames = 0;
    size_t strands = 0, points = 0, guides = 0;
    std::string method;
    StatsTable stats;                    ///< per-stage times and counters
    std::vector<std::string> stagesRun, stagesSkipped;
    double totalMs = 0;
    double writeMs = 0;                  ///< time spent writing (on the writer thread, overlapped)
    double writeWaitMs = 0;              ///< time the frame loop waited for the writer
    int postRounds = 0;                  ///< post-process rounds, all frames
    size_t samplesPushed = 0;            ///< samples moved by collision projection, all frames
    double peakRssMb = 0;
    int postNotConverged = 0;
};

/// Writes frames on a thread of its own, so that frame N is written while frame N+1 is computed.
/// At most `capacity` frames wait in the queue (plus the one being written), so memory stays
/// bounded by a couple of frames. The first exception the sink throws is kept; the next push()
/// or finish() rethrows it, and later frames are dropped. Destroying the object without
/// finish() (an error or a cancel in the caller) stops the thread after the frame in progress
/// and drops the rest; the caller then discards its output (CurveCacheWriter does so when it is
/// destroyed unfinished), so a partial output is never left behind.
class FrameWriterThread {
public:
    struct Frame {
        std::vector<Vec3f> positions;   ///< [points] scene units
        std::vector<Vec3f> velocities;  ///< [points] units/s, or empty (the writer derives them)
    };
    /// Called on the writer thread, one frame at a time, in push order.
    using Sink = std::function<void(const Frame&)>;

    explicit FrameWriterThread(Sink sink, size_t capacity = 1);
    FrameWriterThread(const FrameWriterThread&) = delete;
    FrameWriterThread& operator=(const FrameWriterThread&) = delete;
    ~FrameWriterThread();

    /// Queues a frame; blocks while the queue is full. Rethrows the sink's first error.
    void push(Frame frame);
    /// Waits until every queued frame is written and stops the thread. Rethrows the sink's
    /// first error. Idempotent.
    void finish();
    /// Frames the sink has completed.
    int framesWritten() const;
    /// Wall time spent inside the sink (ms) and time push() spent blocked on a full queue (ms).
    double sinkMs() const;
    double waitMs() const;

private:
    void run();
    void rethrowIfFailed();  // mMutex held

    Sink mSink;
    size_t mCapacity;
    mutable std::mutex mMutex;
    std::condition_variable mHasWork, mHasRoom;
    std::deque<Frame> mQueue;
    bool mClosing = false, mStop = false, mBusy = false, mJoined = false;
    std::exception_ptr mError;
    int mWritten = 0;
    double mSinkMs = 0, mWaitMs = 0;
    std::thread mThread;
};

BakeResult runBake(const BakeJob& job, const GlobalOptions& g, CliProgress& progress);

}  // namespace hairsr::cli
