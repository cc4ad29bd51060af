// SPDX-License-Identifier: GPL-3.0-or-later
// SR features (see sr_features.h).
#include "core/sr/sr_features.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "core/base/error.h"
#include "core/gi/guide_field.h"

namespace hairsr {

namespace {

void shapeSamples(uint32_t P, uint32_t out[4]) {
    out[0] = std::max<uint32_t>(1, P / 4);
    out[1] = std::max<uint32_t>(1, P / 2);
    out[2] = std::max<uint32_t>(1, (3 * P) / 4);
    out[3] = P - 1;
}

double strandRestLength(const BoundStrands& b, size_t s) {
    double L = 0;
    for (uint32_t j = 1; j < b.samples; ++j) L += b.restLengths[s * b.samples + j];
    return L;
}

uint64_t uvKey(const Vec2f& uv) {
    uint32_t a, b;
    std::memcpy(&a, &uv.x, 4);
    std::memcpy(&b, &uv.y, 4);
    return (uint64_t(a) << 32) | b;
}

}  // namespace

SrStaticFeatures srStaticFeatures(const Upres& up, int staticChannels) {
    if (staticChannels != kSrStaticChannels && staticChannels != kSrStaticChannelsV1)
        throw ValueError("SR features: " + std::to_string(staticChannels) + " static channels asked for; this build makes " +
                         std::to_string(kSrStaticChannels) + " (current) or " + std::to_string(kSrStaticChannelsV1) +
                         " (the first feature set)");
    const GridSpec lr = up.options().lr, hr = up.options().hr;
    SrStaticFeatures f;
    f.staticChannels = staticChannels;
    f.lrW = lr.width;
    f.lrH = lr.height;
    f.hrW = hr.width;
    f.hrH = hr.height;
    if (hr.width % lr.width != 0 || hr.width / lr.width != hr.height / lr.height || hr.height % lr.height != 0 ||
        (hr.width / lr.width != 2 && hr.width / lr.width != 4))
        throw ValueError("SR features: the HR grid (" + std::to_string(hr.width) + "x" + std::to_string(hr.height) +
                         ") must be 2 or 4 times the LR grid (" + std::to_string(lr.width) + "x" +
                         std::to_string(lr.height) + ") in both directions");
    f.factor = hr.width / lr.width;
    f.fieldMode = up.options().fieldMode;
    const BoundStrands& D = up.dense();
    const BoundStrands& G = up.guides();
    const uint32_t P = D.samples;
    f.channels = int(3 * P);
    const size_t T = hr.texels(), N = D.count();
    const std::vector<uint8_t>& mask = up.hrMask();
    TexelSampler sampler(hr, mask);
    GuideTriangulation tri(G.uvs);
    uint32_t js[4];
    shapeSamples(P, js);

    // Guide rest shapes in their root frames and rest lengths.
    std::vector<Vec3d> guideShape(G.count() * 4);
    std::vector<double> guideLen(G.count());
    std::map<uint64_t, int> guideAt;
    for (size_t g = 0; g < G.count(); ++g) {
        const Vec3f* r = G.strand(g);
        for (int k = 0; k < 4; ++k) guideShape[g * 4 + k] = G.frames[g].vectorToLocal(Vec3d(r[js[k]]) - Vec3d(r[0]));
        guideLen[g] = strandRestLength(G, g);
        guideAt[uvKey(G.uvs[g])] = int(g);
    }
    const int S = staticChannels;
    // Splatted per texel: channels 0..13, the guide flag (17) and the guide rest shape (18..29).
    constexpr int A = 27;
    std::vector<double> acc(T * A, 0.0), wsum(T, 0.0);
    for (size_t s = 0; s < N; ++s) {
        const Vec3f* r = D.strand(s);
        const Stencil gs = tri.stencil(D.uvs[s]);
        double v[A];
        double len = strandRestLength(D, s), glen = 0;
        for (int c = 0; c < gs.count; ++c) glen += gs.weight[c] * guideLen[size_t(gs.index[c])];
        for (int k = 0; k < 4; ++k) {
            Vec3d own = D.frames[s].vectorToLocal(Vec3d(r[js[k]]) - Vec3d(r[0])), interp;
            for (int c = 0; c < gs.count; ++c) interp += guideShape[size_t(gs.index[c]) * 4 + k] * double(gs.weight[c]);
            const Vec3d dlt = own - interp;
            v[3 * k] = dlt.x;
            v[3 * k + 1] = dlt.y;
            v[3 * k + 2] = dlt.z;
            v[15 + 3 * k] = interp.x;
            v[15 + 3 * k + 1] = interp.y;
            v[15 + 3 * k + 2] = interp.z;
        }
        v[12] = len;
        v[13] = len - glen;
        v[14] = guideAt.count(uvKey(D.uvs[s])) ? 1.0 : 0.0;
        const Stencil st = sampler.stencil(D.uvs[s]);
        for (int c = 0; c < st.count; ++c) {
            const size_t t = size_t(st.index[c]);
            const double w = st.weight[c];
            for (int i = 0; i < A; ++i) acc[t * A + i] += w * v[i];
            wsum[t] += w;
        }
    }
    f.support.assign(T, 0.0f);
    std::vector<uint8_t> known(T, 0);
    for (size_t t = 0; t < T; ++t) {
        if (!mask[t] || wsum[t] < 1e-6) continue;
        for (int i = 0; i < A; ++i) acc[t * A + i] /= wsum[t];
        known[t] = 1;
        if (wsum[t] > 1e-3) f.support[t] = 1.0f;
    }
    // Texels no strand touches: mean of known 4-neighbours, growing ring by ring.
    for (int pass = 0; pass < hr.width + hr.height; ++pass) {
        std::vector<size_t> fill;
        for (size_t t = 0; t < T; ++t) {
            if (!mask[t] || known[t]) continue;
            const int x = int(t % size_t(hr.width)), y = int(t / size_t(hr.width));
            const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
            int n = 0;
            double v[A] = {0};
            for (auto& q : nb) {
                if (q[0] < 0 || q[1] < 0 || q[0] >= hr.width || q[1] >= hr.height) continue;
                const size_t u = size_t(q[1]) * size_t(hr.width) + size_t(q[0]);
                if (known[u] != 1) continue;
                for (int i = 0; i < A; ++i) v[i] += acc[u * A + i];
                ++n;
            }
            if (n == 0) continue;
            for (int i = 0; i < A; ++i) acc[t * A + i] = v[i] / n;
            fill.push_back(t);
        }
        if (fill.empty()) break;
        for (size_t t : fill) known[t] = 1;  // sources from the next ring on
    }
    // The HR texel holding each guide: the cell containing its root, nearest root wins.
    f.guideTexel.assign(G.count(), -1);
    {
        std::vector<double> nearest(T, 1e300);
        std::vector<int32_t> owner(T, -1);
        for (size_t g = 0; g < G.count(); ++g) {
            const Vec2f uv = G.uvs[g];
            const Vec2f q = hr.texelCoord(uv);
            const int x = std::clamp(int(std::floor(q.x)), 0, hr.width - 1);
            const int y = std::clamp(int(std::floor(q.y)), 0, hr.height - 1);
            const size_t t = size_t(y) * size_t(hr.width) + size_t(x);
            if (!mask[t]) continue;
            const Vec2f c = hr.texelUV(x, y);
            const double d = double(uv.x - c.x) * (uv.x - c.x) + double(uv.y - c.y) * (uv.y - c.y);
            if (d < nearest[t]) {
                nearest[t] = d;
                owner[t] = int32_t(g);
            }
        }
        for (size_t t = 0; t < T; ++t)
            if (owner[t] >= 0) f.guideTexel[size_t(owner[t])] = int32_t(t);
        f.guideStencil.resize(G.count());
        for (size_t g = 0; g < G.count(); ++g) f.guideStencil[g] = sampler.stencil(G.uvs[g]);
    }
    f.stat.assign(size_t(S) * T, 0.0f);
    for (size_t t = 0; t < T; ++t) {
        const Vec2f uv = hr.texelUV(t);
        f.stat[14 * T + t] = uv.x;
        f.stat[15 * T + t] = uv.y;
        if (!mask[t]) continue;
        for (int i = 0; i < 14; ++i) f.stat[size_t(i) * T + t] = float(acc[t * A + i]);
        f.stat[16 * T + t] = 1.0f;
        f.stat[17 * T + t] = float(acc[t * A + 14]);
        for (int i = 18; i < S; ++i) f.stat[size_t(i) * T + t] = float(acc[t * A + 15 + (i - 18)]);
    }
    return f;
}

SrConfig srShapeConfig(const SrStaticFeatures& f) {
    SrConfig c;
    c.channels = f.channels;
    c.staticChannels = f.staticChannels;
    c.factor = f.factor;
    c.lrWidth = f.lrW;
    c.lrHeight = f.lrH;
    c.field = giModeName(f.fieldMode);
    return c;
}

void setSrLengthUnits(SrConfig& c, int staticChannels) {
    c.unitChannel = kSrRestLengthChannel;
    c.lengthChannels.clear();
    for (int k = 0; k < 12; ++k) c.lengthChannels.push_back(k);
    c.lengthChannels.push_back(13);
    for (int k = 18; k < staticChannels; ++k) c.lengthChannels.push_back(k);
}

SrSample srSample(const SrStaticFeatures& f, const GeometryImage& lr) {
    if (lr.width != f.lrW || lr.height != f.lrH || lr.channels != f.channels || lr.mode != f.fieldMode)
        throw ValueError("SR features: the LR image is a " + std::string(giModeName(lr.mode)) + " image " +
                         std::to_string(lr.width) + "x" + std::to_string(lr.height) + " with " +
                         std::to_string(lr.channels) + " channels, expected a " + giModeName(f.fieldMode) + " image " +
                         std::to_string(f.lrW) + "x" + std::to_string(f.lrH) + " with " + std::to_string(f.channels));
    SrSample s;
    s.h = f.lrH;
    s.w = f.lrW;
    s.factor = f.factor;
    s.channels = f.channels;
    s.staticChannels = f.staticChannels;
    s.lr = lr.data;
    s.stat = f.stat;
    s.mask = f.support;
    return s;
}

SrSample srSample(const Upres& up, const SrStaticFeatures& f, const std::vector<Vec3f>& guidePositions,
                  const RigidTransform& head) {
    SrSample s = srSample(f, up.lrDeformation(guidePositions, head));
    setGuideTexels(up, f, guidePositions, head, s);
    return s;
}

/// Writes guide g's deformation [C] (from `deformation` [guides x C]) at its texel of `hr`
/// [C x texels]; marks the texel in `mask` [texels] when non-null.
void writeGuideTexels(const SrStaticFeatures& f, const std::vector<float>& deformation, int C, std::vector<float>& hr,
                      std::vector<float>* mask) {
    const size_t T = size_t(f.hrW) * size_t(f.hrH);
    for (size_t g = 0; g < f.guideTexel.size(); ++g) {
        const int32_t t = f.guideTexel[g];
        if (t < 0) continue;
        for (int c = 0; c < C; ++c) hr[size_t(c) * T + size_t(t)] = deformation[g * size_t(C) + size_t(c)];
        if (mask) (*mask)[size_t(t)] = 1.0f;
    }
}

/// GuideValues::AtRoot: solves the holding texel's value so that the stencil at the guide's root
/// reproduces its deformation; texels holding less than 1/4 of the stencil keep the direct value.
void writeGuideRoots(const SrStaticFeatures& f, const std::vector<float>& deformation, int C, std::vector<float>& hr) {
    const size_t T = size_t(f.hrW) * size_t(f.hrH);
    for (size_t g = 0; g < f.guideTexel.size(); ++g) {
        const int32_t t = f.guideTexel[g];
        if (t < 0) continue;
        const Stencil& st = f.guideStencil[g];
        double wt = 0;
        for (int k = 0; k < st.count; ++k)
            if (st.index[k] == t) wt += st.weight[k];
        for (int c = 0; c < C; ++c) {
            const double d = deformation[g * size_t(C) + size_t(c)];
            if (wt < 0.25 - 1e-6) {
                hr[size_t(c) * T + size_t(t)] = float(d);
                continue;
            }
            double rest = 0;
            for (int k = 0; k < st.count; ++k)
                if (st.index[k] != t) rest += st.weight[k] * double(hr[size_t(c) * T + size_t(st.index[k])]);
            hr[size_t(c) * T + size_t(t)] = float((d - rest) / wt);
        }
    }
}

void setGuideTexels(const Upres& up, const SrStaticFeatures& f, const std::vector<Vec3f>& guidePositions,
                    const RigidTransform& head, SrSample& s) {
    const BoundStrands& G = up.guides();
    if (f.guideTexel.size() != G.count() || s.channels != int(3 * G.samples) || s.hrW() != f.hrW || s.hrH() != f.hrH)
        throw ValueError("SR features: guide texels of " + std::to_string(f.guideTexel.size()) + " guides, " +
                         std::to_string(f.hrW) + "x" + std::to_string(f.hrH) + " HR, for " +
                         std::to_string(G.count()) + " guides of " + std::to_string(G.samples) + " samples and a " +
                         std::to_string(s.hrW()) + "x" + std::to_string(s.hrH()) + " sample of " +
                         std::to_string(s.channels) + " channels");
    checkFramePositions(guidePositions, G.count(), G.samples, "SR features guide positions");
    const size_t T = size_t(f.hrW) * size_t(f.hrH);
    s.guideMask.assign(T, 0.0f);
    s.guideValues.assign(size_t(s.channels) * T, 0.0f);
    writeGuideTexels(f, encodeField(f.fieldMode, G, guidePositions, head), s.channels, s.guideValues, &s.guideMask);
}

GeometryImage hrFieldImage(const Upres& up, std::vector<float> data) {
    GeometryImage img(up.options().hr, up.options().fieldMode, up.samples(), up.hrMask());
    if (data.size() != img.data.size())
        throw ValueError("SR features: HR field of " + std::to_string(data.size()) + " values, expected " +
                         std::to_string(img.data.size()) + " (" + std::to_string(img.channels) + " x " +
                         std::to_string(img.texels()) + ")");
    img.data = std::move(data);
    return img;
}

}  // namespace hairsr
