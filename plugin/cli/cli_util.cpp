// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/cli_util.h"

#include <cstdio>
#include <fstream>

namespace hairsr::cli {

double peakRssMb() {
    std::ifstream in("/proc/self/status");
    std::string line;
    while (std::getline(in, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;
    return 0;
}

void StatsTable::print(const char* title) const {
    std::fprintf(stderr, "%s\n", title);
    for (const auto& [name, value, unit] : rows)
        std::fprintf(stderr, "  %-28s %12.3f %s\n", name.c_str(), value, unit.c_str());
}

}  // namespace hairsr::cli
