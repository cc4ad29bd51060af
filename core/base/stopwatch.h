// SPDX-License-Identifier: GPL-3.0-or-later
// Wall-clock stopwatch for stage times (--stats, benchmarks).
#pragma once

#include <chrono>

namespace hairsr {

class Stopwatch {
public:
    Stopwatch() : mStart(std::chrono::steady_clock::now()) {}
    /// Milliseconds since construction or the last restart().
    double ms() const {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - mStart).count();
    }
    void restart() { mStart = std::chrono::steady_clock::now(); }

private:
    std::chrono::steady_clock::time_point mStart;
};

}  // namespace hairsr
