// SPDX-License-Identifier: GPL-3.0-or-later
// The per-strand decoder's weight network in plain float32 (see sr_strand_weights.h).
#include "core/sr/sr_strand_weights.h"

#include <algorithm>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/base/error.h"

namespace hairsr {

namespace {

/// y[o] += sum_i x[i] W[i][o] over `in` inputs, W [in x H] row-major, in input order.
inline __attribute__((always_inline)) void accumulate(const float* __restrict W, const float* __restrict x, int in,
                                                       int H, float* __restrict y) {
    for (int i = 0; i < in; ++i) {
        const float xi = x[i];
        const float* w = W + size_t(i) * size_t(H);
        for (int o = 0; o < H; ++o) y[o] += xi * w[o];
    }
}

inline __attribute__((always_inline)) void relu(float* y, int H) {
    for (int o = 0; o < H; ++o) y[o] = y[o] > 0.0f ? y[o] : 0.0f;
}

struct Net {
    int H, K, P, S;  // hidden, neighbours, pair and strand channels
    bool temporal;
    const float *w1p, *w1s, *b1, *w2, *b2, *w3o, *w3m, *w3x, *b3, *w4, *b4;
    const float *pm, *ps, *sm, *ss;
};

/// One strand: pair inputs [K x P], strand input [S], idw [K] -> out [K x 2]. `scratch` holds
/// at least (3 K + 4) H + K (P + 2) + S floats.
inline __attribute__((always_inline)) void strandBody(const Net& n, const float* pair, const float* strand,
                                                       const float* idw, float* scratch, float* out) {
    const int H = n.H, K = n.K;
    float* u = scratch;                  // [H] strand share of layer 1 (+ bias)
    float* h = u + H;                    // [K x H] layer 2 outputs
    float* pooled = h + size_t(K) * H;   // [H] layer 3's shared part (+ bias)
    float* mean = pooled + H;            // [H]
    float* mx = mean + H;                // [H]
    float* t = mx + H;                   // [K x H] layer 1 / layer 3 per pair
    float* xs = t + size_t(K) * H;       // [S]
    float* xp = xs + n.S;                // [P]
    float* da = xp + n.P;                // [K x 2]
    for (int c = 0; c < n.S; ++c) xs[c] = (strand[c] - n.sm[c]) / n.ss[c];
    std::copy(n.b1, n.b1 + H, u);
    accumulate(n.w1s, xs, n.S, H, u);
    for (int k = 0; k < K; ++k) {
        float* a = t + size_t(k) * H;
        for (int c = 0; c < n.P; ++c) xp[c] = (pair[size_t(k) * n.P + c] - n.pm[c]) / n.ps[c];
        std::copy(u, u + H, a);
        accumulate(n.w1p, xp, n.P, H, a);
        relu(a, H);
        float* hk = h + size_t(k) * H;
        std::copy(n.b2, n.b2 + H, hk);
        accumulate(n.w2, a, H, H, hk);
        relu(hk, H);
    }
    for (int o = 0; o < H; ++o) {
        float s = 0.0f, m = h[o];
        for (int k = 0; k < K; ++k) {
            s += h[size_t(k) * H + o];
            m = std::max(m, h[size_t(k) * H + o]);
        }
        mean[o] = s / float(K);
        mx[o] = m;
    }
    std::copy(n.b3, n.b3 + H, pooled);
    accumulate(n.w3m, mean, H, H, pooled);
    accumulate(n.w3x, mx, H, H, pooled);
    float daMean = 0.0f;
    for (int k = 0; k < K; ++k) {
        float* a = t + size_t(k) * H;
        std::copy(pooled, pooled + H, a);
        accumulate(n.w3o, h + size_t(k) * H, H, H, a);
        relu(a, H);
        float o0 = n.b4[0], o1 = n.b4[1];
        for (int i = 0; i < H; ++i) {
            o0 += a[i] * n.w4[2 * i];
            o1 += a[i] * n.w4[2 * i + 1];
        }
        da[2 * k] = o0;
        da[2 * k + 1] = o1;
        daMean += o0;
    }
    daMean /= float(K);
    for (int k = 0; k < K; ++k) {
        out[2 * k] = idw[k] + da[2 * k] - daMean;
        out[2 * k + 1] = n.temporal ? da[2 * k + 1] : 0.0f;
    }
}

using StrandKernel = void (*)(const Net&, const float*, const float*, const float*, float*, float*);

void strandGeneric(const Net& n, const float* p, const float* s, const float* w, float* sc, float* o) {
    strandBody(n, p, s, w, sc, o);
}

#if defined(__x86_64__) || defined(__i386__)
// The wider kernel keeps multiply and add separate (no FMA contraction), so both kernels give
// the same bits.
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
__attribute__((target("avx2"))) void strandAvx2(const Net& n, const float* p, const float* s, const float* w,
                                                float* sc, float* o) {
    strandBody(n, p, s, w, sc, o);
}
#pragma GCC pop_options
#endif

StrandKernel chooseKernel() {
#if defined(__x86_64__) || defined(__i386__)
    if (__builtin_cpu_supports("avx2")) return &strandAvx2;
#endif
    return &strandGeneric;
}

/// Rows [out x in] of a Linear layer's weight, columns [c0, c0 + n), transposed to [n x out].
std::vector<float> transposed(const float* w, int out, int in, int c0, int n) {
    std::vector<float> t(size_t(n) * size_t(out));
    for (int o = 0; o < out; ++o)
        for (int i = 0; i < n; ++i) t[size_t(i) * out + o] = w[size_t(o) * in + c0 + i];
    return t;
}

std::vector<float> orFill(const std::vector<float>& v, int n, float fill) {
    return v.empty() ? std::vector<float>(size_t(n), fill) : v;
}

}  // namespace

SrStrandWeightNet::SrStrandWeightNet(const SrModel& model) {
    const SrConfig& c = model.config();
    mName = c.name;
    if (!c.strandDecoder()) throw ModelError("SR strand weights: the model (" + c.name + ") is an image network");
    if (c.pairChannels != kSrPairChannels || c.strandChannels != kSrStrandChannels)
        throw ModelError("SR strand weights: the model (" + c.name + ") was trained on " + std::to_string(c.pairChannels) +
                         " pair and " + std::to_string(c.strandChannels) + " strand channels, this build makes " +
                         std::to_string(kSrPairChannels) + " and " + std::to_string(kSrStrandChannels));
    const int H = c.hidden, P = kSrPairChannels, S = kSrStrandChannels, I = P + S;
    mH = H;
    mNeighbours = c.neighbours;
    mTemporal = c.temporal;
    // SrModel::parameters(): l1 (weight [H x I], bias [H]), l2 ([H x H], [H]), l3 ([H x 3H],
    // [H]), l4 ([2 x H], [2]), in registration order (core/sr/sr_net.cpp).
    const std::vector<float> p = model.parameters();
    const size_t want = size_t(H) * I + H + size_t(H) * H + H + size_t(H) * 3 * H + H + 2 * size_t(H) + 2;
    if (p.size() != want)
        throw ModelError("SR strand weights: the model (" + c.name + ") has " + std::to_string(p.size()) +
                         " parameters, the per-strand layers of hidden width " + std::to_string(H) + " have " +
                         std::to_string(want));
    const float* q = p.data();
    mW1Pair = transposed(q, H, I, 0, P);
    mW1Strand = transposed(q, H, I, P, S);
    q += size_t(H) * I;
    mB1.assign(q, q + H);
    q += H;
    mW2 = transposed(q, H, H, 0, H);
    q += size_t(H) * H;
    mB2.assign(q, q + H);
    q += H;
    mW3Own = transposed(q, H, 3 * H, 0, H);
    mW3Mean = transposed(q, H, 3 * H, H, H);
    mW3Max = transposed(q, H, 3 * H, 2 * H, H);
    q += size_t(H) * 3 * H;
    mB3.assign(q, q + H);
    q += H;
    mW4 = transposed(q, 2, H, 0, H);
    q += 2 * size_t(H);
    mB4.assign(q, q + 2);
    mPairMean = orFill(c.pairMean, P, 0.0f);
    mPairScale = orFill(c.pairScale, P, 1.0f);
    mStrandMean = orFill(c.strandMean, S, 0.0f);
    mStrandScale = orFill(c.strandScale, S, 1.0f);
    if (mPairMean.size() != size_t(P) || mPairScale.size() != size_t(P) || mStrandMean.size() != size_t(S) ||
        mStrandScale.size() != size_t(S))
        throw ModelError("SR strand weights: the model (" + c.name + ") has normalisation rows of the wrong length");
}

std::vector<float> SrStrandWeightNet::weights(const SrStrandFeatures& f) const {
    if (f.neighbours != mNeighbours && !(f.neighbours < mNeighbours && size_t(f.neighbours) == f.guides))
        throw ModelError("SR strand weights: the features have " + std::to_string(f.neighbours) +
                         " neighbours, the model (" + mName + ") " + std::to_string(mNeighbours));
    const size_t N = f.strands, K = size_t(f.neighbours);
    if (f.pair.size() != N * K * kSrPairChannels || f.strand.size() != N * kSrStrandChannels || f.idw.size() != N * K)
        throw ValueError("SR strand weights: the features' arrays do not match " + std::to_string(N) + " strands x " +
                         std::to_string(K) + " neighbours");
    std::vector<float> out(N * K * 2);
    if (N == 0 || K == 0) return out;
    Net n{mH,
          int(K),
          kSrPairChannels,
          kSrStrandChannels,
          mTemporal,
          mW1Pair.data(),
          mW1Strand.data(),
          mB1.data(),
          mW2.data(),
          mB2.data(),
          mW3Own.data(),
          mW3Mean.data(),
          mW3Max.data(),
          mB3.data(),
          mW4.data(),
          mB4.data(),
          mPairMean.data(),
          mPairScale.data(),
          mStrandMean.data(),
          mStrandScale.data()};
    static const StrandKernel kernel = chooseKernel();
    const size_t scratch = (3 * K + 4) * size_t(mH) + K * (kSrPairChannels + 2) + kSrStrandChannels;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, N, 256), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<float> work(scratch);
        for (size_t s = r.begin(); s != r.end(); ++s)
            kernel(n, &f.pair[s * K * kSrPairChannels], &f.strand[s * kSrStrandChannels], &f.idw[s * K], work.data(),
                   &out[s * K * 2]);
    });
    return out;
}

}  // namespace hairsr
