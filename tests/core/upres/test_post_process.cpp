// SPDX-License-Identifier: GPL-3.0-or-later
// Post-process: follow-the-leader length projection and collision projection.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <random>

#include <tbb/global_control.h>

#include "core/base/error.h"
#include "core/base/progress.h"
#include "core/collide/analytic.h"
#include "core/collide/collider_query.h"
#include "core/collide/mesh_level_set.h"
#include "core/upres/post_process.h"
#include "tests/core/collide/mesh_shapes.h"
#include "tests/core/scalp/test_geometry.h"

using namespace hairsr;

namespace {

struct Polylines {
    std::vector<Vec3f> positions;
    std::vector<uint32_t> offsets{0};
    std::vector<float> rest;
};

Polylines randomPolylines(size_t strands, uint32_t samples, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<float> U(-1, 1), L(0.01f, 0.2f);
    Polylines p;
    for (size_t s = 0; s < strands; ++s) {
        Vec3f x(U(rng), U(rng), U(rng));
        for (uint32_t j = 0; j < samples; ++j) {
            if (j) x += Vec3f(U(rng), U(rng), U(rng)) * 0.1f;
            p.positions.push_back(x);
            p.rest.push_back(j ? L(rng) : 0.0f);
        }
        p.offsets.push_back(uint32_t(p.positions.size()));
    }
    return p;
}

}  // namespace

TEST(LengthProjection, RestoresEveryRestLengthExactly) {
    Polylines p = randomPolylines(200, 16, 1);
    std::vector<Vec3f> before = p.positions;
    lengthProjection(p.positions, p.offsets, p.rest);
    for (size_t s = 0; s + 1 < p.offsets.size(); ++s) {
        EXPECT_EQ(p.positions[p.offsets[s]], before[p.offsets[s]]);  // root untouched
        for (uint32_t i = p.offsets[s] + 1; i < p.offsets[s + 1]; ++i) {
            double L = distance(Vec3d(p.positions[i]), Vec3d(p.positions[i - 1]));
            ASSERT_NEAR(L, p.rest[i], 1e-6);
            // Follow-the-leader: point i lies on the ray from its (new) parent through its old spot.
            Vec3d a = normalizedOr(Vec3d(p.positions[i]) - Vec3d(p.positions[i - 1]), Vec3d());
            Vec3d b = normalizedOr(Vec3d(before[i]) - Vec3d(p.positions[i - 1]), Vec3d());
            ASSERT_GT(dot(a, b), 1 - 1e-5);
        }
    }
    EXPECT_LT(maxLengthError(p.positions, p.offsets, p.rest), 1e-5);
    // Idempotent.
    std::vector<Vec3f> once = p.positions;
    lengthProjection(p.positions, p.offsets, p.rest);
    for (size_t i = 0; i < once.size(); ++i) ASSERT_LT(distance(Vec3d(once[i]), Vec3d(p.positions[i])), 1e-5);
}

TEST(LengthProjection, CoincidentPointsAndZeroLengthsStayFinite) {
    std::vector<Vec3f> pos = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {0, 0, 1}};
    std::vector<uint32_t> off = {0, 4};
    std::vector<float> rest = {0, 0.5f, 0.0f, 0.5f};
    lengthProjection(pos, off, rest);
    for (const Vec3f& p : pos) ASSERT_TRUE(isFinite(p));
    EXPECT_NEAR(distance(Vec3d(pos[1]), Vec3d(pos[0])), 0.5, 1e-6);
    EXPECT_NEAR(distance(Vec3d(pos[2]), Vec3d(pos[1])), 0.0, 1e-6);
    EXPECT_NEAR(distance(Vec3d(pos[3]), Vec3d(pos[2])), 0.5, 1e-6);
    EXPECT_THROW(lengthProjection(pos, off, std::vector<float>(3)), ValueError);
    EXPECT_THROW(lengthProjection(pos, {0, 3}, rest), ValueError);
}

