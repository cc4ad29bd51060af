// SPDX-License-Identifier: GPL-3.0-or-later
// Geometry images: deformation-, rotation- and paper-mode encode/decode, grids and masks, sampling,
// filling and upsampling, previews.
#include <gtest/gtest.h>

#include <random>

#include "core/base/error.h"
#include "core/gi/geometry_image.h"
#include "core/gi/preview.h"
#include "tests/core/scalp/test_geometry.h"

using namespace hairsr;

namespace {

const Scalp& cap() {
    static Scalp s = Scalp::build(testgeo::sphereCap(1.0, 10, 32, M_PI / 2));
    return s;
}

BoundStrands groom(size_t n = 50, uint32_t samples = 8) {
    return BoundStrands::make(cap(), testgeo::radialGroom(n, samples, 0.5, 1.0, M_PI / 2.5, 42), "test groom");
}

std::vector<Vec3f> wiggle(const BoundStrands& b, double amount, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(-amount, amount);
    std::vector<Vec3f> p = b.rest;
    for (Vec3f& x : p) x += Vec3f(float(U(rng)), float(U(rng)), float(U(rng)));
    return p;
}

}  // namespace

TEST(Deformation, RestPoseEncodesToZeroAndDecodesExactly) {
    BoundStrands b = groom();
    std::vector<float> d = encodeDeformation(b, b.rest, RigidTransform::identity());
    for (float v : d) ASSERT_EQ(v, 0.0f);
    std::vector<Vec3f> x = decodeDeformation(b, d, RigidTransform::identity());
    for (size_t i = 0; i < x.size(); ++i) ASSERT_EQ(x[i], b.rest[i]);
}

TEST(Deformation, EncodeDecodeRoundTripsUnderHeadMotion) {
    BoundStrands b = groom();
    RigidTransform head{Quatd::fromAxisAngle({1, 2, 3}, 0.7), {0.4, -1.5, 2}};
    std::vector<Vec3f> x = wiggle(b, 0.2, 1);
    for (Vec3f& p : x) p = Vec3f(head.apply(Vec3d(p)));
    std::vector<Vec3f> back = decodeDeformation(b, encodeDeformation(b, x, head), head);
    double worst = 0;
    for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, distance(Vec3d(back[i]), Vec3d(x[i])));
    EXPECT_LT(worst, 2e-6);  // float round-off at coordinates of a few units
}

TEST(Deformation, IsInvariantToRigidHeadMotion) {
    BoundStrands b = groom();
    std::vector<Vec3f> x = wiggle(b, 0.2, 2);
    std::vector<float> d0 = encodeDeformation(b, x, RigidTransform::identity());
    RigidTransform head{Quatd::fromAxisAngle({0, 1, 1}, 2.0), {3, 0, -1}};
    std::vector<Vec3f> moved(x.size());
    for (size_t i = 0; i < x.size(); ++i) moved[i] = Vec3f(head.apply(Vec3d(x[i])));
    std::vector<float> d1 = encodeDeformation(b, moved, head);
    for (size_t i = 0; i < d0.size(); ++i) ASSERT_NEAR(d0[i], d1[i], 2e-6);
    // A pure normal offset of the root shows up on channel n only.
    std::vector<Vec3f> lifted = b.rest;
    for (size_t s = 0; s < b.count(); ++s)
        for (uint32_t j = 0; j < b.samples; ++j)
            lifted[s * b.samples + j] = Vec3f(Vec3d(lifted[s * b.samples + j]) + b.frames[s].normal * 0.1);
    std::vector<float> d2 = encodeDeformation(b, lifted, RigidTransform::identity());
    for (size_t i = 0; i < d2.size(); i += 3) {
        EXPECT_NEAR(d2[i], 0, 1e-6);
        EXPECT_NEAR(d2[i + 1], 0, 1e-6);
        EXPECT_NEAR(d2[i + 2], 0.1, 1e-6);
    }
}

