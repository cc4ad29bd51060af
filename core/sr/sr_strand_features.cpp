// SPDX-License-Identifier: GPL-3.0-or-later
// Per-strand decoder descriptors and the per-frame mixing (see sr_strand_features.h).
#include "core/sr/sr_strand_features.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/base/error.h"

namespace hairsr {

namespace {

/// Sample indices P/4, P/2, 3P/4, P-1.
void shapeSamples(uint32_t P, uint32_t out[4]) {
    out[0] = std::max<uint32_t>(1, P / 4);
    out[1] = std::max<uint32_t>(1, P / 2);
    out[2] = std::max<uint32_t>(1, (3 * P) / 4);
    out[3] = P - 1;
}

double restLength(const BoundStrands& b, size_t s) {
    double L = 0;
    for (uint32_t j = 1; j < b.samples; ++j) L += double(b.restLengths[s * b.samples + j]);
    return L;
}

/// The gravity frame of a root: e3 = normal, e1 = `down` in the tangent plane, e2 = e3 x e1.
struct GravityFrame {
    Vec3d e1, e2, e3;
    Vec3d local(const Vec3d& v) const { return {dot(v, e1), dot(v, e2), dot(v, e3)}; }
};

GravityFrame gravityFrame(const Frame& f, const Vec3d& down) {
    GravityFrame g;
    g.e3 = normalizedOr(f.normal, Vec3d(0, 0, 1));
    Vec3d t = down - g.e3 * dot(down, g.e3);
    if (length(t) < 1e-6) t = f.tangent;  // the root faces straight down or up
    g.e1 = normalizedOr(t - g.e3 * dot(t, g.e3), Vec3d(1, 0, 0));
    g.e2 = cross(g.e3, g.e1);
    return g;
}

}  // namespace

void SrStrandFeatureOptions::validate() const {
    if (neighbours < 1 || neighbours > 32)
        throw ValueError("SR strand features: neighbours = " + std::to_string(neighbours) + " must be in [1, 32]");
    if (!(metresPerUnit > 0) || !std::isfinite(metresPerUnit))
        throw ValueError("SR strand features: metres per unit must be > 0");
    if (!isFinite(down) || !(length(down) > 0))
        throw ValueError("SR strand features: the gravity direction must be finite and non-zero");
}

SrStrandFeatures srStrandFeatures(const BoundStrands& G, const BoundStrands& D, const SrStrandFeatureOptions& o) {
    o.validate();
    if (G.count() == 0) throw ValueError("SR strand features: no guides");
    if (G.samples != D.samples || D.samples < 2)
        throw ValueError("SR strand features: guides have " + std::to_string(G.samples) + " samples, dense strands " +
                         std::to_string(D.samples) + " (both must be equal and >= 2)");
    const uint32_t P = D.samples;
    for (const BoundStrands* b : {&G, &D})
        if (b->rest.size() != b->count() * P || b->restLengths.size() != b->count() * P ||
            b->frames.size() != b->count())
            throw ValueError("SR strand features: the rest strands' arrays do not match their count");
    SrStrandFeatures f;
    f.strands = D.count();
    f.guides = G.count();
    f.samples = P;
    const int K = std::min<int>(o.neighbours, int(G.count()));
    f.neighbours = K;
    const size_t N = D.count();
    const Vec3d down = normalizedOr(o.down, Vec3d(0, -1, 0));
    uint32_t js[4];
    shapeSamples(P, js);
    std::vector<double> guideLen(G.count());
    for (size_t g = 0; g < G.count(); ++g) guideLen[g] = std::max(restLength(G, g), 1e-12);
    f.neighbour.assign(N * size_t(K), 0);
    f.idw.assign(N * size_t(K), 0.0f);
    f.pair.assign(N * size_t(K) * kSrPairChannels, 0.0f);
    f.strand.assign(N * kSrStrandChannels, 0.0f);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, N, 64), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<std::pair<double, int32_t>> d(G.count());
        for (size_t s = r.begin(); s != r.end(); ++s) {
            const Vec3f* rs = D.strand(s);
            const Vec3d root(rs[0]);
            for (size_t g = 0; g < G.count(); ++g) d[g] = {lengthSquared(Vec3d(G.strand(g)[0]) - root), int32_t(g)};
            std::partial_sort(d.begin(), d.begin() + K, d.end());
            const double L = std::max(restLength(D, s), 1e-12);
            const GravityFrame E = gravityFrame(D.frames[s], down);
            // Inverse-distance weights (a root on top of a guide takes it alone).
            double meanDist = 0;
            for (int k = 0; k < K; ++k) meanDist += std::sqrt(d[size_t(k)].first) / K;
            const double tiny = 1e-6 * L;
            double wsum = 0;
            std::vector<double> w(static_cast<size_t>(K), 0.0);
            if (std::sqrt(d[0].first) <= tiny) {
                w[0] = 1;
                wsum = 1;
            } else {
                for (int k = 0; k < K; ++k) wsum += (w[size_t(k)] = 1.0 / std::sqrt(d[size_t(k)].first));
            }
            Vec3d own[4];
            for (int q = 0; q < 4; ++q) own[q] = E.local(Vec3d(rs[js[q]]) - root) / L;
            for (int k = 0; k < K; ++k) {
                const int32_t g = d[size_t(k)].second;
                f.neighbour[s * K + size_t(k)] = g;
                f.idw[s * K + size_t(k)] = float(w[size_t(k)] / wsum);
                float* p = &f.pair[(s * K + size_t(k)) * kSrPairChannels];
                const Vec3f* rg = G.strand(size_t(g));
                const Vec3d groot(rg[0]);
                const Vec3d dr = E.local(groot - root) / L;
                p[0] = float(dr.x);
                p[1] = float(dr.y);
                p[2] = float(dr.z);
                double rms = 0;
                for (int q = 0; q < 4; ++q) {
                    const Vec3d ds = E.local(Vec3d(rg[js[q]]) - groot) / L - own[q];
                    p[3 + 3 * q] = float(ds.x);
                    p[4 + 3 * q] = float(ds.y);
                    p[5 + 3 * q] = float(ds.z);
                    rms += lengthSquared(ds) / 4;
                }
                p[15] = float(std::log(guideLen[size_t(g)] / L));
                p[16] = f.idw[s * K + size_t(k)];
                p[17] = float(meanDist > 0 ? std::sqrt(d[size_t(k)].first) / meanDist : 0.0);
                p[18] = float(std::sqrt(rms));
                p[19] = float(dot(normalizedOr(D.frames[s].normal, Vec3d(0, 0, 1)),
                                  normalizedOr(G.frames[size_t(g)].normal, Vec3d(0, 0, 1))));
            }
            float* z = &f.strand[s * kSrStrandChannels];
            z[0] = float(std::log10(L * o.metresPerUnit));
            for (int q = 0; q < 4; ++q) {
                z[1 + 3 * q] = float(own[q].x);
                z[2 + 3 * q] = float(own[q].y);
                z[3 + 3 * q] = float(own[q].z);
            }
            z[13] = float(dot(E.e3, down));
            double turn = 0;
            int turns = 0;
            for (uint32_t j = 1; j + 1 < P; ++j) {
                const Vec3d a = Vec3d(rs[j]) - Vec3d(rs[j - 1]), b = Vec3d(rs[j + 1]) - Vec3d(rs[j]);
                const double la = length(a), lb = length(b);
                if (la <= 0 || lb <= 0) continue;
                turn += std::acos(std::clamp(dot(a, b) / (la * lb), -1.0, 1.0));
                ++turns;
            }
            z[14] = float(turns ? turn / turns : 0.0);
            z[15] = float(distance(Vec3d(rs[P - 1]), root) / L);
            z[16] = float(meanDist / L);
        }
    });
    return f;
}