TEST(PostProcess, NoSampleStaysInsideTheColliderAndLengthsHold) {
    testgeo::SphereSdf head{{0, 0, 0}, 1.0};
    // Roots on the sphere, strands that dive into it (as interpolation between guides on
    // opposite sides of a head does).
    Polylines p;
    std::mt19937_64 rng(2);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int s = 0; s < 300; ++s) {
        Vec3d n = normalizedOr(Vec3d(U(rng), U(rng), std::fabs(U(rng)) + 0.2), Vec3d(0, 0, 1));
        Vec3d dive = normalizedOr(Vec3d(U(rng), U(rng), U(rng)) * 0.5 - n, -n);
        for (int j = 0; j < 12; ++j) {
            p.positions.push_back(Vec3f(n + dive * (0.06 * j)));
            p.rest.push_back(j ? 0.06f : 0.0f);
        }
        p.offsets.push_back(uint32_t(p.positions.size()));
    }
    SignedDistance sdf = head;
    PostProcessOptions opt;
    opt.margin = 0.01;
    opt.maxIterations = 8;
    PostProcessReport rep = postProcess(p.positions, p.offsets, p.rest, &sdf, opt);
    EXPECT_TRUE(rep.lengthsRun);
    EXPECT_TRUE(rep.collisionsRun);
    EXPECT_GT(rep.samplesPushed, 1000u);
    for (size_t s = 0; s + 1 < p.offsets.size(); ++s)
        for (uint32_t i = p.offsets[s] + 1; i < p.offsets[s + 1]; ++i)
            ASSERT_GE(head(Vec3d(p.positions[i]), nullptr), opt.margin - opt.collisionTolerance)
                << "strand " << s << " sample " << i - p.offsets[s];
    EXPECT_GE(rep.minSignedDistance, opt.margin - opt.collisionTolerance);
    EXPECT_TRUE(rep.converged) << rep.iterations << " rounds, length error " << rep.maxLengthError;
    EXPECT_LE(maxLengthError(p.positions, p.offsets, p.rest), opt.lengthTolerance);
}

TEST(PostProcess, EvenWithOneRoundEverySampleEndsOutside) {
    testgeo::SphereSdf head{{0, 0, 0}, 1.0};
    Polylines p;
    for (int j = 0; j < 30; ++j) {  // straight through the centre
        p.positions.push_back(Vec3f(0, 0, float(1.0 - 0.1 * j)));
        p.rest.push_back(j ? 0.1f : 0.0f);
    }
    p.offsets.push_back(30);
    SignedDistance sdf = head;
    PostProcessOptions opt;
    opt.maxIterations = 1;
    opt.margin = 0.02;
    PostProcessReport rep = postProcess(p.positions, p.offsets, p.rest, &sdf, opt);
    for (size_t i = 1; i < p.positions.size(); ++i)
        ASSERT_GE(head(Vec3d(p.positions[i]), nullptr), opt.margin - 1e-6);
    EXPECT_EQ(rep.iterations, 1);
    EXPECT_EQ(rep.samplesInside, 0u);  // lengths gave way, every sample is outside
}

TEST(PostProcess, SamplesThatCannotLeaveAreCountedAndTheirDepthReported) {
    // A collider that fills all space: nothing can be pushed out, and the report must say so
    // (every non-root sample, 1 unit deep) instead of claiming the hair is outside.
    Polylines p = randomPolylines(12, 5, 9);
    SignedDistance everywhere = [](const Vec3d&, Vec3d* n) {
        if (n) *n = Vec3d(0, 0, 1);
        return -1.0;
    };
    PostProcessOptions opt;
    opt.margin = 0.01;
    const PostProcessReport rep = postProcess(p.positions, p.offsets, p.rest, &everywhere, opt);
    EXPECT_FALSE(rep.converged);
    EXPECT_EQ(rep.samplesInside, p.positions.size() - 12);
    EXPECT_EQ(rep.minSignedDistance, -1.0);
    // A collider far away leaves nothing inside.
    SignedDistance far = testgeo::SphereSdf{{100, 0, 0}, 1};
    EXPECT_EQ(postProcess(p.positions, p.offsets, p.rest, &far, opt).samplesInside, 0u);
}

