// SPDX-License-Identifier: GPL-3.0-or-later
// `hairsr-bake --preview`: the picture honours the scene's up axis and frames hair and
// colliders together. The procedural head and groom (core/learn/procedural.h) are written in
// millimetres with +X up, and in metres with +Y up, with the head as a collider; the preview
// PNG is decoded and its first panel checked: the head is drawn whole (not cut by the picture's
// edge) and hair lies above the head in image space.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "core/learn/procedural.h"
#include "core/scene/scene.h"
#include "io/curves/curve_formats.h"
#include "io/image/png.h"
#include "io/mesh/mesh_import.h"
#include "io/scene/scene_file.h"

using namespace hairsr;
namespace fs = std::filesystem;

namespace {

const fs::path kBin = HAIRSR_BIN_DIR;
// The caption strip along each panel's bottom: 9-pixel glyphs at text scale 2 plus 6 pixels of
// padding above and below (core/render/strand_preview.cpp).
constexpr int kCaptionStrip = 9 * 2 + 2 * 6;

/// A proper rotation taking +Y to `up` (columns a, up, a x up).
struct Turn {
    Vec3d ex, ey, ez;
    Vec3d operator()(const Vec3d& p) const { return ex * p.x + ey * p.y + ez * p.z; }
};

Turn turnTo(UpAxis axis) {
    const Vec3d u = upVector(axis);
    const Vec3d a = std::fabs(u.x) > 0.5 ? Vec3d(0, 1, 0) : Vec3d(1, 0, 0);
    return {a, u, cross(a, u)};
}

/// The procedural scene (groom on a head, the head a sphere collider, no motion) in
/// `metresPerUnit` units with +Y turned to `up`, each strand shortened to `hairScale` of its
/// length about its root; returns the scene file.
fs::path writeScene(double metresPerUnit, UpAxis up, ColliderShape headShape, double hairScale, const fs::path& dir) {
    ProceduralOptions o;
    o.denseStrands = 300;
    o.samples = 8;
    o.frames = 2;
    ProceduralScene ps = buildScene(sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, 0, 1, o));
    const Turn t = turnTo(up);
    const double k = 1.0 / metresPerUnit;
    auto map = [&](const Vec3d& p) { return t(p) * k; };
    for (size_t i = 0; i < ps.groom.strandCount(); ++i) {
        const Vec3d root(ps.groom.positions[ps.groom.offsets[i]]);
        for (uint32_t j = ps.groom.offsets[i]; j < ps.groom.offsets[i + 1]; ++j)
            ps.groom.positions[j] = Vec3f(root + (Vec3d(ps.groom.positions[j]) - root) * hairScale);
    }
    for (Vec3f& p : ps.groom.positions) p = Vec3f(map(Vec3d(p)));
    ps.groom.computeRestLengths();
    for (Vec3f& p : ps.scalp.vertices) p = Vec3f(map(Vec3d(p)));

    SceneDesc d = ps.desc;
    const double r = 0.97 * std::min({ps.spec.groom.headRadii.x, ps.spec.groom.headRadii.y, ps.spec.groom.headRadii.z});
    fs::create_directories(dir);
    d.colliders.resize(1);
    ColliderDesc& head = d.colliders[0];
    head.name = "head";
    head.shape = headShape;
    head.attach = ColliderAttach::Head;
    head.center = map(Vec3d(0, kHeadCentreY, 0));
    head.radius = r * k;
    if (headShape == ColliderShape::Mesh) {
        // A coarse head mesh (an icosphere) in the scene's units: a level set is built from it.
        writeObjMesh(dir / "head.obj", icosphereMesh(head.center, head.radius, 2));
        head.mesh.path = dir / "head.obj";
        head.voxelSize = 0.01 * k;
    }
    d.metresPerUnit = metresPerUnit;
    d.upAxis = up;
    d.sim.gravity = defaultGravity(up);
    d.headMotion = RigidMotion();
    d.frameStart = 1;
    d.frameEnd = 2;
    writeObjMesh(dir / "scalp.obj", ps.scalp);
    writeCurves(dir / "groom.hair", ps.groom, CurveFormat::CyHair);
    d.scalp.path = dir / "scalp.obj";
    d.groom.path = dir / "groom.hair";
    d.groom.format = "hair";
    d.output = dir / "out.abc";
    d.file = dir / "scene.json";
    saveScene(d, d.file);
    return d.file;
}

bool isBackground(const uint8_t* p) { return std::abs(p[0] - 36) + std::abs(p[1] - 40) + std::abs(p[2] - 48) < 12; }
// Hair: the root-to-tip browns and tans (red well above blue).
bool isHair(const uint8_t* p) { return p[0] > p[2] + 30 && !isBackground(p); }
// The shaded collider: grey (176, 168, 158 darkened by the light), lit enough that hair blended
// over the background (brown towards grey) does not pass for it.
bool isHead(const uint8_t* p) {
    return !isBackground(p) && std::abs(int(p[0]) - int(p[2])) < 24 && std::abs(int(p[0]) - int(p[1])) < 14 &&
           p[0] > 110;
}

struct Regions {
    int width = 0, height = 0;
    int headPixels = 0, headTop = 1 << 30, headBottom = -1, headLeft = 1 << 30, headRight = -1;
    int hairPixels = 0, hairAboveHead = 0;
    int edgePixels = 0;  ///< not background within 3 pixels of the drawing area's edge
};

