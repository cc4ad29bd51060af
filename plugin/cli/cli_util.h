// SPDX-License-Identifier: GPL-3.0-or-later
// Small helpers shared by the command-line tools.
#pragma once

#include <chrono>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

namespace hairsr::cli {

/// Parses "A-B" or "A" into an inclusive frame range; throws std::invalid_argument.
std::pair<int, int> parseFrameRange(const std::string& s);

/// Wall-clock stopwatch for --stats.
class Stopwatch {
public:
    Stopwatch() : mStart(std::chrono::steady_clock::now()) {}
    double ms() const {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - mStart).count();
    }
    void restart() { mStart = std::chrono::steady_clock::now(); }

private:
    std::chrono::steady_clock::time_point mStart;
};

/// Peak resident set size of this process, MiB (from /proc/self/status VmHWM).
double peakRssMb();

/// One "--stats" table printed to stderr: rows of (name, milliseconds or count, unit).
struct StatsTable {
    std::vector<std::tuple<std::string, double, std::string>> rows;
    void add(const std::string& name, double value, const std::string& unit) { rows.emplace_back(name, value, unit); }
    void print(const char* title) const;
};

}  // namespace hairsr::cli
