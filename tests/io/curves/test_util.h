// SPDX-License-Identifier: GPL-3.0-or-later
// Helpers for the curve-format tests: a per-test temporary directory, byte-level file access,
// random strands, and the path of the shared Sintel groom.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "core/strand/strand_set.h"

namespace hairsr::test {

namespace fs = std::filesystem;

class TempDirTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        mDir = fs::temp_directory_path() /
               ("hairsr_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
                std::to_string(::getpid()));
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(mDir, ec);
    }
    fs::path path(const std::string& name) const { return mDir / name; }
    fs::path mDir;
};

inline std::vector<char> readBytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

inline void writeBytes(const fs::path& p, const std::vector<char>& b) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(b.data(), std::streamsize(b.size()));
}

template <typename T>
void poke(std::vector<char>& b, size_t offset, T v) {
    ASSERT_LE(offset + sizeof v, b.size());
    std::memcpy(b.data() + offset, &v, sizeof v);
}

/// Random strands: `minPts`..`maxPts` points each (a random walk from a root on a sphere).
inline StrandSet randomStrands(std::mt19937& rng, size_t strands, uint32_t minPts,
                               uint32_t maxPts, bool widths, bool uvs = false) {
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::uniform_int_distribution<uint32_t> count(minPts, maxPts);
    StrandSet s;
    for (size_t i = 0; i < strands; ++i) {
        const uint32_t n = count(rng);
        std::vector<Vec3f> pts(n);
        std::vector<float> w(n);
        Vec3f p{u(rng) * 10, 20 + u(rng) * 10, u(rng) * 10};
        for (uint32_t k = 0; k < n; ++k) {
            pts[k] = p;
            w[k] = 0.01f + 0.5f * (u(rng) + 1.0f);
            p += Vec3f{u(rng), -1.0f + 0.3f * u(rng), u(rng)} * 0.7f;
        }
        s.addStrand(pts.data(), n, widths ? w.data() : nullptr);
        if (uvs) s.rootUVs.push_back({0.5f * (u(rng) + 1), 0.5f * (u(rng) + 1)});
    }
    return s;
}

/// The Sintel groom and bust shipped with examples/02_sintel (see its NOTICE.md).
inline fs::path sintelDir() { return fs::path(HAIRSR_SOURCE_DIR) / "examples" / "02_sintel"; }

}  // namespace hairsr::test