/// The first panel (the contact sheet's top-left frame) above its caption strip.
Regions analyse(const Image8& im, int panelW, int panelH) {
    Regions r;
    r.width = panelW;
    r.height = panelH;
    const int drawH = panelH - kCaptionStrip;
    // The head's extent: rows and columns with at least 8 head-coloured pixels (a faint hair
    // edge over the background can look grey in a pixel or two, never along 8).
    std::vector<int> rows(size_t(drawH), 0), cols(size_t(panelW), 0);
    for (int y = 0; y < drawH; ++y)
        for (int x = 0; x < panelW; ++x)
            if (isHead(&im.pixels[(size_t(y) * im.width + x) * 3])) {
                ++r.headPixels;
                ++rows[size_t(y)];
                ++cols[size_t(x)];
            }
    for (int y = 0; y < drawH; ++y)
        for (int x = 0; x < panelW; ++x)
            if ((y < 3 || y >= drawH - 3 || x < 3 || x >= panelW - 3) &&
                !isBackground(&im.pixels[(size_t(y) * im.width + x) * 3]))
                ++r.edgePixels;
    for (int y = 0; y < drawH; ++y)
        if (rows[size_t(y)] >= 8) {
            r.headTop = std::min(r.headTop, y);
            r.headBottom = std::max(r.headBottom, y);
        }
    for (int x = 0; x < panelW; ++x)
        if (cols[size_t(x)] >= 8) {
            r.headLeft = std::min(r.headLeft, x);
            r.headRight = std::max(r.headRight, x);
        }
    for (int y = 0; y < drawH; ++y)
        for (int x = 0; x < panelW; ++x) {
            const uint8_t* p = &im.pixels[(size_t(y) * im.width + x) * 3];
            if (!isHair(p)) continue;
            ++r.hairPixels;
            if (y < r.headTop) ++r.hairAboveHead;
        }
    return r;
}

Regions bakePreview(double metresPerUnit, UpAxis up, ColliderShape head, double hairScale, const std::string& tag) {
    const fs::path dir = fs::temp_directory_path() / ("hairsr_test_preview_" + tag + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const fs::path scene = writeScene(metresPerUnit, up, head, hairScale, dir);
    const fs::path png = dir / "preview.png";
    const std::string cmd = (kBin / "hairsr-bake").string() + " " + scene.string() + " -o " + (dir / "out.abc").string() +
                            " --method interp-ftl --threads 2 --progress none --preview " + png.string() + " > " +
                            (dir / "log.txt").string() + " 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    Regions r;
    if (!fs::exists(png)) return r;
    const Image8 im = readPng(png);
    EXPECT_EQ(im.channels, 3);
    // Two frames: two panels of 360 x 420 side by side (plugin/cli/preview_output.cpp).
    EXPECT_EQ(im.height, 420);
    EXPECT_GE(im.width, 2 * 360);
    r = analyse(im, 360, 420);
    // Keep the picture for a person to look at when HAIRSR_KEEP_PREVIEW names a folder.
    if (const char* keep = std::getenv("HAIRSR_KEEP_PREVIEW")) fs::copy_file(png, fs::path(keep) / ("preview_" + tag + ".png"), fs::copy_options::overwrite_existing);
    fs::remove_all(dir);
    return r;
}

void expectHeadWholeUnderHair(const Regions& r, const std::string& what) {
    SCOPED_TRACE(what);
    EXPECT_GT(r.headPixels, 1000) << "the head collider is drawn";
    // Whole: nothing drawn along the drawing area's edges (the fit leaves a margin), and the
    // head's lit part clear of them.
    EXPECT_EQ(r.edgePixels, 0) << "something is cut off at the picture's edge";
    EXPECT_GT(r.headTop, 2);
    EXPECT_LT(r.headBottom, r.height - kCaptionStrip - 3);
    EXPECT_GT(r.headLeft, 2);
    EXPECT_LT(r.headRight, r.width - 3);
    EXPECT_GT(r.hairPixels, 2000);
    // Hair on top of the head: above its highest visible pixel in the picture.
    EXPECT_GT(r.hairAboveHead, 200) << "hair pixels above the head";
}

}  // namespace

TEST(CliPreview, MillimetresWithXUpShowsHairAboveTheWholeHead) {
    const Regions r = bakePreview(0.001, UpAxis::PosX, ColliderShape::Sphere, 1.0, "mm_x");
    expectHeadWholeUnderHair(r, "+X up, millimetres, sphere head");
}

TEST(CliPreview, MetresWithYUpStillWorks) {
    const Regions r = bakePreview(1.0, UpAxis::PosY, ColliderShape::Sphere, 1.0, "m_y");
    expectHeadWholeUnderHair(r, "+Y up, metres, sphere head");
}

// Short hair (a fifth of its length) covers only the top of the head: framing the hair alone
// would cut the head off at the picture's lower edge.
TEST(CliPreview, ShortHairOnAMeshHeadFramesTheWholeHead) {
    const Regions r = bakePreview(0.001, UpAxis::PosX, ColliderShape::Mesh, 0.2, "mm_x_mesh_short");
    expectHeadWholeUnderHair(r, "+X up, millimetres, mesh head, short hair");
}