TEST(Rotation, RestPoseIsZeroAndRoundTripsUnderHeadMotion) {
    BoundStrands b = groom();
    for (float v : encodeRotation(b, b.rest, RigidTransform::identity())) ASSERT_NEAR(v, 0.0f, 1e-6);
    RigidTransform head{Quatd::fromAxisAngle({1, 2, 3}, 0.7), {0.4, -1.5, 2}};
    // A deformation that keeps segment lengths (rotation mode holds directions only): each
    // strand bent about a random axis at every sample.
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> U(-0.4, 0.4);
    std::vector<Vec3f> x(b.rest.size());
    for (size_t s = 0; s < b.count(); ++s) {
        const uint32_t P = b.samples;
        Quatd q;
        Vec3d at(b.rest[s * P]);
        x[s * P] = Vec3f(head.apply(at));
        for (uint32_t j = 1; j < P; ++j) {
            q = (Quatd::fromRotationVector({U(rng), U(rng), U(rng)}) * q).normalized();
            at += q.rotate(Vec3d(b.rest[s * P + j]) - Vec3d(b.rest[s * P + j - 1]));
            x[s * P + j] = Vec3f(head.apply(at));
        }
    }
    const std::vector<float> d = encodeRotation(b, x, head);
    std::vector<Vec3f> back = decodeField(GiMode::Rotation, b, d, head);
    double worst = 0;
    for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, distance(Vec3d(back[i]), Vec3d(x[i])));
    EXPECT_LT(worst, 1e-5);
    // Rigid head motion leaves the encoding unchanged.
    std::vector<Vec3f> still(x.size());
    for (size_t i = 0; i < x.size(); ++i) still[i] = Vec3f(head.inverse().apply(Vec3d(x[i])));
    const std::vector<float> d0 = encodeRotation(b, still, RigidTransform::identity());
    for (size_t i = 0; i < d.size(); ++i) ASSERT_NEAR(d[i], d0[i], 2e-5);
}

TEST(Rotation, AStrandSwungAsAWholeHasOneRotationAndDecodesOnOtherRestShapes) {
    BoundStrands b = groom(20, 8);
    const uint32_t P = b.samples;
    // Every strand swung rigidly about its root by a rotation fixed in its root frame.
    const Vec3d axisLocal = normalizedOr(Vec3d(1, 0.3, 0), Vec3d(1, 0, 0));
    std::vector<Vec3f> x(b.rest.size());
    for (size_t s = 0; s < b.count(); ++s) {
        const Quatd q = Quatd::fromAxisAngle(b.frames[s].vectorToWorld(axisLocal), 0.6);
        const Vec3d root(b.rest[s * P]);
        for (uint32_t j = 0; j < P; ++j) x[s * P + j] = Vec3f(root + q.rotate(Vec3d(b.rest[s * P + j]) - root));
    }
    const std::vector<float> d = encodeRotation(b, x, RigidTransform::identity());
    for (size_t s = 0; s < b.count(); ++s)
        for (uint32_t j = 0; j < P; ++j) {
            // The shortest arc of the first segment differs from the swing by a twist about it;
            // the transported rotation is the same for every segment of a straight strand.
            for (int k = 0; k < 3; ++k)
                ASSERT_NEAR(d[(s * P + j) * 3 + size_t(k)], d[(s * P + 1) * 3 + size_t(k)], 1e-5) << s << " " << j;
        }
    // Decoded on its own rest shape, any strand keeps its segment lengths exactly.
    std::vector<Vec3f> back = decodeField(GiMode::Rotation, b, d, RigidTransform::identity());
    for (size_t s = 0; s < b.count(); ++s)
        for (uint32_t j = 1; j < P; ++j)
            ASSERT_NEAR(distance(Vec3d(back[s * P + j]), Vec3d(back[s * P + j - 1])),
                        distance(Vec3d(b.rest[s * P + j]), Vec3d(b.rest[s * P + j - 1])), 1e-6);
    EXPECT_THROW(decodeField(GiMode::Rotation, b, std::vector<float>(5), {}), ValueError);
    EXPECT_THROW(encodeField(GiMode::Paper, b, x, {}), ValueError);
    EXPECT_EQ(parseFieldMode("rotation"), GiMode::Rotation);
    EXPECT_EQ(parseFieldMode("displacement"), GiMode::Deformation);
    EXPECT_THROW(parseFieldMode("paper"), ValueError);
}

