// SPDX-License-Identifier: GPL-3.0-or-later
// Shared bits of the io/alembic tests: fixture paths, per-test scratch folders, the values of
// the Alembic reference cache parsed from its reader dump (ref_curves_hdf5.read.txt), and a
// dump of what CurveCacheReader sees in that dump's format.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <vector>

#include "core/base/vec.h"
#include "io/alembic/curve_cache.h"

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

inline std::string num(double v) {
    std::ostringstream o;
    o << std::setprecision(9) << v;
    return o.str();
}
inline std::string point(const Vec3f& p) {
    return "((" + num(p.x) + " " + num(p.y) + " " + num(p.z) + "))";
}
inline int scopeCode(const std::string& s) {
    const char* k[] = {"con", "uni", "var", "vtx", "fvr"};
    for (int i = 0; i < 5; ++i)
        if (s == k[i]) return i;
    return -1;
}

/// Prints what the reader sees in the format of ref_curves_hdf5.read.txt.
inline std::vector<std::string> dump(const CurveCacheReader& r) {
    const CurveCacheInfo& in = r.info();
    std::vector<std::string> out;
    out.push_back(std::string("core=") + (in.format == CacheFormat::Ogawa ? "Ogawa" : "HDF5") + " app='" + in.application +
                  "' numTimeSamplings=" + std::to_string(in.timeSamplings + 1));
    out.push_back(" ts1 tpc=" + num(1.0 / in.fps) + " start=" + num(in.startTime) +
                  " maxSamples=" + std::to_string(in.maxSamples.at(1)));
    out.push_back(" archiveRange=" + num(in.startTime) + ".." +
                  num(in.startTime + (in.frames - 1) / in.fps));
    out.push_back("curves " + in.curvesPath + " numSamples=" + std::to_string(in.frames));
    for (int j = 0; j < in.frames; ++j) {
        std::string nv;
        for (size_t c = 0; c < in.nVertices.size(); ++c)
            nv += (c ? "," : "") + std::to_string(in.nVertices[c]);
        Box3d b = r.bounds(j);
        out.push_back(" sample " + std::to_string(j) + " t=" + num(r.sampleTime(j)) +
                      " type=" + std::to_string(in.curveType) + " wrap=" + std::to_string(in.wrap) +
                      " basis=" + std::to_string(in.basis) +
                      " nCurves=" + std::to_string(in.nVertices.size()) + " nVerts=[" + nv +
                      "] bounds=(" + num(b.min.x) + " " + num(b.min.y) + " " + num(b.min.z) +
                      ")..(" + num(b.max.x) + " " + num(b.max.y) + " " + num(b.max.z) + ")");
        std::vector<Vec3f> p, v;
        r.readPositions(j, p);
        std::string line = "  P(" + std::to_string(p.size()) + "):";
        for (auto& q : p) line += " " + point(q);
        out.push_back(line);
        auto w = r.widths();
        line = "  width(" + std::to_string(w.size()) + ",scope=" +
               std::to_string(scopeCode(in.widthScope)) + "):";
        for (float x : w) line += " " + num(x);
        out.push_back(line);
        r.readVelocities(j, v);
        out.push_back("  vel(" + std::to_string(v.size()) + "): first=" + point(v.at(0)));
    }
    return out;
}

/// Lines of an Alembic reader dump (read.txt) as the reader above prints them: without the
/// xform line and time sampling 0, and the curves line without its topology field.
inline std::vector<std::string> comparableRefLines(const std::vector<std::string>& ref) {
    std::vector<std::string> want;
    for (std::string l : ref) {
        if (l.rfind("xform ", 0) == 0 || l.rfind(" ts0 ", 0) == 0) continue;
        if (l.rfind("curves ", 0) == 0) l = l.substr(0, l.find(" topology="));
        want.push_back(l);
    }
    return want;
}

inline std::vector<std::string> readLines(const std::filesystem::path& file) {
    std::ifstream in(file);
    std::vector<std::string> out;
    std::string line;
    while (std::getline(in, line)) out.push_back(line);
    return out;
}

inline std::vector<uint8_t> readBytes(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline void writeBytes(const std::filesystem::path& file, const std::vector<uint8_t>& b) {
    std::ofstream(file, std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(b.data()), std::streamsize(b.size()));
}

}  // namespace hairsr::test
