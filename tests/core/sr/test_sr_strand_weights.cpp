// SPDX-License-Identifier: GPL-3.0-or-later
// The per-strand decoder's weight network in plain float32 (core/sr/sr_strand_weights.h) against
// LibTorch's (SrModel::strandWeights): equal within float rounding (1e-5 per weight, the stated
// tolerance), the same bits for 1 and 2 threads, and the same errors for bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <tbb/global_control.h>

#include "core/base/error.h"
#include "core/sr/sr_model.h"
#include "core/sr/sr_strand_weights.h"
#include "sr_test_util.h"

using namespace hairsr;

namespace {

/// A strand model with a non-zero last layer (so every layer shapes the result) and a
/// normalisation that is not the identity.
SrModel trainedLikeModel(bool temporal) {
    SrConfig c = SrConfig::strandPreset("small");
    c.neighbours = 8;
    c.temporal = temporal;
    c.zeroInitLast = false;
    c.pairChannels = kSrPairChannels;
    c.strandChannels = kSrStrandChannels;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.5f, 0.5f), sc(0.5f, 2.0f);
    for (int i = 0; i < kSrPairChannels; ++i) {
        c.pairMean.push_back(u(rng));
        c.pairScale.push_back(sc(rng));
    }
    for (int i = 0; i < kSrStrandChannels; ++i) {
        c.strandMean.push_back(u(rng));
        c.strandScale.push_back(sc(rng));
    }
    return SrModel::create(c, 11);
}

SrStrandFeatures randomFeatures(size_t N, int K, size_t guides) {
    SrStrandFeatures f;
    f.neighbours = K;
    f.strands = N;
    f.guides = guides;
    f.samples = 16;
    std::mt19937 rng(7);
    std::normal_distribution<float> g(0.0f, 1.0f);
    std::uniform_real_distribution<float> u(0.05f, 1.0f);
    f.pair.resize(N * size_t(K) * kSrPairChannels);
    f.strand.resize(N * kSrStrandChannels);
    f.idw.resize(N * size_t(K));
    f.neighbour.resize(N * size_t(K));
    for (float& x : f.pair) x = g(rng);
    for (float& x : f.strand) x = g(rng);
    for (size_t s = 0; s < N; ++s) {
        float sum = 0;
        for (int k = 0; k < K; ++k) sum += (f.idw[s * K + size_t(k)] = u(rng));
        for (int k = 0; k < K; ++k) f.idw[s * K + size_t(k)] /= sum;
        for (int k = 0; k < K; ++k) f.neighbour[s * K + size_t(k)] = k;
    }
    return f;
}

}  // namespace

TEST(SrStrandWeights, EqualLibTorchWithinFloatRounding) {
    for (bool temporal : {true, false}) {
        SrModel m = trainedLikeModel(temporal);
        const SrStrandFeatures f = randomFeatures(700, 8, 50);
        const std::vector<float> ref = m.strandWeights(f);
        const std::vector<float> got = SrStrandWeightNet(m).weights(f);
        ASSERT_EQ(got.size(), ref.size());
        float worst = 0, scale = 0;
        for (size_t i = 0; i < ref.size(); ++i) {
            worst = std::max(worst, std::fabs(got[i] - ref[i]));
            scale = std::max(scale, std::fabs(ref[i]));
        }
        EXPECT_LE(worst, 1e-5f) << "temporal " << temporal;
        EXPECT_GT(scale, 1e-2f) << "the network must do something for the comparison to mean anything";
        if (!temporal)
            for (size_t i = 1; i < got.size(); i += 2) EXPECT_EQ(got[i], 0.0f);
    }
}

TEST(SrStrandWeights, SameBitsForOneAndTwoThreads) {
    SrModel m = trainedLikeModel(true);
    const SrStrandFeatures f = randomFeatures(3000, 8, 50);
    SrStrandWeightNet net(m);
    std::vector<float> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = net.weights(f);
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = net.weights(f);
    }
    EXPECT_EQ(one, two);
}

