// SPDX-License-Identifier: GPL-3.0-or-later
// DirectWriter: large writes around the page cache give the same file as ordinary writes, at
// any offset and length, and fall back to ordinary writes where O_DIRECT is refused. Curve
// caches written either way are the same: byte for byte on Ogawa; on HDF5 but for the
// modification times HDF5 stamps into its object headers (seconds: two writes a second apart
// differ there), so that the same size and the same samples read back are compared.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "io/alembic/curve_cache.h"
#include "io/alembic/direct_write.h"
#include "tests/io/alembic/test_util.h"

using namespace hairsr;
using hairsr::abc::DirectWriter;

namespace {

std::vector<uint8_t> readAll(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

std::vector<uint8_t> randomBytes(size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<uint8_t> b(n);
    for (auto& x : b) x = uint8_t(rng());
    return b;
}

/// Whether the file system holding `dir` lets a file be opened with O_DIRECT.
bool directIoWorks(const std::filesystem::path& dir) {
    const std::string probe = (dir / "probe").string();
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_DIRECT, 0644);
    if (fd >= 0) ::close(fd);
    ::unlink(probe.c_str());
    return fd >= 0;
}

/// A write pattern that an archive writer makes: small headers, large unaligned blocks, a
/// block ending on a page and one starting on it, an earlier range written again.
struct Piece {
    uint64_t offset;
    size_t size;
};
const std::vector<Piece> kPieces = {
    {0, 16},                       // a header
    {16, (3u << 20) + 123},        // a large block at an unaligned offset, unaligned length
    {(3u << 20) + 139, 4096 - 139},  // small, ending on a page
    {4u << 20, (9u << 20) + 4096},   // large, page-aligned at both ends, above the bounce size
    {(13u << 20) + 4096, 5000},      // small, past a hole
    {(14u << 20) + 7, (2u << 20) - 7},  // large, ending on a page
    {8, 8},                        // the header patched at the end
};

void writePieces(const std::filesystem::path& file, bool direct, const std::vector<uint8_t>& data,
                 uint64_t* directBytes) {
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    ASSERT_GE(fd, 0);
    {
        DirectWriter w(fd, direct);
        for (const Piece& p : kPieces)
            ASSERT_TRUE(w.writeAt(data.data() + p.offset, p.size, p.offset)) << std::strerror(errno);
        if (directBytes) *directBytes = w.directBytes();
    }
    ASSERT_EQ(::close(fd), 0);
}

}  // namespace

TEST(DirectWrite, GivesTheFileOrdinaryWritesGive) {
    test::ScratchDir dir;
    const std::vector<uint8_t> data = randomBytes((16u << 20) + 8192, 1);
    uint64_t direct = 0, plain = 0;
    writePieces(dir / "direct.bin", true, data, &direct);
    writePieces(dir / "plain.bin", false, data, &plain);
    const std::vector<uint8_t> a = readAll(dir / "direct.bin"), b = readAll(dir / "plain.bin");
    ASSERT_EQ(a.size(), b.size());
    EXPECT_TRUE(a == b);
    // The expected file: every piece at its offset, zeros in the holes.
    std::vector<uint8_t> expect(a.size(), 0);
    for (const Piece& p : kPieces) std::copy_n(data.begin() + long(p.offset), p.size, expect.begin() + long(p.offset));
    EXPECT_TRUE(a == expect);
    EXPECT_EQ(plain, 0u);
    if (directIoWorks(dir.path)) {
        // The whole pages inside each large piece went around the cache, and nothing else.
        uint64_t pages = 0;
        for (const Piece& p : kPieces)
            if (p.size >= DirectWriter::kMinDirectBytes)
                pages += (p.offset + p.size) / 4096 * 4096 - (p.offset + 4095) / 4096 * 4096;
        EXPECT_EQ(direct, pages);
    } else {
        EXPECT_EQ(direct, 0u);  // refused: ordinary writes, the same file
    }
}

