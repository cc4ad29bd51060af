// SPDX-License-Identifier: GPL-3.0-or-later
// Damaged and hostile Ogawa files: truncations, mutations (through the fuzz harness of
// tests/fuzz/fuzz_ogawa.cpp), huge counts, cycles in the object graph, unfinished files and
// things that are not regular files all end in a clean hairsr::Error naming the file.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstring>
#include <random>

#include "core/base/error.h"
#include "io/alembic/curve_cache.h"
#include "io/alembic/ogawa_file.h"
#include "tests/io/alembic/test_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace hairsr {
namespace {

using test::fixture;
using test::ScratchDir;

/// Reads `bytes` as an Ogawa cache and every sample; returns the message of the hairsr::Error
/// it ends with ("" when it reads).
std::string readAll(const std::vector<uint8_t>& bytes) {
    try {
        auto r = CurveCacheReader::fromOgawaBytes("bytes.abc", bytes);
        std::vector<Vec3f> p;
        for (int j = 0; j < r->info().frames; ++j) {
            r->readPositions(j, p);
            r->readVelocities(j, p);
            r->bounds(j);
        }
        r->widths();
        r->frame(0);
        return "";
    } catch (const Error& e) {
        return e.what();
    }
}

TEST(OgawaCorrupt, EveryTruncationIsACleanError) {
    const auto good = test::readBytes(fixture("ref_curves_ogawa.abc"));
    ASSERT_EQ(readAll(good), "");
    for (size_t cut = 0; cut < good.size(); cut += 7) {
        const std::string m = readAll(std::vector<uint8_t>(good.begin(), good.begin() + long(cut)));
        EXPECT_NE(m, "") << "a file cut to " << cut << " bytes read without error";
        EXPECT_NE(m.find("bytes.abc"), std::string::npos) << m;
    }
}

TEST(OgawaCorrupt, MutantsOfRealFilesNeverCrashTheFuzzHarness) {
    std::mt19937 rng(2024);
    const uint64_t extremes[] = {0,          1,          7,           0xffffffffull,
                                 1ull << 40, 1ull << 62, ~0ull >> 1,  ~0ull,
                                 0x8000000000000000ull, 0x8000000000000010ull};
    int rounds = 0;
    for (const char* name : {"ref_curves_ogawa_12f.abc", "ref_patterns_ogawa.abc",
                             "ref_xforms_ogawa.abc", "ref_tskinds_ogawa.abc"}) {
        const auto good = test::readBytes(fixture(name));
        for (int r = 0; r < 300; ++r, ++rounds) {
            std::vector<uint8_t> b = good;
            std::uniform_int_distribution<size_t> at(0, b.size() - 1);
            switch (rng() % 4) {
                case 0:
                    for (int k = 1 + int(rng() % 4); k > 0; --k) b[at(rng)] ^= uint8_t(1 << (rng() % 8));
                    break;
                case 1: {  // an extreme 64-bit word where references and sizes live
                    const size_t off = at(rng) & ~size_t(7);
                    if (off + 8 <= b.size()) {
                        const uint64_t v = extremes[rng() % (sizeof extremes / 8)];
                        std::memcpy(b.data() + off, &v, 8);
                    }
                    break;
                }
                case 2: b.resize(at(rng)); break;
                default: {
                    const size_t a = at(rng), n = std::min<size_t>(1 + rng() % 32, b.size() - a);
                    for (size_t i = 0; i < n; ++i) b[a + i] = uint8_t(rng());
                }
            }
            // The harness itself: it must return (hairsr errors are swallowed inside).
            EXPECT_EQ(LLVMFuzzerTestOneInput(b.data(), b.size()), 0) << name << " round " << r;
        }
    }
    EXPECT_EQ(rounds, 1200);
    // The seed corpus reads cleanly through the harness too.
    for (const auto& e : std::filesystem::directory_iterator(
             std::filesystem::path(HAIRSR_SOURCE_DIR) / "tests/fuzz/corpus/ogawa")) {
        const auto b = test::readBytes(e.path());
        EXPECT_EQ(LLVMFuzzerTestOneInput(b.data(), b.size()), 0) << e.path();
    }
}

/// Little helpers to hand-build hostile archives with the container writer.
struct Builder {
    std::filesystem::path file;
    abc::ogawa::Writer w;
    explicit Builder(std::filesystem::path f) : file(std::move(f)), w(file) {}
    uint64_t data(const std::string& s) { return w.addData(s.data(), s.size()); }
    uint64_t int32(int32_t v) { return w.addData(&v, 4); }
    /// Object headers: each child named `names[i]` with inline metadata `meta`, + 32 hash bytes.
    uint64_t headers(const std::vector<std::string>& names, const std::string& meta) {
        std::string b;
        for (const auto& n : names) {
            const uint32_t len = uint32_t(n.size()), mlen = uint32_t(meta.size());
            b.append(reinterpret_cast<const char*>(&len), 4);
            b += n;
            b += char(0xff);
            b.append(reinterpret_cast<const char*>(&mlen), 4);
            b += meta;
        }
        b.append(32, '\0');
        return data(b);
    }
    /// The standard root with `top` as the top object and one identity time sampling.
    void finish(uint64_t top) {
        std::string ts(4 + 8 + 4 + 8, '\0');
        const double one = 1.0;
        const uint32_t n = 1;
        std::memcpy(&ts[4], &one, 8);
        std::memcpy(&ts[12], &n, 4);
        const uint64_t root = w.addGroup({int32(0), int32(10812), top, data(""), data(ts), data("")});
        w.finish(root);
    }
};

std::string errorOf(const std::filesystem::path& f) {
    try {
        CurveCacheReader r(f);
        return "";
    } catch (const Error& e) {
        return e.what();
    }
}

TEST(OgawaCorrupt, HostileStructuresAreRefusedQuickly) {
    ScratchDir dir;
    {  // an object that is its own child, twice: an infinite tree, cut by the visit budget
        Builder b(dir / "cycle.abc");
        const uint64_t hdr = b.headers({"a", "b"}, "schema=Nothing");
        const uint64_t self = b.w.size();
        EXPECT_EQ(b.w.addGroup({abc::ogawa::kEmptyGroup, self, self, hdr}), self);
        b.finish(self);
    }
    std::string m = errorOf(dir / "cycle.abc");
    EXPECT_NE(m.find("cycle.abc"), std::string::npos) << m;
    EXPECT_NE(m.find("objects searched"), std::string::npos) << m;
    {  // the same, with 4000-byte names: paths stop growing at the path-length limit
        Builder b(dir / "longnames.abc");
        const uint64_t hdr = b.headers({std::string(4000, 'x'), std::string(4000, 'y')}, "schema=Nothing");
        const uint64_t self = b.w.size();
        b.w.addGroup({abc::ogawa::kEmptyGroup, self, self, hdr});
        b.finish(self);
    }
    m = errorOf(dir / "longnames.abc");
    EXPECT_NE(m.find("no curves object"), std::string::npos) << m.substr(0, 200);
    {  // one child that is its parent: the depth limit ends the walk
        Builder b(dir / "deep.abc");
        const uint64_t hdr = b.headers({"a"}, "schema=Nothing");
        const uint64_t self = b.w.size();
        b.w.addGroup({abc::ogawa::kEmptyGroup, self, hdr});
        b.finish(self);
    }
    m = errorOf(dir / "deep.abc");
    EXPECT_NE(m.find("no curves object"), std::string::npos) << m;
    {  // a group that claims 2^60 children
        Builder b(dir / "count.abc");
        const uint64_t bogus = b.w.size();
        const uint64_t n = 1ull << 60;
        b.w.addData(&n, 8);  // bytes that read as a group count (at the data's size field)
        b.finish(bogus + 8);
    }
    m = errorOf(dir / "count.abc");
    EXPECT_NE(m.find("children, more than the file can hold"), std::string::npos) << m;
    // Not finished by its writer: no frozen byte.
    {
        abc::ogawa::Writer w(dir / "open.abc");
        w.addData("x", 1);
    }
    m = errorOf(dir / "open.abc");
    EXPECT_NE(m.find("not closed by its writer"), std::string::npos) << m;
    // Not regular files.
    std::filesystem::create_directory(dir / "dir.abc");
    EXPECT_THROW(CurveCacheReader{dir / "dir.abc"}, IoError);
    ASSERT_EQ(::mkfifo((dir / "fifo.abc").c_str(), 0600), 0);
    EXPECT_THROW(abc::ogawa::Reader{dir / "fifo.abc"}, IoError);
    EXPECT_THROW(CurveCacheReader{dir / "fifo.abc"}, Error);
}

TEST(OgawaCorrupt, CountsBeyondTheFileAreRefusedBeforeAllocating) {
    // Take a real archive and make nVertices claim 2^30 points per curve: the reader must say
    // so instead of allocating gigabytes.
    ScratchDir dir;
    auto b = test::readBytes(fixture("ref_curves_ogawa.abc"));
    // nVertices [4, 5, 6] sits after its 16-byte key; find it by value.
    const uint8_t want[12] = {4, 0, 0, 0, 5, 0, 0, 0, 6, 0, 0, 0};
    auto it = std::search(b.begin(), b.end(), want, want + 12);
    ASSERT_NE(it, b.end());
    const int32_t huge = 1 << 30;
    std::memcpy(&*it, &huge, 4);
    const std::string m = readAll(b);
    EXPECT_NE(m.find("points, more than the"), std::string::npos) << m;
}

}  // namespace
}  // namespace hairsr