TEST(Deformation, BadInputIsAValueError) {
    BoundStrands b = groom(10, 4);
    std::vector<Vec3f> x = b.rest;
    x.pop_back();
    EXPECT_THROW(encodeDeformation(b, x, {}), ValueError);
    x = b.rest;
    x[7].z = INFINITY;
    try {
        encodeDeformation(b, x, {});
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("strand 1, sample 3"), std::string::npos) << e.what();
    }
    EXPECT_THROW(decodeDeformation(b, std::vector<float>(5), {}), ValueError);
    StrandSet mixed = testgeo::radialGroom(3, 4, 0.5, 1.0, 1.0, 1);
    Vec3f extra[5] = {{0, 0, 1}, {0, 0, 1.1f}, {0, 0, 1.2f}, {0, 0, 1.3f}, {0, 0, 1.4f}};
    mixed.addStrand(extra, 5);
    mixed.restLengths.clear();
    EXPECT_THROW(BoundStrands::make(cap(), mixed, "mixed"), ValueError);
}

TEST(Paper, EncodeDecodeIsWithinFloatTolerance) {
    BoundStrands b = groom();
    PaperBounds pb = simulationBounds(b);
    std::vector<Vec3f> x = wiggle(b, 0.3, 3);
    std::vector<float> c = encodePaper(pb, x);
    for (float v : c) {  // the box covers the strands: colours in [0, 1]
        EXPECT_GE(v, 0.0f);
        EXPECT_LE(v, 1.0f);
    }
    std::vector<Vec3f> back = decodePaper(pb, c);
    for (size_t i = 0; i < x.size(); ++i)
        ASSERT_LT(distance(Vec3d(back[i]), Vec3d(x[i])), 4 * 6e-8 * pb.extent + 1e-7);
    // Eq. 1 at the corner and along the diagonal.
    EXPECT_LT(length(Vec3d(pb.encode(Vec3f(pb.min)))), 1e-6);
    Vec3f c1 = pb.encode(Vec3f(pb.min + Vec3d(pb.extent, 0, 0)));
    EXPECT_NEAR(c1.x, 1.0f, 1e-6f);
    EXPECT_THROW(PaperBounds::fromBox(Box3d()), ValueError);
    Box3d flat;
    flat.extend(Vec3d(1, 1, 1));
    EXPECT_THROW(PaperBounds::fromBox(flat), ValueError);
}

TEST(Grid, MaskCoversTheDiskChart) {
    GridSpec g{32, 32};
    std::vector<uint8_t> mask = chartMask(cap(), g);
    size_t on = 0;
    for (uint8_t m : mask) on += m;
    EXPECT_NEAR(double(on) / g.texels(), M_PI / 4, 0.08);
    EXPECT_EQ(mask[0], 0);                    // corner
    EXPECT_EQ(mask[16 * 32 + 16], 1);         // centre
    EXPECT_THROW(GridSpec({0, 4}).validate("t"), ValueError);
}

TEST(Grid, SamplerNeverReadsMaskedTexels) {
    GridSpec g{16, 16};
    TexelSampler sampler(g, chartMask(cap(), g));
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<float> U(-0.1f, 1.1f);
    for (int i = 0; i < 2000; ++i) {
        Stencil s = sampler.stencil({U(rng), U(rng)});
        ASSERT_GE(s.count, 1);
        float sum = 0;
        for (int k = 0; k < s.count; ++k) {
            ASSERT_TRUE(sampler.mask()[s.index[k]]);
            sum += s.weight[k];
        }
        ASSERT_NEAR(sum, 1.0f, 1e-5f);
    }
    // At a valid texel centre: that texel alone.
    Stencil c = sampler.stencil(g.texelUV(8, 8));
    ASSERT_EQ(c.count, 1);
    EXPECT_EQ(c.index[0], 8 * 16 + 8);
    EXPECT_THROW(TexelSampler(g, std::vector<uint8_t>(10, 1)), ValueError);
    EXPECT_THROW(TexelSampler(g, std::vector<uint8_t>(g.texels(), 0)), ValueError);
}