TEST(DirectWrite, FallsBackWhereTheFileSystemRefusesIt) {
    // tmpfs before Linux 6.6 has no O_DIRECT: the writer notices once and writes the ordinary
    // way. (Later kernels accept it there, and the test has nothing to check.)
    struct statfs fs;
    const std::filesystem::path shm = "/dev/shm";
    if (statfs(shm.c_str(), &fs) != 0 || directIoWorks(shm)) GTEST_SKIP() << "no tmpfs without O_DIRECT here";
    const std::filesystem::path file = shm / ("hairsr_direct_write_" + std::to_string(::getpid()));
    const std::vector<uint8_t> data = randomBytes(3u << 20, 2);
    const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    ASSERT_GE(fd, 0);
    {
        DirectWriter w(fd, true);
        EXPECT_TRUE(w.writeAt(data.data(), data.size(), 5));
        EXPECT_FALSE(w.directEnabled());
        EXPECT_EQ(w.directBytes(), 0u);
    }
    ::close(fd);
    std::vector<uint8_t> got = readAll(file);
    std::filesystem::remove(file);
    ASSERT_EQ(got.size(), data.size() + 5);
    EXPECT_TRUE(std::equal(data.begin(), data.end(), got.begin() + 5));
}

TEST(DirectWrite, AFailedWriteReportsErrno) {
    test::ScratchDir dir;
    const std::string name = (dir / "ro.bin").string();
    { std::ofstream(name) << "x"; }
    const int fd = ::open(name.c_str(), O_RDONLY | O_CLOEXEC);
    ASSERT_GE(fd, 0);
    const std::vector<uint8_t> data = randomBytes(2u << 20, 3);
    {
        DirectWriter w(fd, true);
        errno = 0;
        EXPECT_FALSE(w.writeAt(data.data(), data.size(), 0));  // large: no O_DIRECT on a read-only file
        EXPECT_EQ(errno, EBADF);
        errno = 0;
        EXPECT_FALSE(w.writeAt(data.data(), 100, 0));  // small: the ordinary path
        EXPECT_EQ(errno, EBADF);
    }
    ::close(fd);
}

TEST(DirectWrite, CurveCachesAreTheSameEitherWayInBothBackEnds) {
    test::ScratchDir dir;
    // 40000 strands of 4 points: 1.9 MB of positions a frame, above the O_DIRECT threshold.
    const size_t strands = 40000;
    std::vector<int32_t> counts(strands, 4);
    std::vector<Vec3f> p(strands * 4), v(strands * 4);
    for (CacheFormat format : {CacheFormat::Hdf5, CacheFormat::Ogawa}) {
        std::vector<std::vector<uint8_t>> files;
        std::vector<std::vector<Vec3f>> samples;
        for (bool bypass : {true, false}) {
            CurveCacheOptions o;
            o.format = format;
            o.dateWritten = "test";
            o.bypassPageCache = bypass;
            const std::filesystem::path out = dir / (std::string(bypass ? "direct" : "cached") + ".abc");
            {
                CurveCacheWriter w(out, counts, {}, o);
                for (int f = 0; f < 3; ++f) {
                    for (size_t i = 0; i < p.size(); ++i) {
                        p[i] = Vec3f(float(i % 977) * 1e-3f, float(f) + float(i) * 1e-7f, float(i % 13));
                        v[i] = Vec3f(0.0f, float(f), 1e-3f * float(i % 5));
                    }
                    w.writeFrame(p.data(), v.data());
                }
                w.finish();
            }
            files.push_back(readAll(out));
            CurveCacheReader r(out);
            ASSERT_EQ(r.info().frames, 3);
            std::vector<Vec3f> all, back;
            for (int f = 0; f < 3; ++f) {
                r.readPositions(f, back);
                ASSERT_EQ(back.size(), p.size());
                all.insert(all.end(), back.begin(), back.end());
                r.readVelocities(f, back);
                all.insert(all.end(), back.begin(), back.end());
            }
            EXPECT_EQ(all[5 * p.size() - 1].y, p.back().y);  // frame 2's last position
            samples.push_back(std::move(all));
        }
        EXPECT_GT(files[0].size(), size_t(3) * strands * 4 * 24);
        ASSERT_EQ(files[0].size(), files[1].size()) << "format " << int(format);
        EXPECT_TRUE(std::memcmp(samples[0].data(), samples[1].data(), samples[0].size() * sizeof(Vec3f)) == 0);
        if (format == CacheFormat::Ogawa) EXPECT_TRUE(files[0] == files[1]);
    }
}
