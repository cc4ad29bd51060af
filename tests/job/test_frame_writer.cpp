// SPDX-License-Identifier: GPL-3.0-or-later
// The bake's writer thread: frames in order, a bounded queue, errors from the writer reach the
// frame loop, and an unfinished cache is never left behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"
#include "job/frame_writer.h"

using namespace hairsr;
namespace fs = std::filesystem;

namespace {
FrameWriterThread::Frame frameOf(float v, size_t points = 4) {
    FrameWriterThread::Frame f;
    f.positions.assign(points, Vec3f(v, 0, 0));
    return f;
}

fs::path freshDir(const std::string& name) {
    const fs::path d = fs::temp_directory_path() / ("hairsr_test_frame_writer_" + name);
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

/// A cache writer of 3 curves x 4 points into `file`, for the writer-thread tests.
CurveCacheWriter smallCache(const fs::path& file) {
    CurveCacheOptions opt;
    opt.dateWritten = "test";
    return CurveCacheWriter(file, std::vector<int32_t>(3, 4), {}, opt);
}
}  // namespace

TEST(FrameWriterThread, WritesEveryFrameInOrder) {
    std::vector<float> seen;
    std::vector<size_t> velocityCounts;
    {
        FrameWriterThread w([&](const FrameWriterThread::Frame& f) {
            seen.push_back(f.positions[0].x);
            velocityCounts.push_back(f.velocities.size());
        });
        for (int i = 0; i < 20; ++i) {
            FrameWriterThread::Frame f = frameOf(float(i));
            if (i == 3) f.velocities.assign(4, Vec3f(1, 2, 3));
            w.push(std::move(f));
        }
        w.finish();
        w.finish();  // idempotent
        EXPECT_EQ(w.framesWritten(), 20);
        EXPECT_THROW(w.push(frameOf(99)), ValueError);  // closed
    }
    ASSERT_EQ(seen.size(), 20u);
    for (int i = 0; i < 20; ++i) EXPECT_EQ(seen[size_t(i)], float(i));
    EXPECT_EQ(velocityCounts[3], 4u);
    EXPECT_EQ(velocityCounts[4], 0u);
}

TEST(FrameWriterThread, QueueIsBounded) {
    // With a slow sink the producer must wait: when the sink starts frame i, at most
    // i + 1 + capacity frames can have been handed over.
    for (size_t capacity : {size_t(1), size_t(2)}) {
        std::atomic<int> pushed{0};
        std::atomic<int> worst{0};
        int index = 0;
        FrameWriterThread w(
            [&](const FrameWriterThread::Frame&) {
                const int ahead = pushed.load() - index;
                if (ahead > worst.load()) worst = ahead;
                ++index;
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
            },
            capacity);
        for (int i = 0; i < 12; ++i) {
            w.push(frameOf(float(i)));
            ++pushed;
        }
        w.finish();
        EXPECT_EQ(w.framesWritten(), 12);
        EXPECT_LE(worst.load(), int(capacity) + 1) << "capacity " << capacity;
        EXPECT_GE(worst.load(), 1);
    }
}

TEST(FrameWriterThread, SinkErrorReachesTheProducerAndLaterFramesAreDropped) {
    std::atomic<int> calls{0};
    FrameWriterThread w([&](const FrameWriterThread::Frame& f) {
        ++calls;
        if (f.positions[0].x == 2.0f) throw IoError("disk full at frame 2");
    });
    bool thrown = false;
    try {
        for (int i = 0; i < 50; ++i) w.push(frameOf(float(i)));
        w.finish();
    } catch (const IoError& e) {
        thrown = true;
        EXPECT_NE(std::string(e.what()).find("disk full"), std::string::npos);
    }
    EXPECT_TRUE(thrown);
    EXPECT_EQ(w.framesWritten(), 2);
    EXPECT_EQ(calls.load(), 3);  // nothing after the failed frame
    EXPECT_THROW(w.finish(), IoError);  // the error stays
}

TEST(FrameWriterThread, DestroyedUnfinishedStopsWithoutWritingTheRest) {
    // Frame 0 is in the sink, held there; frame 1 waits in the queue. Destroying the writer
    // (what an error or a cancel in the frame loop does) must let frame 0 finish, drop frame 1
    // and return. The helper releases frame 0 a while after the destructor has begun (its
    // first step drops the queue).
    std::atomic<int> calls{0};
    std::atomic<bool> started{false}, release{false}, destroying{false};
    std::thread helper;
    {
        FrameWriterThread w([&](const FrameWriterThread::Frame&) {
            ++calls;
            started = true;
            while (!release) std::this_thread::yield();
        });
        w.push(frameOf(0));
        while (!started) std::this_thread::yield();
        w.push(frameOf(1));
        helper = std::thread([&] {
            while (!destroying) std::this_thread::yield();
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
            release = true;
        });
        destroying = true;
    }
    helper.join();
    EXPECT_EQ(calls.load(), 1);
}

TEST(FrameWriterThread, WriterErrorLeavesNoCacheBehind) {
    const fs::path dir = freshDir("error");
    const fs::path out = dir / "dense.abc";
    try {
        CurveCacheWriter cache = smallCache(out);
        int n = 0;
        FrameWriterThread w([&](const FrameWriterThread::Frame& f) {
            if (++n == 3) throw IoError("simulated write failure");
            cache.writeFrame(f.positions.data(), nullptr);
        });
        for (int i = 0; i < 6; ++i) w.push(frameOf(float(i), 12));
        w.finish();
        cache.finish();
        FAIL() << "the writer's error must reach the frame loop";
    } catch (const IoError&) {
    }
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(fs::is_empty(dir)) << "a temporary file was left behind";
    fs::remove_all(dir);
}

TEST(FrameWriterThread, ThroughTheCacheWriterTheFileReadsBack) {
    const fs::path dir = freshDir("ok");
    const fs::path out = dir / "dense.abc";
    {
        CurveCacheWriter cache = smallCache(out);
        FrameWriterThread w([&](const FrameWriterThread::Frame& f) { cache.writeFrame(f.positions.data(), nullptr); });
        for (int i = 0; i < 5; ++i) w.push(frameOf(float(i), 12));
        w.finish();
        cache.finish();
    }
    CurveCacheReader rd(out);
    EXPECT_EQ(rd.info().frames, 5);
    std::vector<Vec3f> p;
    rd.readPositions(4, p);
    ASSERT_EQ(p.size(), 12u);
    EXPECT_EQ(p[0].x, 4.0f);
    fs::remove_all(dir);
}

TEST(FrameWriterThread, WrittenFramesBuffersComeBackForTheNextFrames) {
    // A written frame's positions and velocities are handed back (spareBuffer()), at most two
    // at a time: a bake fills them instead of allocating a buffer per frame.
    FrameWriterThread w([](const FrameWriterThread::Frame&) {});
    EXPECT_TRUE(w.spareBuffer().empty());  // nothing written yet
    std::vector<const Vec3f*> given;
    for (int i = 0; i < 3; ++i) {
        FrameWriterThread::Frame f = frameOf(float(i), 1000);
        f.velocities.assign(1000, Vec3f(1, 0, 0));
        given.push_back(f.positions.data());
        given.push_back(f.velocities.data());
        w.push(std::move(f));
    }
    w.finish();
    std::vector<std::vector<Vec3f>> back;
    for (std::vector<Vec3f> b = w.spareBuffer(); !b.empty(); b = w.spareBuffer()) back.push_back(std::move(b));
    ASSERT_EQ(back.size(), 2u);
    for (const auto& b : back) {
        EXPECT_EQ(b.size(), 1000u);  // as the frame left it
        EXPECT_NE(std::find(given.begin(), given.end(), b.data()), given.end()) << "a buffer of a written frame";
    }
    EXPECT_NE(back[0].data(), back[1].data());
}
