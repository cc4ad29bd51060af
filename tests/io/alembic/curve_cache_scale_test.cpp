// SPDX-License-Identifier: GPL-3.0-or-later
// Size limits of the curve cache: 100k strands x 32 points, more than 9999 samples, and a
// writer whose memory does not grow with the number of frames.
#include <gtest/gtest.h>

#include <fstream>

#include "io/alembic/curve_cache.h"
#include "tests/io/alembic/h5_walk.h"
#include "tests/io/alembic/test_util.h"

namespace hairsr {
namespace {

using test::ScratchDir;

/// Resident set size of this process in bytes (Linux), 0 when unknown.
size_t residentBytes() {
    std::ifstream in("/proc/self/statm");
    size_t pages = 0, resident = 0;
    in >> pages >> resident;
    return resident * 4096;
}

TEST(CurveCacheScale, HundredThousandStrandsOf32Points) {
    ScratchDir dir;
    const size_t strands = 100000, n = 32, points = strands * n;
    std::vector<Vec3f> p(points);
    {
        CurveCacheWriter w(dir / "big.abc", std::vector<int32_t>(strands, int32_t(n)),
                           std::vector<float>(points, 1e-4f), {});
        for (int j = 0; j < 3; ++j) {
            for (size_t i = 0; i < points; ++i)
                p[i] = Vec3f(float(i / n), float(i % n) * 0.01f, float(j));
            w.writeFrame(p.data());
        }
        w.finish();
    }
    CurveCacheReader r(dir / "big.abc");
    ASSERT_EQ(r.info().frames, 3);
    ASSERT_EQ(r.info().pointCount(), points);
    std::vector<Vec3f> q, v;
    r.readPositions(2, q);
    EXPECT_EQ(q, p);
    r.readVelocities(2, v);
    EXPECT_EQ(v[points - 1], Vec3f(0, 0, 24));
    r.readVelocities(0, v);
    EXPECT_EQ(v[points - 1], Vec3f(0, 0, 0));
    EXPECT_EQ(r.bounds(1).max.x, double(strands - 1));
    EXPECT_EQ(r.frame(0).strandCount(), strands);
}

TEST(CurveCacheScale, SampleNamesPast9999UseMoreDigits) {
    ScratchDir dir;
    const int frames = 10002;
    std::vector<Vec3f> p(2), still(2, Vec3f(0, 0, 1));
    {
        CurveCacheWriter w(dir / "long.abc", {2}, {}, {});
        for (int j = 0; j < frames; ++j) {
            p[0] = Vec3f(float(j), 0, 0);
            p[1] = Vec3f(float(j), 1, 0);
            w.writeFrame(p.data(), still.data());
        }
        w.finish();
    }
    const std::string f = (dir / "long.abc").string();
    EXPECT_TRUE(test::sameObject(f, "/ABC/hair/dense/.prop/.geom/P.smpi/10001",
                                 "/ABC/hair/dense/.prop/.geom/P.smpi/10001"));
    EXPECT_TRUE(test::sameObject(f, "/ABC/hair/dense/.prop/.geom/P.smpi/9999",
                                 "/ABC/hair/dense/.prop/.geom/P.smpi/9999"));
    EXPECT_FALSE(test::sameObject(f, "/ABC/hair/dense/.prop/.geom/P.smpi/09999",
                                  "/ABC/hair/dense/.prop/.geom/P.smpi/09999"));
    CurveCacheReader r(f);
    ASSERT_EQ(r.info().frames, frames);
    std::vector<Vec3f> q;
    for (int j : {0, 1, 9999, 10000, 10001}) {
        r.readPositions(j, q);
        EXPECT_EQ(q[1], Vec3f(float(j), 1, 0)) << j;
        EXPECT_EQ(r.bounds(j).min.x, double(j)) << j;
    }
    EXPECT_EQ(r.info().maxSamples.at(1), frames);
}

TEST(CurveCacheScale, WriterMemoryDoesNotGrowWithFrames) {
    // 200 frames of 20k x 16 points cycling through 4 poses: the file stays small (repeats
    // become hard links), and neither the writer's buffers nor the process grow per frame.
    ScratchDir dir;
    const size_t strands = 20000, n = 16, points = strands * n;
    std::vector<std::vector<Vec3f>> poses(4, std::vector<Vec3f>(points));
    for (int k = 0; k < 4; ++k)
        for (size_t i = 0; i < points; ++i)
            poses[size_t(k)][i] = Vec3f(float(i / n), float(i % n), float(k * k));
    CurveCacheWriter w(dir / "mem.abc", std::vector<int32_t>(strands, int32_t(n)), {}, {});
    size_t buffersAt10 = 0, rssAt10 = 0;
    for (int j = 0; j < 200; ++j) {
        w.writeFrame(poses[size_t(j % 4)].data());
        if (j == 10) {
            buffersAt10 = w.bufferedBytes();
            rssAt10 = residentBytes();
        }
    }
    EXPECT_EQ(w.bufferedBytes(), buffersAt10);
    EXPECT_LE(w.bufferedBytes(), 2 * points * sizeof(Vec3f));
    // 190 frames of P alone are 730 MB; holding them would show
    const size_t rss = residentBytes();
    if (rss > 0 && rssAt10 > 0) EXPECT_LT(rss, rssAt10 + (64u << 20));
    w.finish();
    EXPECT_LT(std::filesystem::file_size(dir / "mem.abc"), 16u * points * sizeof(Vec3f));
    CurveCacheReader r(dir / "mem.abc");
    std::vector<Vec3f> q;
    r.readPositions(199, q);
    EXPECT_EQ(q, poses[3]);
}

}  // namespace
}  // namespace hairsr
