// SPDX-License-Identifier: GPL-3.0-or-later
// Synthetic SR problems for the tests: a smooth analytic field sampled at LR and HR texel
// centres, plus a per-texel detail that only the static channels reveal (like a dense strand's
// own rest shape), so bilinear upsampling has a clear, learnable error.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "core/sr/sr_model.h"

namespace hairsr::test {

/// Sample `index` of a family: channels C, static channels 3 (detail, u, v), LR h x w.
inline SrSample syntheticSample(uint64_t index, int h = 8, int w = 8, int factor = 2, int C = 6,
                                float detail = 0.5f, bool withMask = true) {
    std::mt19937_64 rng(1000 + index);
    std::uniform_real_distribution<float> uni(0.0f, 1.0f);
    SrSample s;
    s.h = h;
    s.w = w;
    s.factor = factor;
    s.channels = C;
    s.staticChannels = 3;
    const int H = h * factor, W = w * factor;
    std::vector<float> ph(C), ph2(C), amp(C);
    for (int c = 0; c < C; ++c) {
        ph[c] = uni(rng);
        ph2[c] = uni(rng);
        amp[c] = 0.05f * (0.5f + uni(rng));  // metres
    }
    const float k = 1.3f;
    auto field = [&](int c, float u, float v) {
        return amp[c] * std::sin(6.2831853f * (k * u + ph[c])) * std::cos(6.2831853f * (k * v + ph2[c])) +
               0.01f * c;
    };
    s.lr.resize(size_t(C) * h * w);
    for (int c = 0; c < C; ++c)
        for (int i = 0; i < h; ++i)
            for (int j = 0; j < w; ++j)
                s.lr[(size_t(c) * h + i) * w + j] = field(c, (j + 0.5f) / w, (i + 0.5f) / h);
    s.stat.resize(size_t(3) * H * W);
    s.hr.resize(size_t(C) * H * W);
    s.mask.resize(size_t(H) * W);
    const size_t hw = size_t(H) * W;
    for (int i = 0; i < H; ++i)
        for (int j = 0; j < W; ++j) {
            const size_t t = size_t(i) * W + j;
            const float u = (j + 0.5f) / W, v = (i + 0.5f) / H;
            const float d = 2.0f * uni(rng) - 1.0f;
            s.stat[t] = d;
            s.stat[hw + t] = u;
            s.stat[2 * hw + t] = v;
            const float r2 = (u - 0.5f) * (u - 0.5f) + (v - 0.5f) * (v - 0.5f);
            s.mask[t] = (!withMask || r2 < 0.45f * 0.45f) ? 1.0f : 0.0f;
            for (int c = 0; c < C; ++c)
                s.hr[c * hw + t] = field(c, u, v) + detail * 0.02f * d * float(c + 1) / float(C);
        }
    return s;
}

/// A tiny network config for the synthetic problem.
inline SrConfig tinyConfig(int factor = 2) {
    SrConfig c;
    c.channels = 6;
    c.staticChannels = 3;
    c.factor = factor;
    c.features = 8;
    c.blocks = 1;
    c.tailConvs = 2;
    c.name = "test";
    return c;
}

inline std::string tempPath(const std::string& name) {
    return std::string(HAIRSR_BINARY_DIR) + "/tests/sr_tmp_" + name;
}

}  // namespace hairsr::test