TEST(PostProcess, StagesAreSkippedWhenNotNeeded) {
    Polylines p = randomPolylines(20, 6, 3);
    std::vector<Vec3f> before = p.positions;
    PostProcessReport none = postProcess(p.positions, p.offsets, {}, nullptr);
    EXPECT_FALSE(none.lengthsRun);
    EXPECT_FALSE(none.collisionsRun);
    EXPECT_EQ(p.positions, before);
    PostProcessReport len = postProcess(p.positions, p.offsets, p.rest, nullptr);
    EXPECT_TRUE(len.lengthsRun);
    EXPECT_FALSE(len.collisionsRun);
    EXPECT_TRUE(len.converged);
    EXPECT_LT(len.maxLengthError, 1e-5);
    // A collider far away changes nothing once lengths hold.
    SignedDistance far = testgeo::SphereSdf{{100, 0, 0}, 1};
    std::vector<Vec3f> fixed = p.positions;
    PostProcessReport rep = postProcess(p.positions, p.offsets, p.rest, &far);
    EXPECT_EQ(rep.samplesPushed, 0u);
    for (size_t i = 0; i < fixed.size(); ++i) ASSERT_LT(distance(Vec3d(fixed[i]), Vec3d(p.positions[i])), 1e-5);
    PostProcessOptions off;
    off.collisions = false;
    off.lengths = false;
    EXPECT_FALSE(postProcess(p.positions, p.offsets, p.rest, &far, off).collisionsRun);
}

TEST(PostProcess, BadInputAndCancel) {
    Polylines p = randomPolylines(5, 4, 4);
    PostProcessOptions bad;
    bad.margin = -1;
    EXPECT_THROW(postProcess(p.positions, p.offsets, p.rest, nullptr, bad), ValueError);
    bad = {};
    bad.maxIterations = 0;
    EXPECT_THROW(postProcess(p.positions, p.offsets, p.rest, nullptr, bad), ValueError);
    std::vector<float> negative = p.rest;
    negative[2] = -0.1f;
    EXPECT_THROW(postProcess(p.positions, p.offsets, negative, nullptr), ValueError);
    std::vector<Vec3f> nan = p.positions;
    nan[3].x = NAN;
    EXPECT_THROW(postProcess(nan, p.offsets, p.rest, nullptr), ValueError);
    Progress progress;
    progress.requestCancel();
    EXPECT_THROW(postProcess(p.positions, p.offsets, p.rest, nullptr, {}, &progress), Cancelled);
    EXPECT_EQ(uniformOffsets(3, 4), (std::vector<uint32_t>{0, 4, 8, 12}));
}

TEST(PostProcess, StrandOrderChangesNoResult) {
    // Strands are processed in a spatial order of their roots; each strand's result must be the
    // one it gets alone, wherever it sits in the arrays. Strands of several lengths, some empty
    // or a single point, reversed in the second run.
    testgeo::SphereSdf head{{0, 0, 0}, 1.0};
    Polylines p;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int s = 0; s < 400; ++s) {
        const int samples = s % 37 == 0 ? 0 : (s % 23 == 0 ? 1 : 4 + s % 9);
        Vec3d n = normalizedOr(Vec3d(U(rng), U(rng), U(rng)), Vec3d(0, 0, 1));
        Vec3d dive = normalizedOr(Vec3d(U(rng), U(rng), U(rng)) * 0.7 - n, -n);
        for (int j = 0; j < samples; ++j) {
            p.positions.push_back(Vec3f(n * 1.001 + dive * (0.05 * j)));
            p.rest.push_back(j ? 0.05f : 0.0f);
        }
        p.offsets.push_back(uint32_t(p.positions.size()));
    }
    Polylines r;  // the same strands, last first
    const size_t n = p.offsets.size() - 1;
    for (size_t k = 0; k < n; ++k) {
        const size_t s = n - 1 - k;
        for (uint32_t i = p.offsets[s]; i < p.offsets[s + 1]; ++i) {
            r.positions.push_back(p.positions[i]);
            r.rest.push_back(p.rest[i]);
        }
        r.offsets.push_back(uint32_t(r.positions.size()));
    }
    SignedDistance sdf = head;
    PostProcessOptions opt;
    opt.margin = 0.01;
    opt.maxIterations = 1;  // one round: every strand is visited exactly once per run
    const PostProcessReport a = postProcess(p.positions, p.offsets, p.rest, &sdf, opt);
    const PostProcessReport b = postProcess(r.positions, r.offsets, r.rest, &sdf, opt);
    EXPECT_GT(a.samplesPushed, 100u);
    EXPECT_EQ(a.samplesPushed, b.samplesPushed);
    EXPECT_EQ(a.minSignedDistance, b.minSignedDistance);
    EXPECT_EQ(a.maxLengthError, b.maxLengthError);
    for (size_t k = 0; k < n; ++k) {
        const size_t s = n - 1 - k;
        ASSERT_EQ(p.offsets[s + 1] - p.offsets[s], r.offsets[k + 1] - r.offsets[k]);
        for (uint32_t i = 0; i < p.offsets[s + 1] - p.offsets[s]; ++i) {
            const Vec3f x = p.positions[p.offsets[s] + i], y = r.positions[r.offsets[k] + i];
            ASSERT_TRUE(x.x == y.x && x.y == y.y && x.z == y.z) << "strand " << s << " sample " << i;
        }
    }
}

