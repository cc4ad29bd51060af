// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/gi/geometry_image.h"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/base/error.h"

namespace hairsr {

GeometryImage::GeometryImage(const GridSpec& grid, GiMode m, uint32_t samplesPerTexel,
                             std::vector<uint8_t> chartMask)
    : width(grid.width), height(grid.height), channels(int(3 * samplesPerTexel)), mode(m),
      samples(samplesPerTexel), mask(std::move(chartMask)) {
    grid.validate("geometry image");
    if (samplesPerTexel < 1) throw ValueError("geometry image: samples per texel must be >= 1");
    if (mask.empty()) mask.assign(grid.texels(), 1);
    if (mask.size() != grid.texels())
        throw ValueError("geometry image: mask has " + std::to_string(mask.size()) + " entries, grid has " +
                         std::to_string(grid.texels()) + " texels");
    data.assign(size_t(channels) * grid.texels(), 0.0f);
}

void GeometryImage::read(size_t texel, float* out) const {
    for (int c = 0; c < channels; ++c) out[c] = at(c, texel);
}

void GeometryImage::write(size_t texel, const float* in) {
    for (int c = 0; c < channels; ++c) at(c, texel) = in[c];
}

void GeometryImage::sample(const Stencil& s, float* out) const {
    for (int c = 0; c < channels; ++c) {
        double v = 0;
        for (int k = 0; k < s.count; ++k) v += double(s.weight[k]) * at(c, size_t(s.index[k]));
        out[c] = float(v);
    }
}

PaperBounds PaperBounds::fromBox(const Box3d& box) {
    if (box.empty() || !isFinite(box.min) || !isFinite(box.max))
        throw ValueError("paper mode: simulation bounds are empty or not finite");
    PaperBounds b;
    b.min = box.min;
    b.extent = length(box.max - box.min);
    if (!(b.extent > 0)) throw ValueError("paper mode: simulation bounds have zero size");
    return b;
}

PaperBounds simulationBounds(const BoundStrands& rest) {
    Box3d box;
    double longest = 0;
    for (size_t s = 0; s < rest.count(); ++s) {
        double len = 0;
        for (uint32_t j = 0; j < rest.samples; ++j) {
            box.extend(Vec3d(rest.rest[s * rest.samples + j]));
            len += rest.restLengths[s * rest.samples + j];
        }
        longest = std::max(longest, len);
    }
    longest = std::max(longest, 1e-6 * std::max(1.0, length(box.size())));
    box.min -= Vec3d(longest, longest, longest);
    box.max += Vec3d(longest, longest, longest);
    return PaperBounds::fromBox(box);
}

std::vector<float> encodeDeformation(const BoundStrands& rest, const std::vector<Vec3f>& positions,
                                     const RigidTransform& head) {
    const uint32_t P = rest.samples;
    checkFramePositions(positions, rest.count(), P, "deformation encode");
    const RigidTransform inv = head.inverse();
    std::vector<float> out(positions.size() * 3);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rest.count(), 256), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t s = r.begin(); s != r.end(); ++s) {
            const Frame& f = rest.frames[s];
            for (uint32_t j = 0; j < P; ++j) {
                size_t i = s * P + j;
                Vec3d local = f.vectorToLocal(inv.apply(Vec3d(positions[i])) - Vec3d(rest.rest[i]));
                out[3 * i] = float(local.x);
                out[3 * i + 1] = float(local.y);
                out[3 * i + 2] = float(local.z);
            }
        }
    });
    return out;
}

namespace {
/// RigidTransform::apply with the quaternion rotation inlined (the same operations in the same
/// order as Quatd::rotate, so the same results); this runs per dense sample per frame.
inline Vec3d applyInline(const RigidTransform& t, const Vec3d& v) {
    const Vec3d q{t.rotation.x, t.rotation.y, t.rotation.z};
    const Vec3d r = cross(q, v) * 2.0;
    return (v + r * t.rotation.w + cross(q, r)) + t.translation;
}
}  // namespace

void decodeStrandDeformation(const Vec3f* restStrand, const Frame& f, uint32_t samples,
                             const float* d, const RigidTransform& head, Vec3f* out) {
    for (uint32_t j = 0; j < samples; ++j) {
        Vec3d offset = f.vectorToWorld(Vec3d(d[3 * j], d[3 * j + 1], d[3 * j + 2]));
        out[j] = Vec3f(applyInline(head, Vec3d(restStrand[j]) + offset));
    }
}

