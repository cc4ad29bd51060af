// SPDX-License-Identifier: GPL-3.0-or-later
// Scalps far from a square: a long narrow strip over the top of the head (a mohawk) and a small
// crown patch. The geometry image (method field, the LR guide field bilinearly upsampled) must
// not fall behind interpolation from the nearest guides (interp-ftl) on them: the chart keeps the
// strip's strands spread over the grid instead of a band of a few texels.
#include <gtest/gtest.h>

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
    const Box3f b = g.scalpPatch.bounds();
    (void)b;
    std::printf("%s: %zu strands, %zu guides, field %.3f mm, interp-ftl %.3f mm (%.2fx)\n", s.name,
                g.dense.strandCount(), g.guides.strandCount(), 1e3 * e.field, 1e3 * e.interpFtl, e.field / e.interpFtl);
    return e;
}

}  // namespace

TEST(ChartShapes, TheGeometryImageKeepsUpWithInterpolationOnAStripScalp) {
    const Errors e = evaluateShape({"strip", 1.2, 0.02});
    ASSERT_GT(e.interpFtl, 1e-4);
    EXPECT_LE(e.field, e.interpFtl);
}

TEST(ChartShapes, TheGeometryImageKeepsUpWithInterpolationOnACrownPatch) {
    const Errors e = evaluateShape({"crown", 0.5, 0});
    ASSERT_GT(e.interpFtl, 1e-4);
    EXPECT_LE(e.field, e.interpFtl);
}