namespace {

/// Strands rooted on the unit sphere, some diving into it and some standing out, with rest
/// lengths that differ from their current lengths (so length projection moves every sample).
Polylines headStrands(int strands, int samples, uint64_t seed) {
    Polylines p;
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int s = 0; s < strands; ++s) {
        Vec3d n = normalizedOr(Vec3d(U(rng), U(rng), U(rng)), Vec3d(0, 0, 1));
        Vec3d dir = normalizedOr(Vec3d(U(rng), U(rng), U(rng)) * 0.8 + n * (s % 3 == 0 ? -1.0 : 0.6), n);
        for (int j = 0; j < samples; ++j) {
            p.positions.push_back(Vec3f(n + dir * (0.05 * j) + Vec3d(U(rng), U(rng), U(rng)) * 0.004));
            p.rest.push_back(j ? 0.05f + 0.002f * float(j % 3) : 0.0f);
        }
        p.offsets.push_back(uint32_t(p.positions.size()));
    }
    return p;
}

/// A sphere with a ripple (Lipschitz constant below 1.3), counting its queries.
struct CountingBumpySdf {
    std::atomic<size_t>* queries;
    double operator()(const Vec3d& p, Vec3d* normal) const {
        ++*queries;
        const double l = length(p);
        const double ripple = 0.02 * std::sin(12.0 * p.x) * std::cos(9.0 * p.z);
        if (normal) *normal = normalizedOr(p, Vec3d(0, 0, 1));
        return l - 1.0 + ripple;
    }
};

/// Two post-processes of the same input that must agree: pushes, passes, length errors, what
/// was left inside.
void expectSameOutcome(const PostProcessReport& a, const PostProcessReport& b) {
    EXPECT_EQ(a.samplesPushed, b.samplesPushed);
    EXPECT_EQ(a.iterations, b.iterations);
    EXPECT_EQ(a.maxLengthError, b.maxLengthError);
    EXPECT_EQ(a.samplesInside, b.samplesInside);
    EXPECT_EQ(a.converged, b.converged);
}

bool sameBits(const std::vector<Vec3f>& a, const std::vector<Vec3f>& b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (!(a[i].x == b[i].x && a[i].y == b[i].y && a[i].z == b[i].z)) return false;
    return true;
}

}  // namespace

TEST(PostProcess, SkippingQueriesOfFarSamplesChangesNoPositionAndIsThreadIndependent) {
    // The path that skips the queries of samples a Lipschitz bound proves outside the margin
    // against the one that queries every sample (sdfLipschitz = 0, the post-process as it was):
    // the same bits, the same pushes and length errors, fewer queries; and 1 thread against 2.
    const Polylines input = headStrands(600, 24, 9);
    std::atomic<size_t> queries{0};
    SignedDistance sdf = CountingBumpySdf{&queries};
    PostProcessOptions every;
    every.margin = 0.01;
    every.sdfLipschitz = 0;
    PostProcessOptions skip = every;
    skip.sdfLipschitz = 2.0;
    Polylines a = input, b = input;
    const PostProcessReport ra = postProcess(a.positions, a.offsets, a.rest, &sdf, every);
    const size_t everyQueries = queries.exchange(0);
    const PostProcessReport rb = postProcess(b.positions, b.offsets, b.rest, &sdf, skip);
    const size_t skipQueries = queries.exchange(0);
    EXPECT_GT(ra.samplesPushed, 100u);
    EXPECT_TRUE(sameBits(a.positions, b.positions));
    expectSameOutcome(ra, rb);
    EXPECT_LT(skipQueries, everyQueries * 9 / 10) << "far samples must not be queried";
    std::vector<std::vector<Vec3f>> byThreads;
    for (int threads : {1, 2}) {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, size_t(threads));
        Polylines t = input;
        postProcess(t.positions, t.offsets, t.rest, &sdf, skip);
        byThreads.push_back(t.positions);
    }
    EXPECT_TRUE(sameBits(byThreads[0], byThreads[1]));
    EXPECT_TRUE(sameBits(byThreads[0], b.positions));
    skip.sdfLipschitz = -1;
    EXPECT_THROW(postProcess(b.positions, b.offsets, b.rest, &sdf, skip), ValueError);
}