std::vector<Vec3f> headSpaceOffsets(const BoundStrands& G, const std::vector<Vec3f>& positions, const RigidTransform& head) {
    checkFramePositions(positions, G.count(), G.samples, "SR guide offsets");
    const RigidTransform inv = head.inverse();
    std::vector<Vec3f> out(positions.size());
    for (size_t i = 0; i < positions.size(); ++i) out[i] = Vec3f(inv.apply(Vec3d(positions[i])) - Vec3d(G.rest[i]));
    return out;
}

namespace {

/// One strand's mix: acc [3P] (zeroed by the caller) += a_k o_k + b_k (o_k - oPrev_k) over its K
/// guides, in guide order, then rest + acc carried by `head`. The sum runs over the strand's
/// 3P contiguous coordinates (vectorised), each coordinate in the same order and with the same
/// operations as the per-sample form, so every result is the same bits.
inline __attribute__((always_inline)) void mixBody(const Vec3f* rest, const int32_t* nb, const float* w, size_t K,
                                                    uint32_t P, const float* cur, const float* prev,
                                                    const RigidTransform& head, double* __restrict acc,
                                                    Vec3f* out) {
    const size_t n = 3 * size_t(P);
    for (size_t k = 0; k < K; ++k) {
        const float* c = cur + size_t(nb[k]) * n;
        const float* q = prev + size_t(nb[k]) * n;
        const double a = double(w[2 * k]), b = double(w[2 * k + 1]);
        for (size_t i = 0; i < n; ++i) {
            const double x = double(c[i]);
            acc[i] += x * a + (x - double(q[i])) * b;
        }
    }
    for (uint32_t j = 0; j < P; ++j)
        out[j] = Vec3f(head.apply(Vec3d(rest[j]) + Vec3d(acc[3 * j], acc[3 * j + 1], acc[3 * j + 2])));
}

using MixKernel = void (*)(const Vec3f*, const int32_t*, const float*, size_t, uint32_t, const float*, const float*,
                           const RigidTransform&, double*, Vec3f*);

void mixGeneric(const Vec3f* rest, const int32_t* nb, const float* w, size_t K, uint32_t P, const float* cur,
                const float* prev, const RigidTransform& head, double* acc, Vec3f* out) {
    mixBody(rest, nb, w, K, P, cur, prev, head, acc, out);
}

#if defined(__x86_64__) || defined(__i386__)
// No FMA contraction in the wider kernel: the same bits as the generic one.
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")
__attribute__((target("avx2"))) void mixAvx2(const Vec3f* rest, const int32_t* nb, const float* w, size_t K,
                                             uint32_t P, const float* cur, const float* prev,
                                             const RigidTransform& head, double* acc, Vec3f* out) {
    mixBody(rest, nb, w, K, P, cur, prev, head, acc, out);
}
#pragma GCC pop_options
#endif

MixKernel chooseMixKernel() {
#if defined(__x86_64__) || defined(__i386__)
    if (__builtin_cpu_supports("avx2")) return &mixAvx2;
#endif
    return &mixGeneric;
}

}  // namespace

