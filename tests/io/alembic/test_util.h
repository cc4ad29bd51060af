// SPDX-License-Identifier: GPL-3.0-or-later
// Shared bits of the io/alembic tests: fixture paths, per-test scratch folders, and the
// values of the Alembic reference cache parsed from its reader dump (ref_curves_hdf5.read.txt).
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/base/vec.h"

namespace hairsr::test {

inline std::filesystem::path fixture(const std::string& name) {
    return std::filesystem::path(HAIRSR_TEST_DATA) / "alembic" / name;
}

/// An empty folder for the running test under the build tree, removed by the destructor.
struct ScratchDir {
    std::filesystem::path path;
    ScratchDir() {
        const auto* t = ::testing::UnitTest::GetInstance()->current_test_info();
        path = std::filesystem::path(HAIRSR_BINARY_DIR) / "tests" / "scratch_alembic" /
               (std::string(t->test_suite_name()) + "." + t->name());
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::filesystem::path operator/(const std::string& n) const { return path / n; }
    size_t entries() const {
        size_t n = 0;
        for ([[maybe_unused]] auto& e : std::filesystem::directory_iterator(path)) ++n;
        return n;
    }
};

/// The data of ref_curves_hdf5.abc as its Alembic reader printed it.
struct RefCurves {
    std::vector<std::vector<Vec3f>> positions;  // [frames][points]
    std::vector<float> widths;                  // [points]
    Vec3f velocity;                             // the same for every point and frame
    std::vector<std::string> lines;             // the dump, line by line
};

inline std::vector<Vec3f> parsePoints(const std::string& text) {
    std::vector<Vec3f> out;
    size_t pos = 0;
    while ((pos = text.find("((", pos)) != std::string::npos) {
        pos += 2;
        std::istringstream in(text.substr(pos, text.find("))", pos) - pos));
        std::string a, b, c;
        in >> a >> b >> c;
        out.emplace_back(std::strtof(a.c_str(), nullptr), std::strtof(b.c_str(), nullptr),
                         std::strtof(c.c_str(), nullptr));
    }
    return out;
}

inline RefCurves loadRefCurves() {
    RefCurves r;
    std::ifstream in(fixture("ref_curves_hdf5.read.txt"));
    std::string line;
    while (std::getline(in, line)) {
        r.lines.push_back(line);
        if (line.rfind("  P(", 0) == 0) {
            r.positions.push_back(parsePoints(line.substr(line.find(':'))));
        } else if (line.rfind("  width(", 0) == 0 && r.widths.empty()) {
            std::istringstream w(line.substr(line.find(':') + 1));
            std::string v;
            while (w >> v) r.widths.push_back(std::strtof(v.c_str(), nullptr));
        } else if (line.rfind("  vel(", 0) == 0) {
            r.velocity = parsePoints(line).at(0);
        }
    }
    return r;
}

}  // namespace hairsr::test
