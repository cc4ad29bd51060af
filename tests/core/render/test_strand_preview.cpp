// SPDX-License-Identifier: GPL-3.0-or-later
// Tests of the strand preview: projection where expected (front and side views), the depth
// test against meshes, colouring, caption strip, malformed input, determinism, contact sheets.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "core/base/error.h"
#include "core/render/bitmap_font.h"
#include "core/render/strand_preview.h"
#include "render_test_util.h"

namespace hairsr {
namespace {

using test::countNot;
using test::countPixels;
using test::pixel;

// A straight strand of `n` points from a to b.
void addLine(StrandSet& s, Vec3f a, Vec3f b, int n = 8) {
    std::vector<Vec3f> p(n);
    for (int i = 0; i < n; ++i) p[i] = a + (b - a) * (float(i) / float(n - 1));
    s.addStrand(p.data(), uint32_t(n));
}

Box3d box(Vec3d lo, Vec3d hi) {
    Box3d b;
    b.extend(lo);
    b.extend(hi);
    return b;
}

// Square [-1, 1]^2 in the plane z = zPlane, facing +Z.
TriMesh wall(float zPlane) {
    TriMesh m;
    m.name = "wall";
    m.vertices = {{-1, -1, zPlane}, {1, -1, zPlane}, {1, 1, zPlane}, {-1, 1, zPlane}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    return m;
}

StrandPreviewOptions exact(int w, int h) {
    StrandPreviewOptions o;
    o.width = w;
    o.height = h;
    o.camera.margin = 0;
    o.opacity = 1;
    o.depthShade = 0;
    o.fitBounds = box({-1, -1, -1}, {1, 1, 1});
    return o;
}

TEST(StrandPreview, VerticalStrandFrontViewIsAColumn) {
    StrandSet s;
    addLine(s, {0.f, -0.5f, 0.f}, {0.f, 0.5f, 0.f});
    const StrandPreviewOptions o = exact(101, 101);
    const Image8 im = renderStrands(s, {}, o);
    ASSERT_EQ(im.width, 101);
    ASSERT_EQ(im.height, 101);
    ASSERT_EQ(im.channels, 3);
    // The box [-1, 1] fills 101 px: x = 0 is the centre column 50, y in [-0.5, 0.5] rows 25..75.
    const Rgb bg = o.background;
    for (int y = 28; y <= 72; ++y) EXPECT_NE(pixel(im, 50, y), bg) << "row " << y;
    EXPECT_EQ(countPixels(im, [&](int x, int y, Rgb c) {
                  return c != bg && (std::abs(x - 50) > 1 || y < 23 || y > 77);
              }),
              0u);
    EXPECT_GT(countNot(im, bg), 45u);
}

TEST(StrandPreview, SideViewLooksAlongMinusX) {
    // Side view: image right = -Z. A vertical strand at z = +0.5 lands left of centre, one at
    // x = +0.5, z = 0 on the centre column (x is the depth axis).
    StrandSet s;
    addLine(s, {0.5f, -0.5f, 0.5f}, {0.5f, 0.5f, 0.5f});
    StrandPreviewOptions o = exact(101, 101);
    o.camera.view = PreviewCamera::View::Side;
    const Image8 im = renderStrands(s, {}, o);
    const int expectCol = int(50.5 - 0.5 * 50.5);  // 25
    for (int y = 30; y <= 70; ++y) EXPECT_NE(pixel(im, expectCol, y), o.background);
    EXPECT_EQ(countPixels(im, [&](int x, int, Rgb c) { return c != o.background && std::abs(x - expectCol) > 1; }), 0u);

    // Top view: image up = -Z, right = +X. A strand along X at z = -0.5 is a row above centre.
    StrandSet t;
    addLine(t, {-0.5f, 0.f, -0.5f}, {0.5f, 0.f, -0.5f});
    o.camera.view = PreviewCamera::View::Top;
    const Image8 top = renderStrands(t, {}, o);
    const int expectRow = int(50.5 - 0.5 * 50.5);
    for (int x = 30; x <= 70; ++x) EXPECT_NE(pixel(top, x, expectRow), o.background);
    EXPECT_EQ(countPixels(top, [&](int, int y, Rgb c) { return c != o.background && std::abs(y - expectRow) > 1; }), 0u);
}

TEST(StrandPreview, ZUpSceneFrontViewLooksAlongPlusY) {
    // With up = +Z the rig rotates: front looks along +Y, image right = +X, image up = +Z.
    StrandSet s;
    addLine(s, {0.5f, 0.f, -0.5f}, {0.5f, 0.f, 0.5f});
    StrandPreviewOptions o = exact(101, 101);
    o.camera.up = {0, 0, 1};
    const Image8 im = renderStrands(s, {}, o);
    const int col = int(50.5 + 0.5 * 50.5);  // 75
    for (int y = 30; y <= 70; ++y) EXPECT_NE(pixel(im, col, y), o.background);
    EXPECT_EQ(countPixels(im, [&](int x, int, Rgb c) { return c != o.background && std::abs(x - col) > 1; }), 0u);
}

TEST(StrandPreview, MeshHidesHairBehindIt) {
    const TriMesh m = wall(0.f);
    const std::vector<const TriMesh*> meshes{&m};
    StrandPreviewOptions o = exact(64, 64);
    const Image8 meshOnly = renderStrands(StrandSet{}, meshes, o);
    // The wall fills the picture (it is the fitted box's front face) with one flat colour.
    EXPECT_EQ(countNot(meshOnly, o.background), size_t(64 * 64));
    const Rgb wallColour = pixel(meshOnly, 32, 32);
    EXPECT_EQ(countPixels(meshOnly, [&](int, int, Rgb c) { return c != wallColour; }), 0u);

    StrandSet behind;
    addLine(behind, {0.f, -0.5f, -0.5f}, {0.f, 0.5f, -0.5f});
    const Image8 hidden = renderStrands(behind, meshes, o);
    EXPECT_EQ(hidden.pixels, meshOnly.pixels);

    StrandSet front;
    addLine(front, {0.f, -0.5f, 0.5f}, {0.f, 0.5f, 0.5f});
    const Image8 shown = renderStrands(front, meshes, o);
    for (int y = 20; y <= 44; ++y) EXPECT_NE(pixel(shown, 32, y), wallColour) << "row " << y;
    EXPECT_EQ(countPixels(shown, [&](int x, int, Rgb c) { return c != wallColour && std::abs(x - 32) > 1; }), 0u);

    // A strand piercing the wall shows only its front half (x > 0 is in front of z = 0).
    StrandSet pierce;
    addLine(pierce, {-0.6f, 0.f, -0.6f}, {0.6f, 0.f, 0.6f}, 16);
    const Image8 half = renderStrands(pierce, meshes, o);
    EXPECT_EQ(countPixels(half, [&](int x, int, Rgb c) { return x < 30 && c != wallColour; }), 0u);
    for (int x = 35; x <= 50; ++x) EXPECT_NE(pixel(half, x, 32), wallColour) << "column " << x;

    // Perspective agrees.
    o.camera.view = PreviewCamera::View::Front;
    o.camera.perspective = true;
    const Image8 persp = renderStrands(behind, meshes, o);
    const Image8 perspMesh = renderStrands(StrandSet{}, meshes, o);
    EXPECT_EQ(persp.pixels, perspMesh.pixels);
    EXPECT_NE(renderStrands(front, meshes, o).pixels, perspMesh.pixels);
}

TEST(StrandPreview, RootToTipAndPerGuideColours) {
    StrandSet s;
    addLine(s, {-0.5f, 0.8f, 0.f}, {-0.5f, -0.8f, 0.f}, 32);  // root at the top
    addLine(s, {0.5f, 0.8f, 0.f}, {0.5f, -0.8f, 0.f}, 32);
    StrandPreviewOptions o = exact(101, 101);
    o.rootColour = {255, 0, 0};
    o.tipColour = {0, 0, 255};
    const Image8 g = renderStrands(s, {}, o);
    const Rgb nearRoot = pixel(g, 25, 12), nearTip = pixel(g, 25, 88);
    EXPECT_GT(nearRoot.r, nearRoot.b);
    EXPECT_GT(nearTip.b, nearTip.r);

    s.guideIds = {3, 4};
    o.coloring = StrandColoring::PerGuide;
    const Image8 p = renderStrands(s, {}, o);
    EXPECT_NE(pixel(p, 25, 50), pixel(p, 75, 50));
    s.guideIds = {4, 4};
    const Image8 same = renderStrands(s, {}, o);
    EXPECT_EQ(pixel(same, 25, 50), pixel(same, 75, 50));
}

TEST(StrandPreview, CaptionGoesInTheBottomStrip) {
    StrandPreviewOptions o = exact(200, 120);
    o.caption = "frame 12";
    o.textScale = 2;
    const Image8 im = renderStrands(StrandSet{}, {}, o);
    const int strip = kGlyphHeight * o.textScale + 2 * (2 * o.textScale + 2);
    const size_t inStrip = countPixels(im, [&](int x, int y, Rgb c) {
        return c == o.captionColour && y >= im.height - strip && x < 4 + 2 * 2 + textWidth(o.caption, 2);
    });
    EXPECT_GT(inStrip, 50u);
    EXPECT_EQ(countNot(im, o.background), inStrip);

    // The fit leaves the strip free: a strand spanning the whole fitted height stays above it.
    StrandSet s;
    addLine(s, {0.f, -1.f, 0.f}, {0.f, 1.f, 0.f});
    const Image8 withHair = renderStrands(s, {}, o);
    EXPECT_EQ(countPixels(withHair, [&](int x, int y, Rgb c) {
                  return y >= im.height - strip && c != o.background && c != o.captionColour;
              }),
              0u);
    EXPECT_GT(countPixels(withHair, [&](int x, int y, Rgb c) { return x == 100 && c != o.background; }), 50u);
}

TEST(StrandPreview, EmptyAndDegenerateInput) {
    StrandPreviewOptions o;
    o.width = 32;
    o.height = 24;
    const Image8 empty = renderStrands(StrandSet{}, {nullptr}, o);
    EXPECT_EQ(empty.width, 32);
    EXPECT_EQ(empty.height, 24);
    EXPECT_EQ(countNot(empty, o.background), 0u);

    // One point (zero-size bounds), far from the origin: a dot at the centre, nothing else odd.
    StrandSet dot;
    const Vec3f p{1e4f, -2e4f, 3e4f};
    dot.addStrand(&p, 1);
    const Image8 d = renderStrands(dot, {}, o);
    EXPECT_GT(countNot(d, o.background), 0u);
    EXPECT_EQ(countPixels(d, [&](int x, int y, Rgb c) { return c != o.background && (std::abs(x - 16) > 1 || std::abs(y - 12) > 1); }), 0u);

    // Two coincident points, an empty strand and a zero-size mesh do not break the fit.
    StrandSet same;
    const Vec3f two[2] = {p, p};
    same.addStrand(two, 2);
    same.addStrand(nullptr, 0);
    TriMesh flat;
    flat.vertices = {p, p, p};
    flat.triangles = {{0, 1, 2}};
    EXPECT_NO_THROW(renderStrands(same, {&flat}, o));
    o.camera.perspective = true;
    EXPECT_GT(countNot(renderStrands(dot, {}, o), o.background), 0u);
}

TEST(StrandPreview, MalformedInputIsAnError) {
    StrandSet s;
    addLine(s, {0, 0, 0}, {0, 1, 0});
    addLine(s, {1, 0, 0}, {1, 1, 0});
    s.positions[s.first(1) + 2].y = std::numeric_limits<float>::quiet_NaN();
    try {
        renderStrands(s, {}, {});
        FAIL() << "NaN accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("strand 1, point 2"), std::string::npos) << e.what();
    }
    TriMesh bad = wall(0);
    bad.triangles.push_back({0, 1, 7});
    StrandSet ok;
    addLine(ok, {0, 0, 0}, {0, 1, 0});
    try {
        renderStrands(ok, {nullptr, &bad}, {});
        FAIL() << "bad mesh accepted";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("mesh 1 'wall'"), std::string::npos) << e.what();
    }
    auto badOption = [&](auto edit) {
        StrandPreviewOptions o;
        edit(o);
        EXPECT_THROW(renderStrands(ok, {}, o), ValueError);
    };
    badOption([](StrandPreviewOptions& o) { o.width = 0; });
    badOption([](StrandPreviewOptions& o) { o.height = 20000; });
    badOption([](StrandPreviewOptions& o) { o.opacity = 0; });
    badOption([](StrandPreviewOptions& o) { o.depthShade = 2; });
    badOption([](StrandPreviewOptions& o) { o.camera.up = {0, 0, 0}; });
    badOption([](StrandPreviewOptions& o) { o.camera.fovDegrees = 180; });
    badOption([](StrandPreviewOptions& o) { o.fitBounds.extend(Vec3d{0, std::nan(""), 0}); });
    badOption([](StrandPreviewOptions& o) { o.height = 20; o.caption = "too tall"; o.textScale = 4; });
}

StrandSet randomHair(int n, int pts, unsigned seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.f, 1.f);
    StrandSet s;
    std::vector<Vec3f> p(pts);
    for (int k = 0; k < n; ++k) {
        Vec3f x{u(rng), u(rng), u(rng)};
        for (int i = 0; i < pts; ++i) {
            p[i] = x;
            x = x + Vec3f{u(rng), -1.f, u(rng)} * 0.03f;
        }
        s.addStrand(p.data(), uint32_t(pts));
        s.guideIds.push_back(k % 11);
    }
    return s;
}

TEST(StrandPreview, DeterministicBytes) {
    const StrandSet s = randomHair(3000, 24, 5);
    const TriMesh m = wall(0.f);
    for (bool persp : {false, true}) {
        StrandPreviewOptions o;
        o.camera.perspective = persp;
        o.camera.view = PreviewCamera::View::Side;
        o.coloring = StrandColoring::PerGuide;
        o.caption = "frame 7";
        const Image8 a = renderStrands(s, {&m}, o);
        const Image8 b = renderStrands(s, {&m}, o);
        EXPECT_EQ(a.pixels, b.pixels);
        EXPECT_GT(countNot(a, o.background), size_t(o.width * o.height / 10));
    }
    // maxStrands draws a deterministic subset: fewer pixels, same again on a second call.
    StrandPreviewOptions o;
    o.maxStrands = 100;
    const Image8 few = renderStrands(s, {}, o);
    EXPECT_EQ(few.pixels, renderStrands(s, {}, o).pixels);
    EXPECT_LT(countNot(few, o.background), countNot(renderStrands(s, {}, StrandPreviewOptions{}), o.background));
}

TEST(StrandPreview, FitBoundsFromTheData) {
    // Without fitBounds the data fill the picture up to the margin on the limiting axis.
    StrandSet s;
    addLine(s, {-3.f, 0.f, 0.f}, {3.f, 0.f, 0.f});
    StrandPreviewOptions o;
    o.width = 200;
    o.height = 100;
    o.camera.margin = 0.1;  // 10 px of 100
    const Image8 im = renderStrands(s, {}, o);
    int xMin = o.width, xMax = -1;
    for (int y = 0; y < im.height; ++y)
        for (int x = 0; x < im.width; ++x)
            if (pixel(im, x, y) != o.background) { xMin = std::min(xMin, x); xMax = std::max(xMax, x); }
    EXPECT_NEAR(xMin, 10, 1);
    EXPECT_NEAR(xMax, 189, 1);
    const Box3d b = previewBounds(s, {});
    EXPECT_DOUBLE_EQ(b.min.x, -3);
    EXPECT_DOUBLE_EQ(b.max.x, 3);
    EXPECT_TRUE(previewBounds(StrandSet{}, {nullptr}).empty());
}

TEST(ContactSheet, SizeLayoutAndErrors) {
    std::vector<Image8> panels;
    for (int i = 0; i < 5; ++i) panels.emplace_back(30, 20, 3, uint8_t(10 * (i + 1)));
    const Rgb gapColour{1, 2, 3};
    const Image8 sheet = contactSheet(panels, 3, 2, gapColour);
    EXPECT_EQ(sheet.width, 3 * 30 + 2 * 2);
    EXPECT_EQ(sheet.height, 2 * 20 + 2);
    EXPECT_EQ(sheet.channels, 3);
    EXPECT_EQ(pixel(sheet, 0, 0), (Rgb{10, 10, 10}));
    EXPECT_EQ(pixel(sheet, 30, 0), gapColour);                     // gap column
    EXPECT_EQ(pixel(sheet, 32 + 29, 19), (Rgb{20, 20, 20}));       // panel 1's last pixel
    EXPECT_EQ(pixel(sheet, 32, 22), (Rgb{50, 50, 50}));            // panel 4: row 1, column 1
    EXPECT_EQ(pixel(sheet, 64 + 5, 22 + 5), gapColour);            // missing sixth cell
    // More columns than panels: one row of exactly the panels.
    const Image8 row = contactSheet(panels, 10, 0);
    EXPECT_EQ(row.width, 150);
    EXPECT_EQ(row.height, 20);

    EXPECT_THROW(contactSheet({}, 2), ValueError);
    EXPECT_THROW(contactSheet(panels, 0), ValueError);
    EXPECT_THROW(contactSheet(panels, 2, -1), ValueError);
    panels[2] = Image8(31, 20, 3);
    try {
        contactSheet(panels, 2);
        FAIL();
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("panel 2"), std::string::npos) << e.what();
    }
    EXPECT_THROW(contactSheet({Image8(0, 0, 3)}, 1), ValueError);
}

}  // namespace
}  // namespace hairsr
