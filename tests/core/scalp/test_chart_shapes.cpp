// SPDX-License-Identifier: GPL-3.0-or-later
// Scalps far from a square: a long narrow strip over the top of the head (a mohawk) and a small
// crown patch. The geometry image (method field, the LR guide field bilinearly upsampled) must
// not fall behind interpolation from the nearest guides (interp-ftl) on them: the chart keeps the
// strip's strands spread over the grid instead of a band of a few texels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/learn/dataset_gen.h"
#include "core/learn/evaluate.h"
#include "core/learn/procedural.h"
#include "core/pipeline/colliders.h"
#include "core/pipeline/groom_setup.h"

using namespace hairsr;

namespace {

struct Shape {
    const char* name;
    double capAngle;   ///< radians from +y
    double halfWidth;  ///< the strip's |x| limit, m (0: the whole cap)
};

ProceduralScene shapedScene(const Shape& s) {
    ProceduralOptions o;
    o.denseStrands = s.halfWidth > 0 ? 3000 : 700;
    o.samples = 12;
    o.frames = 12;
    ProceduralSceneSpec spec = sampleSceneSpec(DataSplit::Bench, MotionRange::InRange, 0, 1, o);
    spec.groom.capAngle = s.capAngle;
    ProceduralScene ps = buildScene(spec);
    if (s.halfWidth > 0) {
        // Keep the strands rooted in the band and the scalp triangles inside it.
        StrandSet strip;
        for (size_t i = 0; i < ps.groom.strandCount(); ++i) {
            const Vec3f& r = ps.groom.positions[ps.groom.offsets[i]];
            if (std::fabs(r.x) < s.halfWidth) strip.addStrand(ps.groom.positions.data() + ps.groom.offsets[i], ps.groom.pointsOf(i));
        }
        strip.computeRestLengths();
        ps.groom = std::move(strip);
        TriMesh band;
        band.name = "scalp";
        band.vertices = ps.scalp.vertices;
        for (const auto& t : ps.scalp.triangles) {
            bool inside = true;
            for (int k = 0; k < 3; ++k) inside &= std::fabs(ps.scalp.vertices[size_t(t[k])].x) < 1.25 * s.halfWidth;
            if (inside) band.triangles.push_back(t);
        }
        ps.scalp = std::move(band);
    }
    return ps;
}

struct Errors {
    double field = 0, interpFtl = 0;
    double aspect = 0;
};

Errors evaluateShape(const Shape& s) {
    ProceduralScene ps = shapedScene(s);
    GroomSetup g = prepareGroom(ps.desc, ps.groom, ps.scalp, &ps.colliderMeshes[0], true);
    ColliderSet colliders = buildColliders(ps.desc, ps.colliderMeshes);
    // Converged guides (auto) and a converged reference, so the synthesis is what differs.
    const PairedFrames f = simulatePaired(ps.desc, g, &colliders, nullptr, 16);
    const std::vector<EvalMethod> methods = {{"field", Method::Field, {}, {}}, {"interp-ftl", Method::InterpFtl, {}, {}}};
    const std::vector<MethodResult> r = evaluateMethods(ps.desc, g, &colliders, f, methods);
    Errors e;
    e.field = r[0].error.mean;
    e.interpFtl = r[1].error.mean;
    // The roots' extent in UV, long side over short side (the chart keeps the scalp's aspect).
    float u0 = 1, u1 = 0, v0 = 1, v1 = 0;
    for (const Vec2f& uv : g.dense.rootUVs) {
        u0 = std::min(u0, uv.x), u1 = std::max(u1, uv.x), v0 = std::min(v0, uv.y), v1 = std::max(v1, uv.y);
    }
    e.aspect = std::max(u1 - u0, v1 - v0) / std::max(1e-6f, std::min(u1 - u0, v1 - v0));
    const GridSpec& lr = g.upres->options().lr;
    std::printf("%s: %zu strands, %zu guides, roots' UV aspect %.1f, LR grid %d x %d, field %.3f mm, interp-ftl %.3f mm (%.3fx)\n",
                s.name, g.dense.strandCount(), g.guides.strandCount(), e.aspect, lr.width, lr.height, 1e3 * e.field,
                1e3 * e.interpFtl, e.field / e.interpFtl);
    return e;
}

}  // namespace

// A strip (roots' UV aspect about 5: on the whole UV square the roots would cover a band of
// about 16 x 3 LR texels, and field fell behind interp-ftl, 1.043x). upres.grid "auto" adapts the
// grids to the roots' window with square texels (core/gi/grid.h, adaptGrids), which brings field
// back under interp-ftl (0.989x when written).
TEST(ChartShapes, TheGeometryImageKeepsUpWithInterpolationOnAStripScalp) {
    const Errors e = evaluateShape({"strip", 1.2, 0.02});
    EXPECT_GT(e.aspect, 4);  // a strip, long and narrow, in UV too
    ASSERT_GT(e.interpFtl, 1e-4);
    EXPECT_LE(e.field, e.interpFtl);
}

TEST(ChartShapes, TheGeometryImageKeepsUpWithInterpolationOnACrownPatch) {
    const Errors e = evaluateShape({"crown", 0.5, 0});
    EXPECT_LT(e.aspect, 1.5);  // a round patch
    ASSERT_GT(e.interpFtl, 1e-4);
    EXPECT_LE(e.field, e.interpFtl);
}