std::vector<Vec3f> decodeDeformation(const BoundStrands& rest, const std::vector<float>& deformation,
                                     const RigidTransform& head) {
    const uint32_t P = rest.samples;
    if (deformation.size() != rest.count() * P * 3)
        throw ValueError("deformation decode: expected " + std::to_string(rest.count() * P * 3) +
                         " values (strands x samples x 3), got " + std::to_string(deformation.size()));
    std::vector<Vec3f> out(rest.count() * P);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rest.count(), 256), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t s = r.begin(); s != r.end(); ++s)
            decodeStrandDeformation(rest.strand(s), rest.frames[s], P, &deformation[s * P * 3], head,
                                    &out[s * P]);
    });
    return out;
}

std::vector<float> encodePaper(const PaperBounds& bounds, const std::vector<Vec3f>& positions) {
    std::vector<float> out(positions.size() * 3);
    for (size_t i = 0; i < positions.size(); ++i) {
        if (!isFinite(positions[i]))
            throw ValueError("paper encode: position " + std::to_string(i) + " is not finite");
        Vec3f c = bounds.encode(positions[i]);
        out[3 * i] = c.x; out[3 * i + 1] = c.y; out[3 * i + 2] = c.z;
    }
    return out;
}

std::vector<Vec3f> decodePaper(const PaperBounds& bounds, const std::vector<float>& colours) {
    if (colours.size() % 3)
        throw ValueError("paper decode: " + std::to_string(colours.size()) + " values is not a multiple of 3");
    std::vector<Vec3f> out(colours.size() / 3);
    for (size_t i = 0; i < out.size(); ++i)
        out[i] = bounds.decode({colours[3 * i], colours[3 * i + 1], colours[3 * i + 2]});
    return out;
}

GeometryImage fillImage(const GridSpec& grid, const std::vector<uint8_t>& mask, GiMode mode,
                        uint32_t samples, const std::vector<Stencil>& texelStencils,
                        const std::vector<float>& strandData, size_t strands) {
    GeometryImage img(grid, mode, samples, mask);
    const size_t C = size_t(img.channels);
    if (texelStencils.size() != grid.texels())
        throw ValueError("geometry image fill: " + std::to_string(texelStencils.size()) +
                         " stencils for " + std::to_string(grid.texels()) + " texels");
    if (strandData.size() != strands * C)
        throw ValueError("geometry image fill: strand data has " + std::to_string(strandData.size()) +
                         " values, expected " + std::to_string(strands) + " x " + std::to_string(C));
    for (size_t t = 0; t < texelStencils.size(); ++t)
        for (int k = 0; k < texelStencils[t].count; ++k)
            if (texelStencils[t].index[k] < 0 || size_t(texelStencils[t].index[k]) >= strands)
                throw ValueError("geometry image fill: texel " + std::to_string(t) + " refers to strand " +
                                 std::to_string(texelStencils[t].index[k]) + " of " + std::to_string(strands));
    tbb::parallel_for(tbb::blocked_range<size_t>(0, grid.texels(), 256), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<float> v(C);
        for (size_t t = r.begin(); t != r.end(); ++t) {
            const Stencil& s = texelStencils[t];
            if (!img.mask[t] || s.count == 0) continue;
            for (size_t c = 0; c < C; ++c) {
                double acc = 0;
                for (int k = 0; k < s.count; ++k) acc += double(s.weight[k]) * strandData[size_t(s.index[k]) * C + c];
                v[c] = float(acc);
            }
            img.write(t, v.data());
        }
    });
    return img;
}

std::vector<float> sampleImage(const GeometryImage& image, const std::vector<Stencil>& strandStencils) {
    const size_t C = size_t(image.channels);
    std::vector<float> out(strandStencils.size() * C);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, strandStencils.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t s = r.begin(); s != r.end(); ++s) image.sample(strandStencils[s], &out[s * C]);
    });
    return out;
}

GeometryImage upsampleBilinear(const GeometryImage& lr, const GridSpec& hr, const std::vector<uint8_t>& hrMask) {
    TexelSampler sampler(lr.grid(), lr.mask);
    GeometryImage out(hr, lr.mode, lr.samples, hrMask);
    std::vector<float> v(size_t(lr.channels));
    for (size_t t = 0; t < out.texels(); ++t) {
        if (!out.mask[t]) continue;
        lr.sample(sampler.stencil(hr.texelUV(t)), v.data());
        out.write(t, v.data());
    }
    return out;
}

}  // namespace hairsr