TEST(PostProcess, AGivenStrandOrderChangesNoResultAndMustBeAPermutation) {
    const Polylines input = headStrands(300, 12, 4);
    testgeo::SphereSdf head{{0, 0, 0}, 1.0};
    SignedDistance sdf = head;
    PostProcessOptions opt;
    opt.margin = 0.01;
    Polylines a = input, b = input;
    const std::vector<uint32_t> order = spatialOrder(input.positions, input.offsets);
    ASSERT_EQ(order.size(), 300u);
    postProcess(a.positions, a.offsets, a.rest, &sdf, opt);
    std::vector<uint32_t> reversed(order.rbegin(), order.rend());
    opt.order = &reversed;
    postProcess(b.positions, b.offsets, b.rest, &sdf, opt);
    EXPECT_TRUE(sameBits(a.positions, b.positions));
    std::vector<uint32_t> twice = order;
    twice[1] = twice[0];
    opt.order = &twice;
    EXPECT_THROW(postProcess(b.positions, b.offsets, b.rest, &sdf, opt), ValueError);
    std::vector<uint32_t> shortOrder(order.begin(), order.end() - 1);
    opt.order = &shortOrder;
    EXPECT_THROW(postProcess(b.positions, b.offsets, b.rest, &sdf, opt), ValueError);
}

TEST(PostProcess, TheInlinedColliderQueryMovesEverySampleAsTheSetDoes) {
    // The bake's form (a ColliderQuery with bounding boxes and block minima, normals asked at
    // once) against the plain one (a SignedDistance calling ColliderSet::signedDistance, every
    // skip but the Lipschitz one off): the same bits, pushes, rounds and length errors; and the
    // same on 1 and 2 threads.
    ColliderSet set;
    set.add(makeMeshCollider(test::icosphere({0, 0, 0}, 1.0, 3), 0.04));
    set.add(std::make_unique<CapsuleCollider>(Vec3d(0, -1.9, 0), Vec3d(0, -0.9, 0), 0.35));
    RigidTransform t;
    t.rotation = Quatd::fromAxisAngle(Vec3d(0.3, 1.0, 0.2), 0.4);
    t.translation = Vec3d(0.01, -0.02, 0.015);
    set.setTransforms({t, t});
    const Polylines input = headStrands(800, 24, 21);
    PostProcessOptions opt;
    opt.margin = 0.01;
    SignedDistance exact = [&set](const Vec3d& p, Vec3d* n) { return set.signedDistance(p, n); };
    ColliderQuery query(set);
    std::vector<Box3d> boxes;
    for (size_t c = 0; c < set.size(); ++c) boxes.push_back(worldBounds(set[c]));
    query.setBounds(boxes, 2 * opt.margin);
    Polylines a = input, b = input;
    const PostProcessReport ra = postProcess(a.positions, a.offsets, a.rest, &exact, opt);
    const PostProcessReport rb = postProcess(b.positions, b.offsets, b.rest, &query, opt);
    EXPECT_GT(ra.samplesPushed, 1000u);
    EXPECT_TRUE(sameBits(a.positions, b.positions));
    expectSameOutcome(ra, rb);
    EXPECT_EQ(ra.minSignedDistance, rb.minSignedDistance);
    for (int threads : {1, 2}) {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, size_t(threads));
        Polylines x = input;
        postProcess(x.positions, x.offsets, x.rest, &query, opt);
        EXPECT_TRUE(sameBits(x.positions, b.positions)) << threads << " threads";
    }
    // No collider: the lengths alone, as with no signed distance.
    Polylines c = input, d = input;
    const ColliderQuery none;
    postProcess(c.positions, c.offsets, c.rest, &none, opt);
    postProcess(d.positions, d.offsets, d.rest, static_cast<const SignedDistance*>(nullptr), opt);
    EXPECT_TRUE(sameBits(c.positions, d.positions));
}

