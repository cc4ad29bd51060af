// SPDX-License-Identifier: GPL-3.0-or-later
// The bake's writer thread: frame N is written while frame N+1 is computed.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "core/base/vec.h"

namespace hairsr {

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
        int frame = 0;                  ///< scene frame number
        std::vector<Vec3f> positions;   ///< [points] scene units
        std::vector<Vec3f> velocities;  ///< [points] units/s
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
    /// A buffer of a frame already written (its positions or its velocities), for the next frame
    /// to fill; its size and contents are those of that frame. Empty when none is free. Reusing
    /// it spares the allocation, the page faults and the zeroing of a new buffer of tens of
    /// megabytes: after the first frames, a bake allocates no frame buffer.
    std::vector<Vec3f> spareBuffer();

private:
    void run();
    void rethrowIfFailed();  // mMutex held

    Sink mSink;
    size_t mCapacity;
    mutable std::mutex mMutex;
    std::condition_variable mHasWork, mHasRoom;
    std::deque<Frame> mQueue;
    std::vector<std::vector<Vec3f>> mSpare;  // buffers of written frames (at most kSpareBuffers)
    bool mClosing = false, mStop = false, mBusy = false, mJoined = false;
    std::exception_ptr mError;
    int mWritten = 0;
    double mSinkMs = 0, mWaitMs = 0;
    std::thread mThread;
};

}  // namespace hairsr
