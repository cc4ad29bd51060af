// SPDX-License-Identifier: GPL-3.0-or-later
// Small helpers shared by the command-line tools.
#pragma once

#include <string>
#include <tuple>
#include <vector>

#include "core/base/stopwatch.h"

namespace hairsr::cli {

/// Peak resident set size of this process, MiB (from /proc/self/status VmHWM).
double peakRssMb();

/// One "--stats" table printed to stderr: rows of (name, milliseconds or count, unit).
struct StatsTable {
    std::vector<std::tuple<std::string, double, std::string>> rows;
    void add(const std::string& name, double value, const std::string& unit) { rows.emplace_back(name, value, unit); }
    void print(const char* title) const;
};

}  // namespace hairsr::cli
