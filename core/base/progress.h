// SPDX-License-Identifier: GPL-3.0-or-later
// Progress, cancellation and warnings: the one channel through which long library operations
// talk to whoever runs them (a CLI progress bar, JSON lines for the Blender add-on, a farm log).
// The library polls `Progress::cancelled()` between units of work and reports through
// `Progress::report()`; warnings go to `Progress::warn()`, which counts repeats instead of
// flooding. The default implementation is silent and never cancels.
#pragma once

#include <atomic>
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace hairsr {

class Progress {
public:
    virtual ~Progress() = default;

    /// `stage` names the work ("sim", "write", "upres"); `done` of `total` units (frames,
    /// strands) are finished. Called from the thread that drives the operation.
    virtual void report(const std::string& stage, int64_t done, int64_t total) {}

    /// An informational line for whoever watches the run (a log line of a benchmark, say).
    /// The default drops it; tools print it or not depending on their verbosity.
    virtual void info(const std::string& line) {}

    /// Polled by long operations; returning true makes them throw hairsr::Cancelled.
    virtual bool cancelled() const { return mCancel.load(std::memory_order_relaxed); }

    /// Ask the running operation to stop at its next check (thread-safe, signal-safe).
    void requestCancel() { mCancel.store(true, std::memory_order_relaxed); }

    /// A warning. Identical messages are counted; `onWarning` sees each message the first
    /// time and then at counts 10, 100, 1000, ...
    void warn(const std::string& message);

    /// Every distinct warning with the number of times it was raised.
    std::map<std::string, int64_t> warnings() const;

protected:
    virtual void onWarning(const std::string& message, int64_t count) {}

private:
    std::atomic<bool> mCancel{false};
    mutable std::mutex mMutex;
    std::map<std::string, int64_t> mWarnings;
};

/// Throws hairsr::Cancelled when `progress` is non-null and asks to cancel.
void checkCancelled(const Progress* progress);

/// Reports through `progress` when it is non-null.
inline void reportProgress(Progress* progress, const std::string& stage, int64_t done,
                           int64_t total) {
    if (progress) progress->report(stage, done, total);
}

}  // namespace hairsr
