// SPDX-License-Identifier: GPL-3.0-or-later
#include "job/frame_writer.h"

#include <algorithm>
#include <chrono>
#include <utility>

#if defined(__linux__)
#include <pthread.h>
#endif

#include "core/base/error.h"

namespace hairsr {

namespace {
constexpr size_t kSpareBuffers = 2;
}  // namespace

FrameWriterThread::FrameWriterThread(Sink sink, size_t capacity)
    : mSink(std::move(sink)), mCapacity(std::max<size_t>(1, capacity)) {
    mThread = std::thread([this] {
#if defined(__linux__)
        // Named, so that profilers and `top -H` tell the writer from the compute threads.
        pthread_setname_np(pthread_self(), "hairsr-writer");
#endif
        run();
    });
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
            // The written frame's buffers back to the pool, up to what one frame in the making
            // takes (its positions, its velocities); the rest are freed with `f`.
            for (std::vector<Vec3f>* b : {&f.positions, &f.velocities})
                if (b->capacity() > 0 && mSpare.size() < kSpareBuffers) mSpare.push_back(std::move(*b));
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

std::vector<Vec3f> FrameWriterThread::spareBuffer() {
    std::lock_guard<std::mutex> lock(mMutex);
    if (mSpare.empty()) return {};
    std::vector<Vec3f> b = std::move(mSpare.back());
    mSpare.pop_back();
    return b;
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

}  // namespace hairsr
