// SPDX-License-Identifier: GPL-3.0-or-later
// Strand geometry images (seed paper; docs/model.md) in two modes:
//  - paper mode: positions normalised by the simulation bounds, c = (x - x_min) / |x_max - x_min|
//    (Eq. 1) and back x = c |x_max - x_min| + x_min (Eq. 2); real-valued, 3 channels per sample
//    (root only: 3 channels);
//  - deformation (displacement) mode: per sample, the offset of the simulated sample from its rest position,
//    expressed in the root's rest frame after undoing the head's rigid motion, so that a rigid
//    head motion leaves the image unchanged: d_j = F^T (H^-1 x_j - r_j), x_j = H (r_j + F d_j).
// Images are channel-major [channels x height x width] so they map onto a [C, H, W] tensor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/base/transform.h"
#include "core/gi/bound_strands.h"
#include "core/gi/grid.h"
#include "core/scene/enums.h"

namespace hairsr {

/// "paper", "displacement" (GiMode::Deformation), "rotation" (core/scene/enums.h).
inline const char* giModeName(GiMode m) { return enumName(kGiModeNames, m); }
/// Inverse of giModeName for the field modes ("displacement", "rotation"); ValueError otherwise.
inline GiMode parseFieldMode(const std::string& name) { return parseEnum(kFieldModeNames, name, "field mode"); }

struct GeometryImage {
    int width = 0, height = 0, channels = 0;
    Vec2f origin{0, 0}, extent{1, 1};  ///< the grid's UV window (GridSpec)
    GiMode mode = GiMode::Deformation;
    uint32_t samples = 0;           ///< strand samples encoded (channels = 3 * samples)
    std::vector<float> data;        ///< [channels x height x width]
    std::vector<uint8_t> mask;      ///< [height x width] 1 on the chart

    GeometryImage() = default;
    GeometryImage(const GridSpec& grid, GiMode m, uint32_t samplesPerTexel, std::vector<uint8_t> chartMask);
    GridSpec grid() const { return {width, height, origin, extent}; }
    size_t texels() const { return size_t(width) * size_t(height); }
    float& at(int c, size_t texel) { return data[size_t(c) * texels() + texel]; }
    float at(int c, size_t texel) const { return data[size_t(c) * texels() + texel]; }
    /// Gathers the `channels` values of a texel into out[channels].
    void read(size_t texel, float* out) const;
    void write(size_t texel, const float* in);
    /// Stencil-weighted sum of texels into out[channels].
    void sample(const Stencil& s, float* out) const;
};

/// The simulation bounds of paper mode. `extent` = |x_max - x_min| (the diagonal's length: one
/// scale for all axes, so that distances in colour space are proportional to distances in
/// space, which the inverse-distance weights of Eq. 5-6 rely on).
struct PaperBounds {
    Vec3d min;
    double extent = 1;
    /// From a box; throws ValueError when it is empty, not finite or of zero size.
    static PaperBounds fromBox(const Box3d& box);
    Vec3f encode(const Vec3f& x) const {
        return Vec3f((Vec3d(x) - min) / extent);
    }
    Vec3f decode(const Vec3f& c) const { return Vec3f(Vec3d(c) * extent + min); }
};

/// Simulation bounds from rest strands: their box grown by the longest strand in every
/// direction (a strand can swing anywhere within its length of its root).
PaperBounds simulationBounds(const BoundStrands& rest);

/// Deformation mode, per strand: out [strands x samples x 3] local offsets from `positions`
/// [strands x samples] world positions under head transform `head` (world-from-rest).
std::vector<float> encodeDeformation(const BoundStrands& rest, const std::vector<Vec3f>& positions,
                                     const RigidTransform& head);
/// Inverse of encodeDeformation: `deformation` [strands x samples x 3] -> world positions.
std::vector<Vec3f> decodeDeformation(const BoundStrands& rest, const std::vector<float>& deformation,
                                     const RigidTransform& head);
/// One strand: writes samples world positions from samples x 3 local offsets.
void decodeStrandDeformation(const Vec3f* restStrand, const Frame& restFrame, uint32_t samples,
                             const float* deformation, const RigidTransform& head, Vec3f* out);

/// Rotation mode, per strand: out [strands x samples x 3] rotation vectors (see the top).
std::vector<float> encodeRotation(const BoundStrands& rest, const std::vector<Vec3f>& positions,
                                  const RigidTransform& head);
/// One strand: world positions from samples x 3 rotation vectors, on its own rest shape.
void decodeStrandRotation(const Vec3f* restStrand, const Frame& restFrame, uint32_t samples, const float* rotations,
                          const RigidTransform& head, Vec3f* out);
/// Encodes in a field mode (Deformation or Rotation; ValueError for Paper).
std::vector<float> encodeField(GiMode mode, const BoundStrands& rest, const std::vector<Vec3f>& positions,
                               const RigidTransform& head);
/// Inverse of encodeField for every strand.
std::vector<Vec3f> decodeField(GiMode mode, const BoundStrands& rest, const std::vector<float>& data,
                               const RigidTransform& head);

/// Paper mode, per strand: out [strands x samples x 3] normalised positions (Eq. 1).
std::vector<float> encodePaper(const PaperBounds& bounds, const std::vector<Vec3f>& positions);
/// Eq. 2.
std::vector<Vec3f> decodePaper(const PaperBounds& bounds, const std::vector<float>& colours);

/// Builds an image whose texel t is the `texelStencils[t]`-weighted sum of per-strand vectors
/// `strandData` [strands x channels] (a guide per texel: one weight; Delaunay interpolation:
/// three). Texels with mask 0 or an empty stencil are 0. `texelStencils` has grid.texels()
/// entries; indices must be < strands (checked: ValueError).
GeometryImage fillImage(const GridSpec& grid, const std::vector<uint8_t>& mask, GiMode mode,
                        uint32_t samples, const std::vector<Stencil>& texelStencils,
                        const std::vector<float>& strandData, size_t strands);

/// Reads each strand's vector back from the image: out [strands x channels], strand s from
/// `strandStencils[s]` (the texel holding it, or a bilinear stencil).
std::vector<float> sampleImage(const GeometryImage& image, const std::vector<Stencil>& strandStencils);

/// Network-free super-resolution: bilinear upsampling onto `hr` (mask-aware, masked-out LR
/// texels never contribute). The network replaces this step.
GeometryImage upsampleBilinear(const GeometryImage& lr, const GridSpec& hr, const std::vector<uint8_t>& hrMask);

}  // namespace hairsr