std::vector<Vec3f> mixStrands(const BoundStrands& D, const SrStrandFeatures& f, const std::vector<float>& weights,
                              const std::vector<Vec3f>& offsets, const std::vector<Vec3f>& prevOffsets,
                              const RigidTransform& head, std::vector<Vec3f> into) {
    const uint32_t P = D.samples;
    const size_t N = D.count(), K = size_t(f.neighbours);
    if (f.strands != N || f.samples != P || offsets.size() != f.guides * P || prevOffsets.size() != offsets.size() ||
        weights.size() != N * K * 2)
        throw ValueError("SR strand mix: " + std::to_string(weights.size()) + " weights, " + std::to_string(offsets.size()) +
                         " guide offsets for " + std::to_string(N) + " strands x " + std::to_string(K) +
                         " neighbours x 2 and " + std::to_string(f.guides) + " guides x " + std::to_string(P) + " samples");
    static const MixKernel kernel = chooseMixKernel();
    static_assert(sizeof(Vec3f) == 3 * sizeof(float), "Vec3f arrays are read as floats");
    const float* cur = reinterpret_cast<const float*>(offsets.data());
    const float* prev = reinterpret_cast<const float*>(prevOffsets.data());
    std::vector<Vec3f> out = std::move(into);
    out.resize(N * P);  // every element is written below
    tbb::parallel_for(tbb::blocked_range<size_t>(0, N, 256), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<double> acc(3 * size_t(P));
        for (size_t s = r.begin(); s != r.end(); ++s) {
            std::fill(acc.begin(), acc.end(), 0.0);
            kernel(D.strand(s), &f.neighbour[s * K], &weights[s * K * 2], K, P, cur, prev, head, acc.data(),
                   &out[s * P]);
        }
    });
    return out;
}

}  // namespace hairsr
