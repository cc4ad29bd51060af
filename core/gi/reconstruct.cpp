// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/gi/reconstruct.h"

#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/base/error.h"

namespace hairsr {

void paperWeights(const Vec3f* colours, int count, const Vec3f& c, float* w, float epsilon) {
    double inv[4], total = 0;
    for (int i = 0; i < count; ++i) {
        double d = distance(Vec3d(colours[i]), Vec3d(c));
        if (d <= epsilon) {
            for (int k = 0; k < count; ++k) w[k] = k == i ? 1.0f : 0.0f;
            return;
        }
        inv[i] = 1.0 / d;
        total += inv[i];
    }
    for (int i = 0; i < count; ++i) w[i] = float(inv[i] / total);
}

void paperBlend(const Vec3f* const* neighbours, const float* weights, int count, uint32_t samples, Vec3f* out) {
    for (uint32_t j = 0; j < samples; ++j) {
        Vec3d acc(0, 0, 0);
        for (int i = 0; i < count; ++i) acc += Vec3d(neighbours[i][j]) * double(weights[i]);
        out[j] = Vec3f(acc);
    }
}

std::vector<Vec3f> reconstructField(const GeometryImage& field, const std::vector<Stencil>& stencils,
                                    const BoundStrands& dense, const RigidTransform& head) {
    if (field.mode != GiMode::Deformation && field.mode != GiMode::Rotation)
        throw ValueError("field reconstruction: the image is a paper-mode image, not a displacement or rotation field");
    if (field.samples != dense.samples)
        throw ValueError("field reconstruction: the field has " + std::to_string(field.samples) +
                         " samples per texel, the dense strands " + std::to_string(dense.samples));
    if (stencils.size() != dense.count())
        throw ValueError("field reconstruction: " + std::to_string(stencils.size()) + " stencils for " +
                         std::to_string(dense.count()) + " strands");
    const uint32_t P = dense.samples;
    const size_t C = size_t(field.channels), T = field.texels();
    for (const Stencil& st : stencils)
        for (int k = 0; k < st.count; ++k)
            if (st.index[k] < 0 || size_t(st.index[k]) >= T)
                throw ValueError("field reconstruction: a stencil refers to texel " + std::to_string(st.index[k]) +
                                 " of " + std::to_string(T));
    // Texel-major copy of the (small) field so that a strand's stencil reads contiguous
    // channels; the sums run in the same order as GeometryImage::sample (same results).
    std::vector<float> texelMajor(T * C);
    for (size_t c = 0; c < C; ++c)
        for (size_t t = 0; t < T; ++t) texelMajor[t * C + c] = field.data[c * T + t];
    const bool rotation = field.mode == GiMode::Rotation;
    std::vector<Vec3f> out(dense.count() * P);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, dense.count(), 256), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<float> d(C);
        for (size_t s = r.begin(); s != r.end(); ++s) {
            const Stencil& st = stencils[s];
            const float* rows[4];
            double w[4];
            for (int k = 0; k < st.count; ++k) {
                rows[k] = texelMajor.data() + size_t(st.index[k]) * C;
                w[k] = double(st.weight[k]);
            }
            for (size_t c = 0; c < C; ++c) {
                double v = 0;
                for (int k = 0; k < st.count; ++k) v += w[k] * rows[k][c];
                d[c] = float(v);
            }
            if (rotation) decodeStrandRotation(dense.strand(s), dense.frames[s], P, d.data(), head, &out[s * P]);
            else decodeStrandDeformation(dense.strand(s), dense.frames[s], P, d.data(), head, &out[s * P]);
        }
    });
    return out;
}

}  // namespace hairsr
