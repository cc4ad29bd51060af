// SPDX-License-Identifier: GPL-3.0-or-later
#include "core/gi/geometry_image.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/base/error.h"

namespace hairsr {

GeometryImage::GeometryImage(const GridSpec& grid, GiMode m, uint32_t samplesPerTexel,
                             std::vector<uint8_t> chartMask)
    : width(grid.width), height(grid.height), channels(int(3 * samplesPerTexel)), origin(grid.origin),
      extent(grid.extent), mode(m),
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

namespace {
/// Decodes every strand of a field with `decodeStrand` (decodeStrandDeformation or
/// decodeStrandRotation); `what` names the mode in the size error.
template <class DecodeStrand>
std::vector<Vec3f> decodeStrands(const BoundStrands& rest, const std::vector<float>& data, const RigidTransform& head,
                                 const char* what, DecodeStrand decodeStrand) {
    const uint32_t P = rest.samples;
    if (data.size() != rest.count() * P * 3)
        throw ValueError(std::string(what) + " decode: expected " + std::to_string(rest.count() * P * 3) +
                         " values (strands x samples x 3), got " + std::to_string(data.size()));
    std::vector<Vec3f> out(rest.count() * P);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rest.count(), 256), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t s = r.begin(); s != r.end(); ++s)
            decodeStrand(rest.strand(s), rest.frames[s], P, &data[s * P * 3], head, &out[s * P]);
    });
    return out;
}
}  // namespace

std::vector<Vec3f> decodeDeformation(const BoundStrands& rest, const std::vector<float>& deformation,
                                     const RigidTransform& head) {
    return decodeStrands(rest, deformation, head, "deformation", decodeStrandDeformation);
}

namespace {

/// The rotation nearest (Frobenius) to M: the orthogonal polar factor, det +1.
Eigen::Matrix3d nearestRotation(const Eigen::Matrix3d& m) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
    return svd.matrixU() * d * svd.matrixV().transpose();
}

/// Weight of the parent segment's rotation in each segment's fit (encodeRotation), relative to
/// the segment's own weight 1: it fixes the twist where the strand is straight.
constexpr double kRotationPrior = 0.25;

}  // namespace

std::vector<float> encodeRotation(const BoundStrands& rest, const std::vector<Vec3f>& positions,
                                  const RigidTransform& head) {
    const uint32_t P = rest.samples;
    checkFramePositions(positions, rest.count(), P, "rotation encode");
    const RigidTransform inv = head.inverse();
    const double mu = kRotationPrior;
    std::vector<float> out(positions.size() * 3, 0.0f);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rest.count(), 64), [&](const tbb::blocked_range<size_t>& r) {
        std::vector<Eigen::Vector3d> e(P), c(P);
        std::vector<uint8_t> ok(P, 0);
        for (size_t s = r.begin(); s != r.end(); ++s) {
            const Frame& f = rest.frames[s];
            Vec3d prev = inv.apply(Vec3d(positions[s * P]));
            for (uint32_t j = 1; j < P; ++j) {
                const size_t i = s * P + j;
                const Vec3d x = inv.apply(Vec3d(positions[i]));
                const Vec3d a = f.vectorToLocal(Vec3d(rest.rest[i]) - Vec3d(rest.rest[i - 1]));
                const Vec3d b = f.vectorToLocal(x - prev);
                prev = x;
                const double la = length(a), lb = length(b);
                ok[j] = la > 0 && lb > 0;
                e[j] = ok[j] ? Eigen::Vector3d(a.x / la, a.y / la, a.z / la) : Eigen::Vector3d::Zero();
                c[j] = ok[j] ? Eigen::Vector3d(b.x / lb, b.y / lb, b.z / lb) : Eigen::Vector3d::Zero();
            }
            Eigen::Matrix3d q = Eigen::Matrix3d::Identity();
            for (uint32_t j = 1; j < P; ++j) {
                if (ok[j]) {
                    // Best rotation of the segment and its two neighbours (weights 1/2, 1, 1/2),
                    // drawn towards the parent's rotation (which fixes the twist of a straight
                    // piece); then the shortest arc that makes this segment exact.
                    Eigen::Matrix3d m = mu * q;
                    for (uint32_t k = j > 1 ? j - 1 : 1; k <= std::min(j + 1, P - 1); ++k)
                        if (ok[k]) m += (k == j ? 1.0 : 0.5) * c[k] * e[k].transpose();
                    const Eigen::Matrix3d fit = nearestRotation(m);
                    const Eigen::Vector3d fe = fit * e[j];
                    q = Eigen::Quaterniond::FromTwoVectors(fe, c[j]).toRotationMatrix() * fit;
                }
                // A zero-length segment carries no direction: it keeps its parent's rotation.
                const Eigen::AngleAxisd aa(q);
                const Eigen::Vector3d v = aa.axis() * aa.angle();
                for (uint32_t k = (j == 1 ? 0u : j); k <= j; ++k) {
                    out[3 * (s * P + k)] = float(v.x());
                    out[3 * (s * P + k) + 1] = float(v.y());
                    out[3 * (s * P + k) + 2] = float(v.z());
                }
            }
        }
    });
    return out;
}

void decodeStrandRotation(const Vec3f* restStrand, const Frame& f, uint32_t samples, const float* d,
                          const RigidTransform& head, Vec3f* out) {
    Vec3d x(restStrand[0]);
    out[0] = Vec3f(applyInline(head, x));
    for (uint32_t j = 1; j < samples; ++j) {
        const Vec3d e = f.vectorToLocal(Vec3d(restStrand[j]) - Vec3d(restStrand[j - 1]));
        const Quatd q = Quatd::fromRotationVector(Vec3d(d[3 * j], d[3 * j + 1], d[3 * j + 2]));
        x += f.vectorToWorld(q.rotate(e));
        out[j] = Vec3f(applyInline(head, x));
    }
}

std::vector<float> encodeField(GiMode mode, const BoundStrands& rest, const std::vector<Vec3f>& positions,
                               const RigidTransform& head) {
    if (mode == GiMode::Deformation) return encodeDeformation(rest, positions, head);
    if (mode == GiMode::Rotation) return encodeRotation(rest, positions, head);
    throw ValueError("field encode: paper mode is not a field mode");
}

std::vector<Vec3f> decodeField(GiMode mode, const BoundStrands& rest, const std::vector<float>& data,
                               const RigidTransform& head) {
    if (mode == GiMode::Deformation) return decodeDeformation(rest, data, head);
    if (mode != GiMode::Rotation) throw ValueError("field decode: paper mode is not a field mode");
    return decodeStrands(rest, data, head, "rotation", decodeStrandRotation);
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
