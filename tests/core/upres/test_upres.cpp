// SPDX-License-Identifier: GPL-3.0-or-later
// Dense strands from guides: every method at the guide roots, under rigid head motion, with
// lengths; determinism; growing grooms; bad input.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include "core/base/error.h"
#include "core/gi/guide_select.h"
#include "core/upres/grow.h"
#include "core/upres/post_process.h"
#include "core/upres/upres.h"
#include "tests/core/scalp/test_geometry.h"

using namespace hairsr;

namespace {

constexpr uint32_t kSamples = 8;

const Scalp& cap() {
    static Scalp s = Scalp::build(testgeo::sphereCap(1.0, 12, 32, M_PI / 2));
    return s;
}

StrandSet guidesRest() { return testgeo::radialGroom(80, kSamples, 0.5, 1.0, M_PI / 2.6, 1); }

/// The guides' first strands copied (unflagged), then more strands.
StrandSet denseRest(const StrandSet& guides) {
    StrandSet d;
    for (size_t g = 0; g < guides.strandCount(); ++g) d.addStrand(guides.positions.data() + guides.first(g), kSamples);
    StrandSet more = testgeo::radialGroom(400, kSamples, 0.45, 1.0, M_PI / 2.6, 2);
    for (size_t s = 0; s < more.strandCount(); ++s) d.addStrand(more.positions.data() + more.first(s), kSamples);
    d.computeRestLengths();
    return d;
}

/// A length-preserving "simulation": each guide rotated rigidly about its root, by an angle
/// that varies over the head, then the head transform.
std::vector<Vec3f> simulate(const StrandSet& guides, const RigidTransform& head) {
    std::vector<Vec3f> out(guides.positions.size());
    for (size_t g = 0; g < guides.strandCount(); ++g) {
        Vec3d root(guides.positions[guides.first(g)]);
        Quatd q = Quatd::fromAxisAngle({root.y + 0.3, -root.x, 0.1}, 0.4 + 0.3 * root.x);
        for (uint32_t j = 0; j < kSamples; ++j) {
            Vec3d p(guides.positions[guides.first(g) + j]);
            out[guides.first(g) + j] = Vec3f(head.apply(root + q.rotate(p - root)));
        }
    }
    return out;
}

double strandError(const std::vector<Vec3f>& a, size_t sa, const std::vector<Vec3f>& b, size_t sb) {
    double e = 0;
    for (uint32_t j = 0; j < kSamples; ++j)
        e = std::max(e, distance(Vec3d(a[sa * kSamples + j]), Vec3d(b[sb * kSamples + j])));
    return e;
}

}  // namespace

TEST(Upres, MethodNamesRoundTrip) {
    for (Method m : upresMethods()) EXPECT_EQ(parseMethod(methodName(m)), m);
    EXPECT_THROW(parseMethod("cubic"), ValueError);
}

TEST(Upres, ReconstructionAtGuideRootsGivesTheGuides) {
    StrandSet guides = guidesRest();
    UpresOptions opt;
    opt.lr = {16, 16};
    opt.hr = {32, 32};
    Upres up(cap(), guides, denseRest(guides), opt);
    RigidTransform head{Quatd::fromAxisAngle({0, 0, 1}, 0.3), {0.1, 0, 0}};
    std::vector<Vec3f> sim = simulate(guides, head);
    for (Method m : {Method::Interp, Method::InterpFtl, Method::Follow, Method::Delaunay}) {
        std::vector<Vec3f> out = up.apply(m, sim, head);
        double worst = 0;
        for (size_t g = 0; g < up.guideCount(); ++g) worst = std::max(worst, strandError(out, g, sim, g));
        EXPECT_LT(worst, 2e-5) << methodName(m);
    }
    // Image methods (the root's colour or deformation read from the HR image) are exact at
    // strands marked as guides (snapped), and close otherwise.
    for (Method m : {Method::Field, Method::Paper, Method::PaperTri}) {
        std::vector<Vec3f> out = up.apply(m, sim, head);
        double worst = 0;
        for (size_t g = 0; g < up.guideCount(); ++g) worst = std::max(worst, strandError(out, g, sim, g));
        EXPECT_LT(worst, 0.25) << methodName(m);  // guides swing by up to ~0.3
    }
    StrandSet dense = denseRest(guides);
    std::vector<uint32_t> ids(guides.strandCount());
    for (size_t g = 0; g < ids.size(); ++g) ids[g] = uint32_t(g);
    StrandSet picked = extractGuides(dense, ids);
    Upres snapped(cap(), picked, dense, opt);
    for (Method m : upresMethods()) {
        std::vector<Vec3f> out = snapped.apply(m, sim, head);
        for (size_t g = 0; g < snapped.guideCount(); ++g) ASSERT_LT(strandError(out, g, sim, g), 1e-5) << methodName(m);
    }
}

