// SPDX-License-Identifier: GPL-3.0-or-later
#include "plugin/cli/cli_util.h"

#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace hairsr::cli {

std::pair<int, int> parseFrameRange(const std::string& s) {
    auto number = [&](const std::string& t) {
        size_t used = 0;
        int v = 0;
        try {
            v = std::stoi(t, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (t.empty() || used != t.size())
            throw std::invalid_argument("--frames must be A-B or A (integers), not '" + s + "'");
        return v;
    };
    const size_t dash = s.find('-', 1);  // allow a leading minus sign on A
    if (dash == std::string::npos) {
        int a = number(s);
        return {a, a};
    }
    int a = number(s.substr(0, dash)), b = number(s.substr(dash + 1));
    if (b < a) throw std::invalid_argument("--frames " + s + ": the last frame comes before the first");
    return {a, b};
}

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