TEST(Grid, UpsamplingReproducesLinearFields) {
    GridSpec lr{8, 8}, hr{16, 16};
    std::vector<uint8_t> all(lr.texels(), 1);
    GeometryImage img(lr, GiMode::Deformation, 1, all);
    for (size_t t = 0; t < lr.texels(); ++t) {
        Vec2f uv = lr.texelUV(t);
        img.at(0, t) = 2 * uv.x - uv.y + 0.5f;
        img.at(1, t) = uv.y;
        img.at(2, t) = 1;
    }
    GeometryImage up = upsampleBilinear(img, hr, std::vector<uint8_t>(hr.texels(), 1));
    for (int y = 1; y < 15; ++y)
        for (int x = 1; x < 15; ++x) {
            size_t t = size_t(y) * 16 + x;
            Vec2f uv = hr.texelUV(x, y);
            ASSERT_NEAR(up.at(0, t), 2 * uv.x - uv.y + 0.5f, 1e-5f);
            ASSERT_NEAR(up.at(1, t), uv.y, 1e-5f);
            ASSERT_NEAR(up.at(2, t), 1.0f, 1e-6f);
        }
}

TEST(Grid, FillImageChecksItsInput) {
    GridSpec g{2, 2};
    std::vector<Stencil> st(4);
    st[0].add(0, 1);
    st[3].add(1, 0.5f);
    st[3].add(0, 0.5f);
    std::vector<float> data = {1, 2, 3, 5, 6, 7};
    GeometryImage img = fillImage(g, std::vector<uint8_t>(4, 1), GiMode::Deformation, 1, st, data, 2);
    EXPECT_EQ(img.at(0, 0), 1.0f);
    EXPECT_EQ(img.at(2, 3), 5.0f);
    EXPECT_EQ(img.at(1, 1), 0.0f);  // empty stencil
    Stencil texel3;
    texel3.add(3, 1.0f);
    std::vector<float> back = sampleImage(img, {st[0], texel3});
    EXPECT_EQ(back[0], 1.0f);
    EXPECT_EQ(back[3], 3.0f);
    EXPECT_EQ(back[5], 5.0f);
    st[1].add(7, 1);
    EXPECT_THROW(fillImage(g, std::vector<uint8_t>(4, 1), GiMode::Deformation, 1, st, data, 2), ValueError);
    EXPECT_THROW(fillImage(g, std::vector<uint8_t>(4, 1), GiMode::Deformation, 1, {}, data, 2), ValueError);
}

TEST(Preview, MapsChannelsToColourWithTheDocumentedScale) {
    GridSpec g{4, 2};
    std::vector<uint8_t> mask(8, 1);
    mask[7] = 0;
    GeometryImage img(g, GiMode::Deformation, 2, mask);
    img.at(3, 0) = 0.5f;   // tip sample, tangent channel of texel (0,0)
    img.at(4, 0) = -0.5f;
    img.at(5, 1) = 1.0f;
    float used = 0;
    Image8 pic = geometryImagePreview(img, {-1, 1.0f, 2}, &used);
    EXPECT_EQ(pic.width, 8);
    EXPECT_EQ(pic.height, 4);
    EXPECT_EQ(pic.channels, 4);
    EXPECT_EQ(used, 1.0f);
    // Texel (0, 0) is at the bottom-left (v = 0 at the bottom).
    const uint8_t* p = pic.at(0, 3);
    EXPECT_EQ(p[0], 128 + 64);  // 128 + 127 * 0.5 = 191.5 -> 192
    EXPECT_EQ(p[1], 128 - 63);  // 128 - 63.5 = 64.5 -> 65 (round half away)
    EXPECT_EQ(p[2], 128);
    EXPECT_EQ(p[3], 255);
    EXPECT_EQ(pic.at(7, 0)[3], 0);  // texel (3, 1) is off the chart
    Image8 autoScale = geometryImagePreview(img, {}, &used);
    EXPECT_EQ(used, 1.0f);  // the largest |d| of the tip sample
    EXPECT_THROW(geometryImagePreview(img, {5, 0, 1}), ValueError);
    EXPECT_THROW(geometryImagePreview(img, {-1, 0, 0}), ValueError);
}