TEST(PostProcess, TheVectorPathPlacesEverySampleAsTheScalarOne) {
    // Samples placed and stored four strands at a time in AVX2 against one at a time, in every
    // form of the pass: lengths and collisions (the bake's ColliderQuery, a plain SignedDistance),
    // lengths alone, collisions alone. Strands of many lengths (empty, one point, 2 to 40), more
    // of them than the 64 lanes, so that lanes fall idle and take new strands at every sample.
    if (!postProcessVectorized()) GTEST_SKIP() << "no AVX2 on this processor";
    ColliderSet set;
    set.add(makeMeshCollider(test::icosphere({0, 0, 0}, 1.0, 3), 0.04));
    set.add(std::make_unique<CapsuleCollider>(Vec3d(0, -1.9, 0), Vec3d(0, -0.9, 0), 0.35));
    ColliderQuery query(set);
    std::vector<Box3d> boxes;
    for (size_t c = 0; c < set.size(); ++c) boxes.push_back(worldBounds(set[c]));
    query.setBounds(boxes, 0.02);
    SignedDistance exact = [&set](const Vec3d& p, Vec3d* n) { return set.signedDistance(p, n); };
    Polylines input;
    {
        std::mt19937_64 rng(17);
        std::uniform_real_distribution<double> U(-1, 1);
        for (int s = 0; s < 700; ++s) {
            const int samples = s % 41 == 0 ? 0 : (s % 29 == 0 ? 1 : 2 + int(rng() % 39));
            const Vec3d n = normalizedOr(Vec3d(U(rng), U(rng), U(rng)), Vec3d(0, 0, 1));
            const Vec3d dir = normalizedOr(Vec3d(U(rng), U(rng), U(rng)) * 0.8 + n * (s % 3 == 0 ? -1.0 : 0.5), n);
            for (int j = 0; j < samples; ++j) {
                input.positions.push_back(Vec3f(n + dir * (0.04 * j) + Vec3d(U(rng), U(rng), U(rng)) * 0.004));
                input.rest.push_back(j ? 0.04f + 0.002f * float(j % 3) : 0.0f);
            }
            input.offsets.push_back(uint32_t(input.positions.size()));
        }
    }
    PostProcessOptions both;
    both.margin = 0.01;
    PostProcessOptions lengths = both;
    lengths.collisions = false;
    PostProcessOptions collisions = both;
    collisions.lengths = false;
    struct Form {
        const char* name;
        PostProcessOptions options;
        bool exact;
    };
    for (const Form& form : {Form{"lengths and collisions, ColliderQuery", both, false},
                             Form{"lengths and collisions, SignedDistance", both, true},
                             Form{"lengths alone", lengths, false}, Form{"collisions alone", collisions, false},
                             Form{"collisions alone, SignedDistance", collisions, true}}) {
        PostProcessReport report[2];
        Polylines out[2];
        for (int vector = 0; vector < 2; ++vector) {
            setPostProcessVectorized(vector == 1);
            out[vector] = input;
            Polylines& p = out[vector];
            report[vector] = form.exact ? postProcess(p.positions, p.offsets, p.rest, &exact, form.options)
                                        : postProcess(p.positions, p.offsets, p.rest, &query, form.options);
        }
        setPostProcessVectorized(true);
        EXPECT_TRUE(sameBits(out[0].positions, out[1].positions)) << form.name;
        expectSameOutcome(report[0], report[1]);
        EXPECT_EQ(report[0].minSignedDistance, report[1].minSignedDistance) << form.name;
        EXPECT_FALSE(sameBits(out[0].positions, input.positions)) << form.name << ": nothing moved";
        if (form.options.collisions) EXPECT_GT(report[1].samplesPushed, 500u) << form.name;
    }
}