TEST(SrStrandWeights, FewerGuidesThanNeighboursAndBadInput) {
    SrModel m = trainedLikeModel(true);
    SrStrandWeightNet net(m);
    // K = the guide count (3 guides, a model of 8 neighbours): allowed, as in LibTorch's path.
    const SrStrandFeatures few = randomFeatures(40, 3, 3);
    const std::vector<float> ref = m.strandWeights(few), got = net.weights(few);
    ASSERT_EQ(got.size(), ref.size());
    for (size_t i = 0; i < ref.size(); ++i) EXPECT_NEAR(got[i], ref[i], 1e-5f) << i;
    EXPECT_THROW(net.weights(randomFeatures(40, 4, 50)), ModelError);
    SrStrandFeatures broken = randomFeatures(40, 8, 50);
    broken.idw.pop_back();
    EXPECT_THROW(net.weights(broken), ValueError);
    // An image network has no strand weights.
    EXPECT_THROW(SrStrandWeightNet(SrModel::create(test::tinyConfig(), 1)), ModelError);
}

namespace {

/// The per-frame mix as it was written before it was vectorised (one sample at a time, K
/// guides each): the reference the vectorised mixStrands must reproduce bit for bit.
std::vector<Vec3f> mixReference(const BoundStrands& D, const SrStrandFeatures& f, const std::vector<float>& weights,
                                const std::vector<Vec3f>& cur, const std::vector<Vec3f>& prev,
                                const RigidTransform& head) {
    const uint32_t P = D.samples;
    const size_t K = size_t(f.neighbours);
    std::vector<Vec3f> out(D.count() * P);
    for (size_t s = 0; s < D.count(); ++s)
        for (uint32_t j = 0; j < P; ++j) {
            Vec3d o(0, 0, 0);
            for (size_t k = 0; k < K; ++k) {
                const size_t i = size_t(f.neighbour[s * K + k]) * P + j;
                const Vec3d c(cur[i]), p(prev[i]);
                o += c * double(weights[(s * K + k) * 2]) + (c - p) * double(weights[(s * K + k) * 2 + 1]);
            }
            out[s * P + j] = Vec3f(head.apply(Vec3d(D.strand(s)[j]) + o));
        }
    return out;
}

}  // namespace

TEST(SrStrandMix, VectorisedMixIsTheSameBitsAsThePerSampleFormForAnyThreadCount) {
    const size_t N = 900, G = 40;
    const uint32_t P = 13;  // not a multiple of any vector width
    const int K = 8;
    std::mt19937 rng(3);
    std::normal_distribution<float> g(0.0f, 0.1f);
    BoundStrands D;
    D.samples = P;
    D.roots.resize(N);
    for (size_t i = 0; i < N * P; ++i) D.rest.push_back({g(rng), g(rng), g(rng)});
    SrStrandFeatures f;
    f.neighbours = K;
    f.strands = N;
    f.guides = G;
    f.samples = P;
    std::uniform_int_distribution<int32_t> pick(0, int32_t(G) - 1);
    for (size_t i = 0; i < N * size_t(K); ++i) f.neighbour.push_back(pick(rng));
    std::vector<float> w(N * size_t(K) * 2);
    for (float& x : w) x = g(rng) * 5.0f;
    std::vector<Vec3f> cur(G * P), prev(G * P);
    for (size_t i = 0; i < G * P; ++i) {
        cur[i] = {g(rng), g(rng), g(rng)};
        prev[i] = cur[i] + Vec3f(g(rng), g(rng), g(rng)) * 0.1f;
    }
    const RigidTransform head{Quatd::fromAxisAngle({0.3, 1, -0.2}, 0.7), {0.1, -0.4, 0.2}};
    const std::vector<Vec3f> ref = mixReference(D, f, w, cur, prev, head);
    for (int threads : {1, 2}) {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, size_t(threads));
        const std::vector<Vec3f> got = mixStrands(D, f, w, cur, prev, head);
        ASSERT_EQ(got.size(), ref.size());
        size_t differ = 0;
        for (size_t i = 0; i < ref.size(); ++i)
            differ += !(got[i].x == ref[i].x && got[i].y == ref[i].y && got[i].z == ref[i].z);
        EXPECT_EQ(differ, 0u) << threads << " thread(s)";
    }
    f.neighbour.pop_back();
    w.pop_back();
    EXPECT_THROW(mixStrands(D, f, w, cur, prev, head), ValueError);
}