// A long, narrow strip of roots gets a window around them with square texels and about lr^2
// of them; a round patch, or GridLayout::Square, keeps the whole square (the grids of a head).
TEST(Grid, AdaptedGridsKeepSquareTexelsOverAStripOfRoots) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<float> U(0, 1);
    std::vector<Vec2f> strip, round;
    for (int i = 0; i < 3000; ++i) {
        strip.push_back({0.05f + 0.9f * U(rng), 0.45f + 0.15f * U(rng)});  // 0.9 x 0.15: aspect 6
        round.push_back({0.1f + 0.8f * U(rng), 0.15f + 0.7f * U(rng)});   // aspect 1.14
    }
    const auto [lr, hr] = adaptGrids(strip, 16, 32, GridLayout::Auto);
    EXPECT_FALSE(lr.wholeSquare());
    EXPECT_GT(lr.width, 3 * lr.height);
    EXPECT_NEAR(double(lr.texels()), 256.0, 40.0);
    EXPECT_NEAR(lr.extent.x / lr.width, lr.extent.y / lr.height, 0.02 * lr.extent.y / lr.height);  // square texels
    EXPECT_EQ(hr.width, 2 * lr.width);
    EXPECT_EQ(hr.height, 2 * lr.height);
    EXPECT_EQ(hr.origin.x, lr.origin.x);
    EXPECT_EQ(hr.extent.y, lr.extent.y);
    for (const Vec2f& uv : strip) {  // every root inside the window, at least half a texel in
        const Vec2f c = lr.texelCoord(uv);
        ASSERT_GE(c.x, 0.5f);
        ASSERT_LE(c.x, lr.width - 0.5f);
        ASSERT_GE(c.y, 0.5f);
        ASSERT_LE(c.y, lr.height - 0.5f);
    }
    EXPECT_NO_THROW(lr.validate("t"));
    // Texel centres and coordinates agree on a window; a sampler at a centre reads that texel.
    const Vec2f c = lr.texelCoord(lr.texelUV(3, 2));
    EXPECT_NEAR(c.x, 3.5f, 1e-4f);
    EXPECT_NEAR(c.y, 2.5f, 1e-4f);
    TexelSampler sampler(lr, std::vector<uint8_t>(lr.texels(), 1));
    const Stencil s = sampler.stencil(lr.texelUV(3, 2));
    float own = 0;  // that texel's weight (float rounding of the window may add a neighbour's ~1e-7)
    for (int k = 0; k < s.count; ++k)
        if (s.index[k] == 2 * lr.width + 3) own = s.weight[k];
    EXPECT_GT(own, 0.9999f);

    const auto [rl, rh] = adaptGrids(round, 16, 32, GridLayout::Auto);
    EXPECT_TRUE(rl.wholeSquare());
    EXPECT_EQ(rl, GridSpec(16, 16));
    EXPECT_EQ(rh, GridSpec(32, 32));
    const auto [sl, sh] = adaptGrids(strip, 16, 64, GridLayout::Square);
    EXPECT_EQ(sl, GridSpec(16, 16));
    EXPECT_EQ(sh, GridSpec(64, 64));
    EXPECT_THROW(GridSpec(4, 4, {0.5f, 0}, {0.6f, 1}).validate("t"), ValueError);  // past the square
    EXPECT_THROW(GridSpec(4, 4, {0, 0}, {0, 1}).validate("t"), ValueError);
}

// Bilinear upsampling reproduces a linear field on a window too (LR and HR share the window).
TEST(Grid, UpsamplingOnAWindowReproducesLinearFields) {
    const GridSpec lr(12, 4, {0.1f, 0.4f}, {0.75f, 0.25f}), hr(24, 8, {0.1f, 0.4f}, {0.75f, 0.25f});
    GeometryImage img(lr, GiMode::Deformation, 1, std::vector<uint8_t>(lr.texels(), 1));
    for (size_t t = 0; t < lr.texels(); ++t) {
        const Vec2f uv = lr.texelUV(t);
        img.at(0, t) = 2 * uv.x - uv.y;
        img.at(1, t) = uv.y;
        img.at(2, t) = 1;
    }
    const GeometryImage up = upsampleBilinear(img, hr, std::vector<uint8_t>(hr.texels(), 1));
    for (int y = 1; y < hr.height - 1; ++y)
        for (int x = 1; x < hr.width - 1; ++x) {
            const size_t t = size_t(y) * hr.width + x;
            const Vec2f uv = hr.texelUV(x, y);
            ASSERT_NEAR(up.at(0, t), 2 * uv.x - uv.y, 1e-5f);
            ASSERT_NEAR(up.at(1, t), uv.y, 1e-5f);
        }
}