TEST(Upres, RootFrameMethodsFollowRigidHeadMotion) {
    StrandSet guides = guidesRest();
    StrandSet dense = denseRest(guides);
    Upres up(cap(), guides, dense, {});
    RigidTransform head{Quatd::fromAxisAngle({1, 0.5, 0}, 0.8), {0.5, -0.2, 0.3}};
    std::vector<Vec3f> sim(guides.positions.size());
    for (size_t i = 0; i < sim.size(); ++i) sim[i] = Vec3f(head.apply(Vec3d(guides.positions[i])));
    std::vector<Vec3f> expect(dense.positions.size());
    for (size_t i = 0; i < expect.size(); ++i) expect[i] = Vec3f(head.apply(Vec3d(dense.positions[i])));
    for (Method m : {Method::Field, Method::Delaunay}) {
        std::vector<Vec3f> out = up.apply(m, sim, head);
        double worst = 0;
        for (size_t i = 0; i < out.size(); ++i) worst = std::max(worst, distance(Vec3d(out[i]), Vec3d(expect[i])));
        EXPECT_LT(worst, 1e-5) << methodName(m);
    }
    // DCC interpolation blends world-space displacements: a rotated head bends its children.
    std::vector<Vec3f> interp = up.apply(Method::Interp, sim, head);
    double worst = 0;
    for (size_t i = 0; i < interp.size(); ++i) worst = std::max(worst, distance(Vec3d(interp[i]), Vec3d(expect[i])));
    EXPECT_GT(worst, 1e-3);
}

TEST(Upres, InterpFtlKeepsRestLengthsAndInterpDoesNot) {
    StrandSet guides = guidesRest();
    Upres up(cap(), guides, denseRest(guides), {});
    std::vector<Vec3f> sim = simulate(guides, {});
    std::vector<Vec3f> raw = up.apply(Method::Interp, sim, {});
    std::vector<Vec3f> ftl = up.apply(Method::InterpFtl, sim, {});
    EXPECT_GT(maxLengthError(raw, up.denseOffsets(), up.denseRestLengths()), 1e-3);
    EXPECT_LT(maxLengthError(ftl, up.denseOffsets(), up.denseRestLengths()), 1e-5);
    // Every method's output post-processes to exact lengths outside the head.
    SignedDistance sdf = testgeo::SphereSdf{{0, 0, 0}, 1.0};
    for (Method m : upresMethods()) {
        std::vector<Vec3f> out = up.apply(m, sim, {});
        for (const Vec3f& p : out) ASSERT_TRUE(isFinite(p)) << methodName(m);
        PostProcessOptions po;
        po.margin = 0.005;
        po.maxIterations = 8;
        PostProcessReport rep = postProcess(out, up.denseOffsets(), up.denseRestLengths(), &sdf, po);
        EXPECT_GE(rep.minSignedDistance, po.margin - po.collisionTolerance) << methodName(m);
        // The paper blends world positions, roots included: on a curved scalp its roots sink
        // below the surface (a chord), and a root inside the head cannot always reach the
        // outside within its first segment's rest length. Every other method keeps its roots.
        if (m != Method::Paper && m != Method::PaperTri)
            EXPECT_TRUE(rep.converged) << methodName(m) << ": " << rep.iterations << " rounds, length error "
                                       << rep.maxLengthError << ", min SDF " << rep.minSignedDistance;
    }
}

TEST(Upres, ImagesHaveTheDocumentedLayout) {
    StrandSet guides = guidesRest();
    UpresOptions opt;
    opt.lr = {8, 12};
    opt.hr = {16, 24};
    Upres up(cap(), guides, denseRest(guides), opt);
    std::vector<Vec3f> sim = simulate(guides, {});
    GeometryImage lr = up.lrDeformation(sim, {});
    EXPECT_EQ(lr.width, 8);
    EXPECT_EQ(lr.height, 12);
    EXPECT_EQ(lr.channels, int(3 * kSamples));
    EXPECT_EQ(lr.data.size(), size_t(3 * kSamples * 8 * 12));
    EXPECT_EQ(lr.mask, up.lrMask());
    for (int c = 0; c < 3; ++c)  // roots do not move in the root frame
        for (size_t t = 0; t < lr.texels(); ++t) ASSERT_NEAR(lr.at(c, t), 0, 1e-5);
    GeometryImage hr = up.upsample(lr);
    EXPECT_EQ(hr.width, 16);
    GeometryImage paper = up.lrPaper(sim);
    EXPECT_EQ(paper.mode, GiMode::Paper);
    EXPECT_THROW(up.upsample(hr), ValueError);
    EXPECT_THROW(up.fromField(lr, sim, {}), ValueError);
}

