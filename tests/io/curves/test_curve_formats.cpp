// SPDX-License-Identifier: GPL-3.0-or-later
// Curve formats: the real Sintel groom, write/read round trips of every format, detection, unit
// scale, and one or more malformed inputs per format (truncated, bad magic, counts that do not
// add up, NaN/Inf, negative and gigabyte counts).
#include <cmath>
#include <limits>

#include "core/base/error.h"
#include "io/curves/curve_formats.h"
#include "io/mesh/mesh_import.h"
#include "tests/io/curves/test_util.h"

namespace hairsr {
namespace {

using test::poke;
using test::readBytes;
using test::writeBytes;
namespace fs = std::filesystem;

class CurveFormats : public test::TempDirTest {};

void expectSamePositions(const StrandSet& a, const StrandSet& b) {
    ASSERT_EQ(a.strandCount(), b.strandCount());
    ASSERT_EQ(a.pointCounts(), b.pointCounts());
    for (size_t i = 0; i < a.pointCount(); ++i) ASSERT_EQ(a.positions[i], b.positions[i]) << i;
}

/// Like expectSamePositions, but each coordinate may differ by one float32 ulp: assimp's OBJ
/// number parser (fast_atof) is not correctly rounded, even from 9 significant digits.
void expectPositionsWithinUlp(const StrandSet& a, const StrandSet& b) {
    ASSERT_EQ(a.pointCounts(), b.pointCounts());
    for (size_t i = 0; i < a.pointCount(); ++i)
        for (int k = 0; k < 3; ++k) {
            const float x = a.positions[i][k], y = b.positions[i][k];
            ASSERT_TRUE(x == y || std::nextafter(x, y) == y) << i << " " << x << " " << y;
        }
}

/// Expects `fn` to throw E whose message contains every one of `parts`.
template <typename E, typename F>
void expectError(F&& fn, std::initializer_list<std::string> parts) {
    try {
        fn();
        ADD_FAILURE() << "no exception";
    } catch (const E& e) {
        for (const std::string& p : parts)
            EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
                << "message '" << e.what() << "' lacks '" << p << "'";
    } catch (const std::exception& e) {
        ADD_FAILURE() << "wrong exception type: " << e.what();
    }
}

TEST_F(CurveFormats, SintelGroomReadsAs228StrandsOf32Points) {
    const auto dir = test::sintelDir();
    const auto file = dir / "sintel_hair.tfx";
    EXPECT_EQ(detectCurveFormat(file), CurveFormat::TressFx);
    CurveReadInfo info;
    StrandSet s = readCurves(file, CurveFormat::Auto, 1.0, &info);
    EXPECT_EQ(info.format, CurveFormat::TressFx);
    EXPECT_EQ(s.strandCount(), 228u);
    uint32_t n = 0;
    ASSERT_TRUE(s.uniform(&n));
    EXPECT_EQ(n, 32u);
    double lo = 1e30, hi = 0;
    for (size_t i = 0; i < s.strandCount(); ++i) {
        lo = std::min(lo, s.strandLength(i));
        hi = std::max(hi, s.strandLength(i));
    }
    EXPECT_NEAR(lo, 3.8, 0.1);
    EXPECT_NEAR(hi, 20.6, 0.1);
    // The root vertex of every strand is pinned (w == 0), the rest are free. (The file's
    // NOTICE says vertices 0 and 1; the bytes say vertex 0 only.)
    ASSERT_EQ(info.pinned.size(), s.pointCount());
    for (size_t i = 0; i < s.strandCount(); ++i)
        for (uint32_t k = 0; k < 32; ++k)
            ASSERT_EQ(info.pinned[s.first(i) + k], k < 1 ? 1 : 0) << i << " " << k;
    EXPECT_TRUE(s.widths.empty());
    EXPECT_TRUE(s.rootUVs.empty());
    // Metres from Blender units: every coordinate scales.
    StrandSet m = readCurves(file, CurveFormat::TressFx, 0.01);
    EXPECT_NEAR(m.strandLength(7), 0.01 * s.strandLength(7), 1e-6);
}

TEST_F(CurveFormats, CyHairRoundTripWithVariableCountsAndWidths) {
    std::mt19937 rng(1);
    StrandSet in = test::randomStrands(rng, 57, 1, 40, true);
    const auto f = path("a.hair");
    writeCurves(f, in, CurveFormat::Auto);
    EXPECT_EQ(detectCurveFormat(f), CurveFormat::CyHair);
    StrandSet out = readCurves(f);
    expectSamePositions(in, out);
    EXPECT_EQ(in.widths, out.widths);
    // Without widths: none come back (default thickness 0).
    in.widths.clear();
    writeCurves(f, in, CurveFormat::CyHair);
    EXPECT_TRUE(readCurves(f).widths.empty());
    // The file is exactly the size the format says.
    EXPECT_EQ(fs::file_size(f), 128 + 2 * in.strandCount() + 12 * in.pointCount());
}

TEST_F(CurveFormats, CyHairDefaultSegmentsAndOptionalArrays) {
    // Hand-built: 3 strands x (default 2 segments + 1), no segments array, points, thickness,
    // transparency and colours (the last two skipped).
    const uint32_t S = 3, P = 9;
    std::vector<char> b(128 + 12 * P + 4 * P + 4 * P + 12 * P, 0);
    std::memcpy(b.data(), "HAIR", 4);
    poke<uint32_t>(b, 4, S);
    poke<uint32_t>(b, 8, P);
    poke<uint32_t>(b, 12, 2 | 4 | 8 | 16);
    poke<uint32_t>(b, 16, 2);
    for (uint32_t i = 0; i < P; ++i) {
        for (int k = 0; k < 3; ++k) poke<float>(b, 128 + 12 * i + 4 * k, float(i * 10 + k));
        poke<float>(b, 128 + 12 * P + 4 * i, 0.5f + i);
        poke<float>(b, 128 + 16 * P + 4 * i, std::numeric_limits<float>::quiet_NaN());
    }
    writeBytes(path("d.hair"), b);
    StrandSet s = readCurves(path("d.hair"));
    ASSERT_EQ(s.strandCount(), 3u);
    EXPECT_EQ(s.pointCounts(), (std::vector<uint32_t>{3, 3, 3}));
    EXPECT_EQ(s.positions[4], Vec3f(40, 41, 42));
    EXPECT_FLOAT_EQ(s.widths[8], 8.5f);

    // Only points: the default thickness becomes the width.
    std::vector<char> c(128 + 12 * P, 0);
    std::memcpy(c.data(), b.data(), 128 + 12 * P);
    poke<uint32_t>(c, 12, 2);
    poke<float>(c, 20, 0.25f);
    writeBytes(path("e.hair"), c);
    s = readCurves(path("e.hair"));
    ASSERT_EQ(s.widths.size(), 9u);
    EXPECT_FLOAT_EQ(s.widths[3], 0.25f);
}

TEST_F(CurveFormats, CyHairEveryFlagCombination) {
    // Strands of 2, 3 and 4 points with the segments array; 3 x 3 points without it.
    for (uint32_t opt = 0; opt < 16; ++opt) {
        const bool seg = opt & 1, thick = opt & 2, transp = opt & 4, col = opt & 8;
        const uint32_t S = 3, P = 9;
        const std::vector<uint16_t> segs = {1, 2, 3};
        std::vector<char> b(128, 0);
        std::memcpy(b.data(), "HAIR", 4);
        poke<uint32_t>(b, 4, S);
        poke<uint32_t>(b, 8, P);
        poke<uint32_t>(b, 12, (seg ? 1 : 0) | 2 | (thick ? 4 : 0) | (transp ? 8 : 0) | (col ? 16 : 0));
        poke<uint32_t>(b, 16, 2);
        poke<float>(b, 20, 0.75f);
        auto append = [&](const void* p, size_t n) {
            b.insert(b.end(), static_cast<const char*>(p), static_cast<const char*>(p) + n);
        };
        if (seg) append(segs.data(), 6);
        for (uint32_t i = 0; i < P; ++i) {
            const float p[3] = {float(i), 2.0f * i, -1.0f * i};
            append(p, 12);
        }
        for (uint32_t i = 0; thick && i < P; ++i) {
            const float t = 0.1f * (i + 1);
            append(&t, 4);
        }
        for (uint32_t i = 0; transp && i < P; ++i) append("\xff\xff\xff\xff", 4);  // NaN: skipped
        for (uint32_t i = 0; col && i < 3 * P; ++i) append("\0\0\x80\x3f", 4);
        const auto f = path("c" + std::to_string(opt) + ".hair");
        writeBytes(f, b);
        SCOPED_TRACE(opt);
        StrandSet s = readCurves(f);
        const std::vector<uint32_t> want = seg ? std::vector<uint32_t>{2, 3, 4}
                                               : std::vector<uint32_t>{3, 3, 3};
        EXPECT_EQ(s.pointCounts(), want);
        EXPECT_EQ(s.positions[5], Vec3f(5, 10, -5));
        ASSERT_EQ(s.widths.size(), 9u);
        EXPECT_FLOAT_EQ(s.widths[4], thick ? 0.5f : 0.75f);
    }
}

TEST_F(CurveFormats, UscRoundTripAndEmptyFollicles) {
    std::mt19937 rng(2);
    StrandSet in = test::randomStrands(rng, 40, 2, 30, false);
    writeCurves(path("a.data"), in, CurveFormat::Auto);
    EXPECT_EQ(detectCurveFormat(path("a.data")), CurveFormat::UscData);
    expectSamePositions(in, readCurves(path("a.data")));

    // Follicles (1 point) and a 0-point strand: left out, counted.
    StrandSet f;
    Vec3f p[3] = {{0, 1.7f, 0}, {0, 1.6f, 0}, {0, 1.5f, 0}};
    f.addStrand(p, 3);
    f.addStrand(p, 1);
    f.addStrand(p, 0);
    f.addStrand(p + 1, 2);
    f.addStrand(p, 1);
    writeCurves(path("f.data"), f, CurveFormat::UscData);
    CurveReadInfo info;
    StrandSet g = readCurves(path("f.data"), CurveFormat::Auto, 1.0, &info);
    EXPECT_EQ(g.pointCounts(), (std::vector<uint32_t>{3, 2}));
    EXPECT_EQ(g.positions[3], p[1]);
    EXPECT_EQ(info.fileStrands, 5u);
    EXPECT_EQ(info.emptyFollicles, 3u);
}

TEST_F(CurveFormats, TressFxRoundTripWithUVsAndThickness) {
    std::mt19937 rng(3);
    StrandSet in = test::randomStrands(rng, 33, 16, 16, true, true);
    // TressFX stores one thickness per strand: make widths constant along each strand.
    for (size_t s = 0; s < in.strandCount(); ++s)
        for (uint32_t k = 0; k < 16; ++k) in.widths[in.first(s) + k] = 0.1f * float(s + 1);
    writeCurves(path("a.tfx"), in, CurveFormat::Auto);
    CurveReadInfo info;
    StrandSet out = readCurves(path("a.tfx"), CurveFormat::Auto, 1.0, &info);
    expectSamePositions(in, out);
    ASSERT_EQ(out.widths.size(), in.widths.size());
    for (size_t i = 0; i < in.widths.size(); ++i) EXPECT_FLOAT_EQ(out.widths[i], in.widths[i]);
    ASSERT_EQ(out.rootUVs.size(), in.rootUVs.size());
    for (size_t s = 0; s < in.rootUVs.size(); ++s) EXPECT_EQ(out.rootUVs[s], in.rootUVs[s]);
    EXPECT_EQ(info.pinned[0], 1);
    EXPECT_EQ(info.pinned[1], 1);
    EXPECT_EQ(info.pinned[2], 0);
    // Positions only.
    StrandSet bare = test::randomStrands(rng, 5, 4, 4, false);
    writeCurves(path("b.tfx"), bare, CurveFormat::TressFx);
    EXPECT_EQ(fs::file_size(path("b.tfx")), 160u + 16 * 20);
    StrandSet back = readCurves(path("b.tfx"));
    expectSamePositions(bare, back);
    EXPECT_TRUE(back.widths.empty());
    EXPECT_TRUE(back.rootUVs.empty());
}

TEST_F(CurveFormats, TressFxWriteNeedsUniformPowerOfTwoCounts) {
    std::mt19937 rng(4);
    expectError<ValueError>(
        [&] { writeCurves(path("x.tfx"), test::randomStrands(rng, 3, 17, 17, false)); },
        {"power-of-two", "17", "resample"});
    expectError<ValueError>(
        [&] { writeCurves(path("x.tfx"), test::randomStrands(rng, 3, 128, 128, false)); },
        {"power-of-two", "128"});
    StrandSet mixed = test::randomStrands(rng, 2, 8, 8, false);
    StrandSet one = test::randomStrands(rng, 1, 16, 16, false);
    mixed.addStrand(one.positions.data(), 16);
    expectError<ValueError>([&] { writeCurves(path("x.tfx"), mixed); },
                            {"strand 2 has 16", "resample"});
    EXPECT_FALSE(fs::exists(path("x.tfx")));
}

TEST_F(CurveFormats, ObjPolylineRoundTrip) {
    std::mt19937 rng(5);
    StrandSet in = test::randomStrands(rng, 45, 2, 25, false);
    writeCurves(path("a.obj"), in, CurveFormat::Auto);
    EXPECT_EQ(detectCurveFormat(path("a.obj")), CurveFormat::ObjPolylines);
    expectPositionsWithinUlp(in, readCurves(path("a.obj")));
    // Every magnitude reads back within an ulp.
    std::uniform_real_distribution<float> mant(-1, 1);
    std::uniform_int_distribution<int> expo(-20, 20);
    StrandSet wide;
    for (int s = 0; s < 200; ++s) {
        Vec3f p[5];
        for (Vec3f& q : p)
            for (int k = 0; k < 3; ++k) q[k] = std::ldexp(mant(rng), expo(rng));
        wide.addStrand(p, 5);
    }
    writeCurves(path("w.obj"), wide);
    expectPositionsWithinUlp(wide, readCurves(path("w.obj")));
    // Zero-length segments (duplicate points) survive.
    StrandSet d;
    Vec3f p[4] = {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {1, 0, 0}};
    d.addStrand(p, 4);
    d.addStrand(p + 2, 2);
    writeCurves(path("d.obj"), d);
    // The second strand starts where the first ends: the documented limit merges them.
    EXPECT_EQ(readCurves(path("d.obj")).strandCount(), 1u);
    Vec3f q[2] = {{5, 5, 5}, {6, 6, 6}};
    StrandSet e;
    e.addStrand(p, 4);
    e.addStrand(q, 2);
    writeCurves(path("e.obj"), e);
    expectPositionsWithinUlp(e, readCurves(path("e.obj")));
    // 1-point strands cannot be OBJ polylines.
    StrandSet one;
    one.addStrand(p, 1);
    expectError<ValueError>([&] { writeCurves(path("o.obj"), one); }, {"strand 0", "2"});
}

TEST_F(CurveFormats, UnitScaleMultipliesPositionsAndWidths) {
    std::mt19937 rng(6);
    StrandSet in = test::randomStrands(rng, 4, 3, 6, true);
    writeCurves(path("a.hair"), in);
    StrandSet out = readCurves(path("a.hair"), CurveFormat::Auto, 0.01);
    for (size_t i = 0; i < in.pointCount(); ++i) {
        EXPECT_FLOAT_EQ(out.positions[i].y, float(double(in.positions[i].y) * 0.01));
        EXPECT_FLOAT_EQ(out.widths[i], float(double(in.widths[i]) * 0.01));
    }
    for (double bad : {0.0, -1.0, std::nan(""), HUGE_VAL})
        expectError<ValueError>([&] { readCurves(path("a.hair"), CurveFormat::Auto, bad); },
                                {"unitScale"});
    // A scale that overflows float32 is caught by the final validation.
    expectError<ValueError>([&] { readCurves(path("a.hair"), CurveFormat::Auto, 1e300); },
                            {"a.hair", "not finite"});
}

TEST_F(CurveFormats, FormatNamesAndDetection) {
    for (CurveFormat f : {CurveFormat::Auto, CurveFormat::CyHair, CurveFormat::UscData,
                          CurveFormat::TressFx, CurveFormat::ObjPolylines,
                          CurveFormat::AlembicCache})
        EXPECT_EQ(parseCurveFormat(curveFormatName(f)), f);
    EXPECT_EQ(parseCurveFormat("TressFX"), CurveFormat::TressFx);
    expectError<ValueError>([] { parseCurveFormat("fbx"); }, {"fbx", "hair", "tfx"});

    // Magic beats the extension.
    std::mt19937 rng(7);
    writeCurves(path("a.bin"), test::randomStrands(rng, 2, 2, 3, false), CurveFormat::CyHair);
    EXPECT_EQ(detectCurveFormat(path("a.bin")), CurveFormat::CyHair);
    writeBytes(path("c.data"), {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n', 0, 0});
    EXPECT_EQ(detectCurveFormat(path("c.data")), CurveFormat::AlembicCache);
    // An HDF5 signature with nothing behind it: read as a cache, refused as a damaged one.
    expectError<FormatError>([&] { readCurves(path("c.data")); }, {"c.data"});
    // The Ogawa magic is an Alembic cache whatever the extension; a bare header is refused by
    // the Ogawa reader as incomplete (not frozen).
    writeBytes(path("o.data"), {'O', 'g', 'a', 'w', 'a', 0, 0, 0});
    EXPECT_EQ(detectCurveFormat(path("o.data")), CurveFormat::AlembicCache);
    expectError<FormatError>([&] { readCurves(path("o.data")); }, {"o.data", "Ogawa"});
    writeBytes(path("x.TFX"), {0, 0, char(0x80), 0x40});
    EXPECT_EQ(detectCurveFormat(path("x.TFX")), CurveFormat::TressFx);
    writeCurves(path("t.tfx"), test::randomStrands(rng, 2, 4, 4, false));
    fs::copy_file(path("t.tfx"), path("t.groom"));
    EXPECT_EQ(detectCurveFormat(path("t.groom")), CurveFormat::TressFx);
    EXPECT_EQ(readCurves(path("t.groom")).strandCount(), 2u);
    writeBytes(path("y.curves"), {1, 2, 3});
    expectError<FormatError>([&] { detectCurveFormat(path("y.curves")); }, {"y.curves", ".hair"});
    expectError<IoError>([&] { readCurves(path("missing.hair")); }, {"missing.hair"});
    expectError<IoError>([&] { detectCurveFormat(mDir); }, {"directory"});
    // Writing.
    StrandSet s = test::randomStrands(rng, 2, 4, 4, false);
    expectError<FormatError>([&] { writeCurves(path("a.abc"), s); }, {"alembic"});
    expectError<ValueError>([&] { writeCurves(path("a.xyz"), s); }, {".xyz"});
    expectError<IoError>([&] { writeCurves(path("no/such/dir/a.hair"), s); }, {"a.hair"});
}

TEST_F(CurveFormats, WritersRejectInvalidStrandsAndLeaveNoFile) {
    std::mt19937 rng(8);
    StrandSet s = test::randomStrands(rng, 3, 4, 4, true);
    s.positions[6].y = std::numeric_limits<float>::quiet_NaN();
    for (const char* name : {"n.hair", "n.data", "n.tfx", "n.obj"}) {
        expectError<ValueError>([&] { writeCurves(path(name), s); }, {name, "strand 1"});
        EXPECT_FALSE(fs::exists(path(name))) << name;
    }
    // cyHair's uint16 segment counts.
    StrandSet big;
    std::vector<Vec3f> pts(65537, Vec3f{1, 2, 3});
    big.addStrand(pts.data(), 65537);
    expectError<ValueError>([&] { writeCurves(path("b.hair"), big); }, {"65,536"});
    // No temporary files are left behind.
    size_t files = 0;
    for (auto& e : fs::directory_iterator(mDir)) files += e.is_regular_file();
    EXPECT_EQ(files, 0u);
}

// ---- malformed input, per format ----

std::vector<char> validCyHair(const fs::path& f) {
    std::mt19937 rng(9);
    writeCurves(f, test::randomStrands(rng, 5, 2, 6, true), CurveFormat::CyHair);
    return readBytes(f);
}

TEST_F(CurveFormats, CyHairMalformed) {
    const auto f = path("m.hair");
    const std::vector<char> good = validCyHair(f);
    auto with = [&](auto edit) {
        std::vector<char> b = good;
        edit(b);
        writeBytes(f, b);
    };
    auto read = [&] { readCurves(f, CurveFormat::CyHair); };
    with([](auto& b) { b.pop_back(); });
    expectError<FormatError>(read, {"m.hair", "byte", "truncated"});
    with([](auto& b) { b.resize(100); });
    expectError<FormatError>(read, {"m.hair", "128-byte", "truncated"});
    with([](auto& b) { b[0] = 'X'; });
    expectError<FormatError>(read, {"m.hair", "byte 0", "magic", "XAIR"});
    with([](auto& b) { poke<uint32_t>(b, 8, 9999); });  // point count
    expectError<FormatError>(read, {"m.hair", "do not add up"});
    with([](auto& b) { b.push_back(0); });
    expectError<FormatError>(read, {"m.hair", "do not add up"});
    with([](auto& b) {  // the segments no longer sum to the point count (same file size)
        uint16_t seg;
        std::memcpy(&seg, b.data() + 128, 2);
        poke<uint16_t>(b, 128, uint16_t(seg + 1));
    });
    expectError<FormatError>(read, {"m.hair", "do not add up", "points"});
    with([](auto& b) { poke<uint32_t>(b, 12, 2 | 64); });
    expectError<FormatError>(read, {"m.hair", "unknown array flags"});
    with([](auto& b) { poke<uint32_t>(b, 12, 1); });
    expectError<FormatError>(read, {"m.hair", "no point array"});
    // Gigabyte counts: refused from the size check, before any allocation.
    with([](auto& b) { poke<uint32_t>(b, 4, 0xFFFFFFF0u); poke<uint32_t>(b, 8, 0xFFFFFFF0u); });
    expectError<FormatError>(read, {"m.hair", "4294967280"});
    with([](auto& b) { poke<uint32_t>(b, 12, 2); poke<uint32_t>(b, 4, 0x7FFFFFFF);
                       poke<uint32_t>(b, 16, 0xFFFFFFFFu); });
    expectError<FormatError>(read, {"m.hair"});
    with([](auto& b) { poke<float>(b, 128 + 10 + 12 * 3 + 4, std::numeric_limits<float>::infinity()); });
    expectError<ValueError>(read, {"m.hair", "strand", "point", "not finite"});
    with([](auto& b) { poke<float>(b, b.size() - 4, -1.0f); });  // last thickness
    expectError<ValueError>(read, {"m.hair", "strand 4", "width"});
}

TEST_F(CurveFormats, UscMalformed) {
    const auto f = path("m.data");
    std::mt19937 rng(10);
    writeCurves(f, test::randomStrands(rng, 4, 2, 5, false), CurveFormat::UscData);
    const std::vector<char> good = readBytes(f);
    auto with = [&](auto edit) {
        std::vector<char> b = good;
        edit(b);
        writeBytes(f, b);
    };
    auto read = [&] { readCurves(f, CurveFormat::UscData); };
    with([](auto& b) { b.pop_back(); });
    expectError<FormatError>(read, {"m.data", "byte", "strand 3"});
    with([](auto& b) { b.clear(); });
    expectError<FormatError>(read, {"m.data", "byte 0", "truncated"});
    with([](auto& b) { b.push_back(0); b.push_back(0); });
    expectError<FormatError>(read, {"m.data", "do not add up"});
    with([](auto& b) { poke<int32_t>(b, 0, -3); });
    expectError<FormatError>(read, {"m.data", "byte 0", "negative strand count"});
    with([](auto& b) { poke<int32_t>(b, 4, -1); });
    expectError<FormatError>(read, {"m.data", "byte 4", "strand 0", "negative point count"});
    with([](auto& b) { poke<int32_t>(b, 0, 0x7FFFFFFF); });  // 8 GB of strand counts
    expectError<FormatError>(read, {"m.data", "2147483647"});
    with([](auto& b) { poke<int32_t>(b, 4, 0x7FFFFFFF); });  // 24 GB of points
    expectError<FormatError>(read, {"m.data", "byte 4", "strand 0", "2147483647"});
    with([](auto& b) { poke<float>(b, 8 + 4, std::numeric_limits<float>::quiet_NaN()); });
    expectError<ValueError>(read, {"m.data", "strand 0, point 0", "not finite"});
    // A cyHair file misnamed .data: the count check says so without allocating.
    const std::vector<char> hair = validCyHair(path("h.hair"));
    writeBytes(f, hair);
    expectError<FormatError>(read, {"m.data", "USC"});
}

TEST_F(CurveFormats, TressFxMalformed) {
    const auto f = path("m.tfx");
    std::mt19937 rng(11);
    StrandSet in = test::randomStrands(rng, 3, 8, 8, true, true);
    writeCurves(f, in, CurveFormat::TressFx);
    const std::vector<char> good = readBytes(f);
    ASSERT_EQ(good.size(), 160u + 16 * 24 + 8 * 3 + 4 * 3);
    auto with = [&](auto edit) {
        std::vector<char> b = good;
        edit(b);
        writeBytes(f, b);
    };
    auto read = [&] { readCurves(f, CurveFormat::TressFx); };
    with([](auto& b) { b.resize(159); });
    expectError<FormatError>(read, {"m.tfx", "160-byte", "truncated"});
    with([](auto& b) { b.resize(b.size() - 1); });  // the thickness array runs off the end
    expectError<FormatError>(read, {"m.tfx", "byte 24", "thickness"});
    with([](auto& b) { poke<float>(b, 0, 3.0f); });
    expectError<FormatError>(read, {"m.tfx", "byte 0", "version"});
    with([](auto& b) { poke<uint32_t>(b, 4, 4); });  // one strand more than there is
    expectError<FormatError>(read, {"m.tfx", "do not add up"});
    with([](auto& b) { poke<uint32_t>(b, 4, 0xFFFFFFFFu); poke<uint32_t>(b, 8, 0xFFFFFFFFu); });
    expectError<FormatError>(read, {"m.tfx", "4294967295 strands"});
    with([](auto& b) { poke<uint32_t>(b, 4, 100000000u); poke<uint32_t>(b, 8, 64); });
    expectError<FormatError>(read, {"m.tfx", "100000000 strands"});
    with([](auto& b) { poke<uint32_t>(b, 8, 1); poke<uint32_t>(b, 4, 24); });
    expectError<FormatError>(read, {"m.tfx", "at least 2"});
    with([](auto& b) { poke<uint32_t>(b, 12, 0); });
    expectError<FormatError>(read, {"m.tfx", "no vertex positions"});
    with([](auto& b) { poke<uint32_t>(b, 12, 16); });
    expectError<FormatError>(read, {"m.tfx", "header"});
    with([](auto& b) { poke<uint32_t>(b, 16, 0xFFFFFF00u); });
    expectError<FormatError>(read, {"m.tfx", "strand UV"});
    with([](auto& b) { poke<uint32_t>(b, 20, 500); });  // vertex UVs would run off the end
    expectError<FormatError>(read, {"m.tfx", "vertex UV"});
    with([](auto& b) { poke<float>(b, 160 + 16 * 9 + 8, std::numeric_limits<float>::quiet_NaN()); });
    expectError<ValueError>(read, {"m.tfx", "strand 1, point 1", "not finite"});
    with([](auto& b) { poke<float>(b, 160 + 16 * 24 + 8 + 4, std::numeric_limits<float>::infinity()); });
    expectError<ValueError>(read, {"m.tfx", "strand 1", "UV"});
    // Empty grooms are fine.
    with([](auto& b) { poke<uint32_t>(b, 4, 0); });
    EXPECT_EQ(readCurves(f, CurveFormat::TressFx).strandCount(), 0u);
}

TEST_F(CurveFormats, ObjMalformed) {
    auto text = [&](const std::string& name, const std::string& body) {
        std::ofstream(path(name)) << body;
        return path(name);
    };
    expectError<FormatError>([&] { readCurves(text("faces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")); },
                             {"faces.obj", "no polylines"});
    expectError<FormatError>([&] { readCurves(text("badidx.obj", "v 0 0 0\nl 1 7\n")); },
                             {"badidx.obj"});
    expectError<ValueError>([&] { readCurves(text("nan.obj", "v 0 0 0\nv nan 1 0\nl 1 2\n")); },
                            {"nan.obj", "strand 0, point 1"});
    expectError<FormatError>([&] { readCurves(text("empty.obj", "")); }, {"empty.obj"});
}

}  // namespace
}  // namespace hairsr
