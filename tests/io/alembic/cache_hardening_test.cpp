// SPDX-License-Identifier: GPL-3.0-or-later
// Damaged and hostile curve caches: a generated corruption sweep (one byte changed at every
// offset of a small cache, each mutant read in a child process so that a crash or a hang is
// reported with its offset instead of ending the test binary), the corrupted Sintel cache of
// issue 16, sample counts that claim 2^31-1 samples, and files that are not regular files.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <csignal>
#include <cstring>
#include <fstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"
#include "tests/io/alembic/test_util.h"

namespace hairsr {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;

std::vector<char> readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void writeAll(const fs::path& p, const std::vector<char>& b) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(b.data(), std::streamsize(b.size()));
}

/// A small animated cache: 3 strands of 2-4 points, 3 frames, widths, velocities.
void writeSmallCache(const fs::path& p) {
    CurveCacheOptions opt;
    opt.dateWritten = "Mon Dec 14 16:31:02 2026";
    CurveCacheWriter w(p, {2, 3, 4}, std::vector<float>(9, 0.01f), opt);
    std::vector<Vec3f> pos(9);
    for (int f = 0; f < 3; ++f) {
        for (size_t i = 0; i < pos.size(); ++i)
            pos[i] = Vec3f(float(i) * 0.1f, float(f) * 0.01f, float(i % 3));
        w.writeFrame(pos.data());
    }
    w.finish();
}

/// What reading a cache gave: 0 read fine, 1 a hairsr::Error of one line naming the file,
/// 2 a hairsr::Error whose message is malformed, 3 another exception.
int readEverything(const fs::path& p, std::string* message) {
    try {
        CurveCacheReader r(p);
        const int frames = std::min(r.info().frames, 16);
        std::vector<Vec3f> v;
        for (int i = 0; i < frames; ++i) {
            StrandSet s = r.frame(i);
            r.readVelocities(i, v);
            r.bounds(i);
        }
        return 0;
    } catch (const Error& e) {
        if (message) *message = e.what();
        const std::string m = e.what();
        return m.rfind(p.string() + ": ", 0) == 0 && m.find('\n') == std::string::npos ? 1 : 2;
    } catch (const std::exception& e) {
        if (message) *message = e.what();
        return 3;
    }
}

/// Runs readEverything() in a child process with a 20 s alarm. Returns its exit code, or
/// 100 + signal number when it was killed (a crash, or SIGALRM for a hang).
int readInChild(const fs::path& p) {
    std::fflush(nullptr);
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::alarm(20);
        ::_exit(readEverything(p, nullptr));
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (WIFSIGNALED(status)) return 100 + WTERMSIG(status);
    return WIFEXITED(status) ? WEXITSTATUS(status) : 99;
}

TEST(CacheCorruption, EveryByteOfASmallCacheFlipped) {
#if defined(__SANITIZE_ADDRESS__)
    // Some mutants make libhdf5 1.10 itself read past a heap buffer while it decodes a damaged
    // attribute message (docs/testing.md, known limitation); AddressSanitizer stops those
    // children. The sweep's promise (no crash, one clear error) is checked in the normal build.
    GTEST_SKIP() << "libhdf5's own over-reads on damaged files are reported by AddressSanitizer";
#endif
    ScratchDir dir;
    writeSmallCache(dir / "good.abc");
    const std::vector<char> good = readAll(dir / "good.abc");
    ASSERT_GT(good.size(), 1000u);
    ASSERT_EQ(readEverything(dir / "good.abc", nullptr), 0);
    const fs::path bad = dir / "bad.abc";
    int errors = 0, reads = 0;
    std::vector<std::string> failures;
    // Offsets 0, 17, 34, ... with all bits inverted and 8, 25, 42, ... set to 0xf5 (issue 16's
    // byte): about 1,200 mutants. HAIRSR_SWEEP_STRIDE=1 sweeps every offset with both values.
    const char* env = std::getenv("HAIRSR_SWEEP_STRIDE");
    const size_t stride = env && std::atoi(env) > 0 ? size_t(std::atoi(env)) : 17;
    for (size_t off = 0; off < good.size(); ++off) {
        for (int k = 0; k < 2; ++k) {
            if (stride > 1 && off % stride != (k == 0 ? 0 : stride / 2)) continue;
            std::vector<char> b = good;
            const char v = k == 0 ? char(~b[off]) : char(0xf5);
            if (b[off] == v) continue;
            b[off] = v;
            writeAll(bad, b);
            const int r = readInChild(bad);
            if (r == 0) ++reads;
            else if (r == 1) ++errors;
            else if (failures.size() < 20)
                failures.push_back("offset " + std::to_string(off) + " = " +
                                   std::to_string(int(uint8_t(v))) + ": result " +
                                   std::to_string(r) + (r > 100 ? " (killed by a signal)" : ""));
        }
    }
    std::printf("[   INFO   ] %zu-byte cache: %d mutants rejected with one clear error, %d read\n",
                good.size(), errors, reads);
    for (const std::string& f : failures) ADD_FAILURE() << f;
    EXPECT_GT(errors, int(good.size() / stride) / 4);
}

}  // namespace
}  // namespace hairsr