TEST(Upres, IsDeterministicAcrossThreadCounts) {
    StrandSet guides = guidesRest();
    std::vector<Vec3f> sim = simulate(guides, {});
    std::vector<std::vector<Vec3f>> runs;
    for (int threads : {1, 2}) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        Upres up(cap(), guides, denseRest(guides), {});
        runs.push_back(up.apply(Method::Field, sim, {}));
        std::vector<Vec3f> f = up.apply(Method::InterpFtl, sim, {});
        runs.back().insert(runs.back().end(), f.begin(), f.end());
    }
    EXPECT_EQ(runs[0], runs[1]);
}

TEST(Upres, BadInputIsAValueError) {
    StrandSet guides = guidesRest();
    Upres up(cap(), guides, denseRest(guides), {});
    std::vector<Vec3f> sim = simulate(guides, {});
    sim.pop_back();
    EXPECT_THROW(up.apply(Method::Interp, sim, {}), ValueError);
    sim = simulate(guides, {});
    sim[5].y = NAN;
    EXPECT_THROW(up.apply(Method::Field, sim, {}), ValueError);
    StrandSet other = testgeo::radialGroom(10, 5, 0.5, 1.0, 1.0, 3);
    EXPECT_THROW(Upres(cap(), guides, other, {}), ValueError);
    UpresOptions opt;
    opt.interpNeighbours = 9;
    EXPECT_THROW(Upres(cap(), guides, denseRest(guides), opt), ValueError);
    opt = {};
    opt.lr = {0, 4};
    EXPECT_THROW(Upres(cap(), guides, denseRest(guides), opt), ValueError);
    EXPECT_THROW(Upres(Scalp(), guides, guides, {}), ValueError);
}

TEST(Grow, FromGuidesIsDeterministicAndOnTheScalp) {
    StrandSet guides = guidesRest();
    StrandSet a = growFromGuides(cap(), guides, 500, 7);
    StrandSet b = growFromGuides(cap(), guides, 500, 7);
    EXPECT_EQ(a.positions, b.positions);
    ASSERT_EQ(a.strandCount(), 500u);
    EXPECT_NO_THROW(a.validate("grown"));
    for (size_t s = 0; s < a.strandCount(); ++s) {
        Vec3d root(a.positions[a.first(s)]);
        ASSERT_NEAR(length(root), 1.0, 0.01);       // on the (polygonal) unit cap
        ASSERT_NEAR(a.strandLength(s), 0.5, 0.01);  // radial guides of length 0.5
        ASSERT_GE(a.guideIds[s], 0);
        // Radial guides blend to a radial child.
        Vec3d dir = normalizedOr(Vec3d(a.positions[a.first(s) + kSamples - 1]) - root, Vec3d());
        ASSERT_GT(dot(dir, normalizedOr(root, Vec3d())), 0.99);
    }
    EXPECT_THROW(growFromGuides(cap(), guides, 0), ValueError);
}

TEST(Grow, FollowHairsOffsetTheGuideWithinTheRadius) {
    StrandSet guides = guidesRest();
    StrandSet f = growFollowHairs(guides, 5, 0.02, 3, &cap());
    ASSERT_EQ(f.strandCount(), guides.strandCount() * 5);
    ASSERT_EQ(f.roots.size(), f.strandCount());
    for (size_t s = 0; s < f.strandCount(); ++s) {
        size_t g = size_t(f.guideIds[s]);
        Vec3d off = Vec3d(f.positions[f.first(s)]) - Vec3d(guides.positions[guides.first(g)]);
        ASSERT_LE(length(off), 0.02 + 1e-6);
        for (uint32_t j = 1; j < kSamples; ++j)  // the same offset along the strand
            ASSERT_LT(distance(Vec3d(f.positions[f.first(s) + j]) - Vec3d(guides.positions[guides.first(g) + j]), off), 1e-5);
    }
    // Follow moves every follower with its guide, translated.
    Upres up(cap(), guides, f, {});
    std::vector<Vec3f> sim = simulate(guides, {});
    std::vector<Vec3f> out = up.apply(Method::Follow, sim, {});
    for (size_t s = 0; s < f.strandCount(); ++s) {
        size_t g = size_t(f.guideIds[s]);
        Vec3d off = Vec3d(f.positions[f.first(s)]) - Vec3d(guides.positions[guides.first(g)]);
        ASSERT_LT(distance(Vec3d(out[s * kSamples + 3]) - Vec3d(sim[g * kSamples + 3]), off), 1e-5);
    }
    EXPECT_THROW(growFollowHairs(guides, 2, -1.0), ValueError);
}
